"""Trained nets as exact, smooth CasADi functions, for a planner's NLP to embed.

A net is written as dense MX matrix products with every frame of a plan as one column of the
input, so one ``mtimes`` per layer serves all frames. Measured on this project: a 50-frame
NLP solved about 7x faster this way than with the net expanded to SX, whose build alone took
about 14 s. The expression is the torch forward pass of :class:`nets.mlp.SmoothMLP`
operation for operation, so an NLP solver with an exact Hessian (IPOPT) gets the net's own
first and second derivatives, not an approximation of them.

This is the only module of ``nets`` that imports CasADi, and no other module of ``nets``
imports it, so the rest of the package works without CasADi installed.
"""

import re

import casadi as ca
import numpy as np

from nets.errors import NetsError
from robot_model.values import whole_number


def _softplus(z):
    # log1p keeps full precision for very negative z, where 1 + exp(z) rounds to 1; exp does
    # not overflow for the |z| < 50 a trained net's pre-activations stay within. torch returns
    # z itself above z = 20, which differs from this by under exp(-20) ~ 2e-9.
    return ca.log1p(ca.exp(z))


def _silu(z):
    return z / (1 + ca.exp(-z))


# The same names as torch's ``nets.mlp.ACTIVATIONS``, each the same function of z; a test
# checks that the two dicts keep the same keys.
ACTIVATIONS = {
    "tanh": ca.tanh,
    "softplus": _softplus,
    "silu": _silu,
}

_SCALINGS = ("x_mean", "x_scale", "y_mean", "y_scale")
_WEIGHT_KEY = re.compile(r"W(\d+)")


def mlp_expression(weights: dict, activation: str, X: ca.MX) -> ca.MX:
    """The net's outputs as an MX expression of its inputs, one frame per column.

    ``z = (X - x_mean) / x_scale``, then ``z = act(Wk @ z + bk)`` for every hidden layer, a
    linear last layer, and ``y_mean + y_scale * z``: the forward pass of
    :class:`nets.mlp.SmoothMLP`.

    Parameters
    ----------
    weights : dict of ndarray
        As :meth:`nets.mlp.SmoothMLP.weights`: ``W0, b0, ..., W{L-1}, b{L-1}`` with ``Wk`` of
        shape (out, in) and ``bk`` of shape (out,), and ``x_mean, x_scale`` of shape
        (n_inputs,), ``y_mean, y_scale`` of shape (n_outputs,).
    activation : {"tanh", "softplus", "silu"}
    X : casadi.MX, shape (n_inputs, N)
        N frames as columns.

    Returns
    -------
    casadi.MX, shape (n_outputs, N)

    Raises
    ------
    NetsError
        An unknown activation, a missing key, shapes that do not chain, or an ``X`` with a
        number of rows other than n_inputs.
    """
    act = _activation(activation)
    n_layers = _check_weights(weights)
    n_inputs = weights["W0"].shape[1]
    if X.shape[0] != n_inputs:
        raise NetsError(f"X has shape {X.shape}; expected ({n_inputs}, N): one column of "
                        f"{n_inputs} inputs per frame")
    n_columns = X.shape[1]

    def columns(vector):
        # Explicit repmat rather than CasADi's implicit broadcasting, which older CasADi
        # versions (the package does not pin one) refuse.
        return ca.repmat(ca.DM(vector), 1, n_columns)

    z = (X - columns(weights["x_mean"])) / columns(weights["x_scale"])
    for k in range(n_layers):
        z = ca.mtimes(ca.DM(weights[f"W{k}"]), z) + columns(weights[f"b{k}"])
        if k < n_layers - 1:
            z = act(z)
    return columns(weights["y_mean"]) + columns(weights["y_scale"]) * z


def mlp_function(weights: dict, activation: str, n_columns: int, name: str = "mlp") -> ca.Function:
    """The net as a ``casadi.Function`` of ``n_columns`` frames at once.

    Parameters
    ----------
    weights : dict of ndarray
        As :meth:`nets.mlp.SmoothMLP.weights` (see :func:`mlp_expression`).
    activation : {"tanh", "softplus", "silu"}
    n_columns : int
        Frames per call, >= 1.
    name : str
        The Function's name.

    Returns
    -------
    casadi.Function
        Input ``x``, shape (n_inputs, n_columns); output ``y``, shape (n_outputs, n_columns).

    Raises
    ------
    NetsError
        As :func:`mlp_expression`, or ``n_columns`` < 1.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from nets.mlp import SmoothMLP
    >>> _ = torch.manual_seed(0)
    >>> net = SmoothMLP((3, 8, 2), "tanh", np.zeros(3), np.ones(3), np.zeros(2), np.ones(2))
    >>> f = mlp_function(net.weights(), "tanh", n_columns=5)
    >>> f
    Function(mlp:(x[3x5])->(y[2x5]) MXFunction)
    >>> x = np.random.default_rng(0).normal(size=(3, 5))
    >>> y_torch = net.double()(torch.as_tensor(x.T)).detach().numpy().T
    >>> bool(np.allclose(f(x).full(), y_torch, rtol=1e-12, atol=0.0))
    True
    """
    _activation(activation)
    _check_weights(weights)
    X = ca.MX.sym("x", weights["W0"].shape[1], _checked_columns(n_columns))
    return ca.Function(name, [X], [mlp_expression(weights, activation, X)], ["x"], ["y"])


def ensemble_function(members: list, activation: str, n_columns: int, name: str = "ensemble") -> ca.Function:
    """An ensemble of nets of one shape as a ``casadi.Function``: their mean and each member.

    Parameters
    ----------
    members : list of dict of ndarray
        Each as :meth:`nets.mlp.SmoothMLP.weights`, all with the same keys and shapes.
    activation : {"tanh", "softplus", "silu"}
    n_columns : int
        Frames per call, >= 1.
    name : str
        The Function's name.

    Returns
    -------
    casadi.Function
        Input ``x``, shape (n_inputs, n_columns). Outputs ``mean``, shape
        (n_outputs, n_columns), the members' mean; and ``members``, shape
        (n_members * n_outputs, n_columns): member 0's outputs in rows 0 to n_outputs - 1,
        then member 1's, and so on.

    Raises
    ------
    NetsError
        No members, members of different keys or shapes, or as :func:`mlp_function`.

    Examples
    --------
    >>> import numpy as np, torch
    >>> from nets.mlp import SmoothMLP
    >>> nets = []
    >>> for seed in (0, 1):
    ...     _ = torch.manual_seed(seed)
    ...     nets.append(SmoothMLP((3, 8, 2), "silu", np.zeros(3), np.ones(3), np.zeros(2), np.ones(2)))
    >>> f = ensemble_function([net.weights() for net in nets], "silu", n_columns=4)
    >>> f
    Function(ensemble:(x[3x4])->(mean[2x4],members[4x4]) MXFunction)
    """
    _activation(activation)
    if len(members) == 0:
        raise NetsError("the ensemble has no members; it needs at least 1")
    for weights in members:
        _check_weights(weights)
    reference = members[0]
    for index, weights in enumerate(members[1:], start=1):
        if set(weights) != set(reference):
            raise NetsError(f"member {index} has keys {sorted(weights)}; expected member 0's "
                            f"{sorted(reference)}")
        for key in reference:
            found, expected = np.shape(weights[key]), np.shape(reference[key])
            if found != expected:
                raise NetsError(f"member {index}'s {key} has shape {found}; expected {expected}, "
                                f"as member 0's")
    X = ca.MX.sym("x", reference["W0"].shape[1], _checked_columns(n_columns))
    if _same_input_scaling(members):
        stacked = _stacked_expression(members, activation, X)
    else:
        stacked = ca.vertcat(*[mlp_expression(weights, activation, X) for weights in members])
    n_out = reference["y_mean"].shape[0]
    mean = sum(stacked[k * n_out:(k + 1) * n_out, :] for k in range(len(members))) / len(members)
    return ca.Function(name, [X], [mean, stacked], ["x"], ["mean", "members"])


def _same_input_scaling(members):
    first = members[0]
    return all(np.array_equal(w["x_mean"], first["x_mean"]) and np.array_equal(w["x_scale"], first["x_scale"])
               for w in members)


def _stacked_expression(members, activation, X):
    """All members as one wider net: their first layers stacked, later layers block-diagonal.

    Members trained on one dataset share their input scaling, so one scaled input feeds them
    all; each later layer is a sparse block-diagonal matrix, which keeps the flops of separate
    nets while the graph holds a third of the operations (what the solver's evaluation of
    derivatives pays for, per operation).
    """
    act = _activation(activation)
    n = X.shape[1]
    n_layers = _check_weights(members[0])
    first = members[0]
    z = (X - ca.repmat(ca.DM(first["x_mean"]), 1, n)) / ca.repmat(ca.DM(first["x_scale"]), 1, n)
    for k in range(n_layers):
        if k == 0:
            W = ca.DM(np.vstack([w["W0"] for w in members]))
        else:
            W = ca.diagcat(*[ca.DM(w[f"W{k}"]) for w in members])
        b = ca.DM(np.concatenate([w[f"b{k}"] for w in members]))
        z = ca.mtimes(W, z) + ca.repmat(b, 1, n)
        if k < n_layers - 1:
            z = act(z)
    y_mean = ca.DM(np.concatenate([w["y_mean"] for w in members]))
    y_scale = ca.DM(np.concatenate([w["y_scale"] for w in members]))
    return ca.repmat(y_mean, 1, n) + ca.repmat(y_scale, 1, n) * z


def _activation(activation):
    if activation not in ACTIVATIONS:
        raise NetsError(f"activation {activation!r} is not known to the CasADi export; use one of "
                        f"{', '.join(ACTIVATIONS)}")
    return ACTIVATIONS[activation]


MAX_COLUMNS = 100_000
"""The most frames (columns) a net or domain is exported for. The planner's largest stroke problem is 64
frames (planner.strategies.FRAME_BUCKETS, checked against this by a test); measured on the default bundle's
forward net (2026-12-25), 100,000 columns took 1.3 s to build and 0.4 GB to evaluate, growing in proportion,
so 10**9 asked CasADi for hundreds of GB and failed inside it with std::bad_alloc."""


def _checked_columns(n_columns):
    n = whole_number(n_columns, "n_columns", NetsError, f"a whole number from 1 to {MAX_COLUMNS:,}")
    if n < 1:
        raise NetsError(f"n_columns is {n}; it must be >= 1 (one column per frame)")
    if n > MAX_COLUMNS:
        raise NetsError(f"n_columns is {n:,}; it must be at most {MAX_COLUMNS:,} (nets.casadi_export.MAX_COLUMNS): "
                        "one column per frame, and the planner's stroke problems are of tens of frames")
    return n


def _check_weights(weights):
    """The number of layers of a weights dict whose keys are all there and whose shapes chain."""
    indices = sorted(int(m.group(1)) for key in weights if (m := _WEIGHT_KEY.fullmatch(str(key))))
    n_layers = indices[-1] + 1 if indices else 1
    required = [f"{kind}{k}" for k in range(n_layers) for kind in "Wb"] + list(_SCALINGS)
    for key in required:
        if key not in weights:
            raise NetsError(f"weights lack key {key!r}; a net of {n_layers} layer(s) needs "
                            f"W0..W{n_layers - 1}, b0..b{n_layers - 1} and {', '.join(_SCALINGS)}")
    rows = None
    for k in range(n_layers):
        W, b = np.shape(weights[f"W{k}"]), np.shape(weights[f"b{k}"])
        if len(W) != 2 or (rows is not None and W[1] != rows):
            expected = f"(out, {rows})" if rows is not None else "(out, in)"
            raise NetsError(f"W{k} has shape {W}; expected {expected}"
                            + (f" to take the {rows} outputs of W{k - 1}" if rows is not None else ""))
        if b != (W[0],):
            raise NetsError(f"b{k} has shape {b}; expected ({W[0]},) to match the rows of W{k}")
        rows = W[0]
    n_inputs, n_outputs = np.shape(weights["W0"])[1], rows
    for key, n, side in (("x_mean", n_inputs, "columns of W0"), ("x_scale", n_inputs, "columns of W0"),
                         ("y_mean", n_outputs, f"rows of W{n_layers - 1}"),
                         ("y_scale", n_outputs, f"rows of W{n_layers - 1}")):
        if np.shape(weights[key]) != (n,):
            raise NetsError(f"{key} has shape {np.shape(weights[key])}; expected ({n},) to match the {side}")
    for key in required:
        values = np.asarray(weights[key], dtype=np.float64)
        if not np.isfinite(values).all():
            where = np.argwhere(~np.isfinite(values))[0]
            raise NetsError(f"{key}[{', '.join(map(str, where))}] is {values[tuple(where)]}; it must be finite")
    zero = np.flatnonzero(np.asarray(weights["x_scale"]) == 0.0)
    if zero.size:
        raise NetsError(f"x_scale[{zero[0]}] is 0.0; it must be nonzero (inputs are divided by it)")
    return n_layers


def domain_function(domain, n_columns: int, name: str = "domain") -> ca.Function:
    """A domain of validity as smooth constraint functions of ``n_columns`` frames.

    Parameters
    ----------
    domain : nets.domain.DomainOfValidity
    n_columns : int
        Frames per call, >= 1.

    Returns
    -------
    casadi.Function
        Input ``x``, shape (n_inputs, n_columns). Outputs ``below_high`` and ``above_low``
        (n_inputs x n_columns: ``high - x`` and ``x - low``, each >= 0 inside the box) and
        ``density_margin`` (1 x n_columns: log density minus its threshold, >= 0 where the
        training data was dense enough). The log density is a log-sum-exp over the kernel
        centres, smooth everywhere.
    """
    n = _checked_columns(n_columns)
    d = len(domain.columns)
    X = ca.MX.sym("x", d, n)
    Z = (X - ca.repmat(ca.DM(domain.mean), 1, n)) / ca.repmat(ca.DM(domain.scale), 1, n)
    centres = ca.DM(domain.centres)                                     # (m, d)
    # |z - c|^2 = |z|^2 - 2 c.z + |c|^2, for all centres and frames in two matrix products.
    squared = (ca.repmat(ca.sum1(Z * Z), centres.shape[0], 1) - 2 * ca.mtimes(centres, Z)
               + ca.repmat(ca.DM(np.sum(domain.centres**2, axis=1)), 1, n))
    exponent = -0.5 * squared / domain.bandwidth**2
    log_density = ca.log(ca.sum1(ca.exp(exponent)) / centres.shape[0])
    below_high = ca.repmat(ca.DM(domain.high), 1, n) - X
    above_low = X - ca.repmat(ca.DM(domain.low), 1, n)
    return ca.Function(name, [X], [below_high, above_low, log_density - domain.log_density_threshold],
                       ["x"], ["below_high", "above_low", "density_margin"])
