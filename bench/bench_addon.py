"""Figures for the Blender add-on (printed; timing is never pass/fail). Runs
inside Blender:

    blender -b --factory-startup --python bench/bench_addon.py

Reading 48 evaluated frames of a 10,000-vertex armature-driven object (the
synthetic tabby meshed finer, walking), and the add-on's overhead over
seqmorph alone for the same morph (Strategy III on the armature-driven
synthetic pair, skeletons from the armatures): reading the frames and bones
and writing and hooking up the result, against the morph itself; and the
same morph run again, its bindings read from the add-on's cache. Live
re-weighting on the synthetic pair meshed to 10,000 vertices each
(Strategy IV): the time from a changed shape weight, and from a changed
motion weight, to the result rewritten (goal: 0.3 s each).
"""
import pathlib
import sys
import tempfile
import time

import bpy

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "examples")]

import addon  # noqa: E402
import seqmorph  # noqa: E402
from blender_characters import armature_character  # noqa: E402
from seqmorph import synthetic  # noqa: E402


def main() -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    folder = pathlib.Path(tempfile.mkdtemp(prefix="seqmorph-bench-"))
    fine = armature_character("fine", synthetic.make_character("tabby", detail=1.27), "walk", 48)
    start = time.perf_counter()
    addon.helpers.evaluated_frames(bpy.context, {fine: (1, 48)})
    print(f"reading 48 frames of a {len(fine.data.vertices)}-vertex armature-driven object: "
          f"{(time.perf_counter() - start) * 1000:.0f} ms")
    # a frame change evaluates every animated object of the scene: only the pair stays
    bpy.data.objects.remove(fine.modifiers["armature"].object)
    bpy.data.objects.remove(fine)

    source = armature_character("tabby", synthetic.make_character("tabby"), "walk", 48)
    target = armature_character("hound", synthetic.make_character("hound"), "gallop", 32)
    settings = bpy.context.scene.seqmorph
    settings.source, settings.target, settings.strategy = source, target, "III"
    settings.source_start, settings.source_end = 1, 48
    settings.target_start, settings.target_end = 1, 32
    start = time.perf_counter()
    addon.operators.run_morph(bpy.context, pc2_path=str(folder / "out.pc2"))
    through_addon = time.perf_counter() - start
    start = time.perf_counter()  # again: the bindings now come from the add-on's cache
    addon.operators.run_morph(bpy.context, pc2_path=str(folder / "out.pc2"))
    cached = time.perf_counter() - start
    # the same morph step by step: what the add-on adds is reading Blender's data and
    # writing the result; the rest is seqmorph's
    clock = time.perf_counter()
    meshes, rigs = addon.skeletons.rest_pair(seqmorph, settings)
    frames = list(addon.helpers.evaluated_frames(bpy.context, {source: (1, 48),
                                                               target: (1, 32)}).values())
    reading, clock = time.perf_counter() - clock, time.perf_counter()
    pair = seqmorph.prepare(*meshes["source"], rigs[0], *meshes["target"], rigs[1], shapes=False)
    result = seqmorph.morph(pair, *frames, strategy="III")
    alone, clock = time.perf_counter() - clock, time.perf_counter()
    seqmorph.io.write_pc2(folder / "again.pc2", result.frames)
    addon.helpers.play_cache(addon.helpers.new_result(bpy.context, "again", source),
                             str(folder / "again.pc2"), 1)
    writing = time.perf_counter() - clock
    print(f"Strategy III, 48 + 32 frames: through the add-on {through_addon * 1000:.0f} ms "
          f"(again, bindings cached: {cached * 1000:.0f} ms); "
          f"step by step: reading meshes, bones and frames {reading * 1000:.0f} ms, seqmorph "
          f"{alone * 1000:.0f} ms, writing the result {writing * 1000:.0f} ms")
    live_reweighting(folder)


def live_reweighting(folder: pathlib.Path) -> None:
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    source = armature_character("tabby", synthetic.make_character("tabby", detail=1.27),
                                "walk", 48)
    target = armature_character("hound", synthetic.make_character("hound", detail=1.27),
                                "gallop", 32)
    settings = bpy.context.scene.seqmorph
    settings.source, settings.target, settings.strategy = source, target, "IV"
    settings.source_start, settings.source_end = 1, 48
    settings.target_start, settings.target_end = 1, 32
    settings.shape_weight, settings.motion_weight, settings.live = 0.3, 0.3, True
    addon.operators.run_morph(bpy.context, pc2_path=str(folder / "live.pc2"))
    figures = []
    for name in ("shape_weight", "motion_weight"):
        spent = []
        for value in (0.5, 0.7, 0.9):
            start = time.perf_counter()
            setattr(settings, name, value)  # its update callback morphs again and rewrites
            spent.append(time.perf_counter() - start)
        figures.append(f"{name.replace('_', ' ')} {min(spent) * 1000:.0f}-"
                       f"{max(spent) * 1000:.0f} ms")
    print(f"Live re-weighting, Strategy IV, {len(source.data.vertices)} + "
          f"{len(target.data.vertices)} vertices, 48 + 32 frames: " + ", ".join(figures) +
          " per change (goal 300 ms)")

main()
