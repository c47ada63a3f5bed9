"""The normal at a closest point (seqmorph.geometry.pseudo_normals): the
feature's pseudo-normal, the same whichever of the triangles there the
query names."""
import numpy as np

from seqmorph.geometry.kernels import ClosestPoints, TriangleTree
from seqmorph.geometry.pseudo_normals import FeatureNormals
from seqmorph.geometry.triangles import face_normals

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
