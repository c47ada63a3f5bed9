"""Whether a rig's up axis is the mesh's: a Z-up export bound with a Y-up
rig, or an up given upside down, binds and transfers without an error, but
every bone frame is turned, and the legs of the transfer twist. A
four-legged character stands on the ends of its limbs: along its true up
most of its limb ends lie at the bottom of the mesh, along another axis
fewer. (A biped's two feet do not tell its up from its back.)"""
from __future__ import annotations

import numpy as np

from ..geometry.triangles import used_vertices
from .rig import Rig

__all__ = ["better_up"]

BOTTOM = 0.15  # of the mesh's height: a limb end this near its lowest point stands on the ground
_AXES = np.vstack([np.eye(3), -np.eye(3)])


def _ends_at_bottom(surface: np.ndarray, ends: np.ndarray, axis: np.ndarray) -> int:
    height = surface @ axis
    low, span = height.min(), np.ptp(height)
    return int((ends @ axis - low < BOTTOM * span).sum()) if span > 0 else 0


def better_up(vertices: np.ndarray, faces: np.ndarray, rig: Rig
              ) -> tuple[np.ndarray, int, int] | None:
    """(axis, limb ends at the bottom along it, along the rig's up) when a
    coordinate axis (+-x, +-y, +-z) has at least three of the rig's end
    joints' markers at the bottom of the mesh (vertices, faces) and the
    rig's up at least two fewer (a quadruped's four feet against two);
    None when the up looks right, or nothing stands (a snake, a fish), or
    only two feet do: a biped is about as deep as its feet are long, and
    its heels lie at the bottom of its back as well."""
    has_child = np.zeros(len(rig), dtype=bool)
    has_child[rig.parents[rig.parents >= 0]] = True
    ends = vertices[rig.markers[~has_child & (rig.markers >= 0)]]
    if len(ends) < 3:
        return None
    surface = vertices[used_vertices(faces, len(vertices))]
    counts = [_ends_at_bottom(surface, ends, axis) for axis in _AXES]
    along_up = _ends_at_bottom(surface, ends, np.asarray(rig.up, dtype=float))
    best = int(np.argmax(counts))
    if counts[best] >= 3 and along_up <= counts[best] - 2:
        return _AXES[best], counts[best], along_up
    return None
