"""The sixth outside probe's datasets and targets: what was read without a word, or refused in the wrong
words, is refused in one line naming the value, where it is and the rule, and nothing is written."""

import numpy as np
import pytest

from nets.dataset import CutDataset, load_dataset
from nets.errors import DatasetError
from test_probe5_data import assert_refused_in_one_line
from test_dataset import small_columns, write_csv


# --- datasets -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("changes, reason", [
    # one row's place lost among the cut's others: not the "place not known" of a whole cut
    ({(2, "x_mm"): "nan"}, "x_mm in row 2 (line 3 of {src}) is nan, but cut 'c0' gives it on other rows ("),
    ({(2, "heading_deg"): "inf"}, "heading_deg in row 2 (line 3 of {src}) is inf; it must be a finite number (deg)"),
    ({(7, "heading_deg"): "nan"}, "heading_deg in row 7 (line 8 of {src}) is nan, but cut 'c1' gives it on other "
                                  "rows ("),
    ({(1, "time_s"): "-inf"}, "time_s in row 1 (line 2 of {src}) is -inf; it must be a finite number (s)"),
    ({(1, "board"): "inf", (2, "board"): "inf", (3, "board"): "inf", (4, "board"): "inf"},
     "board in row 1 (line 2 of {src}) is inf; it must be a finite number"),
])
def test_a_lost_or_infinite_number_in_a_meant_extra_is_refused(tmp_path, changes, reason):
    # headings that give small_columns' grain angles on a board with its grain along x
    columns = {**small_columns(), "heading_deg": [0.0, 90.0, 180.0, 45.0] * 3, "time_s": np.arange(12.0),
               "board": [0.0] * 12}
    assert_refused_in_one_line(tmp_path, columns, changes, reason)


def test_a_cut_without_a_meant_extra_is_still_read_as_nan(tmp_path):
    # as CutDataset.concat writes it: the cut of a dataset that had no heading_deg holds nan on every row
    columns = {**small_columns(), "heading_deg": [np.nan] * 4 + [0.0, 90.0, 180.0, 45.0] * 2}
    assert load_dataset(write_csv(tmp_path / "runs.csv", columns)).n_cuts == 3
    one, other = small_columns(), {**small_columns(1), "heading_deg": [0.0, 90.0, 180.0, 45.0] * 3}
    other["cut_id"] = [f"d{k}" for k in range(3) for _ in range(4)]
    both = CutDataset.concat([CutDataset(one), CutDataset(other)])
    assert np.isnan(both["heading_deg"][:12]).all()


def test_a_header_column_without_a_name_is_refused(tmp_path):
    path = tmp_path / "runs.csv"
    write_csv(path, small_columns())
    path.write_text("".join(line.rstrip("\r\n") + ",\n" for line in path.read_text().splitlines(keepends=True)))
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert str(refused.value).startswith(f"the header of {path} has no name for column 18 of 18 (its last)")


def test_a_frame_of_400_digits_is_shown_as_written_and_held_to_the_bound(tmp_path):
    path = write_csv(tmp_path / "runs.csv", small_columns(), {(1, "frame"): "9" * 400})
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    message = str(refused.value)
    assert "is inf" not in message
    assert message.startswith(f"frame in row 1 (line 2 of {path}) is '999999999999'...'9999' (400 characters) (past "
                              "the largest double")
    assert message.endswith("it must be a non-negative integer <= 9007199254740992")


# --- target files -------------------------------------------------------------------------------------------

import json
import struct

from planner.cli import main
from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.metrics import REGION_TOLERANCE_MM
from targets.io import load_target, save_target
from targets.patterns import pattern
from cli_refusal import refusal


def glb_with_json(path, edit):
    """A GLB of a small target whose JSON chunk is ``edit(text)``, every length kept true to the file."""
    save_target(pattern("groove", pixel_mm=10.0), path)
    data = path.read_bytes()
    json_length = struct.unpack("<I", data[12:16])[0]
    text = edit(data[20:20 + json_length].decode().rstrip(" "))
    chunk = text.encode() + b" " * (-len(text.encode()) % 4)
    rest = data[20 + json_length:]
    body = struct.pack("<I", len(chunk)) + b"JSON" + chunk + rest
    path.write_bytes(data[:8] + struct.pack("<I", 12 + len(body)) + body)
    return path


def with_buffer_length(text, length):
    document = json.loads(text)
    document["buffers"][0]["byteLength"] = length
    return json.dumps(document)


@pytest.mark.parametrize("edit, reason", [
    (lambda text: with_buffer_length(text, 2 ** 40), "buffer 0 of {src} claims a byteLength of 1099511627776, but the "
                                                     "file's BIN chunk holds "),
    (lambda text: text[:-1] + ',"buffers":[{"byteLength":1}]}', "the JSON chunk of {src} has the key 'buffers' twice "
                                                                "in its top level"),
    (lambda text: text[:-1] + ',"extras":' + "[" * 100_000 + "]" * 100_000 + "}",
     "the JSON chunk of {src} nests arrays and objects deeper than 64 levels"),
])
def test_a_glb_whose_json_lies_about_its_layout_is_refused(tmp_path, edit, reason):
    path = glb_with_json(tmp_path / "t.glb", edit)
    with pytest.raises(TargetError) as refused:
        load_target(path, pixel_mm=10.0)
    assert str(refused.value).startswith(reason.format(src=path))
    assert "RecursionError" not in str(refused.value)


def test_a_true_glb_still_loads(tmp_path):
    path = glb_with_json(tmp_path / "t.glb", lambda text: text)
    assert load_target(path, pixel_mm=10.0).shape == (20, 30)


@pytest.mark.parametrize("w, reason", [("0", "a weight w that is 0, a point at infinity"),
                                       ("2", "a weight w that is not divided through here")])
def test_an_obj_vertex_of_weight_other_than_1_is_refused(tmp_path, w, reason):
    corners = [(0, 0, 0), (100, 0, -1), (100, 100, -1), (0, 100, 0)]
    path = tmp_path / "w.obj"
    path.write_text("".join(f"v {x} {y} {z} {w}\n" for x, y, z in corners) + "f 1 2 3\nf 1 3 4\n")
    with pytest.raises(TargetError) as refused:
        load_target(path, pixel_mm=4.0)
    assert str(refused.value).startswith(f"line 1 of {path} ('v 0 0 0 {w}') gives vertex 1 {reason}")
    path.write_text("".join(f"v {x} {y} {z} 1\n" for x, y, z in corners) + "f 1 2 3\nf 1 3 4\n")
    assert load_target(path, pixel_mm=4.0).shape == (25, 25)


@pytest.mark.parametrize("binary", [False, True])
def test_a_ply_claiming_more_vertices_than_it_holds_names_the_counts(tmp_path, binary):
    header = ("ply\nformat {} 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\n"
              "element face 2\nproperty list uchar int vertex_indices\nend_header\n")
    corners = [0, 0, 0, 100, 0, -1, 100, 100, -1, 0, 100, 0]
    path = tmp_path / "big.ply"
    if binary:
        faces = b"\x03" + struct.pack("<3i", 0, 1, 2) + b"\x03" + struct.pack("<3i", 0, 2, 3)
        path.write_bytes(header.format("binary_little_endian").encode() + struct.pack("<12f", *corners) + faces)
        held = "at least 48000000002 bytes, but the file holds 74 bytes"
    else:
        path.write_text(header.format("ascii") + "0 0 0\n100 0 -1\n100 100 -1\n0 100 0\n3 0 1 2\n3 0 2 3\n")
        held = "one line each (4000000002 lines), but the file holds 6 lines"
    with pytest.raises(TargetError) as refused:
        load_target(path, pixel_mm=4.0)
    assert str(refused.value).startswith(f"the header of {path} claims 4000000000 vertices and 2 faces, {held} of "
                                         "data after its header")


def test_a_png_named_npy_is_named_a_png_not_pickled_data(tmp_path, capsys):
    png = save_target(pattern("groove", pixel_mm=10.0), tmp_path / "t.png")
    disguised = tmp_path / "t.npy"
    disguised.write_bytes(png.read_bytes())
    message = refusal(["target", disguised, "--pixel-mm", "10", "--out", tmp_path / "o.npy"], capsys)
    assert "(it is a PNG image)" in message and "pickle" not in message
    assert not (tmp_path / "o.npy").exists()


def test_a_file_name_holding_an_escape_is_shown_escaped(tmp_path, capsys):
    missing = tmp_path / "bad\x1b[31m.npy"
    message = refusal(["target", missing, "--pixel-mm", "4", "--out", tmp_path / "o.npy"], capsys)
    assert "\x1b" not in message and "bad\\x1b[31m.npy" in message
    garbage = tmp_path / "g\x1b]0;TITLE\x07.npy"
    garbage.write_bytes(b"garbage")
    message = refusal(["target", garbage, "--pixel-mm", "4", "--out", tmp_path / "o.npy"], capsys)
    assert "\x1b" not in message and "\x07" not in message and "g\\x1b]0;TITLE\\x07.npy" in message


@pytest.mark.parametrize("option, value", [("--pixel-mm", "5"), ("--depth-mm", "9")])
def test_an_option_at_odds_with_a_pngs_own_fields_is_refused_naming_both(tmp_path, capsys, option, value):
    png = save_target(Heightfield(np.array([[0.0, 3.0, 1.0], [0.5, 0.0, 0.0]]), 10.0, Board(30.0, 20.0)),
                      tmp_path / "t.png")
    out = tmp_path / "o.npy"
    message = refusal(["target", png, option, value, "--out", out], capsys)
    quantity, stored, field = (("pixel size", "10", "pixel_mm") if option == "--pixel-mm" else
                               ("full-scale depth", "3", "full_scale_depth_mm"))
    assert message == (f"carve target: {quantity} is given as {value} mm ({option}), but {png} says {stored} mm in its "
                       f"text field adaptive-carving:{field}, so which is meant is ambiguous: give the file's value, "
                       f"or leave {option} out")
    assert not out.exists()
    # an option that agrees with the file, or a PNG that states nothing, is read as before
    assert main(["target", png, option, stored, "--out", out]) == 0
    assert load_target(out, pixel_mm=10.0).shape == (2, 3)


def test_the_service_holds_pixel_mm_to_the_pngs_field_and_a_patterns_depth_to_the_region(tmp_path):
    from planner.service.settings import ServiceSettings
    from test_http import UNLIMITED, live_server

    png = save_target(pattern("groove", pixel_mm=10.0), tmp_path / "t.png").read_bytes()
    with live_server(ServiceSettings(workers=1, queue_size=1, **UNLIMITED)) as (_, client):
        upload = client.post("/plans", files={"file": ("t.png", png)}, data={"pixel_mm": "2", "planner": "boolean"})
        shallow = client.post("/plans", json={"pattern": "groove", "pixel_mm": 5, "depth_mm": 1e-300})
    assert upload.status_code == 422
    assert upload.json()["detail"].startswith("pixel size is given as 2 mm (pixel_mm), but the uploaded .png file "
                                              "says 10 mm in its text field adaptive-carving:pixel_mm")
    assert shallow.status_code == 422
    # refused by the pattern's own floor (targets/patterns.py), or by the request's schema before it
    assert "1e-300" in shallow.json()["detail"] and "more than 0.1 mm" in shallow.json()["detail"]


@pytest.mark.parametrize("depth", ["1e-300", "0.1"])
def test_a_pattern_too_shallow_to_carve_is_refused_naming_the_floor(tmp_path, capsys, depth):
    out = tmp_path / "o.npy"
    message = refusal(["target", "pattern:groove", "--pixel-mm", "4", "--depth-mm", depth, "--out", out], capsys)
    assert message.startswith(f"carve target: pattern depth (--depth-mm) is {float(depth)!r} mm; it must be more than "
                              f"{REGION_TOLERANCE_MM:g} mm")
    assert not out.exists()
    assert pattern("groove", pixel_mm=4.0, depth_mm=0.2).max_depth_mm > REGION_TOLERANCE_MM
