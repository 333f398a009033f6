"""Checks a mesh file must pass before trimesh reads it: what trimesh would read as something else, or
read without a word (an OBJ face naming vertex 0, a PLY claiming more elements than it holds, a GLB whose
lengths lie), each refused by its line, element or chunk.
"""

import io
import math
import re
import struct

import numpy as np

from robot_model.json_input import load_json
from targets.errors import TargetError

#: A GLB file begins with a 12-byte header: magic "glTF", version and the file's total length in bytes,
#: each a little-endian uint32 (glTF 2.0 specification, "Binary glTF Layout", Header).
GLB_MAGIC = b"glTF"
#: The chunk types of a GLB's first (JSON) and second (binary) chunks, as they stand in the file.
GLB_JSON, GLB_BIN = b"JSON", b"BIN\x00"


def check_obj_lines(path) -> None:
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


def without_header_comments(file):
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


def check_ply_counts(path) -> None:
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
        layouts: dict[int, list] = {}   # element index: each property's types, ['list', count, item] for a list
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
                layouts.setdefault(len(elements) - 1, []).append(words[1:4] if is_list else words[1:2])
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
            problem = None if needed > present else _binary_face_problem(file, elements, layouts, form, path)
    if needed > present:
        claimed = " and ".join(f"{count} {_ply_plural(name, count)}" for name, count, _, _ in elements)
        raise TargetError(f"the header of {path} claims {claimed}, {need}, but the file holds {hold} of data after "
                          "its header; the counts of a PLY header must be those of its data")
    if problem:   # after the counts: a line short of them is read as the next element's
        raise TargetError(problem)


#: The struct letters of the PLY scalar types a binary file's faces are walked with.
PLY_STRUCT = {"char": "b", "uchar": "B", "int8": "b", "uint8": "B", "short": "h", "ushort": "H", "int16": "h",
              "uint16": "H", "int": "i", "uint": "I", "int32": "i", "uint32": "I", "float": "f", "float32": "f",
              "double": "d", "float64": "d"}


def _binary_face_problem(file, elements: list, layouts: dict, form: str, path) -> str | None:
    """Why a binary PLY's faces are not all of 3 or more corners, or None: trimesh refuses a face of fewer
    only as "unexpected length". The faces are walked where every element before them has scalar properties
    alone and the face element one list (the layout every mesh tool writes); a file of triangles is told by
    one strided look at its counts, anything else face by face."""
    order = "<" if form == "binary_little_endian" else ">"
    offset = file.tell()
    for index, (name, count, size, _) in enumerate(elements):
        types = layouts.get(index, [])
        if name != "face":
            if any(t[:1] == ["list"] for t in types) or any(t[0] not in PLY_STRUCT for t in types):
                return None   # an element of lists (or of unknown types) before the faces: not walked here
            offset += count * size
            continue
        if len(types) != 1 or types[0][:1] != ["list"] or len(types[0]) != 3 \
                or not all(t in PLY_STRUCT for t in types[0][1:]):
            return None
        count_kind, item_kind = types[0][1:]
        count_bytes, item_bytes = PLY_TYPE_BYTES[count_kind], PLY_TYPE_BYTES[item_kind]
        file.seek(offset)
        data = file.read()
        stride = count_bytes + 3 * item_bytes
        if len(data) >= count * stride:
            counts = np.ndarray((count,), dtype=f"{order}{PLY_STRUCT[count_kind]}", buffer=data, strides=(stride,))
            if count == 0 or (counts == 3).all():
                return None
        at = 0
        for face in range(count):
            if at + count_bytes > len(data):
                return None   # short: trimesh says "unexpected length", and so does the count check above
            corners = struct.unpack_from(order + PLY_STRUCT[count_kind], data, at)[0]
            if corners < 3:
                return (f"face {face} of {path} (a binary PLY) gives {corners} corner(s); a face of a mesh target "
                        "has 3 or more")
            at += count_bytes + corners * item_bytes
        return None
    return None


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


def check_glb(path) -> None:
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
    _check_gltf_indices(document, path)


#: The component types a glTF primitive's indices may have: unsigned byte, short and int (glTF 2.0, section
#: 3.7.2.1, "Indices"); a float index is cast to a whole number by a reader, and so names other corners.
GLTF_INDEX_TYPES = {5121: "UNSIGNED_BYTE", 5123: "UNSIGNED_SHORT", 5125: "UNSIGNED_INT"}


def _check_gltf_indices(document: dict, path) -> None:
    accessors = document.get("accessors") if isinstance(document.get("accessors"), list) else []
    meshes = document.get("meshes") if isinstance(document.get("meshes"), list) else []
    for m, mesh in enumerate(meshes):
        primitives = mesh.get("primitives") if isinstance(mesh, dict) else None
        for p, primitive in enumerate(primitives if isinstance(primitives, list) else []):
            index = primitive.get("indices") if isinstance(primitive, dict) else None
            if not isinstance(index, int) or isinstance(index, bool) or not 0 <= index < len(accessors):
                continue   # no indices (a triangle list), or one trimesh refuses in its own words
            accessor = accessors[index] if isinstance(accessors[index], dict) else {}
            kind, shape = accessor.get("componentType"), accessor.get("type")
            if kind not in GLTF_INDEX_TYPES or shape != "SCALAR":
                raise TargetError(f"the indices of mesh {m} primitive {p} of {path} (accessor {index}) are of "
                                  f"componentType {str(kind)[:20]} and type {str(shape)[:20]}; glTF 2.0 indices are "
                                  "SCALAR of UNSIGNED_BYTE (5121), UNSIGNED_SHORT (5123) or UNSIGNED_INT (5125)")
