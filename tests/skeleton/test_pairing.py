"""Pairing two armatures' bones by structure: renamed (Mixamo, Rigify,
game styles), turned, rescaled, with chains of other lengths and extra
bones; the paired bones always form the same tree on both sides."""
import numpy as np
import pytest

from seqmorph import synthetic
from seqmorph.skeleton.pairing import pair_bones, plain_name, side_of

Z_UP = np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float)  # synthetic y up -> Blender z up

styled = synthetic.styled_bone_name


def bones_of(character, style="plain", degrees=0.0, scale=1.0, split=(), extra=False):
    """A character's armature as the add-on reads it (z up), renamed, turned
    about z, scaled; bones in `split` cut in two; with `extra`, three toes per
    foot and a jaw."""
    b = synthetic.character_bones(character)
    a = np.radians(degrees)
    turn = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    place = scale * turn @ Z_UP
    names, parents, heads, tails, renamed = [], [], [], [], {}
    for name, parent, head, tail in zip(b["names"], b["parents"], b["heads"], b["tails"]):
        head, tail = place @ head, place @ tail
        new = styled(name, style)
        names.append(new)
        parents.append(None if parent is None else renamed[parent])
        if name in split:
            mid = (head + tail) / 2
            heads.append(head), tails.append(mid)
            names.append(new + "_twin"), parents.append(new), heads.append(mid), tails.append(tail)
            renamed[name] = new + "_twin"
        else:
            heads.append(head), tails.append(tail)
            renamed[name] = new
    if extra:
        for name in [n for n in b["names"] if n.startswith("ankle")] + ["head"]:
            k = names.index(renamed[name])
            for toe in range(3 if name != "head" else 1):
                names.append(f"extra{toe}.{names[k]}"), parents.append(names[k])
                heads.append(tails[k]), tails.append(tails[k] + scale * 0.02 * np.array([1, toe - 1, 0]))
    return {"names": names, "parents": parents, "heads": np.array(heads), "tails": np.array(tails)}


def kept_tree(bones, keep):
    parent = dict(zip(bones["names"], bones["parents"]))

    def up(name):
        name = parent[name]
        while name is not None and name not in keep:
            name = parent[name]
        return name
    return {name: up(name) for name in keep}


def check_same_tree(source, target, mapping):
    back = {t: s for s, (t, _) in mapping.items()}
    s_tree, t_tree = kept_tree(source, set(mapping)), kept_tree(target, set(back))
    for s, (t, _) in mapping.items():
        assert s_tree[s] == (None if t_tree[t] is None else back[t_tree[t]])


@pytest.mark.parametrize("pair, style, degrees, scale", [
    (("tabby", "hound"), "game", 0, 1.0), (("tabby", "hound"), "mixamo", 90, 100.0),
    (("hound", "tabby"), "rigify", 180, 0.01), (("walker", "brawler"), "mixamo", -90, 100.0),
    (("brawler", "walker"), "rigify", 135, 0.01), (("walker", "brawler"), "game", 45, 1.0)])
def test_renamed_turned_rescaled_armatures_pair_every_bone(pair, style, degrees, scale):
    source, target = (synthetic.make_character(n) for n in pair)
    a, b = bones_of(source), bones_of(target, style, degrees, scale)
    mapping = pair_bones(a, b)
    assert {s: t for s, (t, _) in mapping.items()} == {n: styled(n, style) for n in a["names"]}
    check_same_tree(a, b, mapping)
    if style == "plain":
        assert all(how == "name" for _, how in mapping.values())


def test_chains_of_other_lengths_merge_and_extra_bones_are_left_out():
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    a = bones_of(tabby)
    b = bones_of(hound, "game", 200, 0.01, split=("knee_l", "knee_r", "spine"), extra=True)
    mapping = pair_bones(a, b)
    got = {s: t for s, (t, _) in mapping.items()}
    assert got == {n: styled(n, "game") for n in a["names"]}  # the first of each twin
    left_out = set(b["names"]) - set(got.values())
    assert {n for n in left_out if not n.endswith("_twin")} == {n for n in b["names"]
                                                                if n.startswith("extra")}
    check_same_tree(a, b, mapping)
    # and the other way round: the longer chains are the source's
    back = pair_bones(b, a)
    check_same_tree(b, a, back)
    assert len(back) == len(a["names"])


def test_a_quadruped_and_a_biped_pair_their_shared_parts():
    """Other bodies: the legs, spine and head still find each other; what
    one has and the other lacks (the tail) is left out."""
    tabby, walker = (synthetic.make_character(n) for n in ("tabby", "walker"))
    a, b = bones_of(tabby), bones_of(walker, "mixamo", 90, 100.0)
    mapping = pair_bones(a, b)
    check_same_tree(a, b, mapping)
    got = {s: t for s, (t, _) in mapping.items()}
    assert "tail_1" not in got and got["pelvis"] == "mixamorig:Hips"
    for side, word in (("l", "Left"), ("r", "Right")):
        assert got[f"hip_{side}"] == f"mixamorig:{word}UpLeg"


@pytest.mark.parametrize("name, side, plain", [
    ("mixamorig:LeftUpLeg", "l", "upleg"), ("mixamorig:Spine1", None, "spine"),
    ("DEF-thigh.L", "l", "thigh"), ("DEF-spine.001", None, "spine"),
    ("b_LeftLeg01_015", "l", "leg"), ("b_Hip_01", None, "hip"), ("Bip01 R Thigh", "r", "thigh"),
    ("ShoulderR", "r", "shoulder"), ("hand_r", "r", "hand"), ("Lower", None, "lower"),
    ("upper_arm.R", "r", "upperarm")])
def test_names_give_side_and_plain_name(name, side, plain):
    assert side_of(name) == side and plain_name(name) == plain


def with_clavicles_and_fingers(bones, scale=1.0):
    """A Mixamo-like arm: a clavicle between the chest and each shoulder,
    and five 3-bone fingers on each hand."""
    names, parents = list(bones["names"]), list(bones["parents"])
    heads, tails = [np.array(h) for h in bones["heads"]], [np.array(t) for t in bones["tails"]]
    for side in ("Left", "Right"):
        arm = names.index(f"mixamorig:{side}Arm")
        chest = parents[arm]
        start = heads[names.index(chest)] * 0.75 + heads[arm] * 0.25  # near the spine
        names.append(f"mixamorig:{side}Shoulder"), parents.append(chest)
        heads.append(start), tails.append(heads[arm].copy())
        parents[arm] = f"mixamorig:{side}Shoulder"
        hand = names.index(f"mixamorig:{side}Hand")
        length = np.linalg.norm(tails[hand] - heads[hand])
        for finger in range(5):
            parent, at = names[hand], tails[hand].copy()
            for joint in range(3):
                name = f"mixamorig:{side}Hand{'Thumb Index Middle Ring Pinky'.split()[finger]}{joint + 1}"
                step = 0.25 * length * np.array([0.0, 0.0, -1.0]) + \
                    0.05 * scale * (finger - 2) * np.array([1.0, 0.0, 0.0]) * (joint == 0)
                names.append(name), parents.append(parent), heads.append(at), tails.append(at + step)
                parent, at = name, at + step
    return {"names": names, "parents": parents, "heads": np.array(heads),
            "tails": np.array(tails)}


def test_a_clavicle_and_fingers_the_other_arm_lacks_are_left_out():
    walker, brawler = (synthetic.make_character(n) for n in ("walker", "brawler"))
    a = bones_of(walker)
    b = with_clavicles_and_fingers(bones_of(brawler, "mixamo", 90, 100.0), 100.0)
    mapping = pair_bones(a, b)
    check_same_tree(a, b, mapping)
    got = {s: t for s, (t, _) in mapping.items()}
    for side, word in (("l", "Left"), ("r", "Right")):
        assert got[f"shoulder_{side}"] == f"mixamorig:{word}Arm"      # not the clavicle
        assert got[f"wrist_{side}"] == f"mixamorig:{word}Hand"
    assert not any("Thumb" in t or t.endswith("Shoulder") for t in got.values())
