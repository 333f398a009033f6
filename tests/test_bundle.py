"""Contract 4: the model bundle on disk, its manifest, and every refusal when loading it."""

import json
import shutil
from dataclasses import replace

import numpy as np
import pytest

from nets.bundle import ModelBundle
from nets.dataset import CutDataset
from nets.errors import NetsError
from nets.training import BUNDLE_RECIPES, train_bundle
from nets.workshop import Workshop, record_session
from robot_model.tolerances import TOLERANCES

SMALL_RECIPES = tuple(replace(r, hidden=(8,), max_iter=40, members=2) for r in BUNDLE_RECIPES)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    workshop = Workshop(seed=1)
    data = CutDataset.concat([record_session("human", workshop, n_cuts=15, frames_per_cut=6, seed=1),
                              record_session("robot-only", workshop, n_cuts=40, frames_per_cut=6, seed=1)])
    report = train_bundle(data, SMALL_RECIPES, n_folds=3, seed=1, progress=False, files=[("data.csv", "ab" * 32)])
    path = report.bundle.save(tmp_path_factory.mktemp("bundles") / "M")
    return report, path, data


@pytest.fixture
def copy(trained, tmp_path):
    target = tmp_path / "M"
    shutil.copytree(trained[1], target)
    return target


def edit_manifest(path, change):
    manifest = json.loads((path / "manifest.json").read_text())
    change(manifest)
    (path / "manifest.json").write_text(json.dumps(manifest))


def test_the_manifest_follows_contract_4(trained):
    _, path, data = trained
    manifest = json.loads((path / "manifest.json").read_text())
    cv = manifest["cv"]
    assert set(cv) == {"folds", "regression", "classification", "inverse"} and cv["folds"] == 3
    assert set(cv["regression"]) == {"depth_mm", "width_mm", "length_mm"}
    assert set(cv["classification"]) == {"tool_damaging", "material_removal", "success"}
    assert set(cv["inverse"]) == {"tool_angle_deg", "target_length_mm"}
    assert set(cv["regression"]["depth_mm"]) == {"mae", "sd"}
    assert set(cv["classification"]["success"]) == {"accuracy", "sd"}
    assert len(manifest["training_data"]["sha256"]) == 64 and manifest["training_data"]["rows"] == len(data)
    assert manifest["training_data"]["files"] == [{"name": "data.csv", "sha256": "ab" * 32}]
    assert {"torch", "numpy", "scikit-learn", "casadi"} <= set(manifest["libraries"])
    forward = manifest["nets"]["forward"]
    assert [c["name"] for c in forward["inputs"]] == ["tool_angle_deg", "grain_angle_deg", "feed_mm_s",
                                                       "target_depth_mm", "target_length_mm", "s_mm"]
    assert [c["unit"] for c in forward["outputs"]] == ["mm", "mm", "mm", "N"]
    assert {"mean", "scale"} <= set(forward["inputs"][0])
    assert len(forward["sha256"]) == 64 and forward["layer_sizes"] == [6, 8, 4]
    assert manifest["domain"]["columns"] == [c["name"] for c in forward["inputs"]]
    assert not any(p.suffix in (".pkl", ".pt", ".pickle") for p in path.iterdir())


def test_a_saved_bundle_predicts_as_it_did(trained):
    report, path, _ = trained
    loaded = ModelBundle.load(path)
    X = np.array([[26.0, 0.0, 20.0, 2.0, 100.0, 50.0], [40.0, 120.0, 30.0, 4.0, 80.0, 10.0]])
    for name in ("forward", "classifier", "inverse"):
        x = X if name != "inverse" else X[:, :5]
        assert np.array_equal(loaded[name].predict(x), report.bundle[name].predict(x))
    assert loaded.cv == report.bundle.cv
    assert np.array_equal(loaded.domain.contains(X), report.bundle.domain.contains(X))


def test_the_exported_casadi_function_matches_the_bundle(trained):
    net = trained[0].bundle["forward"]
    rng = np.random.default_rng(0)
    X = np.column_stack([rng.uniform(20, 40, 50), rng.uniform(0, 180, 50), rng.uniform(5, 50, 50),
                         rng.uniform(0.5, 4, 50), rng.uniform(30, 150, 50), rng.uniform(0, 100, 50)])
    f = net.to_casadi(50)
    mean, members = (out.full() for out in f(X.T))
    np.testing.assert_allclose(mean.T, net.predict(X), rtol=TOLERANCES.export_relative, atol=1e-9)
    np.testing.assert_allclose(members[4:8].T, net.predict_members(X)[1], rtol=TOLERANCES.export_relative,
                               atol=1e-9)


def test_saving_replaces_a_bundle_whole_and_refuses_other_folders(trained, tmp_path):
    bundle = trained[0].bundle
    target = tmp_path / "M"
    bundle.save(target)
    (target / "stale.npz").write_bytes(b"old")
    bundle.save(target)
    assert not (target / "stale.npz").exists()
    assert ModelBundle.load(target).cv == bundle.cv
    other = tmp_path / "photos"
    other.mkdir()
    (other / "cat.jpg").write_bytes(b"meow")
    with pytest.raises(NetsError, match="non-empty folder that is not a model bundle"):
        bundle.save(other)
    with pytest.raises(NetsError, match="does not exist"):
        bundle.save(tmp_path / "no" / "such" / "M")


@pytest.mark.parametrize("damage, message", [
    (lambda p: (p / "manifest.json").unlink(), "has no manifest.json"),
    (lambda p: (p / "manifest.json").write_text("{not json"), "is not valid JSON"),
    (lambda p: edit_manifest(p, lambda m: m.update(version=7)), "has bundle version 7; this release reads version 1"),
    (lambda p: edit_manifest(p, lambda m: m.update(format="something")), "is not a model bundle manifest"),
    (lambda p: (p / "forward.npz").unlink(), "weight file forward.npz is missing"),
    (lambda p: (p / "classifier.npz").write_bytes((p / "classifier.npz").read_bytes()[:-100]),
     "classifier.npz has SHA-256"),
    (lambda p: edit_manifest(p, lambda m: m["nets"]["forward"].update(file="../forward.npz")),
     "it must be a plain file name inside the bundle"),
    (lambda p: edit_manifest(p, lambda m: m["nets"]["forward"].update(layer_sizes=[6, 9, 4])),
     "member 0 W0 has shape (8, 6) (float64); expected (9, 6)"),
    (lambda p: edit_manifest(p, lambda m: m["nets"]["forward"].update(layer_sizes=[5, 8, 4])),
     "layer sizes [5, 8, 4] do not fit 6 inputs and 4 outputs"),
    (lambda p: edit_manifest(p, lambda m: m["nets"]["forward"].update(members=3)), "member 2 has no 'W0'"),
    (lambda p: edit_manifest(p, lambda m: m["nets"]["forward"].update(activation="relu")), "uses activation 'relu'"),
    (lambda p: edit_manifest(p, lambda m: m["nets"]["forward"]["inputs"][0].update(mean=99.0)),
     "the scaling in forward.npz differs from the manifest's"),
    (lambda p: edit_manifest(p, lambda m: m["nets"].pop("classifier")), "has no 'classifier' net"),
    (lambda p: edit_manifest(p, lambda m: m["domain"].update(low=[0.0])), "domain low has shape (1,); expected (6,)"),
    # probe 9, S9: low and high swapped, an empty domain, changed the plan without a word
    (lambda p: edit_manifest(p, lambda m: m["domain"].update(low=[100.0] + m["domain"]["low"][1:],
                                                             high=[10.0] + m["domain"]["high"][1:])),
     "domain column 'tool_angle_deg' has low 100.0 above its high 10.0; low must be <= high, or the domain holds no "
     "input"),
    (lambda p: edit_manifest(p, lambda m: m["domain"]["high"].__setitem__(0, float("inf"))),
     "domain high holds a NaN or infinite value"),
])
def test_a_damaged_bundle_is_refused(copy, damage, message):
    damage(copy)
    with pytest.raises(NetsError) as error:
        ModelBundle.load(copy)
    assert message in str(error.value)


def test_a_net_column_in_another_unit_than_the_planners_is_refused_naming_both(copy):
    # probe 9, S8: tool_angle_deg said to be in rad, weights untouched, was read and fed degrees
    edit_manifest(copy, lambda m: m["nets"]["forward"]["inputs"][0].update(unit="rad"))
    with pytest.raises(NetsError) as error:
        ModelBundle.load(copy)
    assert str(error.value) == (f"net 'forward' of bundle {copy}: inputs 0 (tool_angle_deg) has unit 'rad', but the "
                                "planner reads and gives tool_angle_deg in 'deg' (contract 1's unit); the manifest "
                                "must say 'deg'")


def test_a_weight_file_that_is_not_an_npz_is_refused(copy):
    import hashlib

    (copy / "inverse.npz").write_bytes(b"\x80\x04 not a zip, perhaps a pickle")
    digest = hashlib.sha256((copy / "inverse.npz").read_bytes()).hexdigest()
    edit_manifest(copy, lambda m: m["nets"]["inverse"].update(sha256=digest))
    with pytest.raises(NetsError, match="inverse.npz is not a readable .npz file"):
        ModelBundle.load(copy)


def test_pickled_arrays_are_never_loaded(copy):
    import hashlib

    arrays = dict(np.load(copy / "inverse.npz"))
    arrays["m0_W0"] = np.array([object()], dtype=object)
    np.savez(copy / "inverse.npz", **arrays)
    digest = hashlib.sha256((copy / "inverse.npz").read_bytes()).hexdigest()
    edit_manifest(copy, lambda m: m["nets"]["inverse"].update(sha256=digest))
    with pytest.raises(NetsError, match="inverse.npz is not a readable .npz file"):
        ModelBundle.load(copy)


def test_a_missing_bundle_folder_is_refused(tmp_path):
    with pytest.raises(NetsError, match="does not exist or is not a folder"):
        ModelBundle.load(tmp_path / "nothing")
