"""Real recordings in: motion capture, force logs and scans of carved boards, turned into cut data.

Motion capture and force (``nets.recordings.importer``): a take in Motive's CSV layout or the
plain one, the tool's tip from a pivot recording, a force log on its own clock; the cuts are
found and resampled into target frames with their tool angle, grain angle, feed and force.
``nets.recordings.synthetic`` writes such recordings, with their truth, for tests and fixtures.
docs/recordings.md gives the layouts, conventions and tolerances.

Scans (``nets.recordings.scan``): a mesh of a carved board registered to the board frame and
turned into a removal heightfield, measured along each recorded cut.
"""

from nets.recordings.scan import (CutMeasurement, RemovalField, ScanLimits, ScanRegistration, load_scan,
                                  measure_cut, write_synthetic_scan)
from nets.recordings.board_frame import BoardFrame
from nets.recordings.clock import ClockAlignment, estimate_clock_offset
from nets.recordings.cut_detection import CutDetection
from nets.recordings.fiducials import read_fiducials, write_fiducials
from nets.recordings.force_log import ForceLog, read_force_log, write_force_log
from nets.recordings.importer import ImportSettings, RecordingImport, RecordingSetup, import_recording
from nets.recordings.mocap import read_mocap
from nets.recordings.motive import read_motive_csv, write_motive_csv
from nets.recordings.pivot import PivotCalibration, calibrate_pivot
from nets.recordings.plain_mocap import read_plain_mocap, write_plain_mocap
from nets.recordings.stall import StallRule
from nets.recordings.synthetic import SyntheticSession, write_synthetic_recording
from nets.recordings.tip_track import Smoothing
from nets.recordings.tool_geometry import ToolGeometry
from nets.recordings.tracks import MocapRecording, PoseTrack

__all__ = ["CutMeasurement", "RemovalField", "ScanLimits", "ScanRegistration", "load_scan", "measure_cut",
           "write_synthetic_scan",
           "BoardFrame", "ClockAlignment", "CutDetection", "ForceLog", "ImportSettings", "MocapRecording",
           "PivotCalibration", "PoseTrack", "RecordingImport", "RecordingSetup", "Smoothing", "StallRule",
           "SyntheticSession", "ToolGeometry", "calibrate_pivot", "estimate_clock_offset", "import_recording",
           "read_fiducials", "read_force_log", "read_mocap", "read_motive_csv", "read_plain_mocap",
           "write_fiducials", "write_force_log", "write_motive_csv", "write_plain_mocap",
           "write_synthetic_recording"]
