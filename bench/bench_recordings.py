"""How well a recording session comes back through ``import_recording`` (simulated).

Run: ``.venv/bin/python bench/bench_recordings.py [SEEDS]``. For each seed (default 0-7) a
three-stroke synthetic session of the human session's carver is written as a lab would
record it (nets/recordings/synthetic.py: markers tracked to 0.2 mm, dropped frames, the force
sensor's noise, clocks 0.437 s apart) and imported without a scan, once with the clock offset
given and once estimated. Printed: the errors of every imported frame against the truth at
the frame's moment (mean, SD, largest), the tracked length per cut, and the estimated clock
offset. These are the figures of docs/recordings.md ("Tolerances of the round trip").
"""

import sys
import tempfile

import numpy as np

from nets.recordings.importer import ImportSettings, import_recording
from nets.recordings.synthetic import SyntheticSession, write_synthetic_recording

SESSION = SyntheticSession(n_strokes=3)
COLUMNS = {"tool_angle_deg": "deg", "grain_angle_deg": "deg", "feed_mm_s": "mm/s", "force_n": "N",
           "target_depth_mm": "mm"}


def errors_of(seed: int) -> tuple[dict, list, float]:
    recording = write_synthetic_recording(tempfile.mkdtemp(), SESSION, seed=seed, scan=False)
    truth = recording.truth
    given = import_recording(recording.paths["mocap"], recording.paths["force"], pivot_path=recording.paths["pivot"],
                             setup=recording.setup, settings=ImportSettings(clock_offset_s=truth.clock_offset_s))
    estimated = import_recording(recording.paths["mocap"], recording.paths["force"],
                                 pivot_path=recording.paths["pivot"], setup=recording.setup)
    data = given.dataset
    at = truth.at(data["time_s"])
    expected = {"tool_angle_deg": at["tool_angle_deg"], "feed_mm_s": at["feed_mm_s"], "force_n": at["force_n"],
                "target_depth_mm": at["tip_depth_mm"],
                "grain_angle_deg": np.array([truth.strokes[k].grain_angle_deg for k in at["stroke"]])}
    errors = {name: data[name] - expected[name] for name in COLUMNS}
    lengths = [float(data["target_length_mm"][data.cut_index == k][0]) - truth.tracked_length_mm[k]
               for k in range(data.n_cuts)]
    return errors, lengths, estimated.clock.offset_s - truth.clock_offset_s


def main(seeds):
    errors, lengths, clocks = {name: [] for name in COLUMNS}, [], []
    for seed in seeds:
        per_frame, per_cut, clock = errors_of(seed)
        for name in COLUMNS:
            errors[name].append(per_frame[name])
        lengths += per_cut
        clocks.append(clock)
    frames = sum(e.size for e in errors["force_n"])
    print(f"simulated: {len(seeds)} sessions of {SESSION.n_strokes} strokes, {frames} frames, {len(lengths)} cuts")
    print(f"{'quantity':<18}{'mean':>10}{'SD':>10}{'max':>10}")
    for name, unit in COLUMNS.items():
        values = np.concatenate(errors[name])
        print(f"{name:<18}{values.mean():>10.3f}{values.std():>10.3f}{np.abs(values).max():>10.3f}  {unit}")
    values = np.array(lengths)
    print(f"{'target_length_mm':<18}{values.mean():>10.2f}{values.std():>10.2f}{np.abs(values).max():>10.2f}  mm")
    values = 1000.0 * np.array(clocks)
    print(f"{'clock offset':<18}{values.mean():>10.1f}{values.std():>10.1f}{np.abs(values).max():>10.1f}  ms "
          "(estimated)")


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or list(range(8)))
