"""Fuzzing the target readers (contract 3): every format, pattern names and the pixel and depth options.

The files are those of `fuzz_files`: every format, small and odd on purpose, their bytes
damaged half the time. ``carve target IN --out OUT`` must leave no ``OUT`` and no temporary file
behind when it refuses.
"""

import contextlib
import io
import math

import numpy as np
import pytest
from hypothesis import strategies as st

from fuzz_files import MESH_KINDS, folder, mesh_file, npy_bytes, png_bytes, rhino_bytes, target_file
from fuzz_harness import TIME_LIMIT_S, read_or_refuse, record, run_fuzz, time_limit
from fuzz_inputs import AWKWARD_NUMBERS
from planner.cli import main
from targets.board import Board
from targets.heightfield import MAX_CELLS
from targets.io import load_target
from targets.patterns import PATTERNS

# Meshes reaching 1e300 mm overflow inside trimesh's ray set-up before the reader refuses them.
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")
#: Mostly pixel sizes that work, so that readers are fuzzed past their option checks.
PIXELS = st.sampled_from([1.0, 1.0, 0.5, 2.0, None]) | st.sampled_from(AWKWARD_NUMBERS)
OPTIONAL_NUMBERS = st.none() | st.sampled_from(AWKWARD_NUMBERS)


def load(reader, path, options):
    target, _ = read_or_refuse(reader, lambda: load_target(path, **options))
    if target is not None:
        assert np.isfinite(target.depth_mm).all() and target.depth_mm.size <= MAX_CELLS
    return target


# ---- .npy ----------------------------------------------------------------------------------------

def load_npy(data, pixel_mm, depth_mm):
    with folder() as where:
        path = where / "target.npy"
        path.write_bytes(data)
        load("target .npy", path, {"pixel_mm": pixel_mm, "depth_mm": depth_mm})


def test_npy_targets_load_or_are_refused():
    run_fuzz(load_npy, 60, data=npy_bytes(), pixel_mm=PIXELS, depth_mm=st.none() | st.just(1.0))


# ---- PNG -----------------------------------------------------------------------------------------

def load_png(data, pixel_mm, depth_mm, invert):
    with folder() as where:
        path = where / "target.png"
        path.write_bytes(data)
        load("target .png", path, {"pixel_mm": pixel_mm, "depth_mm": depth_mm, "invert": invert})


def test_png_targets_load_or_are_refused():
    run_fuzz(load_png, 60, data=png_bytes(), pixel_mm=PIXELS, depth_mm=PIXELS,
             invert=st.booleans())


# ---- meshes: STL, OBJ, PLY, GLB ------------------------------------------------------------------

def load_mesh(file, pixel_mm):
    suffix, data = file
    with folder() as where:
        path = where / f"target{suffix}"
        path.write_bytes(data)
        load(f"target {suffix}", path, {"pixel_mm": pixel_mm})


@pytest.mark.parametrize("kind", MESH_KINDS)
def test_mesh_targets_load_or_are_refused(kind):
    run_fuzz(load_mesh, 15, file=mesh_file((kind,)), pixel_mm=PIXELS)


# ---- Rhino .3dm ----------------------------------------------------------------------------------

def load_rhino(data, pixel_mm):
    with folder() as where:
        path = where / "target.3dm"
        path.write_bytes(data)
        load("target .3dm", path, {"pixel_mm": pixel_mm})


def test_rhino_targets_load_or_are_refused():
    run_fuzz(load_rhino, 40, data=rhino_bytes(), pixel_mm=PIXELS)


# ---- patterns ------------------------------------------------------------------------------------

BOARDS = st.one_of(st.none(), st.builds(lambda length, width: Board(length, width),
                                        st.sampled_from([10.0, 30.0, 31.0, 60.0, 120.0]),
                                        st.sampled_from([10.0, 30.0, 31.0, 60.0])))


def load_pattern(name, pixel_mm, depth_mm, board):
    target, _ = read_or_refuse("target pattern:NAME", lambda: load_target(f"pattern:{name}", pixel_mm=pixel_mm,
                                                                          depth_mm=depth_mm, board=board))
    if target is not None:
        assert name in PATTERNS


def test_patterns_load_or_are_refused():
    names = st.one_of(st.sampled_from(sorted(PATTERNS)), st.text(max_size=10),
                      st.sampled_from(["FLUTES", "flutes ", "../flutes", ""]))
    depths = st.one_of(OPTIONAL_NUMBERS, st.just("3"), st.just([3.0]))
    pixels = st.one_of(st.sampled_from([2.0, 5.0, 7.0, 0.0, -1.0, math.nan, True, 1e-3]), st.none())
    run_fuzz(load_pattern, 60, name=names, pixel_mm=pixels, depth_mm=depths, board=BOARDS)


# ---- carve target IN --out OUT -------------------------------------------------------------------

def convert(file, out_suffix, pixel_mm, colour):
    suffix, data = file
    with folder() as where:
        source, out = where / f"in{suffix}", where / f"out{out_suffix}"
        source.write_bytes(data)
        arguments = ["target", str(source), "--out", str(out)] + (["--pixel-mm", repr(pixel_mm)] if pixel_mm else [])
        stderr = io.StringIO()
        with contextlib.redirect_stderr(stderr), contextlib.redirect_stdout(io.StringIO()), \
                time_limit(TIME_LIMIT_S, "carve target"):
            status = main(arguments + (["--colour"] if colour else []))
        record("carve target", refused=status != 0)
        left = sorted(p.name for p in where.iterdir() if p != source)
        if status == 0:
            assert left == [out.name], left
        else:
            assert left == [], f"carve target failed ({stderr.getvalue().strip()}) but left {left}"
            assert stderr.getvalue().count("\n") == 1 and stderr.getvalue().startswith("carve target: ")


def test_carve_target_writes_whole_or_nothing():
    outputs = st.sampled_from([".npy", ".png", ".stl", ".ply", ".glb", ".3dm", ".obj", ".txt", ""])
    run_fuzz(convert, 25, file=target_file(), out_suffix=outputs, pixel_mm=st.sampled_from([None, 1.0, 2.0, 0.5]),
             colour=st.booleans())


@pytest.mark.slow
def test_every_target_reader_more():
    run_fuzz(load_npy, 300, data=npy_bytes(), pixel_mm=PIXELS, depth_mm=st.none() | st.just(1.0))
    run_fuzz(load_png, 300, data=png_bytes(), pixel_mm=PIXELS, depth_mm=PIXELS,
             invert=st.booleans())
    for kind in MESH_KINDS:
        run_fuzz(load_mesh, 80, file=mesh_file((kind,)), pixel_mm=PIXELS)
    run_fuzz(load_rhino, 200, data=rhino_bytes(), pixel_mm=PIXELS)
    run_fuzz(convert, 150, file=target_file(), out_suffix=st.sampled_from([".npy", ".png", ".stl", ".3dm", ".obj"]),
             pixel_mm=st.sampled_from([None, 1.0, 2.0]), colour=st.booleans())
