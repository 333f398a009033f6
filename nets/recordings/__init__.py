"""Real recordings in: motion capture, force logs and scans of carved boards, turned into cut data.

Scans (``nets.recordings.scan``): a mesh of a carved board registered to the board frame and
turned into a removal heightfield, measured along each recorded cut.
"""

from nets.recordings.scan import (CutMeasurement, RemovalField, ScanLimits, ScanRegistration, load_scan,
                                  measure_cut, write_synthetic_scan)

__all__ = ["CutMeasurement", "RemovalField", "ScanLimits", "ScanRegistration", "load_scan", "measure_cut",
           "write_synthetic_scan"]
