"""The seventh outside probe's target files and dataset CSVs: what was read without a word, or refused in
the wrong words, is refused in one line naming the value, where it is and the rule, and nothing is written."""

import numpy as np
import pytest
from PIL import Image

from targets.errors import TargetError
from targets.io import load_target


def _refusal(path, **options):
    with pytest.raises(TargetError) as refused:
        load_target(path, **options)
    message = str(refused.value)
    assert "\n" not in message
    return message


# --- PNG -------------------------------------------------------------------------------------------------------

def test_a_png_with_bytes_after_iend_is_refused_naming_their_count(tmp_path):
    path = tmp_path / "t.png"
    Image.fromarray(np.full((4, 5), 128, dtype=np.uint8)).save(path)
    assert load_target(path, pixel_mm=2.0, depth_mm=3.0).shape == (4, 5)
    path.write_bytes(path.read_bytes() + b"x" * 700)
    assert _refusal(path, pixel_mm=2.0, depth_mm=3.0).startswith(
        f"{path} holds 700 byte(s) after its IEND chunk; a PNG file ends at IEND")


# --- PLY -------------------------------------------------------------------------------------------------------

PLY_HEADER = ("ply\nformat ascii 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              "{extra}element face 2\nproperty list uchar int vertex_indices\nend_header\n")
PLY_VERTICES = ["0 0 0", "2 0 0", "2 2 -1", "0 2 0"]
PLY_FACES = ["3 0 1 2", "3 0 2 3"]


def _ply(path, vertices=PLY_VERTICES, faces=PLY_FACES, n="4", extra=""):
    path.write_text(PLY_HEADER.format(n=n, extra=extra) + "\n".join(vertices + faces) + "\n")
    return path


def test_a_well_formed_ascii_ply_still_loads(tmp_path):
    assert load_target(_ply(tmp_path / "t.ply"), pixel_mm=1.0).shape == (2, 2)


@pytest.mark.parametrize("kwargs, reason", [
    ({"faces": ["255 0 1 2", "3 0 2 3"]},
     "line 14 of {src} ('255 0 1 2') gives the list 'vertex_indices' of a face the count 255 but 3 value(s) after it; "
     "a list's count must be the number of its values"),
    ({"faces": ["3 0 1 2 7 7 7", "3 0 2 3"]},
     "line 14 of {src} ('3 0 1 2 7 7 7') holds 7 values, but the properties of a face (vertex_indices) take 4; an "
     "ASCII PLY line must hold exactly its element's values"),
    ({"vertices": ["0 0 0", "2 0 0", "2 2 -1 99 99", "0 2 0"]},
     "line 12 of {src} ('2 2 -1 99 99') holds 5 values, but the properties of a vertex (x, y, z) take 3"),
    ({"faces": ["x 0 1 2", "3 0 2 3"]},
     "line 14 of {src} ('x 0 1 2') gives the list 'vertex_indices' of a face the count 'x'; a list's count must be "
     "a whole number >= 0"),
    ({"extra": "property float z\n"},
     "line 7 of {src} ('property float z') names the property 'z' of element 'vertex' twice; a PLY element's "
     "property names must be unique"),
    ({"n": "-5"},
     "line 3 of {src} ('element vertex -5') must be 'element NAME COUNT' with a COUNT of ASCII digits, a whole "
     "number >= 0"),
])
def test_a_ply_line_or_header_not_true_to_its_properties_is_refused(tmp_path, kwargs, reason):
    path = _ply(tmp_path / "t.ply", **kwargs)
    assert _refusal(path, pixel_mm=1.0).startswith(reason.format(src=path))


def test_a_ply_short_of_its_count_is_refused_by_the_count_not_by_the_line_read_in_its_place(tmp_path):
    path = _ply(tmp_path / "t.ply", n="5")
    assert _refusal(path, pixel_mm=1.0).startswith(f"the header of {path} claims 5 vertices and 2 faces")


# --- OBJ -------------------------------------------------------------------------------------------------------

OBJ_VERTICES = "v 0 0 0\nv 100 0 0\nv 100 50 0\nv 0 50 0\nv 50 25 -3\n"


@pytest.mark.parametrize("faces, reason", [
    ("f 1 2 99\nf 2 3 5\n", "line 6 of {src} ('f 1 2 99') names vertex 99, but the file has 5 vertices; OBJ vertex "
                            "indices count from 1 to the number of vertices"),
    ("f 1 2 3\nf 2/1 3/1 6/1\n", "line 7 of {src} ('f 2/1 3/1 6/1') names vertex 6, but the file has 5 vertices"),
    ("f -1 -2 -9\n", "line 6 of {src} ('f -1 -2 -9') names vertex -9, but only 5 vertices come before it"),
])
def test_an_obj_face_naming_a_vertex_the_file_lacks_is_refused_by_its_line_and_index(tmp_path, faces, reason):
    path = tmp_path / "t.obj"
    path.write_text(OBJ_VERTICES + faces)
    assert _refusal(path, pixel_mm=2.0).startswith(reason.format(src=path))


def test_an_obj_face_before_the_vertices_it_names_still_loads(tmp_path):
    path = tmp_path / "t.obj"
    path.write_text("f 1 2 5\nf 2 3 5\nf 3 4 5\nf 4 1 5\n" + OBJ_VERTICES)
    assert load_target(path, pixel_mm=2.0).shape == (25, 50)


# --- STL -------------------------------------------------------------------------------------------------------

def _stl(path, third):
    facets = [("0 0 0", "100 0 0", third), ("0 0 0", "100 50 0", "0 50 0")]
    body = "".join(f"facet normal 0 0 1\n outer loop\n" + "".join(f"  vertex {c}\n" for c in corners)
                   + " endloop\nendfacet\n" for corners in facets)
    path.write_text("solid s\n" + body + "endsolid s\n", encoding="utf-8")
    return path


@pytest.mark.parametrize("value", ["\u0665", "\uff15"])   # an Arabic-Indic and a fullwidth 5
def test_a_text_stl_with_a_digit_of_another_script_is_refused_naming_the_line_and_value(tmp_path, value):
    path = _stl(tmp_path / "t.stl", f"100 {value}0 0")
    message = _refusal(path, pixel_mm=2.0)
    assert message == (f"cannot read {path} as an ASCII STL mesh: line 6 ('vertex 100 {value}0 0') must hold three "
                       f"numbers: '{value}0' is not an ASCII decimal number")
    assert "binary" not in message.lower()


def test_a_text_stl_of_ascii_numbers_still_loads(tmp_path):
    assert load_target(_stl(tmp_path / "t.stl", "100 50 0"), pixel_mm=2.0).shape == (25, 50)


# --- dataset CSV -----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("delimiter, name", [("\t", "tabs"), (";", "semicolons")])
def test_a_dataset_separated_by_tabs_or_semicolons_is_refused_as_such(tmp_path, delimiter, name):
    from nets.dataset import load_dataset
    from nets.errors import DatasetError
    from test_dataset import small_columns, write_csv

    path = write_csv(tmp_path / "runs.csv", small_columns())
    assert load_dataset(path).n_cuts == 3
    path.write_text(path.read_text().replace(",", delimiter))
    with pytest.raises(DatasetError) as refused:
        load_dataset(path)
    assert str(refused.value) == (f"the header of {path} names contract 1's columns separated by {name} "
                                  f"({delimiter!r}); a cut dataset is comma-separated (save it as CSV with commas, "
                                  "and a point as the decimal mark)")


def test_a_png_whose_chunk_crc_does_not_match_or_that_lacks_iend_is_refused(tmp_path):
    """The eighth probe: a damaged IDAT CRC and a last chunk renamed IENX were read without a word."""
    import struct
    import zlib

    import numpy as np
    from PIL import Image

    from targets.errors import TargetError
    from targets.io import load_target

    path = tmp_path / "g.png"
    Image.fromarray(np.full((4, 5), 128, np.uint8)).save(path)
    data = path.read_bytes()
    idat = data.index(b"IDAT") - 4
    length = struct.unpack(">I", data[idat:idat + 4])[0]
    crc_at = idat + 8 + length
    damaged = data[:crc_at] + bytes([data[crc_at] ^ 0xFF]) + data[crc_at + 1:]
    path.write_bytes(damaged)
    with pytest.raises(TargetError, match=r"the CRC of its IDAT chunk at byte 33 does not match the chunk's bytes"):
        load_target(path, pixel_mm=1.0, depth_mm=2.0)
    renamed = data[:-12] + struct.pack(">I", 0) + b"IENX" + struct.pack(">I", zlib.crc32(b"IENX"))
    path.write_bytes(renamed)
    with pytest.raises(TargetError, match=r"ends without an IEND chunk"):
        load_target(path, pixel_mm=1.0, depth_mm=2.0)
    path.write_bytes(data)
    assert load_target(path, pixel_mm=1.0, depth_mm=2.0).shape == (4, 5)


def test_an_rgb_png_is_read_as_grey_only_where_its_channels_are_equal(tmp_path):
    """Probe 8 (tg-png_rgb): an 8-bit RGB PNG was read; one whose R, G and B are equal is grey, as
    targets/io/png.py documents, and reads as the grey PNG of those values; one pixel apart is refused."""
    grey = np.random.default_rng(8).integers(0, 256, (5, 7), dtype=np.uint8)
    Image.fromarray(grey, mode="L").save(tmp_path / "grey.png")
    rgb = np.repeat(grey[..., None], 3, axis=-1)
    Image.fromarray(rgb, mode="RGB").save(tmp_path / "rgb.png")
    expected = load_target(tmp_path / "grey.png", pixel_mm=2.0, depth_mm=3.0).depth_mm
    np.testing.assert_array_equal(load_target(tmp_path / "rgb.png", pixel_mm=2.0, depth_mm=3.0).depth_mm, expected)
    rgb[3, 4] = (int(grey[3, 4]), (int(grey[3, 4]) + 1) % 256, int(grey[3, 4]))
    Image.fromarray(rgb, mode="RGB").save(tmp_path / "rgb.png")
    values = ", ".join(str(int(v)) for v in rgb[3, 4])
    assert _refusal(tmp_path / "rgb.png", pixel_mm=2.0, depth_mm=3.0) == (
        f"{tmp_path / 'rgb.png'} is a colour image (mode RGB): its channels differ at pixel [3, 4] (row 3, column 4), "
        f"where R, G, B are {values}; a heightmap is grey: give a grayscale image, or a colour one whose R, G and B "
        "are equal at every pixel")


@pytest.mark.parametrize("count, tail, said", [
    (1_000_000, 50, "gives 1,000,000 triangles, which take 50,000,084 bytes (84 of header and count, 50 a triangle), "
                    "but the file is 134 bytes long: it is cut short or its count is wrong"),
    (1, 60, "gives 1 triangle, which take 134 bytes (84 of header and count, 50 a triangle), but the file is 144 "
            "bytes long: 10 bytes follow its last triangle, or its count is wrong"),
])
def test_a_binary_stl_whose_count_disagrees_with_its_length_is_refused_naming_both(tmp_path, count, tail, said):
    """Probe 8: a header count of 1,000,000 with 50 bytes of data was refused as 'holds no triangles'."""
    import struct

    path = tmp_path / "lie.stl"
    path.write_bytes(bytes(80) + struct.pack("<I", count) + bytes(tail))
    assert _refusal(path, pixel_mm=4.0) == f"{path} is a binary STL whose header {said}"
