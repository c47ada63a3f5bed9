"""Wavefront OBJ meshes: positions and triangles (polygons are fan
triangulated on read; 1-based and negative indices; texture and normal
indices are ignored).

Reading has two paths: a well-formed file (every vertex before every face,
three coordinates per vertex, triangles with positive indices: what
seqmorph, Blender and most exporters write) is parsed by numpy in a few
passes over the whole text; anything else, and anything the fast path
doubts, is read line by line, which accepts the rest of the format and
names the line of an error."""
from __future__ import annotations

import functools
import math
import os
import warnings

import numpy as np

from .._arrays import as_float64, as_int32, check_shape
from ..errors import FormatError, MeshError
from .atomic import atomic_file

__all__ = ["read_obj", "write_obj"]

_BOM = b"\xef\xbb\xbf"
_SLASH_TO_SPACE = bytes.maketrans(b"/", b" ")
_TWO_NEWLINES = np.frombuffer(b"\n\n", np.uint8)


def _numbers(text: bytes, dtype, count: int) -> np.ndarray | None:
    """The `count` whitespace-separated numbers of `text`, or None where
    there are others or one is not a number."""
    try:
        with np.errstate(all="ignore"), warnings.catch_warnings():
            # numpy stops at what is not a number with a DeprecationWarning (later a
            # ValueError): either way the count tells
            warnings.simplefilter("ignore")
            values = np.fromstring(text, dtype=dtype, sep=" ")  # text mode, any blanks: C
    except (ValueError, OverflowError):
        return None
    return values if len(values) == count else None


def _block(data: bytes, starts: np.ndarray, ends: np.ndarray, lines: np.ndarray,
           key: bytes) -> bytes | None:
    """The text of `lines` (line numbers, one run without gaps) without
    their leading `key`, or None when the lines are not one run."""
    if not len(lines):
        return b""
    if lines[-1] - lines[0] != len(lines) - 1:
        return None
    block = data[starts[lines[0]]:ends[lines[-1]]]
    return b" " + block.replace(b"\n" + key, b"\n ")[len(key):]


@functools.lru_cache(maxsize=4)
def _corner_vertices(face_text: bytes, count: int) -> np.ndarray | None:
    """The vertex index of each of the `count` corners `v`, `v/vt`, `v//vn`
    or `v/vt/vn` of the face lines' text (without their `f`), or None where
    a corner is none of these. The frames of a sequence share their faces'
    text, so the last few are kept: a frame's faces cost one comparison."""
    if b"/" not in face_text:
        return _kept(_numbers(face_text, np.int64, count))
    raw = np.frombuffer(face_text, np.uint8)
    blank, slash = raw <= ord(" "), raw == ord("/")
    after_blank = np.concatenate([[True], blank[:-1]])
    after_slash = np.concatenate([[False], slash[:-1]])
    # Fields are the numbers between slashes; each corner's first is its vertex.
    field_starts = np.flatnonzero(~blank & ~slash & (after_blank | after_slash))
    corner_starts = np.flatnonzero(~blank & after_blank)
    if len(corner_starts) != count or slash[corner_starts].any():
        return None
    numbers = _numbers(face_text.translate(_SLASH_TO_SPACE), np.int64, len(field_starts))
    if numbers is None:
        return None
    return _kept(numbers[np.searchsorted(field_starts, corner_starts)])


def _kept(array: np.ndarray | None) -> np.ndarray | None:
    """`array` made read-only, as the cache hands it to every caller."""
    if array is not None:
        array.flags.writeable = False
    return array


def _read_well_formed(data: bytes) -> tuple[np.ndarray, np.ndarray] | None:
    """(vertices, faces) of a well-formed OBJ file's bytes (see the module
    docstring), or None: the line-by-line reader decides."""
    raw = np.frombuffer(data, np.uint8)
    newlines = np.flatnonzero(raw == ord("\n"))
    starts = np.concatenate([[0], newlines + 1])
    ends = np.concatenate([newlines, [len(raw)]])
    padded = np.concatenate([raw, _TWO_NEWLINES])      # every line has two bytes to look at
    first, second = padded[starts], padded[starts + 1]
    if ((first == ord(" ")) | (first == ord("\t"))).any():  # indented: the slow reader's
        return None
    blank_after = (second == ord(" ")) | (second == ord("\t"))
    vertex_lines = np.flatnonzero((first == ord("v")) & blank_after)
    face_lines = np.flatnonzero((first == ord("f")) & blank_after)
    if not len(vertex_lines) or (len(face_lines) and face_lines[0] < vertex_lines[-1]):
        return None
    vertex_text = _block(data, starts, ends, vertex_lines, b"v")
    face_text = _block(data, starts, ends, face_lines, b"f")
    if vertex_text is None or face_text is None:
        return None
    vertices = _numbers(vertex_text, np.float64, 3 * len(vertex_lines))
    if vertices is None or not np.isfinite(vertices).all():
        return None
    corners = _corner_vertices(face_text, 3 * len(face_lines))
    if corners is None or (corners.size and (corners.min() < 1 or
                                             corners.max() > len(vertex_lines))):
        return None
    return vertices.reshape(-1, 3), (corners - 1).astype(np.int32).reshape(-1, 3)


def _vertex_index(token: str, vertex_count: int, path, line: int) -> int:
    """0-based index of a face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`
    (negative: relative to the vertices read so far)."""
    head = token.split("/", 1)[0]
    try:
        index = int(head)
    except ValueError:
        raise FormatError(path, f"face index {token!r} is not an integer", line=line) from None
    if index > 0:
        index -= 1
    elif index < 0:
        index += vertex_count
    else:
        raise FormatError(path, "face index 0 (OBJ indices start at 1)", line=line)
    if not 0 <= index < vertex_count:
        raise FormatError(path, f"face index {head} refers to a vertex not defined before it "
                                f"({vertex_count} defined)", line=line)
    return index


def read_obj(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read an OBJ file.

    Returns
    -------
    vertices : ndarray (n, 3) float64
    faces : ndarray (m, 3) int32, 0-based

    Raises
    ------
    FormatError
        Naming the file and line: a coordinate that is not a finite number, a
        face with fewer than 3 corners or an index out of range, no vertex.
    """
    try:
        with open(path, "rb") as handle:
            data = handle.read()
    except OSError as exc:
        raise FormatError(path, exc.strerror or str(exc)) from None
    data = data[len(_BOM):] if data.startswith(_BOM) else data
    fast = _read_well_formed(data)
    if fast is not None:
        return fast
    text = data.decode("utf-8", errors="replace")
    vertices: list[tuple[float, float, float]] = []
    faces: list[tuple[int, int, int]] = []
    for number, line in enumerate(text.split("\n"), start=1):
        parts = line.split()
        if parts and parts[0] == "v":
            if len(parts) < 4:
                raise FormatError(path, "vertex needs 3 coordinates", line=number)
            try:
                x, y, z = float(parts[1]), float(parts[2]), float(parts[3])
            except ValueError:
                raise FormatError(path, "vertex coordinate is not a number", line=number) from None
            if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
                raise FormatError(path, "vertex coordinate is NaN or infinite", line=number)
            vertices.append((x, y, z))
        elif parts and parts[0] == "f":
            corners = [_vertex_index(t, len(vertices), path, number) for t in parts[1:]]
            if len(corners) < 3:
                raise FormatError(path, "face needs at least 3 corners", line=number)
            for k in range(1, len(corners) - 1):
                faces.append((corners[0], corners[k], corners[k + 1]))
    if not vertices:
        raise FormatError(path, "no vertices")
    return (np.array(vertices, dtype=np.float64),
            np.array(faces, dtype=np.int32).reshape(-1, 3))


def write_obj(path: str | os.PathLike, vertices, faces) -> None:
    """Write positions (n, 3) and triangles (m, 3, 0-based) as an OBJ file,
    atomically. Coordinates keep full float64 precision."""
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise MeshError("faces: index out of range")
    if not np.isfinite(v).all():
        raise MeshError("vertices: coordinates are NaN or infinite (an OBJ reader refuses "
                        "them)")
    # Python's repr is the shortest text that reads back as the same float:
    # exact, a third shorter than 17 digits, and formatted in one step
    # (5x faster than numpy's savetxt line by line)
    with atomic_file(path, "w") as handle:
        handle.write(("v %r %r %r\n" * len(v)) % tuple(v.ravel().tolist()))
        handle.write(("f %d %d %d\n" * len(f)) % tuple((f + 1).ravel().tolist()))
