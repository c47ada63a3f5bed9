"""Wavefront OBJ meshes: positions and triangles (polygons are fan
triangulated on read; 1-based and negative indices; texture and normal
indices are ignored)."""
from __future__ import annotations

import math
import os

import numpy as np

from .._arrays import as_float64, as_int32, check_shape
from ..errors import FormatError
from .atomic import atomic_file

__all__ = ["read_obj", "write_obj"]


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
    vertices: list[tuple[float, float, float]] = []
    faces: list[tuple[int, int, int]] = []
    try:
        handle = open(path, "r", encoding="utf-8", errors="replace")
    except OSError as exc:
        raise FormatError(path, exc.strerror or str(exc)) from None
    with handle:
        for number, text in enumerate(handle, start=1):
            if text.startswith("v "):
                parts = text.split()
                if len(parts) < 4:
                    raise FormatError(path, "vertex needs 3 coordinates", line=number)
                try:
                    x, y, z = float(parts[1]), float(parts[2]), float(parts[3])
                except ValueError:
                    raise FormatError(path, "vertex coordinate is not a number",
                                      line=number) from None
                if not (math.isfinite(x) and math.isfinite(y) and math.isfinite(z)):
                    raise FormatError(path, "vertex coordinate is NaN or infinite", line=number)
                vertices.append((x, y, z))
            elif text.startswith("f "):
                corners = [_vertex_index(t, len(vertices), path, number) for t in text.split()[1:]]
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
        raise ValueError("faces: index out of range")
    with atomic_file(path, "w") as handle:
        np.savetxt(handle, v, fmt="v %.17g %.17g %.17g")
        np.savetxt(handle, f + 1, fmt="f %d %d %d")
