"""Figures for the C kernels (printed; timing is never pass/fail).

    make bench        or        /usr/bin/python3 bench/bench_kernels.py

MVC: 42,000 points against a cage of 244 vertices / 484 faces, on 1 and 2
threads. Reconstruction: 48 frames of 42,000 points from that cage. Sparse:
factor and solve a 40,000-unknown grid Laplacian (CHOLMOD) and a
non-symmetric one (LU: this size is UMFPACK's, a small one KLU's)."""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402


def uv_sphere_cage(rings: int = 11, segments: int = 22) -> tuple[np.ndarray, np.ndarray]:
    """A closed, outward-oriented ellipsoid cage with rings * segments + 2 vertices."""
    theta = np.linspace(0, np.pi, rings + 2)[1:-1]
    phi = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    body = np.stack([np.sin(t) * np.cos(p), np.cos(t), np.sin(t) * np.sin(p)], axis=-1).reshape(-1, 3)
    vertices = np.vstack([[0, 1, 0], body, [0, -1, 0]]) * [2.0, 1.0, 0.7]
    top, bottom = 0, len(vertices) - 1
    ring = lambda r, s: 1 + r * segments + s % segments  # noqa: E731
    faces = [(top, ring(0, s + 1), ring(0, s)) for s in range(segments)]
    for r in range(rings - 1):
        for s in range(segments):
            a, b, c, d = ring(r, s), ring(r, s + 1), ring(r + 1, s + 1), ring(r + 1, s)
            faces += [(a, b, c), (a, c, d)]
    faces += [(bottom, ring(rings - 1, s), ring(rings - 1, s + 1)) for s in range(segments)]
    return vertices, np.array(faces, dtype=np.int32)


def points_inside(count: int, seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    return directions * rng.uniform(0, 0.9, (count, 1)) ** (1 / 3) * [2.0, 1.0, 0.7]


def best_of(function, repeats: int = 3) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def mvc_seconds() -> float:
    cage, faces = uv_sphere_cage()
    points = points_inside(42_000)
    return best_of(lambda: seqmorph.mvc_weights(cage, faces, points))


def grid_laplacian(side: int, skew: float = 0.0):
    """Triplets of the 5-point Laplacian plus identity on a side x side grid;
    `skew` makes it non-symmetric."""
    index = np.arange(side * side).reshape(side, side)
    rows, cols, vals = [index.ravel()], [index.ravel()], [np.full(side * side, 5.0)]
    for a, b in ((index[:, :-1], index[:, 1:]), (index[:-1], index[1:])):
        rows += [a.ravel(), b.ravel()]
        cols += [b.ravel(), a.ravel()]
        vals += [np.full(a.size, -1.0 - skew), np.full(a.size, -1.0 + skew)]
    n = side * side
    return np.concatenate(rows), np.concatenate(cols), np.concatenate(vals), (n, n)


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--mvc-only":
        print(mvc_seconds())
        return
    cores = os.cpu_count()
    print(f"seqmorph kernel figures on {cores} cores\n")
    rows = []
    per_threads = {}
    for threads in (1, 2):
        env = dict(os.environ, OMP_NUM_THREADS=str(threads))
        out = subprocess.run([sys.executable, __file__, "--mvc-only"], env=env, check=True,
                             capture_output=True, text=True).stdout
        per_threads[threads] = float(out.strip().splitlines()[-1])
    rows.append(("MVC 42,000 points, cage 244 v / 484 f, 1 thread", per_threads[1], "< 1 s"))
    rows.append(("MVC same, 2 threads", per_threads[2],
                 f"speed-up {per_threads[1] / per_threads[2]:.2f}x"))

    cage, faces = uv_sphere_cage()
    weights = seqmorph.mvc_weights(cage, faces, points_inside(42_000))
    rng = np.random.default_rng(2)
    cages = cage[None] + rng.normal(scale=0.05, size=(48,) + cage.shape)
    rows.append(("cage_deform 48 frames x 42,000 points", best_of(lambda: seqmorph.cage_deform(weights, cages)),
                 "< 0.3 s"))

    spd = grid_laplacian(200)
    rhs = rng.normal(size=(spd[3][0], 3))
    rows.append(("CHOLMOD factor, 40,000-unknown Laplacian", best_of(lambda: seqmorph.CholeskyFactor.spd(spd)), ""))
    factor = seqmorph.CholeskyFactor.spd(spd)
    rows.append(("CHOLMOD solve, 3 right-hand sides", best_of(lambda: factor.solve(rhs)), ""))
    skew = grid_laplacian(200, skew=0.3)
    rows.append(("LU factor (UMFPACK), 40,000 unknowns, non-symmetric", best_of(lambda: seqmorph.LUFactor(skew)), ""))
    lu = seqmorph.LUFactor(skew)
    rows.append(("LU solve (UMFPACK), 2 right-hand sides", best_of(lambda: lu.solve(rhs[:, :2])), ""))

    sphere, sphere_faces = uv_sphere_cage(71, 142)
    near = sphere * rng.uniform(0.9, 1.1, size=(len(sphere), 1))
    rows.append((f"triangle tree build, {len(sphere_faces):,} faces",
                 best_of(lambda: seqmorph.geometry.kernels.TriangleTree(sphere, sphere_faces)), ""))
    tree = seqmorph.geometry.kernels.TriangleTree(sphere, sphere_faces)
    first = tree.closest_points(near)
    rows.append((f"closest points, {len(near):,} queries near the surface",
                 best_of(lambda: tree.closest_points(near)), ""))
    rows.append(("closest points, same, each started from its answer",
                 best_of(lambda: tree.closest_points(near, first.face)), "a fit's later rounds"))
    moved = sphere * [1.1, 1.0, 0.9]
    rows.append(("triangle tree refit to moved vertices", best_of(lambda: tree.move(moved)),
                 "instead of a new build"))

    sphere_edges = seqmorph.geometry.triangles.edges(sphere_faces, len(sphere))
    along = sphere[sphere_edges[:, 1]] - sphere[sphere_edges[:, 0]]
    rest_squares = np.einsum("ei,ei->e", along, along)
    strained = sphere[:, None] * rng.uniform(0.7, 1.4, size=(len(sphere), 48, 3))
    low, high = np.full(48, 0.25), np.full(48, 4.0)

    def beyond_in_numpy():
        moved = strained[sphere_edges[:, 1]] - strained[sphere_edges[:, 0]]
        ratio = np.einsum("efi,efi->ef", moved, moved) / rest_squares[:, None]
        return np.nonzero((ratio < low) | (ratio > high))

    kernel = best_of(lambda: seqmorph.geometry.kernels.edges_beyond(strained, sphere_edges,
                                                                    rest_squares, low, high))
    rows.append((f"edges past 2x / below 0.5x, {len(sphere_edges):,} edges x 48 frames", kernel,
                 f"numpy {best_of(beyond_in_numpy) / kernel:.1f}x slower (the refinement's guard)"))

    side = 60
    plane = np.stack(np.meshgrid(np.linspace(0, 1, side), np.linspace(0, 1, side)), -1)
    plane = plane.reshape(-1, 2)
    index = np.arange(side * side).reshape(side, side)
    a, b, c, d = (index[:-1, :-1].ravel(), index[:-1, 1:].ravel(), index[1:, 1:].ravel(),
                  index[1:, :-1].ravel())
    grid_faces = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    border = (plane == 0).any(axis=1) | (plane == 1).any(axis=1)
    folded = plane.copy()
    pushed = rng.choice(np.flatnonzero(~border), len(plane) // 10, replace=False)
    folded[pushed] += rng.normal(scale=1.5 / side, size=(len(pushed), 2))
    area = 1.0 / (side - 1) ** 2

    def untangle():
        return seqmorph.geometry.kernels.untangle_plane(folded, grid_faces, ~border, 0.1 * area,
                                                        0.1 * area)

    p, q, r = (folded[grid_faces[:, k]] for k in range(3))
    before = int((((q - p)[:, 0] * (r - p)[:, 1] - (q - p)[:, 1] * (r - p)[:, 0]) <= 0).sum())
    rows.append((f"untangle a {side} x {side} plane grid, a tenth of it pushed", best_of(untangle),
                 f"folded triangles {before} -> {untangle()[1]}"))

    width = max(len(r[0]) for r in rows)
    print(f"{'kernel':<{width}}  {'seconds':>9}  target / note")
    for name, seconds, note in rows:
        print(f"{name:<{width}}  {seconds:9.4f}  {note}")


if __name__ == "__main__":
    main()
