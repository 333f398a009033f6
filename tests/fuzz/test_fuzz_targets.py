"""Fuzzing the target readers (contract 3): every format, pattern names and the pixel and depth options.

Files are made small and odd on purpose: arrays of any dtype and shape (NaN, inf, 0-d, empty),
PNGs of every Pillow mode with text fields holding anything and headers declaring huge images,
meshes written by hand (STL binary and ASCII, OBJ, PLY) or by trimesh (GLB) with NaN, huge or
out-of-range vertices and faces, Rhino files of meshes, points, curves and NURBS boxes in any
unit; then, half the time, their bytes are damaged. ``carve target IN --out OUT`` must leave no
``OUT`` and no temporary file behind when it refuses.
"""

import contextlib
import io
import math
import struct
import tempfile
import zlib
from pathlib import Path

import numpy as np
import pytest
import rhino3dm
import trimesh
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from PIL import Image, PngImagePlugin

from fuzz_inputs import AWKWARD_NUMBERS, damaged
from fuzz_harness import TIME_LIMIT_S, read_or_refuse, record, run_fuzz, time_limit
from planner.cli import main
from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import MAX_CELLS
from targets.io import load_target
from targets.patterns import PATTERNS

# Meshes reaching 1e300 mm overflow inside trimesh's ray set-up before the reader refuses them.
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")
PNG_KEY = "adaptive-carving:"
AWKWARD_TEXT = ["0.5", "2", "nan", "-1", "1e400", "", "abc", "0", "inf", "1e-300", "lime", "\u00e9", " 1 "]
#: Mostly pixel sizes that work, so that readers are fuzzed past their option checks.
PIXELS = st.sampled_from([1.0, 1.0, 0.5, 2.0, None]) | st.sampled_from(AWKWARD_NUMBERS)
OPTIONAL_NUMBERS = st.none() | st.sampled_from(AWKWARD_NUMBERS)


@contextlib.contextmanager
def folder():
    with tempfile.TemporaryDirectory() as name:
        yield Path(name)


def load(reader, path, options):
    target, _ = read_or_refuse(reader, lambda: load_target(path, **options))
    if target is not None:
        assert np.isfinite(target.depth_mm).all() and target.depth_mm.size <= MAX_CELLS
    return target


# ---- .npy ----------------------------------------------------------------------------------------

NPY_DTYPES = st.sampled_from([np.float64, np.float32, np.float16, np.int8, np.uint16, np.int64, np.uint64, np.bool_,
                              np.complex64, np.dtype("<U3"), np.dtype("datetime64[s]"), np.dtype(">f8")])


@st.composite
def npy_bytes(draw):
    if draw(st.booleans()):   # depths a target could hold
        array = draw(hnp.arrays(np.float64, hnp.array_shapes(min_dims=2, max_dims=2, max_side=6),
                                elements=st.floats(0, 45)))
    else:
        array = draw(hnp.arrays(NPY_DTYPES, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=6)))
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    data = buffer.getvalue()
    if draw(st.booleans()):   # a header that declares another shape than the data holds
        shape = draw(st.sampled_from([b"(100000, 100000)", b"(10000000000, 10000000000)", b"(4, 4)", b"(-1, 2)",
                                      b"(2,)", b"()"]))
        data = data.replace(repr(array.shape).encode(), shape, 1)
    return draw(damaged(data))


def load_npy(data, pixel_mm, depth_mm):
    with folder() as where:
        path = where / "target.npy"
        path.write_bytes(data)
        load("target .npy", path, {"pixel_mm": pixel_mm, "depth_mm": depth_mm})


def test_npy_targets_load_or_are_refused():
    run_fuzz(load_npy, 60, data=npy_bytes(), pixel_mm=PIXELS, depth_mm=st.none() | st.just(1.0))


# ---- PNG -----------------------------------------------------------------------------------------

def _chunk(kind: bytes, body: bytes) -> bytes:
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


@st.composite
def png_bytes(draw):
    height, width = draw(st.integers(1, 6)), draw(st.integers(1, 6))
    mode = draw(st.sampled_from(["L", "I;16", "RGB", "RGBA", "LA", "P", "1"]))
    channels = {"RGB": 3, "RGBA": 4, "LA": 2}.get(mode)
    shape = (height, width) if channels is None else (height, width, channels)
    dtype = {"I;16": np.uint16, "1": np.bool_}.get(mode, np.uint8)
    pixels = draw(hnp.arrays(dtype, shape))
    if channels and draw(st.booleans()):   # grey stored as colour: equal channels
        pixels[..., 1:min(channels, 3)] = pixels[..., :1]
    image = Image.fromarray(pixels)
    if mode == "P":
        image = image.convert("P")
    info = PngImagePlugin.PngInfo()
    for name in draw(st.lists(st.sampled_from(["pixel_mm", "full_scale_depth_mm", "thickness_mm",
                                               "grain_direction_deg", "species"]), unique=True, max_size=5)):
        info.add_text(PNG_KEY + name, draw(st.sampled_from(AWKWARD_TEXT)))
    buffer = io.BytesIO()
    image.save(buffer, format="PNG", pnginfo=info)
    data = buffer.getvalue()
    if draw(st.integers(0, 4)) == 0:   # a header that declares a huge image (a decompression bomb)
        side = struct.pack(">II", draw(st.integers(1, 2**31 - 1)), draw(st.integers(1, 2**31 - 1)))
        ihdr = data[16:29]
        data = data[:8] + _chunk(b"IHDR", side + ihdr[8:]) + data[33:]
    return draw(damaged(data))


def load_png(data, pixel_mm, depth_mm, invert):
    with folder() as where:
        path = where / "target.png"
        path.write_bytes(data)
        load("target .png", path, {"pixel_mm": pixel_mm, "depth_mm": depth_mm, "invert": invert})


def test_png_targets_load_or_are_refused():
    run_fuzz(load_png, 60, data=png_bytes(), pixel_mm=PIXELS, depth_mm=PIXELS,
             invert=st.booleans())


# ---- meshes: STL, OBJ, PLY, GLB ------------------------------------------------------------------

COORDINATE = st.one_of(st.integers(-2, 40).map(float), st.sampled_from([-1.5, -3.0, 0.25, 1e-4, 1e300, -1e300,
                                                                        math.nan, math.inf]))


@st.composite
def triangles(draw):
    """(vertices (n, 3), faces (m, 3)): often a plane over [0, L] x [0, W] dented in the middle, plus
    random triangles whose indices may fall outside the vertices."""
    vertices, faces = [], []
    if draw(st.booleans()):
        length, width = draw(st.integers(1, 40)), draw(st.integers(1, 40))
        dent = -draw(st.sampled_from([0.0, 0.5, 2.0, 50.0]))
        vertices = [[0, 0, 0], [length, 0, 0], [length, width, 0], [0, width, 0], [length / 2, width / 2, dent]]
        faces = [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4]]
    extra = draw(st.lists(st.lists(COORDINATE, min_size=3, max_size=3), max_size=6))
    vertices = np.array(vertices + extra, dtype=float).reshape(-1, 3)
    index = st.integers(-1, len(vertices) + 1)
    faces += draw(st.lists(st.lists(index, min_size=3, max_size=3), max_size=4))
    return vertices, np.array(faces, dtype=np.int64).reshape(-1, 3)


def _stl_binary(vertices, faces):
    corners = vertices[faces % len(vertices)] if len(vertices) else np.zeros((len(faces), 3, 3))
    with np.errstate(over="ignore"):   # float32 holds 1e300 as inf, as a file could
        rows = [np.zeros(3, "<f4").tobytes() + corner.astype("<f4").tobytes() + b"\0\0" for corner in corners]
    return b"\0" * 80 + struct.pack("<I", len(faces)) + b"".join(rows)


def _stl_ascii(vertices, faces):
    lines = ["solid fuzz"]
    for face in faces:
        lines += ["facet normal 0 0 0", "outer loop"]
        lines += [f"vertex {' '.join(repr(float(v)) for v in vertices[i % len(vertices)])}" for i in face
                  if len(vertices)]
        lines += ["endloop", "endfacet"]
    return "\n".join(lines + ["endsolid fuzz", ""]).encode()


def _obj(vertices, faces):
    lines = [f"v {' '.join(repr(float(v)) for v in vertex)}" for vertex in vertices]
    lines += [f"f {' '.join(str(i + 1) for i in face)}" for face in faces]
    return "\n".join(lines + [""]).encode()


def _ply(vertices, faces):
    header = ["ply", "format ascii 1.0", f"element vertex {len(vertices)}", "property float x", "property float y",
              "property float z", f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    body = [" ".join(repr(float(v)) for v in vertex) for vertex in vertices]
    body += ["3 " + " ".join(str(i) for i in face) for face in faces]
    return "\n".join(header + body + [""]).encode()


def _glb(vertices, faces):
    finite = np.all(np.isfinite(vertices), axis=1) & (np.abs(vertices).max(axis=1, initial=0) < 1e30)
    keep = np.all((faces >= 0) & (faces < len(vertices)), axis=1)
    keep &= np.all(finite[np.clip(faces, 0, max(len(vertices) - 1, 0))], axis=1) if len(vertices) else False
    # board frame (mm, z up) to glTF (metres, y up), as the reader expects
    gltf = np.column_stack([vertices[:, 0], vertices[:, 2], -vertices[:, 1]]) / 1000.0 if len(vertices) else vertices
    mesh = trimesh.Trimesh(np.nan_to_num(gltf, posinf=0.0, neginf=0.0), faces[keep], process=False)
    return trimesh.Scene(mesh).export(file_type="glb")


WRITERS = {".stl": _stl_binary, ".obj": _obj, ".ply": _ply, ".glb": _glb}


MESH_KINDS = (".stl", ".stl-ascii", ".obj", ".ply", ".glb")


@st.composite
def mesh_file(draw, kinds=MESH_KINDS):
    vertices, faces = draw(triangles())
    kind = draw(st.sampled_from(kinds))
    data = _stl_ascii(vertices, faces) if kind == ".stl-ascii" else WRITERS[kind](vertices, faces)
    return kind[:4], draw(damaged(data))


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

UNITS = [rhino3dm.UnitSystem.Millimeters] * 3 + [rhino3dm.UnitSystem.Meters, rhino3dm.UnitSystem.Inches,
                                                  rhino3dm.UnitSystem.__members__["None"], rhino3dm.UnitSystem.Parsecs,
                                                  rhino3dm.UnitSystem.Microns]


@st.composite
def rhino_bytes(draw):
    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = draw(st.sampled_from(UNITS))
    for kind in draw(st.lists(st.sampled_from(["mesh", "mesh", "mesh", "point", "curve", "box"]), max_size=3)):
        if kind == "mesh":
            vertices, faces = draw(triangles())
            mesh = rhino3dm.Mesh()
            for x, y, z in vertices.tolist():
                mesh.Vertices.Add(x, y, z)
            for a, b, c in faces.tolist():
                mesh.Faces.AddFace(a, b, c)
            model.Objects.AddMesh(mesh)
        elif kind == "point":
            model.Objects.AddPoint(rhino3dm.Point3d(1, 2, 0))
        elif kind == "curve":
            model.Objects.AddCurve(rhino3dm.LineCurve(rhino3dm.Point3d(0, 0, 0), rhino3dm.Point3d(10, 0, 0)))
        else:
            box = rhino3dm.Box(rhino3dm.BoundingBox(rhino3dm.Point3d(0, 0, -5), rhino3dm.Point3d(10, 10, 0)))
            model.Objects.AddBrep(rhino3dm.Brep.CreateFromBox(box))
    with folder() as where:
        model.Write(str(where / "model.3dm"), 7)
        data = (where / "model.3dm").read_bytes()
    return draw(damaged(data))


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

@st.composite
def target_file(draw):
    kind = draw(st.sampled_from([".npy", ".png", ".mesh", ".3dm"]))
    if kind == ".npy":
        return ".npy", draw(npy_bytes())
    if kind == ".png":
        return ".png", draw(png_bytes())
    if kind == ".3dm":
        return ".3dm", draw(rhino_bytes())
    return draw(mesh_file())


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
