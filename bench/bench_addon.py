"""Figures for the Blender add-on (printed; timing is never pass/fail). Runs
inside Blender:

    blender -b --factory-startup --python bench/bench_addon.py

Reading 48 evaluated frames of a 10,000-vertex animated object (a Mesh
Cache modifier playing a PC2), and the add-on's overhead over seqmorph
alone for the same morph (Strategy III on the synthetic pair): reading the
frames and writing and hooking up the result, against the morph itself.
"""
import pathlib
import sys
import tempfile
import time

import bpy
import numpy as np

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import addon  # noqa: E402
import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402
from seqmorph.shapes import tube_surface  # noqa: E402


def cached_object(name, vertices, faces, frames, folder):
    seqmorph.io.write_pc2(folder / f"{name}.pc2", frames)
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(vertices.tolist(), [], faces.tolist())
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    modifier = obj.modifiers.new("anim", "MESH_CACHE")
    modifier.cache_format, modifier.filepath, modifier.frame_start = "PC2", str(
        folder / f"{name}.pc2"), 1
    return obj


def main() -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    folder = pathlib.Path(tempfile.mkdtemp(prefix="seqmorph-bench-"))
    rest, faces = tube_surface(np.linspace(0, 1, 157), 0.2, 64, cap=0.05)
    frames = np.stack([rest + [0.01 * f, 0, 0] for f in range(48)])
    tube = cached_object("tube", rest, faces, frames, folder)
    start = time.perf_counter()
    addon.helpers.evaluated_frames(bpy.context, tube, 1, 48)
    print(f"reading 48 frames of a {len(rest)}-vertex Mesh Cache object: "
          f"{(time.perf_counter() - start) * 1000:.0f} ms")

    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    walk, _ = synthetic.animate(tabby, "walk", 48)
    gallop, _ = synthetic.animate(hound, "gallop", 32)
    source = cached_object("tabby", tabby.vertices, tabby.faces, walk, folder)
    target = cached_object("hound", hound.vertices, hound.faces, gallop, folder)
    for name, c in (("tabby", tabby), ("hound", hound)):
        seqmorph.save_rig(folder / f"{name}.json", c.rig)
    settings = bpy.context.scene.seqmorph
    settings.source, settings.target, settings.strategy = source, target, "III"
    settings.source_rig, settings.target_rig = str(folder / "tabby.json"), str(folder / "hound.json")
    settings.source_start, settings.source_end = 1, 48
    settings.target_start, settings.target_end = 1, 32
    start = time.perf_counter()
    addon.operators.run_morph(bpy.context, pc2_path=str(folder / "out.pc2"))
    through_addon = time.perf_counter() - start
    a, b = (seqmorph.io.read_pc2(folder / f"{n}.pc2").frames for n in ("tabby", "hound"))
    start = time.perf_counter()
    pair = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices, hound.faces,
                            hound.rig, shapes=False)
    seqmorph.morph(pair, a, b, strategy="III")
    alone = time.perf_counter() - start
    print(f"Strategy III, 48 + 32 frames: through the add-on {through_addon * 1000:.0f} ms, "
          f"seqmorph alone {alone * 1000:.0f} ms, the add-on's reading and writing "
          f"{(through_addon - alone) * 1000:.0f} ms")


main()
