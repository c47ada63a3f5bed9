# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender data to and from numpy for seqmorph: rest meshes, evaluated
frames, weight curves sampled from keyframes, the result object. No
geometry is computed here."""
import contextlib

import bpy
import numpy as np

RESULT_MARK = "seqmorph_result"  # on objects this add-on made: the name they were made for
MARKERS_MARK = "seqmorph_markers"  # on marker collections it made: the object they mark
MARKER_JOINT = "seqmorph_joint"  # on a marker empty: its joint


def _world(obj, local: np.ndarray) -> np.ndarray:
    matrix = np.array(obj.matrix_world)
    return local @ matrix[:3, :3].T + matrix[:3, 3]


def rest_mesh(obj) -> tuple[np.ndarray, np.ndarray]:
    """The object's own mesh (no modifiers), in world space, triangulated:
    vertices (n, 3) float64, faces (m, 3) int32."""
    mesh = obj.data
    local = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    mesh.vertices.foreach_get("co", local)
    mesh.calc_loop_triangles()
    faces = np.empty(3 * len(mesh.loop_triangles), dtype=np.int32)
    mesh.loop_triangles.foreach_get("vertices", faces)
    return _world(obj, local.reshape(-1, 3).astype(np.float64)), faces.reshape(-1, 3)


def check_objects(settings) -> None:
    """ValueError unless the settings name two different mesh objects."""
    if settings.source is None or settings.target is None:
        raise ValueError("choose a source and a target object")
    if settings.source == settings.target:
        raise ValueError("the source and the target must be two objects")
    for side in ("source", "target"):
        obj = getattr(settings, side)
        if obj.type != "MESH":
            meshes = [o.name for o in bpy.data.objects
                      if o.type == "MESH" and o.find_armature() == obj]
            hint = (f"choose the mesh it deforms ({', '.join(meshes[:3])})" if meshes
                    else "choose a mesh object")
            raise ValueError(f"{side} {obj.name}: is {'an' if obj.type[0] in 'AEIOU' else 'a'} "
                             f"{obj.type.lower()}, not a mesh; {hint}")


def _animated(id_data) -> list:
    """What animates `id_data`: its active action and its NLA tracks, as
    (what, frame range, muted) triples."""
    animation = getattr(id_data, "animation_data", None)
    if animation is None:
        return []
    found = []
    if animation.action is not None:
        found.append((f"action {animation.action.name}", tuple(animation.action.frame_range),
                      False))
    for track in animation.nla_tracks:
        for strip in track.strips:
            found.append((f"NLA track {track.name} (strip {strip.name})",
                          (strip.frame_start, strip.frame_end), track.mute or strip.mute))
    return found


def animation_sources(obj) -> list:
    """What animates `obj`'s mesh: (what, frame range, muted) for the
    object, its shape keys and the armature deforming it."""
    armature = obj.find_armature()
    owners = [obj, obj.data.shape_keys] + ([armature] if armature is not None else [])
    return [(f"{owner.name}: {what}", span, muted)
            for owner in owners if owner is not None for what, span, muted in _animated(owner)]


def why_still(obj, start: int, end: int) -> str:
    """What to do about `obj` not moving over start..end, in Blender terms."""
    sources = animation_sources(obj)
    muted = [what for what, _, is_muted in sources if is_muted]
    playing = [(what, span) for what, span, is_muted in sources if not is_muted]
    if muted and not playing:
        return (f"its animation is in muted NLA tracks ({'; '.join(muted[:3])}): unmute one in "
                "the NLA editor (the importer mutes them), or make its action the active one")
    if playing:
        spans = "; ".join(f"{what} plays frames {a:.0f}-{b:.0f}" for what, (a, b) in playing[:3])
        return f"{spans}: choose a frame range inside it"
    return "animate it (armature, shape keys, a mesh cache) or choose its frame range"


def past_animation(obj, start: int, end: int) -> str | None:
    """A note when start..end runs past everything animating `obj` (the
    frames after it hold its last pose), else None."""
    spans = [span for _, span, muted in animation_sources(obj) if not muted]
    if not spans:
        return None
    last = max(b for _, b in spans)
    if end <= last + 0.5:
        return None
    return (f"{obj.name}: frames {int(last) + 1}-{end} hold its last pose: its animation ends at "
            f"frame {last:.0f}")


def rest_frame(settings, side: str) -> int:
    """The frame at which `side`'s rest mesh and armature are placed: its
    Start frame. An object animated as a whole (turned, walking forward)
    stands elsewhere at each frame: read at the current frame, the result
    depended on where the playhead was when Morph was pressed."""
    return getattr(settings, f"{side}_start")


@contextlib.contextmanager
def kept_playhead(scene):
    """The scene's current frame and subframe restored after the block, in
    which the scene is evaluated at other frames (scene.frame_set: a
    property set since, a key just inserted, is in an object's matrix only
    once the scene is evaluated)."""
    current, subframe = scene.frame_current, scene.frame_subframe
    try:
        yield
    finally:
        scene.frame_set(current, subframe=subframe)


def evaluated_frames(context, ranges: dict) -> dict:
    """Each object of `ranges` (object -> (start, end)) as Blender evaluates
    it (armature, shape keys, mesh caches...) at its frames start..end, in
    world space: object -> (F, n, 3). Each scene frame is evaluated once for
    all the objects that need it. Refuses an object whose vertex count
    changes over its range. Restores the current frame."""
    from seqmorph._memory import check_fits

    for obj, (start, end) in ranges.items():
        if end < start:
            raise ValueError(f"{obj.name}: frame range {start}-{end} is empty")
        check_fits(24.0 * (end - start + 1) * len(obj.data.vertices),
                   f"{obj.name}: frames {start}-{end} of {len(obj.data.vertices)} vertices",
                   "choose a shorter frame range (the Start and End of its box)")
    scene = context.scene
    frames = {obj: np.empty((end - start + 1, len(obj.data.vertices), 3))
              for obj, (start, end) in ranges.items()}
    first = min(start for start, _ in ranges.values())
    last = max(end for _, end in ranges.values())
    window = context.window_manager
    window.progress_begin(first, last)
    try:
        with kept_playhead(scene):
            for frame in range(first, last + 1):
                scene.frame_set(frame)
                depsgraph = context.evaluated_depsgraph_get()
                for obj, (start, end) in ranges.items():
                    if start <= frame <= end:
                        frames[obj][frame - start] = _evaluated_mesh(obj, depsgraph, frame)
                window.progress_update(frame)
    finally:
        window.progress_end()
    return frames


# Modifier types that keep the vertex count: they move vertices (deform,
# simulate), only set weights, normals or UVs, or only add edges.
KEEP_VERTEX_COUNT = {
    "ARMATURE", "CAST", "CLOTH", "COLLISION", "CORRECTIVE_SMOOTH", "CURVE", "DATA_TRANSFER",
    "DISPLACE", "DYNAMIC_PAINT", "HOOK", "LAPLACIANDEFORM", "LAPLACIANSMOOTH", "LATTICE",
    "MESH_CACHE", "MESH_DEFORM", "NORMAL_EDIT", "PARTICLE_SYSTEM", "SHRINKWRAP", "SIMPLE_DEFORM",
    "SMOOTH", "SOFT_BODY", "SURFACE", "SURFACE_DEFORM", "TRIANGULATE", "UV_PROJECT", "UV_WARP",
    "VERTEX_WEIGHT_EDIT", "VERTEX_WEIGHT_MIX", "VERTEX_WEIGHT_PROXIMITY", "WARP", "WAVE",
    "WEIGHTED_NORMAL"}


def _evaluated_mesh(obj, depsgraph, frame: int) -> np.ndarray:
    count = len(obj.data.vertices)
    evaluated = obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        if len(mesh.vertices) != count:
            changing = [m.name for m in obj.modifiers
                        if m.show_viewport and m.type not in KEEP_VERTEX_COUNT]
            named = ", ".join(f'"{name}"' for name in changing)
            hint = (f": its modifier {named} changes the vertex count; turn it off in the "
                    "viewport (the screen icon in its header) while morphing, and add it to the "
                    "result after" if len(changing) == 1 else
                    f": its modifiers {named} change the vertex count; turn them off in the "
                    "viewport (the screen icon in each one's header) while morphing, and add "
                    "them to the result after" if changing else "")
            raise ValueError(f"{obj.name}: has {len(mesh.vertices)} vertices at frame {frame}, "
                             f"{count} at rest; seqmorph needs one vertex count{hint}")
        local = np.empty(3 * count, dtype=np.float32)
        mesh.vertices.foreach_get("co", local)
    finally:
        evaluated.to_mesh_clear()
    return _world(evaluated, local.reshape(-1, 3).astype(np.float64))


def animation_curves(id_data) -> list:
    """The F-curves animating `id_data` (an object, a scene, a shape key
    block). From Blender 4.4 an action holds curves per slot, and 5.0 drops
    the action-wide `Action.fcurves`: the curves are then those of the
    slot the data uses."""
    animation = id_data.animation_data
    action = animation.action if animation is not None else None
    if action is None:
        return []
    slot = getattr(animation, "action_slot", None)
    if slot is None:  # before slotted actions (Blender 4.3 and older), or no slot assigned
        return list(getattr(action, "fcurves", []))
    from bpy_extras import anim_utils
    channelbag = anim_utils.action_get_channelbag_for_slot(action, slot)
    return [] if channelbag is None else list(channelbag.fcurves)


def weight_curve(scene, name: str, start: int, end: int):
    """The scene setting `name` as seqmorph weight: a number, or, when it is
    keyframed, its curve sampled at every frame of start..end as (time
    fraction, weight) pairs."""
    value = float(getattr(scene.seqmorph, name))
    curve = next((c for c in animation_curves(scene) if c.data_path == f"seqmorph.{name}"),
                 None)
    if curve is None or end <= start:
        return value
    frames = np.arange(start, end + 1)
    return [((f - start) / (end - start), float(curve.evaluate(f))) for f in frames]


def result_path(name: str) -> str:
    """Where a result's point cache goes: beside the saved .blend, as a
    relative //path."""
    return "//" + bpy.path.clean_name(name) + ".pc2"


def new_result(context, name: str, like):
    """A new object `name` with a copy of `like`'s mesh (its vertices, no
    shape keys), in world space. A previous result of this add-on made for
    `name` is removed first; another object of that name is never touched
    (the result then gets Blender's next free name)."""
    for old in [o for o in bpy.data.objects if o.get(RESULT_MARK) == name]:
        old_mesh = old.data
        bpy.data.objects.remove(old)
        if old_mesh.users == 0:
            bpy.data.meshes.remove(old_mesh)
    mesh = like.data.copy()
    mesh.name = name
    result = bpy.data.objects.new(name, mesh)
    if mesh.shape_keys:
        result.shape_key_clear()
    result[RESULT_MARK] = name
    result.matrix_world.identity()  # the frames are in world space
    context.scene.collection.objects.link(result)
    return result


def play_cache(result, pc2_path: str, start: int) -> None:
    """Play the point cache `pc2_path` on `result` from scene frame `start`."""
    modifier = result.modifiers.new("seqmorph", "MESH_CACHE")
    modifier.cache_format = "PC2"
    modifier.filepath = pc2_path
    modifier.frame_start = start


def bake_shape_keys(result, frames: np.ndarray, start: int) -> None:
    """Store frames (F, n, 3) on `result` as absolute shape keys, one per
    frame, played by keyframing the key's evaluation time: frame `start` + k
    shows frame k exactly (and linear blends between)."""
    keys = [result.shape_key_add(name=f"frame {k + 1}", from_mix=False)
            for k in range(len(frames))]
    for block, frame in zip(keys, frames):
        block.data.foreach_set("co", frame.astype(np.float32).ravel())
    key = result.data.shape_keys
    key.use_relative = False
    for k, block in enumerate(keys):
        key.eval_time = block.frame
        key.keyframe_insert("eval_time", frame=start + k)
    for curve in animation_curves(key):
        for point in curve.keyframe_points:
            point.interpolation = "LINEAR"


def marker_empties(obj) -> dict[str, int]:
    """Joint name -> the vertex of `obj` its Show-markers empty is parented
    to: where seqmorph put it, or where the user moved it (select the
    empty, then the object, pick a vertex in Edit Mode, Ctrl P, Make Vertex
    Parent)."""
    found = {}
    for collection in bpy.data.collections:
        if collection.get(MARKERS_MARK) != obj.name:
            continue
        for empty in collection.objects:
            joint = empty.get(MARKER_JOINT)
            if joint is None or empty.parent != obj or empty.parent_type != "VERTEX":
                continue
            vertex = int(empty.parent_vertices[0])
            if 0 <= vertex < len(obj.data.vertices):
                found[joint] = vertex
    return found


def replace_shape_keys(result, frames: np.ndarray, start: int) -> None:
    """The result's shape keys made again for new frames (their count may
    differ)."""
    result.shape_key_clear()
    bake_shape_keys(result, frames, start)


def show_markers(context, obj, rig) -> None:
    """Empties named after the rig's joints on their marker vertices of
    `obj` (vertex-parented, so they follow its animation), in a collection
    of their own; the collection made for `obj` before is replaced."""
    for old in [c for c in bpy.data.collections if c.get(MARKERS_MARK) == obj.name]:
        for empty in list(old.objects):
            bpy.data.objects.remove(empty)
        bpy.data.collections.remove(old)
    collection = bpy.data.collections.new(f"{obj.name} markers")
    collection[MARKERS_MARK] = obj.name
    context.scene.collection.children.link(collection)
    size = 0.01 * max(obj.dimensions)
    for name, marker in zip(rig.names, rig.markers):
        if marker < 0:  # a virtual joint has none
            continue
        empty = bpy.data.objects.new(f"{obj.name}:{name}", None)
        empty.empty_display_type, empty.empty_display_size = "SPHERE", size
        empty.parent, empty.parent_type = obj, "VERTEX"
        empty.parent_vertices[0] = int(marker)
        empty[MARKER_JOINT] = name
        collection.objects.link(empty)
