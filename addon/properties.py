# SPDX-License-Identifier: GPL-3.0-or-later
"""The morph settings of a scene (Scene.seqmorph)."""
import bpy

from . import live
from .skeletons import SOURCES


def _is_mesh(_settings, obj) -> bool:
    return obj.type == "MESH"


def _set_by_hand(pair, _context) -> None:
    pair.found = "USER"


class SeqmorphBonePair(bpy.types.PropertyGroup):
    """One line of the bone map: a source bone and the target bone it pairs
    with (empty: the source bone is left out of both skeletons)."""

    source_bone: bpy.props.StringProperty(name="Source bone")
    target_bone: bpy.props.StringProperty(name="Target bone", update=_set_by_hand)
    found: bpy.props.EnumProperty(
        name="Found", default="USER",
        items=[("NAME", "By name", "Fill paired them: the same name, side and place"),
               ("STRUCTURE", "By structure", "Fill paired them by where they sit in the tree and "
                                             "on the body (their names differ)"),
               ("LEFT_OUT", "Left out", "Fill found no counterpart (fingers, face, helpers)"),
               ("USER", "Set by hand", "Typed or chosen in the list")])


class SeqmorphSettings(bpy.types.PropertyGroup):
    source: bpy.props.PointerProperty(
        name="Source", type=bpy.types.Object, poll=_is_mesh,
        description="The animated mesh whose motion (and, for II and IV, shape) starts the morph")
    target: bpy.props.PointerProperty(
        name="Target", type=bpy.types.Object, poll=_is_mesh,
        description="The other animated mesh (its shape; its motion for III and IV)")
    source_skeleton: bpy.props.EnumProperty(
        name="Source skeleton", items=SOURCES, default="ARMATURE",
        description="Where the source's joints and markers come from")
    target_skeleton: bpy.props.EnumProperty(
        name="Target skeleton", items=SOURCES, default="ARMATURE",
        description="Where the target's joints and markers come from")
    bone_map: bpy.props.CollectionProperty(type=SeqmorphBonePair)
    bone_map_index: bpy.props.IntProperty()
    source_rig: bpy.props.StringProperty(
        name="Source rig", subtype="FILE_PATH",
        description="seqmorph rig file (JSON) of the source mesh: joints and marker vertices")
    target_rig: bpy.props.StringProperty(
        name="Target rig", subtype="FILE_PATH",
        description="seqmorph rig file (JSON) of the target mesh, with the same joint tree")
    source_start: bpy.props.IntProperty(name="Source start", default=1)
    source_end: bpy.props.IntProperty(name="Source end", default=48)
    target_start: bpy.props.IntProperty(name="Target start", default=1)
    target_end: bpy.props.IntProperty(name="Target end", default=48)
    strategy: bpy.props.EnumProperty(
        name="Strategy", default="IV",
        items=[("I", "I: transfer", "The target performs the source's motion"),
               ("II", "II: shape", "The source's shape becomes the target's along the "
                                   "source's motion"),
               ("III", "III: motion", "The source performs the blend of both motions"),
               ("IV", "IV: shape and motion", "Both at once")])
    refine: bpy.props.BoolProperty(
        name="Refine", default=False,
        description="Refine the result triangle by triangle so it deforms as the source does "
                    "(deformation transfer through the pair's compatible mesh, built and cached "
                    "on first use)")
    bake_shape_keys: bpy.props.BoolProperty(
        name="Bake into shape keys", default=False,
        description="Keep the result's frames in the .blend as shape keys instead of a point "
                    "cache file beside it")
    # Animatable: keyframe them over the output's frames; the morph samples the curves.
    shape_weight: bpy.props.FloatProperty(
        name="Shape weight", default=0.5, min=0.0, max=1.0, update=live.weight_changed,
        description="0: the source's shape, 1: the target's (keyframe it for a curve)")
    motion_weight: bpy.props.FloatProperty(
        name="Motion weight", default=0.5, min=0.0, max=1.0, update=live.weight_changed,
        description="0: the source's motion and timing, 1: the target's (keyframe it for a "
                    "curve)")
    live: bpy.props.BoolProperty(
        name="Live", default=True,
        description="After a Morph, changing a weight (or its keyframes) morphs again at once "
                    "from what the Morph kept, and rewrites the result")


classes = (SeqmorphBonePair, SeqmorphSettings)
