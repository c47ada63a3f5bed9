"""Rigs from armature bones (seqmorph.skeleton.armature): the synthetic characters'
bones give rigs whose joints are the true ones, whose cages correspond and
which transfer a gait as well as the hand-placed markers do; bone maps
rename and leave out bones; bad bones raise RigError naming the bone."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.skeleton.armature import rig_from_bones

# Where a bone rig's end joints sit on the synthetic characters' skeleton.
TIPS = {"tail_2_end": "tail_end", "wrist_l_end": "front_foot_l", "wrist_r_end": "front_foot_r",
        "ankle_l_end": "hind_foot_l", "ankle_r_end": "hind_foot_r"}


@pytest.fixture(scope="module")
def characters():
    return {n: synthetic.make_character(n) for n in ("tabby", "hound")}


def bone_rig(character, **options):
    bones = synthetic.character_bones(character)
    return rig_from_bones(bones["names"], bones["parents"], bones["heads"], bones["tails"],
                          bones["z_axes"], character.vertices, character.faces, up=(0, 1, 0),
                          **options)


def test_bones_give_the_joints_the_hand_placed_markers_give(characters):
    # Section joints are the true joints; branch and end joints are where seqmorph puts
    # them (the mean of the neighbours, the tip region's centroid), the same as the
    # characters' own rigs put them.
    for character in characters.values():
        rig = bone_rig(character)
        assert len(rig) == 25
        skeleton = seqmorph.locate_joints(character.vertices, character.faces, rig)
        order = [character.rig.index(TIPS.get(n, n)) for n in rig.names]
        by_hand = seqmorph.locate_joints(character.vertices, character.faces, character.rig)
        size = np.linalg.norm(np.ptp(character.vertices, axis=0))
        assert (np.linalg.norm(skeleton.rest - by_hand.rest[order], axis=1) / size).max() < 0.02
        section = [k == "section" for k in skeleton.kinds]
        error = np.linalg.norm(skeleton.rest - character.joints[order], axis=1)[section] / size
        assert error.max() < 0.02, error


def test_bone_rigs_get_corresponding_cages_and_transfer_a_gait(characters):
    tabby, hound = characters["tabby"], characters["hound"]
    source, target = seqmorph.bind_pair((tabby.vertices, tabby.faces, bone_rig(tabby)),
                                        (hound.vertices, hound.faces, bone_rig(hound)))
    assert np.array_equal(source.cage.faces, target.cage.faces)
    walk, _ = synthetic.animate(tabby, "walk", 12)
    truth, _ = synthetic.animate(hound, "walk", 12)
    error = (np.linalg.norm(seqmorph.transfer(source, target, walk) - truth, axis=2)
             / np.linalg.norm(np.ptp(hound.vertices, axis=0)))
    assert error.mean() < 0.012 and error.max() < 0.08


def test_each_binds_alone_with_a_layout_of_its_own_that_need_not_match(characters):
    # Outside the standard skeletons a cage is laid out from its own rest pose; only
    # bind_pair (or layout=) makes two of them correspond, and check_compatible says so.
    tabby, hound = characters["tabby"], characters["hound"]
    a = seqmorph.bind(tabby.vertices, tabby.faces, bone_rig(tabby))
    b = seqmorph.bind(hound.vertices, hound.faces, bone_rig(hound), layout=a.cage.layout)
    seqmorph.check_compatible(a.cage, b.cage, a.rig)
    with pytest.raises(seqmorph.RigError, match="layout"):
        seqmorph.bind(hound.vertices, hound.faces, bone_rig(hound),
                      layout=(a.cage.layout[0][:3], a.cage.layout[1]))


def test_a_bone_map_renames_and_leaves_bones_out(characters):
    hound = characters["hound"]
    bones = synthetic.character_bones(hound)
    renamed = [f"DEF-{n}" for n in bones["names"]]
    parents = [None if p is None else f"DEF-{p}" for p in bones["parents"]]
    keep = {f"DEF-{n}": n for n in bones["names"] if n not in ("tail_1", "tail_2", "spine")}
    rig = rig_from_bones(renamed, parents, bones["heads"], bones["tails"], bones["z_axes"],
                         hound.vertices, hound.faces, joint_names=keep)
    assert not {"tail_1", "tail_2", "tail_2_end", "spine"} & set(rig.names)
    assert rig.names[rig.parents[rig.index("chest")]] == "pelvis"  # hangs from the next kept
    assert len(rig) == 25 - 4
    full = bone_rig(hound)
    for name in ("pelvis", "knee_l", "head_end"):
        assert rig.markers[rig.index(name)] == full.markers[full.index(name)]


def test_bad_bones_raise_rig_errors_naming_the_bone(characters):
    hound = characters["hound"]
    bones = synthetic.character_bones(hound)

    def build(**changes):
        given = {**bones, **changes}
        options = {k: given.pop(k) for k in ("joint_names",) if k in given}
        return rig_from_bones(given["names"], given["parents"], given["heads"], given["tails"],
                              given["z_axes"], hound.vertices, hound.faces, **options)

    with pytest.raises(seqmorph.RigError, match="'spine': unknown parent 'nobody'"):
        build(parents=[p if n != "spine" else "nobody"
                       for n, p in zip(bones["names"], bones["parents"])])
    with pytest.raises(seqmorph.RigError, match="'finger', which is not a bone"):
        build(joint_names={"finger": "finger", "pelvis": "pelvis"})
    with pytest.raises(seqmorph.RigError, match="two bones one joint name"):
        build(joint_names={"pelvis": "pelvis", "spine": "pelvis"})
    with pytest.raises(seqmorph.RigError, match="both have no kept bone above them"):
        build(joint_names={n: n for n in bones["names"] if n != "pelvis"})
    with pytest.raises(seqmorph.RigError, match="no bone is mapped"):
        build(joint_names={})
    heads = bones["heads"].copy()
    heads[3, 1] = np.nan
    with pytest.raises(seqmorph.RigError, match="finite"):
        build(heads=heads)
    with pytest.raises(ValueError, match="tails"):
        build(tails=bones["tails"][:4])
    with pytest.raises(seqmorph.RigError, match="'head': its tip joint 'head_end'"):
        build(names=[n if n != "tail_1" else "head_end" for n in bones["names"]],
              parents=[p if p != "tail_1" else "head_end" for p in bones["parents"]])
