"""Contact sheets of meshes, rendered headless by Blender's Workbench engine.

seqmorph never imports bpy: this helper writes the meshes to a temporary
.npz file and runs examples/blender_contact_sheet.py inside `blender -b`.
"""
from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import tempfile
from typing import Sequence

import numpy as np

SCRIPT = pathlib.Path(__file__).resolve().parent / "blender_contact_sheet.py"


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
    lies inside a mesh shows through.
    """
    rotation = view_rotation() if rotation is None else np.asarray(rotation, float)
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
    with tempfile.TemporaryDirectory(prefix="seqmorph-render-") as tmp:
        data = os.path.join(tmp, "meshes.npz")
        np.savez(data, **arrays)
        spec = {"data": data, "rows": spec_rows, "column_labels": list(column_labels or []),
                "out": os.path.abspath(os.fspath(png)), "cell_pixels": cell_pixels,
                "xray": xray}
        spec_path = os.path.join(tmp, "spec.json")
        with open(spec_path, "w") as handle:
            json.dump(spec, handle)
        result = subprocess.run(
            ["blender", "-b", "--factory-startup", "--python-exit-code", "1",
             "--python", str(SCRIPT), "--", spec_path],
            capture_output=True, text=True, timeout=timeout)
        if result.returncode != 0 or not os.path.exists(spec["out"]):
            raise RuntimeError(f"Blender failed to render {png}:\n{result.stdout[-2000:]}"
                               f"\n{result.stderr[-2000:]}")
