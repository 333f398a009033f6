"""The project's exception hierarchy starts here, in the leaf package, so every package can use it."""


class CarvingError(ValueError):
    """Bad input or an impossible request, explained in one line.

    Every message names the quantity, where it was (column, row, frame, joint), the value,
    and the limit with its unit, e.g. ``feed_mm_s in row 17 is -3.0; it must be in [0.1, 7000] mm/s``.
    The command line prints the message and exits non-zero; it never shows a traceback.
    """


class RobotModelError(CarvingError):
    """A tool, robot or work-object description that cannot be used."""
