"""Scan meshes on disk (STL, PLY, OBJ through trimesh): reading one, and writing a synthetic one.

A photogrammetric reconstruction is written as a triangle mesh in a frame of the software's
choosing; OBJ files carry texture coordinates, normals and a material library beside the
vertices, which only the vertices and faces of matter here. A synthetic scan, for tests and
fixtures, is the carved top of a board and the upper part of its sides, each vertex moved by
Gaussian noise like a photogrammetric surface's (close-range photogrammetry reaches about
0.1 mm RMSE, docs/workshop.md), then placed in a scan's frame by a rigid transform.
"""

from pathlib import Path

import numpy as np
import trimesh

from nets.errors import ScanError
from nets.recordings.removal_field import RemovalField
from nets.recordings.scan_register import checked_points, checked_rigid_transform
from robot_model.files import MiB, atomic_output, bounded_input

MAX_SCAN_BYTES = 1024 * MiB
"""The largest scan mesh read; checked before reading."""

MESH_TYPES = ("stl", "ply", "obj")
#: Millimetres per unit of each length unit a scan may be written in.
MM_PER_UNIT = {"mm": 1.0, "cm": 10.0, "m": 1000.0, "in": 25.4}
#: Inset (mm) of the default fiducials from the board's corners.
FIDUCIAL_INSET_MM = 5.0


def read_scan_mesh(path, units: str = "mm") -> tuple:
    """Read a scan's triangles, every geometry of the file placed by its scene graph, in mm.

    Returns
    -------
    vertices : ndarray, shape (n, 3)
        In the scan's own frame (mm).
    faces : ndarray of int, shape (m, 3)

    Raises
    ------
    ScanError
        Naming the file and the problem: an unknown type or unit, an unreadable file, no
        triangles (empty, a point cloud or lines), a vertex that is not finite, or a triangle
        naming a vertex the file does not hold.
    """
    path = Path(path)
    file_type = _mesh_type(path)
    scale = _unit_scale(units, path)
    bounded_input(path, MAX_SCAN_BYTES, "scan", ScanError)
    if path.is_dir():   # trimesh, handed a folder, fails in its own terms ("'str' object has no attribute ...")
        raise ScanError(f"scan {path} is a folder, not a file")
    if file_type == "ply":
        _check_ply_vertex(path)
    try:
        # Unprocessed, so that a NaN vertex is seen rather than silently dropped.
        scene = trimesh.load_scene(path, file_type=file_type, process=False)
    # trimesh's parsers raise many kinds of error on a damaged file; each means the same here.
    except Exception as error:
        raise ScanError(f"cannot read scan {path} as {file_type.upper()} ({type(error).__name__}: {error})") from error
    meshes = [g for g in scene.dump() if isinstance(g, trimesh.Trimesh) and len(g.faces)]
    if not meshes:
        kinds = sorted({type(g).__name__ for g in scene.geometry.values()})
        held = f"only {', '.join(kinds)}" if kinds else "nothing readable"
        raise ScanError(f"scan {path} holds no triangles ({held}); a scan must be a triangle mesh of the carved board")
    vertices = np.concatenate([m.vertices for m in meshes]) * scale
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    faces = np.concatenate([m.faces + offset for m, offset in zip(meshes, offsets)])
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise ScanError(f"scan {path} has {int(bad.sum())} vertices that are not finite, the first vertex {k} at "
                        f"{vertices[k].tolist()}; every vertex must be a finite point")
    # Unprocessed, a damaged file's triangles may name vertices it does not hold.
    outside = (faces < 0) | (faces >= len(vertices))
    if outside.any():
        k, corner = np.argwhere(outside)[0]
        raise ScanError(f"scan {path}: triangle {k} names vertex {faces[k, corner]}, but the scan has {len(vertices)} "
                        f"vertices (0 to {len(vertices) - 1})")
    return vertices, faces


#: How far into a PLY scan its header is looked for (bytes); a header is a few hundred.
PLY_HEADER_BYTES = 64 * 1024


def _check_ply_vertex(path: Path) -> None:
    """Refuse a PLY scan whose header gives no ``vertex`` element with properties x, y and z: a PLY vertex's
    position is those three (Turk's PLY format, the vertex element), and trimesh, missing one, fails with a
    bare ``KeyError: 'y'``. A header trimesh cannot find is left for it to name."""
    with open(path, "rb") as file:
        head = file.read(PLY_HEADER_BYTES)
    end = head.find(b"end_header")
    if not head.startswith(b"ply") or end < 0:
        return
    properties, element = {}, None
    for line in head[:end].decode("ascii", errors="replace").splitlines():
        words = line.split()
        if words[:1] == ["element"] and len(words) > 1:
            element = words[1]
            properties.setdefault(element, [])
        elif words[:1] == ["property"] and element is not None and len(words) > 2:
            properties[element].append(words[-1])
    if "vertex" not in properties:
        raise ScanError(f"cannot read scan {path} as PLY: its header gives no 'vertex' element (it gives "
                        f"{', '.join(repr(name[:20]) for name in properties) or 'none'}); a scan's vertices are a "
                        "PLY 'vertex' element with properties x, y and z")
    missing = [axis for axis in "xyz" if axis not in properties["vertex"]]
    if missing:
        given = ", ".join(repr(name[:20]) for name in properties["vertex"][:8]) or "none"
        noun = "properties" if len(missing) > 1 else "property"
        raise ScanError(f"cannot read scan {path} as PLY: its vertices lack the {noun} {', '.join(missing)} (they "
                        f"have {given}); a PLY vertex's position is its properties x, y and z")


def write_synthetic_scan(removal: RemovalField, path, *, rng: np.random.Generator, noise_sd_mm: float = 0.1,
                         board_to_scan=None, fiducials_board_mm=None, fiducial_sd_mm: float | None = None,
                         side_depth_mm: float = 10.0, units: str = "mm") -> np.ndarray:
    """Write a noisy 'scan' of a carved board as STL, PLY or OBJ (by the extension), atomically.

    The top is triangulated on the pixel centres plus the board's edges (which carry the
    edge pixels' depths) at z = -depth; pixels that are NaN leave a hole. The sides run down
    ``side_depth_mm`` in rows one pixel apart, as a scan of a board lying on a table shows
    them. Every vertex then moves by Gaussian noise, and the whole by ``board_to_scan``.

    Parameters
    ----------
    removal : RemovalField
        The carving to scan.
    path : str or Path
        ``.stl``, ``.ply`` or ``.obj``.
    rng : numpy.random.Generator
        Source of the noise.
    noise_sd_mm : float
        Standard deviation of each vertex coordinate's noise (mm).
    board_to_scan : ndarray, shape (4, 4), optional
        Rigid transform (mm) from the board frame to the scan's; default the identity.
    fiducials_board_mm : ndarray, shape (k, 3), optional
        Fiducials on the board; default four on the top, 5 mm in from its corners.
    fiducial_sd_mm : float, optional
        Noise of each fiducial coordinate as the scan finds it (mm); default ``noise_sd_mm``.
    side_depth_mm : float
        How far down the sides the scan reaches (mm); 0 scans the top alone.
    units : str
        Length unit of the written file: ``mm``, ``cm``, ``m`` or ``in``.

    Returns
    -------
    ndarray, shape (k, 3)
        The fiducials where the scan finds them, in its frame and in ``units``.

    Examples
    --------
    >>> import numpy as np, tempfile, pathlib
    >>> field = RemovalField(np.zeros((20, 40)), 0.5)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "scan.stl"
    >>> write_synthetic_scan(field, path, rng=np.random.default_rng(0)).shape
    (4, 3)
    >>> vertices, faces = read_scan_mesh(path)
    >>> bool(abs(vertices[:, 0].max() - 20.0) < 1.0)
    True
    """
    path = Path(path)
    file_type = _mesh_type(path)
    scale = _unit_scale(units, path)
    transform = np.eye(4) if board_to_scan is None else checked_rigid_transform(board_to_scan, "board_to_scan",
                                                                                 str(path))
    sd = noise_sd_mm if fiducial_sd_mm is None else fiducial_sd_mm
    for name, value in (("noise_sd_mm", noise_sd_mm), ("fiducial_sd_mm", sd), ("side_depth_mm", side_depth_mm)):
        if not np.isfinite(value) or value < 0:
            raise ScanError(f"{name} of synthetic scan {path} is {value}; it must be >= 0 mm")
    if fiducials_board_mm is None:
        inset = FIDUCIAL_INSET_MM
        fiducials_board_mm = [[x, y, 0.0] for x, y in ((inset, inset), (removal.length_mm - inset, inset),
                                                        (removal.length_mm - inset, removal.width_mm - inset),
                                                        (inset, removal.width_mm - inset))]
    fiducials = checked_points(fiducials_board_mm, "fiducials_board_mm", f"synthetic scan {path}")
    vertices, faces = board_surface(removal, side_depth_mm)
    vertices = vertices + rng.normal(0.0, noise_sd_mm, vertices.shape)
    found = fiducials + rng.normal(0.0, sd, fiducials.shape)

    def to_scan(points):
        return (points @ transform[:3, :3].T + transform[:3, 3]) / scale

    mesh = trimesh.Trimesh(to_scan(vertices), faces, process=False)
    with atomic_output(path, "wb") as file:
        mesh.export(file_obj=file, file_type=file_type)
    return to_scan(found)


def board_surface(removal: RemovalField, side_depth_mm: float = 10.0) -> tuple:
    """The carved top (z = -depth) and the upper sides of a board, as triangles in the board frame.

    Returns
    -------
    vertices : ndarray, shape (n, 3)
        Board-frame points (mm): the top's grid of (ny + 2) x (nx + 2), then the sides' rows.
    faces : ndarray of int, shape (m, 3)
        Counter-clockwise seen from outside; none touches a pixel that is NaN.
    """
    field = removal
    x = np.concatenate([[0.0], field.x_mm, [field.length_mm]])
    y = np.concatenate([[0.0], field.y_mm, [field.width_mm]])
    grid_x, grid_y = np.meshgrid(x, y)
    top = np.column_stack([grid_x.ravel(), grid_y.ravel(), -np.pad(field.depth_mm, 1, mode="edge").ravel()])
    index = np.arange(grid_x.size).reshape(grid_x.shape)
    a, b, c, d = index[:-1, :-1], index[:-1, 1:], index[1:, 1:], index[1:, :-1]
    faces = [np.stack([a, b, c], -1).reshape(-1, 3), np.stack([a, c, d], -1).reshape(-1, 3)]
    vertices = [top]
    rows = int(np.ceil(side_depth_mm / field.pixel_mm)) if side_depth_mm > 0 else 0
    if rows:
        # The rim of the top, counter-clockwise seen from above, repeated down the sides.
        rim = np.concatenate([index[0, :-1], index[:-1, -1], index[-1, :0:-1], index[:0:-1, 0]])
        levels = np.linspace(0.0, side_depth_mm, rows + 1)[1:]
        side = np.concatenate([np.column_stack([top[rim, :2], np.full(len(rim), -level)]) for level in levels])
        vertices.append(side)
        ring = np.vstack([rim, len(top) + np.arange(rows * len(rim)).reshape(rows, len(rim))])
        upper, lower = ring[:-1], ring[1:]
        upper_next, lower_next = np.roll(upper, -1, axis=1), np.roll(lower, -1, axis=1)
        faces += [np.stack([upper, lower, lower_next], -1).reshape(-1, 3),
                  np.stack([upper, lower_next, upper_next], -1).reshape(-1, 3)]
    vertices, faces = np.vstack(vertices), np.concatenate(faces)
    seen = np.isfinite(vertices[:, 2])
    faces = faces[seen[faces].all(axis=1)]
    renumber = np.cumsum(seen) - 1
    return vertices[seen], renumber[faces]


def _mesh_type(path: Path) -> str:
    file_type = path.suffix.lower().lstrip(".")
    if file_type not in MESH_TYPES:
        raise ScanError(f"scan {path} has the extension {path.suffix!r}; a scan must be one of "
                        f"{', '.join('.' + t for t in MESH_TYPES)}")
    return file_type


def _unit_scale(units: str, path: Path) -> float:
    if units not in MM_PER_UNIT:
        raise ScanError(f"units of scan {path} is {units!r}; it must be one of {', '.join(MM_PER_UNIT)}")
    return MM_PER_UNIT[units]
