"""The normal at a closest point (seqmorph.geometry.pseudo_normals): the
feature's pseudo-normal, the same whichever of the triangles there the
query names."""
import numpy as np
import pytest

from seqmorph.errors import ArgumentError, MeshError
from seqmorph.geometry.kernels import ClosestPoints, TriangleTree
from seqmorph.geometry.pseudo_normals import FeatureNormals
from seqmorph.geometry.triangles import face_normals
from conftest import icosphere

# a unit cube, two triangles a side, wound outward
CUBE = np.array([[x, y, z] for x in (0.0, 1.0) for y in (0.0, 1.0) for z in (0.0, 1.0)])
CUBE_FACES = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                       [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])


def _unit(v):
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def test_the_cube_is_wound_outward():
    centres = CUBE[CUBE_FACES].mean(axis=1) - 0.5
    assert (np.einsum("ij,ij->i", face_normals(CUBE, CUBE_FACES), centres) > 0).all()


def test_inside_a_face_on_an_edge_and_at_a_corner():
    normals = FeatureNormals(CUBE, CUBE_FACES)
    tree = TriangleTree(CUBE, CUBE_FACES)
    found = tree.closest_points(np.array([[0.3, 0.6, 1.5],     # above the top, inside a face
                                          [1.5, 0.5, 1.5],     # beyond the edge x = z = 1
                                          [1.5, 1.5, 1.5],     # beyond the corner (1, 1, 1)
                                          [0.5, 0.5, 1.5]]))   # above the top's diagonal
    at = _unit(normals.at(found))
    np.testing.assert_allclose(at[0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(at[1], _unit(np.array([1.0, 0, 1])), atol=1e-12)
    np.testing.assert_allclose(at[2], _unit(np.ones(3)), atol=1e-12)
    np.testing.assert_allclose(at[3], [0, 0, 1], atol=1e-12)  # an edge between coplanar faces


def test_whichever_triangle_is_named_the_normal_is_the_same():
    # The closest point (1, 0.5, 1) lies on the edge x = z = 1: named as on
    # a top triangle or on a side triangle, the face normals disagree (that
    # sign test went either way), the pseudo-normal does not.
    normals = FeatureNormals(CUBE, CUBE_FACES)
    point = np.array([[1.0, 0.5, 1.0]])
    on_edge = np.flatnonzero(((CUBE_FACES == 5) | (CUBE_FACES == 7)).sum(axis=1) == 2)
    assert len(on_edge) == 2
    answers = [normals.at(ClosestPoints(point, np.array([f]), np.zeros(1)))[0] for f in on_edge]
    face = face_normals(CUBE, CUBE_FACES)[on_edge]
    assert face[0] @ face[1] < 0.5  # the two faces' own normals are far apart
    np.testing.assert_allclose(answers[0], answers[1], atol=1e-15)
    # at a corner, named by each of the six triangles around it
    corner = np.array([[1.0, 1.0, 1.0]])
    around = np.flatnonzero((CUBE_FACES == 7).any(axis=1))
    answers = np.array([normals.at(ClosestPoints(corner, np.array([f]), np.zeros(1)))[0]
                        for f in around])
    np.testing.assert_allclose(answers, np.repeat(answers[:1], len(around), axis=0), atol=1e-15)


def test_a_turned_mesh_has_its_normals_turned_and_moved_reuses_the_sides():
    angle = 0.7
    turn = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0],
                     [0, 0, 1]])
    queries = np.random.default_rng(2).normal(0.5, 1.0, (200, 3))
    plain = FeatureNormals(CUBE, CUBE_FACES)
    turned = plain.moved(CUBE @ turn.T)
    assert turned.topology is plain.topology
    here = plain.at(TriangleTree(CUBE, CUBE_FACES).closest_points(queries))
    there = turned.at(TriangleTree(CUBE @ turn.T, CUBE_FACES).closest_points(queries @ turn.T))
    np.testing.assert_allclose(there, here @ turn.T, atol=1e-9)


def _reference(vertices, faces, point, face):
    """The pseudo-normal at `point` on `face`, found point by point: the
    faces sharing the side or corner the point lies on, by their corners."""
    normals = face_normals(vertices, faces)
    corners = faces[face]
    weights = np.linalg.lstsq(np.vstack([vertices[corners].T, np.ones(3)]),
                              np.append(point, 1.0), rcond=None)[0]
    off = weights <= 1e-9
    if off.sum() == 1:
        side = set(corners[~off].tolist())
        return sum(normals[f] for f in range(len(faces)) if side <= set(faces[f].tolist()))
    if off.sum() >= 2:
        vertex = corners[np.argmax(weights)]
        total = np.zeros(3)
        for f in np.flatnonzero((faces == vertex).any(axis=1)):
            slot = list(faces[f]).index(vertex)
            u = vertices[faces[f][(slot + 1) % 3]] - vertices[vertex]
            w = vertices[faces[f][(slot + 2) % 3]] - vertices[vertex]
            total += np.arctan2(np.linalg.norm(np.cross(u, w)), u @ w) * normals[f]
        return total
    return normals[face]


def test_faces_sides_and_corners_of_a_wavy_sheet_match_a_point_by_point_reference():
    # a 6 x 6 grid, its heights uneven, so no two faces around a side or a
    # corner are alike; points inside faces, on sides and at corners
    x, y = np.meshgrid(np.linspace(0, 1, 6), np.linspace(0, 1, 6))
    vertices = np.column_stack([x.ravel(), y.ravel(), 0.2 * np.sin(7 * x.ravel() + 3 * y.ravel())])
    quads = [(i * 6 + j, i * 6 + j + 1, (i + 1) * 6 + j + 1, (i + 1) * 6 + j)
             for i in range(5) for j in range(5)]
    faces = np.array([t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))])
    rng = np.random.default_rng(5)
    face = rng.integers(0, len(faces), 300)
    weights = rng.dirichlet(np.ones(3), 300)
    weights[np.arange(100, 200), rng.integers(0, 3, 100)] = 0.0  # on a side
    weights[200:] = np.eye(3)[rng.integers(0, 3, 100)]            # at a corner
    weights /= weights.sum(axis=1, keepdims=True)
    points = np.einsum("ij,ijk->ik", weights, vertices[faces[face]])
    at = FeatureNormals(vertices, faces).at(ClosestPoints(points, face, np.zeros(300)))
    expected = np.array([_reference(vertices, faces, p, f) for p, f in zip(points, face)])
    np.testing.assert_allclose(at, expected, atol=1e-12)
    sides = np.linalg.norm(at[100:200], axis=1)
    assert (sides > 1.2).sum() > 50  # most sides are between two faces, not at the sheet's rim


def test_a_face_out_of_range_or_points_of_the_wrong_shape_are_refused():
    normals = FeatureNormals(CUBE, CUBE_FACES)
    point = np.array([[0.5, 0.5, 1.0]])
    for face in (-1, len(CUBE_FACES)):
        with pytest.raises(MeshError, match="out of range"):
            normals.at(ClosestPoints(point, np.array([face]), np.zeros(1)))
    with pytest.raises(ArgumentError, match="points"):
        normals.at(ClosestPoints(np.zeros((1, 2)), np.array([0]), np.zeros(1)))
    with pytest.raises(ArgumentError, match="face"):
        normals.at(ClosestPoints(point, np.array([0, 1]), np.zeros(2)))


def test_faces_against_is_the_sign_of_each_normal_at_its_centres_closest_point():
    vertices, faces = icosphere(2)
    rng = np.random.default_rng(6)
    moved = vertices * (1 + 0.3 * rng.random((len(vertices), 1)))  # bumpy, inside and out
    triangles = faces.copy()
    flip = rng.random(len(faces)) < 0.3
    triangles[flip] = triangles[flip][:, ::-1]
    features, tree = FeatureNormals(vertices, faces), TriangleTree(vertices, faces)
    a, b, c = (moved[triangles[:, k]] for k in range(3))
    under = tree.closest_points((a + b + c) / 3.0)
    expected = np.einsum("ij,ij->i", np.cross(b - a, c - a), features.at(under)) < 0
    np.testing.assert_array_equal(features.against(tree, moved, triangles), expected)
    named_wrongly = np.repeat(under.face[::-1, None], 3, axis=1)  # off the faces: hints only
    np.testing.assert_array_equal(features.against(tree, moved, triangles, named_wrongly),
                                  expected)
    assert 0.2 < expected.mean() < 0.4  # the reversed ones, about


def test_triangles_on_the_surface_take_the_normal_of_the_face_their_corners_lie_on():
    # each face's inner triangle (corners a fifth of the way in), every
    # third turned over, and one across each edge's middle: told the faces
    # under their corners, the same answers as the search's
    vertices, faces = icosphere(2)
    features, tree = FeatureNormals(vertices, faces), TriangleTree(vertices, faces)
    shares = np.array([[0.6, 0.2, 0.2], [0.2, 0.6, 0.2], [0.2, 0.2, 0.6]])
    inner = np.einsum("ck,fkd->fcd", shares, vertices[faces])
    turned = np.arange(len(faces)) % 3 == 0
    inner[turned] = inner[turned][:, ::-1]
    under = tree.closest_points(inner.reshape(-1, 3)).face.reshape(-1, 3)
    assert (under == np.arange(len(faces))[:, None]).all()
    triangles = np.arange(inner.size // 3).reshape(-1, 3)
    told = features.against(tree, inner.reshape(-1, 3), triangles, under)
    np.testing.assert_array_equal(told, turned)
    np.testing.assert_array_equal(told, features.against(tree, inner.reshape(-1, 3), triangles))
    across = np.stack([inner[:, 0], inner[:, 1], np.roll(inner[:, 2], 1, axis=0)], axis=1)
    under = tree.closest_points(across.reshape(-1, 3)).face.reshape(-1, 3)
    np.testing.assert_array_equal(features.against(tree, across.reshape(-1, 3), triangles, under),
                                  features.against(tree, across.reshape(-1, 3), triangles))


def test_faces_against_refuses_indices_out_of_range_and_another_meshs_tree():
    vertices, faces = icosphere(1)
    features = FeatureNormals(vertices, faces)
    with pytest.raises(MeshError, match="out of range"):
        features.against(TriangleTree(vertices, faces), vertices, faces + len(vertices))
    finer, finer_faces = icosphere(2)  # its faces past the coarser mesh's
    with pytest.raises(MeshError, match="out of range"):
        features.against(TriangleTree(finer, finer_faces), finer, finer_faces)
