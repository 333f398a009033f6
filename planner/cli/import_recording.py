"""``carve import-recording``: cut-dataset rows from a motion-capture take, a force log and a scan."""

from nets.dataset import save_dataset
from nets.errors import RecordingError
from nets.recordings.board_frame import BoardFrame
from nets.recordings.cut_detection import CutDetection
from nets.recordings.importer import ImportSettings, RecordingSetup, import_recording
from planner.cli import ranges
from robot_model.files import refuse_output_over_inputs


def add_parser(commands):
    parser = commands.add_parser(
        "import-recording", help="build cut-dataset rows from a recorded carving session",
        description="Read a motion-capture take (OptiTrack Motive's CSV export, or the plain layout of "
                    "docs/recordings.md) holding the tool's and the board's rigid bodies, the tool's pivot "
                    "recording (or its tip offset), a force log and, optionally, a scan of the carved board "
                    "(STL, PLY, OBJ) with its fiducials; find the cuts, resample each into target frames and "
                    "write them as a cut dataset (contract 1) to --out. Without --scan the outcomes (depth, "
                    "width, length) come from the tracked edge, not the groove, and the rows say so "
                    "(outcome_source = track). The input files are only read.")
    parser.add_argument("mocap", metavar="MOCAP.csv", help="the motion-capture take")
    parser.add_argument("--force", required=True, metavar="FORCE.csv", help="the force log: time_s, fx_n, fy_n, fz_n")
    parser.add_argument("--scan", metavar="SCAN.stl", help="a mesh of the carved board")
    parser.add_argument("--fiducials", metavar="FILE.csv",
                        help="the scan's fiducials on the board and in the scan (without it: ICP against the board)")
    parser.add_argument("--out", required=True, metavar="FILE.csv", help="where to write the dataset")
    tip = parser.add_mutually_exclusive_group(required=True)
    tip.add_argument("--pivot", metavar="PIVOT.csv", help="a pivot recording of the tool, to calibrate its tip")
    tip.add_argument("--tip-mm", type=ranges.TIP_MM, nargs=3, metavar=("X", "Y", "Z"),
                     help="the tool tip in the tool body's frame (mm), when already calibrated")
    parser.add_argument("--tool-body", default="Tool", help="the tool's rigid body (default Tool)")
    parser.add_argument("--board-body", default="Board", help="the board's rigid body (default Board)")
    parser.add_argument("--board-axes", default="x,y,z",
                        help="the board body's axes that are the board's x, y, z, e.g. x,-z,y (default x,y,z)")
    parser.add_argument("--board-origin-mm", type=ranges.PLACE_MM, nargs=3, default=(0.0, 0.0, 0.0), metavar=("X", "Y", "Z"),
                        help="the board's corner in the board body's frame (mm; default 0 0 0)")
    parser.add_argument("--board-length-mm", type=ranges.BOARD_MM, default=300.0, help="board size along x (mm; default 300)")
    parser.add_argument("--board-width-mm", type=ranges.BOARD_MM, default=200.0, help="board size along y (mm; default 200)")
    parser.add_argument("--grain-deg", type=ranges.ANGLE_DEG, default=0.0,
                        help="heading that cuts with the grain, from the board's x axis (deg; default 0)")
    parser.add_argument("--shaft-axis", default=None,
                        help="the tool body's axis from the edge to the handle, e.g. z (default: tip to body origin)")
    parser.add_argument("--clock-offset-s", type=ranges.CLOCK_OFFSET_S, default=None,
                        help="mocap time minus force time (s); default: estimated by cross-correlation")
    parser.add_argument("--frame-spacing-mm", type=ranges.SPACING_MM, default=2.0, help="arc length between frames (mm; default 2)")
    parser.add_argument("--depth-threshold-mm", type=ranges.THRESHOLD_MM, default=CutDetection().depth_threshold_mm,
                        help="tip depth below the surface that counts as cutting (mm; default %(default)s)")
    parser.add_argument("--force-threshold-n", type=ranges.FORCE_N, default=None,
                        help="a force that counts as cutting whatever the tracked depth (N; default none)")
    parser.add_argument("--session", default="recorded", help="the session column (default recorded)")
    parser.add_argument("--scan-pixel-mm", type=ranges.PIXEL_MM, default=None,
                        help="pixel of the scan's removal field (mm; default 0.5); only with --scan")
    parser.add_argument("--scan-units", default=None,
                        help="length unit of the scan and its fiducials (default mm); only with --scan")
    parser.set_defaults(run=run)


def run(args):
    refuse_output_over_inputs(args.out, [args.mocap, args.force, args.pivot, args.scan, args.fiducials], RecordingError)
    for option, value in (("--scan-units", args.scan_units), ("--scan-pixel-mm", args.scan_pixel_mm)):
        if value is not None and args.scan is None:   # as --fiducials: a scan's own setting, taken without one
            raise RecordingError(f"{option} {value} is given without --scan; it describes the scan, and without one the "
                                 "outcomes come from the track")
    setup = RecordingSetup(tool_body=args.tool_body, board_body=args.board_body,
                           board_frame=BoardFrame(args.board_axes, tuple(args.board_origin_mm)),
                           board_length_mm=args.board_length_mm, board_width_mm=args.board_width_mm,
                           grain_direction_deg=args.grain_deg, shaft_axis=args.shaft_axis)
    settings = ImportSettings(session=args.session, frame_spacing_mm=args.frame_spacing_mm,
                              clock_offset_s=args.clock_offset_s,
                              detection=CutDetection(depth_threshold_mm=args.depth_threshold_mm,
                                                     force_threshold_n=args.force_threshold_n),
                              scan_pixel_mm=0.5 if args.scan_pixel_mm is None else args.scan_pixel_mm,
                              scan_units="mm" if args.scan_units is None else args.scan_units)
    imported = import_recording(args.mocap, args.force, args.scan, pivot_path=args.pivot, tip_mm=args.tip_mm,
                                fiducials_path=args.fiducials, setup=setup, settings=settings)
    path = save_dataset(imported.dataset, args.out)
    for line in imported.report():
        print(line)
    print(f"wrote {imported.dataset.n_cuts} recorded cuts ({len(imported.dataset)} frames) to {path}")
