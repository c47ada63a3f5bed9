"""Binding whatever articulated mesh and rig a user brings: the stress
characters (legs as thick as the gaps between them, ear flaps and a trunk;
limbs and tail pressed against the body; chains), any joint as the rig's
root, meshes with every triangle corner its own vertex, every frame of a
sequence as the rest pose; weights stay bounded and transfers clean."""
import dataclasses

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.binding import cage_mesh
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


REAL = {"horse": ("horse-gallop", "horse-gallop-01"), "samba": ("samba", "samba-0000"),
        "cat": ("cat-poses", "cat-reference")}  # cat-01, 04, 07: a plane only touched a limb


@pytest.mark.filterwarnings("ignore::seqmorph.RigWarning")  # cat-07 lies down: it is right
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


def test_stray_vertices_in_no_face_change_neither_cage_nor_transfer_nor_compatible_mesh(bound):
    """Helper points far off (in no face) are carried along, and the cage,
    the transfer onto the surface and the compatible mesh's figures stay
    as without them (the cage was blown up to hold them, and they widened
    the diagonal xparam's distances are measured in)."""
    from seqmorph.correspondence.xparam import cross_parameterize, surface_quality
    tabby, tabby_binding = bound["tabby"]
    hound, hound_binding = bound["hound"]
    span = np.linalg.norm(np.ptp(hound.vertices, axis=0))
    stray = hound.vertices.mean(axis=0) + span * np.array([[10.0, 3.0, 2.0], [-4.0, 0.0, 3.0]])
    with_stray = seqmorph.bind(np.vstack([hound.vertices, stray]), hound.faces, hound.rig)
    np.testing.assert_allclose(with_stray.cage.vertices, hound_binding.cage.vertices,
                               atol=1e-6 * span)
    frames, _ = synthetic.animate(tabby, "walk", 6)
    alone = seqmorph.transfer(tabby_binding, hound_binding, frames)
    carried = seqmorph.transfer(tabby_binding, with_stray, frames)
    np.testing.assert_allclose(carried[:, :len(hound.vertices)], alone, atol=1e-6 * span)
    assert np.isfinite(carried).all()
    quality = {name: surface_quality(cross_parameterize(tabby_binding, target), tabby_binding,
                                     target)
               for name, target in (("alone", hound_binding), ("stray", with_stray))}
    assert quality["stray"]["target vertices beyond 1 %"] == 0.0
    assert quality["stray"]["flipped triangles"] <= quality["alone"]["flipped triangles"] + 1e-3


def test_a_mesh_in_separate_pieces_is_named_as_such(bound):
    """The tabby cut across its legs, the part above the cut copied a
    little apart (further than the weld reaches): the joints that lie on
    either side of the cut are named, and the pieces blamed rather than a
    marker."""
    tabby, _ = bound["tabby"]
    v, f = tabby.vertices, tabby.faces
    span = np.linalg.norm(np.ptp(v, axis=0))
    height = v @ tabby.rig.up
    upper = v[f].mean(axis=1) @ tabby.rig.up > height.min() + 0.25 * np.ptp(height)
    moved = np.unique(f[upper])
    copy_of = np.arange(len(v))
    copy_of[moved] = len(v) + np.arange(len(moved))
    faces = np.where(upper[:, None], copy_of[f], f)
    vertices = np.vstack([v, v[moved] + 1e-4 * span])
    only_upper = np.setdiff1d(moved, np.unique(f[~upper]))
    markers = tabby.rig.markers.copy()
    at = np.isin(markers, only_upper)
    markers[at] = copy_of[markers[at]]
    rig = dataclasses.replace(tabby.rig, markers=markers)
    with pytest.raises(seqmorph.RigError, match="lie on separate pieces of the mesh"):
        seqmorph.bind(vertices, faces, rig)


def test_a_rig_whose_up_is_not_the_meshs_is_warned_of(bound):
    """The tabby turned Z-up, bound with its Y-up rig, and its rig given
    up = -y: a RigWarning naming the axis it stands along. Standing as
    rigged, the quadrupeds and bipeds, and the snake (nothing stands), are
    bound without one."""
    import warnings
    tabby, _ = bound["tabby"]
    z_up = tabby.vertices @ np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]])  # y -> z
    with pytest.warns(seqmorph.RigWarning, match=r"along \+z"):
        seqmorph.bind(z_up, tabby.faces, tabby.rig)
    upside_down = dataclasses.replace(tabby.rig, up=np.array([0.0, -1.0, 0.0]))
    # bind and cage_mesh alike name the caller's line, not their own
    for locate in (seqmorph.bind, cage_mesh):
        with pytest.warns(seqmorph.RigWarning, match=r"4 along \+y") as caught:
            locate(tabby.vertices, tabby.faces, upside_down)
        assert {w.filename for w in caught} == {__file__}
    with warnings.catch_warnings():
        warnings.simplefilter("error", seqmorph.RigWarning)
        for name in ("tabby", "hound", "walker", "snake"):
            c, _ = bound[name]
            seqmorph.bind(c.vertices, c.faces, c.rig)
