# SPDX-License-Identifier: GPL-3.0-or-later
"""Operators: morph the scene's source and target objects."""
import os
import warnings

import bpy
import numpy as np

from . import helpers, live, skeletons

QUALITY_MARK = "seqmorph_stretched_edges"  # on a result: the share of its edges stretched
FIDELITY_MARK = "seqmorph_pose_fidelity"   # on a strategy I result: (mean, max) degrees


def _moving_frames(context, ranges: dict, notes: list) -> list:
    """The objects' evaluated frames (helpers.evaluated_frames), in the
    order of `ranges`; an object that does not move is refused, saying why
    in Blender's terms; a range past its animation is noted."""
    for obj, (start, end) in ranges.items():
        note = helpers.past_animation(obj, start, end)
        if note is not None:
            notes.append(note)
    frames = helpers.evaluated_frames(context, ranges)
    for obj, (start, end) in ranges.items():
        if len(frames[obj]) > 1 and not np.ptp(frames[obj], axis=0).any():
            raise ValueError(f"{obj.name}: does not move over frames {start}-{end}; "
                             f"{helpers.why_still(obj, start, end)}")
    return [frames[obj] for obj in ranges]


def run_morph(context, pc2_path: str | None = None):
    """Morph as the scene's settings say; returns (the result object, notes
    for the user). The result plays a PC2 (`pc2_path`, by default beside
    the .blend) or, when the settings say so or the .blend is not saved and
    no path is given, holds the frames as shape keys, from the source's
    start frame on; the scene's end frame is extended to play it all. Each
    side's rest mesh and armature are placed as they stand at its start
    frame, wherever the playhead is. Raises ValueError (or a seqmorph
    error, also a ValueError) on bad settings or input, before anything is
    written."""
    import seqmorph  # here, so the add-on registers (and reports) without it

    notes = []
    render = context.scene.render  # Blender's own thread setting holds for seqmorph's too
    seqmorph.set_threads(render.threads if render.threads_mode == "FIXED" else os.cpu_count() or 1)

    settings = context.scene.seqmorph
    meshes, (source_rig, target_rig) = skeletons.rest_pair(seqmorph, settings)
    source, target = settings.source, settings.target
    (source_rest, source_faces), (target_rest, target_faces) = meshes["source"], meshes["target"]
    skeletons.check_same_tree(seqmorph, settings, source_rig, target_rig)
    strategy = settings.strategy
    ranges = {source: (settings.source_start, settings.source_end)}
    if strategy in ("III", "IV"):
        ranges[target] = (settings.target_start, settings.target_end)
    frames = _moving_frames(context, ranges, notes)
    source_frames = frames[0]
    target_frames = frames[1] if len(frames) > 1 else None
    scene = context.scene
    shape = helpers.weight_curve(scene, "shape_weight", settings.source_start, settings.source_end)
    motion = helpers.weight_curve(scene, "motion_weight", settings.source_start,
                                  settings.source_end)
    cache = (bpy.path.abspath("//seqmorph-cache") if bpy.data.filepath
             else os.path.join(bpy.app.tempdir or "/tmp", "seqmorph-cache"))
    name = f"{source.name}.morph"
    # An unsaved .blend has no folder to write a PC2 beside: one in Blender's
    # temporary folder is deleted when Blender quits, and the saved file
    # would play nothing. Shape keys are saved with the file.
    unsaved = not bpy.data.filepath and pc2_path is None
    bake = (settings.bake_shape_keys or unsaved) and pc2_path is None
    if unsaved and not settings.bake_shape_keys:
        notes.append(f"the .blend is not saved yet: {name} holds its frames as shape keys, "
                     "which are saved with it; save the .blend first to have it play a PC2 "
                     "file beside it")
    path = None if bake else (pc2_path or helpers.result_path(name))
    if path is not None:
        from seqmorph.io.atomic import OutputError, check_output
        try:
            check_output(bpy.path.abspath(path), directory=False)
        except OutputError as exc:
            raise ValueError(f"{exc}: tick \"Bake into shape keys\", or save the .blend in a "
                             "folder you can write") from None
    reported = (seqmorph.CacheWarning, seqmorph.RigWarning)  # told in the report, not the console
    with warnings.catch_warnings(record=True) as caught:
        for category in reported:
            warnings.simplefilter("always", category)
        pair = seqmorph.prepare(source_rest, source_faces, source_rig, target_rest,
                                target_faces, target_rig,
                                shapes=strategy in ("II", "IV") or settings.refine, cache=cache)
    notes += [str(w.message) for w in caught if issubclass(w.category, reported)]
    if strategy in ("II", "IV") and (pair.placement.degrees > 10 or pair.placement.scale != 1):
        notes.append(f"{target.name} stood where {source.name} stands for the shapes: turned "
                     f"{pair.placement.degrees:.0f} degrees"
                     + (f", scaled {pair.placement.scale:.3g}x (other units)"
                        if pair.placement.scale != 1 else ""))
    session = seqmorph.MorphSession(pair, source_frames, target_frames)
    result = session.morph(strategy, shape, motion, settings.refine)
    like = target if strategy == "I" else source
    start = settings.source_start  # the result's frames are the source's, frame for frame
    if bake:
        made = helpers.new_result(context, name, like)
        helpers.bake_shape_keys(made, result.frames, start)
    else:
        seqmorph.io.write_pc2(bpy.path.abspath(path), result.frames)
        made = helpers.new_result(context, name, like)
        helpers.play_cache(made, path, start)
    from seqmorph.geometry.triangles import edge_stretch
    made[QUALITY_MARK] = float(edge_stretch(result.rest, result.faces, result.frames)[0])
    if strategy == "I":  # the target performing the source's motion: how faithfully
        fidelity = seqmorph.pose_fidelity(pair.source, source_frames, pair.target, result.frames)
        made[FIDELITY_MARK] = (fidelity.mean, fidelity.max)
    elif FIDELITY_MARK in made:
        del made[FIDELITY_MARK]
    if settings.live:  # what a session keeps is a few times the frames read: only when wanted
        live.keep(scene, session, made, None if bake else bpy.path.abspath(path), strategy,
                  settings.refine)
    else:
        live.forget(scene)
    last = start + len(result.frames) - 1
    if last > scene.frame_end:
        notes.append(f"the scene's end frame moved from {scene.frame_end} to {last} to play all "
                     f"{len(result.frames)} frames of {made.name}")
        scene.frame_end = last
    return made, notes


def describe(result) -> str:
    """What a result plays and its quality measures, for the user."""
    shown = (result.modifiers["seqmorph"].filepath if "seqmorph" in result.modifiers
             else "its shape keys")
    told = (f"{result.name} plays {shown}; {100 * result[QUALITY_MARK]:.3f} % of its edges "
            "stretched past 2x or shrunk below 0.5x")
    if FIDELITY_MARK in result:
        mean, worst = result[FIDELITY_MARK]
        told += (f"; its joints turn as the source's within {worst:.1f} degrees "
                 f"({mean:.2f} on average)")
    return told


class SEQMORPH_OT_morph(bpy.types.Operator):
    """Morph the source object into the target (a new object plays the result)"""

    bl_idname = "seqmorph.morph"
    bl_label = "Morph"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        try:
            result, notes = run_morph(context)
        except (ValueError, OSError) as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        for note in notes:
            self.report({"WARNING"}, f"seqmorph: {note}")
        self.report({"INFO"}, f"seqmorph: {describe(result)}")
        return {"FINISHED"}


class SEQMORPH_OT_fill_bone_map(bpy.types.Operator):
    """Pair the source armature's bones with the target's by structure (chains, sides, positions; names as a hint), whatever their names and facing; edit the pairs below (a bone left without a pair is left out)"""

    bl_idname = "seqmorph.fill_bone_map"
    bl_label = "Fill bone map"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.seqmorph
        try:
            helpers.check_objects(settings)
            source, target = (skeletons.armature_bones(o)
                              for o in (settings.source, settings.target))
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        mapping = skeletons.default_bone_map(source, target)
        settings.bone_map.clear()
        for bone in source["names"]:
            pair = settings.bone_map.add()
            pair.source_bone = bone
            pair.target_bone, how = mapping.get(bone, ("", "left_out"))
            pair.found = how.upper()  # after target_bone, whose update marks it as set by hand
        by_name = sum(how == "name" for _, how in mapping.values())
        self.report({"INFO"}, f"seqmorph: {len(mapping)} of {len(source['names'])} bones paired "
                              f"({by_name} by name, {len(mapping) - by_name} by structure)")
        return {"FINISHED"}


class SEQMORPH_OT_show_markers(bpy.types.Operator):
    """Show the joints' markers of both objects as empties on their vertices (they follow the animation)"""

    bl_idname = "seqmorph.show_markers"
    bl_label = "Show markers"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        import seqmorph

        settings = context.scene.seqmorph
        try:
            _, rigs = skeletons.rest_pair(seqmorph, settings)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"CANCELLED"}
        for side, rig in zip(("source", "target"), rigs):
            helpers.show_markers(context, getattr(settings, side), rig)
        self.report({"INFO"}, f"seqmorph: {len(rigs[0])} joints on each object")
        return {"FINISHED"}


classes = (SEQMORPH_OT_morph, SEQMORPH_OT_fill_bone_map, SEQMORPH_OT_show_markers)
