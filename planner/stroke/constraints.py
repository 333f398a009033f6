"""Constraints of the stroke NLP, each a named object that can be switched, tuned and reported.

Each object turns the symbolic context into rows ``lower <= g <= upper``; padded frames are
masked so that they constrain nothing. After a solve, the rows that do not hold name their
constraint in the result.
"""

from dataclasses import dataclass

import casadi as ca
import numpy as np

from robot_model.gouge import DEFAULT_GOUGE

INF = np.inf


@dataclass(frozen=True)
class Rows:
    """Constraint rows: a (1 x n) CasADi expression with constant bounds of shape (n,)."""

    name: str
    g: ca.MX
    lower: np.ndarray
    upper: np.ndarray


@dataclass(frozen=True)
class ClassifierMargin:
    """Every ensemble member predicts success with a margin and tool damage against it.

    ``success logit >= margin`` and ``damage logit <= -damage_margin`` at every frame, for each
    member: a cut is planned only where all members agree it is safe. The damage label marks every
    frame from a stall on, so its probability at a frame is the chance that the cut has stalled by
    then: a risk per cut, of a broken edge. A margin of 1 logit let cuts through at 21 % (pine wood
    3, simulated: the cut stalled), so the damage margin is 3 logits, a risk of at most 4.7 % per
    member; relaxing a stroke (``margin`` to 0) lowers only the success margin. They are posed as
    ``sigmoid(logit - margin) >= 1/2``, which holds exactly when the logit form does: trained
    classifiers give logits of tens far from their boundary, and in the logit form those steep,
    inactive rows alone kept IPOPT from converging (150 iterations against 9; bench/).
    """

    margin: float = 1.0
    damage_margin: float = 3.0
    enabled: bool = True
    name: str = "classifier_margin"

    def rows(self, c):
        out = []
        half = lambda z: 1.0 / (1.0 + ca.exp(-z)) - 0.5
        for k in range(c.n_members):
            success = c.classifier_members[3 * k + c.labels.index("success"), :]
            damage = c.classifier_members[3 * k + c.labels.index("tool_damaging"), :]
            out.append(Rows(f"{self.name}:success[{k}]", c.mask * half(success - self.margin), np.zeros(c.n),
                            np.full(c.n, INF)))
            out.append(Rows(f"{self.name}:damage[{k}]", c.mask * half(-damage - self.damage_margin), np.zeros(c.n),
                            np.full(c.n, INF)))
        return out


@dataclass(frozen=True)
class ForceMargin:
    """Every forward-net member predicts a cutting force below a share of the gouge's stall force.

    The classifier's margin alone let roughing cuts at 225 N through (P(damage) 0.14, inside a
    margin of 1 logit) on a wood that dives (lime wood 3, bench/bench_woods.py): the stall force
    scatters by 5 % from cut to cut and a diving edge adds force the command does not show, so
    such cuts stalled. The force is a physical quantity the nets predict; a share of the tool's
    limit below it is the carver's own rule (never lean on a gouge near what breaks it).
    """

    force_limit_n: float = DEFAULT_GOUGE.force_limit_n
    share: float = 0.8
    enabled: bool = True
    name: str = "force_margin"

    def rows(self, c):
        ceiling = self.share * self.force_limit_n   # rows in shares of it, so that they are of order one
        return [Rows(f"{self.name}[{k}]", c.mask * (force / ceiling - 1.0), np.full(c.n, -INF), np.zeros(c.n))
                for k, force in enumerate(c.forward_members["force_n"])]


@dataclass(frozen=True)
class DomainDensity:
    """The nets' inputs stay where their training data was dense (the bundle's domain of validity).

    The domain's box bounds the decision variables directly (see :class:`ToolBounds`); this
    adds the kernel-density margin, >= 0 at every frame.
    """

    enabled: bool = True
    name: str = "domain"

    def rows(self, c):
        return [Rows(self.name, c.mask * c.density_margin, np.zeros(c.n), np.full(c.n, INF))]


@dataclass(frozen=True)
class NoOvercut:
    """The predicted depth stays above the stroke's no-overcut limit (with a tolerance)."""

    tolerance_mm: float = 0.1
    enabled: bool = True
    name: str = "no_overcut"

    def rows(self, c):
        return [Rows(self.name, c.mask * (c.depth - c.limit_depth - self.tolerance_mm), np.full(c.n, -INF), np.zeros(c.n))]


@dataclass(frozen=True)
class RateLimits:
    """How much tool angle, commanded depth and feed may change between neighbouring frames."""

    angle_deg: float = 3.0
    depth_mm: float = 0.6
    feed_mm_s: float = 8.0
    enabled: bool = True
    name: str = "rate_limits"

    def rows(self, c):
        n = c.n - 1
        pair = c.mask[:, 1:] * c.mask[:, :-1]
        return [Rows(f"{self.name}:{label}", pair * ca.diff(value, 1, 1), np.full(n, -limit), np.full(n, limit))
                for label, value, limit in (("angle", c.angle, self.angle_deg), ("depth", c.command, self.depth_mm),
                                            ("feed", c.feed, self.feed_mm_s))]


@dataclass(frozen=True)
class DesignerLabelMargin:
    """Every ensemble member of the designer net keeps a designer label off (or on) with a margin.

    For a label to avoid (``avoid=True``, e.g. ``rough_surface``) ``logit <= -margin`` at every
    frame, for each member; for a label wanted (``avoid=False``, e.g. ``crisp_edge``) ``logit >=
    margin``. Posed through the sigmoid, as :class:`ClassifierMargin` is and for the same reason.
    The bundle must have learned the label (``carve train --labels``).
    """

    label: str
    margin: float = 1.0
    avoid: bool = True
    enabled: bool = True

    @property
    def name(self) -> str:
        return f"designer_margin:{self.label}"

    def rows(self, c):
        half = lambda z: 1.0 / (1.0 + ca.exp(-z)) - 0.5
        sign = -1.0 if self.avoid else 1.0
        return [Rows(f"{self.name}[{k}]", c.mask * half(sign * logit - self.margin), np.zeros(c.n), np.full(c.n, INF))
                for k, logit in enumerate(c.designer_member_logits(self.label))]


DEFAULT_CONSTRAINTS = (ClassifierMargin(), ForceMargin(), DomainDensity(), NoOvercut(), RateLimits())
