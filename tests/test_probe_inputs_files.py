"""Hostile paths (an output that is an input, folders, devices and pipes where files go, files where folders
go): refused in one line naming the path and what it is, before any work, with nothing written."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from nets.dataset_rules import CONTRACT_COLUMNS
from nets.default_bundle import DEFAULT_BUNDLE_DIR
from planner.cli import main
from cli_refusal import refusal

SAMPLE = Path(__file__).parent / "fixtures" / "recording"
RECORDING = ["import-recording", SAMPLE / "take.csv", "--force", SAMPLE / "force.csv", "--pivot", SAMPLE / "pivot.csv",
             "--tool-body", "Gouge", "--board-body", "Board", "--board-axes=x,-z,y", "--board-origin-mm", -70, -15, 45,
             "--board-length-mm", 140, "--board-width-mm", 90]



def listing(folder: Path) -> list:
    return sorted(str(path.relative_to(folder)) for path in folder.rglob("*"))


@pytest.fixture
def target(tmp_path) -> Path:
    path = tmp_path / "t.npy"
    np.save(path, np.zeros((30, 40)))
    return path


def two_cuts(path: Path) -> Path:
    row = "c{cut},{frame},human,{s},26,10,40,12,1.5,60,1.4,10,58,0,1"
    path.write_text("\n".join([",".join(CONTRACT_COLUMNS), *(row.format(cut=k // 3, frame=k % 3, s=5 + 10 * (k % 3))
                                                              for k in range(6))]) + "\n")
    return path


def test_an_output_that_is_the_input_is_refused_by_every_command(tmp_path, target, capsys):
    before = target.read_bytes()
    link = tmp_path / "link.npy"
    link.symlink_to(target)
    plan = tmp_path / "plan.json"
    plan.write_text("{}")
    data = two_cuts(tmp_path / "d.csv")
    commands = {
        "plan": (["plan", "--target", link, "--pixel-mm", 2, "--planner", "boolean", "--workers", 1, "--out", target],
                 f"--out {target} is the input {link} itself"),
        "target": (["target", target, "--pixel-mm", 2, "--out", target],
                   f"--out {target} is the input {target} itself"),
        "rapid": (["rapid", plan, "--out", plan], f"--out {plan} is the input {plan} itself"),
        "reconstruct": (["reconstruct", target, "--pixel-mm", 2, "--out", target],
                        f"--out {target} is the input {target} itself"),
        "import-recording": ([*RECORDING, "--out", SAMPLE / "force.csv"],
                             f"--out {SAMPLE / 'force.csv'} is the input {SAMPLE / 'force.csv'} itself"),
        "workshop": (["workshop", "--session", "robot", "--human", data, "--out", data],
                     f"--out {data} is the input {data} itself"),
    }
    # a plan's --out must end in .json, which no target's name does: that rule refuses the input's name first
    not_json = {"plan", "reconstruct"}
    for command, (argv, said) in commands.items():
        expected = (f"carve {command}: --out {target} names a .npy file; a plan is written as JSON (contract 2): give "
                    "FILE.json" if command in not_json else
                    f"carve {command}: {said}; writing it would replace the input: give another --out")
        assert refusal(argv, capsys, quiet=False) == expected
    assert target.read_bytes() == before and plan.read_text() == "{}"
    part = tmp_path / "carve_2.mod"
    part.write_text("{}")
    assert refusal(["rapid", part, "--out", tmp_path / "carve.mod"], capsys, quiet=False) == (
        f"carve rapid: plan {part} is named as part 2 of the program --out {tmp_path / 'carve.mod'}, which the "
        "writer writes over or removes: give another --out")
    assert part.read_text() == "{}"


def test_a_scan_that_is_a_folder_is_called_a_folder(tmp_path, capsys):
    scan, out = tmp_path / "dir_x.ply", tmp_path / "out.csv"
    scan.mkdir()
    assert refusal([*RECORDING, "--scan", scan, "--out", out], capsys, quiet=False) == (
        f"carve import-recording: scan {scan} is a folder, not a file")
    assert not out.exists()


def test_a_weight_file_linked_to_a_device_is_called_a_device(tmp_path, target, capsys):
    bundle, out = tmp_path / "bnd", tmp_path / "out.json"
    shutil.copytree(DEFAULT_BUNDLE_DIR, bundle)
    (bundle / "forward.npz").unlink()
    (bundle / "forward.npz").symlink_to("/dev/urandom")
    np.save(target, np.full((30, 40), 2.0))   # something to carve: a flat target is refused before the bundle is read
    assert refusal(["plan", "--target", target, "--pixel-mm", 2, "--workers", 1, "--models", bundle, "--out", out],
                   capsys, quiet=False) == (f"carve plan: net 'forward' of bundle {bundle}: weight file {bundle / 'forward.npz'} is "
                               "a character device, not a file; only files are read (their size is checked first)")
    assert not out.exists()


def test_batch_refuses_a_pipe_a_device_and_a_file_for_its_output_by_name(tmp_path, target, capsys):
    folder, out = tmp_path / "tg", tmp_path / "res"
    folder.mkdir()
    options = ["--pixel-mm", 2, "--planner", "boolean", "--workers", 1]
    os.mkfifo(folder / "a.npy")
    assert refusal(["batch", folder, "--out", out, *options], capsys, quiet=False) == (
        f"carve batch: target file {folder / 'a.npy'} is a pipe, not a file; only files are read (their size is "
        "checked first)")
    (folder / "a.npy").unlink()
    (folder / "patterns.txt").symlink_to("/dev/zero")
    assert refusal(["batch", folder, "--out", out, *options], capsys, quiet=False) == (
        f"carve batch: pattern list {folder / 'patterns.txt'} is a character device, not a file; only files are "
        "read (their size is checked first)")
    assert not out.exists()
    (folder / "patterns.txt").unlink()
    shutil.copy(target, folder / "a.npy")
    taken = tmp_path / "o.txt"
    taken.write_text("x")
    assert refusal(["batch", folder, "--out", taken, *options], capsys, quiet=False) == (
        f"carve batch: batch output {taken} is a file, not a folder; give a folder (created if missing)")
    assert taken.read_text() == "x" and listing(folder) == ["a.npy"]


def test_train_checks_its_output_and_folds_before_making_any_folder(tmp_path, capsys):
    data = two_cuts(tmp_path / "d.csv")
    assert refusal(["train", "--data", data, "--folds", 5, "--out", tmp_path / "bout"], capsys, quiet=False) == (
        f"carve train: n_folds is 5 but {data} has only 2 cuts; every test fold needs at least one whole cut")
    taken = tmp_path / "o.txt"
    taken.write_text("x")
    assert refusal(["train", "--data", data, "--folds", 2, "--out", taken], capsys, quiet=False) == (
        f"carve train: cannot write bundle {taken}: it is a file, not a folder; give a folder (created if missing, "
        "replaced whole if a bundle)")
    bundle = tmp_path / "bundle"
    bundle.mkdir()
    (bundle / "manifest.json").write_text(json.dumps({}))
    inside = two_cuts(bundle / "d.csv")
    assert refusal(["train", "--data", inside, "--folds", 2, "--out", bundle], capsys, quiet=False) == (
        f"carve train: --out {bundle} holds the input {inside}; writing the folder would replace it whole: give "
        "another --out")
    assert listing(tmp_path) == ["bundle", "bundle/d.csv", "bundle/manifest.json", "d.csv", "o.txt"]
