"""The template fitting's normal equations in one pattern
(seqmorph.correspondence.fitting_system) against the least squares they
stand for, and a refactored round against a fresh factorization."""
import numpy as np

from seqmorph import synthetic
from seqmorph.correspondence.fitting_system import FittingSystem
from seqmorph.correspondence.xparam import _uniform_laplacian
from seqmorph.geometry.sparse import CholeskyFactor
from seqmorph.geometry.triangles import edges, scatter_add


def _round(rng, vertices, faces, weight):
    """A round's pulls: half the vertices to points, a few markers, and
    target points pulling barycentric points of random triangles (the last
    face among them, which has a repeated corner)."""
    n = len(vertices)
    ids = np.sort(rng.choice(n, n // 2, replace=False))
    markers = rng.choice(n, 12)                       # a vertex may be twice a marker
    on = np.concatenate([rng.integers(0, len(faces), 800), [len(faces) - 1] * 20])
    bary = rng.dirichlet([1.0, 1.0, 1.0], len(on))
    return ([(ids, weight, vertices[ids] + 0.01 * rng.normal(size=(len(ids), 3))),
             (markers, 30.0, vertices[markers] + 0.02)],
            (on, bary, weight, rng.normal(scale=0.1, size=(len(on), 3))))


def _least_squares(laplacian, detail, faces, points, surface):
    """The same round solved as the stacked least squares (A, b)."""
    lap_rows, lap_cols, lap_values = laplacian
    n = len(detail)
    rows, cols, values, rhs, next_row = [lap_rows], [lap_cols], [lap_values], [detail], n
    for ids, weight, targets in points:
        rows.append(next_row + np.arange(len(ids)))
        cols.append(ids)
        values.append(np.full(len(ids), weight))
        rhs.append(weight * targets)
        next_row += len(ids)
    on, bary, weight, targets = surface
    rows.append(np.repeat(next_row + np.arange(len(on)), 3))
    cols.append(faces[on].ravel())
    values.append(weight * bary.ravel())
    rhs.append(weight * targets)
    next_row += len(on)
    matrix = (np.concatenate(rows), np.concatenate(cols), np.concatenate(values), (next_row, n))
    return CholeskyFactor.least_squares(matrix).solve(np.concatenate(rhs))


def test_every_round_solves_its_least_squares_in_one_refactored_pattern():
    rng = np.random.default_rng(5)
    tabby = synthetic.make_character("tabby")
    vertices, faces = tabby.vertices, tabby.faces
    a, b = faces[0, 0], faces[0, 1]
    faces = np.vstack([faces, [a, a, b]])  # a triangle with a repeated corner
    n = len(vertices)
    laplacian = _uniform_laplacian(n, edges(faces, n))
    detail = scatter_add(laplacian[0], laplacian[2][:, None] * vertices[laplacian[1]], n)
    system = FittingSystem(laplacian, detail, faces)
    assert (system.rows <= system.cols).all()
    for weight in (0.3, 2.0, 10.0):  # factored, then refactored twice
        points, surface = _round(rng, vertices, faces, weight)
        fitted = system.solve(*system.equations(points, surface))
        expected = _least_squares(laplacian, detail, faces, points, surface)
        np.testing.assert_allclose(fitted, expected, atol=1e-10 * np.abs(expected).max())
