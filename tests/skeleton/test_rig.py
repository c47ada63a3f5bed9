"""Rig files: validation errors name the joint; order and round trips."""
import copy
import json

import numpy as np
import pytest

from seqmorph import RigError
from seqmorph.skeleton.rig import check_same_tree, load_rig, rig_from_dict, save_rig

RIG = {"format": "seqmorph-rig", "version": 1, "up": [0, 0, 2],
       "joints": [{"name": "hip_l", "parent": "pelvis", "marker": 10},
                  {"name": "spine", "parent": "pelvis", "marker": 5},
                  {"name": "pelvis", "parent": None, "marker": 1},
                  {"name": "knee_l", "parent": "hip_l", "marker": 11},
                  {"name": "chest", "parent": "spine", "virtual": True, "position": [0, 1, 2]},
                  {"name": "neck", "parent": "chest", "virtual": True}]}


def edited(change):
    data = copy.deepcopy(RIG)
    change(data)
    return data


def joint(data, name):
    return next(j for j in data["joints"] if j["name"] == name)


def test_joints_in_depth_first_order_with_parents_first():
    rig = rig_from_dict(RIG)
    assert rig.names == ["pelvis", "hip_l", "knee_l", "spine", "chest", "neck"]
    assert list(rig.parents) == [-1, 0, 1, 0, 3, 4]
    assert list(rig.markers) == [1, 10, 11, 5, -1, -1]
    assert list(rig.virtual) == [False, False, False, False, True, True]
    np.testing.assert_array_equal(rig.positions[4], [0, 1, 2])
    assert np.isnan(rig.positions[5]).all()
    np.testing.assert_array_equal(rig.up, [0, 0, 1])
    assert rig.children(0) == [1, 3]


def test_round_trip(tmp_path):
    rig = rig_from_dict(RIG)
    save_rig(tmp_path / "r.json", rig)
    again = load_rig(tmp_path / "r.json")
    assert again.names == rig.names
    np.testing.assert_array_equal(again.parents, rig.parents)
    np.testing.assert_array_equal(again.markers, rig.markers)
    np.testing.assert_array_equal(again.positions, rig.positions)


@pytest.mark.parametrize("change, message", [
    (lambda d: joint(d, "knee_l").update(parent="hipp_l"), "joint 'knee_l': unknown parent 'hipp_l'"),
    (lambda d: d["joints"].append({"name": "spine", "parent": "pelvis", "marker": 3}),
     "joint 'spine': duplicate name"),
    (lambda d: joint(d, "spine").update(parent=None), "joints 'spine' and 'pelvis' are both roots"),
    (lambda d: joint(d, "spine").update(parent="neck"), "parents form a cycle (spine -> neck -> chest -> spine)"),
    (lambda d: joint(d, "hip_l").update(marker=-3), "joint 'hip_l': marker must be a vertex index"),
    (lambda d: joint(d, "hip_l").update(marker=2.5), "joint 'hip_l': marker must be a vertex index"),
    # int32 indices: none may wrap (2**32 + 186 used to bind as vertex 186, 2**32 - 1 as none)
    (lambda d: joint(d, "hip_l").update(marker=2**31), "joint 'hip_l': marker must be a vertex index"),
    (lambda d: joint(d, "hip_l").update(marker=2**32 + 186), "from 0 to 2147483647, got 4294967482"),
    (lambda d: joint(d, "hip_l").update(marker=2**32 - 1), "joint 'hip_l': marker must be a vertex index"),
    (lambda d: joint(d, "hip_l").update(marker=2**63), "joint 'hip_l': marker must be a vertex index"),
    (lambda d: joint(d, "hip_l").pop("marker"), "joint 'hip_l': needs a marker"),
    (lambda d: joint(d, "hip_l").update(position=[0, 0, 0]), "joint 'hip_l': only virtual joints"),
    (lambda d: joint(d, "chest").update(position=[0, float("nan"), 0]), "joint 'chest': position"),
    (lambda d: d.update(format="other"), "not a seqmorph rig"),
    (lambda d: d.update(version=7), "unsupported rig version 7"),
    (lambda d: d.update(up=[0, 0, 0]), "\"up\" must be"),
    (lambda d: d.update(joints=[]), "\"joints\" must be a non-empty list"),
    (lambda d: d["joints"].append({"parent": "pelvis"}), "joint #6 has no name"),
])
def test_invalid_rigs_name_the_joint(change, message):
    with pytest.raises(RigError, match=message.replace("(", r"\(").replace(")", r"\)")):
        rig_from_dict(edited(change), source="test.json")


def test_cycle_without_root_is_reported():
    data = edited(lambda d: joint(d, "pelvis").update(parent="neck"))
    with pytest.raises(RigError, match="no root joint"):
        rig_from_dict(data)


def test_marker_out_of_range_names_joint_and_mesh_size(tmp_path):
    path = tmp_path / "r.json"
    path.write_text(json.dumps(RIG))
    load_rig(path, vertex_count=12)
    with pytest.raises(RigError, match=r"r.json: joint 'knee_l': marker 11 is out of range \(the mesh has 11 vertices\)"):
        load_rig(path, vertex_count=11)


def test_unreadable_files(tmp_path):
    with pytest.raises(RigError, match="No such file"):
        load_rig(tmp_path / "absent.json")
    (tmp_path / "bad.json").write_text('{"format": "seqmorph-rig",\n "version": }')
    with pytest.raises(RigError, match=r"bad.json:2: not valid JSON"):
        load_rig(tmp_path / "bad.json")


def test_hostile_rig_files_name_the_file(tmp_path):
    (tmp_path / "latin1.json").write_bytes(b'{"format": "seqmorph-rig", "name": "\xe9"}')
    with pytest.raises(RigError, match=r"latin1.json: byte \d+: not UTF-8"):
        load_rig(tmp_path / "latin1.json")
    (tmp_path / "digits.json").write_text(json.dumps(RIG).replace('"marker": 10', '"marker": ' +
                                                                  "9" * 5000))
    with pytest.raises(RigError, match="digits.json: not a rig"):
        load_rig(tmp_path / "digits.json")
    (tmp_path / "deep.json").write_text("[" * 100000 + "]" * 100000)
    with pytest.raises(RigError, match="deep.json: not a rig .its JSON is nested"):
        load_rig(tmp_path / "deep.json")


def test_an_up_too_long_to_measure_is_still_a_direction():
    rig = rig_from_dict(edited(lambda d: d.update(up=[1e308, 1e308, 0])))
    np.testing.assert_allclose(rig.up, [2 ** -0.5, 2 ** -0.5, 0])


def test_a_long_chain_loads_in_linear_time():
    """4,000 joints in a chain (the cycle check used to be cubic: 66 s)."""
    import time
    joints = [{"name": "j0", "parent": None, "marker": 0}] + [
        {"name": f"j{k}", "parent": f"j{k - 1}", "marker": k} for k in range(1, 4000)]
    start = time.perf_counter()
    rig = rig_from_dict({"format": "seqmorph-rig", "version": 1, "joints": joints})
    assert len(rig) == 4000 and time.perf_counter() - start < 5.0


def test_tree_comparison_names_first_difference():
    a = rig_from_dict(RIG)
    check_same_tree(a, rig_from_dict(edited(lambda d: joint(d, "hip_l").update(marker=99))))
    moved = edited(lambda d: joint(d, "knee_l").update(parent="pelvis"))
    with pytest.raises(RigError, match="joint 'knee_l': joined to 'hip_l' in one rig and to "
                                       "'pelvis' in the other"):
        check_same_tree(a, rig_from_dict(moved))
    fewer = edited(lambda d: d["joints"].remove(joint(d, "neck")))
    with pytest.raises(RigError, match="joint 'neck': missing from the other rig"):
        check_same_tree(a, rig_from_dict(fewer))
    with pytest.raises(RigError, match="joint 'neck': missing from the first rig"):
        check_same_tree(rig_from_dict(fewer), a)
