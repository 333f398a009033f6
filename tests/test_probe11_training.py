"""Probe 11's findings in training (issue 14): what ``carve train`` trained, scored or left behind without a word.

Each training here is tiny (a few cuts, a few dozen iterations): what is tested is what is refused or said,
not how well the nets learn.
"""

import warnings
from dataclasses import replace

import numpy as np
import pytest

from nets.checkpoints import TrainingCheckpoints, staging_folder
from nets.dataset import CutDataset, save_dataset
from nets.default_bundle import default_training_data
from nets.errors import NetsError
from nets.features import frame_mask
from nets.training import (BUNDLE_RECIPES, check_training_data, designer_recipe, format_scores, repeated_cuts,
                           train_bundle)
from nets.workshop import Workshop, record_session
from cli_refusal import refusal

SMALL = dict(hidden=(6,), max_iter=25, members=2)
SMALL_RECIPES = tuple(replace(recipe, **SMALL) for recipe in BUNDLE_RECIPES)


@pytest.fixture(scope="module")
def robot():
    return record_session("robot-only", Workshop(seed=3), n_cuts=30, frames_per_cut=5, seed=3)


@pytest.fixture(scope="module")
def human():
    # The carver never stalls the tool and always removes material in these 12 cuts, as in the probe's session.
    return record_session("human", Workshop(seed=3), n_cuts=12, frames_per_cut=5, seed=3)


def cuts_of(dataset: CutDataset, kind: str) -> list:
    """The cut_ids whose every frame is of ``kind`` (clean, completed), and the others."""
    kept = set(np.unique(dataset.cut_index[frame_mask(dataset, kind)]))
    ids = dataset.cut_ids
    return [ids[k] for k in sorted(kept)], [ids[k] for k in range(dataset.n_cuts) if k not in kept]


def only(dataset: CutDataset, cut_ids, source: str) -> CutDataset:
    return CutDataset(dataset.select(np.isin(dataset["cut_id"], list(cut_ids))).to_columns(), source=source)


def copies(dataset: CutDataset, cut_id: str, n: int) -> CutDataset:
    """``n`` copies of one cut, under new cut_ids."""
    rows = dataset.select(dataset["cut_id"] == cut_id).to_columns()
    parts = [CutDataset(rows | {"cut_id": np.array([f"copy-{k}"] * len(rows["cut_id"]), dtype=object)},
                        source="copies.csv") for k in range(n)]
    return CutDataset(CutDataset.concat(parts).to_columns(), source="copies.csv")


# --- 1: cuts that repeat another ----------------------------------------------------------------------


def test_cuts_that_repeat_another_are_refused_by_name(robot):
    data = CutDataset(CutDataset.concat([robot, copies(robot, robot.cut_ids[3], 3)]).to_columns(), source="runs.csv")
    original = robot.cut_ids[3]
    assert repeated_cuts(data) == [(original, ("copy-0", "copy-1", "copy-2"))]
    with pytest.raises(NetsError, match=rf"^cuts copy-0, copy-1, copy-2 of runs.csv repeat cut {original} frame for "
                                        r"frame \(the same commands and outcomes\); cross-validation would test the "
                                        r"nets on copies of cuts they were trained on, and overstate them: keep one cut "
                                        r"of each$"):
        train_bundle(data, SMALL_RECIPES, n_folds=2, progress=False)
    # A repeat of a cut of the session itself, under another id and session, is a repeat all the same.
    again = CutDataset(robot.select(robot["cut_id"] == robot.cut_ids[0]).to_columns()
                       | {"cut_id": np.array(["again"] * 5, dtype=object),
                          "session": np.array(["human"] * 5, dtype=object)})
    assert repeated_cuts(CutDataset.concat([robot, again])) == [(robot.cut_ids[0], ("again",))]


def test_one_changed_value_makes_a_cut_its_own(robot):
    columns = copies(robot, robot.cut_ids[3], 2).to_columns()
    columns["depth_mm"] = columns["depth_mm"].copy()
    columns["depth_mm"][-1] = np.nextafter(columns["depth_mm"][-1], 10.0)
    assert repeated_cuts(CutDataset(columns)) == []


def test_the_shipped_bundles_sessions_hold_no_repeats_and_pass_every_check():
    data = default_training_data()
    assert repeated_cuts(data) == []
    check_training_data(data, BUNDLE_RECIPES, n_folds=5, seed=0)   # the shipped bundle's folds and seed


def test_carve_train_refuses_repeated_cuts_in_one_line_and_makes_no_folder(robot, tmp_path, capsys):
    path = save_dataset(copies(robot, robot.cut_ids[3], 12), tmp_path / "ident.csv")
    out = tmp_path / "b_ident"
    line = refusal(["train", "--data", path, "--out", out, "--folds", 2, "--seed", 1], capsys)
    assert line.startswith(f"carve train: cuts copy-1, copy-2, copy-3, copy-4, copy-5 and 6 more of {path} repeat "
                           "cut copy-0 frame for frame")
    assert not out.exists() and not staging_folder(out).exists()


# --- 2: a label that never varies ---------------------------------------------------------------------


def test_a_constant_built_in_label_is_trained_but_not_reported_as_accurate(human, robot):
    assert set(np.unique(human["tool_damaging"])) == {0} and set(np.unique(human["material_removal"])) == {1}
    report = train_bundle(human, SMALL_RECIPES, n_folds=2, seed=1, progress=False)
    scores = report.scores["classifier"]
    assert scores.constant == {"tool_damaging": 0, "material_removal": 1, "success": 1}
    table = format_scores(report.scores)
    for label, value in scores.constant.items():
        row = next(line for line in table.splitlines() if f" {label} " in line and " accuracy " in line)
        assert "%" not in row and f"n/a: always {value}" in row
        assert (f"warning: {label} is {value} on every frame of the 12 cuts the classifier net learns from: it can "
                f"only say {value}; its accuracy is not informative") in table.splitlines()
        assert report.bundle.cv["classification"][label]["constant"] == value
    # A label that varies is scored as before, and carries no such mark.
    varied = train_bundle(robot, SMALL_RECIPES, n_folds=2, seed=1, progress=False)
    assert varied.scores["classifier"].constant == {}
    assert "warning" not in format_scores(varied.scores)
    assert "constant" not in varied.bundle.cv["classification"]["tool_damaging"]


def test_carve_train_prints_the_warning_for_a_constant_label(human, tmp_path, capsys, monkeypatch):
    import nets.training

    monkeypatch.setattr(nets.training, "BUNDLE_RECIPES", SMALL_RECIPES)
    path = save_dataset(human, tmp_path / "h12.csv")
    from planner.cli import main

    assert main(["train", "--data", str(path), "--out", str(tmp_path / "b"), "--folds", "2", "--seed", "1"]) == 0
    out = capsys.readouterr().out
    assert "warning: tool_damaging is 0 on every frame of the 12 cuts the classifier net learns from" in out
    assert "100.0%" not in out.split("inverse")[0].split("classifier")[1]


def test_a_designer_label_that_never_varies_is_refused_before_any_fit(human, tmp_path):
    data = CutDataset(human.to_columns() | {"rough_surface": np.zeros(len(human))}, source="lab0.csv")
    kept = TrainingCheckpoints(tmp_path / ".b.training").open()
    with pytest.raises(NetsError, match=r"^designer label rough_surface is 0 on every frame the designer net learns "
                                        r"from \(the 60 frames of the 12 completed cuts of lab0.csv\): a net trained "
                                        r"on it could only say 0, which steers no plan"):
        train_bundle(data, SMALL_RECIPES + (designer_recipe(["rough_surface"], **SMALL),), n_folds=2,
                     progress=False, checkpoints=kept)
    assert kept.saved == [] and not kept.folder.exists()


# --- 4 and 5: folds against every selection, refused before any fit, and nothing left behind ---------------


def test_too_many_folds_for_a_nets_own_cuts_is_refused_before_any_fit(robot, tmp_path):
    clean, other = cuts_of(robot, "clean")
    completed, stalled = cuts_of(robot, "completed")
    data = only(robot, clean[:2] + stalled[:1], "rec.csv")   # 3 cuts, 2 of them completed (and clean)
    kept = TrainingCheckpoints(tmp_path / ".b.training").open()
    with warnings.catch_warnings():
        warnings.simplefilter("error")   # numpy's "Mean of empty slice" leaked from a fold with no such cut
        with pytest.raises(NetsError, match=(
                rf"^n_folds is 3 but the forward net learns depth_mm, width_mm from the completed cuts \(no frame "
                rf"damaging the tool\) of rec.csv, and only 2 of its 3 cuts are: {clean[0]}, {clean[1]}; every test "
                rf"fold needs at least one whole cut: give at most 2 folds$")):
            train_bundle(data, SMALL_RECIPES, n_folds=3, seed=1, progress=False, checkpoints=kept)
    assert kept.saved == [] and not kept.folder.exists()


def test_a_fold_without_an_outputs_cuts_is_refused_naming_the_fold(robot):
    clean, other = cuts_of(robot, "clean")
    data = only(robot, clean[:3] + other[:6], "runs.csv")
    with pytest.raises(NetsError, match=(
            rf"^fold 1 of the forward net's 3-fold cross-validation \(seed 1\) holds none of the 3 clean cuts "
            rf"\(completed, removing material at every frame\) of runs.csv that it learns length_mm from "
            rf"\({clean[0]}, {clean[1]}, {clean[2]}\), so it cannot score them there; give fewer folds or another "
            rf"seed$")):
        check_training_data(data, SMALL_RECIPES, n_folds=3, seed=1)
    check_training_data(data, SMALL_RECIPES, n_folds=3, seed=0)   # those folds each hold one


def test_carve_train_refuses_the_folds_in_one_line_and_leaves_no_checkpoints(robot, tmp_path, capsys):
    clean, _ = cuts_of(robot, "clean")
    _, stalled = cuts_of(robot, "completed")
    path = save_dataset(only(robot, clean[:2] + stalled[:1], "rec.csv"), tmp_path / "rec.csv")
    out = tmp_path / "b_rec"
    line = refusal(["train", "--data", path, "--out", out, "--folds", 3], capsys)
    assert line.startswith(f"carve train: n_folds is 3 but the forward net learns depth_mm, width_mm from the "
                           f"completed cuts (no frame damaging the tool) of {path}, and only 2 of its 3 cuts are")
    assert not out.exists() and not staging_folder(out).exists()


def test_a_refusal_during_training_discards_its_checkpoints_and_keeps_other_runs(robot, tmp_path):
    folder = tmp_path / ".b.training"
    folder.mkdir()
    (folder / "other-run-fold0.npz").write_bytes(b"kept by an interrupted run of other settings")
    count = []

    def refuse_after_two(name):
        count.append(name)
        if len(count) == 2:
            raise NetsError("refused mid-training")

    kept = TrainingCheckpoints(folder, after_save=refuse_after_two).open()
    with pytest.raises(NetsError, match="refused mid-training"):
        train_bundle(robot, SMALL_RECIPES, n_folds=2, seed=1, progress=False, checkpoints=kept)
    assert len(kept.saved) == 2
    assert sorted(p.name for p in folder.iterdir()) == ["other-run-fold0.npz"]


def test_an_interrupt_keeps_its_checkpoints_to_resume(robot, tmp_path):
    def interrupt(name):
        raise KeyboardInterrupt

    kept = TrainingCheckpoints(tmp_path / ".b.training", after_save=interrupt).open()
    with pytest.raises(KeyboardInterrupt):
        train_bundle(robot, SMALL_RECIPES, n_folds=2, seed=1, progress=False, checkpoints=kept)
    assert kept.kept() == 1
