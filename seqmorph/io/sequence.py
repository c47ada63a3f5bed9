"""Mesh sequences: one OBJ file per frame, all with the same faces."""
from __future__ import annotations

import dataclasses
import glob
import os
import re

import numpy as np

from .._arrays import as_float64, as_int32, check_shape
from ..errors import MeshError
from .atomic import atomic_directory
from .obj import read_obj, write_obj

__all__ = ["MeshSequence", "natural_key", "read_sequence", "write_sequence"]


@dataclasses.dataclass
class MeshSequence:
    """Frames (F, n, 3) float64, faces (m, 3) int32 and the file of each frame."""

    frames: np.ndarray
    faces: np.ndarray
    paths: list[str]


def natural_key(text: str) -> list:
    """Sort key that orders embedded numbers by value: frame-2 < frame-10."""
    return [int(part) if part.isascii() and part.isdigit() else part
            for part in re.split(r"([0-9]+)", text)]


def sequence_paths(pattern: str | os.PathLike) -> list[str]:
    """The OBJ files of a directory, or those matching a glob, naturally sorted."""
    pattern = os.fspath(pattern)
    if os.path.isdir(pattern):
        pattern = os.path.join(pattern, "*.obj")
    paths = sorted(glob.glob(pattern), key=natural_key)
    if not paths:
        raise FileNotFoundError(f"no OBJ files match {pattern!r}")
    return paths


def read_sequence(pattern: str | os.PathLike) -> MeshSequence:
    """Read a directory of OBJ frames, or the files matching a glob pattern,
    in natural order.

    Raises
    ------
    FileNotFoundError
        Nothing matches.
    MeshError
        A frame's vertex count or faces differ from the first frame's; the
        message names the first such frame.
    FormatError
        A frame is malformed.
    """
    paths = sequence_paths(pattern)
    first_vertices, faces = read_obj(paths[0])
    frames = np.empty((len(paths),) + first_vertices.shape, dtype=np.float64)
    frames[0] = first_vertices
    for index, path in enumerate(paths[1:], start=1):
        vertices, frame_faces = read_obj(path)
        if vertices.shape != first_vertices.shape:
            raise MeshError(f"{path}: {len(vertices)} vertices, but {paths[0]} has "
                            f"{len(first_vertices)}; every frame must have the same mesh")
        if not np.array_equal(frame_faces, faces):
            raise MeshError(f"{path}: faces differ from those of {paths[0]}; every frame "
                            "must have the same connectivity")
        frames[index] = vertices
    return MeshSequence(frames, faces, paths)


def write_sequence(directory: str | os.PathLike, frames, faces, prefix: str = "frame") -> list[str]:
    """Write frames (F, n, 3) as DIRECTORY/PREFIX-0001.obj ... with the given
    faces. The directory appears complete or not at all (an existing one is
    replaced). Returns the paths written."""
    array = as_float64(frames, "frames")
    tris = as_int32(faces, "faces")
    check_shape(array, "frames", (None, None, 3))
    digits = max(4, len(str(len(array))))
    names = [f"{prefix}-{i + 1:0{digits}d}.obj" for i in range(len(array))]
    with atomic_directory(directory) as tmp:
        for name, vertices in zip(names, array):
            write_obj(os.path.join(tmp, name), vertices, tris)
    return [os.path.join(os.fspath(directory), name) for name in names]
