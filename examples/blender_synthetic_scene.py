"""Build a .blend with the project's synthetic characters, ready to morph:
the tabby walking and the hound galloping side by side, each a mesh deformed
by its own armature (bones named after seqmorph's quadruped joints,
keyframed frame by frame), stood z up, with the scene's Morph settings
filled in (skeletons from the armatures, bones paired by name).

    blender -b --factory-startup --python examples/blender_synthetic_scene.py -- \\
        OUT.blend [--morph STRATEGY] [--ramp]

With --morph the add-on's Morph runs once and the result (tabby.morph,
playing //tabby.morph.pc2 beside the .blend) stands beside the tabby; with
--ramp the shape and motion weights are keyframed from 0 to 1 over the
source's frames. Then open it and scrub, or press Morph again in the 3D
view's sidebar (tab "Morph"); or morph it headless (examples/blender_morph.py).
Exits non-zero with the error when the morph fails.
"""
import argparse
import math
import pathlib
import sys
import traceback

import bpy
from mathutils import Matrix

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "examples")]

import addon  # noqa: E402
from blender_characters import armature_character  # noqa: E402
from seqmorph import synthetic  # noqa: E402

FRAMES = {"tabby": ("walk", 48), "hound": ("gallop", 32)}
# Where each stands (metres along world y): the hound behind the tabby, the morph in front.
PLACES = {"tabby": 0.0, "hound": 0.9, "morph": -0.9}
# The ramp of both weights (time fraction, weight), as examples/demo.py morphs.
RAMP = [(0.0, 0.0), (0.15, 0.0), (0.85, 1.0), (1.0, 1.0)]


def parse() -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="blender_synthetic_scene.py",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("out")
    parser.add_argument("--morph", choices=("I", "II", "III", "IV"))
    parser.add_argument("--ramp", action="store_true")
    return parser.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])


def keyframe_ramps(scene, start: int, end: int) -> None:
    for name in ("shape_weight", "motion_weight"):
        for fraction, weight in RAMP:
            setattr(scene.seqmorph, name, weight)
            scene.keyframe_insert(f"seqmorph.{name}", frame=round(start + fraction * (end - start)))


def main() -> None:
    args = parse()
    out = pathlib.Path(args.out).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    scene = bpy.context.scene
    stand = Matrix.Rotation(math.pi / 2, 4, "X")  # seqmorph's characters are y up
    objects = {name: armature_character(name, synthetic.make_character(name), gait, count,
                                        Matrix.Translation((0.0, PLACES[name], 0.0)) @ stand)
               for name, (gait, count) in FRAMES.items()}
    settings = scene.seqmorph
    settings.source, settings.target = objects["tabby"], objects["hound"]
    settings.source_start, settings.source_end = 1, FRAMES["tabby"][1]
    settings.target_start, settings.target_end = 1, FRAMES["hound"][1]
    bpy.ops.seqmorph.fill_bone_map()
    scene.frame_start, scene.frame_end = 1, FRAMES["tabby"][1]
    if args.ramp:
        keyframe_ramps(scene, settings.source_start, settings.source_end)
    bpy.context.preferences.filepaths.save_version = 0  # no .blend1 backup beside it
    bpy.ops.wm.save_as_mainfile(filepath=str(out), relative_remap=True)
    if args.morph:
        settings.strategy = args.morph
        try:
            result, notes = addon.operators.run_morph(bpy.context)
        except (ValueError, OSError) as exc:
            print(f"blender_synthetic_scene.py: error: {exc}", file=sys.stderr)
            sys.exit(1)
        # The result is made in the source's place; stand it beside the source instead.
        result.location.y = PLACES["morph"] - PLACES["tabby"]
        for note in notes:
            print(f"note: {note}")
        print(f"{result.name} plays {result.modifiers['seqmorph'].filepath}")
        bpy.ops.wm.save_mainfile()
    print(f"wrote {out}")


if __name__ == "__main__":
    try:
        main()
    except SystemExit:
        raise
    except BaseException:  # Blender would exit 0 after a traceback without --python-exit-code
        traceback.print_exc()
        sys.exit(1)
