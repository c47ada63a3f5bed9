"""The project's synthetic characters as animated Blender objects, for the
Blender examples, tests and benchmarks (import it inside Blender):

- armature_character: a mesh deformed by an Armature modifier, its armature
  posed frame by frame so that Blender plays exactly seqmorph.synthetic's
  gait (the same bones turning the same subtrees, skinned with the same
  weights);
- shape_key_character: the gait baked into absolute shape keys;
- mesh_cache_character: the gait played from a PC2 file by a Mesh Cache
  modifier.

Each object lies in Blender's world as seqmorph's characters are made: y up
(pass `turn` to stand it z up, as the example scene does).
"""
import bpy
import numpy as np
from mathutils import Matrix

import addon
import seqmorph
from seqmorph import synthetic


def _mesh_object(name, character, turn):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(character.vertices.tolist(), [], character.faces.tolist())
    obj = bpy.data.objects.new(name, mesh)
    obj.matrix_world = turn
    bpy.context.scene.collection.objects.link(obj)
    return obj


def armature_character(name, character, gait, frame_count, turn=Matrix(), *, bone_name=None,
                       split=(), ground_root=None, roll_seed=None, auto_weights=False):
    """The mesh object, deformed by a new armature object (`name`.rig) whose
    bones are synthetic.character_bones; scene frames 1..frame_count play
    synthetic.animate(character, gait, frame_count).

    Armatures as users bring them: `bone_name` renames the bones (a callable
    of the seqmorph joint name: Mixamo, Rigify, game styles); the bones in
    `split` are cut in two (the second half, "<name>_twin", holds its
    children and does not turn of its own); `ground_root` adds a root bone of
    that name at the ground under the pelvis (deforming and holding no
    vertex, as glTF's `_rootJoint`, unless auto weights make it
    non-deforming); `roll_seed` rolls every bone at random; `auto_weights`
    skins with Blender's automatic weights instead of the gait's own."""
    bones = synthetic.character_bones(character)
    rename = bone_name or (lambda joint: joint)
    rng = np.random.default_rng(roll_seed)
    armature = bpy.data.objects.new(f"{name}.rig", bpy.data.armatures.new(f"{name}.rig"))
    armature.matrix_world = turn
    bpy.context.scene.collection.objects.link(armature)
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="EDIT")
    edit, holder = {}, {}  # joint -> its bone, and the bone its children hang from
    root = None
    if ground_root is not None:
        pelvis = bones["heads"][0]
        ground = np.array([pelvis[0], character.vertices[:, 1].min(), pelvis[2]])
        root = armature.data.edit_bones.new(ground_root)
        root.head, root.tail = ground, ground + [0.0, 0.1 * (pelvis[1] - ground[1]), 0.0]
        root.use_deform = not auto_weights
    for bone, parent, head, tail, z in zip(bones["names"], bones["parents"], bones["heads"],
                                           bones["tails"], bones["z_axes"]):
        roll_to = z if roll_seed is None else rng.normal(size=3)
        pieces = [(rename(bone), head, tail)]
        if bone in split:
            middle = (head + tail) / 2
            pieces = [(rename(bone), head, middle), (rename(bone) + "_twin", middle, tail)]
        above = holder[parent] if parent is not None else root
        for piece, start, end in pieces:
            made = armature.data.edit_bones.new(piece)
            made.head, made.tail = start, end
            made.align_roll(roll_to)
            made.parent = above
            above = made
        edit[bone], holder[bone] = armature.data.edit_bones[rename(bone)], above
    bpy.ops.object.mode_set(mode="OBJECT")

    obj = _mesh_object(name, character, turn)
    if auto_weights:
        bpy.ops.object.select_all(action="DESELECT")
        obj.select_set(True)
        armature.select_set(True)
        bpy.context.view_layer.objects.active = armature
        bpy.ops.object.parent_set(type="ARMATURE_AUTO")
    else:
        for bone in bones["names"]:
            group = obj.vertex_groups.new(name=rename(bone))
            column = character.weights[:, character.rig.index(bone)]
            for vertex in np.flatnonzero(column > 1e-7):
                group.add([int(vertex)], float(column[vertex]), "REPLACE")
        modifier = obj.modifiers.new("armature", "ARMATURE")
        modifier.object = armature

    # A pose bone's turn is given in its own rest axes: R^T L R for the turn L in the
    # armature's; the root's travel likewise.
    local, travel = synthetic.gait_pose(character, gait, frame_count)
    for bone in bones["names"]:
        j = character.rig.index(bone)
        rest = np.array(armature.data.bones[rename(bone)].matrix_local)[:3, :3]
        pose = armature.pose.bones[rename(bone)]
        pose.rotation_mode = "QUATERNION"
        for f in range(frame_count):
            pose.rotation_quaternion = Matrix((rest.T @ local[f, j] @ rest).tolist()).to_quaternion()
            pose.keyframe_insert("rotation_quaternion", frame=f + 1)
            if character.rig.parents[j] < 0:
                pose.location = rest.T @ travel[f]
                pose.keyframe_insert("location", frame=f + 1)
    return obj


def shape_key_character(name, character, frames, turn=Matrix()):
    """The mesh object playing `frames` (F, n, 3) from absolute shape keys:
    scene frame k + 1 shows frames[k] (baked as the add-on bakes results)."""
    obj = _mesh_object(name, character, turn)
    addon.helpers.bake_shape_keys(obj, frames, 1)
    return obj


def mesh_cache_character(name, character, frames, pc2_path, turn=Matrix()):
    """The mesh object playing `frames` from the PC2 file `pc2_path` (written
    here) through a Mesh Cache modifier from scene frame 1."""
    seqmorph.io.write_pc2(pc2_path, frames)
    obj = _mesh_object(name, character, turn)
    cache = obj.modifiers.new("gait", "MESH_CACHE")
    cache.cache_format = "PC2"
    cache.filepath = str(pc2_path)
    cache.frame_start = 1
    return obj
