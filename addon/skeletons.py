# SPDX-License-Identifier: GPL-3.0-or-later
"""The two objects' seqmorph rigs, from what the panel names for each:

- ARMATURE: the armature that deforms the object; its deform bones that
  hold vertices become joints (seqmorph.skeleton.armature.rig_from_bones
  places the markers, among each bone's own vertices). The target's bones
  are paired with the source's through the bone map (filled by
  seqmorph.skeleton.pairing: structure first, names as a hint); bones left
  unmapped are left out of both skeletons.
- VERTEX_GROUPS: a vertex group per joint, named after it, marks the joint's
  marker (its highest-weighted vertex). The joint tree (and up axis) is the
  other object's skeleton's, or a standard seqmorph skeleton's (quadruped,
  biped) whose joints all have groups when both objects use vertex groups.
- FILE: a seqmorph rig file (JSON).

Everything is read in world space, so a rig's up axis is Blender's Z unless a
rig file says otherwise (turned as its object is).
"""
import dataclasses

import bpy
import numpy as np

from . import helpers

SOURCES = [("ARMATURE", "Armature", "The armature deforming the object: its bones become joints"),
           ("VERTEX_GROUPS", "Vertex groups", "A vertex group named after each joint marks it"),
           ("FILE", "Rig file", "A seqmorph rig file (JSON)")]
WORLD_UP = (0.0, 0.0, 1.0)


def deforming_armature(obj):
    """The armature object deforming `obj` (Armature modifier or parent)."""
    armature = obj.find_armature()
    if armature is None:
        raise ValueError(f"{obj.name}: no armature deforms it (add an Armature modifier, or "
                         "choose vertex groups or a rig file for its skeleton)")
    return armature


def _owners(obj, bone_names: list[str]) -> np.ndarray:
    """(n,) the bone (index into `bone_names`) whose vertex group holds each
    vertex of `obj` with the largest weight, -1 where none does."""
    column = {group.index: bone_names.index(group.name) for group in obj.vertex_groups
              if group.name in bone_names}
    owners = np.full(len(obj.data.vertices), -1, dtype=np.int64)
    for vertex in obj.data.vertices:
        best = 0.0
        for element in vertex.groups:
            if element.group in column and element.weight > best:
                best, owners[vertex.index] = element.weight, column[element.group]
    return owners


def armature_bones(obj) -> dict:
    """The bones of the armature deforming `obj` that move its vertices, at
    rest in world space: names, parents (the nearest such bone above, or
    None), heads, tails, z_axes, and owners (n,): the bone each vertex
    belongs to most (vertex-group weights), or None when `obj` has no
    groups of its bones. Non-deforming bones, bones of zero length and, with
    skinning, bones that hold no vertex (a glTF `_rootJoint`, IK targets)
    are left out."""
    armature = deforming_armature(obj)
    deform = [b for b in armature.data.bones if b.use_deform and b.length > 0]
    if not deform:
        raise ValueError(f"{armature.name}: the armature has no deform bones")
    owners = _owners(obj, [b.name for b in deform])
    if (owners >= 0).any():
        holding = sorted(set(np.unique(owners[owners >= 0]).tolist()))
        bones = [deform[k] for k in holding]
        remap = np.full(len(deform) + 1, -1)
        remap[holding] = np.arange(len(holding))
        owners = remap[owners]
    else:
        bones, owners = deform, None
    matrix = np.array(armature.matrix_world)
    names = [b.name for b in bones]
    kept = set(names)

    def kept_parent(bone):
        parent = bone.parent
        while parent is not None and parent.name not in kept:
            parent = parent.parent
        return None if parent is None else parent.name

    def world(points):
        return np.array(points, dtype=np.float64) @ matrix[:3, :3].T + matrix[:3, 3]

    z_local = np.array([np.array(b.matrix_local)[:3, 2] for b in bones])
    return {"names": names, "parents": [kept_parent(b) for b in bones],
            "heads": world([b.head_local for b in bones]),
            "tails": world([b.tail_local for b in bones]),
            "z_axes": z_local @ matrix[:3, :3].T, "owners": owners}


def default_bone_map(source: dict, target: dict) -> dict[str, tuple[str, str]]:
    """Source bone -> (target bone, how it was found: "name" or
    "structure"), by seqmorph.skeleton.pairing (tree structure, chain
    lengths, sides and positions, names as a hint); bones without a
    counterpart are left out."""
    from seqmorph.skeleton.pairing import pair_bones

    return pair_bones(source, target, up=WORLD_UP)


def marker_groups(obj) -> dict[str, int]:
    """Vertex group name -> the group's highest-weighted vertex (the lowest
    index among equals)."""
    best = {}
    for vertex in obj.data.vertices:
        for element in vertex.groups:
            held = best.get(element.group)
            if held is None or element.weight > held[0]:
                best[element.group] = (element.weight, vertex.index)
    return {obj.vertex_groups[g].name: v for g, (_, v) in best.items()}


def _tree_rig(seqmorph, tree: dict, markers: dict[str, int], obj, up):
    """A rig of `tree` (joint -> parent) with markers from vertex groups."""
    missing = [name for name in tree if name not in markers]
    if missing:
        raise ValueError(f"{obj.name}: no vertex group (with a vertex in it) for the joints "
                         f"{', '.join(missing[:6])}{' ...' if len(missing) > 6 else ''}")
    joints = [{"name": n, "parent": p, "marker": markers[n]} for n, p in tree.items()]
    return seqmorph.skeleton.rig.rig_from_dict(
        {"format": "seqmorph-rig", "version": 1, "up": list(up), "joints": joints},
        source=obj.name, vertex_count=len(obj.data.vertices))


def _standard_tree(seqmorph, markers: dict[str, int], obj) -> dict:
    """The standard skeleton whose joints all have vertex groups on `obj`."""
    from seqmorph.skeleton.standard import STANDARD_SKELETONS

    for joints in STANDARD_SKELETONS.values():
        if all(name in markers for name in joints):
            return {name: parent for name, (parent, _) in joints.items()}
    closest = max(STANDARD_SKELETONS.values(), key=lambda j: len(set(j) & set(markers)))
    return {name: parent for name, (parent, _) in closest.items()}


def _tree_of(rig) -> dict:
    return {n: (None if p < 0 else rig.names[p]) for n, p in zip(rig.names, rig.parents)}


def _file_rig(seqmorph, path: str, obj, label: str, turn: np.ndarray):
    """The rig file's rig, its up turned by the object's world rotation `turn`."""
    if not path:
        raise ValueError(f"choose the {label} rig file (JSON)")
    rig = seqmorph.load_rig(bpy.path.abspath(path), vertex_count=len(obj.data.vertices))
    up = turn @ np.asarray(rig.up, dtype=np.float64)
    return dataclasses.replace(rig, up=up / np.linalg.norm(up))


def bone_map(settings, source_bones: dict, target_bones: dict) -> dict[str, str]:
    """The panel's bone map (source bone -> target bone; entries without a
    target left out) between two armatures' bones (armature_bones), or,
    while it is empty, the default map."""
    if not len(settings.bone_map):
        return {s: t for s, (t, _) in default_bone_map(source_bones, target_bones).items()}
    source, target = source_bones["names"], target_bones["names"]
    mapping = {}
    for item in settings.bone_map:
        if not item.target_bone:
            continue
        for bone, names, side in ((item.source_bone, source, "source"),
                                  (item.target_bone, target, "target")):
            if bone not in names:
                raise ValueError(f"bone map: the {side} armature has no deform bone {bone!r} "
                                 "holding vertices (fill the map again)")
        mapping[item.source_bone] = item.target_bone
    return mapping


def rest_pair(seqmorph, settings):
    """(meshes, (source rig, target rig)) for the scene's settings: meshes,
    side -> (world vertices, faces) of each side's own mesh; each side's
    mesh, armature and object placement read with the scene evaluated once
    at its rest frame (helpers.rest_frame), the playhead restored after.
    Raises ValueError (seqmorph's RigError is one) naming what is wrong."""
    helpers.check_objects(settings)
    scene = settings.id_data
    meshes, bones, turns = {}, {}, {}
    with helpers.kept_playhead(scene):
        for side in ("source", "target"):
            obj = getattr(settings, side)
            scene.frame_set(helpers.rest_frame(settings, side))
            meshes[side] = helpers.rest_mesh(obj)
            turns[side] = np.array(obj.matrix_world.to_3x3())
            if getattr(settings, f"{side}_skeleton") == "ARMATURE":
                bones[side] = armature_bones(obj)
    return meshes, _rigs(seqmorph, settings, meshes, bones, turns)


def _rigs(seqmorph, settings, meshes: dict, bones: dict, turns: dict):
    """(source rig, target rig) from each side's rest mesh (`meshes`), its
    armature's bones (`bones`, armature_bones, for the sides that take
    one) and its object's world rotation (`turns`, which turns a rig file's
    up), all as at its rest frame (rest_pair)."""
    made = {}
    kinds = {side: getattr(settings, f"{side}_skeleton") for side in ("source", "target")}
    mapping = None
    if len(bones) == 2:
        mapping = bone_map(settings, bones["source"], bones["target"])
        if not mapping:
            raise ValueError("bone map: no source bone is paired with a target bone")
    for side in ("source", "target"):
        obj = getattr(settings, side)
        if kinds[side] == "FILE":
            made[side] = _file_rig(seqmorph, getattr(settings, f"{side}_rig"), obj, side,
                                   turns[side])
        elif kinds[side] == "ARMATURE":
            joint_names = None
            if mapping is not None:
                joint_names = ({s: s for s in mapping} if side == "source"
                               else {t: s for s, t in mapping.items()})
            vertices, faces = meshes[side]
            own = bones[side]
            made[side] = seqmorph.rig_from_bones(
                own["names"], own["parents"], own["heads"], own["tails"], own["z_axes"],
                vertices, faces, joint_names=joint_names, up=WORLD_UP, owners=own["owners"],
                source=obj.name)
    for side, other in (("source", "target"), ("target", "source")):
        if kinds[side] != "VERTEX_GROUPS":
            continue
        obj = getattr(settings, side)
        markers = marker_groups(obj)
        if other in made:
            tree, up = _tree_of(made[other]), made[other].up
        else:
            tree, up = _standard_tree(seqmorph, markers, obj), WORLD_UP
        made[side] = _tree_rig(seqmorph, tree, markers, obj, [float(x) for x in up])
    for side in ("source", "target"):  # markers the user moved with Show markers' empties
        rig, markers = made[side], made[side].markers.copy()
        for joint, vertex in helpers.marker_empties(getattr(settings, side)).items():
            if joint in rig.names and rig.markers[rig.index(joint)] >= 0:
                markers[rig.index(joint)] = vertex
        made[side] = dataclasses.replace(rig, markers=markers)
    return made["source"], made["target"]


def check_same_tree(seqmorph, settings, source_rig, target_rig) -> None:
    """seqmorph.check_same_tree of the two sides' rigs; where only one side's
    skeleton is an armature and the joints' names differ, its error says
    how an armature's joints are named, which the other side's must match."""
    try:
        seqmorph.check_same_tree(source_rig, target_rig)
    except seqmorph.RigError as exc:
        kinds = {side: getattr(settings, f"{side}_skeleton") for side in ("source", "target")}
        armatures = [side for side, kind in kinds.items() if kind == "ARMATURE"]
        if len(armatures) != 1 or set(source_rig.names) == set(target_rig.names):
            raise  # not a matter of names (the trees differ in shape)
        side = armatures[0]
        rig = source_rig if side == "source" else target_rig
        raise seqmorph.RigError(
            f"{exc} (source: the {_skeleton_kind(kinds['source'])}, target: the "
            f"{_skeleton_kind(kinds['target'])}). The {side}'s armature names its joints after "
            f"its bones, a bone with nothing below it adding its tip as NAME_end "
            f"({', '.join(rig.names[:6])}{' ...' if len(rig.names) > 6 else ''}): name the "
            "other side's joints so, or choose Armature for both sides (the bone map pairs "
            "them whatever their names)") from None


def _skeleton_kind(kind: str) -> str:
    """What a skeleton setting reads, for a message."""
    return {"ARMATURE": "armature", "FILE": "rig file",
            "VERTEX_GROUPS": "vertex groups"}[kind]
