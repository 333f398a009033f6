"""Inputs of the fourth outside probe that were read silently: each is refused in one line naming what,
where, the value and the limit, and the valid form beside it still reads."""

import csv
import struct
import zlib

import numpy as np
import pytest
import trimesh
from PIL import Image, PngImagePlugin

from nets.dataset import CONTRACT_COLUMNS, load_dataset
from nets.dataset_rules import UNREMOVED_SCAN_ERROR_MM
from nets.default_bundle import default_training_data
from nets.errors import DatasetError, RecordingError
from nets.recordings.fiducials import read_fiducials, write_fiducials
from nets.recordings.force_log import read_force_log, write_force_log
from nets.recordings.motive import read_motive_csv, write_motive_csv
from nets.recordings.plain_mocap import read_plain_mocap, write_plain_mocap
from nets.workshop.measurement import Photogrammetry
from robot_model.tolerances import TOLERANCES
from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.io import load_target, save_target
from targets.io.png import FIELDS
from cli_refusal import refusal

KEY = "adaptive-carving:"


def refused(match: str, source, **options) -> None:
    with pytest.raises(TargetError) as caught:
        load_target(source, **options)
    assert str(caught.value) == match


# ---- GLB: the header's length is the file's -------------------------------------------------------

def small_target() -> Heightfield:
    """A 12 x 8 mm board at 1 mm with a seeded relief up to 2 mm deep."""
    depth = np.random.default_rng(4).uniform(0.0, 2.0, (8, 12))
    return Heightfield(depth, 1.0, Board(12.0, 8.0, 20.0))


def test_a_glb_whose_header_length_is_not_the_files_is_refused(tmp_path, capsys):
    path, out = save_target(small_target(), tmp_path / "t.glb"), tmp_path / "o.npy"
    assert load_target(path, pixel_mm=1.0).shape == (8, 12)   # the file as written reads
    data = bytearray(path.read_bytes())
    data[8:12] = struct.pack("<I", 2**31)
    path.write_bytes(bytes(data))
    assert refusal(["target", path, "--pixel-mm", 1, "--out", out], capsys) == (
        f"carve target: the GLB header of {path} gives the file's length as 2147483648 bytes, but the file is "
        f"{len(data)} bytes; the glTF 2.0 specification makes the header's length the total length of the file")
    assert not out.exists()


# ---- PNG text fields: each given once, and only the target's --------------------------------------

def png_with_fields(path, fields, depth_levels=None):
    """A 16-bit grey PNG (a 2 x 3 pixel groove of 100 levels in a 6 x 8 image) with text chunks
    ``fields``: (name, value, chunk kind) in file order."""
    levels = np.full((6, 8), 65535, np.uint16) if depth_levels is None else depth_levels
    if depth_levels is None:
        levels[2:4, 3:6] = 65435
    info = PngImagePlugin.PngInfo()
    for name, value, kind in fields:
        if kind == "iTXt":
            info.add_itxt(KEY + name, value)
        else:
            info.add_text(KEY + name, value, zip=kind == "zTXt")
    Image.fromarray(levels).save(path, pnginfo=info)
    return path


BASE_FIELDS = [("pixel_mm", "4.0", "tEXt"), ("full_scale_depth_mm", "30", "tEXt"), ("species", "lime", "tEXt")]


def test_the_fields_each_given_once_read(tmp_path):
    target = load_target(png_with_fields(tmp_path / "t.png", BASE_FIELDS))
    assert target.pixel_mm == 4.0 and target.board.species == "lime"
    assert np.isclose(target.max_depth_mm, 100 / 65535 * 30.0)


@pytest.mark.parametrize("repeated, chunks", [
    (("pixel_mm", "0.5", "tEXt"), "1 (tEXt) and 4 (tEXt)"),
    (("species", "oak", "tEXt"), "3 (tEXt) and 4 (tEXt)"),
    (("full_scale_depth_mm", "3", "iTXt"), "2 (tEXt) and 4 (iTXt)"),
    (("pixel_mm", "4.0", "zTXt"), "1 (tEXt) and 4 (zTXt)")])
def test_a_text_field_given_twice_is_refused_whatever_its_chunks(tmp_path, repeated, chunks):
    path = png_with_fields(tmp_path / "t.png", BASE_FIELDS + [repeated])
    refused(f"{path} gives the text field '{KEY}{repeated[0]}' twice, in text chunks {chunks}; each field of the "
            "target must be given once", path)


def test_a_foreign_keyword_may_repeat_as_the_png_specification_allows(tmp_path):
    path = tmp_path / "t.png"
    info = PngImagePlugin.PngInfo()
    for name, value, _ in BASE_FIELDS:
        info.add_text(KEY + name, value)
    info.add_text("Comment", "first")
    info.add_text("Comment", "second")
    Image.fromarray(np.full((6, 8), 65535, np.uint16)).save(path, pnginfo=info)
    assert load_target(path).max_depth_mm == 0.0


def test_a_field_the_reader_does_not_know_is_refused_naming_those_it_knows(tmp_path):
    path = png_with_fields(tmp_path / "t.png", BASE_FIELDS + [("thickness", "4", "tEXt")])
    known = ", ".join(KEY + name for name in FIELDS)
    refused(f"{path} has the text field '{KEY}thickness', which is not one of the target's: {known}; a field not "
            "read would leave what it means at its default", path)


def test_a_4_mm_board_under_a_shallow_relief_is_valid(tmp_path):
    # The probe's thickness_4.png: thickness_mm (a known field) 4 mm under a relief 1.17 mm deep.
    path = png_with_fields(tmp_path / "t.png", BASE_FIELDS[:1] + [("full_scale_depth_mm", "3", "tEXt"),
                                                                  ("thickness_mm", "4", "tEXt")],
                           depth_levels=np.tile(np.linspace(65535, 40000, 8).astype(np.uint16), (6, 1)))
    target = load_target(path)
    assert target.board.thickness_mm == 4.0 and np.isclose(target.max_depth_mm, 3.0 * (1 - 40000 / 65535))


# ---- PNG bit depths: read faithfully, or refused by mode ------------------------------------------

def raw_png(path, samples: np.ndarray, bit_depth: int, colour_type: int, extra=()):
    """A PNG written by hand: samples of shape (height, width, channels), filter 0 on every row (samples
    of fewer than 8 bits packed into bytes)."""
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    height, width = samples.shape[:2]
    packed = samples if bit_depth >= 8 else _packed(samples, bit_depth)
    dtype = ">u2" if bit_depth == 16 else "u1"
    rows = b"".join(b"\0" + row.astype(dtype).tobytes() for row in packed.reshape(height, -1))
    text = [chunk(b"tEXt", f"{KEY}{name}".encode() + b"\0" + value.encode()) for name, value, _ in BASE_FIELDS]
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, bit_depth,
                                                                        colour_type, 0, 0, 0))
                     + b"".join(text) + b"".join(chunk(kind, body) for kind, body in extra)
                     + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b""))
    return path


def fine_groove(channels: int) -> np.ndarray:
    """White, with a groove 100 levels of 65535 deep: 0.046 mm of a 30 mm full scale."""
    grey = np.full((6, 8), 65535, np.uint16)
    grey[2:4, 3:6] = 65435
    return np.stack([grey] * channels, axis=-1)


def test_16_bit_grey_keeps_a_fine_relief(tmp_path):
    target = load_target(raw_png(tmp_path / "t.png", fine_groove(1), 16, 0))
    assert np.isclose(target.max_depth_mm, 100 / 65535 * 30.0) and (target.depth_mm > 0).sum() == 6


@pytest.mark.parametrize("channels, colour_type, name", [(2, 4, "grey+alpha"), (3, 2, "RGB"), (4, 6, "RGBA")])
def test_16_bit_colour_or_alpha_decoded_at_8_bits_is_refused(tmp_path, channels, colour_type, name):
    path = raw_png(tmp_path / "t.png", fine_groove(channels), 16, colour_type)
    refused(f"{path} is a 16-bit {name} PNG (colour type {colour_type}), which is decoded at 8 bits a channel, "
            "dropping the low byte of every depth: give a 16-bit grayscale PNG without alpha (colour type 0)", path)


def test_8_bit_grey_and_alpha_still_read(tmp_path):
    samples = np.stack([np.full((6, 8), 200, np.uint8), np.full((6, 8), 255, np.uint8)], axis=-1)
    target = load_target(raw_png(tmp_path / "t.png", samples, 8, 4))
    assert np.allclose(target.depth_mm, 30.0 * (1 - 200 / 255))


# ---- PNG tRNS: a colour key that makes pixels transparent -----------------------------------------

@pytest.mark.parametrize("bit_depth, key", [(16, 65435), (8, 155), (4, 9)])
def test_a_trns_colour_key_some_pixel_holds_is_refused(tmp_path, bit_depth, key):
    top = 2 ** bit_depth - 1
    grey = np.full((6, 8, 1), top)
    grey[2:4, 3:6] = key
    path = raw_png(tmp_path / "t.png", grey, bit_depth, 0, [(b"tRNS", struct.pack(">H", key))])
    refused(f"{path} has a tRNS chunk that makes grey {key} of {top} transparent, and 6 pixels hold it, the first "
            "[2, 3]; "
            "a heightmap must be fully opaque: give a grayscale image without transparency", path)


def test_a_trns_colour_key_no_pixel_holds_leaves_the_image_opaque(tmp_path):
    path = raw_png(tmp_path / "t.png", fine_groove(1), 16, 0, [(b"tRNS", struct.pack(">H", 0))])
    assert np.isclose(load_target(path).max_depth_mm, 100 / 65535 * 30.0)


def test_an_rgb_trns_colour_key_is_refused_like_alpha(tmp_path):
    samples = np.full((6, 8, 3), 250, np.uint8)
    samples[0, 1] = 90
    path = raw_png(tmp_path / "t.png", samples, 8, 2, [(b"tRNS", struct.pack(">HHH", 90, 90, 90))])
    refused(f"{path} has a tRNS chunk that makes RGB 90 90 90 of 255 transparent, and 1 pixels hold it, the first "
            "[0, 1]; a heightmap must be fully opaque: give a grayscale image without transparency", path)


def _packed(samples: np.ndarray, bit_depth: int) -> np.ndarray:
    """Samples of fewer than 8 bits packed into bytes, most significant first, as one channel of bytes."""
    per_byte = 8 // bit_depth
    grey = samples[..., 0]
    padded = np.pad(grey, ((0, 0), (0, -grey.shape[1] % per_byte)))
    groups = padded.reshape(grey.shape[0], -1, per_byte)
    shifts = bit_depth * np.arange(per_byte - 1, -1, -1)
    return (groups << shifts).sum(axis=-1, keepdims=True).astype(np.uint8)


# ---- meshes: on the board they define --------------------------------------------------------------

def stepped_mesh(path, x0: float):
    """A 40 x 20 mm surface from x = x0: a 1 mm deep pocket over its first 10 mm, the top beyond."""
    xs = [x0, x0 + 10.0, x0 + 10.0, x0 + 40.0]
    zs = [-1.0, -1.0, 0.0, 0.0]
    vertices = [(x, y, z) for x, z in zip(xs, zs) for y in (0.0, 20.0)]
    faces = [(0, 2, 3), (0, 3, 1), (4, 6, 7), (4, 7, 5)]
    trimesh.Trimesh(vertices, faces, process=False).export(path)
    return path


def test_a_mesh_on_the_board_reads(tmp_path):
    target = load_target(stepped_mesh(tmp_path / "t.stl", 0.0), pixel_mm=1.0)
    assert target.shape == (20, 40) and np.allclose(target.depth_mm[:, :10], 1.0) and target.depth_mm[:, 10:].max() == 0


def test_a_mesh_whose_relief_lies_below_x_0_is_refused(tmp_path, capsys):
    path, out = stepped_mesh(tmp_path / "t.stl", -10.0), tmp_path / "o.png"
    assert refusal(["target", path, "--pixel-mm", 1, "--out", out], capsys) == (
        f"carve target: {path} reaches off the board: it spans x -10 to 30 mm, y 0 to 20 mm (a corner at x -10 mm, "
        "y 0 mm), but the board runs x 0 to 30 mm, y 0 to 20 mm; a mesh target lies on the board, in the board "
        "frame (the origin at a corner of its top), and what lies off it would be dropped")
    assert not out.exists()


def test_a_mesh_past_a_given_board_is_refused(tmp_path):
    path = stepped_mesh(tmp_path / "t.stl", 0.0)
    refused(f"{path} reaches off the board: it spans x 0 to 40 mm, y 0 to 20 mm (a corner at x 40 mm, y 0 mm), but "
            "the board runs x 0 to 30 mm, y 0 to 20 mm; a mesh target lies on the board, in the board frame (the "
            "origin at a corner of its top), and what lies off it would be dropped",
            path, pixel_mm=1.0, board=Board(30.0, 20.0))


# ---- recording CSVs: each column named once ------------------------------------------------------

def repeat_column(path, column: int, value=None):
    """Append a copy of ``column`` (0-based) to every row of a CSV, its cells replaced by ``value``
    below the header when given."""
    rows = list(csv.reader(path.open(newline="")))
    for k, row in enumerate(rows):
        if len(row) > column:
            row.append(row[column] if value is None or k == 0 else value)
    with path.open("w", newline="") as file:
        csv.writer(file, lineterminator="\n").writerows(rows)
    return path


def test_a_fiducials_file_naming_a_column_twice_is_refused(tmp_path):
    board = np.random.default_rng(2).uniform(0.0, 100.0, (4, 3))
    path = write_fiducials(tmp_path / "fiducials.csv", board, board + 500.0)
    assert np.allclose(read_fiducials(path)[0], board, atol=1e-4)
    repeat_column(path, 1, "999")
    with pytest.raises(RecordingError) as caught:
        read_fiducials(path)
    assert str(caught.value) == (f"the header (line 1) of fiducials file {path} names x_board_mm twice, in columns 2 "
                                 "and 8; each column must be named once")


def test_a_force_log_naming_a_column_twice_is_refused(tmp_path):
    force = np.random.default_rng(3).normal(0.0, 5.0, (5, 3))
    path = write_force_log(tmp_path / "force.csv", np.arange(5) * 0.01, force)
    assert np.allclose(read_force_log(path).force_n, np.linalg.norm(force, axis=1), atol=1e-3)
    repeat_column(path, 1, "500")
    with pytest.raises(RecordingError) as caught:
        read_force_log(path)
    assert str(caught.value) == (f"the header (line 1) of force log {path} names fx_n twice, in columns 2 and 5; each "
                                 "column must be named once")


def poses(n: int):
    position = np.random.default_rng(5).uniform(-100.0, 100.0, (n, 3))
    return {"Tool": (position, np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)))}


def test_a_plain_take_naming_a_column_twice_is_refused(tmp_path):
    path = write_plain_mocap(tmp_path / "take.csv", np.arange(4) * 0.01, poses(4))
    assert read_plain_mocap(path).body("Tool").tracked.all()
    repeat_column(path, 2)
    with pytest.raises(RecordingError) as caught:
        read_plain_mocap(path)
    assert str(caught.value) == (f"the header (line 1) of {path} names x_mm twice, in columns 3 and 10; each column "
                                 "must be named once")


def test_a_motive_rigid_body_axis_given_twice_is_refused(tmp_path):
    path = write_motive_csv(tmp_path / "take.csv", np.arange(4) * 0.01, 100.0, poses(4))
    assert read_motive_csv(path).body("Tool").tracked.all()
    repeat_column(path, 6)   # Position X
    with pytest.raises(RecordingError) as caught:
        read_motive_csv(path)
    assert str(caught.value) == (f"rigid body 'Tool' of {path} has Position X twice, in columns 7 and 10; each of a "
                                 "rigid body's Rotation X, Y, Z, W and Position X, Y, Z must be one column")


# ---- datasets: frames on their cut ---------------------------------------------------------------

def dataset_csv(path, edit=None):
    """Two cuts of four frames at the middles of equal parts of 60 mm, seeded inputs and outcomes;
    ``edit(cells, cut, frame)`` changes a row's cells before it is written."""
    rng = np.random.default_rng(7)
    rows = []
    for cut in range(2):
        for frame in range(4):
            cells = {"cut_id": f"c{cut}", "frame": frame, "session": "human", "s_mm": (frame + 0.5) * 15.0,
                     "tool_angle_deg": rng.uniform(20, 40), "grain_angle_deg": rng.uniform(0, 180),
                     "force_n": rng.uniform(10, 60), "feed_mm_s": rng.uniform(5, 20), "target_depth_mm": 2.0,
                     "target_length_mm": 60.0, "depth_mm": rng.uniform(1.5, 2.5), "width_mm": rng.uniform(10, 14),
                     "length_mm": 59.0, "tool_damaging": 0, "material_removal": 1}
            if edit:
                edit(cells, cut, frame)
            rows.append([str(cells[name]) for name in CONTRACT_COLUMNS])
    with path.open("w", newline="") as file:
        csv.writer(file, lineterminator="\n").writerows([list(CONTRACT_COLUMNS)] + rows)
    return path


def refused_dataset(path, message):
    with pytest.raises(DatasetError) as caught:
        load_dataset(path)
    assert str(caught.value) == message


def test_a_valid_dataset_reads(tmp_path):
    assert load_dataset(dataset_csv(tmp_path / "d.csv")).n_cuts == 2


def test_s_past_the_commanded_length_is_refused(tmp_path):
    def five_times(cells, cut, frame):
        cells["s_mm"] *= 5
    path = dataset_csv(tmp_path / "d.csv", five_times)
    refused_dataset(path, f"s_mm in row 2 (line 3 of {path}) is 112.5, past the cut's target_length_mm 60.0; it is the "
                          "position along the commanded cut and must be <= its length (relative tolerance "
                          f"{TOLERANCES.cut_constant_rel:g}) (5 more rows break this rule)")


def test_s_at_the_commanded_length_is_valid(tmp_path):
    def last_at_end(cells, cut, frame):
        if frame == 3:
            cells["s_mm"] = 60.0
    assert load_dataset(dataset_csv(tmp_path / "d.csv", last_at_end)).n_cuts == 2


# ---- datasets: labels against the frames ---------------------------------------------------------

def test_tool_damaging_going_back_from_1_to_0_along_a_cut_is_refused(tmp_path):
    def damage_on_frame_1(cells, cut, frame):
        cells["tool_damaging"] = int(cut == 1 and frame == 1)
    path = dataset_csv(tmp_path / "d.csv", damage_on_frame_1)
    refused_dataset(path, f"tool_damaging of cut 'c1' is 1 at frame 1 (row 6) but 0 at the next, frame 2 (row 7) "
                          f"(lines 7 and 8 of {path}); it marks every frame from a stall on, so once 1 it stays 1 "
                          "along a cut")


def test_tool_damaging_from_a_stall_on_is_valid(tmp_path):
    def stalled_at_frame_1(cells, cut, frame):
        cells["tool_damaging"] = int(cut == 1 and frame >= 1)
    assert load_dataset(dataset_csv(tmp_path / "d.csv", stalled_at_frame_1))["tool_damaging"].sum() == 3


def test_no_removal_on_a_frame_carved_3_mm_deep_is_refused(tmp_path):
    def nothing_removed(cells, cut, frame):
        if (cut, frame) == (0, 2):
            cells.update(depth_mm=3.0, width_mm=12.0, material_removal=0)
    path = dataset_csv(tmp_path / "d.csv", nothing_removed)
    deepest = TOLERANCES.removal_depth_mm + UNREMOVED_SCAN_ERROR_MM
    refused_dataset(path, f"depth_mm in row 3 (line 4 of {path}) is 3.0 with material_removal 0; a frame that removed "
                          f"nothing is at most {deepest:g} mm deep as measured (the 0.2 mm below which nothing counts "
                          "as removed, plus 1 mm of a scan's error)")


def test_no_removal_on_a_frame_a_scan_reads_a_little_deep_is_valid(tmp_path):
    def shallow(cells, cut, frame):
        if (cut, frame) == (0, 0):
            cells.update(depth_mm=TOLERANCES.removal_depth_mm + UNREMOVED_SCAN_ERROR_MM, width_mm=4.0,
                         material_removal=0)
    assert load_dataset(dataset_csv(tmp_path / "d.csv", shallow))["material_removal"].sum() == 7


def test_the_scan_allowance_is_over_six_sds_of_the_workshops_scan():
    assert UNREMOVED_SCAN_ERROR_MM > 6 * Photogrammetry().depth_sd_mm


def test_the_workshops_training_data_keeps_every_frame_rule():
    data = default_training_data()   # validated as it is built; the rules hold with room to spare
    removed_nothing = data["material_removal"] == 0
    assert data["depth_mm"][removed_nothing].max() < TOLERANCES.removal_depth_mm + UNREMOVED_SCAN_ERROR_MM / 2
    assert (data["s_mm"] < data["target_length_mm"]).all()


def test_a_mesh_naming_another_file_reads_none(tmp_path):
    """The fourth probe's hang: a GLB buffer uri, or an OBJ mtllib, naming a pipe beside the target blocked
    carve target for ever; a sibling of 3 GiB was read past the size bound."""
    import json as json_module
    import os
    import struct

    from targets.io import load_target
    from targets.errors import TargetError

    os.mkfifo(tmp_path / "fifo.bin")
    document = json_module.dumps({"asset": {"version": "2.0"}, "buffers": [{"uri": "fifo.bin", "byteLength": 36}],
                                  "bufferViews": [{"buffer": 0, "byteLength": 36}],
                                  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
                                                 "min": [0, 0, 0], "max": [1, 1, 0]}],
                                  "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
                                  "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}).encode()
    document += b" " * (-len(document) % 4)
    glb = struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(document)) + struct.pack("<II", len(document), 0x4E4F534A) \
        + document
    (tmp_path / "t.glb").write_bytes(glb)
    with pytest.raises(TargetError, match=r"t.glb refers to another file, 'fifo.bin'; a target mesh must hold its "
                                          r"geometry itself"):
        load_target(tmp_path / "t.glb", pixel_mm=4.0)
    (tmp_path / "t.obj").write_text("mtllib fifo.bin\nv 0 0 0\nv 100 0 0\nv 100 100 0\nv 0 100 0\nf 1 2 3\nf 1 3 4\n")
    load_target(tmp_path / "t.obj", pixel_mm=4.0)   # its materials are skipped, the pipe never opened
