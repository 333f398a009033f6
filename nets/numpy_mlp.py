"""A saved network evaluated in numpy, without torch (loading a bundle and planning need no torch).

The weights are :meth:`nets.mlp.SmoothMLP.weights`: input and output scaling inside, so they
alone say how to evaluate the network.
"""

import numpy as np

NUMPY_ACTIVATIONS = {
    "tanh": np.tanh,
    "softplus": lambda z: np.logaddexp(0.0, z),
    "silu": lambda z: z / (1.0 + np.exp(-z)),
}
"""The same activations in numpy, for evaluating a saved network without torch."""


def numpy_forward(weights: dict, activation: str, X: np.ndarray) -> np.ndarray:
    """Evaluate :meth:`SmoothMLP.weights` on inputs of shape (n, n_inputs) in float64."""
    act = NUMPY_ACTIVATIONS[activation]
    n_layers = sum(1 for key in weights if key.startswith("W"))
    z = (np.asarray(X, dtype=float) - weights["x_mean"]) / weights["x_scale"]
    for k in range(n_layers):
        z = z @ weights[f"W{k}"].T + weights[f"b{k}"]
        if k < n_layers - 1:
            z = act(z)
    return weights["y_mean"] + weights["y_scale"] * z
