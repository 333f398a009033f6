"""The outside probe's class of data once silently dropped or normalised (issue 14), generated: any
number cell of a dataset or a fiducials file respelled so that ``float`` still reads it (an
underscore, another script's digits, spaces beyond ASCII), any text cell of a dataset with any
control character anywhere, meshes of every format with NaN or an infinity at any corner, PNG text
fields out of range.

Every input is invalid by construction (`fuzz_invalid`): each must be refused in one line naming
the row and column, the line, or the triangle and its corner (`fuzz_harness.must_refuse`).
"""

import csv
import io
import json
import math
import struct
import tempfile
from pathlib import Path

import numpy as np
import pytest
import rhino3dm
import trimesh
from hypothesis import strategies as st
from PIL import Image, PngImagePlugin

from fuzz_files import mesh_bytes
from fuzz_harness import must_refuse, run_fuzz
from fuzz_invalid import line_breaks, respelled_numbers, with_control_characters
from fuzz_valid import valid_rows
from nets.dataset import load_dataset
from nets.dataset_rules import TEXT_COLUMNS
from nets.recordings.fiducials import read_fiducials
from targets.board import SPECIES_NAMES
from targets.io import load_target

# Meshes with an infinite corner overflow in trimesh as it places them, before the reader refuses them.
pytestmark = pytest.mark.filterwarnings("ignore::RuntimeWarning")


# ---- dataset and fiducials cells respelled, dataset text with control characters -----------------

@st.composite
def datasets_with_one_bad_cell(draw):
    """(CSV bytes, column, row, cell): a valid dataset with one cell broken: a number respelled (an
    underscore, another script's digits, spaces beyond ASCII), or cut_id or session text holding a
    control character anywhere."""
    header, rows = draw(valid_rows())
    r = draw(st.integers(0, len(rows) - 1))
    column = draw(st.sampled_from(header))
    c = header.index(column)
    rows[r][c] = draw(with_control_characters(rows[r][c]) if column in TEXT_COLUMNS else respelled_numbers(rows[r][c]))
    text = io.StringIO()
    # lines end in \r\n, so that the writer quotes a cell holding either (with \n alone, a lone \r is
    # written bare, and the reader rightly takes it for a line break)
    csv.writer(text, lineterminator="\r\n").writerows([header] + rows)
    return text.getvalue().encode("utf-8"), column, r, rows[r][c]


def load_bad_cell(case):
    data, column, r, cell = case
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "runs.csv"
        path.write_bytes(data)
        line = r + 2 + line_breaks(cell)   # the header is line 1; a quoted line break starts a line
        must_refuse("dataset cell respelled or with a control character", lambda: load_dataset(path),
                    f"{column} in row {r + 1} (line {line} of", f"is {cell!r}")


FIDUCIALS = (Path(__file__).resolve().parents[1] / "fixtures" / "recording" / "fiducials.csv").read_text()


@st.composite
def fiducials_with_one_respelled_cell(draw):
    """(text, line, column): the sample's fiducials with one coordinate respelled (no spaces: the
    recordings' reader strips its cells, as it strips ' ')."""
    rows = [row for row in csv.reader(io.StringIO(FIDUCIALS)) if row]
    r, c = draw(st.integers(1, len(rows) - 1)), draw(st.integers(1, len(rows[0]) - 1))
    rows[r][c] = draw(respelled_numbers(rows[r][c], ways=("underscore", "digits")))
    text = io.StringIO()
    csv.writer(text, lineterminator="\n").writerows(rows)
    return text.getvalue(), r + 1, c + 1


def read_respelled_fiducials(case):
    text, line, column = case
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "fiducials.csv"
        path.write_text(text, encoding="utf-8")
        must_refuse("fiducials cell respelled (read_fiducials)", lambda: read_fiducials(path),
                    f"in line {line}, column {column} of")


def test_dataset_cells_respelled_or_with_control_characters_are_refused_naming_the_cell():
    run_fuzz(load_bad_cell, 60, case=datasets_with_one_bad_cell())


def test_fiducials_cells_respelled_are_refused_naming_the_cell():
    run_fuzz(read_respelled_fiducials, 30, case=fiducials_with_one_respelled_cell())


# ---- meshes with a non-finite corner -------------------------------------------------------------

@st.composite
def meshes_with_broken_corners(draw):
    """(vertices (n, 3), faces (m, 3)): a grid of 2 to 4 by 2 to 4 points a whole number of mm apart,
    dented below the top, two triangles a cell in a drawn order, and one to three coordinates of any
    vertices NaN or infinite."""
    nx, ny, step = draw(st.integers(2, 4)), draw(st.integers(2, 4)), draw(st.integers(1, 10))
    vertices = np.array([[i * step, j * step, -draw(st.integers(0, 2)) if 0 < i < nx - 1 and 0 < j < ny - 1 else 0]
                         for j in range(ny) for i in range(nx)], dtype=float)
    cells = [(j * nx + i, j * nx + i + 1, (j + 1) * nx + i + 1, (j + 1) * nx + i)
             for j in range(ny - 1) for i in range(nx - 1)]
    faces = np.array([face for a, b, c, d in cells for face in ((a, b, c), (a, c, d))])
    faces = faces[draw(st.permutations(range(len(faces))))]
    for _ in range(draw(st.integers(1, 3))):
        vertices[draw(st.integers(0, len(vertices) - 1)), draw(st.integers(0, 2))] = \
            draw(st.sampled_from([math.nan, math.inf, -math.inf]))
    return vertices, faces


def _glb_as_is(vertices, faces) -> bytes:
    """A GLB holding the vertices as they are, NaN and infinities too (board mm to glTF metres, y up).

    Its binary buffer keeps them; the accessors' ``min`` and ``max`` in its JSON chunk, which trimesh
    writes from the same vertices, are set to 0 where they are not finite, as JSON has no NaN (a JSON
    chunk that holds one is refused as such, before any vertex is read)."""
    gltf = np.column_stack([vertices[:, 0], vertices[:, 2], -vertices[:, 1]]) / 1000.0
    data = trimesh.Scene(trimesh.Trimesh(gltf, faces, process=False)).export(file_type="glb")
    json_length = struct.unpack_from("<I", data, 12)[0]
    document = json.loads(data[20:20 + json_length])
    for accessor in document.get("accessors", []):
        for key in ("min", "max"):
            if key in accessor:
                accessor[key] = [v if math.isfinite(v) else 0.0 for v in accessor[key]]
    chunk = json.dumps(document, separators=(",", ":")).encode()
    chunk += b" " * (-len(chunk) % 4)
    rest = data[20 + json_length:]
    return struct.pack("<III", 0x46546C67, 2, 12 + 8 + len(chunk) + len(rest)) + struct.pack("<I", len(chunk)) + \
        data[16:20] + chunk + rest


def _rhino(vertices, faces) -> bytes:
    """A Rhino file of one mesh, in millimetres."""
    mesh = rhino3dm.Mesh()
    for vertex in vertices.tolist():
        mesh.Vertices.Add(*vertex)
    for face in faces.tolist():
        mesh.Faces.AddFace(*face)
    model = rhino3dm.File3dm()
    model.Settings.ModelUnitSystem = rhino3dm.UnitSystem.Millimeters
    model.Objects.AddMesh(mesh)
    with tempfile.TemporaryDirectory() as name:
        model.Write(str(Path(name) / "t.3dm"), 7)
        return (Path(name) / "t.3dm").read_bytes()


#: Writers of files that keep a NaN or an infinite vertex; the other kinds as `fuzz_files` writes them.
AS_IS = {".glb": _glb_as_is, ".3dm": _rhino}


def load_broken_mesh(kind, mesh):
    vertices, faces = mesh
    data = AS_IS[kind](vertices, faces) if kind in AS_IS else mesh_bytes(kind, vertices, faces)
    broken = ~np.isfinite(vertices[faces]).all(axis=2)
    k = int(np.flatnonzero(broken.any(axis=1))[0])   # the first triangle, in file order, with a broken corner
    corner = vertices[faces[k, np.flatnonzero(broken[k])[0]]]
    # GLB stores metres as float32: the finite coordinates come back a hair off whole mm
    named = ["has a corner at [", repr(float(corner[~np.isfinite(corner)][0]))] if kind == ".glb" else \
        [f"has a corner at {corner.tolist()}"]
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / f"t{kind[:4]}"
        path.write_bytes(data)
        must_refuse(f"mesh target {kind} with a broken corner", lambda: load_target(path, pixel_mm=1.0),
                    f"triangle {k} of {path} ", *named)


@pytest.mark.parametrize("kind", [".stl", ".stl-ascii", ".obj", ".ply", ".glb", ".3dm"])
def test_meshes_with_a_nan_or_infinite_corner_are_refused_naming_the_triangle(kind):
    run_fuzz(lambda mesh: load_broken_mesh(kind, mesh), 10, mesh=meshes_with_broken_corners())


# ---- PNG text fields out of range ----------------------------------------------------------------

PNG_KEY = "adaptive-carving:"
PNG_FIELDS = {"pixel_mm": "1.0", "full_scale_depth_mm": "2.0", "thickness_mm": "40.0", "grain_direction_deg": "0.0"}


def _png(fields: dict) -> bytes:
    info = PngImagePlugin.PngInfo()
    for key, value in fields.items():
        info.add_text(PNG_KEY + key, value)
    buffer = io.BytesIO()
    Image.fromarray(np.full((3, 4), 200, np.uint8)).save(buffer, format="PNG", pnginfo=info)
    return buffer.getvalue()


NOT_POSITIVE = st.floats(max_value=0.0) | st.just(math.nan) | st.just(math.inf)


@st.composite
def pngs_with_a_field_out_of_range(draw):
    """(PNG bytes, named): a grey PNG whose text fields are valid but one: a species no board has, a pixel
    size outside [0.01, 50] mm, a depth or thickness <= 0 or not finite, a grain not finite, or a
    number field holding text that is no number."""
    fields = dict(PNG_FIELDS)
    way = draw(st.sampled_from(["species", "pixel", "depth", "thickness", "grain", "not a number"]))
    if way == "species":
        fields["species"] = draw(st.text(max_size=10).filter(lambda t: t not in SPECIES_NAMES and "\x00" not in t))
        return _png(fields), [f"the text field {PNG_KEY}species of "]
    if way == "not a number":
        key = draw(st.sampled_from(sorted(PNG_FIELDS)))
        fields[key] = draw(st.text(max_size=6).filter(lambda t: "\x00" not in t and not _reads_as_float(t)))
        return _png(fields), [f"text field {PNG_KEY}{key} is {fields[key]!r}; it must be a number"]
    key, value, named = {
        "pixel": ("pixel_mm", draw(st.floats(0.0, 0.01, exclude_min=True, exclude_max=True)
                                   | st.floats(50.0, 1e300, exclude_min=True) | NOT_POSITIVE), "pixel size is "),
        "depth": ("full_scale_depth_mm", draw(NOT_POSITIVE), "full-scale depth "),
        "thickness": ("thickness_mm", draw(NOT_POSITIVE), "board thickness_mm is "),
        "grain": ("grain_direction_deg", draw(st.sampled_from([math.nan, math.inf, -math.inf])),
                  "board grain_direction_deg is "),
    }[way]
    fields[key] = repr(value)
    # a pixel size <= 0 or not finite is refused as the board it makes ("board length_mm is -4.0"),
    # which does not name the field: only the refusal is asked of it here
    return _png(fields), [named] if way != "pixel" or 0.0 < value < math.inf else []


def _reads_as_float(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def load_png(case):
    data, named = case
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "t.png"
        path.write_bytes(data)
        must_refuse("PNG target with a text field out of range", lambda: load_target(path), *named)


def test_png_text_fields_out_of_range_are_refused():
    run_fuzz(load_png, 40, case=pngs_with_a_field_out_of_range())


# ---- numbers respelled: a bug, refused once it is fixed ------------------------------------------

@st.composite
def pngs_with_a_number_respelled(draw):
    """(PNG bytes, field): valid text fields, one number respelled the ways `respelled_numbers` makes."""
    key = draw(st.sampled_from(sorted(PNG_FIELDS)))
    return _png(dict(PNG_FIELDS, **{key: draw(respelled_numbers(PNG_FIELDS[key]))})), key


def load_respelled_png(case):
    data, key = case
    with tempfile.TemporaryDirectory() as name:
        path = Path(name) / "t.png"
        path.write_bytes(data)
        must_refuse("PNG target with a number field respelled", lambda: load_target(path), f"{PNG_KEY}{key}")


def test_png_number_fields_respelled_are_refused_naming_the_field():
    run_fuzz(load_respelled_png, 10, case=pngs_with_a_number_respelled())
