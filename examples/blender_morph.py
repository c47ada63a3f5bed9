"""Morph two animated objects of a .blend headless, with the seqmorph add-on.

    blender -b FILE.blend --python examples/blender_morph.py -- \\
        --source NAME --target NAME --strategy IV --out //morph.pc2 \\
        [--source-rig R.json --target-rig R.json] [--source-range 1:48] \\
        [--target-range 1:32] [--shape-weight W] [--motion-weight W] [--render DIR]

Settings not given keep what the .blend's Morph panel holds (keyframed
weights and the bone map included); a rig file given makes that side's
skeleton come from it instead of the object's armature. The result object plays OUT through a Mesh Cache
modifier; the .blend is saved. With --render, the source, the target and
the result are rendered alone, every frame of the scene, with Workbench
into DIR (a camera is set up when there is none).
Exits non-zero with the error on bad input.
"""
import argparse
import math
import pathlib
import sys
import traceback

import bpy
import numpy as np
from mathutils import Vector

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import addon  # noqa: E402


def frame_range(text: str) -> tuple[int, int]:
    start, end = text.split(":")
    return int(start), int(end)


def parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="blender_morph.py",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("--source")
    parser.add_argument("--target")
    parser.add_argument("--source-rig")
    parser.add_argument("--target-rig")
    parser.add_argument("--source-range", type=frame_range)
    parser.add_argument("--target-range", type=frame_range)
    parser.add_argument("--strategy", choices=("I", "II", "III", "IV"))
    parser.add_argument("--shape-weight", type=float)
    parser.add_argument("--motion-weight", type=float)
    parser.add_argument("--out", required=True, help="the result's PC2 (// is the .blend's folder)")
    parser.add_argument("--render", help="render every scene frame into this directory")
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


def apply(settings, args) -> None:
    for side in ("source", "target"):
        name = getattr(args, side)
        if name is not None:
            if name not in bpy.data.objects:
                raise SystemExit(f"blender_morph.py: no object named {name!r}")
            setattr(settings, side, bpy.data.objects[name])
        rig = getattr(args, f"{side}_rig")
        if rig is not None:  # a rig file instead of the object's armature
            setattr(settings, f"{side}_rig", rig)
            setattr(settings, f"{side}_skeleton", "FILE")
        span = getattr(args, f"{side}_range")
        if span is not None:
            setattr(settings, f"{side}_start", span[0])
            setattr(settings, f"{side}_end", span[1])
    for name in ("strategy", "shape_weight", "motion_weight"):
        if getattr(args, name) is not None:
            setattr(settings, name, getattr(args, name))


def render(scene, result, directory: str) -> None:
    """Render the source, the target and the result, each alone, over the
    scene's frames into DIR/source_####.png, DIR/target_####.png and
    DIR/result_####.png with Workbench, through an orthographic camera that
    frames all their paths from the side (looking along +y at a z-up scene)
    when the scene has none."""
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x, scene.render.resolution_y = 960, 540
    shown = {"source": scene.seqmorph.source, "target": scene.seqmorph.target, "result": result}
    if scene.camera is None:
        span = (scene.frame_start, scene.frame_end)
        paths = addon.helpers.evaluated_frames(bpy.context, {o: span for o in shown.values()})
        low = np.min([f.min(axis=(0, 1)) for f in paths.values()], axis=0)
        high = np.max([f.max(axis=(0, 1)) for f in paths.values()], axis=0)
        centre = (low + high) / 2
        width = max(high[0] - low[0], (high[2] - low[2]) * 16 / 9)
        camera = bpy.data.objects.new("seqmorph camera", bpy.data.cameras.new("seqmorph camera"))
        scene.collection.objects.link(camera)
        scene.camera = camera
        camera.data.type = "ORTHO"
        camera.data.ortho_scale = 1.1 * width
        camera.location = Vector((centre[0], low[1] - 2.0 * width, centre[2]))
        camera.rotation_euler = (math.pi / 2, 0.0, 0.0)
    for label, obj in shown.items():
        for other in shown.values():
            other.hide_render = other is not obj
        scene.render.filepath = str(pathlib.Path(bpy.path.abspath(directory)) / f"{label}_")
        bpy.ops.render.render(animation=True)


def main() -> None:
    args = parse()
    addon.register()
    scene = bpy.context.scene
    apply(scene.seqmorph, args)
    try:
        result, notes = addon.operators.run_morph(bpy.context, pc2_path=args.out)
    except (ValueError, OSError) as exc:
        print(f"blender_morph.py: error: {exc}", file=sys.stderr)
        sys.exit(1)
    for note in notes:
        print(f"blender_morph.py: note: {note}")
    print(addon.operators.describe(result))
    if bpy.data.filepath:
        bpy.ops.wm.save_mainfile()
    if args.render:
        render(scene, result, args.render)
        print(f"rendered the source, the target and the result over frames "
              f"{scene.frame_start}-{scene.frame_end} into {args.render}")


def run() -> None:
    """main(), exiting non-zero after any error: Blender itself would exit 0
    after a script's traceback unless started with --python-exit-code."""
    try:
        main()
    except SystemExit:
        raise
    except BaseException:
        traceback.print_exc()
        sys.exit(1)


run()
