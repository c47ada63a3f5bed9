"""Closed primitive surfaces, for the demo, the tests and the synthetic
characters the project ships."""
from __future__ import annotations

import numpy as np

__all__ = ["tube_surface"]


def tube_surface(xs, radii, segments: int, cap: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed surface around the x axis: a ring of `segments` vertices of
    radius radii[i] at each xs[i], and a pole `cap` beyond each end.

    Returns vertices (len(xs) * segments + 2, 3) and outward faces (int32).
    """
    xs = np.asarray(xs, dtype=np.float64)
    radii = np.broadcast_to(np.asarray(radii, dtype=np.float64), xs.shape)
    phi = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    rings = np.stack([np.repeat(xs[:, None], segments, 1),
                      radii[:, None] * np.cos(phi), radii[:, None] * np.sin(phi)], axis=-1)
    vertices = np.vstack([[[xs[0] - cap, 0, 0]], rings.reshape(-1, 3), [[xs[-1] + cap, 0, 0]]])
    last = len(vertices) - 1
    s = np.arange(segments)
    ring = lambda r, k: 1 + r * segments + k % segments  # noqa: E731
    faces = [np.stack([np.zeros(segments, int), ring(0, s), ring(0, s + 1)], 1)]
    for r in range(len(xs) - 1):
        a, b, c, d = ring(r, s), ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s)
        faces += [np.stack([a, d, c], 1), np.stack([a, c, b], 1)]
    faces.append(np.stack([np.full(segments, last), ring(len(xs) - 1, s + 1),
                           ring(len(xs) - 1, s)], 1))
    return vertices, np.vstack(faces).astype(np.int32)
