"""The bundle that ships with the package: it loads, and retraining it gives the same figures."""

import numpy as np
import pytest

from nets.default_bundle import build_default_bundle, default_training_data, load_default_bundle
from nets.training import same_training_data, training_data_record
from robot_model.tolerances import TOLERANCES


def test_the_shipped_bundle_loads_and_predicts_a_safe_cut():
    bundle = load_default_bundle()
    # A cut the carver would make: 26 deg with the grain, 2 mm, 20 mm/s, mid-way along 100 mm.
    X = np.array([[26.0, 0.0, 20.0, 2.0, 100.0, 50.0]])
    depth, width, length, force = bundle["forward"].predict(X)[0]
    assert 1.7 < depth < 2.7 and 9.0 < width < 16.0 and 90.0 < length < 110.0 and 50.0 < force < 160.0
    damaging, removal, success = bundle["classifier"].predict(X)[0]
    assert damaging < 0 < success and removal > 0
    assert bundle.domain.contains(X)[0]
    # Far too steep and deep: predicted to damage the tool.
    assert bundle["classifier"].predict(np.array([[55.0, 90.0, 40.0, 5.0, 150.0, 100.0]]))[0, 0] > 0


def test_the_shipped_bundle_was_trained_on_the_default_data():
    """The same data within float rounding: numpy's vectorised sin and exp round the last bit differently
    on another CPU, so the bytes' hash alone failed on a clean clone on an AMD EPYC."""
    shipped, regenerated = load_default_bundle().training_data, training_data_record(default_training_data())
    assert same_training_data(shipped, regenerated) == []


def test_only_float_rounding_passes_for_the_same_training_data():
    record = training_data_record(default_training_data())
    rounded, moved = (dict(record, sha256="another CPU's", columns={**record["columns"], "feed_mm_s": [
        record["columns"]["feed_mm_s"][0] * (1 + change), record["columns"]["feed_mm_s"][1]]}) for change in (1e-15, 1e-6))
    assert same_training_data(record, rounded) == []
    assert [line.split(":")[0] for line in same_training_data(record, moved)] == ["feed_mm_s mean"]
    assert same_training_data(record, dict(record, sha256="x", rows=9599))[0] == "rows: 9600 against 9599"
    unsummarised = {key: value for key, value in record.items() if key != "columns"} | {"sha256": "older"}
    assert "no column summary" in same_training_data(record, unsummarised)[-1]


@pytest.mark.slow
def test_retraining_reproduces_the_shipped_cross_validation(tmp_path):
    shipped = load_default_bundle().cv
    retrained = build_default_bundle(tmp_path / "default", progress=False).bundle.cv
    assert retrained["folds"] == shipped["folds"] == 5
    for group in ("regression", "inverse"):
        for name, figures in shipped[group].items():
            assert retrained[group][name]["mae"] == pytest.approx(figures["mae"], rel=TOLERANCES.retrain_mae_relative), name
    for name, figures in shipped["classification"].items():
        assert retrained["classification"][name]["accuracy"] == pytest.approx(figures["accuracy"],
                                                                              abs=TOLERANCES.retrain_accuracy), name
