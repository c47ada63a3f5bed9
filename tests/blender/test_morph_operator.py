"""Runs inside `blender -b`: two objects animated by Mesh Cache modifiers
(the synthetic tabby walking, the hound galloping) are morphed by the
add-on's operator; the result object plays a PC2 equal to seqmorph.morph's
output, a keyframed weight is sampled as a curve, re-running replaces only
its own result, and bad settings are reported, not raised."""
import pathlib
import sys

import bpy
import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO))

import addon  # noqa: E402
import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402


def animated_object(name, character, frames, folder):
    seqmorph.io.write_pc2(folder / f"{name}.pc2", frames)
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(character.vertices.tolist(), [], character.faces.tolist())
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    cache = obj.modifiers.new("anim", "MESH_CACHE")
    cache.cache_format = "PC2"
    cache.filepath = str(folder / f"{name}.pc2")
    cache.frame_start = 1
    seqmorph.save_rig(folder / f"{name}.json", character.rig)
    return obj


@pytest.fixture
def scene(tmp_path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    walk, _ = synthetic.animate(tabby, "walk", 12)
    gallop, _ = synthetic.animate(hound, "gallop", 10)
    source = animated_object("tabby", tabby, walk, tmp_path)
    target = animated_object("hound", hound, gallop, tmp_path)
    settings = bpy.context.scene.seqmorph
    settings.source, settings.target = source, target
    settings.source_rig, settings.target_rig = str(tmp_path / "tabby.json"), str(tmp_path / "hound.json")
    settings.source_start, settings.source_end = 1, 12
    settings.target_start, settings.target_end = 1, 10
    yield tabby, hound, walk, gallop, tmp_path
    addon.unregister()


def test_the_operator_writes_and_plays_the_morph(scene):
    tabby, hound, walk, gallop, folder = scene
    settings = bpy.context.scene.seqmorph
    settings.strategy = "III"
    for frame, weight in ((1, 0.0), (12, 1.0)):  # a curve: 0 at the start, 1 at the end
        settings.motion_weight = weight
        settings.keyframe_insert("motion_weight", frame=frame)
    curve = bpy.context.scene.animation_data.action.fcurves.find("seqmorph.motion_weight")
    for key in curve.keyframe_points:
        key.interpolation = "LINEAR"
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    result = bpy.data.objects["tabby.morph"]
    modifier = result.modifiers["seqmorph"]
    written = seqmorph.io.read_pc2(bpy.path.abspath(modifier.filepath)).frames
    # The same morph straight from seqmorph, on what Blender holds: meshes and PC2 frames
    # in float32 (discrete choices, such as the time warp's, may follow the last bits).
    source_rest, source_faces = addon.helpers.rest_mesh(bpy.data.objects["tabby"])
    target_rest, target_faces = addon.helpers.rest_mesh(bpy.data.objects["hound"])
    assert np.abs(source_rest - tabby.vertices).max() < 1e-6
    pair = seqmorph.prepare(source_rest, source_faces, tabby.rig, target_rest, target_faces,
                            hound.rig, shapes=False)
    ramp = [((f - 1) / 11, (f - 1) / 11) for f in range(1, 13)]
    walk, gallop = (seqmorph.io.read_pc2(folder / f"{n}.pc2").frames for n in ("tabby", "hound"))
    expected = seqmorph.morph(pair, walk, gallop, strategy="III", motion_weight=ramp).frames
    assert written.shape == expected.shape
    assert np.abs(written - expected).max() < 1e-4
    # the Mesh Cache plays it: frame 3 of the scene shows the morph's third frame
    bpy.context.scene.frame_set(3)
    evaluated = result.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    shown = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", shown)
    evaluated.to_mesh_clear()
    assert np.abs(shown.reshape(-1, 3) - expected[2]).max() < 1e-4


def test_every_strategy_equals_seqmorph_and_replaces_only_its_own_result(scene):
    tabby, hound, walk, gallop, folder = scene
    settings = bpy.context.scene.seqmorph
    settings.shape_weight = 0.7
    bystander = bpy.data.objects.new("tabby.morph", bpy.data.meshes.new("not ours"))
    bpy.context.scene.collection.objects.link(bystander)
    source_rest, source_faces = addon.helpers.rest_mesh(bpy.data.objects["tabby"])
    target_rest, target_faces = addon.helpers.rest_mesh(bpy.data.objects["hound"])
    walk, gallop = (seqmorph.io.read_pc2(folder / f"{n}.pc2").frames for n in ("tabby", "hound"))
    for strategy in ("I", "II", "IV"):
        settings.strategy = strategy
        assert bpy.ops.seqmorph.morph() == {"FINISHED"}
        assert bpy.data.objects["tabby.morph"] == bystander       # left alone
        ours = [o for o in bpy.data.objects if o.get(addon.helpers.RESULT_MARK)]
        assert len(ours) == 1 and ours[0].name != "tabby.morph"  # the previous one replaced
        written = seqmorph.io.read_pc2(
            bpy.path.abspath(ours[0].modifiers["seqmorph"].filepath)).frames
        # The compatible mesh's fitting follows the last bits of its sums (they change with
        # the BLAS thread pool's start), so the reference reads the one the add-on cached.
        cache = pathlib.Path(bpy.app.tempdir or "/tmp") / "seqmorph-cache"
        pair = seqmorph.prepare(source_rest, source_faces, tabby.rig, target_rest, target_faces,
                                hound.rig, shapes=strategy != "I", cache=cache)
        assert "cross-parameterization" not in pair.timings
        expected = seqmorph.morph(pair, walk, gallop, strategy=strategy, shape_weight=0.7)
        assert written.shape == expected.frames.shape
        assert np.abs(written - expected.frames).max() < 1e-4
        assert len(ours[0].data.vertices) == expected.frames.shape[1]


def test_bad_settings_are_reported_and_nothing_is_made(scene):
    # In background mode an operator's error report reaches the caller as RuntimeError.
    settings = bpy.context.scene.seqmorph
    settings.target_rig = ""
    with pytest.raises(RuntimeError, match="target rig"):
        bpy.ops.seqmorph.morph()
    settings.target_rig = settings.source_rig  # the tabby's rig on the hound: bad markers
    with pytest.raises(RuntimeError, match="marker"):
        bpy.ops.seqmorph.morph()
    settings.target = settings.source
    with pytest.raises(RuntimeError, match="two objects"):
        bpy.ops.seqmorph.morph()
    assert "tabby.morph" not in bpy.data.objects


def test_the_morph_can_be_baked_into_shape_keys(scene):
    tabby, hound, walk, gallop, folder = scene
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.motion_weight, settings.bake_shape_keys = "III", 0.3, True
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    result = bpy.data.objects["tabby.morph"]
    assert "seqmorph" not in result.modifiers
    source_rest, source_faces = addon.helpers.rest_mesh(bpy.data.objects["tabby"])
    target_rest, target_faces = addon.helpers.rest_mesh(bpy.data.objects["hound"])
    pair = seqmorph.prepare(source_rest, source_faces, tabby.rig, target_rest, target_faces,
                            hound.rig, shapes=False)
    walk, gallop = (seqmorph.io.read_pc2(folder / f"{n}.pc2").frames for n in ("tabby", "hound"))
    expected = seqmorph.morph(pair, walk, gallop, strategy="III", motion_weight=0.3).frames
    assert len(result.data.shape_keys.key_blocks) == len(expected)
    for frame in (1, 4, len(expected)):
        bpy.context.scene.frame_set(frame)
        evaluated = result.evaluated_get(bpy.context.evaluated_depsgraph_get())
        mesh = evaluated.to_mesh()
        shown = np.empty(3 * len(mesh.vertices), dtype=np.float32)
        mesh.vertices.foreach_get("co", shown)
        evaluated.to_mesh_clear()
        assert np.abs(shown.reshape(-1, 3) - expected[frame - 1]).max() < 1e-4
