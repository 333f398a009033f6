"""Grooves that cross, meet or lie side by side: reported, never silently taken for one cut.

A short "groove" that lies wholly inside a longer one (a lump of torn-out wood across the
floor of a cut against the grain curves like a groove of its own) is no cut: it is set aside.

Crossing grooves are traced as separate cuts (:mod:`planner.reconstruct.chains` joins each
one's valley across the other), but where they cross, the wood shows the deeper of the two,
so neither can be measured there. Grooves whose centre lines come closer than their
half-widths add up to have carved into each other side by side. Both are worth a look by
whoever uses the plan, and both are said in its notes.
"""

import numpy as np
from scipy.spatial import cKDTree

MEETING_MM = 1.0
"""Centre lines closer than this cross or meet (their points are ``sample_mm`` apart)."""


def inside_others(grooves, half_widths_mm, min_outside_mm: float, groups=None, widening: float = 1.5) -> dict:
    """Which grooves lie inside longer ones: ``{index: index of the longer groove it lies in}``.

    A groove lies inside others when less than ``min_outside_mm`` of its centre line is
    outside all of their footprints; a footprint reaches ``widening`` times a groove's typical
    half-width from its centre line, since tear-out widens a groove unevenly along its length.
    Grooves of one group (the parts of one split groove) are never compared.

    Examples
    --------
    >>> import numpy as np
    >>> from planner.reconstruct.grooves import Groove
    >>> long = Groove(np.linspace(0, 100, 201), np.full(201, 50.0), "entry ramp")
    >>> lump = Groove(np.full(37, 40.0), np.linspace(41, 59, 37), "entry ramp")
    >>> crossing = Groove(np.full(121, 70.0), np.linspace(20, 80, 121), "entry ramp")
    >>> inside_others([long, lump, crossing], [6.0, 5.0, 6.0], min_outside_mm=10.0)
    {1: 0}
    """
    groups = list(range(len(grooves))) if groups is None else list(groups)
    points = [np.column_stack([g.x_mm, g.y_mm]) for g in grooves]
    trees = [cKDTree(p) for p in points]
    order = sorted(range(len(grooves)), key=lambda k: -grooves[k].length_mm)
    inside = {}
    for rank, a in enumerate(order):
        covered = np.zeros(len(points[a]), dtype=bool)
        owner = None
        for b in order[:rank]:
            if groups[b] == groups[a]:
                continue
            distance, _ = trees[b].query(points[a])
            within = distance <= widening * half_widths_mm[b]
            if within.any() and owner is None:
                owner = b
            covered |= within
        step = np.r_[np.hypot(*np.diff(points[a], axis=0).T), 0.0]
        if owner is not None and float(step[~covered].sum()) < min_outside_mm:
            inside[a] = owner
    return inside


def groove_overlaps(grooves, half_widths_mm, names, groups=None) -> list:
    """One ``(name, text)`` note per groove for each other groove it crosses, meets or overlaps.

    Parameters
    ----------
    grooves : sequence of Groove
    half_widths_mm : sequence of float
        Each groove's typical half-width at the surface (mm).
    names : sequence of str
        The cut id of each groove.
    groups : sequence, optional
        Grooves of one group (the parts of one split groove) meet by design and are not reported.

    Examples
    --------
    >>> import numpy as np
    >>> from planner.reconstruct.grooves import Groove
    >>> along = Groove(np.linspace(0, 100, 201), np.full(201, 50.0), "entry ramp")
    >>> across = Groove(np.full(201, 40.0), np.linspace(0, 100, 201), "entry ramp")
    >>> groove_overlaps([along, across], [6.0, 6.0], ["a", "b"])[0]
    ('a', 'crosses or meets b at x 40.0 mm, y 50.0 mm')
    """
    groups = list(range(len(grooves))) if groups is None else list(groups)
    points = [np.column_stack([g.x_mm, g.y_mm]) for g in grooves]
    trees = [cKDTree(p) for p in points]
    notes = []
    for a in range(len(grooves)):
        for b in range(a + 1, len(grooves)):
            if groups[a] == groups[b]:
                continue
            reach = half_widths_mm[a] + half_widths_mm[b]
            distance, nearest = trees[b].query(points[a], distance_upper_bound=max(reach, MEETING_MM))
            if not np.isfinite(distance).any():
                continue
            k = int(np.argmin(distance))
            x, y = 0.5 * (points[a][k] + points[b][nearest[k]])
            where = f"at x {x:.1f} mm, y {y:.1f} mm"
            if distance[k] <= MEETING_MM:
                text = "crosses or meets {other} " + where
            else:
                text = (f"overlaps {{other}} side by side {where}: the centre lines come {distance[k]:.1f} mm apart, "
                        f"closer than their half-widths add up to ({reach:.1f} mm)")
            notes += [(names[a], text.format(other=names[b])), (names[b], text.format(other=names[a]))]
    return notes
