"""The nets as scikit-learn estimators, and ensembles of them.

They follow the estimator contract: ``__init__`` only stores its arguments, ``fit`` validates
and returns ``self``, learned state ends in ``_``, and predicting before fitting raises
scikit-learn's ``NotFittedError``. So ``cross_validate``, ``GroupKFold`` and ``clone`` work on
them unchanged.
"""

import numpy as np
from sklearn.base import BaseEstimator, ClassifierMixin, RegressorMixin, clone
from sklearn.utils.validation import check_array, check_is_fitted, validate_data

from nets.mlp import TrainingSettings, fit_network


class SmoothMLPRegressor(RegressorMixin, BaseEstimator):
    """A smooth MLP regressor with input and output scaling inside the network.

    Parameters
    ----------
    hidden_layer_sizes : tuple of int
    activation : {"tanh", "softplus", "silu"}
    alpha : float
        L2 penalty on the weights.
    max_iter : int
        Full-batch L-BFGS iterations.
    random_state : int

    Attributes
    ----------
    network_ : SmoothMLP
    n_features_in_ : int
    n_outputs_ : int

    Examples
    --------
    >>> import numpy as np
    >>> X = np.linspace(0, 1, 200)[:, None]
    >>> model = SmoothMLPRegressor(hidden_layer_sizes=(8,), max_iter=200).fit(X, np.sin(3 * X[:, 0]))
    >>> bool(np.max(np.abs(model.predict(X) - np.sin(3 * X[:, 0]))) < 0.05)
    True
    """

    def __init__(self, hidden_layer_sizes=(32, 32), activation="tanh", alpha=1e-4, max_iter=400, random_state=0):
        self.hidden_layer_sizes = hidden_layer_sizes
        self.activation = activation
        self.alpha = alpha
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, X, y):
        """Fit on ``X`` (n, n_features) and ``y`` (n,) or (n, n_outputs).

        A NaN in ``y`` is a value not known on that row (an output learned from other frames,
        :class:`nets.features.FeatureSet`): it is left out of the loss. Every output needs a
        known value; an infinite one is refused.
        """
        X = validate_data(self, X, dtype=np.float64)
        y = check_array(y, ensure_2d=False, dtype=np.float64, ensure_all_finite="allow-nan", input_name="y")
        if len(y) != len(X):
            raise ValueError(f"X has {len(X)} rows and y {len(y)}; they must be the same rows")
        Y = y.reshape(len(y), -1)
        if np.isinf(Y).any() or np.isnan(Y).all(axis=0).any():
            raise ValueError("y holds an infinite value or an output with no known value")
        self.n_outputs_ = Y.shape[1]
        self._single_output = y.ndim == 1
        self.network_ = fit_network(X, Y, "mse", _settings(self), self.random_state)
        return self

    def predict(self, X):
        """Predictions, shape (n,) for a single output, else (n, n_outputs)."""
        check_is_fitted(self, "network_")
        X = validate_data(self, X, reset=False, dtype=np.float64)
        out = self.network_.predict_numpy(X)
        return out[:, 0] if self._single_output else out


class SmoothMLPClassifier(ClassifierMixin, BaseEstimator):
    """A smooth MLP with one logit per 0/1 label (binary, or several labels at once).

    ``decision_function`` returns the logits, which the planner's margin constraints use.
    For several labels, ``predict_proba`` returns the probability of each label being 1,
    shape (n, n_labels), as scikit-learn's ``MLPClassifier`` does for multilabel targets.

    Parameters
    ----------
    hidden_layer_sizes, activation, alpha, max_iter, random_state
        As :class:`SmoothMLPRegressor`.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.linspace(-1, 1, 200)[:, None]
    >>> clf = SmoothMLPClassifier(hidden_layer_sizes=(8,), max_iter=100).fit(X, (X[:, 0] > 0.2).astype(int))
    >>> clf.predict(np.array([[-0.5], [0.6]])).tolist()
    [0, 1]
    """

    def __init__(self, hidden_layer_sizes=(32, 32), activation="tanh", alpha=1e-4, max_iter=400, random_state=0):
        self.hidden_layer_sizes = hidden_layer_sizes
        self.activation = activation
        self.alpha = alpha
        self.max_iter = max_iter
        self.random_state = random_state

    def fit(self, X, y):
        X, y = validate_data(self, X, y, multi_output=True, dtype=np.float64)
        Y = y.reshape(len(y), -1).astype(float)
        if not np.isin(Y, (0.0, 1.0)).all():
            raise ValueError("SmoothMLPClassifier needs 0/1 labels")
        self._single_output = y.ndim == 1
        self.classes_ = np.array([0, 1]) if self._single_output else [np.array([0, 1])] * Y.shape[1]
        self.n_outputs_ = Y.shape[1]
        self.network_ = fit_network(X, Y, "logistic", _settings(self), self.random_state)
        return self

    def decision_function(self, X):
        """Logits, shape (n,) for one label, else (n, n_labels)."""
        check_is_fitted(self, "network_")
        X = validate_data(self, X, reset=False, dtype=np.float64)
        logits = self.network_.predict_numpy(X)
        return logits[:, 0] if self._single_output else logits

    def predict_proba(self, X):
        p = _sigmoid(self.decision_function(X))
        return np.column_stack([1.0 - p, p]) if self._single_output else p

    def predict(self, X):
        return (self.decision_function(X) > 0.0).astype(int)


class _Ensemble(BaseEstimator):
    """Members of one estimator fitted from different seeds, for the spread of a prediction."""

    def __init__(self, estimator=None, n_members=3, random_state=0):
        self.estimator = estimator
        self.n_members = n_members
        self.random_state = random_state

    def fit(self, X, y):
        self.members_ = [clone(self.estimator).set_params(random_state=self.random_state + k).fit(X, y)
                         for k in range(self.n_members)]
        self.n_features_in_ = self.members_[0].n_features_in_
        return self

    def _stacked(self, method, X):
        check_is_fitted(self, "members_")
        return np.stack([getattr(member, method)(X) for member in self.members_])


class EnsembleRegressor(RegressorMixin, _Ensemble):
    """An ensemble of regressors; ``predict`` is the members' mean.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.linspace(0, 1, 100)[:, None]
    >>> ens = EnsembleRegressor(SmoothMLPRegressor(hidden_layer_sizes=(4,), max_iter=50), n_members=2).fit(X, X[:, 0])
    >>> ens.predict_members(X).shape, ens.predict_spread(X).shape
    ((2, 100), (100,))
    """

    def predict(self, X):
        return self.predict_members(X).mean(axis=0)

    def predict_members(self, X):
        """Each member's prediction, shape (n_members, n[, n_outputs])."""
        return self._stacked("predict", X)

    def predict_spread(self, X):
        """The members' standard deviation, shaped like ``predict``."""
        return self.predict_members(X).std(axis=0)


class EnsembleClassifier(ClassifierMixin, _Ensemble):
    """An ensemble of classifiers; its logit is the members' mean logit."""

    def fit(self, X, y):
        super().fit(X, y)
        self.classes_ = self.members_[0].classes_
        self._single_output = self.members_[0]._single_output
        return self

    def decision_members(self, X):
        """Each member's logits, shape (n_members, n[, n_labels])."""
        return self._stacked("decision_function", X)

    def decision_function(self, X):
        return self.decision_members(X).mean(axis=0)

    def predict_proba(self, X):
        p = _sigmoid(self.decision_function(X))
        return np.column_stack([1.0 - p, p]) if self._single_output else p

    def predict(self, X):
        return (self.decision_function(X) > 0.0).astype(int)


def _settings(estimator) -> TrainingSettings:
    return TrainingSettings(hidden=tuple(estimator.hidden_layer_sizes), activation=estimator.activation,
                            l2=estimator.alpha, max_iter=estimator.max_iter)


def _sigmoid(z):
    return 1.0 / (1.0 + np.exp(-z))

