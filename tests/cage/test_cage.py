"""The skeleton-driven cage: closed, outward, enclosing, attached to joints,
and with the same faces for two characters with the same joint tree."""
import dataclasses
import itertools

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.build import RING_SIZE
from seqmorph.cage.weights import BLEND_BAND, BLEND_REACH
from seqmorph.skeleton.frames import minimal_rotation
from seqmorph.geometry.hull import hull_polygons
from seqmorph.skeleton.joints import BRANCH
from conftest import assert_regions_hold_the_mesh


@pytest.fixture(scope="module")
def bound():
    result = {}
    for name in synthetic.CHARACTERS:
        c = synthetic.make_character(name)
        binding = seqmorph.bind(c.vertices, c.faces, c.rig)
        result[name] = (c, binding.skeleton, binding.cage, binding)
    return result


def test_every_region_of_the_cage_is_closed_outward_and_holds_its_vertices(bound):
    for c, skeleton, cage, binding in bound.values():
        assert_regions_hold_the_mesh(binding)
        # a ring per joint that is no branch and per limb leaving a branch, an apex per tip
        assert len(cage.vertices) == (RING_SIZE * (len(cage.rings) + len(cage.roots)) +
                                      len(cage.apex) + sum(map(len, cage.bulges.values())))
        if c.kind == "quadruped":
            assert 200 <= len(cage.vertices) <= 300   # the paper's Table 1: 216
        assert sorted(np.unique(binding.labels)) == list(range(len(cage.regions)))


def test_a_belly_vertex_takes_no_weight_from_a_leg(bound):
    c, skeleton, cage, binding = bound["hound"]
    rig = binding.rig
    pelvis = rig.index("pelvis")
    region = binding.labels[np.argmin(np.linalg.norm(c.vertices - skeleton.rest[pelvis], axis=1))]
    here = np.flatnonzero(binding.labels == region)
    used = np.abs(binding.weights[here]) > 1e-12
    # Only vertices in the blend across a hip's cross-section (within
    # BLEND_BAND hip-ring radii of it) feel the thigh's cage, and nothing
    # feels what lies below the knees.
    for side in "lr":
        hip = cage.vertices[cage.rings[rig.index(f"hip_{side}")]]
        radius = np.linalg.norm(hip - hip.mean(0), axis=1).mean()
        near_hip = np.linalg.norm(c.vertices[here] - hip.mean(0), axis=1) < 2 * radius
        knee = cage.rings[rig.index(f"knee_{side}")]
        assert used[:, knee].any(axis=1)[~near_hip].sum() == 0
        for joint in ("ankle", "hind_foot"):
            assert not used[:, cage.rings[rig.index(f"{joint}_{side}")]].any()
    # and away from the blends across its cross-sections, nothing outside its own cage
    part = cage.regions[region]
    own = np.zeros(len(cage.vertices), dtype=bool)
    own[part.vertices] = True
    away = np.ones(len(here), dtype=bool)
    for ring in part.cap_rings:
        ring = cage.vertices[part.vertices[ring]]
        centre = ring.mean(0)
        radius = np.linalg.norm(ring - centre, axis=1).mean()
        normal = np.linalg.svd(ring - centre)[2][2]
        offset = c.vertices[here] - centre
        along = np.abs(offset @ normal)
        radial = np.linalg.norm(offset - np.outer(offset @ normal, normal), axis=1)
        away &= (along > BLEND_BAND * radius) | (radial > BLEND_REACH * radius)
    assert away.sum() > 0.2 * len(here) and not used[away][:, ~own].any()


def test_every_cage_vertex_is_a_ring_apex_root_or_bulge_vertex_of_its_joint(bound):
    c, skeleton, cage, _ = bound["tabby"]
    assert set(cage.rings) == {j for j, k in enumerate(skeleton.kinds) if k != BRANCH}
    assert set(cage.bulges) == {j for j, k in enumerate(skeleton.kinds) if k == BRANCH}
    assert set(cage.roots) == {(j, k) for j, kind in enumerate(skeleton.kinds) if kind == BRANCH
                               for k in seqmorph.skeleton.joints.neighbours(c.rig, j)}
    owned = np.concatenate([*cage.rings.values(), *cage.roots.values(), list(cage.apex.values()),
                            *cage.bulges.values()])
    assert np.array_equal(np.sort(owned), np.arange(len(cage.vertices)))
    for j, ids in [*cage.rings.items(), *cage.bulges.items()]:
        assert (cage.joint[ids] == j).all()
    for (j, _), ids in cage.roots.items():   # a root ring stays with the trunk as a limb folds
        assert (cage.joint[ids] == j).all()
    assert all(len(ring) == RING_SIZE for ring in cage.rings.values())
    assert all(1 <= len(ids) <= RING_SIZE for ids in cage.bulges.values())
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
    c, skeleton, cage, _ = bound["hound"]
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


def _outward_and_from_lowest(points, polygons):
    centre = points.mean(axis=0)
    for polygon in polygons:
        p = points[polygon]
        assert np.cross(p[1] - p[0], p[2] - p[1]) @ (p[0] - centre) > 0
        assert polygon[0] == min(polygon)


def test_hull_polygons_of_points_in_general_position_are_scipys_hull(rng):
    from scipy.spatial import ConvexHull
    for _ in range(20):
        points = rng.normal(size=(int(rng.integers(6, 30)), 3))
        polygons = hull_polygons(points, tolerance=1e-9)
        assert sorted(map(sorted, polygons)) == sorted(map(sorted,
                                                           ConvexHull(points).simplices.tolist()))
        _outward_and_from_lowest(points, polygons)


def test_hull_polygons_merge_a_rings_points_into_one_facet(rng):
    # two parallel rings of 8, turned anyhow: two octagons and 8 rectangles between
    angle = 2 * np.pi * np.arange(8) / 8
    ring = np.column_stack([np.cos(angle), np.sin(angle), np.zeros(8)])
    turn = minimal_rotation(np.array([0, 0, 1.0]), rng.normal(size=3))
    points = np.vstack([ring, ring + [0, 0, 1.5]]) @ turn.T + rng.normal(size=3)
    polygons = hull_polygons(points, required=[set(range(8)), set(range(8, 16))])
    assert sorted(len(p) for p in polygons) == [4] * 8 + [8, 8]
    _outward_and_from_lowest(points, polygons)
    octagons = [p for p in polygons if len(p) == 8]
    # round each ring in order, one way for the bottom and the other for the top
    assert sorted(octagons) == [[0, 7, 6, 5, 4, 3, 2, 1], [8, 9, 10, 11, 12, 13, 14, 15]]


def test_a_virtual_joint_gets_a_ring_that_encloses_the_mesh():
    c = synthetic.make_character("hound")
    data = c.rig.to_dict()
    # a virtual joint between the knee and the ankle of the left hind leg
    for joint in data["joints"]:
        if joint["name"] == "ankle_l":
            joint["parent"] = "shin_l"
    data["joints"].append({"name": "shin_l", "parent": "knee_l", "virtual": True})
    binding = seqmorph.bind(c.vertices, c.faces, seqmorph.skeleton.rig.rig_from_dict(data))
    rig = binding.rig
    shin = rig.index("shin_l")
    x = binding.skeleton.rest
    assert np.allclose(x[shin], 0.5 * (x[rig.index("knee_l")] + x[rig.index("ankle_l")]))
    assert len(binding.cage.rings[shin]) == RING_SIZE
    inside = seqmorph.winding_numbers(binding.cage.vertices, binding.cage.faces, c.vertices)
    assert (inside > 0.5).mean() >= 0.995


def test_legs_pressed_into_each_other_bind_each_in_its_own_cage():
    # Two hind legs pressed into each other: their rings overlap, which no
    # longer matters: each leg's vertices are bound in that leg's own cage.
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
    binding = seqmorph.bind(v, c.faces, c.rig)
    assert_regions_hold_the_mesh(binding)
    rings = [binding.cage.rings[binding.rig.index(f"knee_{s}")] for s in "lr"]
    spread = [binding.cage.vertices[r] for r in rings]
    centre_gap = np.linalg.norm(spread[0].mean(0) - spread[1].mean(0))
    radius = max(np.linalg.norm(s - s.mean(0), axis=1).max() for s in spread)
    assert centre_gap < 2 * radius   # the two knees' rings do overlap
