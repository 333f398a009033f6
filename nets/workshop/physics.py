"""The cutting mechanics of a gouge in wood: commands in, carved outcomes out.

The equations, their physical reasoning and the sources of every constant are on
docs/workshop.md; the names below follow that page. In short, walking along each cut:

1. Clearance ``c = tool angle - bevel angle``. Below zero the bevel's heel meets the wood
   before the edge and the edge cannot bite; it stays out (no removal).
2. The edge enters from the surface over ``entry = depth / tan(tool angle)``.
3. The bevel steers the edge (carvers raise the handle to go deeper, lower it to come out):
   the edge's depth drifts from the command at ``tan(c - c0)`` per mm of travel, scaled by a
   gain, against the holder pulling it back over a relaxation length. Under the neutral
   clearance ``c0`` the heel lifts the edge out; above it the edge, no longer held up by the
   bevel, is drawn in by the negative thrust force of a high-rake cut and dives. Near upright
   (rake under about 25 deg) the thrust turns positive and pushes the edge out (Woodson 1979).
4. The chip's cross-section is the gouge's circular segment at the edge depth; the cutting
   force is an edge term plus a term in that area (Beršadskij's ``F = p b + k A``), scaled by
   density, growth ring, rake angle, grain direction and feed.
5. Against the grain the wood splits ahead and below the edge (Franz's type I chip): the cut
   comes out deeper and wider than the edge went, and erratically so.
6. Where the force passes the tool's limit, or the wings go under the surface, the cut stalls:
   that frame and every later one is tool-damaging, and nothing after it is carved.
"""

from dataclasses import dataclass

import numpy as np

from nets.workshop.board import WoodState
from nets.workshop.commands import CutLayout, FrameCommands
from nets.workshop.species import Species
from robot_model.gouge import Gouge
from robot_model.tolerances import TOLERANCES


@dataclass(frozen=True)
class CuttingModel:
    """The constants of the cutting mechanics (docs/workshop.md gives each one's basis).

    Attributes
    ----------
    neutral_clearance_deg : float
        ``c0``: clearance at which the bevel neither lifts nor drives the edge; positive
        because the wood under the bevel compresses before it bears.
    dive_gain, lift_gain : float
        How strongly the bevel steers the edge down (clearance above ``c0``) or up (below).
    holder_relaxation_mm : float
        Travel over which the holder pulls a deviated edge back to its commanded depth.
    clearance_scatter_deg : float
        Per-cut standard deviation of the effective clearance (sharpening, surface).
    thrust_reversal_rake_deg, thrust_reversal_width_deg : float
        Rake angle at which the thrust force changes sign (Woodson 1979: between 20 and 30
        deg) and the width of that change.
    rake_coefficient_per_deg : float
        Fractional fall of the specific cutting force per degree of rake angle.
    reference_rake_deg, reference_feed_mm_s : float
        The state at which a species' specific cutting force is given.
    across_grain_factor : float
        Extra specific cutting force cutting straight across the grain (times ``sin^2``).
    against_grain_factor : float
        Extra specific cutting force cutting fully against the grain.
    feed_exponent : float
        Rate sensitivity of wood strength, ``k_c ~ feed^n``.
    tearout_feed_exponent : float
        Faster cuts split less ahead of the edge: ``tear-out ~ feed^-n``.
    tearout_width_ratio : float
        Widening of the groove per unit of relative deepening by tear-out.
    across_grain_widening : float
        Fibres torn at the wings when cutting across the grain (times ``sin^2``).
    friction_force_n : float
        Force of the bevel sliding on the wood while the tool is in contact.
    force_limit_scatter : float
        Per-cut relative scatter of the force at which the cut stalls (edge state, knots).
    wing_margin : float
        Fraction of the wing depth beyond which the wings count as buried.
    exit_break_ratio, exit_tear_ratio : float
        Length the groove runs past the exit point, per mm of depth, when the chip breaks
        off cleanly and extra per unit of tear-out.
    """

    neutral_clearance_deg: float = 3.0
    dive_gain: float = 0.1
    lift_gain: float = 1.5
    holder_relaxation_mm: float = 25.0
    clearance_scatter_deg: float = 0.7
    thrust_reversal_rake_deg: float = 25.0
    thrust_reversal_width_deg: float = 5.0
    rake_coefficient_per_deg: float = 0.01
    reference_rake_deg: float = 60.0
    reference_feed_mm_s: float = 20.0
    across_grain_factor: float = 0.3
    against_grain_factor: float = 0.15
    feed_exponent: float = 0.02
    tearout_feed_exponent: float = 0.15
    tearout_width_ratio: float = 0.6
    across_grain_widening: float = 0.04
    friction_force_n: float = 2.0
    force_limit_scatter: float = 0.05
    wing_margin: float = 0.98
    exit_break_ratio: float = 0.3
    exit_tear_ratio: float = 2.0


@dataclass(frozen=True)
class FrameOutcomes:
    """What the wood does at each frame (true values, before any measurement noise).

    Every array has shape (n_frames,), in the order of the commands.

    Attributes
    ----------
    depth_mm, width_mm : ndarray
        The groove's depth below the surface and width at the surface at the frame (0 where
        nothing is carved).
    force_n : ndarray
        Resultant cutting force at the frame (0 after a stall: the tool has stopped).
    length_mm : ndarray
        Carved length of the frame's whole cut, repeated on each of its frames.
    tool_damaging : ndarray of bool
        The cut has stalled at or before this frame.
    material_removal : ndarray of bool
        The frame was reached and carved deeper than a scan resolves.
    true_grain_angle_deg : ndarray
        The angle to the fibres the edge actually met (the nominal plus the wood's deviation).
    tearout_depth_mm : ndarray
        How far below the edge's path the fibres were torn out at the frame: the groove's
        depth minus the edge's (0 where nothing was carved). What a designer sees as a rough
        floor (see :mod:`nets.workshop.designer_labels`).
    """

    depth_mm: np.ndarray
    width_mm: np.ndarray
    force_n: np.ndarray
    length_mm: np.ndarray
    tool_damaging: np.ndarray
    material_removal: np.ndarray
    true_grain_angle_deg: np.ndarray
    tearout_depth_mm: np.ndarray


def simulate_cuts(commands: FrameCommands, wood: WoodState, species: Species, gouge: Gouge,
                  model: CuttingModel, rng: np.random.Generator) -> FrameOutcomes:
    """Carve every cut of ``commands`` in ``wood`` and return the true outcome at each frame.

    Parameters
    ----------
    commands : FrameCommands
        n frames in cuts.
    wood : WoodState
        The wood at each frame, arrays of shape (n,).
    species, gouge, model
        The material, the tool and the mechanics' constants.
    rng : numpy.random.Generator
        Source of the per-cut and per-frame scatter of real wood; seed it for repeatable runs.
    """
    layout = CutLayout(commands.cut)
    scatter = _Scatter.draw(rng, layout.n_cuts, len(commands), model)
    alpha = commands.tool_angle_deg
    grain = _reflect_angle(commands.grain_angle_deg + wood.grain_deviation_deg)
    clearance = alpha - gouge.bevel_deg - layout.per_frame(scatter.bevel_offset_deg)

    edge_depth = _edge_depth_along_cuts(commands, clearance, layout, model)
    against = np.maximum(0.0, -np.cos(np.deg2rad(grain)))
    across = np.sin(np.deg2rad(grain)) ** 2
    rake = 90.0 - alpha
    feed_ratio = commands.feed_mm_s / model.reference_feed_mm_s

    tearout = (species.tearout_propensity * against**1.5 * rake / model.reference_rake_deg
               * feed_ratio ** -model.tearout_feed_exponent)
    depth = edge_depth * (1.0 + tearout * scatter.depth_tear)
    width = (gouge.width_at_depth(edge_depth) * (1.0 + model.tearout_width_ratio * tearout * scatter.width_tear)
             * (1.0 + model.across_grain_widening * across))

    chip_force = (species.edge_force_n_mm * gouge.engaged_edge_mm(edge_depth)
                  + species.specific_cutting_force_n_mm2 * gouge.section_area_mm2(edge_depth))
    scale = (wood.density_factor * wood.ring_factor
             * np.exp(-model.rake_coefficient_per_deg * (rake - model.reference_rake_deg))
             * (1.0 + model.across_grain_factor * across)
             * (1.0 + model.against_grain_factor * against)
             * feed_ratio ** model.feed_exponent)
    force = scale * chip_force + model.friction_force_n

    overload = ((force > gouge.force_limit_n * layout.per_frame(scatter.force_limit_factor))
                | (edge_depth > model.wing_margin * gouge.wing_depth_mm))
    stalled = layout.flat(np.maximum.accumulate(layout.pad(overload, False), axis=1))
    # The stall frame itself was reached; every frame after it never was.
    reached = ~stalled | overload & ~layout.flat(_shift_right(layout.pad(stalled, False)))
    depth = np.where(reached, depth, 0.0)
    width = np.where(reached, width, 0.0)
    force = np.where(reached, force, 0.0)
    removal = reached & (depth > TOLERANCES.removal_depth_mm)
    torn = np.where(reached, depth - edge_depth, 0.0)

    length = _carved_length(commands, depth, removal, stalled, tearout, layout, model)
    return FrameOutcomes(depth, width, force, layout.per_frame(length), stalled, removal, grain, torn)


@dataclass(frozen=True)
class _Scatter:
    """The hidden variability of real wood and tools, drawn once per run."""

    bevel_offset_deg: np.ndarray   # (n_cuts,)
    force_limit_factor: np.ndarray  # (n_cuts,)
    depth_tear: np.ndarray          # (n_frames,), mean 1
    width_tear: np.ndarray          # (n_frames,), mean 1

    @classmethod
    def draw(cls, rng, n_cuts, n_frames, model):
        bevel = rng.normal(0.0, model.clearance_scatter_deg, n_cuts)
        limit = np.clip(1.0 + model.force_limit_scatter * rng.standard_normal(n_cuts), 0.5, 1.5)
        # Tear-out is erratic: a gamma with mean 1 and SD 0.7 per frame.
        return cls(bevel, limit, rng.gamma(2.0, 0.5, n_frames), rng.gamma(2.0, 0.5, n_frames))


def _edge_depth_along_cuts(commands, clearance, layout, model):
    """Depth of the edge below the surface at each frame, walking every cut at once."""
    alpha = np.deg2rad(np.clip(commands.tool_angle_deg, 3.0, 90.0))
    entry_mm = np.maximum(commands.target_depth_mm, 0.1) / np.tan(alpha)
    commanded = commands.target_depth_mm * (1.0 - np.exp(-commands.s_mm / entry_mm))
    steer = np.tan(np.deg2rad(clearance - model.neutral_clearance_deg))
    # Free of the bevel, the edge follows the thrust: inwards at high rake, outwards near upright.
    thrust_inwards = np.tanh((90.0 - commands.tool_angle_deg - model.thrust_reversal_rake_deg)
                             / model.thrust_reversal_width_deg)
    steer = np.where(steer >= 0, model.dive_gain * steer * thrust_inwards, model.lift_gain * steer)

    s, target, drive = layout.pad(commands.s_mm), layout.pad(commanded), layout.pad(steer)
    bite, mask = layout.pad(clearance >= 0.0, False), layout.mask
    relax = model.holder_relaxation_mm
    deviation = np.zeros(layout.n_cuts)
    previous_s = np.zeros(layout.n_cuts)
    out_of_wood = np.ones(layout.n_cuts, dtype=bool)  # every cut starts at the surface
    depth = np.zeros_like(s)
    for j in range(layout.width):
        live = mask[:, j]
        decay = np.exp(-(s[:, j] - previous_s) / relax)
        dev = decay * deviation + drive[:, j] * relax * (1.0 - decay)
        # With the heel ahead of the edge (negative clearance) an edge that is out stays out.
        blocked = out_of_wood & ~bite[:, j]
        dev = np.where(blocked, -target[:, j], dev)
        d = np.maximum(target[:, j] + dev, 0.0)
        deviation = np.where(live, dev, deviation)
        out_of_wood = np.where(live, d <= 0.0, out_of_wood)
        previous_s = np.where(live, s[:, j], previous_s)
        depth[:, j] = d
    return layout.flat(depth)


def _carved_length(commands, depth, removal, stalled, tearout, layout, model):
    """Carved length of each cut, shape (n_cuts,): from where the groove appears to where it ends.

    The ends are placed where the depth crosses the removal threshold, interpolated between
    frames; a cut that runs to its end also carries the exit: the groove runs on to the
    commanded length, and past it as the chip breaks off (further with tear-out).
    """
    threshold = TOLERANCES.removal_depth_mm
    rows = np.arange(layout.n_cuts)
    s, d, carved = layout.pad(commands.s_mm), layout.pad(depth), layout.pad(removal, False)
    any_carved = carved.any(axis=1)
    first = np.argmax(carved, axis=1)
    last = layout.width - 1 - np.argmax(carved[:, ::-1], axis=1)
    final = layout.counts - 1

    s_before = np.where(first > 0, s[rows, first - 1], 0.0)
    d_before = np.where(first > 0, d[rows, first - 1], 0.0)
    rise = np.clip((threshold - d_before) / np.maximum(d[rows, first] - d_before, 1e-12), 0.0, 1.0)
    start = s_before + rise * (s[rows, first] - s_before)

    nxt = np.minimum(last + 1, layout.width - 1)
    fall = np.clip((d[rows, last] - threshold) / np.maximum(d[rows, last] - d[rows, nxt], 1e-12), 0.0, 1.0)
    lifted_end = s[rows, last] + fall * (s[rows, nxt] - s[rows, last])
    target_length = commands.target_length_mm[layout.starts]
    exit_depth = d[rows, final]
    exit_tear = layout.pad(tearout)[rows, final]
    run_out = exit_depth * (model.exit_break_ratio + model.exit_tear_ratio * exit_tear)
    full_end = np.maximum(s[rows, final], target_length) + run_out
    cut_stalled = layout.pad(stalled, False)[rows, final]
    end = np.where(cut_stalled, s[rows, last], np.where(last == final, full_end, lifted_end))
    return np.where(any_carved, np.maximum(end - start, 0.0), 0.0)


def _shift_right(padded: np.ndarray) -> np.ndarray:
    """Each frame's value taken from the frame before it (False before the first)."""
    out = np.zeros_like(padded)
    out[:, 1:] = padded[:, :-1]
    return out


def _reflect_angle(angle_deg: np.ndarray) -> np.ndarray:
    """Fold an angle to the fibres into [0, 180]: a deviation past 0 or 180 turns back."""
    folded = np.mod(angle_deg, 360.0)
    return np.where(folded > 180.0, 360.0 - folded, folded)
