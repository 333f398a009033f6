"""Probe 13's mesh targets read as something else: a PLY version that does not exist, faces of two corners
(trimesh drops them without a word) (issue 14)."""

import pytest

from targets.errors import TargetError
from targets.io import load_target

TRIANGLES = ["v 0 0 0", "v 100 0 -2", "v 0 80 -2", "v 100 80 -1"]


def ply(path, version="1.0", faces=("3 0 1 2", "3 1 3 2")):
    vertices = ["0 0 0", "100 0 -2", "0 80 -2", "100 80 -1"]
    header = ["ply", f"format ascii {version}".strip(), f"element vertex {len(vertices)}", "property float x",
              "property float y", "property float z", f"element face {len(faces)}",
              "property list uchar int vertex_indices", "end_header"]
    path.write_text("\n".join(header + vertices + list(faces)) + "\n")
    return path


def test_a_ply_of_the_one_version_is_read(tmp_path):
    assert load_target(ply(tmp_path / "t.ply"), pixel_mm=4.0).depth_mm.max() > 0.1


@pytest.mark.parametrize("version", ["2.0", "", "1.0 extra"])
def test_a_ply_version_other_than_1_0_is_refused(version, tmp_path):
    with pytest.raises(TargetError, match=r"line 2 of .* gives PLY version .*; PLY has version 1.0 alone"):
        load_target(ply(tmp_path / "t.ply", version), pixel_mm=4.0)


def test_a_face_of_two_corners_is_refused_in_a_ply_and_an_obj(tmp_path):
    with pytest.raises(TargetError, match=r"line 15 of .* gives a face 2 corner\(s\); a face of a mesh target has 3"):
        load_target(ply(tmp_path / "t.ply", faces=("3 0 1 2", "2 1 3")), pixel_mm=4.0)
    obj = tmp_path / "t.obj"
    obj.write_text("\n".join(TRIANGLES + ["f 1 2 3", "f 2 4"]) + "\n")
    with pytest.raises(TargetError, match=r"line 6 of .* \('f 2 4'\) gives a face 2 corner\(s\)"):
        load_target(obj, pixel_mm=4.0)
