"""Binding whatever articulated mesh and rig a user brings: the stress
characters (legs as thick as the gaps between them, ear flaps and a trunk;
limbs and tail pressed against the body; chains), any joint as the rig's
root, meshes with every triangle corner its own vertex, every frame of a
sequence as the rest pose; weights stay bounded and transfers clean."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.geometry.triangles import edge_stretch
from seqmorph.skeleton.rig import rig_from_dict
from conftest import REPO, assert_regions_hold_the_mesh, shared_data

GAIT = {"quadruped": "walk", "biped": "stride", "chain": "slither"}


@pytest.fixture(scope="module")
def bound():
    """name -> (character, binding) for every synthetic character."""
    out = {}
    for name in synthetic.CHARACTERS:
        c = synthetic.make_character(name)
        out[name] = (c, seqmorph.bind(c.vertices, c.faces, c.rig))
    return out


@pytest.mark.parametrize("name", synthetic.STRESS_CHARACTERS)
def test_stress_characters_bind_with_bounded_weights(bound, name):
    c, binding = bound[name]
    assert_regions_hold_the_mesh(binding)
    frames, _ = synthetic.animate(c, GAIT[c.kind], 12)
    rebuilt = binding.reconstruct(seqmorph.extract_cages(binding, frames))
    error = np.linalg.norm(rebuilt - frames, axis=2) / np.linalg.norm(np.ptp(c.vertices, axis=0))
    assert error.mean() < 0.004 and error.max() < 0.03


def test_characters_with_one_tree_transfer_onto_each_other_cleanly(bound):
    for source, (cs, bs) in bound.items():
        frames, _ = synthetic.animate(cs, GAIT[cs.kind], 12)
        for target, (ct, bt) in bound.items():
            if source == target or cs.kind != ct.kind:
                continue
            share, worst = edge_stretch(ct.vertices, ct.faces, seqmorph.transfer(bs, bt, frames))
            assert share <= 0.001, (source, target, share)
            # Nothing explodes (it did 100x): under 2x everywhere since the stretch
            # guard (seqmorph.geometry.stretch_guard), where one edge bridging the
            # brawler's thighs at the crotch went to 13.5x as each thigh twisted as
            # the walker's does.
            assert worst < 2.5, (source, target, worst)


def _rerooted(rig, root):
    """The rig's file written with `root` as its root."""
    data = rig.to_dict()
    around = {j["name"]: set() for j in data["joints"]}
    for j in data["joints"]:
        if j["parent"] is not None:
            around[j["name"]].add(j["parent"])
            around[j["parent"]].add(j["name"])
    parent, frontier = {root: None}, [root]
    while frontier:
        frontier = [n for name in frontier for n in sorted(around[name] - set(parent))
                    if parent.setdefault(n, name) == name]
    for j in data["joints"]:
        j["parent"] = parent[j["name"]]
    return rig_from_dict(data)


@pytest.mark.parametrize("name, root", [("hound", "hind_foot_l"), ("hound", "knee_r"),
                                        ("snake", "tail_end"), ("worm", "body_2")])
def test_any_joint_may_be_the_root(bound, name, root):
    c, binding = bound[name]
    rerooted = seqmorph.bind(c.vertices, c.faces, _rerooted(c.rig, root))
    assert rerooted.rig.names == binding.rig.names      # seqmorph roots it where it likes
    assert np.array_equal(rerooted.rig.parents, binding.rig.parents)
    assert np.allclose(rerooted.weights, binding.weights)
    frames, _ = synthetic.animate(c, GAIT[c.kind], 6)
    assert np.allclose(seqmorph.transfer(rerooted, rerooted, frames),
                       seqmorph.transfer(binding, binding, frames))


def test_an_armature_style_root_bone_with_one_child_binds():
    # A virtual root joint at the ground below the pelvis, with one child,
    # as an armature's root bone gives it: it carries no part of the mesh.
    c = synthetic.make_character("hound")
    data = c.rig.to_dict()
    pelvis = next(j for j in data["joints"] if j["name"] == "pelvis")
    pelvis["parent"] = "root"
    data["joints"].insert(0, {"name": "root", "parent": None, "virtual": True,
                              "position": [float(c.joints[0][0]), 0.0, 0.0]})
    binding = seqmorph.bind(c.vertices, c.faces, rig_from_dict(data))
    assert binding.rig.names[0] == "pelvis" and "root" not in binding.rig.names
    assert_regions_hold_the_mesh(binding)
    plain = seqmorph.bind(c.vertices, c.faces, c.rig)
    frames, _ = synthetic.animate(c, "walk", 4)
    assert np.allclose(seqmorph.transfer(binding, binding, frames),
                       seqmorph.transfer(plain, plain, frames))


@pytest.mark.parametrize("name", ["tabby", "elephant", "snake"])
def test_a_mesh_with_every_corner_its_own_vertex_binds_whole(bound, name):
    c, welded = bound[name]
    split, split_faces, split_rig, source = synthetic.split_corners(c.vertices, c.faces, c.rig)
    binding = seqmorph.bind(split, split_faces, split_rig)
    assert binding.weld.count == len(c.vertices) and binding.input_count == len(split)
    # Results come back in the input's own order and count, and equal the welded mesh's
    # (but for a vertex or two on a cross-section's plane, which may fall to either side
    # when the vertices come in another order).
    frames, _ = synthetic.animate(c, GAIT[c.kind], 6)
    close = 1e-3 * np.linalg.norm(np.ptp(c.vertices, axis=0))
    # its own frames, split as it is, onto itself
    ours = seqmorph.transfer(binding, binding, frames[:, source])
    assert ours.shape == (6, len(split), 3)
    assert np.allclose(ours, seqmorph.transfer(welded, welded, frames)[:, source], atol=close)
    # and to and from another binding of the welded mesh
    other = seqmorph.bind(c.vertices, c.faces, c.rig)
    assert np.allclose(seqmorph.transfer(welded, binding, frames),
                       seqmorph.transfer(welded, other, frames)[:, source], atol=close)
    assert np.allclose(seqmorph.transfer(binding, welded, frames[:, source]),
                       seqmorph.transfer(other, welded, frames), atol=close)


@pytest.mark.parametrize("name, gait", [("tabby", "walk"), ("hound", "gallop"),
                                        ("snake", "slither")])
def test_every_frame_of_a_gait_binds_as_the_rest_pose(bound, name, gait):
    c, _ = bound[name]
    frames, _ = synthetic.animate(c, gait, 8)
    for frame in frames:
        binding = seqmorph.bind(frame, c.faces, c.rig)
        assert binding.quality.max_abs_sum <= 5.0
        assert np.abs(binding.reconstruct(binding.cage.vertices) - frame).max() < 1e-9


REAL = {"horse": ("horse-gallop", "horse-gallop-01"), "samba": ("samba", "samba-0000")}


@pytest.mark.parametrize("name", sorted(REAL))
def test_every_frame_of_the_real_sequences_binds_as_the_rest_pose(name):
    folder, rig_name = REAL[name]
    sequence = seqmorph.io.read_sequence(shared_data(folder))
    rig = seqmorph.load_rig(REPO / "examples" / "rigs" / f"{rig_name}.json",
                            vertex_count=sequence.frames.shape[1])
    for k, frame in enumerate(sequence.frames):
        binding = seqmorph.bind(frame, sequence.faces, rig)
        assert binding.quality.max_abs_sum <= 5.0, k


def test_the_real_meshes_split_at_every_corner_bind_and_transfer_as_welded():
    vertices, faces = seqmorph.io.read_obj(shared_data("lion-reference", "lion-reference.obj"))
    rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "lion-reference.json")
    welded = seqmorph.bind(vertices, faces, rig)
    split, split_faces, split_rig, source = synthetic.split_corners(vertices, faces, rig)
    binding = seqmorph.bind(split, split_faces, split_rig)
    assert binding.weld.count == len(vertices)
    # the welded lion's rest pose, performed by the split one, is the split mesh itself
    assert np.allclose(seqmorph.transfer(welded, binding, vertices[None]), split[None],
                       atol=1e-9)
