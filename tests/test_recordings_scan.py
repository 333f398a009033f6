"""Scans of carved boards: grooves of known shape written as noisy meshes, registered, measured back.

The oracle is a groove built here, independently of ``nets.recordings``: the gouge's circular
section (``robot_model.gouge``) swept along a straight and a circular path, its depth rising
from the surface like the workshop's entry, undulating, and ending abruptly 2 mm past the
last frame. Its depth, width (the gouge's chord at the depth) and carved length (from where
the depth passes 0.2 mm to the end) are known in closed form.

Tolerances, and why (noise 0.1 mm on every vertex coordinate, the photogrammetric RMSE of
docs/workshop.md; pixels of 0.5 mm):

- Registration moves the board's top: a point on it reads a removal off by the vertical
  error ``delta`` there, known here from the true pose. Its depth then reads ``d - delta``
  and its width is the chord at that depth; the checks below compare with those.
- depth: 0.02 mm from the grid (bilinear between pixel centres on the exact field) plus 5 SD
  of the fitted bottom's noise. The ray-cast surface carries about 0.09 mm of noise
  (a blend of three vertices, plus the lateral noise times the slope); the parabola
  averages about 12 pixels (3 mm across, 1 mm along), with an inflation of 1.5 for fitting
  a parabola: 0.09 / sqrt(12) * 1.5 = 0.039 mm. 0.02 + 5 * 0.039 = 0.215 mm.
- width: 0.1 mm from the grid (a groove's rim lies inside a pixel, and the bilinear field
  cuts its corner; the edges are taken a quarter of the depth down, clear of it) plus 5 SD
  of the two edges. Each edge's crossing moves by the noise over the section's slope there,
  averaged over about 2 pixels along: 0.09 / (sqrt(2) slope), and the two edges add in
  quadrature; the slope is the gouge's at the edge level.
- length: one pixel for the abrupt end (the bilinear field smears it over a pixel), half a
  pixel for the entry's crossing on the grid, 4 SD of the entry's crossing (0.09 mm of
  unaveraged noise over the entry's slope of about 0.5 mm/mm: 0.18 mm), and the
  registration's ``delta`` over that slope.
- registration: each fiducial carries 0.1 mm per coordinate; with four of them the fit
  places a board corner to about 0.13 mm (3-D), so within 4 SD: 0.5 mm. ICP fits thousands
  of points: its corners within 0.1 mm.
"""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from nets.errors import ScanError
from nets.recordings.scan import (RemovalField, ScanLimits, load_scan, measure_cut, sample_removal,
                                  write_synthetic_scan)
from nets.recordings.scan_measure import GrooveGauge
from nets.recordings.scan_mesh import board_surface
from robot_model.gouge import DEFAULT_GOUGE, Gouge
from robot_model.tolerances import TOLERANCES

PIXEL_MM = 0.5
LENGTH_MM, WIDTH_MM = 120.0, 60.0
NOISE_MM = 0.1
FIELD_NOISE_MM = 0.09
ENTRY_MM = 4.0
FIDUCIALS_MM = np.array([[5.0, 5.0, 0.0], [115.0, 5.0, 0.0], [115.0, 55.0, 0.0], [5.0, 55.0, 0.0]])
SMALL_FIDUCIALS_MM = np.array([[5.0, 5.0, 0.0], [35.0, 5.0, 0.0], [35.0, 25.0, 0.0], [5.0, 25.0, 0.0]])
FRAMES_S_MM = np.arange(0.0, 90.01, 2.0)
GROOVE_RUNS_ON_MM = 2.0
FLATTER_GOUGE = Gouge.of_size(20.0, 15.0)

DEPTH_TOLERANCE_MM = 0.02 + 5 * 0.039
WIDTH_GRID_MM = 0.1
LENGTH_TOLERANCE_MM = PIXEL_MM + PIXEL_MM / 2 + 4 * FIELD_NOISE_MM / 0.5
REGISTRATION_MM = {"fiducials": 0.5, "icp": 0.1}


# ---- the oracle groove ------------------------------------------------------------------------

def groove_depth(s_mm):
    """Depth (mm) of the oracle groove at arc length s: rising over ENTRY_MM, undulating 2.5 +- 0.6 mm."""
    s = np.maximum(s_mm, 0.0)
    return (1.0 - np.exp(-s / ENTRY_MM)) * (2.5 + 0.6 * np.sin(2.0 * np.pi * s / 40.0))


def gouge_section(gouge, offset_mm, depth_mm):
    """Removal of a gouge's circular edge with its lowest point ``depth_mm`` deep, ``offset_mm`` across."""
    r = gouge.radius_mm
    inside = (depth_mm > 0) & (np.abs(offset_mm) < r)
    return np.where(inside, np.maximum(depth_mm - r + np.sqrt(np.maximum(r * r - offset_mm**2, 0.0)), 0.0), 0.0)


class Cut:
    """An oracle groove on the board and its frames: what the scan should give back."""

    def __init__(self, gouge, s_mm, across_mm, frames, heading_deg):
        run = FRAMES_S_MM[-1] + GROOVE_RUNS_ON_MM
        depth = np.where((s_mm >= 0) & (s_mm <= run), groove_depth(s_mm), 0.0)
        self.field = RemovalField(gouge_section(gouge, across_mm, depth), PIXEL_MM)
        self.gouge = gouge
        self.x_mm, self.y_mm = frames
        self.heading_deg = heading_deg
        self.depth_mm = groove_depth(FRAMES_S_MM)
        fine = np.linspace(0.0, ENTRY_MM, 400001)
        self.length_mm = run - fine[np.argmax(groove_depth(fine) > TOLERANCES.removal_depth_mm)]

    def expected(self, delta_mm):
        """Depth and width a scan raised by ``delta_mm`` (shape (n,)) at the frames should read."""
        depth = np.maximum(self.depth_mm - delta_mm, 0.0)
        carved = depth > TOLERANCES.removal_depth_mm
        return np.where(carved, depth, 0.0), np.where(carved, self.gouge.width_at_depth(depth), 0.0)

    def width_tolerance(self, depth_mm):
        """Grid plus 5 SD of the width (see the module's notes), shape of ``depth_mm``."""
        r = self.gouge.radius_mm
        rise = 0.75 * depth_mm
        half = np.sqrt(np.maximum(2 * r * rise - rise**2, 1e-9))
        slope = half / np.sqrt(r * r - half * half)
        edge_sd = FIELD_NOISE_MM / (np.sqrt(2.0) * slope)
        return WIDTH_GRID_MM + 5.0 * np.sqrt(2.0) * edge_sd


def _pixel_centres():
    field = RemovalField(np.zeros((round(WIDTH_MM / PIXEL_MM), round(LENGTH_MM / PIXEL_MM))), PIXEL_MM)
    return np.meshgrid(field.x_mm, field.y_mm)


def straight_cut(gouge=DEFAULT_GOUGE):
    x, y = _pixel_centres()
    x0, y0 = 15.0, 30.0
    frames = (x0 + FRAMES_S_MM, np.full_like(FRAMES_S_MM, y0))
    return Cut(gouge, x - x0, y - y0, frames, np.zeros_like(FRAMES_S_MM))


def curved_cut(gouge=FLATTER_GOUGE):
    """A clockwise arc of radius 55 mm about (60, -20) mm, from 150 degrees."""
    x, y = _pixel_centres()
    cx, cy, radius, start = 60.0, -20.0, 55.0, np.deg2rad(150.0)
    angle = start - FRAMES_S_MM / radius
    frames = (cx + radius * np.cos(angle), cy + radius * np.sin(angle))
    s = radius * (start - np.arctan2(y - cy, x - cx))
    return Cut(gouge, s, np.hypot(x - cx, y - cy) - radius, frames, np.rad2deg(angle) - 90.0)


def random_pose(rng):
    """A board-to-scan transform: any rotation, and a shift of up to half a metre."""
    transform = np.eye(4)
    transform[:3, :3] = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
    transform[:3, 3] = rng.uniform(-500.0, 500.0, 3)
    return transform


def coarse_guess(board_to_scan, rng):
    """A scan-to-board pose off by about 2 degrees and 2 mm, about the board's centre."""
    error = np.eye(4)
    error[:3, :3] = Rotation.from_rotvec(rng.normal(0.0, 0.03, 3)).as_matrix()
    centre = np.array([LENGTH_MM / 2, WIDTH_MM / 2, 0.0])
    error[:3, 3] = centre - error[:3, :3] @ centre + rng.normal(0.0, 2.0, 3)
    return error @ np.linalg.inv(board_to_scan)


def board_error(field, board_to_scan):
    """The registration's error as a board-to-board transform (identity when exact)."""
    return field.registration.scan_to_board @ board_to_scan


def moved(transform, points):
    return points @ transform[:3, :3].T + transform[:3, 3]


# ---- measuring on an exact field ---------------------------------------------------------------

@pytest.mark.parametrize("make_cut", [straight_cut, curved_cut])
def test_measure_cut_on_the_exact_field_is_within_the_grid(make_cut):
    cut = make_cut()
    measured = measure_cut(cut.field, cut.x_mm, cut.y_mm, cut.heading_deg)
    depth, width = cut.expected(np.zeros_like(cut.depth_mm))
    np.testing.assert_allclose(measured.depth_mm, depth, atol=0.02)
    np.testing.assert_allclose(measured.width_mm, width, atol=WIDTH_GRID_MM)
    assert abs(measured.length_mm - cut.length_mm) <= PIXEL_MM + PIXEL_MM / 2
    assert measured.depth_mm[0] == 0.0 and measured.width_mm[0] == 0.0   # the entry, not yet 0.2 mm deep
    np.testing.assert_allclose(measured.offset_mm[1:], 0.0, atol=0.05)


def test_a_groove_off_the_path_is_found_and_its_offset_reported():
    cut = straight_cut()
    measured = measure_cut(cut.field, cut.x_mm, cut.y_mm - 1.5, cut.heading_deg)
    np.testing.assert_allclose(measured.offset_mm[1:], 1.5, atol=0.05)
    np.testing.assert_allclose(measured.depth_mm, cut.expected(np.zeros_like(cut.depth_mm))[0], atol=0.02)


def test_an_uncarved_board_reads_no_groove_and_no_length():
    field = RemovalField(np.zeros((120, 240)), PIXEL_MM)
    measured = measure_cut(field, [20.0, 40.0], [30.0, 30.0], [0.0, 0.0])
    assert measured.length_mm == 0.0
    np.testing.assert_array_equal(measured.depth_mm, [0.0, 0.0])
    np.testing.assert_array_equal(measured.width_mm, [0.0, 0.0])


def test_a_hole_in_the_scan_leaves_what_it_hides_unknown():
    cut = straight_cut()
    depth = np.array(cut.field.depth_mm)
    depth[:, 140:150] = np.nan   # x 70 to 75 mm unseen, across the whole groove
    measured = measure_cut(RemovalField(depth, PIXEL_MM), cut.x_mm, cut.y_mm, cut.heading_deg)
    unseen = (cut.x_mm > 70.0 + 1.5) & (cut.x_mm < 75.0 - 1.5)
    assert unseen.any() and np.isnan(measured.depth_mm[unseen]).all()
    seen = (cut.x_mm < 68.0) | (cut.x_mm > 77.0)
    assert np.isfinite(measured.depth_mm[seen]).all()


# ---- scans in a random pose, with noise -------------------------------------------------------

@pytest.mark.parametrize("make_cut", [straight_cut, curved_cut])
@pytest.mark.parametrize("method", ["fiducials", "icp"])
def test_a_noisy_scan_in_any_pose_gives_the_groove_back(make_cut, method, tmp_path):
    rng = np.random.default_rng(7)
    cut = make_cut()
    board_to_scan = random_pose(rng)
    path = tmp_path / "scan.stl"
    found = write_synthetic_scan(cut.field, path, rng=rng, noise_sd_mm=NOISE_MM, board_to_scan=board_to_scan,
                                 fiducials_board_mm=FIDUCIALS_MM)
    if method == "fiducials":
        field = load_scan(path, board_length_mm=LENGTH_MM, board_width_mm=WIDTH_MM,
                          fiducials_board_mm=FIDUCIALS_MM, fiducials_scan_mm=found)
    else:
        field = load_scan(path, board_length_mm=LENGTH_MM, board_width_mm=WIDTH_MM,
                          initial_scan_to_board=coarse_guess(board_to_scan, rng))
    assert field.registration.method == method
    assert field.depth_mm.shape == (120, 240) and not np.isnan(field.depth_mm).any()

    error = board_error(field, board_to_scan)
    corners = np.array([[0, 0, 0], [LENGTH_MM, 0, 0], [LENGTH_MM, WIDTH_MM, 0], [0, WIDTH_MM, 0]], float)
    assert np.linalg.norm(moved(error, corners) - corners, axis=1).max() <= REGISTRATION_MM[method]

    on_top = np.column_stack([cut.x_mm, cut.y_mm, np.zeros_like(cut.x_mm)])
    delta = (moved(error, on_top) - on_top)[:, 2]
    measured = measure_cut(field, cut.x_mm, cut.y_mm, cut.heading_deg)
    depth, width = cut.expected(delta)
    carved = depth > 0.5   # clear of the threshold, where a frame may read carved or not
    np.testing.assert_array_less(np.abs(measured.depth_mm - depth)[carved], DEPTH_TOLERANCE_MM)
    np.testing.assert_array_less(np.abs(measured.width_mm - width)[carved], cut.width_tolerance(depth[carved]))
    entry_slope = 2.5 / ENTRY_MM * 0.8
    assert abs(measured.length_mm - cut.length_mm) <= LENGTH_TOLERANCE_MM + np.abs(delta).max() / entry_slope


def test_icp_without_a_coarse_pose_starts_from_the_scan_axes(tmp_path):
    rng = np.random.default_rng(3)
    cut = straight_cut()
    board_to_scan = np.eye(4)
    board_to_scan[:3, :3] = Rotation.from_euler("zyx", [50.0, 8.0, -6.0], degrees=True).as_matrix()
    board_to_scan[:3, 3] = [-40.0, 250.0, 12.0]
    path = tmp_path / "scan.ply"
    write_synthetic_scan(cut.field, path, rng=rng, board_to_scan=board_to_scan)
    field = load_scan(path, board_length_mm=LENGTH_MM, board_width_mm=WIDTH_MM)
    error = board_error(field, board_to_scan)
    assert np.rad2deg(np.linalg.norm(Rotation.from_matrix(error[:3, :3]).as_rotvec())) < 0.05
    assert np.linalg.norm(error[:3, 3]) < 0.1
    assert 0.8 * NOISE_MM <= field.registration.rms_mm <= 1.2 * NOISE_MM


def test_the_fiducial_fit_reports_its_residual(tmp_path):
    rng = np.random.default_rng(5)
    path = tmp_path / "scan.stl"
    found = write_synthetic_scan(straight_cut().field, path, rng=rng, board_to_scan=random_pose(rng),
                                 fiducials_board_mm=FIDUCIALS_MM, fiducial_sd_mm=0.0)
    field = load_scan(path, board_length_mm=LENGTH_MM, board_width_mm=WIDTH_MM, fiducials_board_mm=FIDUCIALS_MM,
                      fiducials_scan_mm=found)
    assert field.registration.n_points == 4 and field.registration.rms_mm < 1e-6


# ---- formats and units ------------------------------------------------------------------------

def _small_field():
    """A 40 x 30 mm board with one groove of the default gouge, 2 mm deep along y = 15 mm."""
    field = RemovalField(np.zeros((60, 80)), PIXEL_MM)
    x, y = np.meshgrid(field.x_mm, field.y_mm)
    return RemovalField(np.where((x > 8) & (x < 32), gouge_section(DEFAULT_GOUGE, y - 15.0, 2.0), 0.0), PIXEL_MM)


def _round_trip(path, units="mm", rng_seed=0):
    field = _small_field()
    rng = np.random.default_rng(rng_seed)
    found = write_synthetic_scan(field, path, rng=rng, board_to_scan=random_pose(rng),
                                 fiducials_board_mm=SMALL_FIDUCIALS_MM, units=units, noise_sd_mm=0.02)
    return field, load_scan(path, board_length_mm=40, board_width_mm=30, fiducials_board_mm=SMALL_FIDUCIALS_MM,
                            fiducials_scan_mm=found, units=units)


@pytest.mark.parametrize("suffix", [".stl", ".ply", ".obj"])
def test_every_mesh_format_reads_back(suffix, tmp_path):
    field, loaded = _round_trip(tmp_path / f"scan{suffix}")
    # Noise of 0.02 mm on each vertex and fiducial: the surface comes back within 0.15 mm
    # everywhere (the fit's tilt at the board's far corners, 5 SD of the noise, and the
    # pixels on the groove's rim, where a lateral miss meets the steepest slope).
    assert np.nanmax(np.abs(loaded.depth_mm - field.depth_mm)) < 0.15
    assert np.median(np.abs(loaded.depth_mm - field.depth_mm)) < 0.03


def test_a_scan_in_metres_is_read_in_mm(tmp_path):
    field, loaded = _round_trip(tmp_path / "scan.ply", units="m")
    assert np.nanmax(np.abs(loaded.depth_mm - field.depth_mm)) < 0.15
    assert np.abs(trimesh.load_mesh(tmp_path / "scan.ply").vertices).max() < 1.0   # metres in the file


def test_a_photogrammetry_obj_with_textures_normals_and_a_material_reads(tmp_path):
    field = _small_field()
    vertices, faces = board_surface(field)
    lines = ["# exported by a photogrammetry package", "mtllib scan.mtl", "o scan_model"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"vt {x / 40:.6f} {y / 30:.6f}" for x, y, _ in vertices]
    lines += ["vn 0 0 1", "usemtl texture0", "s 1"]
    lines += [f"f {a + 1}/{a + 1}/1 {b + 1}/{b + 1}/1 {c + 1}/{c + 1}/1" for a, b, c in faces]
    path = tmp_path / "scan.obj"
    path.write_text("\n".join(lines) + "\n")
    (tmp_path / "scan.mtl").write_text("newmtl texture0\nKd 1 1 1\nmap_Kd missing_texture.jpg\n")
    loaded = load_scan(path, board_length_mm=40, board_width_mm=30, fiducials_board_mm=SMALL_FIDUCIALS_MM,
                       fiducials_scan_mm=SMALL_FIDUCIALS_MM)
    np.testing.assert_allclose(loaded.depth_mm, field.depth_mm, atol=1e-5)


def test_writing_leaves_no_temporary_file(tmp_path):
    write_synthetic_scan(_small_field(), tmp_path / "scan.stl", rng=np.random.default_rng(0))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scan.stl"]


def test_sampling_leaves_unseen_pixels_nan():
    field = _small_field()
    depth = np.array(field.depth_mm)
    depth[10:20, 30:40] = np.nan
    vertices, faces = board_surface(RemovalField(depth, PIXEL_MM), side_depth_mm=0.0)
    sampled = sample_removal(vertices, faces, depth.shape, PIXEL_MM)
    assert np.isnan(sampled.depth_mm[12:18, 32:38]).all()
    assert not np.isnan(sampled.depth_mm[30:, :]).any()


# ---- refusals ---------------------------------------------------------------------------------

def _load(path, **options):
    options.setdefault("fiducials_board_mm", FIDUCIALS_MM)
    options.setdefault("fiducials_scan_mm", FIDUCIALS_MM)
    return load_scan(path, board_length_mm=LENGTH_MM, board_width_mm=WIDTH_MM, **options)


@pytest.mark.parametrize("name, content, message", [
    ("empty.stl", "", "holds no triangles (nothing readable)"),
    ("garbage.stl", "this is not a mesh at all", "holds no triangles"),
    ("cloud.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                  "property float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n", "holds no triangles (only PointCloud)"),
    ("lines.obj", "v 0 0 0\nv 1 0 0\nl 1 2\n", "holds no triangles"),
    ("nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "1 vertices that are not finite, the first vertex 0"),
    ("broken.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n0\n", "cannot read"),
    ("scan.xyz", "0 0 0\n", "a scan must be one of .stl, .ply, .obj"),
])
def test_a_bad_mesh_is_refused_naming_the_file(name, content, message, tmp_path):
    path = tmp_path / name
    path.write_text(content)
    with pytest.raises(ScanError, match="scan .*" + name) as error:
        _load(path)
    assert message in str(error.value)


def test_a_missing_file_is_refused(tmp_path):
    with pytest.raises(ScanError, match="cannot read scan .*absent.stl"):
        _load(tmp_path / "absent.stl")


@pytest.fixture
def scan_file(tmp_path):
    path = tmp_path / "scan.stl"
    write_synthetic_scan(_small_field(), path, rng=np.random.default_rng(0))
    return path


@pytest.mark.parametrize("board, scan, message", [
    (FIDUCIALS_MM[:2], FIDUCIALS_MM[:2], "2 fiducials given; registration needs at least 3"),
    (FIDUCIALS_MM, FIDUCIALS_MM[:3], "4 fiducials on the board but 3 in the scan"),
    ([[0, 0, 0], [10, 10, 0], [20, 20, 0.001]], [[0, 0, 0], [10, 10, 0], [20, 20, 0]],
     "lie 0.000.* mm \\(RMS\\) from one line; they must spread >= 5 mm"),
    (FIDUCIALS_MM, FIDUCIALS_MM[[1, 0, 2, 3]], "RMS residual of .* mm; it must be <= 1 mm"),
    (FIDUCIALS_MM[:, :2], FIDUCIALS_MM[:, :2], "has shape \\(4, 2\\); it must be \\(k, 3\\)"),
    ([[0, 0, 0], [10, 0, 0], [0, np.nan, 0]], FIDUCIALS_MM[:3], "fiducials_board_mm fiducial 2 is .*nan"),
    (FIDUCIALS_MM[:3], [[0, 0, 0], [10, 0], [0, 10, 0]], "fiducials_scan_mm must be numbers, shape \\(k, 3\\)"),
])
def test_bad_fiducials_are_refused(board, scan, message, scan_file):
    with pytest.raises(ScanError, match=message):
        load_scan(scan_file, board_length_mm=40, board_width_mm=30, fiducials_board_mm=board,
                  fiducials_scan_mm=scan)


@pytest.mark.parametrize("options, message", [
    ({"noise_sd_mm": -0.1}, "noise_sd_mm of synthetic scan .* is -0.1; it must be >= 0 mm"),
    ({"side_depth_mm": np.nan}, "side_depth_mm of synthetic scan .* is nan"),
    ({"fiducials_board_mm": [[1, 2], [3, 4]]}, "fiducials_board_mm has shape \\(2, 2\\)"),
    ({"board_to_scan": np.ones((4, 4))}, "board_to_scan is not a rigid transform"),
])
def test_bad_synthetic_scan_options_are_refused_and_write_nothing(options, message, tmp_path):
    with pytest.raises(ScanError, match=message):
        write_synthetic_scan(_small_field(), tmp_path / "scan.stl", rng=np.random.default_rng(0), **options)
    assert list(tmp_path.iterdir()) == []


def test_a_fiducial_without_its_partner_is_refused(scan_file):
    with pytest.raises(ScanError, match="fiducials_board_mm was given without its partner"):
        load_scan(scan_file, board_length_mm=40, board_width_mm=30, fiducials_board_mm=FIDUCIALS_MM)


def test_icp_refuses_a_scan_of_the_top_alone(tmp_path):
    path = tmp_path / "top.stl"
    write_synthetic_scan(_small_field(), path, rng=np.random.default_rng(0), side_depth_mm=0.0)
    with pytest.raises(ScanError, match="ICP cannot fix the scan on the board.*must show the board's sides"):
        load_scan(path, board_length_mm=40, board_width_mm=30, initial_scan_to_board=np.eye(4))


def test_icp_refuses_a_board_of_the_wrong_size(scan_file):
    with pytest.raises(ScanError, match="the scan's top spans x -?0.[0-9] to 40.[0-9] mm .* off the 60 x 30 mm board"):
        load_scan(scan_file, board_length_mm=60, board_width_mm=30, initial_scan_to_board=np.eye(4))


def test_icp_refuses_a_board_with_no_uncarved_top_left(tmp_path):
    depth = np.full((60, 80), 3.0)
    depth[:, :8] = 0.0   # a strip of the top is all that is left: too little to fit
    path = tmp_path / "scan.stl"
    write_synthetic_scan(RemovalField(depth, PIXEL_MM), path, rng=np.random.default_rng(0))
    with pytest.raises(ScanError, match="after ICP .*% of the scan stands more than 1 mm above the board's top"):
        load_scan(path, board_length_mm=40, board_width_mm=30, initial_scan_to_board=np.eye(4))


def test_a_strict_fiducial_limit_refuses_a_noisy_fit(tmp_path):
    path = tmp_path / "scan.stl"
    found = write_synthetic_scan(_small_field(), path, rng=np.random.default_rng(2), fiducial_sd_mm=0.3,
                                 fiducials_board_mm=SMALL_FIDUCIALS_MM)
    with pytest.raises(ScanError, match="it must be <= 0.01 mm"):
        load_scan(path, board_length_mm=40, board_width_mm=30, fiducials_board_mm=SMALL_FIDUCIALS_MM,
                  fiducials_scan_mm=found, limits=ScanLimits(max_fiducial_rms_mm=0.01))


@pytest.mark.parametrize("options, message", [
    ({"board_length_mm": 40.3}, "board_length_mm is 40.3 mm, which is not a whole number"),
    ({"pixel_mm": 0.0}, "pixel_mm is 0.0; it must be > 0 mm"),
    ({"units": "furlong"}, "units of scan .* is 'furlong'; it must be one of mm, cm, m, in"),
    ({"initial_scan_to_board": np.diag([1.0, 1.0, -1.0, 1.0]), "fiducials_board_mm": None,
      "fiducials_scan_mm": None}, "initial_scan_to_board is not a rigid transform"),
])
def test_bad_options_are_refused(options, message, scan_file):
    arguments = dict(board_length_mm=40, board_width_mm=30, fiducials_board_mm=SMALL_FIDUCIALS_MM,
                     fiducials_scan_mm=SMALL_FIDUCIALS_MM)
    arguments.update(options)
    with pytest.raises(ScanError, match=message):
        load_scan(scan_file, **arguments)


@pytest.mark.parametrize("frames, message", [
    (([10.0, 20.0], [15.0], [0.0, 0.0]), "must be 1-D and of one length"),
    (([10.0, np.nan], [15.0, 15.0], [0.0, 0.0]), "x_mm at frame 1 is nan; it must be finite"),
    (([10.0, 45.0], [15.0, 15.0], [0.0, 0.0]), "frame 1 at x 45 mm, y 15 mm is off the scanned board"),
])
def test_bad_frames_are_refused(frames, message):
    with pytest.raises(ScanError, match=message):
        measure_cut(_small_field(), *frames, cut="cut c7")


@pytest.mark.parametrize("depth, pixel, message", [
    (np.zeros(5), 0.5, "non-empty 2-D array"),
    (np.full((2, 2), np.inf), 0.5, "at pixel \\[0, 0\\] is inf"),
    (np.zeros((2, 2)), -1.0, "pixel_mm is -1.0; it must be > 0 mm"),
])
def test_a_bad_removal_field_is_refused(depth, pixel, message):
    with pytest.raises(ScanError, match=message):
        RemovalField(depth, pixel)


def test_the_gauge_threshold_is_the_workshops():
    assert GrooveGauge().threshold_mm == TOLERANCES.removal_depth_mm


def test_paths_are_accepted_as_strings(tmp_path):
    path = str(Path(tmp_path) / "scan.stl")
    found = write_synthetic_scan(_small_field(), path, rng=np.random.default_rng(0),
                                 fiducials_board_mm=SMALL_FIDUCIALS_MM)
    field = load_scan(path, board_length_mm=40, board_width_mm=30, fiducials_board_mm=SMALL_FIDUCIALS_MM,
                      fiducials_scan_mm=found)
    assert field.depth_mm.shape == (60, 80)


# ---- the recovery errors over many scans ------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("method", ["fiducials", "icp"])
def test_recovery_errors_over_many_scans_match_the_noise_model(method, tmp_path):
    """Eight scans of each groove: the errors' spread is what the noise model above predicts.

    Printed (``pytest -s -m slow -k recovery``) for docs/recordings.md: the errors against
    the true groove, and against what the registration's own error lets a scan read.
    """
    rng = np.random.default_rng(11)
    errors = {key: [] for key in ("depth", "width", "depth_raw", "width_raw", "length", "corner")}
    for _ in range(8):
        for cut in (straight_cut(), curved_cut()):
            board_to_scan = random_pose(rng)
            path = tmp_path / "scan.stl"
            found = write_synthetic_scan(cut.field, path, rng=rng, board_to_scan=board_to_scan,
                                         fiducials_board_mm=FIDUCIALS_MM)
            options = (dict(fiducials_board_mm=FIDUCIALS_MM, fiducials_scan_mm=found) if method == "fiducials"
                       else dict(initial_scan_to_board=coarse_guess(board_to_scan, rng)))
            field = load_scan(path, board_length_mm=LENGTH_MM, board_width_mm=WIDTH_MM, **options)
            error = board_error(field, board_to_scan)
            on_top = np.column_stack([cut.x_mm, cut.y_mm, np.zeros_like(cut.x_mm)])
            depth, width = cut.expected((moved(error, on_top) - on_top)[:, 2])
            true_depth, true_width = cut.expected(np.zeros_like(cut.depth_mm))
            measured = measure_cut(field, cut.x_mm, cut.y_mm, cut.heading_deg)
            carved = depth > 0.5
            errors["depth"].append((measured.depth_mm - depth)[carved])
            errors["width"].append((measured.width_mm - width)[carved])
            errors["depth_raw"].append((measured.depth_mm - true_depth)[carved])
            errors["width_raw"].append((measured.width_mm - true_width)[carved])
            errors["length"].append([measured.length_mm - cut.length_mm])
            corners = np.array([[0, 0, 0], [LENGTH_MM, 0, 0], [LENGTH_MM, WIDTH_MM, 0], [0, WIDTH_MM, 0]], float)
            errors["corner"].append([np.linalg.norm(moved(error, corners) - corners, axis=1).max()])
    errors = {key: np.concatenate(values) for key, values in errors.items()}
    print(f"\n{method}: " + "; ".join(f"{key} MAE {np.abs(v).mean():.3f} SD {v.std():.3f} mean {v.mean():+.3f} "
                                      f"max {np.abs(v).max():.3f} mm" for key, v in errors.items()))
    # The bottom's fit: SD 0.039 mm predicted (module notes); its mean within 0.02 mm (grid).
    assert errors["depth"].std() <= 0.039 and abs(errors["depth"].mean()) <= 0.02
    # The edges at 2.5 mm (slope about 0.75): sqrt(2) * 0.09 / (sqrt(2) * 0.75) = 0.12 mm, and
    # more for the shallower frames; the grid adds its 0.1 mm at most.
    assert errors["width"].std() <= 0.2 and abs(errors["width"].mean()) <= 0.1
    # The grid alone reads the abrupt end up to a pixel long and the entry up to half a pixel:
    # the mean lies between 0 and 1.5 pixels; the entry's noise (0.18 mm) and the
    # registration's delta there (fiducials: about 0.07 mm over a slope of 0.5) spread it.
    assert 0.0 <= errors["length"].mean() <= 1.5 * PIXEL_MM and errors["length"].std() <= 0.4
    assert errors["corner"].max() <= REGISTRATION_MM[method]
