"""What probe 13 left (issue 14): an option given twice, frames numbered from 1, a species in two cases,
GLB indices of floats, binary PLY faces of two corners, and a board placed inside the robot's base."""

import json
import struct

import numpy as np
import pytest

from cli_refusal import refusal
from nets.dataset import CutDataset, load_dataset
from nets.errors import DatasetError
from planner.api import plan_target
from planner.cli import main
from planner.errors import PlannerError
from planner.reachability import RobotCell
from robot_model import Robot, WorkObject
from robot_model.workobject import BASE_RADIUS_MM, board_over_base
from targets.errors import TargetError
from targets.io import load_target
from targets.patterns import pattern


@pytest.mark.parametrize("argv, option", [
    (["plan", "--target", "pattern:waves", "--pixel-mm", "2", "--pixel-mm", "20", "--out", "p.json"], "--pixel-mm"),
    (["plan", "--target", "pattern:waves", "--pixel-mm=4", "--pixel-mm", "4", "--out", "p.json"], "--pixel-mm"),
    (["target", "pattern:waves", "--invert", "--invert", "--out", "t.npy"], "--invert"),
    (["workshop", "--session", "human", "--session", "robot", "--out", "d.csv"], "--session"),
])
def test_an_option_given_twice_is_refused_by_its_name(argv, option, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(SystemExit) as stopped:
        main(argv)
    assert stopped.value.code == 2
    message = capsys.readouterr().err
    assert len(message.splitlines()) == 1 and f"{option} given twice: give it once" in message
    assert list(tmp_path.iterdir()) == []


def test_options_given_once_parse_again_in_one_process(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)   # the parser is built anew, but its "given" marks must not outlive a parse
    for _ in range(2):
        assert "--pixel-mm given twice" not in refusal(["plan", "--target", "pattern:nosuch", "--pixel-mm", "4",
                                                         "--out", "p.json"], capsys)


@pytest.fixture(scope="module")
def session_csv(tmp_path_factory):
    path = tmp_path_factory.mktemp("probe13") / "base.csv"
    assert main(["workshop", "--session", "human", "--cuts", "3", "--seed", "0", "--out", str(path)]) == 0
    return path


def _edited(path, tmp_path, edit):
    columns = load_dataset(path).to_columns()
    columns = {name: np.array(values, dtype=object if values.dtype == object else values.dtype)
               for name, values in columns.items()}
    edit(columns)
    return CutDataset(columns, source=str(tmp_path / "edited.csv"))


def test_a_dataset_whose_every_cut_starts_at_frame_1_is_refused(session_csv, tmp_path):
    with pytest.raises(DatasetError, match=r"no cut of .* has a frame 0: the smallest frame is 1 \(row \d+, cut "
                                           r"'human-\d+'\); contract 1 numbers the frames of a cut from 0"):
        _edited(session_csv, tmp_path, lambda c: c.update(frame=c["frame"] + 1))


def test_one_cut_that_lost_its_first_frame_is_taken(session_csv, tmp_path):
    def drop_first_frame_of_one_cut(columns):
        keep = ~((columns["cut_id"] == columns["cut_id"][0]) & (columns["frame"] == 0))
        for name in columns:
            columns[name] = columns[name][keep]

    assert len(_edited(session_csv, tmp_path, drop_first_frame_of_one_cut)) == len(load_dataset(session_csv)) - 1


def test_a_species_spelled_in_two_cases_is_refused_and_one_spelling_is_free_text(session_csv, tmp_path):
    def capitalise_one_cut(columns):
        last = columns["cut_id"] == columns["cut_id"][-1]
        columns["species"][last] = "Lime"

    with pytest.raises(DatasetError, match=r"species in rows 1 and \d+ .* is 'lime' and 'Lime': one name in two "
                                           r"cases, which would be counted as two"):
        _edited(session_csv, tmp_path, capitalise_one_cut)
    assert len(_edited(session_csv, tmp_path, lambda c: c["species"].fill("Quercus robur"))) > 0


def _glb_with_index_type(source, path, component_type):
    data = source.read_bytes()
    json_bytes = struct.unpack("<I", data[12:16])[0]
    document = json.loads(data[20:20 + json_bytes])
    document["accessors"][document["meshes"][0]["primitives"][0]["indices"]]["componentType"] = component_type
    text = json.dumps(document).encode()
    text += b" " * (-len(text) % 4)
    rest = data[20 + json_bytes:]
    path.write_bytes(data[:8] + struct.pack("<II", 20 + len(text) + len(rest), len(text)) + b"JSON" + text + rest)
    return path


def test_glb_indices_of_floats_are_named_as_such(tmp_path, capsys):
    source = tmp_path / "t.glb"
    assert main(["target", "pattern:waves", "--pixel-mm", "10", "--out", str(source)]) == 0
    assert load_target(_glb_with_index_type(source, tmp_path / "uint.glb", 5125), pixel_mm=10.0).depth_mm.max() > 1
    with pytest.raises(TargetError, match=r"the indices of mesh 0 primitive 0 of .* \(accessor \d+\) are of "
                                          r"componentType 5126 and type SCALAR; glTF 2.0 indices are SCALAR of"):
        load_target(_glb_with_index_type(source, tmp_path / "float.glb", 5126), pixel_mm=10.0)


def _binary_ply(path, faces, order="<", form="binary_little_endian"):
    vertices = [(0, 0, 0), (100, 0, -2), (100, 80, -2), (0, 80, -1)]
    header = (f"ply\nformat {form} 1.0\nelement vertex {len(vertices)}\nproperty float x\nproperty float y\n"
              f"property float z\nelement face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
    body = b"".join(struct.pack(f"{order}3f", *v) for v in vertices)
    body += b"".join(struct.pack(f"{order}B{len(f)}i", len(f), *f) for f in faces)
    path.write_bytes(header.encode() + body)
    return path


@pytest.mark.parametrize("order, form", [("<", "binary_little_endian"), (">", "binary_big_endian")])
def test_a_binary_ply_face_of_two_corners_is_named_by_its_index(order, form, tmp_path):
    quads = _binary_ply(tmp_path / "q.ply", [(0, 1, 2, 3)], order, form)
    assert load_target(quads, pixel_mm=4.0).depth_mm.max() > 0.1
    with pytest.raises(TargetError, match=r"face 1 of .* \(a binary PLY\) gives 2 corner\(s\); a face of a mesh "
                                          r"target has 3 or more"):
        load_target(_binary_ply(tmp_path / "t.ply", [(0, 1, 2), (0, 2)], order, form), pixel_mm=4.0)


def test_a_board_over_the_robots_base_is_refused_and_the_default_cell_is_clear():
    assert board_over_base(WorkObject(), 300.0, 200.0) is None
    assert "are the origin's values metres?" in board_over_base(WorkObject((0.94, -0.15, 0.05)), 300.0, 200.0)
    # a yaw of 0 and the board's near edge BASE_RADIUS_MM from the axis: clear; 1 mm nearer: inside
    assert board_over_base(WorkObject((BASE_RADIUS_MM, -100.0, 50.0), 0.0), 300.0, 200.0) is None
    assert "comes 149 mm from joint 1's axis" in board_over_base(
        WorkObject((BASE_RADIUS_MM - 1, -100.0, 50.0), 0.0), 300.0, 200.0)
    # above the shoulder the robot's base is not there
    assert board_over_base(WorkObject((0.0, 0.0, 500.0)), 300.0, 200.0) is None


def test_a_plan_and_a_program_for_a_board_at_the_base_are_refused_before_any_stroke(tmp_path, capsys):
    cell = RobotCell(Robot.load("irb1600-10-1.45"), workobject=WorkObject((0.94, -0.15, 0.05)))
    with pytest.raises(PlannerError, match=r"lies over joint 1's axis, inside the robot"):
        plan_target(pattern("waves", pixel_mm=10.0), planner="boolean", robot=cell)
    plan = tmp_path / "p.json"
    assert main(["plan", "--target", "pattern:waves", "--pixel-mm", "10", "--planner", "boolean",
                 "--out", str(plan)]) == 0
    capsys.readouterr()
    message = refusal(["rapid", plan, "--board-origin-mm", "0.94", "-0.15", "0.05", "--out", tmp_path / "x.mod"],
                      capsys)
    assert "inside the robot" in message and not (tmp_path / "x.mod").exists()
