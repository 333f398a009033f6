"""A whole cut dataset whose numbers read as another unit or convention: tool angles in radians, depths
in metres, feeds in mm/min, forces in kN, frames numbered from 1.

Each column's own range (``nets.dataset_rules``) lets such a file through, as its values are small: a
tool angle of 0.5 is inside [0, 90] deg, a depth of 0.002 is a depth. Taken together they are no carving.
A gouge's shaft stands 15 to 60 deg off the board (paper, Table 1; docs/workshop.md), so a file whose
every tool angle is at most pi/2 (1.571, 90 deg in radians) holds radians. A cut of 10 um is below what
any scan resolves (0.2 mm, robot_model.tolerances), so a file whose every commanded depth is under
0.01 holds metres; so does one whose every measured depth is under 0.01 while ``MIN_REMOVED_FRAMES`` or
more frames are labelled ``material_removal`` 1 (a groove at least 0.2 mm deep, docs/workshop.md section
5). The workshop's fastest feed is 60 mm/s (its robot-only session's widest range; a human carver's is
about 30 mm/s), so a file whose every feed is over ``MM_PER_MIN_ABOVE`` holds mm/min. And a frame cutting
``CUTTING_DEPTH_MM`` deep or more takes at least
``MIN_CUTTING_FORCE_N`` (the lightest 1 mm cut, a 3 mm veiner in balsa, takes about 4 N by the
workshop's force law), so forces under it on every such frame are kN; ``nets.recordings.force_checks``
holds a force log to the same rule. Contract 1 numbers a cut's frames from 0; one cut may have lost its
first frame (a scan that missed it), but a file in which no cut has a frame 0 was numbered from 1.
"""

import math

import numpy as np

from nets.errors import DatasetError

CUTTING_DEPTH_MM = 1.0
MIN_CUTTING_FORCE_N = 1.0
RADIANS_AT_MOST = math.pi / 2
METRES_BELOW = 0.01
MIN_REMOVED_FRAMES = 10
"""How many frames labelled ``material_removal`` 1 a file must hold before depths all under ``METRES_BELOW``
are read as metres. The scan measures depth with an SD of 0.15 mm (docs/workshop.md section 7), so a frame
whose groove is just 0.2 mm deep reads under 0.01 mm with probability 0.10 (1.27 SD); ten such frames
together with probability 1e-10, which no file the workshop or the importer writes reaches by chance."""
MM_PER_MIN_ABOVE = 120.0
"""A file whose every feed_mm_s is over this (mm/s) holds mm/min: twice the fastest feed any session of the
workshop cuts (60 mm/s, the top of the robot-only session's range, nets.workshop.sessions.WideRange; its
human carver's feeds are at most about 30 mm/s). Written in mm/min, every feed of its sessions (5 mm/s and
more; measured at seed 0: 7.4 to 29.4 human, 5.1 to 59.9 robot-only) reads 300 or more, so such a file is
refused, and none in mm/s."""


def check_units(columns: dict, source: str) -> None:
    """Refuse a dataset whose tool angles, depths, feeds or forces all read as another unit, naming it."""
    angle = columns["tool_angle_deg"]
    if np.nanmax(angle) <= RADIANS_AT_MOST and np.nanmax(angle) > 0:
        raise DatasetError(f"every tool_angle_deg of {source} is at most {np.nanmax(angle):.4g}; a gouge cut stands "
                           f"15 to 60 deg off the board, and {RADIANS_AT_MOST:.4g} is 90 deg in radians: are they "
                           "radians? give degrees")
    command = columns["target_depth_mm"]
    if np.nanmax(command) < METRES_BELOW and np.nanmax(command) > 0:
        raise DatasetError(f"every target_depth_mm of {source} is under {METRES_BELOW:g} (at most "
                           f"{np.nanmax(command):.4g}); a cut of 10 um carves nothing a scan resolves: are they "
                           "metres? give millimetres")
    depth, removed = columns["depth_mm"], columns["material_removal"] == 1
    if np.nanmax(depth) < METRES_BELOW and removed.sum() >= MIN_REMOVED_FRAMES:
        raise DatasetError(f"every depth_mm of {source} is under {METRES_BELOW:g} (at most {np.nanmax(depth):.4g}), "
                           f"yet {int(removed.sum())} frames are labelled material_removal 1, a groove at least 0.2 mm "
                           "deep: are they metres? give millimetres")
    feed = columns["feed_mm_s"]
    if np.nanmin(feed) > MM_PER_MIN_ABOVE:
        raise DatasetError(f"every feed_mm_s of {source} is over {MM_PER_MIN_ABOVE:g} (at least {np.nanmin(feed):.4g}); "
                           f"no session of the workshop cuts faster than {MM_PER_MIN_ABOVE / 2:g} mm/s: are they mm/min? "
                           "give mm/s")
    cutting = columns["depth_mm"] >= CUTTING_DEPTH_MM
    if cutting.any() and np.nanmax(columns["force_n"][cutting]) < MIN_CUTTING_FORCE_N:
        raise DatasetError(f"force_n of {source} is at most {np.nanmax(columns['force_n'][cutting]):.4g} N on the "
                           f"{int(cutting.sum())} frames carved {CUTTING_DEPTH_MM:g} mm deep or more; such a cut takes "
                           f"at least {MIN_CUTTING_FORCE_N:g} N: is force_n in kN? give newtons")
    frame = columns["frame"]
    if frame.min() > 0:
        row = int(np.argmin(frame))
        raise DatasetError(f"no cut of {source} has a frame 0: the smallest frame is {int(frame[row])} (row {row + 1}, "
                           f"cut {columns['cut_id'][row]!r}); contract 1 numbers the frames of a cut from 0: are they "
                           "numbered from 1? number them from 0")
