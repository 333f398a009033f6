"""Probe 15's findings in targets and nets: a long pattern name echoed whole, a PNG text number of 100,000
digits called "inf", a GLB chunk length past the file blamed on UTF-8, ``pattern`` failing inside numpy on
argument types, and ``to_casadi`` failing inside CasADi on a huge column count."""

import struct

import pytest
from PIL import Image, PngImagePlugin

from nets.casadi_export import MAX_COLUMNS
from nets.default_bundle import load_default_bundle
from nets.errors import NetsError
from planner.strategies import FRAME_BUCKETS
from targets.errors import TargetError
from targets.io import load_target, save_target
from targets.io.png import KEY
from targets.patterns import pattern
from tests.cli_refusal import refusal

LONG = 100_000
SHORT_LINE = 400   # a refusal naming a value shortened, its limit and its reason, on one terminal screen line or so


@pytest.fixture(scope="module")
def groove():
    return pattern("groove", pixel_mm=4.0)


def test_an_unknown_pattern_name_is_shown_shortened():
    with pytest.raises(TargetError, match="is unknown; the built-in patterns are") as raised:
        load_target("pattern:" + "g" * LONG, pixel_mm=4.0)
    assert len(str(raised.value)) < SHORT_LINE and "..." in str(raised.value)


def test_carve_target_refuses_a_long_unknown_pattern_in_a_short_line(tmp_path, capsys):
    # 200 characters: a name a file system would still take as one path component (255 bytes)
    line = refusal(["target", "pattern:" + "g" * 200, "--pixel-mm", "4", "--out", tmp_path / "o.npy"], capsys)
    assert "is unknown" in line and len(line) < SHORT_LINE


@pytest.mark.parametrize("arguments, named", [
    ({"name": 5}, "pattern name is 5, an int"),
    ({"pixel_mm": "4"}, "pixel size (pixel_mm) is '4', a str"),
    ({"depth_mm": "3"}, "pattern depth is '3', a str"),
    ({"depth_mm": float("nan")}, "pattern depth is nan"),
    ({"pixel_mm": float("inf")}, "pixel size (pixel_mm) is inf"),
    ({"board": (300, 200, 40)}, "board is (300, 200, 40), a tuple; it must be a targets.board.Board"),
])
def test_pattern_refuses_arguments_of_the_wrong_type_by_name(arguments, named):
    arguments = {"name": "groove", "pixel_mm": 4.0, **arguments}
    with pytest.raises(TargetError) as raised:
        pattern(**arguments)
    assert named in str(raised.value)


def _png_with_field(groove, tmp_path, name, text):
    written = tmp_path / "t.png"
    save_target(groove, written)
    image = Image.open(written)
    info = PngImagePlugin.PngInfo()
    for key, value in image.text.items():
        info.add_text(key, text if key == KEY + name else value)
    changed = tmp_path / "changed.png"
    image.save(changed, pnginfo=info)
    return changed


@pytest.mark.parametrize("name", ["pixel_mm", "full_scale_depth_mm", "thickness_mm", "grain_direction_deg"])
def test_a_png_number_of_100000_digits_is_named_as_written_not_inf(groove, tmp_path, name):
    path = _png_with_field(groove, tmp_path, name, "4" * LONG)
    with pytest.raises(TargetError) as raised:
        load_target(path)
    message = str(raised.value)
    assert f"{KEY}{name}" in message and f"({LONG} characters), more digits than a double holds" in message
    assert " inf" not in message and len(message) < SHORT_LINE


def test_a_png_field_written_as_inf_is_still_refused_by_its_range(groove, tmp_path):
    with pytest.raises(TargetError, match="pixel size is inf mm"):
        load_target(_png_with_field(groove, tmp_path, "pixel_mm", "inf"))


def _glb(groove, tmp_path):
    path = tmp_path / "t.glb"
    save_target(groove, path)
    return path, path.read_bytes()


def test_a_glb_json_chunk_past_the_file_is_named_by_its_length(groove, tmp_path):
    path, data = _glb(groove, tmp_path)
    path.write_bytes(data[:12] + struct.pack("<I", 10**8) + data[16:])
    with pytest.raises(TargetError) as raised:
        load_target(path, pixel_mm=4.0)
    message = str(raised.value)
    assert "JSON chunk" in message and "100000000 bytes" in message and f"the file is {len(data)} bytes" in message
    assert "UTF-8" not in message


def test_a_glb_bin_chunk_past_the_file_is_named_by_its_length(groove, tmp_path):
    path, data = _glb(groove, tmp_path)
    binary_at = 20 + int.from_bytes(data[12:16], "little")
    path.write_bytes(data[:binary_at] + struct.pack("<I", 10**7) + data[binary_at + 4:])
    with pytest.raises(TargetError, match=rf"the BIN chunk .* 10000000 bytes .* the file is {len(data)} bytes"):
        load_target(path, pixel_mm=4.0)


def test_a_glb_whose_chunks_fit_still_loads(groove, tmp_path):
    path, _ = _glb(groove, tmp_path)
    assert load_target(path, pixel_mm=4.0).shape == groove.shape


@pytest.mark.parametrize("n_columns, named", [
    (10**9, f"at most {MAX_COLUMNS:,}"),
    (MAX_COLUMNS + 1, f"at most {MAX_COLUMNS:,}"),
    (True, "n_columns is True, a bool"),
    ("4", "n_columns is '4', a str"),
    (2.5, "n_columns is 2.5, a float"),
])
def test_to_casadi_refuses_a_column_count_it_cannot_build(n_columns, named):
    with pytest.raises(NetsError) as raised:
        load_default_bundle()["forward"].to_casadi(n_columns)
    assert named in str(raised.value)


def test_the_planners_largest_stroke_problem_is_within_the_export_bound():
    assert FRAME_BUCKETS[-1] <= MAX_COLUMNS
    function = load_default_bundle()["forward"].to_casadi(FRAME_BUCKETS[-1])
    assert function.size2_in(0) == FRAME_BUCKETS[-1]
