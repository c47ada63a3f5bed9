"""Mesh sequence morphing end to end: the four strategies of the paper's
Table 2 (DESIGN.md steps 9-10, paper Sec. 3.5, Fig. 8).

    I    transfer: the target mesh performing the source's motion
    II   shape interpolation along the source's motion
    III  the blend of both motions on one input's geometry (the source's)
    IV   both: shapes interpolated along the blended motion

Shape interpolation (II, IV): for every output frame the source mesh and
the compatible mesh G_c (the source's connectivity on the target's shape,
seqmorph.correspondence.xparam) perform the same motion, the source through
its own skeleton-driven cage (with weights fitted to its frames,
seqmorph.cage.fitting) and G_c through the target's, on whose surface it
lies, and are mixed linearly with the shape weight (0: the source's shape,
1: the target's), G_c first stood where the source stands, facing its way
(seqmorph.motion.placement). Output connectivity: the target's for I, the
source's otherwise.

Everything computed once per pair (the two bindings, G_c and its binding)
is a MorphPair; `prepare` builds one and can keep G_c in a cache directory
so that a later morph of the same pair (other weights, another strategy)
costs the bindings and the per-frame work only.
"""
from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import pathlib
import time
import warnings

import numpy as np

from .cage.binding import (Binding, bind, bind_on, check_pair, checked_frames, extract_cages,
                           warn_of_a_wrong_up)
from .cage.fitting import fit_to_frames
from .cage.store import load_binding, save_binding
from .correspondence.refinement import (Refinement, face_correspondence, prepare_refinement,
                                        refined_frames)
from .correspondence.xparam import cross_parameterize
from .geometry.similarity import Similarity
from .errors import ArgumentError, CacheWarning
from .io.cache_file import load_entry, save_entry
from .motion.blend import blend_motions, weight_curve
from .motion.motion import motion_of, perform, pose_of
from .motion.timewarp import timewarp
from .motion.placement import placement
from .skeleton.rig import Rig

__all__ = ["STRATEGIES", "MorphPair", "MorphResult", "MorphSession", "prepare", "morph",
           "compatible_vertices", "TABLE4_COLUMNS"]

STRATEGIES = ("I", "II", "III", "IV")
# The columns of the paper's Table 4, in its order.
TABLE4_COLUMNS = ("skeleton-driven cages", "MVC", "cross-parameterization", "cage extraction",
                  "motion blending", "transfer", "shape interpolation")


@dataclasses.dataclass
class MorphPair:
    """source, target: the two rest meshes' bindings; compatible: the
    binding of G_c (None until a shape-interpolating strategy or a
    refinement needs it); timings: seconds spent preparing, by Table 4
    column; placement: the similarity standing the target (and G_c) where
    the source stands (seqmorph.motion.placement); refinements: those made
    so far (see `refinement`)."""

    source: Binding
    target: Binding
    compatible: Binding | None
    timings: dict[str, float]
    placement: Similarity
    refinements: dict[str, Refinement] = dataclasses.field(default_factory=dict, repr=False)

    def refinement(self, onto: str) -> Refinement:
        """The deformation-gradient refinement (seqmorph.correspondence.
        refinement) of the target ("target") or of the compatible mesh
        ("compatible") driven by the source, made once. ValueError when the
        pair has no compatible mesh."""
        if self.compatible is None:
            raise ArgumentError("refine: the pair has no compatible mesh yet; prepare it with "
                                "shapes=True (it is cached like II's and IV's)")
        if onto not in self.refinements:
            start = time.perf_counter()
            if onto == "target":
                faces = face_correspondence(self.source, self.target, self.compatible.vertices)
                output = self.target
            else:
                faces, output = np.arange(len(self.source.faces)), self.compatible
            self.refinements[onto] = prepare_refinement(self.source, output, faces,
                                                        placement=self.placement)
            _add(self.timings, "refinement", time.perf_counter() - start)
        return self.refinements[onto]


@dataclasses.dataclass
class MorphResult:
    """frames (F, n, 3) with `faces`; rest: the output's own rest shape per
    frame (F, n, 3): the mesh that performs (the target's for I, the
    source's for III, for II and IV the source's and the compatible mesh's
    mixed by that frame's shape weight), against which its edges' stretch
    is measured; timings: seconds by Table 4 column."""

    frames: np.ndarray
    faces: np.ndarray
    rest: np.ndarray
    timings: dict[str, float]


def _add(timings: dict, column: str, seconds: float) -> None:
    timings[column] = timings.get(column, 0.0) + seconds


def _bind_cached(vertices, faces, rig: Rig, timings: dict, cache: str | None,
                 layout=None, like: Rig | None = None) -> Binding:
    """bind(), read from / written to the directory `cache` when given."""
    path = None
    if cache is not None:
        digest = hashlib.sha256(b"seqmorph binding" + _code_digest())
        for array in (vertices, faces, *(layout or ())):
            digest.update(np.ascontiguousarray(array).tobytes())
        for used in (rig, like):
            digest.update(json.dumps(None if used is None else used.to_dict(),
                                     sort_keys=True).encode())
        path = os.path.join(cache, f"binding-{digest.hexdigest()[:32]}.npz")
        stored = load_binding(path)
        if stored is not None and np.array_equal(stored.weld.spread(stored.vertices), vertices) \
                and np.array_equal(stored.input_faces, faces):
            warn_of_a_wrong_up(stored.vertices, stored.faces, stored.rig)
            return stored
    binding = bind(vertices, faces, rig, layout, like)
    _add(timings, "skeleton-driven cages", binding.timings["skeleton"] + binding.timings["cage"])
    _add(timings, "MVC", binding.timings["mvc"])
    if path is not None:
        _keep(path, lambda: save_binding(path, binding))
    return binding


def _keep(path: str, write) -> None:
    """Write a cache entry with `write()`; where the cache cannot be written
    (read-only, full), warn (CacheWarning) and go on without it."""
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        write()
    except OSError as exc:
        warnings.warn(f"cache {os.path.dirname(path)}: not written ({exc.strerror or exc}); "
                      "going on without caching", CacheWarning, stacklevel=3)


@functools.lru_cache(maxsize=1)
def _code_digest() -> bytes:
    """A digest of seqmorph's own code (its Python files and compiled
    module): a cached compatible mesh is only reused by the code that made it."""
    digest = hashlib.sha256()
    package = pathlib.Path(__file__).resolve().parent
    for path in sorted(package.rglob("*.py")) + sorted(package.glob("_core*.so")):
        digest.update(path.read_bytes())
    return digest.digest()


def _cache_key(source: Binding, target: Binding) -> str:
    digest = hashlib.sha256(b"seqmorph compatible mesh" + _code_digest())
    for binding in (source, target):
        digest.update(np.ascontiguousarray(binding.vertices).tobytes())
        digest.update(np.ascontiguousarray(binding.faces).tobytes())
        digest.update(json.dumps(binding.rig.to_dict(), sort_keys=True).encode())
    return digest.hexdigest()[:32]


def compatible_vertices(source: Binding, target: Binding, cache: str | os.PathLike | None = None,
                        timings: dict | None = None) -> np.ndarray:
    """The vertices of the pair's compatible mesh (seqmorph.correspondence.
    xparam), read from the directory `cache` while the bindings (and
    seqmorph's code) are unchanged and written to it otherwise; its
    seconds added to `timings` when it is made."""
    cache = None if cache is None else os.fspath(cache)
    timings = {} if timings is None else timings
    path = None
    if cache is not None:
        path = os.path.join(cache, f"compatible-{_cache_key(source, target)}.npz")
        stored = (load_entry(path) or {}).get("vertices")  # absent or damaged: build it again
        if stored is not None and stored.shape == source.vertices.shape and \
                stored.dtype == np.float64 and np.isfinite(stored).all():
            return stored
    start = time.perf_counter()
    vertices = cross_parameterize(source, target).vertices
    _add(timings, "cross-parameterization", time.perf_counter() - start)
    if path is not None:
        _keep(path, lambda: save_entry(path, {"vertices": vertices}))
    return vertices


def prepare(source_rest, source_faces, source_rig: Rig, target_rest, target_faces,
            target_rig: Rig, *, shapes: bool = True, cache: str | os.PathLike | None = None
            ) -> MorphPair:
    """Bind both rest meshes and, with `shapes` (strategies II and IV), build
    and bind the compatible mesh; with `cache`, a directory, the bindings
    and the compatible mesh are read from it while the inputs (and
    seqmorph's code) are unchanged, and written to it otherwise."""
    timings: dict[str, float] = {}
    cache = None if cache is None else os.fspath(cache)
    source = _bind_cached(source_rest, source_faces, source_rig, timings, cache)
    # the target's cage laid out like the source's, so the two correspond (binding.bind_pair)
    target = _bind_cached(target_rest, target_faces, target_rig, timings, cache,
                          source.cage.layout, source.rig)
    check_pair(source, target)
    compatible = None
    if shapes:
        vertices = compatible_vertices(source, target, cache, timings)
        # G_c lies on the target's surface: it moves in the target's own cage, about the
        # target's own skeleton (binding it afresh would re-decide cross-sections and cage
        # on a surface whose vertices crowd onto the target's, and small changes of G_c
        # would change the result).
        compatible = bind_on(target, vertices, source.faces, like=source)
        _add(timings, "MVC", compatible.timings["mvc"])
    return MorphPair(source, target, compatible, timings, placement(source, target))


def _curve_key(curve) -> bytes:
    """A weight curve told apart by its values (it may be any callable)."""
    return np.ascontiguousarray(curve(np.linspace(0.0, 1.0, 1025)), dtype=np.float64).tobytes()


class MorphSession:
    """A pair and its two sequences, morphed again and again with other
    weights (the add-on's Live re-weighting). What no weight changes is
    computed once: the checked frames, their cage sequences and motions, the
    time warp; the performances are kept for the last motion weight of each
    strategy, so another shape weight costs a mix, another motion weight a
    blend and the performances. `timings` holds the once-only part's seconds
    (Table 4 columns); the first morph reports them with its own.
    `source_cages`: the source frames' cage sequence; `source`: the pair's
    source binding with its weights fitted to the source frames
    (seqmorph.cage.fitting), made when first asked for, which plays the
    source's geometry (II-IV: its own motion and, blended in, the
    target's); motions are read with the rest weights, so strategy I is
    the transfer. The fitting's time counts as cage extraction."""

    def __init__(self, pair: MorphPair, source_frames, target_frames=None, *,
                 max_stall: int = 3):
        self.pair, self.max_stall = pair, max_stall
        self.timings: dict[str, float] = {}
        start = time.perf_counter()
        self.a = checked_frames(pair.source, source_frames, "source_frames")
        pose = pair.source.pose(self.a)
        self.source_cages = extract_cages(pair.source, self.a, pose)
        self.source_motion = motion_of(pair.source, self.a, self.source_cages, pose)
        self.b = self._target_motion = None
        if target_frames is not None:
            self.b = checked_frames(pair.target, target_frames, "target_frames")
        _add(self.timings, "cage extraction", time.perf_counter() - start)
        self._warp = None
        self._performed: dict[tuple, tuple] = {}
        self._reported = False

    @functools.cached_property
    def source(self) -> Binding:
        """The source binding fitted to the source frames (see the class
        docstring)."""
        return fit_to_frames(self.pair.source, self.a, cages=self.source_cages)

    def _played_source(self, timings: dict) -> Binding:
        """`source`, the time of fitting it counted the first time."""
        if "source" in self.__dict__:  # fitted already (functools.cached_property)
            return self.source
        start = time.perf_counter()
        source = self.source
        _add(timings, "cage extraction", time.perf_counter() - start)
        return source

    @functools.cached_property
    def _shaped_rest(self) -> np.ndarray:
        """The compatible mesh's rest shape stood where the source stands
        (once: every shape weight mixes with it)."""
        compatible = self.pair.compatible
        return self.pair.placement.apply(compatible.reconstruct(compatible.cage.vertices))

    def _motion(self, blends: bool, motion_weight, timings: dict):
        if not blends:
            return self.source_motion
        if self._target_motion is None:  # only blending needs it
            start = time.perf_counter()
            self._target_motion = motion_of(self.pair.target, self.b)
            _add(timings, "cage extraction", time.perf_counter() - start)
        start = time.perf_counter()
        if self._warp is None:
            pair = self.pair
            self._warp = timewarp(pair.source.joints(self.a), pair.target.joints(self.b),
                                  pair.source.rig, rig_b=pair.target.rig,
                                  max_stall=self.max_stall)
        motion = blend_motions(self.source_motion, self._target_motion, self._warp,
                               motion_weight)
        _add(timings, "motion blending", time.perf_counter() - start)
        return motion

    def _perform(self, strategy: str, motion_weight, refine: bool, timings: dict) -> tuple:
        """(frames, shaped or None, rest) of the strategy at this motion
        weight: the performances before the shapes are mixed."""
        blends, shapes = strategy in ("III", "IV"), strategy in ("II", "IV")
        key = (strategy, refine, _curve_key(motion_weight) if blends else b"")
        kept = self._performed.get((strategy, refine))
        if kept is not None and kept[0] == key:
            return kept[1]
        pair, a = self.pair, self.a
        motion = self._motion(blends, motion_weight, timings)
        start = time.perf_counter()
        performer = pair.target if strategy == "I" else self._played_source(timings)
        # what a refinement remakes it guards itself (seqmorph.motion.motion.perform)
        frames = perform(performer, motion, guard=not (refine and strategy == "I"))
        rest = performer.reconstruct(performer.cage.vertices)
        shaped = (perform(pair.compatible, motion, seat_on=pair.target, guard=not refine)
                  if shapes else None)
        _add(timings, "transfer", time.perf_counter() - start)
        if refine:
            start = time.perf_counter()
            driver = perform(self.source, motion) if blends else a
            if strategy == "I":
                frames = refined_frames(pair.refinement("target"), driver, frames,
                                        pose_of(pair.target, motion))
            elif not blends:
                frames = a.copy()  # the source performing its own motion: its own frames
            if shapes:
                shaped = refined_frames(pair.refinement("compatible"), driver, shaped)
            _add(timings, "refinement", time.perf_counter() - start)
        if shapes:
            shaped = pair.placement.apply(shaped)
        self._performed[(strategy, refine)] = (key, (frames, shaped, rest))
        return frames, shaped, rest

    def morph(self, strategy: str = "IV", shape_weight=0.5, motion_weight=0.5,
              refine: bool = False) -> MorphResult:
        """The morph with these weights (see seqmorph.morph)."""
        _check_strategy(strategy, self.pair, self.b is not None)
        shapes = strategy in ("II", "IV")
        shape = weight_curve(shape_weight)
        motion_weight = weight_curve(motion_weight)
        timings = {} if self._reported else dict(self.timings)
        self._reported = True
        frames, shaped, rest = self._perform(strategy, motion_weight, refine, timings)
        performer = self.pair.target if strategy == "I" else self.pair.source
        rest = np.broadcast_to(rest, frames.shape)
        if shapes:
            start = time.perf_counter()
            s = shape(np.linspace(0.0, 1.0, len(frames)) if len(frames) > 1 else np.zeros(1))
            frames = frames * (1.0 - s)[:, None, None] + shaped * s[:, None, None]
            rest = rest * (1.0 - s)[:, None, None] + self._shaped_rest * s[:, None, None]
            _add(timings, "shape interpolation", time.perf_counter() - start)
        return MorphResult(np.array(frames), performer.input_faces.copy(), np.array(rest),
                           timings)


def _check_strategy(strategy: str, pair: MorphPair, has_target_frames: bool) -> None:
    """ArgumentError unless `strategy` is one of STRATEGIES and has what it
    needs: the target's sequence (III, IV, which blend the two motions) and
    the pair's compatible mesh (II, IV, which interpolate shapes)."""
    if strategy not in STRATEGIES:
        raise ArgumentError(f"strategy {strategy!r}: choose one of {', '.join(STRATEGIES)}")
    if strategy in ("III", "IV") and not has_target_frames:
        raise ArgumentError(f"target_frames: strategy {strategy} blends the two motions and needs "
                            "the target's sequence")
    if strategy in ("II", "IV") and pair.compatible is None:
        raise ArgumentError(f"strategy {strategy} interpolates shapes: prepare the pair with "
                            "shapes=True")


def morph(pair: MorphPair, source_frames, target_frames=None, *, strategy: str = "IV",
          shape_weight=0.5, motion_weight=0.5, max_stall: int = 3,
          refine: bool = False) -> MorphResult:
    """Morph with one of the four strategies (see the module docstring).
    `source_frames` (Fs, ns, 3) is the source sequence; `target_frames`
    (Ft, nt, 3) the target's, needed by III and IV. `shape_weight` and
    `motion_weight` are numbers or curves over the output time fraction
    (seqmorph.weight_curve). To morph the same sequences with other
    weights, keep a MorphSession: it does the weight-free part once.

    `refine`: each cage result is refined so its triangles deform as the
    source's do (seqmorph.correspondence.refinement), the pair's compatible
    mesh giving the correspondence (the pair needs one: prepare it with
    shapes=True). The source's triangles are those of its own frames where
    the output follows the source's motion (I, II), else of the source
    performing the blended motion; the source's own geometry (II, III) is
    then its own frames, or as performed."""
    _check_strategy(strategy, pair, target_frames is not None)
    session = MorphSession(pair, source_frames, target_frames, max_stall=max_stall)
    return session.morph(strategy, shape_weight, motion_weight, refine)
