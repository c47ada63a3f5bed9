"""Contact sheets of meshes (still, or animated PNGs), rendered headless by
Blender's Workbench engine.

seqmorph never imports bpy: this helper writes the meshes to a temporary
.npz file and runs examples/blender_contact_sheet.py inside `blender -b`.
"""
from __future__ import annotations

import json
import os
import pathlib
import shutil
import struct
import subprocess
import tempfile
import zlib
from typing import Sequence

import numpy as np

SCRIPT = pathlib.Path(__file__).resolve().parent / "blender_contact_sheet.py"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def blender_available() -> bool:
    return shutil.which("blender") is not None


def view_rotation(up=(0.0, 1.0, 0.0), front=(0.0, 0.0, 1.0), azimuth: float = 30.0,
                  elevation: float = 20.0) -> np.ndarray:
    """Rotation taking mesh coordinates into the sheet's frame (x right, y away
    from the camera, z up), for a camera at `azimuth` degrees about the mesh's
    `up` axis from its `front` direction and `elevation` degrees above it."""
    up = np.asarray(up, float) / np.linalg.norm(up)
    front = np.asarray(front, float)
    front = front - (front @ up) * up
    front /= np.linalg.norm(front)
    side = np.cross(up, front)
    a, e = np.radians(azimuth), np.radians(elevation)
    towards_camera = np.cos(e) * (np.cos(a) * front + np.sin(a) * side) + np.sin(e) * up
    forward = -towards_camera
    right = np.cross(forward, up)
    right /= np.linalg.norm(right)
    camera_up = np.cross(right, forward)
    return np.stack([right, forward, camera_up])


Layer = tuple  # (vertices, faces) or (vertices, faces, rgb)
Row = tuple[str, Sequence]  # (label, cells); a cell is one Layer or a list of Layers


def _layout(rows: Sequence[Row], rotation: np.ndarray, center_each: bool):
    """(arrays, spec rows) of one sheet: each layer's turned (and centred)
    vertices and faces under its key, and the rows' labels, keys, colours."""
    arrays, spec_rows = {}, []
    for r, (label, cells) in enumerate(rows):
        spec_cells = []
        for c, cell in enumerate(cells):
            layers = [cell] if isinstance(cell, tuple) else list(cell)
            shift = None
            spec_layers = []
            for k, (vertices, faces, *color) in enumerate(layers):
                v = np.asarray(vertices, float) @ rotation.T
                if shift is None:
                    shift = 0.5 * (v.min(0) + v.max(0)) if center_each else np.zeros(3)
                arrays[f"v_{r}_{c}_{k}"] = v - shift
                arrays[f"f_{r}_{c}_{k}"] = np.asarray(faces, np.int32)
                spec_layers.append({"key": f"{r}_{c}_{k}",
                                    "color": [float(x) for x in color[0]] if color else None})
            spec_cells.append(spec_layers)
        spec_rows.append({"label": label, "cells": spec_cells})
    return arrays, spec_rows


def _run_blender(arrays: dict, spec: dict, made: str, timeout: float) -> None:
    with tempfile.TemporaryDirectory(prefix="seqmorph-render-") as tmp:
        data = os.path.join(tmp, "meshes.npz")
        np.savez(data, **arrays)
        spec = {**spec, "data": data}
        spec_path = os.path.join(tmp, "spec.json")
        with open(spec_path, "w") as handle:
            json.dump(spec, handle)
        result = subprocess.run(
            ["blender", "-b", "--factory-startup", "--python-exit-code", "1",
             "--python", str(SCRIPT), "--", spec_path],
            capture_output=True, text=True, timeout=timeout)
        if result.returncode != 0 or not os.path.exists(made):
            raise RuntimeError(f"Blender failed to render {made}:\n{result.stdout[-2000:]}"
                               f"\n{result.stderr[-2000:]}")


def render_contact_sheet(rows: Sequence[Row], png: str | os.PathLike, *,
                         column_labels: Sequence[str] | None = None,
                         rotation: np.ndarray | None = None, center_each: bool = True,
                         xray: float | None = None, cell_pixels: int = 320,
                         timeout: float = 600.0) -> None:
    """Render a grid of meshes to `png`: one row per (label, cells) entry.

    A cell is a mesh (vertices, faces), or a list of layers (vertices, faces)
    or (vertices, faces, rgb) drawn together (a mesh with its skeleton and
    cage, say); layers without a colour take the row's. Each cell is turned
    by `rotation` (see view_rotation) and, with `center_each`, centred on its
    first layer. `xray` (0-1) draws every surface with that opacity, so what
    lies inside a mesh shows through. An empty row label leaves no room for
    labels.
    """
    rotation = view_rotation() if rotation is None else np.asarray(rotation, float)
    arrays, spec_rows = _layout(rows, rotation, center_each)
    out = os.path.abspath(os.fspath(png))
    _run_blender(arrays, {"rows": spec_rows, "column_labels": list(column_labels or []),
                          "out": out, "cell_pixels": cell_pixels, "xray": xray}, out, timeout)


def render_animation(sheets: Sequence[Sequence[Row]], png: str | os.PathLike, *,
                     fps: float = 12.0, column_labels: Sequence[str] | None = None,
                     rotation: np.ndarray | None = None, cell_pixels: int = 240,
                     timeout: float = 900.0) -> None:
    """Render an animated PNG (APNG) of sheets: sheets[t] is the contact
    sheet (rows as render_contact_sheet takes them) of frame t, every frame
    with the same rows, cells and faces. Every cell is centred on its first
    layer in each frame, so a character that travels plays in place. Browsers
    play the file; other viewers show its first frame."""
    rotation = view_rotation() if rotation is None else np.asarray(rotation, float)
    frames = [_layout(rows, rotation, True) for rows in sheets]
    arrays, spec_rows = frames[0]
    for key in arrays:
        if key.startswith("v_"):
            arrays[key] = np.stack([layout[key] for layout, _ in frames])
    with tempfile.TemporaryDirectory(prefix="seqmorph-frames-") as rendered:
        _run_blender(arrays, {"rows": spec_rows, "column_labels": list(column_labels or []),
                              "out": os.path.join(rendered, "frame-####.png"),
                              "frame_count": len(sheets), "cell_pixels": cell_pixels,
                              "xray": None},
                     os.path.join(rendered, f"frame-{len(sheets) - 1:04d}.png"), timeout)
        write_apng([os.path.join(rendered, f"frame-{t:04d}.png") for t in range(len(sheets))],
                   png, fps)


def _chunks(png: bytes):
    """(type, data) of each chunk of a PNG file's bytes."""
    if png[:8] != PNG_SIGNATURE:
        raise ValueError("not a PNG file")
    at = 8
    while at < len(png):
        length, kind = struct.unpack(">I4s", png[at:at + 8])
        yield kind, png[at + 8:at + 8 + length]
        at += 12 + length


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(
        ">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def write_apng(pngs: Sequence[str], out: str | os.PathLike, fps: float) -> None:
    """Join PNG files of one size and colour type into an animated PNG that
    loops forever: their compressed image data is reused as it is (APNG
    keeps IDAT for the first frame and fdAT chunks for the others)."""
    header, frames = None, []
    for path in pngs:
        chunks = list(_chunks(pathlib.Path(path).read_bytes()))
        own_header = next(data for kind, data in chunks if kind == b"IHDR")
        if header is not None and own_header != header:
            raise ValueError(f"{path}: not the size and colour type of {pngs[0]}")
        header = own_header
        frames.append([data for kind, data in chunks if kind == b"IDAT"])
    width, height = struct.unpack(">II", header[:8])
    delay = (max(1, round(1000 / fps)), 1000)
    parts = [PNG_SIGNATURE, _chunk(b"IHDR", header),
             _chunk(b"acTL", struct.pack(">II", len(frames), 0))]
    sequence = 0
    for t, idats in enumerate(frames):
        parts.append(_chunk(b"fcTL", struct.pack(">IIIIIHHBB", sequence, width, height, 0, 0,
                                                 *delay, 0, 0)))
        sequence += 1
        for data in idats:
            if t == 0:
                parts.append(_chunk(b"IDAT", data))
            else:
                parts.append(_chunk(b"fdAT", struct.pack(">I", sequence) + data))
                sequence += 1
    parts.append(_chunk(b"IEND", b""))
    tmp = pathlib.Path(f"{os.fspath(out)}.tmp")
    tmp.write_bytes(b"".join(parts))
    os.replace(tmp, out)
