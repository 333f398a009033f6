"""What a stroke solve returns: never ``None``, always a status and what it found."""

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class StrokeSolution:
    """The result of one stroke NLP.

    Attributes
    ----------
    status : str
        IPOPT's return status, e.g. ``Solve_Succeeded``.
    success : bool
        Solved, and every enabled constraint holds at the solution.
    tool_angle_deg, depth_mm, feed_mm_s : ndarray, shape (n_frames,)
        The commands per frame (depth below the surface the cut meets).
    predicted : dict of str to ndarray
        The nets' predictions at the solution: ``depth_mm``, ``width_mm``, ``length_mm``,
        ``force_n``, and probabilities ``p_success``, ``p_tool_damaging``,
        ``p_material_removal`` (from the ensemble's mean logits), and ``p_<label>`` for every
        designer label the bundle has learned (e.g. ``p_rough_surface``).
    objective_terms : dict of str to float
        Each cost term's weighted value at the solution.
    iterations : int
    solve_time_s : float
    violated : tuple of str
        Names of the constraints that do not hold (within 1e-4) at the returned point.
    active : tuple of str
        Names of the constraints that hold but sit on a bound (within 1e-4) at some frame:
        those that shaped the solution.
    """

    status: str
    success: bool
    tool_angle_deg: np.ndarray
    depth_mm: np.ndarray
    feed_mm_s: np.ndarray
    predicted: dict = field(repr=False)
    objective_terms: dict = field(default_factory=dict)
    iterations: int = 0
    solve_time_s: float = 0.0
    violated: tuple = ()
    active: tuple = ()

    @property
    def objective(self) -> float:
        return float(sum(self.objective_terms.values()))
