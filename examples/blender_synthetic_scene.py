"""Build a .blend with the project's synthetic characters, ready to morph:
the tabby walking and the hound galloping, each a mesh deformed by its own
armature (bones named after seqmorph's quadruped joints, keyframed frame by
frame), stood z up, with the scene's Morph settings filled in (skeletons
from the armatures, bones paired by name).

    blender -b --factory-startup --python examples/blender_synthetic_scene.py -- OUT.blend

Then morph it headless (see examples/blender_morph.py) or open it and press
Morph in the 3D view's sidebar (tab "Morph").
"""
import math
import pathlib
import sys

import bpy
from mathutils import Matrix

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "examples")]

import addon  # noqa: E402
from blender_characters import armature_character  # noqa: E402
from seqmorph import synthetic  # noqa: E402

FRAMES = {"tabby": ("walk", 48), "hound": ("gallop", 32)}


def main() -> None:
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 1:
        raise SystemExit(__doc__)
    out = pathlib.Path(argv[0]).resolve()
    out.parent.mkdir(parents=True, exist_ok=True)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    scene = bpy.context.scene
    stand = Matrix.Rotation(math.pi / 2, 4, "X")  # seqmorph's characters are y up
    objects = {name: armature_character(name, synthetic.make_character(name), gait, count, stand)
               for name, (gait, count) in FRAMES.items()}
    settings = scene.seqmorph
    settings.source, settings.target = objects["tabby"], objects["hound"]
    settings.source_start, settings.source_end = 1, FRAMES["tabby"][1]
    settings.target_start, settings.target_end = 1, FRAMES["hound"][1]
    bpy.ops.seqmorph.fill_bone_map()
    scene.frame_start, scene.frame_end = 1, FRAMES["tabby"][1]
    bpy.ops.wm.save_as_mainfile(filepath=str(out), relative_remap=True)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
