"""The skeleton-driven cage: closed, outward, enclosing, attached to joints,
and with the same faces for two characters with the same joint tree."""
import dataclasses
import itertools

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.build import RING_SIZE
from seqmorph.skeleton.frames import minimal_rotation
from seqmorph.geometry.hull import hull_polygons
from seqmorph.skeleton.joints import BRANCH


@pytest.fixture(scope="module")
def bound():
    result = {}
    for name in synthetic.CHARACTERS:
        c = synthetic.make_character(name)
        skeleton = seqmorph.locate_joints(c.vertices, c.faces, c.rig)
        result[name] = (c, skeleton, seqmorph.build_cage(skeleton, c.vertices, c.faces))
    return result


def test_cage_is_closed_outward_and_encloses_the_mesh(bound):
    for c, skeleton, cage in bound.values():
        edges = np.concatenate([cage.faces[:, [0, 1]], cage.faces[:, [1, 2]],
                                cage.faces[:, [2, 0]]])
        assert len(np.unique(edges, axis=0)) == len(edges)           # each direction once
        assert len(np.unique(np.sort(edges, axis=1), axis=0)) * 2 == len(edges)  # closed
        inside = seqmorph.winding_numbers(cage.vertices, cage.faces, c.vertices)
        assert (inside > 0.5).mean() >= 0.995
        assert np.allclose(inside[inside > 0.5], 1, atol=1e-6)    # outward: +1, not -1
        assert 150 <= len(cage.vertices) <= 260


def test_every_cage_vertex_is_a_ring_apex_or_bulge_vertex_of_its_joint(bound):
    c, skeleton, cage = bound["tabby"]
    assert set(cage.rings) == {j for j, k in enumerate(skeleton.kinds) if k != BRANCH}
    assert set(cage.bulges) == {j for j, k in enumerate(skeleton.kinds) if k == BRANCH}
    owned = np.concatenate([*cage.rings.values(), list(cage.apex.values()), *cage.bulges.values()])
    assert np.array_equal(np.sort(owned), np.arange(len(cage.vertices)))
    for j, ids in [*cage.rings.items(), *cage.bulges.items()]:
        assert (cage.joint[ids] == j).all()
    assert all(len(ring) == RING_SIZE for ring in cage.rings.values())
    assert all(1 <= len(ids) <= 4 for ids in cage.bulges.values())
    for j, apex in cage.apex.items():
        assert cage.joint[apex] == j


def test_same_tree_gives_the_same_faces(bound):
    a, b = bound["tabby"][2], bound["hound"][2]
    assert np.array_equal(a.faces, b.faces)
    seqmorph.check_compatible(a, b, bound["tabby"][0].rig)
    changed = dataclasses.replace(b, faces=b.faces.copy(), branch_faces={
        j: f[:, ::-1] for j, f in b.branch_faces.items()})
    changed.faces[-1] = changed.faces[-1, ::-1]
    with pytest.raises(seqmorph.MeshError, match="pelvis|chest"):
        seqmorph.check_compatible(a, changed, bound["tabby"][0].rig)


def test_cage_follows_a_rigid_motion(bound):
    c, skeleton, cage = bound["hound"]
    rotation = minimal_rotation(np.array([0, 0, 1.0]), np.array([0.0, 0.6, 0.8]))
    moved = c.vertices @ rotation.T + [1.0, 2.0, 3.0]
    # the rig's up axis turns with the mesh
    rig = seqmorph.Rig(c.rig.names, c.rig.parents, c.rig.markers, c.rig.virtual,
                       c.rig.positions, rotation @ c.rig.up)
    turned = seqmorph.build_cage(seqmorph.locate_joints(moved, c.faces, rig), moved, c.faces)
    assert np.array_equal(turned.faces, cage.faces)
    assert np.allclose(turned.vertices, cage.vertices @ rotation.T + [1.0, 2.0, 3.0], atol=1e-9)


def test_hull_polygons_of_a_cube():
    cube = np.array(list(itertools.product([0, 1], repeat=3)), dtype=float)
    polygons = hull_polygons(cube)
    assert len(polygons) == 6 and all(len(p) == 4 for p in polygons)
    for polygon in polygons:
        p = cube[polygon]
        normal = np.cross(p[1] - p[0], p[2] - p[1])
        assert normal @ (p[0] - 0.5) > 0  # counter-clockwise seen from outside
    with pytest.raises(ValueError, match="flat"):
        hull_polygons(np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0.0]]))


def test_a_virtual_joint_gets_a_ring_that_encloses_the_mesh():
    c = synthetic.make_character("hound")
    data = c.rig.to_dict()
    # a virtual joint between the knee and the ankle of the left hind leg
    for joint in data["joints"]:
        if joint["name"] == "ankle_l":
            joint["parent"] = "shin_l"
    data["joints"].append({"name": "shin_l", "parent": "knee_l", "virtual": True})
    rig = seqmorph.skeleton.rig.rig_from_dict(data)
    binding = seqmorph.bind(c.vertices, c.faces, rig)
    shin = rig.index("shin_l")
    x = binding.skeleton.rest
    assert np.allclose(x[shin], 0.5 * (x[rig.index("knee_l")] + x[rig.index("ankle_l")]))
    assert len(binding.cage.rings[shin]) == RING_SIZE
    inside = seqmorph.winding_numbers(binding.cage.vertices, binding.cage.faces, c.vertices)
    assert (inside > 0.5).mean() >= 0.995


def test_a_cage_that_overlaps_itself_is_refused_naming_the_joints():
    # Two hind legs pressed into each other: their rings must overlap.
    c = synthetic.make_character("tabby")
    v = c.vertices.copy()
    names = c.rig.names
    nearest = np.argmin(np.linalg.norm(v[:, None] - c.joints[None], axis=2), axis=1)
    lateral = np.array([0.0, 0.0, 1.0])
    for side, sign in (("l", 1.0), ("r", -1.0)):
        chain = [names.index(f"{part}_{side}") for part in ("hip", "knee", "ankle", "hind_foot")]
        moved = np.isin(nearest, chain)
        gap = abs(c.joints[chain[0]] @ lateral)
        v[moved] += sign * 0.8 * gap * lateral  # the left leg lies at -z
    skeleton = seqmorph.locate_joints(v, c.faces, c.rig)
    with pytest.raises(seqmorph.MeshError, match=r"overlaps itself around .*(hip|knee|ankle|foot)"):
        seqmorph.build_cage(skeleton, v, c.faces)
