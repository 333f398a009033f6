"""Coverage-guided fuzzing of one reader with atheris (libFuzzer for Python), an optional long run.

atheris is not a dependency of the project: ``pip install atheris`` (a wheel exists for CPython
3.11 on x86-64 Linux, atheris 3.0.0). The hypothesis tests in ``tests/fuzz/`` run on every
``make test``; this harness runs one reader for as long as asked, mutating a seed corpus of
valid inputs by the coverage it reaches. Any exception other than the project's own
``CarvingError`` is a crash: libFuzzer stops and writes the input to ``crash-*`` beside the corpus
(a temporary folder the run names), or where ``-artifact_prefix=`` says.

Run::

    .venv/bin/python bench/fuzz_atheris.py plan -atheris_runs=20000
    .venv/bin/python bench/fuzz_atheris.py npy -max_total_time=600

Readers: dataset, npy, png, obj, stl, plan, rapid, manifest. Other arguments go to libFuzzer.
"""

import io
import json
import sys
import tempfile
from pathlib import Path

import atheris
import numpy as np

# Only the project's own packages are instrumented: their branches guide the fuzzing, and torch's are many.
with atheris.instrument_imports(include=["nets", "planner", "robot_model", "targets"]):
    from nets.bundle import MANIFEST, ModelBundle
    from nets.dataset import load_dataset
    from planner.plan import Plan
    from planner.rapid.reader import parse_module
    from robot_model.errors import CarvingError
    from targets.io import load_target

SHIPPED = Path(__file__).resolve().parents[1] / "nets" / "bundles" / "default"
FRAME = {"x_mm": 10, "y_mm": 20, "heading_deg": 0, "s_mm": 0, "grain_angle_deg": 0, "tool_angle_deg": 24,
         "depth_mm": 2, "feed_mm_s": 12, "target_length_mm": 80}
PLAN = {"version": 1, "board": {"length_mm": 300, "width_mm": 200, "thickness_mm": 40, "grain_direction_deg": 0,
                                "species": "lime"},
        "tool": {"name": "gouge-9-20", "width_mm": 20, "radius_mm": 10},
        "cuts": [{"id": "p0-c0001", "pass": 0, "frames": [FRAME, dict(FRAME, x_mm=15, s_mm=5)]}]}
ROW = "c0,{frame},robot,{s},25,0,12,10,2,80,1.9,11.5,79,0,1\n"
HEADER = ("cut_id,frame,session,s_mm,tool_angle_deg,grain_angle_deg,force_n,feed_mm_s,target_depth_mm,"
          "target_length_mm,depth_mm,width_mm,length_mm,tool_damaging,material_removal\n")
MODULE = ("MODULE seed\n  CONST speeddata vAir := [100, 500, 5000, 1000];\n  PROC main()\n"
          "    MoveJ home, vAir, fine, tool0;\n  ENDPROC\nENDMODULE\n")
OBJ = "v 0 0 0\nv 4 0 0\nv 4 3 0\nv 0 3 0\nv 2 1.5 -1\nf 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n"


def _npy_seed() -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, np.array([[0.0, 1.5], [2.0, 0.5]]))
    return buffer.getvalue()


def _png_seed() -> bytes:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(np.array([[255, 0], [128, 255]], dtype=np.uint8)).save(buffer, format="PNG")
    return buffer.getvalue()


def _stl_seed() -> bytes:
    import trimesh

    mesh = trimesh.Trimesh(np.array([[0, 0, 0], [4, 0, 0], [4, 3, 0], [0, 3, 0.0]]), np.array([[0, 1, 2], [0, 2, 3]]))
    return mesh.export(file_type="stl")


def _read_file(suffix: str, read):
    """A reader of bytes: they go to a temporary file of ``suffix``, which ``read(path)`` reads."""
    def reader(data: bytes):
        with tempfile.TemporaryDirectory() as folder:
            path = Path(folder) / f"input{suffix}"
            path.write_bytes(data)
            read(path)
    return reader


def _read_manifest(data: bytes):
    """The shipped weights beside a fuzzed manifest."""
    with tempfile.TemporaryDirectory() as folder:
        for weights in SHIPPED.glob("*.npz"):
            (Path(folder) / weights.name).write_bytes(weights.read_bytes())
        (Path(folder) / MANIFEST).write_bytes(data)
        ModelBundle.load(folder)


#: Reader name -> (seed input, the reader of bytes).
READERS = {
    "dataset": (lambda: (HEADER + ROW.format(frame=0, s=0) + ROW.format(frame=1, s=5)).encode(),
                _read_file(".csv", load_dataset)),
    "npy": (_npy_seed, _read_file(".npy", lambda path: load_target(path, pixel_mm=1.0))),
    "png": (_png_seed, _read_file(".png", lambda path: load_target(path, pixel_mm=1.0, depth_mm=2.0))),
    "obj": (lambda: OBJ.encode(), _read_file(".obj", lambda path: load_target(path, pixel_mm=1.0))),
    "stl": (_stl_seed, _read_file(".stl", lambda path: load_target(path, pixel_mm=1.0))),
    "plan": (lambda: json.dumps(PLAN).encode(), _read_file(".json", Plan.load)),
    "rapid": (lambda: MODULE.encode(), lambda data: parse_module(data.decode("utf-8", "replace"), "fuzz.mod")),
    "manifest": (lambda: (SHIPPED / MANIFEST).read_bytes(), _read_manifest),
}


def main(argv):
    if len(argv) < 2 or argv[1] not in READERS:
        sys.exit(f"usage: {argv[0]} {{{','.join(READERS)}}} [libFuzzer options]")
    seed, reader = READERS[argv[1]]
    corpus = Path(tempfile.mkdtemp(prefix=f"fuzz-{argv[1]}-"))
    (corpus / "seed").write_bytes(seed())

    def one_input(data: bytes):
        try:
            reader(data)
        except CarvingError:
            pass   # refused with the project's own error: the property holds

    options = argv[2:]
    if not any(option.startswith("-artifact_prefix=") for option in options):
        options.append(f"-artifact_prefix={corpus}/")   # a crashing input goes beside the corpus, not here
    print(f"corpus and crashing inputs in {corpus}", file=sys.stderr)
    atheris.Setup([argv[0], *options, str(corpus)], one_input)
    atheris.Fuzz()


if __name__ == "__main__":
    main(sys.argv)
