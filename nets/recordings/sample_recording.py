"""The sample recording that ships under ``tests/fixtures/recording/``, and how to write it again.

A small synthetic session (simulated on the virtual workshop): three short strokes of the
human session's carver on a 140 x 90 mm lime board, the last of them stalled; its take in
Motive's layout, the tool's pivot recording, the force log and the scan mesh with its
fiducials, plus ``truth.json``, what really happened. Regenerate it with::

    python -m nets.recordings.sample_recording tests/fixtures/recording
"""

import dataclasses
import json
import sys
from pathlib import Path

from nets.recordings.synthetic import SyntheticRecording, SyntheticSession, write_synthetic_recording
from nets.workshop.sessions import SkilledCarver
from robot_model.files import atomic_output

#: A small board and three short strokes, the last driven in too deep until the edge caught;
#: motion capture at 100 Hz, the force log at 400 Hz without torques and the scan's top on a
#: 1 mm grid keep the files under a megabyte.
SAMPLE_SESSION = SyntheticSession(board_length_mm=140.0, board_width_mm=90.0, grain_direction_deg=0.0,
                                  carver=dataclasses.replace(SkilledCarver(), length_range_mm=(35.0, 50.0),
                                                             feed_range_mm_s=(18.0, 30.0)),
                                  mocap_rate_hz=100.0, force_rate_hz=400.0, scan_pixel_mm=1.0, scan_side_depth_mm=0.0,
                                  marker_columns=False, torque_columns=False, pivot_duration_s=4.0,
                                  stalled_strokes=(2,))
SAMPLE_SEED = 7


def write_sample_recording(folder) -> SyntheticRecording:
    """Write the sample recording and its ``truth.json`` into an existing folder.

    Examples
    --------
    >>> import json, tempfile, pathlib
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> recording = write_sample_recording(folder)
    >>> sorted(path.name for path in folder.iterdir())
    ['fiducials.csv', 'force.csv', 'pivot.csv', 'scan.ply', 'take.csv', 'truth.json']
    >>> [cut["stalled"] for cut in json.loads((folder / "truth.json").read_text())["cuts"]]
    [False, False, True]
    """
    recording = write_synthetic_recording(folder, SAMPLE_SESSION, seed=SAMPLE_SEED)
    truth, frame = recording.truth, SAMPLE_SESSION.board_frame
    summary = {
        "about": "ground truth of the synthetic sample recording (simulated on the virtual workshop), written by "
                 "nets.recordings.sample_recording.write_sample_recording",
        "seed": SAMPLE_SEED, "clock_offset_s": truth.clock_offset_s, "tip_mm": truth.tip_mm.tolist(),
        "bodies": {"tool": SAMPLE_SESSION.tool_body, "board": SAMPLE_SESSION.board_body},
        "board": {"length_mm": SAMPLE_SESSION.board_length_mm, "width_mm": SAMPLE_SESSION.board_width_mm,
                  "grain_direction_deg": SAMPLE_SESSION.grain_direction_deg, "axes": frame.axes,
                  "origin_mm": list(frame.origin_mm)},
        "cuts": [{"heading_deg": stroke.heading_deg, "grain_angle_deg": stroke.grain_angle_deg,
                  "depth_mm": stroke.depth_mm, "length_mm": stroke.length_mm,
                  "tracked_length_mm": float(tracked), "carved_length_mm": float(carved),
                  "stalled": bool(truth.outcomes.tool_damaging[truth.commands.cut == k].any())}
                 for k, (stroke, tracked, carved) in enumerate(zip(truth.strokes, truth.tracked_length_mm,
                                                                   truth.carved_length_mm))],
    }
    with atomic_output(Path(folder) / "truth.json", encoding="utf-8") as file:
        file.write(json.dumps(summary, indent=1) + "\n")
    return recording


if __name__ == "__main__":
    target = Path(sys.argv[1] if len(sys.argv) > 1 else "tests/fixtures/recording")
    target.mkdir(parents=True, exist_ok=True)
    written = write_sample_recording(target)
    print(f"wrote the sample recording ({len(written.truth.strokes)} strokes, simulated) to {target}")
