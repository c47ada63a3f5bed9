"""Runs inside `blender -b`: armatures as users bring them. Characters
rigged Mixamo-style (`mixamorig:Hips`, `mixamorig:LeftUpLeg` ...),
Rigify-style (`DEF-spine.001`, `DEF-thigh.L` ...) and game-style
(`b_Hip_01` ...), with a root bone at the ground, chains cut into more
bones, bones rolled at random, skinned by Blender's automatic weights,
facing -Y or +X at scales 0.01 and 100, and one exported to glTF and
imported back with the importer's defaults (every triangle corner its own
vertex, the animation in an NLA track). Fill, then Morph with Armature
skeletons and no other step, must give clean results for I-IV: finite,
at most 0.5 % of edges stretched past 2x or below 0.5x, and standing where
they should (II-IV where the source stands, I where the target does)."""
import math
import pathlib
import sys

import bpy
import numpy as np
import pytest
from mathutils import Matrix

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path[:0] = [str(REPO), str(REPO / "examples")]

import addon  # noqa: E402
from blender_characters import armature_character  # noqa: E402
from seqmorph import synthetic  # noqa: E402

def mixamo(joint: str) -> str:
    return synthetic.styled_bone_name(joint, "mixamo")


def rigify(joint: str) -> str:
    return synthetic.styled_bone_name(joint, "rigify")


def game(joint: str) -> str:
    return synthetic.styled_bone_name(joint, "game")


def placed(degrees: float, scale: float) -> Matrix:
    """Standing z up, turned about z, scaled: synthetic characters face +x."""
    return (Matrix.Rotation(math.radians(degrees), 4, "Z") @ Matrix.Scale(scale, 4) @
            Matrix.Rotation(math.pi / 2, 4, "X"))


def centre(obj, frame: int) -> tuple[np.ndarray, float]:
    """The centre of the object's box at `frame`, in world space, and its
    diagonal."""
    world = addon.helpers.evaluated_frames(bpy.context, {obj: (frame, frame)})[obj][0]
    return (world.min(0) + world.max(0)) / 2, float(np.linalg.norm(np.ptp(world, axis=0)))


def gltf_round_trip(obj, folder: pathlib.Path):
    """`obj` and its armature exported to glTF and imported back with the
    importer's defaults; returns the imported mesh object."""
    np.bool = np.bool_  # Debian's Blender 3.4 glTF importer needs it (a packaging bug)
    armature = obj.find_armature()
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    armature.select_set(True)
    path = str(folder / "character.glb")
    bpy.ops.export_scene.gltf(filepath=path, use_selection=True)
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=path)
    # newer importers also bring an icosphere for the bones' display shape: the skinned mesh
    return max((o for o in set(bpy.data.objects) - before
                if o.type == "MESH" and o.find_armature() is not None),
               key=lambda o: len(o.data.vertices))


@pytest.fixture
def scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    yield bpy.context.scene
    addon.unregister()


def morph_all(scene, source, target, spans):
    settings = scene.seqmorph
    settings.source, settings.target = source, target
    settings.source_skeleton = settings.target_skeleton = "ARMATURE"
    (settings.source_start, settings.source_end), (settings.target_start,
                                                   settings.target_end) = spans
    assert bpy.ops.seqmorph.fill_bone_map() == {"FINISHED"}
    pairs = {p.source_bone: p.target_bone for p in settings.bone_map if p.target_bone}
    source_at, source_size = centre(source, 1)
    target_at, _ = centre(target, 1)
    for strategy in ("I", "II", "III", "IV"):
        settings.strategy, settings.shape_weight, settings.motion_weight = strategy, 0.6, 0.5
        result, notes = addon.operators.run_morph(bpy.context)
        frames = addon.helpers.evaluated_frames(bpy.context, {result: (1, 8)})[result]
        assert np.isfinite(frames).all()
        stretched = result[addon.operators.QUALITY_MARK]
        assert stretched <= 0.005, (strategy, stretched, notes)
        at, _ = centre(result, 1)
        home = target_at if strategy == "I" else source_at
        assert np.linalg.norm(at - home) < 0.5 * source_size, (strategy, at, home)
    return pairs


def test_mixamo_source_and_a_game_style_target_facing_another_way_at_another_scale(scene):
    """The game-style hound faces -Y at scale 100, with a root bone at the
    ground, knees and spine cut in two, random rolls and automatic weights."""
    tabby = armature_character("tabby", synthetic.make_character("tabby"), "walk", 12,
                               placed(0, 1.0), bone_name=mixamo, auto_weights=True)
    hound = armature_character("hound", synthetic.make_character("hound"), "gallop", 10,
                               placed(-90, 100.0), bone_name=game, split=("knee_l", "knee_r",
                                                                           "spine"),
                               ground_root="b_Root_00", roll_seed=7, auto_weights=True)
    pairs = morph_all(scene, tabby, hound, ((1, 12), (1, 10)))
    joints = [b["names"] for b in [synthetic.character_bones(synthetic.make_character("tabby"))]][0]
    assert pairs == {mixamo(j): game(j) for j in joints}


def test_rigify_source_and_a_gltf_round_tripped_target(scene, tmp_path):
    """The tabby goes out to glTF and comes back as the importer makes it:
    unwelded corners, `_rootJoint`-style bones, its walk in an NLA track."""
    hound = armature_character("hound", synthetic.make_character("hound"), "gallop", 10,
                               placed(0, 0.01), bone_name=rigify, roll_seed=3)
    tabby = armature_character("tabby", synthetic.make_character("tabby"), "walk", 12,
                               placed(90, 1.0), bone_name=game, ground_root="_rootJoint")
    imported = gltf_round_trip(tabby, tmp_path)
    for obj in (tabby, tabby.find_armature()):
        bpy.data.objects.remove(obj)
    assert len(imported.data.vertices) > len(synthetic.make_character("tabby").vertices)
    track = next(iter(imported.find_armature().animation_data.nla_tracks), None)
    if track is not None:  # the importer's default: the action pushed down, and muted
        track.mute = False
        imported.find_armature().animation_data.action = track.strips[0].action
    morph_all(scene, hound, imported, ((1, 10), (1, 12)))
