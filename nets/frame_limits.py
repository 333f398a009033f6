"""Limits a cut's frames are held to wherever they are read: a cut dataset's rows (contract 1,
:mod:`nets.dataset_rules` and :mod:`nets.dataset_extras`) and a plan's frames (contract 2,
``planner.plan_checks``, which imports them from here, as ``nets`` does not import ``planner``). A
frame recorded or simulated for training is held to what a plan may command, so that the nets learn
only from cuts a plan could ask for.
"""

MAX_FEED_MM_S = 7000.0
"""The fastest feed a frame may hold: RAPID's largest predefined speeddata, v7000 (as the CLI's
``--max-speed-mm-s``); ``carve rapid`` holds feeds to its own, lower tool-speed limit."""
MIN_FEED_MM_S = 0.1
"""The slowest feed a frame may hold: RAPID speeds are written in whole 0.1 mm/s (``carve rapid`` rounds a
feed down, and refuses one that rounds to 0); the nets' slowest trained feed is 5 mm/s. A feed of
5e-324 mm/s would make every time computed from it infinite."""
FEED_RANGE = "the feeds a plan may hold, from RAPID's 0.1 mm/s step to its fastest speeddata, v7000"
"""Where `MIN_FEED_MM_S` and `MAX_FEED_MM_S` come from, in the words of a refusal."""
