"""Mean value coordinates against an independent implementation, and their
defining properties in every case the kernel handles specially."""
import numpy as np
import pytest

import seqmorph
from seqmorph import _core
from conftest import icosphere


def reference_mvc(cage, faces, x):
    """Ju et al.'s construction from the mean vector: for each triangle the
    integral of the unit sphere over its projection is m = sum of half the
    edge angles times the edge-plane normals; m = sum lambda_i u_i gives the
    triangle's share lambda_i / d_i of each vertex's weight. (The kernel
    uses the closed-form trigonometric version instead.)"""
    offsets = cage - x
    d = np.linalg.norm(offsets, axis=1)
    u = offsets / d[:, None]
    w = np.zeros(len(cage))
    for tri in faces:
        uu = u[tri]
        m = np.zeros(3)
        for a, b in ((0, 1), (1, 2), (2, 0)):
            n = np.cross(uu[a], uu[b])
            theta = np.arctan2(np.linalg.norm(n), uu[a] @ uu[b])
            m += 0.5 * theta * n / np.linalg.norm(n)
        lam = np.linalg.solve(uu.T, m)
        w[tri] += lam / d[tri]
    return w / w.sum()


def points_around(cage_radii, rng, count):
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    inner = directions[: count // 2] * rng.uniform(0.0, 0.6, (count // 2, 1))
    outer = directions[count // 2:] * rng.uniform(1.5, 4.0, (count - count // 2, 1))
    return np.vstack([inner, outer])


def test_matches_independent_implementation(star_cage, rng):
    cage, faces, radii = star_cage
    points = points_around(radii, rng, 60)
    w = seqmorph.mvc_weights(cage, faces, points)
    expected = np.array([reference_mvc(cage, faces, p) for p in points])
    np.testing.assert_allclose(w, expected, atol=1e-10)


def test_partition_of_unity_and_linear_precision(star_cage, rng):
    cage, faces, radii = star_cage
    points = points_around(radii, rng, 2000)
    w = seqmorph.mvc_weights(cage, faces, points)
    assert w.shape == (2000, len(cage)) and w.dtype == np.float64
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(w @ cage, points, atol=1e-10)


def test_positive_inside_a_convex_cage(rng):
    cage, faces = icosphere(2)
    points = rng.uniform(-0.4, 0.4, (100, 3))
    w = seqmorph.mvc_weights(cage, faces, points)
    assert (w > 0).all()


def test_point_on_a_face_uses_only_that_face(star_cage):
    cage, faces, _ = star_cage
    bary = np.array([0.2, 0.3, 0.5])
    for f in (0, 17, 40):
        point = bary @ cage[faces[f]]
        w = seqmorph.mvc_weights(cage, faces, point[None])[0]
        expected = np.zeros(len(cage))
        expected[faces[f]] = bary
        np.testing.assert_allclose(w, expected, atol=1e-9)


def test_point_on_an_edge_interpolates_the_edge(star_cage):
    cage, faces, _ = star_cage
    a, b = faces[5][0], faces[5][1]
    point = 0.3 * cage[a] + 0.7 * cage[b]
    w = seqmorph.mvc_weights(cage, faces, point[None])[0]
    expected = np.zeros(len(cage))
    expected[a], expected[b] = 0.3, 0.7
    np.testing.assert_allclose(w, expected, atol=1e-9)


def test_point_at_a_vertex_takes_that_vertex(star_cage):
    cage, faces, _ = star_cage
    w = seqmorph.mvc_weights(cage, faces, cage[[3, 30]])
    np.testing.assert_array_equal(w[0], np.eye(len(cage))[3])
    np.testing.assert_array_equal(w[1], np.eye(len(cage))[30])


def test_point_in_a_face_plane_outside_the_face():
    # Octahedron: the plane x + y + z = 1 holds face (0, 2, 4); (1.5, 0.5, -1)
    # is in it but outside the face.
    cage = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    faces = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5],
                      [3, 1, 5], [0, 3, 5]])
    point = np.array([[1.5, 0.5, -1.0], [2.0, -1.0, 0.0]])  # the second: on an edge's line
    w = seqmorph.mvc_weights(cage, faces, point)
    np.testing.assert_allclose(w.sum(axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(w @ cage, point, atol=1e-9)


def test_points_computed_four_at_a_time_match_points_computed_alone(star_cage, rng):
    # The kernel takes points four at a time in SIMD lanes and hands a lane
    # that meets a degenerate case (at a vertex, on a face or an edge) to the
    # one-point path; a call with fewer than four points takes that path only.
    cage, faces, radii = star_cage
    a, b = faces[5][0], faces[5][1]
    special = np.array([cage[7], [0.2, 0.3, 0.5] @ cage[faces[17]], 0.3 * cage[a] + 0.7 * cage[b]])
    points = np.vstack([points_around(radii, rng, 14), special])[rng.permutation(17)]
    together = seqmorph.mvc_weights(cage, faces, points)
    alone = np.array([seqmorph.mvc_weights(cage, faces, p[None])[0] for p in points])
    np.testing.assert_allclose(together, alone, rtol=0, atol=1e-13)
    np.testing.assert_allclose(together @ cage, points, atol=1e-10)


def test_orientation_does_not_change_the_coordinates(star_cage, rng):
    cage, faces, radii = star_cage
    points = points_around(radii, rng, 50)
    w = seqmorph.mvc_weights(cage, faces, points)
    np.testing.assert_allclose(seqmorph.mvc_weights(cage, faces[:, ::-1], points), w, atol=1e-12)


def test_accepts_lists_and_other_dtypes(star_cage):
    cage, faces, _ = star_cage
    point = [[0.1, 0.0, 0.2]]
    w = seqmorph.mvc_weights(cage.astype(np.float32).tolist(), faces.astype(np.int64), point)
    np.testing.assert_allclose(w.sum(), 1.0)
    # a non-contiguous view is copied by the public function
    w2 = seqmorph.mvc_weights(np.asfortranarray(cage), faces[::1], np.array(point))
    assert w2.shape == (1, len(cage))


@pytest.mark.parametrize("change, argument", [
    (lambda c, f, p: (c, f[:-1], p), "cage_faces: surface is not closed"),
    (lambda c, f, p: (c, np.vstack([f[1:], f[:1, ::-1]]), p), "cage_faces: faces are not consistently"),
    (lambda c, f, p: (c, np.where(f == 7, 99, f), p), "cage_faces: index out of range"),
    (lambda c, f, p: (c, np.where(f == 7, -1, f), p), "cage_faces: index out of range"),
    (lambda c, f, p: (c, np.vstack([f, [[1, 1, 2]]]), p), "cage_faces: face uses the same vertex twice"),
    (lambda c, f, p: (np.where(np.arange(c.size).reshape(c.shape) == 7, np.nan, c), f, p),
     "cage_vertices: value is NaN or infinite (row 2)"),
    (lambda c, f, p: (c, f, np.array([[0.0, 0.0, 0.0], [np.inf, 0, 0]])),
     "points: value is NaN or infinite (row 1)"),
    (lambda c, f, p: (np.zeros((0, 3)), np.zeros((0, 3), int), p), "cage_vertices: a cage needs"),
])
def test_bad_input_raises_mesh_error_naming_the_argument(star_cage, change, argument):
    cage, faces, _ = star_cage
    args = change(cage, faces, np.zeros((1, 3)))
    with pytest.raises(seqmorph.MeshError, match=argument.replace("(", r"\(").replace(")", r"\)")):
        seqmorph.mvc_weights(*args)
    assert issubclass(seqmorph.MeshError, ValueError)


@pytest.mark.parametrize("args, message", [
    (lambda c, f: (c[:, :2], f, np.zeros((1, 3))), "cage_vertices: expected shape"),
    (lambda c, f: (c, f, np.zeros(3)), "points: expected shape"),
    (lambda c, f: (c, f.astype(float), np.zeros((1, 3))), "cage_faces: expected integers"),
    (lambda c, f: (c, f, np.array([["a", "b", "c"]])), "points: expected real numbers"),
])
def test_wrong_shapes_and_dtypes_raise_value_error(star_cage, args, message):
    cage, faces, _ = star_cage
    with pytest.raises(ValueError, match=message):
        seqmorph.mvc_weights(*args(cage, faces))


def test_core_refuses_anything_but_exact_layouts(star_cage):
    cage, faces, _ = star_cage
    points = np.zeros((2, 3))
    out = np.empty((2, len(cage)))
    with pytest.raises(ValueError, match="cage_vertices: dtype must be float64"):
        _core.mvc_weights(cage.astype(np.float32), faces, points, out)
    with pytest.raises(ValueError, match="cage_faces: dtype must be int32"):
        _core.mvc_weights(cage, faces.astype(np.int64), points, out)
    with pytest.raises(ValueError, match="points: must be a C-contiguous array"):
        _core.mvc_weights(cage, faces, np.zeros((3, 2)).T, out)
    with pytest.raises(ValueError, match="out: dimension 1 must be"):
        _core.mvc_weights(cage, faces, points, np.empty((2, 3)))
    readonly = out.copy()
    readonly.flags.writeable = False
    with pytest.raises(ValueError, match="out: must be a C-contiguous, writable array"):
        _core.mvc_weights(cage, faces, points, readonly)
    with pytest.raises(TypeError, match="points: expected an array"):
        _core.mvc_weights(cage, faces, [[0.0, 0.0, 0.0]], out)
    with pytest.raises(ValueError, match="cage_faces: must have 2 dimensions"):
        _core.mvc_weights(cage, faces.ravel(), points, out)
