"""The multilayer perceptron every net is made of, and how it is trained.

Smooth activations only (tanh, softplus, SiLU): the planner embeds these nets in an NLP whose
solver uses second derivatives, which a ReLU does not have. Input and output scaling live
inside the network, so its weights alone say how to evaluate it, in torch or in CasADi.

Training is full-batch L-BFGS with an L2 penalty: the datasets are a few thousand rows, for
which a quasi-Newton method on the whole batch converges in a few hundred iterations and is
deterministic for a given seed.
"""

from dataclasses import dataclass

import numpy as np
import torch

from nets.errors import NetsError

ACTIVATIONS = {
    "tanh": torch.tanh,
    "softplus": torch.nn.functional.softplus,
    "silu": torch.nn.functional.silu,
}


class SmoothMLP(torch.nn.Module):
    """``y = unscale(W_L act(... act(W_1 scale(x) + b_1) ...) + b_L)``.

    Parameters
    ----------
    layer_sizes : sequence of int
        Inputs, hidden widths, outputs, e.g. ``(6, 32, 32, 4)``.
    activation : {"tanh", "softplus", "silu"}
    x_mean, x_scale : ndarray, shape (n_inputs,)
        Inputs are standardised as ``(x - x_mean) / x_scale`` inside the network.
    y_mean, y_scale : ndarray, shape (n_outputs,)
        Outputs are returned as ``y_mean + y_scale * z``.
    """

    def __init__(self, layer_sizes, activation, x_mean, x_scale, y_mean, y_scale):
        super().__init__()
        if activation not in ACTIVATIONS:
            raise NetsError(f"activation {activation!r} is not smooth or not known; use one of "
                            f"{', '.join(ACTIVATIONS)}")
        self.layer_sizes = tuple(int(n) for n in layer_sizes)
        self.activation = activation
        self.layers = torch.nn.ModuleList(torch.nn.Linear(a, b) for a, b in zip(layer_sizes[:-1], layer_sizes[1:]))
        for name, value in (("x_mean", x_mean), ("x_scale", x_scale), ("y_mean", y_mean), ("y_scale", y_scale)):
            self.register_buffer(name, torch.as_tensor(np.asarray(value, dtype=np.float32)))

    def forward(self, x):
        act = ACTIVATIONS[self.activation]
        z = (x - self.x_mean) / self.x_scale
        for layer in self.layers[:-1]:
            z = act(layer(z))
        return self.y_mean + self.y_scale * self.layers[-1](z)

    def weights(self) -> dict:
        """Every parameter and scaling vector as float64 numpy arrays: ``W0, b0, ..., x_mean, ...``.

        ``Wk`` has shape (out, in), as ``y = Wk @ x + bk``.
        """
        out = {}
        for k, layer in enumerate(self.layers):
            out[f"W{k}"] = layer.weight.detach().double().numpy().copy()
            out[f"b{k}"] = layer.bias.detach().double().numpy().copy()
        for name in ("x_mean", "x_scale", "y_mean", "y_scale"):
            out[name] = getattr(self, name).double().numpy().copy()
        return out

    @classmethod
    def from_weights(cls, weights: dict, activation: str) -> "SmoothMLP":
        """Rebuild a network from :meth:`weights` (shapes checked by the caller)."""
        n_layers = sum(1 for key in weights if key.startswith("W"))
        sizes = [weights["W0"].shape[1]] + [weights[f"W{k}"].shape[0] for k in range(n_layers)]
        net = cls(sizes, activation, weights["x_mean"], weights["x_scale"], weights["y_mean"], weights["y_scale"])
        with torch.no_grad():
            for k, layer in enumerate(net.layers):
                layer.weight.copy_(torch.as_tensor(weights[f"W{k}"]))
                layer.bias.copy_(torch.as_tensor(weights[f"b{k}"]))
        return net

    def predict_numpy(self, X: np.ndarray) -> np.ndarray:
        """Outputs for inputs of shape (n, n_inputs), as float64 of shape (n, n_outputs)."""
        with torch.no_grad():
            return self(torch.as_tensor(np.asarray(X, dtype=np.float32))).double().numpy()


@dataclass(frozen=True)
class TrainingSettings:
    """How a network is trained.

    Attributes
    ----------
    hidden : tuple of int
        Widths of the hidden layers.
    activation : str
    l2 : float
        Weight of the mean squared weight in the loss (not on biases).
    max_iter : int
        L-BFGS iterations over the full batch.
    """

    hidden: tuple = (32, 32)
    activation: str = "tanh"
    l2: float = 1e-4
    max_iter: int = 400


def fit_network(X: np.ndarray, Y: np.ndarray, loss: str, settings: TrainingSettings, seed: int) -> SmoothMLP:
    """Train a network on inputs (n, n_in) and targets (n, n_out).

    ``loss`` is ``"mse"`` on standardised targets (regression) or ``"logistic"`` on 0/1
    targets (one logit per column; classification). A NaN target (regression only) is a value
    not known on that row: it is left out of the loss, and each output's mean squared error is
    taken over its own known rows.
    """
    X = np.asarray(X, dtype=np.float64)
    Y = np.asarray(Y, dtype=np.float64)
    known = ~np.isnan(Y)
    x_mean, x_scale = X.mean(axis=0), _nonzero(X.std(axis=0))
    if loss == "mse":
        y_mean, y_scale = np.nanmean(Y, axis=0), _nonzero(np.nanstd(Y, axis=0))
    else:
        y_mean, y_scale = np.zeros(Y.shape[1]), np.ones(Y.shape[1])
    torch.manual_seed(seed)
    net = SmoothMLP((X.shape[1], *settings.hidden, Y.shape[1]), settings.activation, x_mean, x_scale, y_mean, y_scale)
    x = torch.as_tensor(X, dtype=torch.float32)
    target = torch.as_tensor(np.where(known, (Y - y_mean) / y_scale, 0.0), dtype=torch.float32)
    weight = None if known.all() else torch.as_tensor(known / known.sum(axis=0) * len(Y), dtype=torch.float32)
    weights = [layer.weight for layer in net.layers]
    n_weights = sum(w.numel() for w in weights)
    optimiser = torch.optim.LBFGS(net.parameters(), lr=1.0, max_iter=settings.max_iter, history_size=20,
                                  line_search_fn="strong_wolfe", tolerance_grad=1e-9, tolerance_change=0.0)

    def closure():
        optimiser.zero_grad()
        z = (net(x) - net.y_mean) / net.y_scale
        if loss == "mse" and weight is None:
            data_loss = torch.mean((z - target) ** 2)
        elif loss == "mse":
            data_loss = torch.mean(weight * (z - target) ** 2)
        else:
            data_loss = torch.nn.functional.binary_cross_entropy_with_logits(z, target)
        penalty = settings.l2 * sum(torch.sum(w * w) for w in weights) / n_weights
        total = data_loss + penalty
        total.backward()
        return total

    optimiser.step(closure)
    return net


def _nonzero(scale: np.ndarray) -> np.ndarray:
    """A standard deviation safe to divide by: a constant column is left unscaled."""
    return np.where(scale > 1e-12, scale, 1.0)
