"""Fuzzing the model-bundle reader (contract 4): ``ModelBundle.load`` on changed manifests and weights.

Each input starts as the bundle that ships with the package and is then changed the way a
damaged download or a hand edit would change it: manifest values replaced by every wrong type,
non-finite or huge numbers, keys deleted, lists made long or nested deep; weight arrays dropped,
reshaped, given another dtype (an object array, which only a pickle can hold), NaN, extra
arrays; the ``.npz`` bytes damaged. Three times in four the manifest's SHA-256 is brought up
to date with the changed file, as someone who edits both would, so that the checks behind the
hash are fuzzed too. A bundle that loads must predict.
"""

import io
import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import strategies as st

from fuzz_inputs import damaged, mutated_json
from fuzz_harness import read_or_refuse, run_fuzz
from nets.bundle import MANIFEST, ModelBundle
from robot_model.files import file_sha256

SHIPPED = Path(__file__).resolve().parents[2] / "nets" / "bundles" / "default"
MANIFEST_TEXT = (SHIPPED / MANIFEST).read_text(encoding="utf-8")
WEIGHTS = {path.name: path.read_bytes() for path in SHIPPED.glob("*.npz")}


def _arrays(data: bytes) -> dict:
    with np.load(io.BytesIO(data)) as stored:
        return {key: stored[key] for key in stored.files}


@st.composite
def changed_weights(draw, data: bytes) -> bytes:
    """A weight file with one array dropped, reshaped, of another dtype, NaN, or an extra one."""
    arrays = _arrays(data)
    key = draw(st.sampled_from(sorted(arrays)))
    kind = draw(st.sampled_from(["drop", "transpose", "int", "object", "nan", "extra", "huge"]))
    if kind == "drop":
        del arrays[key]
    elif kind == "transpose":
        arrays[key] = arrays[key].T.copy() if arrays[key].ndim == 2 else arrays[key][:-1]
    elif kind == "int":
        arrays[key] = arrays[key].astype(np.int64)
    elif kind == "object":
        arrays[key] = arrays[key].astype(object)
    elif kind == "nan":
        arrays[key] = np.full_like(arrays[key], np.nan)
    elif kind == "huge":
        arrays[key] = np.full_like(arrays[key], 1e300)
    else:
        arrays["m99_W0"] = np.zeros((2, 2))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)   # pickles an object array: the loader must refuse it unread
    return buffer.getvalue()


@st.composite
def bundles(draw):
    """(manifest text, {file name: bytes}) of a changed bundle."""
    manifest = json.loads(MANIFEST_TEXT)
    files = dict(WEIGHTS)
    target = draw(st.sampled_from(["manifest", "nets", "weights", "bytes", "none"]))
    if target == "manifest":
        manifest = draw(mutated_json(manifest, 2))
    elif target == "nets":
        manifest["nets"] = draw(mutated_json(manifest["nets"], 2))
    elif target in ("weights", "bytes"):
        name = draw(st.sampled_from(sorted(files)))
        files[name] = draw(changed_weights(files[name]) if target == "weights" else damaged(files[name], 6))
        if draw(st.integers(0, 3)) and isinstance(manifest["nets"].get(name[:-4]), dict):
            with tempfile.TemporaryDirectory() as folder:
                (Path(folder) / name).write_bytes(files[name])
                manifest["nets"][name[:-4]]["sha256"] = file_sha256(Path(folder) / name)
    text = json.dumps(manifest, allow_nan=True)
    kind = draw(st.sampled_from(["as is"] * 6 + ["bytes", "deep", "digits"]))
    if kind == "deep":
        text = text.replace('"cv": {', '"cv": ' + "[" * 50_000 + "]" * 50_000 + ', "x": {', 1)
    elif kind == "digits":
        text = text.replace('"members": 3', '"members": 1' + "0" * 5000, 1)
    return (draw(damaged(text.encode(), 2)) if kind == "bytes" else text.encode()), files


def load_bundle(bundle):
    manifest, files = bundle
    with tempfile.TemporaryDirectory() as name:
        folder = Path(name)
        (folder / MANIFEST).write_bytes(manifest)
        for file_name, data in files.items():
            (folder / file_name).write_bytes(data)
        loaded, _ = read_or_refuse("model bundle (ModelBundle.load)", lambda: ModelBundle.load(folder))
    if loaded is not None:
        forward = loaded["forward"]
        forward.predict(np.zeros((1, len(forward.inputs))))
        loaded.domain.contains(np.zeros((1, len(loaded.domain.columns))))


def test_changed_bundles_load_or_are_refused():
    run_fuzz(load_bundle, 60, bundle=bundles())


@pytest.mark.slow
def test_changed_bundles_load_or_are_refused_more():
    run_fuzz(load_bundle, 400, bundle=bundles())
