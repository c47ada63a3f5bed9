# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators: morph the scene's source and target objects."""
import os

import bpy

from . import helpers


def run_morph(context, pc2_path: str | None = None):
    """Morph as the scene's settings say; returns the result object, which
    plays a PC2 (`pc2_path`, by default beside the .blend) or, when the
    settings say so and no path is given, holds the frames as shape keys.
    Raises ValueError (or a seqmorph error, also a ValueError) on bad
    settings or input, before anything is written."""
    import seqmorph  # here, so the add-on registers (and reports) without it

    settings = context.scene.seqmorph
    source, target = settings.source, settings.target
    if source is None or target is None:
        raise ValueError("choose a source and a target object")
    if source == target:
        raise ValueError("the source and the target must be two objects")
    rigs = []
    for label, path in (("source", settings.source_rig), ("target", settings.target_rig)):
        if not path:
            raise ValueError(f"choose the {label} rig file (JSON)")
        rigs.append(bpy.path.abspath(path))
    source_rest, source_faces = helpers.rest_mesh(source)
    target_rest, target_faces = helpers.rest_mesh(target)
    source_rig = helpers.rig_in_world(seqmorph.load_rig(rigs[0], vertex_count=len(source_rest)),
                                      source)
    target_rig = helpers.rig_in_world(seqmorph.load_rig(rigs[1], vertex_count=len(target_rest)),
                                      target)
    seqmorph.check_same_tree(source_rig, target_rig)
    strategy = settings.strategy
    source_frames = helpers.evaluated_frames(context, source, settings.source_start,
                                             settings.source_end)
    target_frames = None
    if strategy in ("III", "IV"):
        target_frames = helpers.evaluated_frames(context, target, settings.target_start,
                                                 settings.target_end)
    scene = context.scene
    shape = helpers.weight_curve(scene, "shape_weight", settings.source_start, settings.source_end)
    motion = helpers.weight_curve(scene, "motion_weight", settings.source_start,
                                  settings.source_end)
    cache = (bpy.path.abspath("//seqmorph-cache") if bpy.data.filepath
             else os.path.join(bpy.app.tempdir or "/tmp", "seqmorph-cache"))
    pair = seqmorph.prepare(source_rest, source_faces, source_rig, target_rest, target_faces,
                            target_rig, shapes=strategy in ("II", "IV"), cache=cache)
    result = seqmorph.morph(pair, source_frames, target_frames, strategy=strategy,
                            shape_weight=shape, motion_weight=motion)
    name = f"{source.name}.morph"
    like = target if strategy == "I" else source
    if settings.bake_shape_keys and pc2_path is None:
        made = helpers.new_result(context, name, like)
        helpers.bake_shape_keys(made, result.frames, scene.frame_start)
        return made
    path = pc2_path or helpers.result_path(name)
    seqmorph.io.write_pc2(bpy.path.abspath(path), result.frames)
    made = helpers.new_result(context, name, like)
    helpers.play_cache(made, path, scene.frame_start)
    return made


class SEQMORPH_OT_morph(bpy.types.Operator):
    """Morph the source object into the target (a new object plays the result)"""

    bl_idname = "seqmorph.morph"
    bl_label = "Morph"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            result = run_morph(context)
        except (ValueError, OSError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        shown = (result.modifiers["seqmorph"].filepath if "seqmorph" in result.modifiers
                 else "its shape keys")
        self.report({"INFO"}, f"seqmorph: {result.name} plays {shown}")
        return {"FINISHED"}


classes = (SEQMORPH_OT_morph,)
