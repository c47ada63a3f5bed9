"""Build a .blend with the project's synthetic characters, ready to morph:
the tabby walking and the hound galloping, each animated by a Mesh Cache
modifier (PC2 files beside the .blend), with their rig files beside it and
the scene's Morph settings filled in.

    blender -b --factory-startup --python examples/blender_synthetic_scene.py -- OUT.blend

Then morph it headless (see examples/blender_morph.py) or open it and press
Morph in the 3D view's sidebar (tab "Morph").
"""
import math
import pathlib
import sys

import bpy

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import addon  # noqa: E402
import seqmorph  # noqa: E402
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
    objects = {}
    for name, (gait, count) in FRAMES.items():
        character = synthetic.make_character(name)
        frames, _ = synthetic.animate(character, gait, count)
        seqmorph.io.write_pc2(out.parent / f"{name}.pc2", frames)
        seqmorph.save_rig(out.parent / f"{name}.json", character.rig)
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(character.vertices.tolist(), [], character.faces.tolist())
        obj = bpy.data.objects.new(name, mesh)
        obj.rotation_euler = (math.pi / 2, 0.0, 0.0)  # seqmorph's characters are y-up
        scene.collection.objects.link(obj)
        cache = obj.modifiers.new("gait", "MESH_CACHE")
        cache.cache_format = "PC2"
        cache.filepath = str(out.parent / f"{name}.pc2")  # made relative on saving
        cache.frame_start = 1
        objects[name] = obj
    settings = scene.seqmorph
    settings.source, settings.target = objects["tabby"], objects["hound"]
    settings.source_rig, settings.target_rig = "//tabby.json", "//hound.json"
    settings.source_start, settings.source_end = 1, FRAMES["tabby"][1]
    settings.target_start, settings.target_end = 1, FRAMES["hound"][1]
    scene.frame_start, scene.frame_end = 1, FRAMES["tabby"][1]
    bpy.ops.wm.save_as_mainfile(filepath=str(out), relative_remap=True)
    print(f"wrote {out}")


main()
