"""Probe 14's file readers: odd numerals in an OBJ or ASCII PLY target named by line and value (not numpy's
"could not be read to its end"), a GLB accessor running past its view, a scan PLY without y, a mesh corner
deeper than its board, a Motive take with half a pose or a padded number, and a fiducial name with a NUL
(issue 14)."""

import json
import struct

import numpy as np
import pytest

from nets.errors import RecordingError, ScanError
from nets.recordings.fiducials import read_fiducials, write_fiducials
from nets.recordings.motive import read_motive_csv, write_motive_csv
from nets.recordings.scan_mesh import read_scan_mesh
from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.io import load_target
from targets.io import mesh

OBJ = ["v 0 0 0", "v 300 0 0", "v 300 200 0", "v 0 200 0", "v 150 100 -3",
       "f 1 2 5", "f 2 3 5", "f 3 4 5", "f 4 1 5"]
PLY_HEADER = ["ply", "format ascii 1.0", "element vertex 5", "property float x", "property float y",
              "property float z", "element face 4", "property list uchar int vertex_indices", "end_header"]
PLY_DATA = ["0 0 0", "300 0 0", "300 200 0", "0 200 0", "150 100 -3", "3 0 1 4", "3 1 2 4", "3 2 3 4", "3 3 0 4"]


def written(path, lines):
    path.write_bytes(("\n".join(lines) + "\n").encode("utf-8"))
    return path


def with_line(lines, index, text):
    return lines[:index] + [text] + lines[index + 1:]


@pytest.mark.parametrize("value", ["1_50", "\uff11\uff15\uff10", "0x96", "--150", "150\x00", "1.5.0"])
def test_an_obj_vertex_that_is_no_ascii_decimal_is_named_by_its_line(value, tmp_path):
    path = written(tmp_path / "t.obj", with_line(OBJ, 4, f"v {value} 100 -3"))
    with pytest.raises(TargetError, match=r"line 5 of .*t\.obj \('v .* 100 -3'\) holds '.*', which is not an ASCII "
                                          r"decimal number; the numbers of an OBJ 'v' line"):
        load_target(path, pixel_mm=4.0)


@pytest.mark.parametrize("corner", ["4.0", "0x4", "4_0", "--4", "4/x"])
def test_an_obj_face_corner_that_is_no_whole_number_is_named(corner, tmp_path):
    path = written(tmp_path / "t.obj", with_line(OBJ, 8, f"f {corner} 1 5"))
    with pytest.raises(TargetError, match=r"line 9 of .* gives the face corner '.*'; an OBJ corner is v, v/vt, "
                                          "v//vn or v/vt/vn, each a whole number of ASCII digits"):
        load_target(path, pixel_mm=4.0)


@pytest.mark.parametrize("value", ["1.5e2", "150.", "+150", "0150"])
def test_an_obj_of_plain_decimals_is_still_read(value, tmp_path):
    path = written(tmp_path / "t.obj", with_line(OBJ, 4, f"v {value} 100 -3")[:-1] + ["f 4/1/1 1//2 5/3"])
    assert load_target(path, pixel_mm=4.0).depth_mm.max() == pytest.approx(3.0, abs=0.1)


@pytest.mark.parametrize("value", ["1_50", "\uff11\uff15\uff10", "0x96", "150\x00"])
def test_an_ascii_ply_vertex_that_is_no_decimal_is_named(value, tmp_path):
    path = written(tmp_path / "t.ply", PLY_HEADER + with_line(PLY_DATA, 4, f"{value} 100 -3"))
    with pytest.raises(TargetError, match=r"line 14 of .* gives 'x' of a vertex the value '.*'; a PLY float value "
                                          "is an ASCII decimal number"):
        load_target(path, pixel_mm=4.0)


@pytest.mark.parametrize("index", ["3.5", "3.0", "3e0"])
def test_an_ascii_ply_face_index_that_is_no_whole_number_is_named(index, tmp_path):
    """trimesh read 3.5 as vertex 3 without a word."""
    path = written(tmp_path / "t.ply", PLY_HEADER + with_line(PLY_DATA, 8, f"3 {index} 0 4"))
    with pytest.raises(TargetError, match=r"line 18 of .* gives the list 'vertex_indices' of a face the value "
                                          f"'{index}'; a PLY int value is a whole number of ASCII digits"):
        load_target(path, pixel_mm=4.0)


def test_a_good_ascii_ply_is_still_read(tmp_path):
    path = written(tmp_path / "t.ply", PLY_HEADER + with_line(PLY_DATA, 4, "1.5e2 100. -3"))
    assert load_target(path, pixel_mm=4.0).depth_mm.max() == pytest.approx(3.0, abs=0.1)


def _glb_with_accessor_count(tmp_path, count):
    path = tmp_path / "t.glb"
    mesh.write(Heightfield.flat(Board(40.0, 20.0), 4.0), path)
    data = path.read_bytes()
    length = int.from_bytes(data[12:16], "little")
    document = json.loads(data[20:20 + length])
    if count is not None:
        document["accessors"][0]["count"] = count
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)   # a GLB chunk is 4-byte aligned
    rest = data[20 + length:]
    body = struct.pack("<I", len(text)) + b"JSON" + text + rest
    path.write_bytes(b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body)
    return path


def test_a_glb_accessor_past_its_buffer_view_is_named(tmp_path):
    with pytest.raises(TargetError, match=r"accessor 0 of .* gives a count of 1000000000 elements of \d+ bytes from "
                                          r"byte 0 of bufferView \d+, reaching byte \d+, but the view holds \d+ bytes"):
        load_target(_glb_with_accessor_count(tmp_path, 10**9), pixel_mm=4.0)


def test_a_glb_of_honest_accessors_is_still_read(tmp_path):
    path = _glb_with_accessor_count(tmp_path, None)   # None: keep the count trimesh wrote
    assert load_target(path, pixel_mm=4.0).depth_mm.shape == (5, 10)


def test_a_scan_ply_without_y_names_the_missing_properties(tmp_path):
    path = written(tmp_path / "scan.ply", ["ply", "format ascii 1.0", "element vertex 1", "property float x",
                                           "end_header", "0"])
    with pytest.raises(ScanError, match=r"cannot read scan .*scan\.ply as PLY: its vertices lack the properties y, "
                                        r"z \(they have 'x'\); a PLY vertex's position is its properties x, y and z"):
        read_scan_mesh(path)


def _stl_with_corner_z(tmp_path, z_mm, triangle=10):
    """The closed solid of a flat 40 mm board, one corner of one triangle moved (the solid is then open)."""
    path = tmp_path / "t.stl"
    mesh.write(Heightfield.flat(Board(40.0, 20.0), 4.0), path)
    data = bytearray(path.read_bytes())
    at = 84 + 50 * triangle + 12 + 12 * 1 + 8   # header, triangle, its normal, corner 0, then corner 1's z
    data[at:at + 4] = struct.pack("<f", z_mm)
    path.write_bytes(bytes(data))
    return path


def test_a_mesh_corner_deeper_than_the_board_allows_is_refused(tmp_path):
    """Grid sampling missed the spike, and a plan was made for a 40 mm board."""
    with pytest.raises(TargetError, match=r"triangle 10 of .* has a corner at z = -500 mm \(x .* mm, y .* mm\), "
                                          "deeper than the 40 mm board allows: a surface goes at most 38 mm deep"):
        load_target(_stl_with_corner_z(tmp_path, -500.0), pixel_mm=4.0)


def test_a_closed_solid_reaching_its_board_bottom_is_read(tmp_path):
    path = tmp_path / "t.stl"
    mesh.write(Heightfield.flat(Board(40.0, 20.0, 30.0), 4.0), path)
    assert load_target(path, pixel_mm=4.0).board.thickness_mm == pytest.approx(30.0)


def _take(tmp_path):
    rng = np.random.default_rng(14)
    position = rng.uniform(-50.0, 50.0, (4, 3))
    quaternion = np.tile([0.0, 0.0, 0.0, 1.0], (4, 1))
    path = tmp_path / "take.csv"
    write_motive_csv(path, np.arange(4) / 100.0, 100.0, {"Tool": (position, quaternion)})
    return path


def _with_cell(path, line, column, text):
    lines = path.read_text().splitlines()
    cells = lines[line - 1].split(",")
    cells[column - 1] = text
    lines[line - 1] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    return path


def _position_x_column(path):
    lines = path.read_text().splitlines()
    axis_row = next(k for k, line in enumerate(lines) if line.startswith("Frame,"))
    kinds = lines[axis_row - 1].split(",")
    return next(j for j, kind in enumerate(kinds) if kind == "Position") + 1, axis_row + 2


def test_a_motive_frame_with_half_its_pose_empty_is_refused(tmp_path):
    path = _take(tmp_path)
    column, first = _position_x_column(path)
    _with_cell(path, first + 1, column, "")
    with pytest.raises(RecordingError, match=rf"line {first + 1} of .* leaves Position X of rigid body 'Tool' empty "
                                             rf"\(column {column}\) but gives its other pose cells"):
        read_motive_csv(path)


def test_a_motive_frame_with_its_whole_pose_empty_is_a_dropped_frame(tmp_path):
    path = _take(tmp_path)
    column, first = _position_x_column(path)
    for offset in range(-4, 3):   # Rotation X, Y, Z, W then Position X, Y, Z
        _with_cell(path, first + 1, column + offset, "")
    assert read_motive_csv(path).body("Tool").tracked.tolist() == [True, False, True, True]


def test_a_motive_number_padded_with_a_space_is_refused(tmp_path):
    path = _take(tmp_path)
    column, first = _position_x_column(path)
    _with_cell(path, first, column, " -23.7")
    with pytest.raises(RecordingError, match=rf"Position X of rigid body 'Tool' in line {first}, column {column} "
                                             r"of .* is ' -23.7'; a Motive export writes its numbers without spaces"):
        read_motive_csv(path)


@pytest.mark.parametrize("name", ["f\x001", "f\x1b[31m", "f\u202e1"])
def test_a_fiducial_name_that_does_not_print_as_itself_is_refused(name, tmp_path):
    path = write_fiducials(tmp_path / "fiducials.csv", np.eye(3), 2.0 * np.eye(3))
    lines = path.read_text(encoding="utf-8").splitlines()
    lines[2] = name + lines[2][2:]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    with pytest.raises(RecordingError, match=r"name in line 3, column 1 of fiducials file .* is '.*'; it must be "
                                             "text without control or format characters"):
        read_fiducials(path)
    lines[2] = "corner-b" + lines[2][len(name):]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    assert read_fiducials(path)[0].shape == (3, 3)
