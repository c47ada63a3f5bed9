# SPDX-License-Identifier: GPL-3.0-or-later
"""Live re-weighting: after a Morph, changing the shape or motion weight
(its value, or its keyframes) morphs again from what the Morph kept (a
seqmorph.MorphSession: the pair, the frames read, their motions and time
warp), without reading Blender's data again, and rewrites the result in
place. A new Morph, another strategy or other objects start afresh (press
Morph); a file load forgets everything kept."""
import dataclasses
import time

import bpy
from bpy.app.handlers import persistent

from . import helpers


@dataclasses.dataclass
class _Kept:
    session: object        # seqmorph.MorphSession
    strategy: str
    refine: bool
    result: str            # the result object's name
    path: str | None       # its point cache (absolute), None when baked into shape keys
    span: tuple            # the source's frame range, over which the weights are sampled
    weights: tuple         # the weights last morphed with


_kept: dict[str, _Kept] = {}  # scene name -> what its last Morph kept


def _weights(scene, span) -> tuple:
    return tuple(repr(helpers.weight_curve(scene, name, *span))
                 for name in ("shape_weight", "motion_weight"))


def keep(scene, session, result, path, strategy: str, refine: bool) -> None:
    """Remember a Morph's session for live re-weighting."""
    settings = scene.seqmorph
    span = (settings.source_start, settings.source_end)
    _kept[scene.name] = _Kept(session, strategy, refine, result.name, path, span,
                              _weights(scene, span))


def forget(scene=None) -> None:
    if scene is None:
        _kept.clear()
    else:
        _kept.pop(scene.name, None)


def refresh(scene) -> float | None:
    """Morph again with the scene's weights if they changed since the kept
    Morph and Live is on; returns the seconds it took, None when nothing
    was done."""
    kept = _kept.get(scene.name)
    settings = scene.seqmorph
    if kept is None or not settings.live or settings.strategy != kept.strategy or \
            settings.refine != kept.refine:
        return None
    result = bpy.data.objects.get(kept.result)
    if result is None or result.get(helpers.RESULT_MARK) is None:
        forget(scene)
        return None
    weights = _weights(scene, kept.span)
    if weights == kept.weights:
        return None
    start = time.perf_counter()
    shape = helpers.weight_curve(scene, "shape_weight", *kept.span)
    motion = helpers.weight_curve(scene, "motion_weight", *kept.span)
    morphed = kept.session.morph(kept.strategy, shape, motion, kept.refine)
    kept.weights = weights
    first = kept.span[0]  # the result plays from the source's start frame
    if kept.path is None:
        helpers.replace_shape_keys(result, morphed.frames, first)
    else:
        import seqmorph

        seqmorph.io.write_pc2(kept.path, morphed.frames)
        result.update_tag()
    last = first + len(morphed.frames) - 1
    if last > scene.frame_end:
        scene.frame_end = last
    return time.perf_counter() - start


def weight_changed(settings, context) -> None:
    """The weights' update callback."""
    refresh(context.scene)


@persistent
def _after_update(scene, _depsgraph=None) -> None:
    """A keyframe of a weight moved (no update callback tells that)."""
    if scene.name in _kept:
        refresh(scene)


@persistent
def _after_load(_file=None) -> None:
    forget()


def register() -> None:
    bpy.app.handlers.depsgraph_update_post.append(_after_update)
    bpy.app.handlers.load_post.append(_after_load)


def unregister() -> None:
    for handlers, handler in ((bpy.app.handlers.depsgraph_update_post, _after_update),
                              (bpy.app.handlers.load_post, _after_load)):
        if handler in handlers:
            handlers.remove(handler)
    forget()
