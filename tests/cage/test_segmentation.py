"""The rest mesh cut by its cross-sections into tubes, tips and branch
regions, each with the bones running through it."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.segmentation import segment
from seqmorph.skeleton.joints import BRANCH, END, SECTION


@pytest.fixture(scope="module")
def tabby():
    c = synthetic.make_character("tabby")
    skeleton = seqmorph.locate_joints(c.vertices, c.faces, c.rig)
    return c, skeleton, segment(skeleton, c.vertices, c.faces)


def test_regions_are_the_tubes_tips_and_branches_of_the_tree(tabby):
    c, skeleton, regions = tabby
    rig = c.rig
    kinds = skeleton.kinds
    # One region per bone between two section joints, one per tip, one per branch.
    tubes = sum(1 for j, p in enumerate(rig.parents)
                if p >= 0 and kinds[j] == SECTION and kinds[p] == SECTION)
    expected = tubes + kinds.count(END) + kinds.count(BRANCH)
    assert len(regions.bounds) == expected
    for r, bones in enumerate(regions.bones):
        bounded = set(regions.bounds[r])
        assert {a for a, _ in bones} == bounded
        if len(bounded) == 2:       # a tube: the bone between its two sections, both ways
            a, b = sorted(bounded)
            assert set(bones) == {(a, b), (b, a)}
        else:                       # a tip or a branch: every bone leads to one joint
            assert len({b for _, b in bones}) == 1
            assert kinds[bones[0][1]] in (END, BRANCH)


def test_each_tip_region_holds_its_end_joint_marker(tabby):
    c, skeleton, regions = tabby
    for j, kind in enumerate(skeleton.kinds):
        if kind == END:
            r = regions.labels[c.rig.markers[j]]
            assert regions.bones[r] == [(int(c.rig.parents[j]), j)]


def test_nearest_bone_points_lie_on_the_region_bones(tabby):
    c, skeleton, regions = tabby
    x = skeleton.rest
    ids = np.arange(0, len(c.vertices), 7)
    near = regions.nearest_bone_points(x, c.vertices[ids], ids)
    for i, p in zip(ids, near):
        bones = regions.bones[regions.labels[i]]
        gaps = [np.linalg.norm(np.cross(p - x[a], x[b] - x[a])) / np.linalg.norm(x[b] - x[a])
                for a, b in bones]
        assert min(gaps) < 1e-9
    # and nearer than any other point of those bones (checked by sampling)
    i = ids[len(ids) // 2]
    bones = regions.bones[regions.labels[i]]
    t = np.linspace(0, 1, 201)[:, None]
    samples = np.concatenate([x[a] + t * (x[b] - x[a]) for a, b in bones])
    best = np.linalg.norm(samples - c.vertices[i], axis=1).min()
    got = np.linalg.norm(regions.nearest_bone_points(x, c.vertices[[i]], np.array([i]))[0]
                         - c.vertices[i])
    assert got <= best + 1e-12


def test_a_piece_no_cross_section_touches_falls_back_to_the_nearest_joint(tabby):
    c, skeleton, _ = tabby
    # A loose triangle floating beside the head (an eye, say).
    head = skeleton.rest[c.rig.index("head")]
    extra = head + np.array([[0.0, 0.05, 0.0], [0.01, 0.05, 0.0], [0.0, 0.05, 0.01]])
    v = np.vstack([c.vertices, extra])
    f = np.vstack([c.faces, len(c.vertices) + np.array([[0, 1, 2]])])
    regions = segment(skeleton, v, f)
    loose = regions.labels[len(c.vertices)]
    assert regions.bones[loose] == [] and regions.bounds[loose] == []
    assert (regions.labels[len(c.vertices):] == loose).all()
    ids = np.arange(len(c.vertices), len(v))
    near = regions.nearest_bone_points(skeleton.rest, v[ids], ids)
    joints = np.argmin(np.linalg.norm(v[ids, None] - skeleton.rest[None], axis=2), axis=1)
    assert np.allclose(near, skeleton.rest[joints])
