"""Runs inside `blender -b`: a PC2 file written by seqmorph plays back in
Blender's Mesh Cache modifier with the same positions, frame for frame."""
import pathlib
import sys

import bpy
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2]))

from seqmorph import io  # noqa: E402
from seqmorph.geometry.shapes import tube_surface  # noqa: E402


def evaluated_positions(obj):
    depsgraph = bpy.context.evaluated_depsgraph_get()
    mesh = obj.evaluated_get(depsgraph).to_mesh()
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    obj.evaluated_get(depsgraph).to_mesh_clear()
    return co.reshape(-1, 3)


def test_mesh_cache_plays_a_seqmorph_pc2(tmp_path):
    rest, faces = tube_surface(np.linspace(0, 1, 6), 0.2, 8, cap=0.1)
    frames = np.stack([rest * (1 + 0.1 * f) + [0, 0.05 * f, 0] for f in range(5)])
    io.write_pc2(tmp_path / "anim.pc2", frames)

    mesh = bpy.data.meshes.new("pc2 test")
    mesh.from_pydata(rest.tolist(), [], faces.tolist())
    obj = bpy.data.objects.new("pc2 test", mesh)
    bpy.context.scene.collection.objects.link(obj)
    modifier = obj.modifiers.new("cache", "MESH_CACHE")
    modifier.cache_format = "PC2"
    modifier.filepath = str(tmp_path / "anim.pc2")
    modifier.frame_start = 1.0  # scene frame 1 plays sample 0
    try:
        for f in range(5):
            bpy.context.scene.frame_set(f + 1)
            np.testing.assert_allclose(evaluated_positions(obj), frames[f], atol=1e-6)
    finally:
        bpy.data.objects.remove(obj)
        bpy.data.meshes.remove(mesh)
