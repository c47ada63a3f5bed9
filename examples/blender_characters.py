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


def armature_character(name, character, gait, frame_count, turn=Matrix()):
    """The mesh object, deformed by a new armature object (`name`.rig) whose
    bones are synthetic.character_bones; scene frames 1..frame_count play
    synthetic.animate(character, gait, frame_count)."""
    bones = synthetic.character_bones(character)
    armature = bpy.data.objects.new(f"{name}.rig", bpy.data.armatures.new(f"{name}.rig"))
    armature.matrix_world = turn
    bpy.context.scene.collection.objects.link(armature)
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="EDIT")
    edit = {}
    for bone, parent, head, tail, z in zip(bones["names"], bones["parents"], bones["heads"],
                                           bones["tails"], bones["z_axes"]):
        edit[bone] = armature.data.edit_bones.new(bone)
        edit[bone].head, edit[bone].tail = head, tail
        edit[bone].align_roll(z)
        if parent is not None:
            edit[bone].parent = edit[parent]
    bpy.ops.object.mode_set(mode="OBJECT")

    obj = _mesh_object(name, character, turn)
    for bone in bones["names"]:
        group = obj.vertex_groups.new(name=bone)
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
        rest = np.array(armature.data.bones[bone].matrix_local)[:3, :3]
        pose = armature.pose.bones[bone]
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
