"""The committed rigs of the real meshes in ../shared/data: their cages and
how well cage sequences represent the real sequences (skipped without
../shared)."""

import json

import numpy as np
import pytest

import seqmorph
import seqmorph.cage.fitting as fitting
from seqmorph.skeleton.joints import neighbours
from conftest import REPO, assert_regions_hold_the_mesh, shared_data

RIGS = REPO / "examples" / "rigs"
# rig file -> the rest mesh under ../shared/data it belongs to
REST = {"cat-reference": ("cat-poses", "cat-reference.obj"),
        "lion-reference": ("lion-reference", "lion-reference.obj"),
        "horse-gallop-01": ("horse-gallop", "horse-gallop-01.obj"),
        "samba-0000": ("samba", "samba-0000.obj")}


@pytest.fixture(scope="module")
def bindings():
    cache = {}

    def get(name):
        if name not in cache:
            vertices, faces = seqmorph.io.read_obj(shared_data(*REST[name]))
            rig = seqmorph.load_rig(RIGS / f"{name}.json", vertex_count=len(vertices))
            cache[name] = seqmorph.bind(vertices, faces, rig)
        return cache[name]
    return get


@pytest.mark.parametrize("name", sorted(REST))
def test_each_region_of_the_cage_holds_its_part_of_the_mesh(bindings, name):
    assert_regions_hold_the_mesh(bindings(name))


def test_quadruped_cages_have_identical_faces(bindings):
    cat, lion, horse = (bindings(n) for n in ("cat-reference", "lion-reference", "horse-gallop-01"))
    assert np.array_equal(cat.cage.faces, lion.cage.faces)
    assert np.array_equal(cat.cage.faces, horse.cage.faces)
    seqmorph.check_compatible(cat.cage, lion.cage, cat.skeleton.rig)


# Measured with the rest weights: horse mean 0.20 %, max 4.05 % (5.7 % before its armpits'
# leg skin followed the legs: seqmorph.cage.limb_roots); samba mean 0.20 %, max 4.4 % (4.6 %
# with four bulges per branch and root rings let cross). What is left sits behind a horse's
# elbow and under a skirt, where the skin slides: with the weights fitted to the frames
# (seqmorph.cage.fitting), horse 0.049 / 0.84 %, samba 0.049 / 1.23 % (issue 16 asked for a
# mean of 0.3 % and a max of 3 % and 4 %).
@pytest.mark.parametrize("name, folder, mean_bound, max_bound",
                         [("horse-gallop-01", "horse-gallop", 0.0025, 0.045),
                          ("samba-0000", "samba", 0.0025, 0.045)])
def test_cage_sequence_represents_the_real_sequence(bindings, name, folder, mean_bound,
                                                    max_bound):
    binding = bindings(name)
    frames = seqmorph.io.read_sequence(shared_data(folder)).frames
    cages = seqmorph.extract_cages(binding, frames)
    diagonal = np.linalg.norm(np.ptp(frames[0], axis=0))
    error = np.linalg.norm(binding.reconstruct(cages) - frames, axis=2) / diagonal
    assert error[0].max() < 1e-3                   # the rest frame itself
    assert error.mean() < mean_bound
    assert error.max() < max_bound
    assert np.quantile(error.max(axis=0), 0.99) < 0.045
    fitted = seqmorph.fit_to_frames(binding, frames, cages=cages)
    error = np.linalg.norm(fitted.reconstruct(cages) - frames, axis=2) / diagonal
    assert error.mean() < 0.001 and error.max() < 0.02
    assert fitted.quality.max_abs_sum <= fitting.FIT_SUM_LIMIT


@pytest.mark.parametrize("rest", [0, 18, 45])
def test_root_rings_stay_apart_and_bulges_clear_of_bones_at_any_rest_frame(rest):
    """Bound at other frames of samba, whose skirt the enclosure pushes the
    hips' root rings out round: each root ring keeps to its side of the
    plane halfway between it and the other root rings of its branch (they
    crossed by 0.25-0.7 of the half gap before the enclosure kept them
    apart), and every bulge points away from the bones at its branch (at
    frame 45 one of the chest's sat on a raised shoulder, 1 degree off its
    bone)."""
    sequence = seqmorph.io.read_sequence(shared_data("samba"))
    rig = seqmorph.load_rig(RIGS / "samba-0000.json", vertex_count=sequence.frames.shape[1])
    binding = seqmorph.bind(sequence.frames[rest], sequence.faces, rig)
    cage, joints = binding.cage, binding.skeleton.rest
    centres = {key: cage.vertices[ids].mean(axis=0) for key, ids in cage.roots.items()}
    for (branch, a), ids in cage.roots.items():
        for other, b in cage.roots:
            if other == branch and b != a:
                gap = centres[branch, b] - centres[branch, a]
                half = 0.5 * np.linalg.norm(gap)
                reach = (cage.vertices[ids] - centres[branch, a]) @ gap / (2 * half)
                assert reach.max() < 1.15 * half
    for j, ids in cage.bulges.items():
        out = cage.vertices[ids] - joints[j]
        out /= np.linalg.norm(out, axis=1, keepdims=True)
        for k in neighbours(binding.rig, j):
            bone = (joints[k] - joints[j]) / np.linalg.norm(joints[k] - joints[j])
            assert np.degrees(np.arccos(np.clip(out @ bone, -1, 1))).min() > 30


@pytest.mark.parametrize("name, stretch", [("lion-reference", (1, 1.5, 1)),
                                           ("lion-reference", (1, 1, 0.7)),
                                           ("horse-gallop-01", (1, 2, 1))])
def test_taller_and_shorter_characters_bind_with_their_joints_stretched(bindings, name, stretch):
    """The committed rigs on their meshes stretched: taller (y x1.5, x2)
    and shorter along the body (z x0.7). The plane across the head, along
    neck -> nose, then slants down into the mane and chest, which put the
    neck's marker in the head's tip; the cross-sections are then searched
    for, and every joint lies where the stretch takes it on the mesh as
    committed, within 5 % of the diagonal."""
    base = bindings(name)
    vertices, faces = seqmorph.io.read_obj(shared_data(*REST[name]))
    scale = np.array(stretch, dtype=float)
    rig = seqmorph.load_rig(RIGS / f"{name}.json", vertex_count=len(vertices))
    stretched = seqmorph.bind(vertices * scale, faces, rig)
    moved = np.linalg.norm(stretched.skeleton.rest - base.skeleton.rest * scale, axis=1)
    assert moved.max() < 0.05 * np.linalg.norm(np.ptp(vertices * scale, axis=0))


@pytest.mark.parametrize("name", ["horse-gallop-01", "cat-reference", "lion-reference"])
def test_a_rig_without_a_neck_joint_binds_with_its_joints_where_they_were(bindings, name):
    """Many rigs have no neck bone: the head hangs from the chest. The
    horse, marked at the poll with its head hung low from a long neck, was
    refused: no plane near the chest -> nose direction through the poll
    parts the head from the body, and the segment chest -> nose runs
    outside the neck. The searched cross-section is now the shortest loop
    that parts the joints on either side; every joint lies within 5 % of
    the diagonal of where the full rig puts it (measured at most 4 %)."""
    base = bindings(name)
    vertices, faces = seqmorph.io.read_obj(shared_data(*REST[name]))
    data = json.loads((RIGS / f"{name}.json").read_text())
    data["joints"] = [dict(j, parent="chest" if j["parent"] == "neck" else j["parent"])
                      for j in data["joints"] if j["name"] != "neck"]
    rig = seqmorph.skeleton.rig.rig_from_dict(data, vertex_count=len(vertices))
    neckless = seqmorph.bind(vertices, faces, rig)
    diagonal = np.linalg.norm(np.ptp(vertices, axis=0))
    for name_ in neckless.rig.names:
        moved = (neckless.skeleton.rest[neckless.rig.index(name_)] -
                 base.skeleton.rest[base.rig.index(name_)])
        assert np.linalg.norm(moved) < 0.05 * diagonal, name_
