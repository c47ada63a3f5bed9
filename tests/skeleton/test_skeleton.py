"""Joints from markers, frames, on synthetic characters whose true joints are
known."""
import dataclasses

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.skeleton.frames import minimal_rotation, partition_frames
from seqmorph.skeleton.rig import rig_from_dict
from seqmorph.skeleton.joints import SECTION


@pytest.fixture(scope="module")
def tabby():
    c = synthetic.make_character("tabby")
    return c, seqmorph.locate_joints(c.vertices, c.faces, c.rig)


def diagonal(v):
    return np.linalg.norm(np.ptp(v, axis=0))


def test_section_joints_recovered_and_tracked(tabby):
    c, skeleton = tabby
    d = diagonal(c.vertices)
    sections = [j for j, kind in enumerate(skeleton.kinds) if kind == SECTION]
    assert len(sections) == 17
    rest_error = np.linalg.norm(skeleton.rest - c.joints, axis=1) / d
    assert rest_error[sections].mean() < 0.015 and rest_error[sections].max() < 0.03
    frames, truth = synthetic.animate(c, "gallop", 16)
    error = np.linalg.norm(skeleton.positions(frames) - truth, axis=2) / d
    # skinning bulges at bent elbows move the sections a little
    assert (error[:, sections] <= rest_error[sections] + 0.02).all()
    # every joint follows its limb: no joint drifts by more than its rest offset + 6 %
    assert (error <= rest_error + 0.06).all()
    assert np.allclose(skeleton.positions(c.vertices), skeleton.rest)


@pytest.mark.parametrize("name", ["walker", "brawler"])
def test_hips_inside_the_pelvis_are_raised_from_below_the_crotch(name):
    """A biped's hip markers sit on the pelvis, where a plane across the leg
    cuts the whole pelvis (round the other leg too): the cross-section
    slides down the leg and the joint goes back up the leg's axis, to its
    true place, not the pelvis's middle."""
    c = synthetic.make_character(name)
    skeleton = seqmorph.locate_joints(c.vertices, c.faces, c.rig)
    names = c.rig.names
    hips = [names.index("hip_l"), names.index("hip_r")]
    assert set(hips) <= set(skeleton.raised)
    d = diagonal(c.vertices)
    assert (np.linalg.norm(skeleton.rest[hips] - c.joints[hips], axis=1) / d < 0.015).all()
    for hip in hips:
        # the slid cross-section is round one leg: on that leg's side
        centre = skeleton.centres[hip]
        assert np.sign(centre[2]) == np.sign(c.joints[hip][2])
        assert abs(centre[2]) > 0.5 * abs(c.joints[hip][2])
        assert centre[1] < skeleton.rest[hip][1]
    frames, truth = synthetic.animate(c, "stride", 8)
    error = np.linalg.norm(skeleton.positions(frames) - truth, axis=2) / d
    assert error[:, hips].max() < 0.03
    assert np.allclose(skeleton.positions(c.vertices), skeleton.rest)


@pytest.mark.parametrize("name", ["tabby", "walker"])
def test_joints_read_as_a_linear_map_and_where_a_raised_joints_centroid_must_be(name):
    """reading_rows is the reading at rest as a linear map (the sections'
    rest length weights held); read_centres and wanted_centres agree with
    positions, raised joints included (the walker's hips)."""
    c = synthetic.make_character(name)
    skeleton = seqmorph.locate_joints(c.vertices, c.faces, c.rig)
    (rows, cols, values, shape), joints = skeleton.reading_rows(c.vertices)
    assert shape == (len(skeleton.sections) + len(skeleton.regions), len(c.vertices))
    linear = np.zeros(shape)
    np.add.at(linear, (rows, cols), values)
    np.testing.assert_allclose(linear @ c.vertices, skeleton.read_centres(c.vertices, joints),
                               atol=1e-12)
    frames, _ = synthetic.animate(c, "walk" if name == "tabby" else "stride", 4)
    read = skeleton.read_centres(frames, joints)
    wanted = skeleton.wanted_centres(skeleton.positions(frames), joints)
    np.testing.assert_allclose(read, wanted, atol=1e-9 * diagonal(c.vertices))
    # with the lengths held the map is close to, not the same as, the reading of a pose
    assert 0 < np.abs(np.einsum("kn,fnd->fkd", linear, frames) - read).max() < 0.01


def test_joints_move_with_a_rigid_motion(tabby):
    c, skeleton = tabby
    rotation = minimal_rotation(np.array([0, 1.0, 0]), np.array([0.6, 0.0, 0.8]))
    moved = c.vertices @ rotation.T + [3.0, -1.0, 2.0]
    assert np.allclose(skeleton.positions(moved), skeleton.rest @ rotation.T + [3.0, -1.0, 2.0])


def test_minimal_rotation():
    rng = np.random.default_rng(5)
    a = rng.normal(size=(50, 3))
    b = rng.normal(size=(50, 3))
    a /= np.linalg.norm(a, axis=1, keepdims=True)
    b /= np.linalg.norm(b, axis=1, keepdims=True)
    b[0] = -a[0]
    b[1] = a[1]
    r = minimal_rotation(a, b)
    assert np.allclose(np.einsum("nij,nj->ni", r, a), b)
    assert np.allclose(r @ r.transpose(0, 2, 1), np.eye(3))
    assert np.allclose(np.linalg.det(r), 1)
    # the axis a x b is left alone: the rotation is the smallest one
    axis = np.cross(a[2:], b[2:])
    assert np.allclose(np.einsum("nij,nj->ni", r[2:], axis), axis)


def test_frames_are_right_handed_and_follow_the_pose(tabby):
    c, _ = tabby
    binding = seqmorph.bind(c.vertices, c.faces, c.rig)
    frames, _ = synthetic.animate(c, "walk", 6)
    _, f = binding.pose(frames)
    assert np.allclose(f @ f.transpose(0, 1, 3, 2), np.eye(3), atol=1e-12)
    assert np.allclose(np.linalg.det(f), 1)
    # turned about the up axis, the frames turn with it
    rotation = minimal_rotation(np.array([1.0, 0, 0]), np.array([0, 0, 1.0]))
    _, turned = binding.pose(frames @ rotation.T)
    assert np.allclose(turned, f @ rotation.T, atol=1e-9)


def test_a_bone_in_its_parents_region_turns_as_its_parent_then_swings(tabby):
    """The tabby's shoulders and hips lie in the chest's and pelvis's
    regions: each turns as its parent's frame turns, then by the least
    rotation onto its bone, with no twist of its own about the bone."""
    c, _ = tabby
    binding = seqmorph.bind(c.vertices, c.faces, c.rig)
    frames, _ = synthetic.animate(c, "gallop", 6)
    rig = binding.rig
    rest_points, _ = binding._bone_pieces(frames)
    shared = [j for j, p in enumerate(rig.parents) if p >= 0 and rest_points[j] is None]
    assert {"shoulder_l", "shoulder_r", "hip_l", "hip_r"} <= {rig.names[j] for j in shared}
    _, f = binding.pose(frames)
    rest = binding.rest_pose[1]
    swing = 0.0
    for j in shared:
        p = int(rig.parents[j])
        parent_turn = np.swapaxes(f[:, p], -1, -2) @ rest[p]
        relative = np.swapaxes(parent_turn, -1, -2) @ np.swapaxes(f[:, j], -1, -2) @ rest[j]
        axis = np.stack([relative[:, 2, 1] - relative[:, 1, 2], relative[:, 0, 2] -
                         relative[:, 2, 0], relative[:, 1, 0] - relative[:, 0, 1]], axis=-1)
        assert np.abs(axis @ rest[j, 0]).max() < 1e-9
        swing = max(swing, float(np.linalg.norm(axis, axis=-1).max()))
    assert swing > 1e-3  # the limbs do swing off their parents


def test_rest_frames_do_not_depend_on_where_markers_sit(tabby):
    """Two rigs of one mesh, a limb's markers on its front in one and on its
    outside in the other, give frames that agree: v is carried from the
    root, not taken from the marker (a raised arm stays a raised arm
    between rigs made by different people)."""
    c, skeleton = tabby
    names = c.rig.names
    moved = c.rig.markers.copy()
    for name in ("shoulder_l", "elbow_l", "wrist_l", "hip_r", "knee_r"):
        j = names.index(name)
        ends = np.unique(skeleton.sections[j].edges)
        side = np.array([0.0, 0.0, -1.0 if name.endswith("_l") else 1.0])
        moved[j] = ends[np.argmax(c.vertices[ends] @ side)]
    other = dataclasses.replace(c.rig, markers=moved)
    a = seqmorph.bind(c.vertices, c.faces, c.rig).rest_pose[1]
    b = seqmorph.bind(c.vertices, c.faces, other).rest_pose[1]
    cosines = np.einsum("ji,ji->j", a[:, 1], b[:, 1])
    assert cosines.min() > np.cos(np.radians(5))


def test_partition_frames_transport_without_twist(tabby):
    c, skeleton = tabby
    axes = np.tile([1.0, 0, 0], (len(c.rig), 1))
    frames = partition_frames(axes, skeleton.rest, c.rig)
    # a straight chain keeps its frame; v is the up axis orthogonal to u
    assert np.allclose(frames, frames[0])
    assert np.allclose(frames[0][1], [0, 1, 0])


def test_marker_plane_that_misses_names_the_joint(tabby):
    c, _ = tabby
    data = c.rig.to_dict()
    # the tip of the nose: a plane across the neck through it touches only that vertex
    nose = c.rig.markers[c.rig.index("head_end")]
    for joint in data["joints"]:
        if joint["name"] == "head":
            joint["marker"] = int(nose)
    rig = rig_from_dict(data)
    with pytest.raises(seqmorph.RigError, match="'head_end'|'head'"):
        seqmorph.locate_joints(c.vertices, c.faces, rig)


def test_bad_mesh_input(tabby):
    c, _ = tabby
    v = c.vertices.copy()
    v[3, 1] = np.nan
    with pytest.raises(ValueError, match="vertices"):
        seqmorph.locate_joints(v, c.faces, c.rig)
    with pytest.raises(seqmorph.RigError, match="out of range"):
        seqmorph.locate_joints(c.vertices[:100], c.faces[:10], c.rig)
