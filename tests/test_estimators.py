"""The nets as scikit-learn estimators: the contract, ensembles, grouped cross-validation."""

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.model_selection import GroupKFold, cross_validate as sk_cross_validate

from nets.crossval import cross_validate
from nets.dataset import CutDataset, cut_groups
from nets.estimators import EnsembleClassifier, EnsembleRegressor, SmoothMLPClassifier, SmoothMLPRegressor
from nets.features import CLASSIFIER, FORWARD_PLANNING, INVERSE, column_matrix
from nets.mlp import SmoothMLP
from nets.numpy_mlp import numpy_forward
from nets.workshop import Workshop, record_session

SMALL = dict(hidden_layer_sizes=(16,), max_iter=150)


@pytest.fixture(scope="module")
def robot_only():
    return record_session("robot-only", Workshop(seed=0), n_cuts=60, frames_per_cut=8, seed=0)


def smooth_data(n=300, seed=0):
    rng = np.random.default_rng(seed)
    X = rng.uniform(-1, 1, (n, 3))
    Y = np.column_stack([np.sin(2 * X[:, 0]) + X[:, 1], X[:, 2] ** 2 * 10 + 100])
    return X, Y


@pytest.mark.parametrize("kind", [SmoothMLPRegressor, SmoothMLPClassifier])
def test_estimator_contract(kind):
    est = kind(**SMALL, alpha=1e-3)
    assert est.get_params()["alpha"] == 1e-3 and not hasattr(est, "network_")
    with pytest.raises(NotFittedError):
        est.predict(np.zeros((2, 3)))
    X, Y = smooth_data()
    y = Y[:, 0] if kind is SmoothMLPRegressor else (Y[:, 0] > 0).astype(int)
    assert est.fit(X, y) is est
    learned = [name for name in vars(est) if name.endswith("_") and not name.startswith("_")]
    assert {"network_", "n_features_in_", "n_outputs_"} <= set(learned)
    assert clone(est).get_params() == est.get_params()
    with pytest.raises(ValueError):
        est.predict(np.zeros((2, 4)))   # wrong number of features


def test_regressor_learns_a_smooth_function_with_scaling_inside():
    X, Y = smooth_data()
    model = SmoothMLPRegressor(hidden_layer_sizes=(32, 32), max_iter=300).fit(X, Y)
    error = np.abs(model.predict(X) - Y).mean(axis=0)
    assert error[0] < 0.05 and error[1] < 0.3          # the second output is around 100: scaled inside
    assert model.predict(X).shape == (300, 2)
    assert model.predict(X[:5]).shape == (5, 2)


def test_classifier_gives_logits_and_multilabel_probabilities():
    X, Y = smooth_data()
    labels = np.column_stack([X[:, 0] > 0, X[:, 1] + X[:, 2] > 0.5]).astype(int)
    clf = SmoothMLPClassifier(hidden_layer_sizes=(16, 16), max_iter=200).fit(X, labels)
    logits = clf.decision_function(X)
    assert logits.shape == (300, 2)
    assert np.array_equal(clf.predict(X), (logits > 0).astype(int))
    assert np.allclose(clf.predict_proba(X), 1 / (1 + np.exp(-logits)))
    assert (clf.predict(X) == labels).mean() > 0.95
    binary = SmoothMLPClassifier(**SMALL).fit(X, labels[:, 0])
    assert binary.predict_proba(X).shape == (300, 2) and np.allclose(binary.predict_proba(X).sum(axis=1), 1.0)


def test_classifier_refuses_labels_other_than_0_and_1():
    with pytest.raises(ValueError, match="0/1 labels"):
        SmoothMLPClassifier(**SMALL).fit(np.zeros((4, 2)), np.array([0, 1, 2, 1]))


def test_activations_are_smooth_and_relu_is_refused():
    X, Y = smooth_data(100)
    for activation in ("tanh", "softplus", "silu"):
        SmoothMLPRegressor(activation=activation, **SMALL).fit(X, Y[:, 0])
    with pytest.raises(ValueError, match="not smooth or not known"):
        SmoothMLPRegressor(activation="relu", **SMALL).fit(X, Y[:, 0])


def test_numpy_forward_equals_the_torch_network():
    X, Y = smooth_data()
    net = SmoothMLPRegressor(**SMALL).fit(X, Y).network_
    assert np.allclose(numpy_forward(net.weights(), "tanh", X), net.predict_numpy(X), rtol=1e-5, atol=1e-5)
    rebuilt = SmoothMLP.from_weights(net.weights(), "tanh")
    assert np.allclose(rebuilt.predict_numpy(X), net.predict_numpy(X))


def test_training_is_seeded():
    X, Y = smooth_data()
    a = SmoothMLPRegressor(**SMALL, random_state=3).fit(X, Y).predict(X)
    b = SmoothMLPRegressor(**SMALL, random_state=3).fit(X, Y).predict(X)
    c = SmoothMLPRegressor(**SMALL, random_state=4).fit(X, Y).predict(X)
    assert np.array_equal(a, b) and not np.array_equal(a, c)


def test_ensembles_give_a_mean_and_a_spread():
    X, Y = smooth_data()
    ens = EnsembleRegressor(SmoothMLPRegressor(**SMALL), n_members=3).fit(X, Y)
    members = ens.predict_members(X)
    assert members.shape == (3, 300, 2)
    assert np.allclose(ens.predict(X), members.mean(axis=0))
    assert np.all(ens.predict_spread(X) > 0)
    # Far outside the data the members disagree more than inside it.
    assert ens.predict_spread(X * 6).mean() > 3 * ens.predict_spread(X).mean()
    clf = EnsembleClassifier(SmoothMLPClassifier(**SMALL), n_members=2).fit(X, (X[:, 0] > 0).astype(int))
    assert clf.decision_members(X).shape == (2, 300)
    assert np.allclose(clf.decision_function(X), clf.decision_members(X).mean(axis=0))


def test_scikit_learn_cross_validate_works_unchanged(robot_only):
    X = column_matrix(robot_only, CLASSIFIER.inputs)
    y = robot_only.success
    scores = sk_cross_validate(SmoothMLPClassifier(**SMALL), X, y, groups=cut_groups(robot_only),
                               cv=GroupKFold(n_splits=3), scoring="accuracy")
    assert scores["test_score"].shape == (3,) and np.all(scores["test_score"] > 0.6)


def test_grouped_cross_validation_reports_mae_and_accuracy(robot_only):
    reg = cross_validate(SmoothMLPRegressor(**SMALL), FORWARD_PLANNING, robot_only, n_folds=3, progress=False)
    assert reg.per_fold.shape == (3, 4) and reg.kind == "regression"
    assert set(reg.as_contract()) == {"depth_mm", "width_mm", "length_mm", "force_n"}
    assert set(reg.as_contract()["depth_mm"]) == {"mae", "sd"}
    clf = cross_validate(SmoothMLPClassifier(**SMALL), CLASSIFIER, robot_only, n_folds=3, progress=False)
    assert np.all((clf.per_fold >= 0) & (clf.per_fold <= 1))
    assert np.allclose(clf.success_confusion.sum(axis=1), 1.0)
    assert np.allclose(clf.combined_success_confusion.sum(axis=1), 1.0)
    assert set(clf.as_contract()["success"]) == {"accuracy", "sd"}


def test_cross_validation_scores_transfer_to_another_domain(robot_only):
    human = record_session("human", Workshop(seed=0), n_cuts=20, frames_per_cut=8, seed=0)
    scores = cross_validate(SmoothMLPRegressor(**SMALL), FORWARD_PLANNING, human, n_folds=3, progress=False,
                            transfer=robot_only)
    assert scores.transfer_per_fold.shape == (3, 4)
    # A net that only saw the carver's narrow range predicts the wide range worse.
    assert scores.transfer_mean[0] > scores.mean[0]


def test_each_forward_output_is_learned_from_every_frame_it_describes(robot_only):
    rows = FORWARD_PLANNING.select(robot_only)
    _, Y = FORWARD_PLANNING.matrices(rows)
    known = {name: ~np.isnan(Y[:, k]) for k, name in enumerate(FORWARD_PLANNING.outputs)}
    assert known["force_n"].all()                                          # up to each stall
    # the length from clean cuts only, the depth and width also from cuts with frames that carved nothing
    assert np.all(rows["tool_damaging"][known["length_mm"]] == 0) and np.all(rows["material_removal"][known["length_mm"]] == 1)
    assert known["length_mm"].sum() == len(INVERSE.select(robot_only)) < known["depth_mm"].sum() < len(rows)
    assert np.array_equal(known["depth_mm"], known["width_mm"]) and np.all(rows["tool_damaging"][known["depth_mm"]] == 0)
    assert (rows["material_removal"][known["depth_mm"]] == 0).any()
    stalled = rows["tool_damaging"] == 1
    assert stalled.any() and np.bincount(rows.cut_index[stalled]).max() == 1   # the stall frame, none after it
    for cut in np.unique(rows.cut_index[stalled]):
        in_cut = rows.cut_index == cut
        assert rows["s_mm"][in_cut & stalled].max() == rows["s_mm"][in_cut].max()
    # every frame before the stall is kept
    assert stalled.sum() + (rows["tool_damaging"] == 0).sum() == len(rows)
    assert (robot_only["tool_damaging"] == 0).sum() == (rows["tool_damaging"] == 0).sum()


def test_an_unknown_target_is_left_out_of_the_loss():
    X, Y = smooth_data()
    partial = Y.copy()
    partial[X[:, 0] > 0, 1] = np.nan   # the second output known on half the rows only
    model = SmoothMLPRegressor(hidden_layer_sizes=(16, 16), max_iter=300).fit(X, partial)
    error = np.abs(model.predict(X) - Y)
    assert error[:, 0].mean() < 0.05 and error[X[:, 0] <= 0, 1].mean() < 0.1
    with pytest.raises(ValueError, match="infinite value or an output with no known value"):
        SmoothMLPRegressor(**SMALL).fit(X, np.where(X[:, :2] > 2, 0.0, np.nan))


def test_feature_rows_select_whole_cuts(robot_only):
    clean = INVERSE.select(robot_only)
    assert clean.n_cuts < robot_only.n_cuts
    assert np.all(clean["material_removal"] == 1) and np.all(clean["tool_damaging"] == 0)
    geometry_rows = FORWARD_PLANNING.select(robot_only, outputs=("depth_mm", "width_mm", "length_mm"))
    assert np.all(geometry_rows["tool_damaging"] == 0)
    assert CLASSIFIER.select(robot_only) is robot_only
    with pytest.raises(Exception, match="no clean cuts"):
        INVERSE.select(robot_only.select(robot_only["tool_damaging"] == 1))
    assert isinstance(clean, CutDataset)
