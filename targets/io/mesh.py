"""Mesh targets (STL, OBJ, PLY, GLB through trimesh): sampling a surface, building the solid.

A mesh target is the carved top surface, or a closed solid of the carved board, in the board
frame: mm, z up, the uncarved top at z = 0 and the carving below it. STL, OBJ and PLY carry
no units or axes and are taken as that frame; GLB follows the glTF specification, metres
with +Y up, converted by a rotation of +90 degrees about x (glTF X, Y, Z = x, z, -y).

`sample` and `solid` are pure array functions; `read` and `write` are the file edges.
"""

import io
import math
import re
import warnings

import numpy as np
import trimesh

from robot_model.files import atomic_output
from robot_model.json_input import load_json
from robot_model.tolerances import TOLERANCES
from targets.board import Board
from targets.errors import TargetError
from targets.heightfield import Heightfield
from targets.io.stl import ascii_stl_problem, check_binary_stl_length

#: Decimals (of a mm) a closed mesh's thickness is rounded to, dropping float32 noise (GLB stores metres).
THICKNESS_DECIMALS = 4
MM_PER_M = 1000.0
#: Rays cast at once when sampling a mesh: about 350 MB of trimesh's working arrays.
RAYS_PER_BLOCK = 1_000_000
#: How far off a whole number of pixels (a fraction of one) a mesh's reach, and how far past the board's
#: edge its corners, may lie: the rounding of float32 files (GLB in metres) and modelling tools.
PIXEL_ROUNDING = 1e-3
#: A GLB file begins with a 12-byte header: magic "glTF", version and the file's total length in bytes,
#: each a little-endian uint32 (glTF 2.0 specification, "Binary glTF Layout", Header).
GLB_MAGIC = b"glTF"
#: The chunk types of a GLB's first (JSON) and second (binary) chunks, as they stand in the file.
GLB_JSON, GLB_BIN = b"JSON", b"BIN\x00"
MAX_COORDINATE_MM = 1e6
"""Largest |coordinate| of a mesh target's corner: a kilometre from the board's corner is no carving, and
trimesh's vertex merging casts coordinates to integers, which overflows (with numpy warnings) near 1e10 mm."""


def sample(vertices: np.ndarray, faces: np.ndarray, pixel_mm: float, board: Board | None = None,
           source: str = "the mesh") -> Heightfield:
    """Sample a surface onto the grid of pixel centres: depth = -z of the highest point above each.

    Parameters
    ----------
    vertices : ndarray, shape (n_vertices, 3)
        Board-frame coordinates (mm).
    faces : ndarray of int, shape (n_faces, 3)
        Triangles, as indices into ``vertices``.
    pixel_mm : float
        Grid pixel size (mm).
    board : Board, optional
        Default: from the origin to the mesh's largest x and y (whole pixels), as thick as the
        mesh if it is closed (a solid of the board), else the Board defaults. A mesh reaching
        past the board (below x = 0 or y = 0, or beyond its length or width) is refused.
    source : str
        What to call the mesh in messages, e.g. its path.

    Returns
    -------
    Heightfield
        Depth (mm), shape (width / pixel_mm, length / pixel_mm).
    """
    vertices, faces = np.asarray(vertices, dtype=float), np.asarray(faces, dtype=np.int64)
    if faces.size == 0:
        raise TargetError(f"{source} holds no triangles; a mesh target must be the carved surface or a closed "
                          "solid of the carved board")
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise TargetError(f"{source} holds vertices of shape {vertices.shape} and triangles of shape {faces.shape}; "
                          "a mesh target needs points of 3 coordinates and triangles of 3 corners")
    _check_triangles(vertices, faces, source)
    # Only the corners of triangles are checked and kept: a stray vertex has no say in the surface.
    used = np.unique(faces)
    vertices, faces = vertices[used], np.searchsorted(used, faces)
    # Merging vertices (process=True) lets trimesh tell a closed solid, whose bottom is the board's.
    mesh = trimesh.Trimesh(vertices, faces, process=True)
    grid = Heightfield.flat(board if board is not None else _reached_board(mesh, pixel_mm, source), pixel_mm)
    _check_on_board(mesh, grid, source)
    z = _top_z(mesh, grid)
    missing = np.isnan(z)
    if missing.any():
        i, j = np.argwhere(missing)[0]
        (x_low, y_low, _), (x_high, y_high, _) = mesh.bounds
        raise TargetError(f"{source} does not cover the board: {missing.sum()} of {z.size} pixel centres have no "
                          f"surface above or below them, the first at x {grid.x_mm[j]:g} mm, y {grid.y_mm[i]:g} mm "
                          f"(the mesh spans x {x_low:g} to {x_high:g} mm, y {y_low:g} to {y_high:g} mm; the board "
                          f"is {grid.board.length_mm:g} x {grid.board.width_mm:g} mm from the origin)")
    if z.max() > TOLERANCES.mesh_top_mm:
        i, j = np.unravel_index(np.argmax(z), z.shape)
        raise TargetError(f"{source} rises {z[i, j]:g} mm above the board's top at x {grid.x_mm[j]:g} mm, "
                          f"y {grid.y_mm[i]:g} mm (pixel [{i}, {j}]); the top must be at z = 0 with the carving "
                          "below it (z up, mm)")
    return grid.with_depth(np.maximum(-z, 0.0))


def _top_z(mesh: trimesh.Trimesh, grid: Heightfield) -> np.ndarray:
    """z of the highest surface over each pixel centre, NaN where there is none; shape of the grid.

    The rays go down in blocks of pixels: trimesh's ray set-up takes some 350 bytes a ray, so a grid
    of millions of pixels would otherwise need gigabytes at once.
    """
    z = np.full(grid.depth_mm.size, np.nan)
    above = max(mesh.bounds[1, 2], 0.0) + 1.0
    for start in range(0, z.size, RAYS_PER_BLOCK):
        pixel = np.arange(start, min(start + RAYS_PER_BLOCK, z.size))
        row, column = np.divmod(pixel, grid.shape[1])
        origins = np.column_stack([grid.x_mm[column], grid.y_mm[row], np.full(pixel.size, above)])
        directions = np.tile([0.0, 0.0, -1.0], (pixel.size, 1))
        # The first hit of a downward ray is the highest surface over the pixel centre: the top.
        hits, ray, _ = mesh.ray.intersects_location(origins, directions, multiple_hits=False)
        z[start + ray] = hits[:, 2]
    return z.reshape(grid.shape)


def solid(heightfield: Heightfield) -> tuple:
    """A closed, watertight solid of the carved board, its top meeting the grid exactly.

    The top is triangulated on vertices at the pixel centres plus the board's edges (x = 0, L
    and y = 0, W carry the edge pixels' depths), so it covers the whole board and a ray at a
    pixel centre hits a vertex; four walls run down to z = -thickness and a fan closes the
    flat bottom. Faces wind counter-clockwise seen from outside.

    Returns
    -------
    vertices : ndarray, shape ((n_rows + 2) * (n_columns + 2) + 2 (n_rows + n_columns + 2) + 1, 3)
        Board-frame coordinates (mm).
    faces : ndarray of int, shape (n_faces, 3)
    """
    board = heightfield.board
    x = np.concatenate([[0.0], heightfield.x_mm, [board.length_mm]])
    y = np.concatenate([[0.0], heightfield.y_mm, [board.width_mm]])
    top_x, top_y = np.meshgrid(x, y)
    top = np.column_stack([top_x.ravel(), top_y.ravel(), -np.pad(heightfield.depth_mm, 1, mode="edge").ravel()])
    index = np.arange(top_x.size).reshape(top_x.shape)
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]
    top_faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)])
    # The top's rim, counter-clockwise seen from above, and a copy of it on the bottom.
    rim = np.concatenate([index[0, :-1], index[:-1, -1], index[-1, :0:-1], index[:0:-1, 0]])
    bottom = np.column_stack([top[rim, :2], np.full(len(rim), -board.thickness_mm)])
    centre = len(top) + len(rim)
    k = np.arange(len(rim))
    upper, upper_next = rim, np.roll(rim, -1)
    lower, lower_next = len(top) + k, len(top) + np.roll(k, -1)
    walls = np.concatenate([np.stack([upper, lower, lower_next], -1), np.stack([upper, lower_next, upper_next], -1)])
    fan = np.stack([np.full(len(rim), centre), lower_next, lower], -1)
    vertices = np.vstack([top, bottom, [[board.length_mm / 2, board.width_mm / 2, -board.thickness_mm]]])
    return vertices, np.concatenate([top_faces, walls, fan])


class ExternalReference(Exception):
    pass


class _NoOtherFiles(trimesh.resolvers.Resolver):
    """The resolver trimesh asks for a file a mesh names (a GLB buffer's ``uri``, an OBJ's ``mtllib``): none is
    read. A target is the one file given, bounded and checked; a sibling it names could be a pipe that never
    ends (the fourth probe's hang) or gigabytes past the size bound. An OBJ's materials are only skipped (trimesh
    goes on without them); a GLB whose geometry lies in another file is refused."""

    def __init__(self, path):
        self.path = path

    def get(self, name):
        raise ExternalReference(f"{self.path} refers to another file, {str(name)[:60]!r}; a target mesh must hold "
                                "its geometry itself (export the GLB with its buffers embedded)")

    def keys(self):
        return []

    def write(self, name, data):
        raise ExternalReference(f"{self.path}: a target is read, never written beside")

    def namespaced(self, namespace):
        return self


def read(path, pixel_mm: float, board: Board | None = None) -> Heightfield:
    """Read an STL, OBJ, PLY or GLB mesh (every geometry in it, placed by its scene graph) and sample it."""
    file_type = path.suffix.lower().lstrip(".")
    if file_type == "obj":
        _check_obj_lines(path)
    elif file_type == "glb":
        _check_glb(path)
    elif file_type == "ply":
        _check_ply_counts(path)
    elif file_type == "stl":
        check_binary_stl_length(path)
    try:
        # Placing the geometries by the scene graph is part of the reading: a damaged file can parse
        # into geometry that cannot be placed (an OBJ vertex of one coordinate, say).
        # Unprocessed: processing drops a NaN or infinite vertex, and the target would be written as if
        # its triangles were not there.
        # Placing a non-finite corner warns in numpy; it is refused by name below, not shown as a warning.
        with np.errstate(invalid="ignore", over="ignore"), warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            with open(path, "rb") as file:
                source = _without_header_comments(file) if file_type == "ply" else file
                mesh = trimesh.load_scene(source, file_type=file_type, resolver=_NoOtherFiles(path),
                                          process=False).to_mesh()
    except ExternalReference as error:
        raise TargetError(str(error)) from None
    # trimesh's parsers raise many kinds of error on a damaged file; each means the same here.
    except Exception as error:
        # trimesh tries an STL as text, then as binary, and tells only the binary reader's complaint:
        # for a file that opens as text, say what is wrong with the text.
        problem = ascii_stl_problem(path) if file_type == "stl" else None
        if problem:
            raise TargetError(f"cannot read {path} as an ASCII STL mesh: {problem}") from error
        first = _first_error(error)
        raise TargetError(f"cannot read {path} as a {file_type.upper()} mesh "
                          f"({type(first).__name__}: {' '.join(str(first).split())})") from error
    vertices = _board_from_gltf(mesh.vertices) if file_type == "glb" else mesh.vertices
    return sample(vertices, mesh.faces, pixel_mm, board, source=str(path))


def write(heightfield: Heightfield, path) -> None:
    """Write the carved board's closed solid as STL, PLY (mm) or GLB (metres, Y up)."""
    file_type = path.suffix.lower().lstrip(".")
    vertices, faces = solid(heightfield)
    if file_type == "glb":
        vertices = _gltf_from_board(vertices)
    mesh = trimesh.Trimesh(vertices, faces, process=False)
    with atomic_output(path, "wb") as file:
        mesh.export(file_obj=file, file_type=file_type)


def _first_error(error: BaseException) -> BaseException:
    """The error a chain began with: trimesh tries one parser after another (a binary STL, then the
    same bytes as text, then a text-encoding guesser it may lack), and the first says what is wrong."""
    while error.__context__ is not None:
        error = error.__context__
    return error


def _check_obj_lines(path) -> None:
    """Refuse what trimesh would read as something else: a face naming vertex 0 (OBJ counts vertices from 1,
    or back from -1, and trimesh reads a 0 as -1, the last vertex, so the face would be sampled as if it were
    whole), and a vertex with a weight ``w`` other than 1 (``v x y z w``: trimesh drops ``w``, so a point at
    infinity, w = 0, or a point to be divided through by its w would be read as the plain x, y, z). A face
    naming a vertex past the file's last (or, counting back, before its first) is refused by its line and
    1-based index, where trimesh would fail on a 0-based one."""
    vertex, first, largest = 0, None, None
    with open(path, "rb") as file:
        for number, raw in enumerate(file, start=1):
            words = raw.split()
            if words[:1] == [b"v"]:
                vertex += 1
                # four numbers are x y z w; six (x y z r g b) carry a colour, which trimesh reads as one
                if len(words) == 5 and _weight(words[4]) != 1.0:
                    shown = raw.decode("ascii", errors="replace").strip()[:60]
                    w = _weight(words[4])
                    meaning = ("is no number" if w is None else "is 0, a point at infinity" if w == 0.0 else
                               "is not divided through here")
                    raise TargetError(f"line {number} of {path} ({shown!r}) gives vertex {vertex} a weight w that "
                                      f"{meaning}; a target's OBJ vertices are points in mm: give x y z, or w = 1")
                continue
            if words[:1] != [b"f"]:
                continue
            if len(words) < 4:   # trimesh drops a face of fewer than 3 corners without a word
                shown = raw.decode("ascii", errors="replace").strip()[:60]
                raise TargetError(f"line {number} of {path} ({shown!r}) gives a face {len(words) - 1} corner(s); a face "
                                  "of a mesh target has 3 or more")
            for corner in words[1:]:
                written = corner.split(b"/")[0]   # a corner is v, v/vt, v//vn or v/vt/vn
                index = written.lstrip(b"+-")
                if index and not index.strip(b"0"):
                    shown = raw.decode("ascii", errors="replace").strip()[:60]
                    raise TargetError(f"line {number} of {path} ({shown!r}) names vertex 0; OBJ vertex indices "
                                      "start at 1 (or count back from -1)")
                if not (index.isascii() and index.isdigit()):
                    continue   # no index: trimesh's reader says what is wrong
                if written.startswith(b"-") and int(index) > vertex:
                    shown = raw.decode("ascii", errors="replace").strip()[:60]
                    raise TargetError(f"line {number} of {path} ({shown!r}) names vertex -{int(index)}, but only "
                                      f"{vertex} vertices come before it; a negative OBJ index counts back from the "
                                      "last vertex given")
                if not written.startswith(b"-") and int(index) > vertex:   # not given yet: perhaps never
                    ahead = (number, raw.decode("ascii", errors="replace").strip()[:60], int(index))
                    first = first or ahead
                    largest = max(largest or ahead, ahead, key=lambda named: named[2])
    # the first face naming a vertex past the file's last, else (past a first that names one given later) the
    # face naming the largest
    beyond = first if first and first[2] > vertex else largest
    if beyond is not None and beyond[2] > vertex:
        number, shown, index = beyond
        raise TargetError(f"line {number} of {path} ({shown!r}) names vertex {index}, but the file has {vertex} "
                          f"{'vertex' if vertex == 1 else 'vertices'}; OBJ vertex indices count from 1 to the number "
                          "of vertices")


#: Bytes of each PLY scalar type (PLY format, Greg Turk's specification and its sized aliases).
PLY_TYPE_BYTES = {"char": 1, "uchar": 1, "int8": 1, "uint8": 1, "short": 2, "ushort": 2, "int16": 2, "uint16": 2,
                  "int": 4, "uint": 4, "int32": 4, "uint32": 4, "float": 4, "float32": 4, "double": 8, "float64": 8}
#: How far into a PLY file its header is looked for (bytes); a header is a few hundred.
PLY_HEADER_BYTES = 64 * 1024


_PLY_HEADER_END = re.compile(rb"^end_header\r?$", re.MULTILINE)


def _without_header_comments(file):
    """The PLY ``file``, or where a header comment holds ``end_header`` (trimesh would end the header there),
    its bytes with the header's comment lines left out: they carry no geometry."""
    head = file.read(PLY_HEADER_BYTES)
    found = _PLY_HEADER_END.search(head)
    file.seek(0)
    if found is None or b"end_header" not in head[:found.start()]:
        return file
    lines = head[:found.start()].splitlines(keepends=True)
    kept = b"".join(line for line in lines if line.split()[:1] != [b"comment"])
    return io.BytesIO(kept + head[found.start():] + file.read()[len(head):])


def _check_ply_counts(path) -> None:
    """Refuse a PLY whose header claims more elements than its data holds: trimesh reads what is there and
    names no mismatch, so 4,000,000,000 vertices claimed and 4 given would be refused as "no triangles".
    An ASCII PLY holds one element a line; a binary one at least its scalar properties' bytes (and a list's
    count) an element. The header's counts must be whole numbers >= 0 and an element's property names
    unique, and each line of an ASCII PLY must hold exactly its element's values: one a scalar property, and
    a list's count followed by that many (trimesh reads a face line `255 0 1 2`, or `3 0 1 2 7 7 7`, as a
    triangle without a word, and the values of a vertex line past its properties are dropped)."""
    with open(path, "rb") as file:
        head = file.read(PLY_HEADER_BYTES)
        # the line that is end_header and nothing else: a comment may hold any text, 'end_header' too
        found = _PLY_HEADER_END.search(head)
        if not head.startswith(b"ply") or found is None:
            return   # not a PLY header trimesh would read: it says why
        end = found.start()
        start = head.find(b"\n", end) + 1 or len(head)
        elements, form = [], None   # [name, count, bytes, [(property, is_list)]]
        for number, line in enumerate(head[:end].decode("ascii", errors="replace").splitlines(), start=1):
            words = line.split()
            shown = " ".join(words)[:60]
            if words[:1] == ["format"] and len(words) > 1:
                form = words[1]
                if words[2:] != ["1.0"]:   # trimesh reads any version as 1.0, the only one there is
                    raise TargetError(f"line {number} of {path} ({shown!r}) gives PLY version "
                                      f"{' '.join(words[2:]) or 'none'}; PLY has version 1.0 alone ('format {form} 1.0')")
            elif words[:1] == ["element"]:
                if len(words) != 3 or not (words[2].isascii() and words[2].isdigit()):
                    raise TargetError(f"line {number} of {path} ({shown!r}) must be 'element NAME COUNT' with a "
                                      "COUNT of ASCII digits, a whole number >= 0; a PLY element cannot be "
                                      "counted otherwise")
                elements.append([words[1], int(words[2]), 0, []])
            elif words[:1] == ["property"] and elements:
                is_list = words[1:2] == ["list"]
                kind = words[2] if is_list and len(words) > 2 else words[1] if len(words) > 1 else ""
                name = words[-1] if len(words) > 2 else ""
                if name and name in [known for known, _ in elements[-1][3]]:
                    raise TargetError(f"line {number} of {path} ({shown!r}) names the property {name!r} of element "
                                      f"{elements[-1][0]!r} twice; a PLY element's property names must be unique")
                elements[-1][2] += PLY_TYPE_BYTES.get(kind, 1)
                elements[-1][3].append((name, is_list))
        if not elements:
            return
        file.seek(start)
        if form == "ascii":
            header_lines = head[:start].count(b"\n")
            rows = ((element, k) for element in elements for k in range(element[1]))
            present, problem = 0, None
            for number, raw in enumerate(file, start=header_lines + 1):
                words = raw.split()
                if not words:
                    continue
                present += 1
                element = next(rows, None)
                if element is not None and problem is None:
                    problem = _ply_line_problem(words, element[0], number, path)
            needed = sum(element[1] for element in elements)
            need, hold = f"one line each ({needed} lines)", f"{present} lines"
        else:
            present, needed = path.stat().st_size - start, sum(count * size for _, count, size, _ in elements)
            need, hold = f"at least {needed} bytes", f"{present} bytes"
    if needed > present:
        claimed = " and ".join(f"{count} {_ply_plural(name, count)}" for name, count, _, _ in elements)
        raise TargetError(f"the header of {path} claims {claimed}, {need}, but the file holds {hold} of data after "
                          "its header; the counts of a PLY header must be those of its data")
    if form == "ascii" and problem:   # after the counts: a line short of them is read as the next element's
        raise TargetError(problem)


def _ply_line_problem(words: list, element: list, number: int, path) -> str | None:
    """Why an ASCII PLY line does not hold exactly the values of its element's properties, or None."""
    name, _, _, properties = element
    shown = b" ".join(words).decode("ascii", errors="replace")
    shown = repr(shown if len(shown) <= 60 else shown[:57] + "...")
    taken = 0
    for property_name, is_list in properties:
        if not is_list:
            taken += 1
            continue
        count = words[taken] if taken < len(words) else b""
        if not (count.isascii() and count.isdigit()):
            return (f"line {number} of {path} ({shown}) gives the list {property_name!r} of a {name} the "
                    f"count {count.decode('ascii', errors='replace')!r}; a list's count must be a whole "
                    "number >= 0")
        given = len(words) - taken - 1
        if name == "face" and int(count) < 3:   # trimesh drops such a face without a word
            return (f"line {number} of {path} ({shown}) gives a face {int(count)} corner(s); a face of a mesh target "
                    "has 3 or more")
        taken += 1 + int(count)
        if taken > len(words):
            return (f"line {number} of {path} ({shown}) gives the list {property_name!r} of a {name} the "
                    f"count {int(count)} but {max(given, 0)} value(s) after it; a list's count must be "
                    "the number of its values")
    if taken != len(words):
        return (f"line {number} of {path} ({shown}) holds {len(words)} values, but the properties of a "
                f"{name} ({', '.join(p for p, _ in properties)}) take {taken}; an ASCII PLY line must "
                "hold exactly its element's values")
    return None


def _ply_plural(name: str, count: int) -> str:
    plural = {"vertex": "vertices", "face": "faces"}.get(name, f"{name} elements")
    return plural if count != 1 else {"vertex": "vertex", "face": "face"}.get(name, f"{name} element")


def _weight(word: bytes) -> float | None:
    """An OBJ vertex's w as a number (None for a word that is none: trimesh's own reader says what is wrong)."""
    try:
        return float(word)
    except ValueError:
        return None


def _is_number(text: str) -> bool:
    try:
        return math.isfinite(float(text))
    except ValueError:
        return False


def _check_triangles(vertices: np.ndarray, faces: np.ndarray, source: str) -> None:
    """Refuse a triangle that names a vertex the mesh lacks, or a corner that is not a finite point."""
    outside = (faces < 0) | (faces >= len(vertices))
    if outside.any():
        k, corner = np.argwhere(outside)[0]
        raise TargetError(f"triangle {k} of {source} names vertex {faces[k, corner]}, but the mesh has "
                          f"{len(vertices)} vertices (0 to {len(vertices) - 1})")
    corners = vertices[faces]
    broken = ~np.isfinite(corners).all(axis=2)
    if broken.any():
        k, corner = np.argwhere(broken)[0]
        raise TargetError(f"triangle {k} of {source} has a corner at {corners[k, corner].tolist()}; every corner "
                          "must be a finite point (mm)")
    far = (np.abs(corners) > MAX_COORDINATE_MM).any(axis=2)
    if far.any():
        k, corner = np.argwhere(far)[0]
        raise TargetError(f"triangle {k} of {source} has a corner at {corners[k, corner].tolist()} mm; every "
                          f"coordinate must be within +-{MAX_COORDINATE_MM:g} mm of the board's corner")
    area = np.linalg.norm(np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]), axis=1) / 2.0
    if not (area > 0.0).any():   # a few slivers are common in exported meshes; all of them is no surface
        raise TargetError(f"all {len(faces)} triangles of {source} are degenerate (zero area: their corners on one "
                          f"line or point; triangle 0 has corners {corners[0].tolist()}); a mesh target must be the "
                          "carved surface or a closed solid of the carved board")


def _reached_board(mesh: trimesh.Trimesh, pixel_mm: float, source: str) -> Board:
    """The board from the origin to the mesh's largest x and y, as thick as a closed mesh."""
    sizes = []
    for name, reach in zip("xy", mesh.bounds[1, :2]):
        count = round(reach / pixel_mm)
        if reach < pixel_mm / 2:
            raise TargetError(f"{source} reaches only to {name} = {reach:g} mm, less than half a {pixel_mm:g} mm pixel "
                              f"past the origin; the board runs from the origin to the mesh's largest x and y, so the "
                              f"mesh must lie over +x and +y from the board's corner (or give the board)")
        if abs(count * pixel_mm - reach) > PIXEL_ROUNDING * pixel_mm:
            raise TargetError(f"{source} reaches {name} = {reach:g} mm, which is not a whole number of {pixel_mm:g} mm "
                              "pixels (the board runs from the origin to the mesh's largest x and y); give a pixel "
                              "size that divides it, or the board")
        sizes.append(count * pixel_mm)
    lowest = mesh.bounds[0, 2]
    if mesh.is_watertight and lowest < 0:
        return Board(*sizes, thickness_mm=round(float(-lowest), THICKNESS_DECIMALS))
    return Board(*sizes)


def _check_on_board(mesh: trimesh.Trimesh, grid: Heightfield, source: str) -> None:
    """Refuse a mesh that reaches past the board: the grid samples the board alone, so a relief
    off it would be dropped without a word (docs: the mesh is in the board frame, on the board)."""
    board, slack = grid.board, PIXEL_ROUNDING * grid.pixel_mm
    (x_low, y_low, _), (x_high, y_high, _) = mesh.bounds
    if x_low >= -slack and y_low >= -slack and x_high <= board.length_mm + slack and y_high <= board.width_mm + slack:
        return
    outside = ((mesh.vertices[:, 0] < -slack) | (mesh.vertices[:, 1] < -slack)
               | (mesh.vertices[:, 0] > board.length_mm + slack) | (mesh.vertices[:, 1] > board.width_mm + slack))
    x, y, _ = mesh.vertices[np.argmax(outside)]
    raise TargetError(f"{source} reaches off the board: it spans x {x_low:g} to {x_high:g} mm, y {y_low:g} to "
                      f"{y_high:g} mm (a corner at x {x:g} mm, y {y:g} mm), but the board runs x 0 to "
                      f"{board.length_mm:g} mm, y 0 to {board.width_mm:g} mm; a mesh target lies on the board, in "
                      "the board frame (the origin at a corner of its top), and what lies off it would be dropped")


def _check_glb(path) -> None:
    """Refuse a GLB that lies about its own layout, before trimesh reads it (glTF 2.0 specification,
    "Binary glTF Layout"): the header's length must be the file's; the JSON chunk is read as every JSON
    input of the project is (:func:`robot_model.json_input.load_json`: nesting within 64 levels, no key
    twice in an object); and each embedded buffer's ``byteLength`` must fit in the BIN chunk that holds it,
    as each buffer view must fit in its buffer, or the geometry read is not the geometry the file claims."""
    with open(path, "rb") as file:
        header = file.read(20)
        if len(header) < 12 or header[:4] != GLB_MAGIC:
            return   # not a GLB at all: trimesh says so in its own words
        declared, actual = int.from_bytes(header[8:12], "little"), path.stat().st_size
        if declared != actual:
            raise TargetError(f"the GLB header of {path} gives the file's length as {declared} bytes, but the file is "
                              f"{actual} bytes; the glTF 2.0 specification makes the header's length the total "
                              "length of the file")
        if len(header) < 20 or header[16:20] != GLB_JSON:
            return   # trimesh refuses a GLB without its JSON chunk first
        json_bytes = int.from_bytes(header[12:16], "little")
        text = file.read(json_bytes)
        binary = file.read(8)
        binary_bytes = int.from_bytes(binary[:4], "little") if binary[4:8] == GLB_BIN else 0
    try:
        document = load_json(text.decode("utf-8"), f"the JSON chunk of {path}", TargetError)
    except UnicodeDecodeError as error:
        raise TargetError(f"the JSON chunk of {path} is not UTF-8 text ({error.reason} at byte {error.start}); "
                          "the glTF 2.0 specification makes it UTF-8 JSON") from None
    if not isinstance(document, dict):
        return   # trimesh refuses a document that is no object
    buffers = document.get("buffers") if isinstance(document.get("buffers"), list) else []
    for k, buffer in enumerate(buffers):
        if not isinstance(buffer, dict) or "uri" in buffer:
            continue   # a buffer in another file is refused by the resolver
        length = buffer.get("byteLength")
        if not isinstance(length, int) or isinstance(length, bool) or length < 0 or length > binary_bytes:
            raise TargetError(f"buffer {k} of {path} claims a byteLength of {str(length)[:40]}, but the file's BIN "
                              f"chunk holds {binary_bytes} bytes; an embedded buffer must fit in the BIN chunk "
                              "(glTF 2.0, Binary glTF Layout)")
    views = document.get("bufferViews") if isinstance(document.get("bufferViews"), list) else []
    for k, view in enumerate(views):
        if not isinstance(view, dict) or not isinstance(view.get("buffer"), int):
            continue
        owner = view["buffer"]
        if not 0 <= owner < len(buffers) or not isinstance(buffers[owner], dict):
            raise TargetError(f"bufferView {k} of {path} names buffer {owner}, but the file has {len(buffers)} "
                              "buffers")
        size = buffers[owner].get("byteLength")
        offset, length = view.get("byteOffset", 0), view.get("byteLength")
        if all(isinstance(n, int) and not isinstance(n, bool) for n in (size, offset, length)) \
                and not (offset >= 0 and length >= 0 and offset + length <= size):
            raise TargetError(f"bufferView {k} of {path} spans bytes {offset} to {offset + length} of buffer "
                              f"{owner}, which holds {size}; a buffer view must lie within its buffer")


def _gltf_from_board(vertices: np.ndarray) -> np.ndarray:
    """Board frame (mm, z up) to glTF (metres, +Y up), shape (n, 3) to (n, 3)."""
    x, y, z = vertices.T
    return np.column_stack([x, z, -y]) / MM_PER_M


def _board_from_gltf(vertices: np.ndarray) -> np.ndarray:
    """glTF (metres, +Y up) to the board frame (mm, z up), shape (n, 3) to (n, 3)."""
    x, y, z = vertices.T
    return np.column_stack([x, -z, y]) * MM_PER_M
