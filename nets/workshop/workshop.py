"""The virtual workshop: a species, a gouge and the cutting mechanics, under one seed."""

from typing import TYPE_CHECKING

import numpy as np

from nets.workshop.board import WoodBoard, WoodState
from nets.workshop.commands import FrameCommands
from nets.workshop.physics import CuttingModel, FrameOutcomes, simulate_cuts
from nets.workshop.species import Species, species_by_name
from robot_model.gouge import DEFAULT_GOUGE, Gouge

if TYPE_CHECKING:
    from nets.workshop.woods import Wood

_CARVE_STREAM = 0xCA2FE


class Workshop:
    """Simulated wood and gouge: the stand-in for real recordings and the judge of plans.

    Every result is simulated. The same seed, species, gouge and commands always give the
    same outcomes; boards are numbered, and board ``i`` of a seed is always the same wood.

    Parameters
    ----------
    species : str or Species
        ``"lime"`` (European lime, the default), ``"pine"`` or ``"oak"``, or a custom species.
    gouge : Gouge
        The tool; the default is the paper's 20 mm sweep-9 gouge.
    model : CuttingModel
        The mechanics' constants.
    seed : int

    Examples
    --------
    >>> ws = Workshop(seed=1)
    >>> cmd = FrameCommands.constant_cuts(n_cuts=1, frames_per_cut=10, tool_angle_deg=26.0,
    ...                                   grain_angle_deg=0.0, feed_mm_s=20.0,
    ...                                   target_depth_mm=2.0, target_length_mm=80.0)
    >>> out = ws.carve(cmd)
    >>> bool(out.material_removal[5]), bool(out.tool_damaging.any())
    (True, False)
    """

    def __init__(self, species="lime", gouge: Gouge = DEFAULT_GOUGE,
                 model: CuttingModel = CuttingModel(), seed: int = 0):
        self.species = species if isinstance(species, Species) else species_by_name(species)
        self.gouge = gouge
        self.model = model
        self.seed = int(seed)

    @classmethod
    def of_wood(cls, wood: "Wood", gouge: Gouge = DEFAULT_GOUGE, seed: int = 0) -> "Workshop":
        """The workshop on a drawn wood (:func:`nets.workshop.woods.draw_wood`): its species and mechanics.

        ``seed`` still fixes the boards and the scatter; the wood fixes the constants.

        Examples
        --------
        >>> from nets.workshop.woods import draw_wood
        >>> Workshop.of_wood(draw_wood("oak", wood_seed=2), seed=1).species.name
        'oak'
        """
        return cls(species=wood.species, gouge=gouge, model=wood.model, seed=seed)

    def board(self, index: int = 0, grain_direction_deg: float = 0.0) -> WoodBoard:
        """Board number ``index`` of this workshop."""
        return WoodBoard(self.species, self.seed, index, grain_direction_deg)

    def wood_at(self, commands: FrameCommands, grain_direction_deg: float = 0.0) -> WoodState:
        """The wood under every frame, from each frame's board and position."""
        n = len(commands)
        density, deviation, ring = np.empty(n), np.empty(n), np.empty(n)
        for index in np.unique(commands.board):
            on_board = commands.board == index
            state = self.board(int(index), grain_direction_deg).sample(
                commands.x_mm[on_board], commands.y_mm[on_board])
            density[on_board] = state.density_factor
            deviation[on_board] = state.grain_deviation_deg
            ring[on_board] = state.ring_factor
        return WoodState(density, deviation, ring)

    def carve(self, commands: FrameCommands, grain_direction_deg: float = 0.0) -> FrameOutcomes:
        """The true outcome of every frame of ``commands`` (simulated, no measurement noise)."""
        wood = self.wood_at(commands, grain_direction_deg)
        rng = np.random.default_rng([self.seed, _CARVE_STREAM])
        return simulate_cuts(commands, wood, self.species, self.gouge, self.model, rng)
