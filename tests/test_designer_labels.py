"""Designer labels (paper section 3.2): simulated on the workshop, validated, trained, bundled, exported."""

import json
import subprocess
import sys
from dataclasses import replace

import numpy as np
import pytest
import torch

from nets.bundle import ModelBundle
from nets.dataset import CutDataset, grouped_kfold, save_dataset
from nets.default_bundle import load_default_bundle
from nets.errors import DatasetError, NetsError
from nets.features import designer_features
from nets.mlp import SmoothMLP
from nets.training import BUNDLE_RECIPES, designer_recipe, train_bundle
from nets.workshop import FrameCommands, Workshop, record_session
from nets.workshop.designer_labels import RoughSurface, simulated_designer_label
from nets.workshop.species import SPECIES
from robot_model.files import file_sha256

LABELS = ("rough_surface",)
SMALL = dict(hidden=(6,), max_iter=25, members=2)


@pytest.fixture(scope="module")
def labelled():
    workshop = Workshop(seed=2)
    return CutDataset.concat([
        record_session("human", workshop, n_cuts=15, frames_per_cut=6, seed=2, designer_labels=LABELS),
        record_session("robot-only", workshop, n_cuts=40, frames_per_cut=6, seed=2, designer_labels=LABELS)])


@pytest.fixture(scope="module")
def trained(labelled, tmp_path_factory):
    recipes = tuple(replace(r, **SMALL) for r in BUNDLE_RECIPES) + (designer_recipe(LABELS, **SMALL),)
    report = train_bundle(labelled, recipes, n_folds=3, seed=2, progress=False)
    return report, report.bundle.save(tmp_path_factory.mktemp("bundles") / "designer")


def constant_cuts(grain_angle_deg, n_cuts=30, **commands):
    settings = dict(tool_angle_deg=25.0, feed_mm_s=20.0, target_depth_mm=2.0, target_length_mm=80.0) | commands
    return FrameCommands.constant_cuts(n_cuts=n_cuts, frames_per_cut=10, grain_angle_deg=grain_angle_deg, **settings)


def test_the_simulated_roughness_follows_the_tear_out_physics():
    workshop, rough = Workshop(seed=0), RoughSurface()
    rate = lambda grain, **commands: rough.label(workshop.carve(constant_cuts(grain, **commands))).mean()
    # With the grain the fibres run out of the surface: tear-out is zero, so nothing is ever rough.
    assert rate(0.0) == 0.0 and rate(60.0) == 0.0
    # Against the grain a 2 mm cut at 65 deg rake tears 0.35 * 65/60 * 2 mm = 0.76 mm on average (gamma
    # scatter of mean 1, SD 0.71): well over the 0.3 mm threshold on most frames.
    assert rate(180.0) > 0.6
    # Less rake and a shallower cut tear less (t is proportional to rake, the torn depth to the depth).
    assert rate(180.0, tool_angle_deg=45.0) < rate(180.0) and rate(180.0, target_depth_mm=0.8) < rate(180.0)


def test_the_label_is_the_torn_depth_against_its_threshold():
    commands = constant_cuts(150.0, n_cuts=10)
    outcomes = Workshop(seed=1).carve(commands)
    # Oracle: the same wood without tear-out carves exactly the edge's path (tear-out changes neither
    # the edge's depth nor the force, so not where a cut stalls); the difference is what was torn.
    untorn = Workshop(species=replace(SPECIES["lime"], tearout_propensity=0.0), seed=1).carve(commands)
    np.testing.assert_allclose(outcomes.tearout_depth_mm, outcomes.depth_mm - untorn.depth_mm, rtol=0.0, atol=1e-12)
    assert untorn.tearout_depth_mm.max() == 0.0 and outcomes.tearout_depth_mm.max() > 0.3
    expected = outcomes.material_removal & (outcomes.depth_mm - untorn.depth_mm > 0.3)
    np.testing.assert_array_equal(RoughSurface().label(outcomes), expected.astype(np.int8))
    assert RoughSurface(torn_depth_mm=10.0).label(outcomes).sum() == 0


def test_sessions_add_the_label_only_when_asked_and_change_nothing_else():
    plain = record_session("robot-only", Workshop(seed=4), n_cuts=12, frames_per_cut=5, seed=4)
    labelled = record_session("robot-only", Workshop(seed=4), n_cuts=12, frames_per_cut=5, seed=4,
                              designer_labels=LABELS)
    assert "rough_surface" not in plain and labelled.extra_columns == plain.extra_columns + LABELS
    for name in plain.column_names:
        np.testing.assert_array_equal(plain[name], labelled[name])
    assert set(np.unique(labelled["rough_surface"])) <= {0.0, 1.0}
    with pytest.raises(NetsError, match="designer label 'crisp' is not one the workshop simulates; it knows: "
                                        "rough_surface"):
        simulated_designer_label("crisp")


@pytest.mark.parametrize("value, shown", [(0.5, "0.5"), (2, "2.0"), ("yes", "'yes'"), (np.nan, "nan")])
def test_a_label_column_that_is_not_0_or_1_is_refused_with_row_and_value(labelled, value, shown):
    # A frame of a stalled cut, which the designer net does not learn from: it is refused all the same,
    # by its row in the data given.
    row = int(np.flatnonzero(labelled["tool_damaging"] == 1)[0])
    columns = labelled.to_columns()
    columns["rough_surface"] = columns["rough_surface"].astype(object)
    columns["rough_surface"][row] = value
    data = CutDataset(columns, source="runs.csv")   # kept as an extra column: valid until asked to learn it
    refusal = rf"^rough_surface in row {row + 1} of runs.csv is {shown}; it must be 0 or 1$"
    with pytest.raises(DatasetError, match=refusal):
        data.label("rough_surface")
    with pytest.raises(DatasetError, match=refusal):
        train_bundle(data, (designer_recipe(LABELS, **SMALL),), n_folds=2, progress=False)


def test_only_extra_columns_can_be_designer_labels(labelled):
    with pytest.raises(DatasetError, match="has no column 'crisp_edge' to train as a label; its extra columns are: "
                                           "species, tool, board, x_mm, y_mm, heading_deg, rough_surface"):
        labelled.label("crisp_edge")
    with pytest.raises(DatasetError, match="'depth_mm' is a contract column .*, not a 0/1 label"):
        labelled.label("depth_mm")
    np.testing.assert_array_equal(labelled.label("tool_damaging"), labelled["tool_damaging"])
    for name in ("success", "tool_damaging", "feed_mm_s"):
        with pytest.raises(NetsError, match=f"designer label '{name}' is a built-in label or a contract column"):
            designer_features([name])
    with pytest.raises(NetsError, match="named 2 times"):
        designer_features(["rough_surface", "rough_surface"])


def test_the_designer_net_is_cross_validated_into_the_manifest(trained, labelled):
    report, path = trained
    manifest = json.loads((path / "manifest.json").read_text())
    scores = report.scores["designer"]
    assert scores.kind == "classification" and scores.outputs == LABELS
    completed = designer_features(LABELS).select(labelled)   # the frames of cuts that did not stall
    assert completed.n_cuts < labelled.n_cuts and not completed["tool_damaging"].any()
    assert scores.n_rows == len(completed) and scores.n_cuts == completed.n_cuts and scores.per_fold.shape == (3, 1)
    entry = manifest["cv"]["classification"]["rough_surface"]
    assert entry == {"accuracy": pytest.approx(scores.per_fold.mean()), "sd": pytest.approx(scores.per_fold.std(ddof=1))}
    # The built-in labels keep their entries, and the classifier net is unchanged by the designer's.
    assert {"tool_damaging", "material_removal", "success"} <= set(manifest["cv"]["classification"])
    assert [c["name"] for c in manifest["nets"]["classifier"]["outputs"]] == ["tool_damaging", "material_removal",
                                                                              "success"]
    # Oracle: refitted fold by fold by hand on the same grouped folds, the accuracy comes out the same.
    recipe = designer_recipe(LABELS, **SMALL)
    X, Y = recipe.features.matrices(completed)
    by_hand = [np.mean(recipe.estimator(2).fit(X[train], Y[train].ravel()).predict(X[test]) == Y[test].ravel())
               for train, test in grouped_kfold(completed, 3, 2)]
    assert entry["accuracy"] == pytest.approx(np.mean(by_hand), abs=1e-12)


def test_the_bundle_round_trip_keeps_the_designer_net(trained, labelled):
    report, path = trained
    manifest = json.loads((path / "manifest.json").read_text())
    entry = manifest["nets"]["designer"]
    assert entry["file"] == "designer.npz" and entry["sha256"] == file_sha256(path / "designer.npz")
    assert entry["kind"] == "classification" and entry["rows"] == "completed"
    assert [(c["name"], c["unit"]) for c in entry["outputs"]] == [("rough_surface", "0/1")]
    assert [c["name"] for c in entry["inputs"]] == list(designer_features(LABELS).inputs)
    loaded = ModelBundle.load(path)
    assert loaded.designer_labels == LABELS and load_default_bundle().designer_labels == ()
    X = designer_features(LABELS).matrices(labelled)[0]
    np.testing.assert_array_equal(loaded["designer"].predict(X), report.bundle["designer"].predict(X))
    # A changed weight file is refused like any other net's.
    (path / "designer.npz").write_bytes((path / "designer.npz").read_bytes()[:-8])
    with pytest.raises(NetsError, match="net 'designer' .* has SHA-256 .*the file was changed or truncated"):
        ModelBundle.load(path)
    report.bundle.save(path)


def test_a_designer_net_must_be_a_classifier(trained, tmp_path):
    report, _ = trained
    path = report.bundle.save(tmp_path / "M")
    manifest = json.loads((path / "manifest.json").read_text())
    manifest["nets"]["designer"]["kind"] = "regression"
    (path / "manifest.json").write_text(json.dumps(manifest))
    with pytest.raises(NetsError, match="net 'designer' .* must be a classification net"):
        ModelBundle.load(path)


def test_the_casadi_export_of_the_designer_net_equals_numpy_and_torch(trained, labelled):
    net = trained[0].bundle["designer"]
    X = designer_features(LABELS).matrices(labelled)[0][:40]
    mean, members = (np.asarray(v) for v in net.to_casadi(40)(X.T))
    np.testing.assert_allclose(mean.T, net.predict(X), rtol=0.0, atol=1e-9)
    np.testing.assert_allclose(members.reshape(len(net.members), 1, 40).transpose(0, 2, 1), net.predict_members(X),
                               rtol=0.0, atol=1e-9)
    for k, weights in enumerate(net.members):
        with torch.no_grad():
            logits = SmoothMLP.from_weights(weights, net.activation).double()(torch.as_tensor(X)).numpy()
        np.testing.assert_allclose(members[k:k + 1].T, logits, rtol=0.0, atol=1e-9)


def carve(*args):
    return subprocess.run([sys.executable, "-m", "planner.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=120)


@pytest.mark.slow
def test_carve_train_refuses_a_label_that_is_not_0_or_1(labelled, tmp_path):
    columns = labelled.to_columns()
    columns["rough_surface"][3] = 0.7
    path = save_dataset(CutDataset(columns), tmp_path / "runs.csv")
    done = carve("train", "--data", path, "--out", tmp_path / "M", "--labels", "rough_surface")
    assert done.returncode != 0 and not (tmp_path / "M").exists()
    assert done.stderr.strip().count("\n") == 0
    assert f"rough_surface in row 4 of {path} is 0.7; it must be 0 or 1" in done.stderr
