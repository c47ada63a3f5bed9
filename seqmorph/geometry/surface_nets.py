"""Surface nets (Gibson 1998): a closed triangle mesh of the zero level set
of a function sampled on a grid. One vertex per grid cell that the surface
crosses (the mean of the cell's edge crossings), one quad per crossed grid
edge. Used to make the synthetic characters."""
from __future__ import annotations

import numpy as np

from ..errors import ArgumentError

__all__ = ["surface_nets"]

# For edges along axis a, the offsets (in the two other axes) of the four
# cells around the edge, in counter-clockwise order seen from +a.
_AROUND = {0: [(0, -1, -1), (0, 0, -1), (0, 0, 0), (0, -1, 0)],
           1: [(-1, 0, -1), (-1, 0, 0), (0, 0, 0), (0, 0, -1)],
           2: [(-1, -1, 0), (0, -1, 0), (0, 0, 0), (-1, 0, 0)]}


def surface_nets(values: np.ndarray, origin, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangulate {x : f(x) = 0} from samples values[i, j, k] = f(origin +
    spacing * (i, j, k)), negative inside.

    The samples on the grid's border must be positive (the surface lies
    inside the grid); the result is then closed, with outward faces.
    Returns vertices (n, 3) float64 and faces (m, 3) int32.
    """
    s = np.asarray(values, dtype=np.float64)
    if s.ndim != 3 or min(s.shape) < 3:
        raise ArgumentError("values: need a 3-D grid of at least 3 samples per axis")
    border = np.concatenate([s[[0, -1]].ravel(), s[:, [0, -1]].ravel(), s[:, :, [0, -1]].ravel()])
    if (border <= 0).any():
        raise ArgumentError("values: the surface touches the grid's border")
    inside = s < 0
    cells = tuple(n - 1 for n in s.shape)
    total = np.zeros(cells + (3,))
    count = np.zeros(cells)
    quads = []
    for axis in range(3):
        lo = [slice(None)] * 3
        hi = [slice(None)] * 3
        lo[axis], hi[axis] = slice(0, -1), slice(1, None)
        a, b = s[tuple(lo)], s[tuple(hi)]
        crossed = inside[tuple(lo)] != inside[tuple(hi)]
        edge = np.argwhere(crossed)
        t = a[crossed] / (a[crossed] - b[crossed])
        point = edge.astype(np.float64)
        point[:, axis] += t
        # Every cell that has this edge gets its crossing point.
        others = [k for k in range(3) if k != axis]
        for d0 in (-1, 0):
            for d1 in (-1, 0):
                cell = edge.copy()
                cell[:, others[0]] += d0
                cell[:, others[1]] += d1
                keep = np.all((cell >= 0) & (cell < cells), axis=1)
                index = tuple(cell[keep].T)
                np.add.at(total, index, point[keep])
                np.add.at(count, index, 1)
        # The border is outside, so every crossed edge has four cells.
        ring = np.stack([edge + offset for offset in _AROUND[axis]], axis=1)
        outward = inside[tuple(lo)][crossed]  # inside at the low end: normal +axis
        ring[~outward] = ring[~outward][:, ::-1]
        quads.append(ring)

    active = count > 0
    vertex_id = np.full(cells, -1, dtype=np.int64)
    vertex_id[active] = np.arange(active.sum())
    vertices = np.asarray(origin, dtype=np.float64) + spacing * (total[active] / count[active, None])
    quad = vertex_id[tuple(np.concatenate(quads).transpose(2, 0, 1))]
    faces = np.concatenate([quad[:, [0, 1, 2]], quad[:, [0, 2, 3]]])
    return vertices, faces.astype(np.int32)
