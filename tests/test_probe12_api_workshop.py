"""The twelfth probe's Python API findings in the virtual workshop (issue 14): a seed, a gouge, commands or
a session size of the wrong type or size refused where given, in one line naming the argument, the value
and what it takes, not truncated (seed 1.7 as 1), parsed ('3'), allocated (10**12 cuts) or failed on later."""

import numpy as np
import pytest

from nets.errors import NetsError
from nets.workshop import FrameCommands, Workshop, record_session
from nets.workshop.commands import MAX_FRAMES
from nets.workshop.workshop import MAX_SEED
from planner.cli import ranges
from planner.cli.workshop import MAX_SESSION_FRAMES

COMMAND = dict(tool_angle_deg=26.0, grain_angle_deg=0.0, feed_mm_s=20.0, target_depth_mm=2.0,
               target_length_mm=60.0)
SEED = "it must be a whole number in [0, 4294967295]"


@pytest.mark.parametrize("call, message", [
    (lambda: Workshop(seed=1.7), f"workshop seed is 1.7, a float; {SEED}"),
    (lambda: Workshop(seed="3"), f"workshop seed is '3', a str; {SEED}"),
    (lambda: Workshop(seed=float("nan")), f"workshop seed is nan, a float; {SEED}"),
    (lambda: Workshop(seed=-1), f"workshop seed is -1; {SEED}"),
    (lambda: Workshop(gouge="gouge-9-20"), "workshop gouge is 'gouge-9-20', a str; it must be a robot_model.Gouge "
                                           "(Gouge.of_size(width_mm, radius_mm) makes one)"),
    (lambda: Workshop(species=["lime"]), "workshop species is ['lime'], a list; it must be a species name (str) or "
                                         "a Species"),
    (lambda: Workshop().carve("cuts"), "commands is 'cuts', a str; it must be a nets.workshop.FrameCommands "
                                       "(FrameCommands.constant_cuts makes one)"),
    (lambda: Workshop().carve(FrameCommands.constant_cuts(1, 5, **COMMAND), grain_direction_deg=float("nan")),
     "grain_direction_deg is nan; it must be a finite angle in [-360, 360] deg (as a board's)"),
    (lambda: Workshop().board(-1), "board index is -1; it must be a whole number >= 0"),
])
def test_the_workshop_refuses_what_it_cannot_use(call, message):
    """T: seed nan (int's ValueError), carve('cuts') (AttributeError); S: seed 1.7 taken as 1, '3' as 3, a
    gouge's name accepted, a NaN grain direction giving NaN outcomes."""
    with pytest.raises(NetsError) as error:
        call()
    assert str(error.value) == message


def test_the_workshop_still_takes_numpy_seeds_and_carves():
    assert Workshop(seed=np.int64(3)).seed == 3 and Workshop(seed=MAX_SEED).seed == MAX_SEED
    assert MAX_SEED == ranges.MAX_SEED
    out = Workshop(seed=1).carve(FrameCommands.constant_cuts(1, 10, **dict(COMMAND, target_length_mm=80.0)),
                                 grain_direction_deg=90.0)
    assert np.isfinite(out.depth_mm).all()


@pytest.mark.parametrize("kwargs, message", [
    (dict(n_cuts=2, frames_per_cut=-1), "frames_per_cut is -1; it must be a whole number >= 1"),
    (dict(n_cuts=2.5, frames_per_cut=3), "n_cuts is 2.5, a float; it must be a whole number >= 1"),
    (dict(n_cuts=10**12, frames_per_cut=3), "n_cuts 1000000000000 x frames_per_cut 3 is 3000000000000 frames; "
                                            "commands may hold at most 5000000 frames"),
    (dict(n_cuts=2, frames_per_cut=3, feed_mm_s="20"), "feed_mm_s is '20', a str; it must be a number or an array of "
                                                       "shape (2,), one per cut"),
    (dict(n_cuts=2, frames_per_cut=3, tool_angle_deg=[20.0, 25.0, 30.0]),
     "tool_angle_deg has shape (3,); it must be a number or have shape (2,), one per cut"),
])
def test_constant_cuts_refuse_bad_counts_and_commands(kwargs, message):
    """T: frames_per_cut=-1 raised numpy's 'negative dimensions are not allowed'."""
    with pytest.raises(NetsError) as error:
        FrameCommands.constant_cuts(**{**COMMAND, **kwargs})
    assert str(error.value) == message
    assert len(FrameCommands.constant_cuts(2, 3, **dict(COMMAND, tool_angle_deg=[20.0, 30.0]))) == 6


def test_constant_cuts_name_a_missing_or_misspelt_command():
    given = {k: v for k, v in COMMAND.items() if k != "tool_angle_deg"}
    with pytest.raises(NetsError, match="^constant cuts lack tool_angle_deg; they take tool_angle_deg, "):
        FrameCommands.constant_cuts(2, 3, **given)
    with pytest.raises(NetsError, match="^constant cuts have no command 'tool_angle'; "):
        FrameCommands.constant_cuts(2, 3, tool_angle=26.0, **COMMAND)


@pytest.mark.parametrize("call, message", [
    (lambda: record_session("human", Workshop(), n_cuts=2.5), "cuts is 2.5, a float; it must be a whole number >= 1"),
    (lambda: record_session("human", Workshop(), n_cuts=10**12),
     "cuts 1000000000000 x frames per cut 20 is 20000000000000 frames; a session may record at most 5000000 frames "
     "(rows): give fewer cuts or frames"),
    (lambda: record_session("human", "lime"),
     "workshop is 'lime', a str; it must be a nets.workshop.Workshop (Workshop(seed=0) makes one)"),
    (lambda: record_session("human", Workshop(), n_cuts=3, frames_per_cut=2.0),
     "frames per cut is 2.0, a float; it must be a whole number >= 2"),
    (lambda: record_session("human", Workshop(), n_cuts=3, seed=-2), f"session seed is -2; {SEED}"),
    (lambda: record_session("human", Workshop(), n_cuts=3, designer_labels="rough_surface"),
     "designer_labels is 'rough_surface', a str; it must be a tuple or list of designer label names, e.g. "
     "('rough_surface',)"),
])
def test_a_session_refuses_a_bad_size_or_workshop_before_allocating(call, message):
    """T: n_cuts=2.5 (numpy's TypeError), n_cuts=10**12 (MemoryError: 7 TiB asked for), a str workshop
    (AttributeError)."""
    with pytest.raises(NetsError) as error:
        call()
    assert str(error.value) == message


def test_the_session_bound_is_carve_workshops_and_sessions_still_record():
    assert MAX_FRAMES == MAX_SESSION_FRAMES
    data = record_session("human", Workshop(seed=0), n_cuts=np.int64(3), frames_per_cut=4, seed=np.int64(1))
    assert (data.n_cuts, len(data)) == (3, 12)
