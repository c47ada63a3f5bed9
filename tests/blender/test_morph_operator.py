"""Runs inside `blender -b`: the add-on's operators on a scene of the
synthetic characters, two of them armature-driven (the tabby walking, the
hound galloping), one animated by shape keys and one by a Mesh Cache
modifier. Every strategy through the operator equals seqmorph.morph on the
same frames; skeletons come from armatures (bones paired by a bone map),
vertex groups or rig files; a keyframed weight is sampled as a curve;
re-running replaces only the add-on's own result; bad input is reported and
leaves the scene as it was."""
import pathlib
import sys

import bpy
import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
sys.path[:0] = [str(REPO), str(REPO / "examples")]

import addon  # noqa: E402
import seqmorph  # noqa: E402
from blender_characters import (armature_character, mesh_cache_character,  # noqa: E402
                                shape_key_character)
from seqmorph import synthetic  # noqa: E402

CHARACTERS = {n: synthetic.make_character(n) for n in ("tabby", "hound")}
WALK, _ = synthetic.animate(CHARACTERS["tabby"], "walk", 12)
GALLOP, _ = synthetic.animate(CHARACTERS["hound"], "gallop", 10)
HOUND_WALK, _ = synthetic.animate(CHARACTERS["hound"], "walk", 10)
TABBY_GALLOP, _ = synthetic.animate(CHARACTERS["tabby"], "gallop", 12)

# The characters stand y up in Blender's z-up world here (blender_characters'
# default), so the armatures' rigs say z while the meshes stand along y: the
# RigWarning each morph gives is right, and not what these tests are about.
pytestmark = pytest.mark.filterwarnings("ignore::seqmorph.RigWarning")


@pytest.fixture
def scene(unsaved):
    # saved, so that results play PC2 files beside it (an unsaved file bakes them)
    bpy.ops.wm.save_as_mainfile(filepath=str(unsaved / "scene.blend"))
    return unsaved


@pytest.fixture
def unsaved(tmp_path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon.register()
    tabby, hound = CHARACTERS["tabby"], CHARACTERS["hound"]
    armature_character("tabby", tabby, "walk", 12)
    armature_character("hound", hound, "gallop", 10)
    shape_key_character("hound.keys", hound, HOUND_WALK)
    mesh_cache_character("tabby.cache", tabby, TABBY_GALLOP, tmp_path / "tabby-gallop.pc2")
    for name, character in CHARACTERS.items():
        seqmorph.save_rig(tmp_path / f"{name}.json", character.rig)
    settings = bpy.context.scene.seqmorph
    settings.source, settings.target = bpy.data.objects["tabby"], bpy.data.objects["hound"]
    settings.source_start, settings.source_end = 1, 12
    settings.target_start, settings.target_end = 1, 10
    yield tmp_path
    addon.unregister()


def evaluated(obj, frame):
    bpy.context.scene.frame_set(frame)
    shown = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = shown.to_mesh()
    co = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    shown.to_mesh_clear()
    return co.reshape(-1, 3)


def frames_of(obj, count):
    return np.stack([evaluated(obj, f) for f in range(1, count + 1)]).astype(np.float64)


def bone_rig(character):
    """The rig the add-on should make from the character's armature: its
    bones, each vertex owned by the bone its skinning weights favour."""
    bones = synthetic.character_bones(character)
    columns = [character.rig.index(b) for b in bones["names"]]
    weights = character.weights[:, columns]
    owners = np.where(weights.max(axis=1) > 1e-7, weights.argmax(axis=1), -1)
    return seqmorph.rig_from_bones(bones["names"], bones["parents"], bones["heads"],
                                   bones["tails"], bones["z_axes"], character.vertices,
                                   character.faces, owners=owners)


def the_result():
    ours = [o for o in bpy.data.objects if o.get(addon.helpers.RESULT_MARK)]
    assert len(ours) == 1
    return ours[0], seqmorph.io.read_pc2(bpy.path.abspath(
        ours[0].modifiers["seqmorph"].filepath)).frames


def cached_pair(source_rig, target_rig, source="tabby", target="hound", shapes=True):
    # The compatible mesh's fitting follows the last bits of its sums (they change with the
    # BLAS thread pool's start), so the reference reads the one the add-on cached.
    cache = pathlib.Path(bpy.path.abspath("//seqmorph-cache"))
    s, t = (addon.helpers.rest_mesh(bpy.data.objects[n]) for n in (source, target))
    return seqmorph.prepare(*s, source_rig, *t, target_rig, shapes=shapes, cache=cache)


def test_blender_plays_the_synthetic_gaits(scene):
    for name, truth in (("tabby", WALK), ("hound", GALLOP), ("hound.keys", HOUND_WALK),
                        ("tabby.cache", TABBY_GALLOP)):
        obj = bpy.data.objects[name]
        read = addon.helpers.evaluated_frames(bpy.context, {obj: (1, len(truth))})[obj]
        assert np.abs(read - truth).max() < 2e-5, name


def test_armature_skeletons_pair_bones_by_name_and_show_their_markers(scene):
    assert bpy.ops.seqmorph.fill_bone_map() == {"FINISHED"}
    settings = bpy.context.scene.seqmorph
    pairs = {p.source_bone: p.target_bone for p in settings.bone_map}
    assert len(pairs) == 19 and all(s == t for s, t in pairs.items())
    assert bpy.ops.seqmorph.show_markers() == {"FINISHED"}
    _, rigs = addon.skeletons.rest_pair(seqmorph, settings)
    for side, rig in zip(("source", "target"), rigs):
        obj = getattr(settings, side)
        # the bones as Blender holds them give the rig the synthetic bones give
        expected = bone_rig(CHARACTERS[obj.name])
        assert rig.names == expected.names and np.array_equal(rig.markers, expected.markers)
        collection = bpy.data.collections[f"{obj.name} markers"]
        assert len(collection.objects) == len(rig)
        shown = evaluated(obj, 5)
        bpy.context.view_layer.update()
        for name, marker in zip(rig.names, rig.markers):
            empty = bpy.data.objects[f"{obj.name}:{name}"]
            assert np.abs(np.array(empty.matrix_world.translation) - shown[marker]).max() < 1e-4
    assert bpy.ops.seqmorph.show_markers() == {"FINISHED"}  # replaced, not added
    assert len([c for c in bpy.data.collections if c.name.endswith("markers")]) == 2


@pytest.mark.parametrize("strategy", ["I", "II", "III", "IV"])
def test_every_strategy_on_armatures_equals_seqmorph(scene, strategy):
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.shape_weight, settings.motion_weight = strategy, 0.7, 0.4
    bystander = bpy.data.objects.new("tabby.morph", bpy.data.meshes.new("not ours"))
    bpy.context.scene.collection.objects.link(bystander)
    for _ in range(2):
        assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    assert bpy.data.objects["tabby.morph"] == bystander  # left alone, the first result replaced
    result, written = the_result()
    pair = cached_pair(bone_rig(CHARACTERS["tabby"]), bone_rig(CHARACTERS["hound"]),
                       shapes=strategy in ("II", "IV"))
    assert "cross-parameterization" not in pair.timings
    source, target = bpy.data.objects["tabby"], bpy.data.objects["hound"]
    expected = seqmorph.morph(pair, frames_of(source, 12), frames_of(target, 10),
                              strategy=strategy, shape_weight=0.7, motion_weight=0.4).frames
    assert written.shape == expected.shape
    assert len(result.data.vertices) == expected.shape[1]
    assert np.abs(written - expected).max() < 1e-4
    # the Mesh Cache plays it: scene frame 3 shows the morph's third frame
    assert np.abs(evaluated(result, 3) - expected[2]).max() < 1e-4


def test_refine_checkbox_refines_strategy_one(scene):
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.refine = "I", True
    try:
        assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    finally:
        settings.refine = False
    _, written = the_result()
    pair = cached_pair(bone_rig(CHARACTERS["tabby"]), bone_rig(CHARACTERS["hound"]), shapes=True)
    source = bpy.data.objects["tabby"]
    frames = frames_of(source, 12)
    expected = seqmorph.morph(pair, frames, strategy="I", refine=True).frames
    assert np.abs(written - expected).max() < 1e-4
    assert np.abs(expected - seqmorph.morph(pair, frames, strategy="I").frames).max() > 1e-4
    # the report says how faithfully the hound turns its joints as the tabby does
    fidelity = seqmorph.pose_fidelity(pair.source, frames, pair.target, expected)
    result, _ = the_result()
    assert f"within {fidelity.max:.1f} degrees ({fidelity.mean:.2f} on average)" in \
        addon.operators.describe(result)


def test_bones_without_a_pair_are_left_out(scene):
    # a whisker on the tabby's armature only (like fingers or facial bones on one rig)
    armature = bpy.data.objects["tabby.rig"]
    bpy.context.view_layer.objects.active = armature
    bpy.ops.object.mode_set(mode="EDIT")
    whisker = armature.data.edit_bones.new("whisker")
    head = armature.data.edit_bones["head"]
    whisker.head, whisker.tail, whisker.parent = head.tail, head.tail + (head.tail - head.head), head
    bpy.ops.object.mode_set(mode="OBJECT")
    # it holds a few of the head's vertices (a helper bone holding none is not even listed)
    tabby = CHARACTERS["tabby"]
    on_head = np.flatnonzero(tabby.weights.argmax(axis=1) == tabby.rig.index("head"))[:20]
    bpy.data.objects["tabby"].vertex_groups.new(name="whisker").add(on_head.tolist(), 1.0,
                                                                    "REPLACE")
    bpy.ops.seqmorph.fill_bone_map()
    found = {p.source_bone: (p.target_bone, p.found) for p in bpy.context.scene.seqmorph.bone_map}
    assert found["whisker"] == ("", "LEFT_OUT") and len(found) == 20
    assert all(how == "NAME" for bone, (_, how) in found.items() if bone != "whisker")
    bpy.context.scene.seqmorph.strategy = "I"
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    _, written = the_result()
    pair = cached_pair(bone_rig(CHARACTERS["tabby"]), bone_rig(CHARACTERS["hound"]),
                       shapes=False)
    expected = seqmorph.morph(pair, frames_of(bpy.data.objects["tabby"], 12), strategy="I")
    assert np.abs(written - expected.frames).max() < 1e-4


def test_shape_keys_mesh_caches_vertex_groups_and_rig_files(scene):
    folder = scene
    settings = bpy.context.scene.seqmorph
    keys, cache = bpy.data.objects["hound.keys"], bpy.data.objects["tabby.cache"]
    settings.source, settings.target = cache, keys
    settings.source_skeleton, settings.source_rig = "FILE", str(folder / "tabby.json")
    settings.target_skeleton = "VERTEX_GROUPS"
    for name, marker in zip(CHARACTERS["hound"].rig.names, CHARACTERS["hound"].rig.markers):
        keys.vertex_groups.new(name=name).add([int(marker)], 1.0, "REPLACE")
    settings.strategy, settings.motion_weight = "III", 0.5
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    _, written = the_result()
    pair = cached_pair(CHARACTERS["tabby"].rig, CHARACTERS["hound"].rig, "tabby.cache",
                       "hound.keys", shapes=False)
    expected = seqmorph.morph(pair, frames_of(cache, 12), frames_of(keys, 10), strategy="III",
                              motion_weight=0.5).frames
    assert np.abs(written - expected).max() < 1e-4
    # vertex groups on both: the tree is the standard quadruped's, the markers the groups'
    for name, marker in zip(CHARACTERS["tabby"].rig.names, CHARACTERS["tabby"].rig.markers):
        cache.vertex_groups.new(name=name).add([int(marker)], 1.0, "REPLACE")
    settings.source_skeleton = "VERTEX_GROUPS"
    _, rigs = addon.skeletons.rest_pair(seqmorph, settings)
    for rig, character in zip(rigs, (CHARACTERS["tabby"], CHARACTERS["hound"])):
        order = [character.rig.index(n) for n in rig.names]
        assert np.array_equal(rig.markers, character.rig.markers[order])
        seqmorph.check_same_tree(rig, character.rig)


def test_a_keyframed_weight_is_sampled_per_frame(scene):
    settings = bpy.context.scene.seqmorph
    settings.strategy = "III"
    for frame, weight in ((1, 0.0), (12, 1.0)):  # a curve: 0 at the start, 1 at the end
        settings.motion_weight = weight
        settings.keyframe_insert("motion_weight", frame=frame)
    curve, = addon.helpers.animation_curves(bpy.context.scene)
    assert curve.data_path == "seqmorph.motion_weight"
    for key in curve.keyframe_points:
        key.interpolation = "LINEAR"
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    _, written = the_result()
    pair = cached_pair(bone_rig(CHARACTERS["tabby"]), bone_rig(CHARACTERS["hound"]),
                       shapes=False)
    ramp = [((f - 1) / 11, (f - 1) / 11) for f in range(1, 13)]
    expected = seqmorph.morph(pair, frames_of(bpy.data.objects["tabby"], 12),
                              frames_of(bpy.data.objects["hound"], 10), strategy="III",
                              motion_weight=ramp).frames
    assert np.abs(written - expected).max() < 1e-4


def test_the_morph_can_be_baked_into_shape_keys(scene):
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.motion_weight, settings.bake_shape_keys = "III", 0.3, True
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    result = bpy.data.objects["tabby.morph"]
    assert "seqmorph" not in result.modifiers
    pair = cached_pair(bone_rig(CHARACTERS["tabby"]), bone_rig(CHARACTERS["hound"]),
                       shapes=False)
    expected = seqmorph.morph(pair, frames_of(bpy.data.objects["tabby"], 12),
                              frames_of(bpy.data.objects["hound"], 10), strategy="III",
                              motion_weight=0.3).frames
    assert len(result.data.shape_keys.key_blocks) == len(expected)
    for frame in (1, 4, len(expected)):
        assert np.abs(evaluated(result, frame) - expected[frame - 1]).max() < 1e-4


def scene_state():
    written = pathlib.Path(bpy.path.abspath("//")).glob("*.pc2")
    return (sorted(o.name for o in bpy.data.objects), sorted(m.name for m in bpy.data.meshes),
            sorted(c.name for c in bpy.data.collections),
            sorted((p.name, p.stat().st_mtime_ns) for p in written))


def refused(match):
    """The operator refuses (in background mode an error report reaches the
    caller as RuntimeError) and the scene keeps what it had."""
    before = scene_state()
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.seqmorph.morph()
    assert scene_state() == before


def test_bad_input_is_reported_and_leaves_the_scene_unchanged(scene):
    folder = scene
    settings = bpy.context.scene.seqmorph
    settings.strategy = "III"
    # no animation
    still = bpy.data.objects.new("still", bpy.data.objects["tabby.cache"].data.copy())
    bpy.context.scene.collection.objects.link(still)
    for side, obj, rig in (("source", still, "tabby"), ("target", bpy.data.objects["hound"],
                                                       "hound")):
        setattr(settings, side, obj)
        setattr(settings, f"{side}_skeleton", "FILE")
        setattr(settings, f"{side}_rig", str(folder / f"{rig}.json"))
    refused("still: does not move over frames 1-12")
    # a vertex count that changes over the frame range
    changing = bpy.data.objects.new("changing", still.data.copy())
    bpy.context.scene.collection.objects.link(changing)
    decimate = changing.modifiers.new("decimate", "DECIMATE")
    for frame, ratio in ((1, 1.0), (6, 0.5)):
        decimate.ratio = ratio
        decimate.keyframe_insert("ratio", frame=frame)
    settings.source = changing
    refused("changing: has .* vertices at frame .*one vertex count")
    # bones that do not match: the target's legs paired the wrong way round
    settings.source, settings.source_skeleton = bpy.data.objects["tabby"], "ARMATURE"
    settings.target_skeleton = "ARMATURE"
    bpy.ops.seqmorph.fill_bone_map()
    for pair in settings.bone_map:
        if pair.source_bone in ("knee_l", "knee_r"):
            pair.target_bone = {"knee_l": "knee_r", "knee_r": "knee_l"}[pair.source_bone]
    refused("knee")
    settings.bone_map[0].target_bone = "no such bone"
    refused("no deform bone 'no such bone'")
    # an armature skeleton for an object no armature deforms
    settings.target = bpy.data.objects["hound.keys"]
    refused("hound.keys: no armature deforms it")
    # a rig file that does not fit the mesh, and the same object twice
    settings.target, settings.target_skeleton = bpy.data.objects["hound"], "FILE"
    settings.target_rig = str(folder / "tabby.json")
    refused("marker")
    settings.target = settings.source
    refused("two objects")


def test_blender_mistakes_are_explained_in_blender_terms(scene):
    """An armature chosen as the object, animation left in muted NLA tracks
    (the glTF importer's default), a range past the animation, a result
    longer than the scene."""
    settings = bpy.context.scene.seqmorph
    settings.strategy = "I"
    rig = bpy.data.objects["tabby.rig"]
    settings.source = rig
    refused("source tabby.rig: is an armature, not a mesh; choose the mesh it deforms .tabby.")
    with pytest.raises(RuntimeError, match="is an armature, not a mesh"):
        bpy.ops.seqmorph.show_markers()
    settings.source = bpy.data.objects["tabby"]
    # a range of two million frames is refused before a frame is read
    settings.source_end = 2_000_000
    refused("tabby: frames 1-2000000 of .* vertices needs .* GB, more than the .* choose a "
            "shorter frame range")
    settings.source_end = 12
    # the walk pushed down into a muted NLA track, no active action
    action = rig.animation_data.action
    track = rig.animation_data.nla_tracks.new()
    track.name = "Walk"
    track.strips.new("Walk", 1, action)
    track.mute = True
    rig.animation_data.action = None
    refused("tabby: does not move over frames 1-12; its animation is in muted NLA tracks "
            ".*Walk.*unmute one in the NLA editor")
    rig.animation_data.nla_tracks.remove(track)  # the other way out: the action made active
    rig.animation_data.action = action
    # a range past the walk's 12 frames, in a scene 5 frames long
    settings.source_end = 20
    scene_ = bpy.context.scene
    scene_.frame_start, scene_.frame_end = 1, 5
    result, notes = addon.operators.run_morph(bpy.context)
    assert any("frames 13-20 hold its last pose: its animation ends at frame 12" in n
               for n in notes), notes
    assert any("end frame moved from 5 to 20" in n for n in notes), notes
    assert scene_.frame_end == 20
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}


def test_a_cache_folder_that_cannot_be_made_only_warns(scene):
    """Beside a .blend whose folder holds a file named like the cache, the
    cache cannot be written: the morph still bakes, with a note."""
    folder = scene / "shot"
    folder.mkdir()
    bpy.ops.wm.save_as_mainfile(filepath=str(folder / "shot.blend"))
    (folder / "seqmorph-cache").write_text("not a folder")
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.bake_shape_keys = "I", True
    result, notes = addon.operators.run_morph(bpy.context)
    assert any("not written" in note and "going on without caching" in note for note in notes)
    assert len(result.data.shape_keys.key_blocks) == 12


def test_live_reweighting_rewrites_the_result_from_the_kept_morph(scene):
    """After one Morph, a new weight (a value, or keyframes) gives what a new
    Morph would, without reading Blender's data again."""
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.shape_weight, settings.motion_weight = "IV", 0.2, 0.3
    assert settings.live and bpy.ops.seqmorph.morph() == {"FINISHED"}
    pair = cached_pair(bone_rig(CHARACTERS["tabby"]), bone_rig(CHARACTERS["hound"]))
    frames = frames_of(bpy.data.objects["tabby"], 12), frames_of(bpy.data.objects["hound"], 10)
    read = addon.helpers.evaluated_frames
    try:
        addon.helpers.evaluated_frames = None  # Live must not read the scene again
        settings.shape_weight = 0.9
        _, written = the_result()
        expected = seqmorph.morph(pair, *frames, strategy="IV", shape_weight=0.9,
                                  motion_weight=0.3).frames
        assert written.shape == expected.shape and np.abs(written - expected).max() < 1e-4
        # keyframes: the motion weight ramps; a depsgraph update notices
        for frame, weight in ((1, 0.0), (12, 1.0)):
            settings.motion_weight = weight
            bpy.context.scene.keyframe_insert("seqmorph.motion_weight", frame=frame)
        bpy.context.view_layer.update()
        _, written = the_result()
    finally:
        addon.helpers.evaluated_frames = read
    curve = addon.helpers.weight_curve(bpy.context.scene, "motion_weight", 1, 12)
    expected = seqmorph.morph(pair, *frames, strategy="IV", shape_weight=0.9,
                              motion_weight=curve).frames
    assert written.shape == expected.shape and np.abs(written - expected).max() < 1e-4
    # switched off, a change waits for Morph
    settings.live = False
    settings.shape_weight = 0.1
    assert np.array_equal(the_result()[1], written)
    # switched on again, the next refresh morphs and says how long it took
    settings.live = True
    seconds = addon.live.refresh(bpy.context.scene)
    assert 0 < seconds < 60
    assert not np.array_equal(the_result()[1], written)


def test_an_unsaved_file_keeps_its_result_in_shape_keys_through_a_save(unsaved):
    """A PC2 in Blender's temporary folder is deleted when Blender quits,
    and the saved file played nothing: a Morph in a file never saved holds
    its frames as shape keys, which the save keeps."""
    settings = bpy.context.scene.seqmorph
    settings.strategy = "I"
    result, notes = addon.operators.run_morph(bpy.context)
    assert "seqmorph" not in result.modifiers
    assert any("not saved yet" in note and "shape keys" in note for note in notes), notes
    played = [evaluated(result, frame) for frame in (1, 6, 12)]
    assert np.ptp(played[1] - played[0]) > 0  # it moves
    path = unsaved / "later.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    bpy.ops.wm.open_mainfile(filepath=str(path))
    reopened = bpy.data.objects["tabby.morph"]
    for frame, before in zip((1, 6, 12), played):
        assert np.abs(evaluated(reopened, frame) - before).max() < 1e-6


def test_the_result_plays_from_the_start_of_the_source_range(scene):
    """With the source's range 5-12 of a scene 1-12, the result's first
    frame shows at scene frame 5 (it played from the scene's start, out of
    step with the source and with keyframed weights)."""
    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.source_start = "I", 5
    bpy.context.scene.frame_end = 12
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    result, written = the_result()
    assert len(written) == 8
    assert result.modifiers["seqmorph"].frame_start == 5
    for frame in (5, 9, 12):
        assert np.abs(evaluated(result, frame) - written[frame - 5]).max() < 1e-5
    assert bpy.context.scene.frame_end == 12  # 5 + 8 - 1: nothing to extend
    settings.bake_shape_keys = True
    result, _ = addon.operators.run_morph(bpy.context)
    for frame in (5, 12):
        assert np.abs(evaluated(result, frame) - written[frame - 5]).max() < 1e-5


def test_the_result_does_not_depend_on_the_current_frame(scene):
    """The tabby and the hound, each with its armature, turn as a whole
    (characters turned by their objects' animation): each one's rest is
    placed as it stands at its own start frame, wherever the playhead is
    when Morph is pressed (read at the current frame, the results at frames
    1 and 12 differed by the turn). The hound, whose range starts at frame
    3, stands there as it stood unanimated, so the result is the one made
    before it was animated. The playhead is left where it was, subframe
    too."""
    def turn(name, keys):
        character = bpy.data.objects[name]
        for obj in (character, character.find_armature()):
            obj.rotation_mode = "XYZ"
            unturned = obj.rotation_euler[2]
            for frame, degrees in keys:
                obj.rotation_euler[2] = unturned + np.radians(degrees)
                obj.keyframe_insert("rotation_euler", index=2, frame=frame)

    settings = bpy.context.scene.seqmorph
    settings.strategy, settings.target_start = "I", 3
    turn("tabby", ((1, 0.0), (12, 90.0)))
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}
    before = the_result()[1]
    turn("hound", ((1, 30.0), (3, 0.0), (12, 90.0)))
    for current, subframe in ((1, 0.0), (12, 0.0), (7, 0.25)):
        bpy.context.scene.frame_set(current, subframe=subframe)
        assert bpy.ops.seqmorph.morph() == {"FINISHED"}
        scene_ = bpy.context.scene
        assert (scene_.frame_current, scene_.frame_subframe) == (current, subframe)
        size = np.linalg.norm(np.ptp(before[0], axis=0))
        assert np.abs(the_result()[1] - before).max() < 1e-4 * size, current


def test_a_modifier_that_changes_the_vertex_count_is_named(scene):
    settings = bpy.context.scene.seqmorph
    settings.strategy = "I"
    tabby = bpy.data.objects["tabby"]
    tabby.modifiers.new("Triangulate", "TRIANGULATE")  # keeps the count: not named
    tabby.modifiers.new("Smooth it", "SUBSURF")
    refused("tabby: has .* vertices at frame 1, .* at rest; seqmorph needs one vertex count: "
            "its modifier \"Smooth it\" changes the vertex count; turn it off in the viewport")
    tabby.modifiers.new("Mirror", "MIRROR")
    refused("its modifiers \"Smooth it\", \"Mirror\" change the vertex count; turn them off")
    tabby.modifiers["Smooth it"].show_viewport = False
    tabby.modifiers["Mirror"].show_viewport = False
    assert bpy.ops.seqmorph.morph() == {"FINISHED"}


def test_a_rig_file_against_an_armature_says_how_the_armature_names_its_joints(scene):
    settings = bpy.context.scene.seqmorph
    settings.strategy = "I"
    settings.source_skeleton, settings.source_rig = "FILE", str(scene / "tabby.json")
    settings.target_skeleton = "ARMATURE"
    refused(r"missing from the other rig \(source: the rig file, target: the armature\)\. The "
            r"target's armature names its joints after its bones, .* as NAME_end")
