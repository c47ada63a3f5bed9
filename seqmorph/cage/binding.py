"""A mesh bound to its skeleton-driven cage, and cage sequences (DESIGN.md
steps 4 and 5).

Binding: the rest mesh (coincident vertices welded) bound in its cage,
region by region (seqmorph.cage.weights): weights W (n, c) with W @
cage_rest reproducing the rest mesh. Extraction: for every frame f the
cage Q_f minimising

    ||W Q_f - V_f||^2 + lam ||Q_f - P_f||^2,

where P_f is the rest cage carried rigidly by the joints' local frames of
frame f (each cage vertex keeps its offset in its joint's frame): the
regularizer settles the cage vertices that the mesh barely feels in a pose
the skeleton explains. The normal matrix W^T W + lam I is factored once and
every frame is solved with it.
"""
from __future__ import annotations

import dataclasses
import functools
import time
import warnings

import numpy as np

from .._arrays import as_float64, as_int32, check_shape, side_by_side
from ..errors import ArgumentError, MeshError, RigWarning
from ..geometry.kernels import TriangleTree, cage_deform
from ..geometry.stretch_guard import StretchGuard
from ..geometry.triangles import extents, used_vertices
from ..geometry.weld import Weld, weld
from ..skeleton.frames import bone_frames, region_frames, shows_twist
from ..skeleton.joints import VIRTUAL, Skeleton, locate_joints
from ..skeleton.rig import Rig, bound_rig, check_same_tree
from ..skeleton.up_axis import better_up
from .build import Cage, check_compatible, initial_cage
from .enclosure import enclose
from .limb_roots import LimbRoots, limb_roots
from .segmentation import region_labels, segment, tree_regions
from .weights import WeightQuality, region_weights, used_columns

__all__ = ["CagedMesh", "Binding", "cage_mesh", "bind", "bind_pair", "bind_on", "build_cage",
           "carried_cages", "extract_cages", "check_pair", "checked_frames", "check_finite"]

# lam relative to the mean diagonal of W^T W.
REGULARIZATION = 1e-3
BONE_PIECE = 400  # of a bone's region's vertices, to follow its turn
UNITS_APART = 10.0  # a frame this many times larger or smaller than the rest mesh is refused


@dataclasses.dataclass
class CagedMesh:
    """A rest mesh located and caged, not yet weighted (cage_mesh): the
    mesh it works on (`vertices` (n, 3), `faces`: the given mesh with
    coincident vertices welded, `weld` saying which of the given vertices
    became which, and the given faces `input_faces`), its skeleton and
    cage, and the region of the cage each vertex is bound in (labels (n,)).
    timings: seconds per stage. What a cross-parameterization reads of
    either mesh (seqmorph.correspondence.xparam), which makes the few
    weights it needs itself (weights_of)."""

    vertices: np.ndarray
    faces: np.ndarray
    weld: Weld
    input_faces: np.ndarray
    skeleton: Skeleton
    cage: Cage
    labels: np.ndarray
    timings: dict[str, float]

    @property
    def rig(self) -> Rig:
        return self.skeleton.rig

    def weights_of(self, rows: np.ndarray) -> np.ndarray:
        """bind's weights (k, c) of the vertices `rows` alone, for a caller
        that reads a few of them (seqmorph.correspondence.xparam): the same
        asked of a CagedMesh or of its Binding. A Binding's own rows can
        differ from these in the last bit (products over fewer rows round
        otherwise), so every caller asks this, never a Binding's rows."""
        rows = np.asarray(rows, dtype=np.intp)
        if rows.size == 0:  # nothing to weigh: no limb roots to find either
            return np.zeros((0, len(self.cage.vertices)))
        return region_weights(self.cage, self.vertices, self.labels, self._limb_roots(), rows)[0]

    def _limb_roots(self) -> LimbRoots:
        return limb_roots(self.cage, self.skeleton, self.vertices, self.faces, self.labels)


@dataclasses.dataclass
class Binding(CagedMesh):
    """Everything computed once per rest mesh: a CagedMesh with each
    vertex's share in a limb's weights at the limbs' roots
    (seqmorph.cage.limb_roots), the weights of its vertices and their
    quality, and its rest pose (joint positions (J, 3), frames (J, 3, 3)).

    Frames go in, and meshes come out, in the given mesh's own vertex order
    and count (every method and function taking a Binding), so a mesh
    imported with every triangle corner its own vertex is bound whole and
    played back as it came."""

    limb_roots: LimbRoots
    weights: np.ndarray
    quality: WeightQuality
    rest_pose: tuple[np.ndarray, np.ndarray]
    own_skeleton: bool = True  # False for bind_on's: its skeleton was found on another mesh
    # the binding whose weights this one's were fitted from (seqmorph.cage.fitting): it
    # plays the motions read off that one's frames as its own
    fitted_from: Binding | None = dataclasses.field(default=None, repr=False, compare=False,
                                                    metadata={"stored": False})
    # what other layers make of the binding once and keep with it (seqmorph.motion.
    # seating.own_mesh_seat); never stored (seqmorph.cage.store)
    derived: dict = dataclasses.field(default_factory=dict, repr=False, compare=False,
                                      metadata={"stored": False})

    @property
    def rest_binding(self) -> Binding:
        """The binding whose weights this one's were fitted from, or this
        one: the binding every cage sequence of the mesh is extracted with."""
        return self if self.fitted_from is None else self.fitted_from

    def _limb_roots(self) -> LimbRoots:
        return self.limb_roots  # found when it was bound (or, by bind_on, on another mesh)

    @property
    def input_count(self) -> int:
        """How many vertices the given mesh has."""
        return len(self.weld.index)

    def joints(self, frames) -> np.ndarray:
        """Joint positions of a pose (n_input, 3) -> (J, 3) or a sequence
        (F, n_input, 3) -> (F, J, 3) of the given mesh."""
        return self.skeleton.positions(self.weld.merge(frames))

    def pose(self, frames) -> tuple[np.ndarray, np.ndarray]:
        """Joint positions (..., J, 3) and local joint frames (..., J, 3, 3)
        of a pose or a sequence of the given mesh: the rest frames followed
        by each bone's own piece of the mesh, its region's vertices
        (seqmorph.skeleton.frames.region_frames)."""
        if not self.own_skeleton:
            raise ArgumentError("this binding lies on another mesh's skeleton (a compatible mesh): "
                                "it performs motions but cannot read one off frames; bind the mesh "
                                "itself (seqmorph.bind) to measure its frames")
        merged = self.weld.merge(frames)
        sequence = merged[None] if merged.ndim == 2 else merged
        positions = self.skeleton.positions(sequence)
        rest_points, points = self._bone_pieces(sequence)
        turned = region_frames(self.rest_pose[1], self.rig, rest_points, points, positions)
        return (positions[0], turned[0]) if merged.ndim == 2 else (positions, turned)

    def _bone_regions(self) -> list[int | None]:
        """The region (tree_regions) of each joint's bone's own piece of the
        mesh: the region holding the bone from its parent (from its first
        child for the root). None for a virtual joint, whose marker and
        region the rig does not give, and for a bone in its parent's region
        (a limb's first bone in a branch region, the spine's in the
        pelvis's), which has no piece of its own: the region's turn is the
        parent's, and read again for the child it took in every limb root's
        swing (horse -> lion pose fidelity 2.22 -> 2.04 degrees mean, every
        joint read frame to frame). Such a bone shows its direction, never
        a twist of its own."""
        tree = tree_regions(self.rig, self.skeleton.sections)
        rig, kinds = self.rig, self.skeleton.kinds

        def region(j: int) -> int:
            parent = int(rig.parents[j])
            return tree.region_of(parent if parent >= 0 else rig.children(j)[0], j, rig)

        regions = []
        for j, kind in enumerate(kinds):
            parent = int(rig.parents[j])
            in_parents = parent >= 0 and kinds[parent] != VIRTUAL and region(j) == region(parent)
            regions.append(None if kind == VIRTUAL or in_parents else region(j))
        return regions

    @property
    def own_pieces(self) -> np.ndarray:
        """(J,) bool: which joints' bones have a piece of the mesh of their
        own, which turns their frame about the bone (see _bone_regions)."""
        return np.array([r is not None for r in self._bone_regions()])

    def bone_pieces(self) -> list[np.ndarray | None]:
        """Each joint's bone's piece of the welded mesh: up to BONE_PIECE of
        the vertex indices of its region (_bone_regions) on the surface (a
        stray vertex in no face is no part of a bone), None where it has
        none. A pose's frames turn as these pieces turn."""
        pieces = []
        surface = used_vertices(self.faces, len(self.vertices))
        for r in self._bone_regions():
            ids = np.flatnonzero((self.labels == r) & surface) if r is not None else []
            pieces.append(ids[np.linspace(0, len(ids) - 1, min(len(ids), BONE_PIECE)).astype(int)]
                          if len(ids) else None)
        return pieces

    def twisting_pieces(self) -> list[tuple[int, np.ndarray]]:
        """(joint, vertex indices) of every bone_pieces piece that can show
        its bone's twist (seqmorph.skeleton.frames.shows_twist): what
        seating turns (seqmorph.motion.seating: a cage's and a mesh's)."""
        return [(j, ids) for j, ids in enumerate(self.bone_pieces())
                if ids is not None and shows_twist(self.vertices[ids])]

    def _bone_pieces(self, sequence: np.ndarray) -> tuple[list, list]:
        """bone_pieces' points at rest and in a sequence (F, n, 3)."""
        pieces = self.bone_pieces()
        return ([None if ids is None else self.vertices[ids] for ids in pieces],
                [None if ids is None else sequence[:, ids] for ids in pieces])

    @functools.cached_property
    def stretch_guard(self) -> StretchGuard:
        """The welded mesh's stretch guard (seqmorph.geometry.stretch_guard),
        made the first time a motion from elsewhere is performed."""
        return StretchGuard.build(self.vertices, self.faces)

    def reconstruct(self, cages) -> np.ndarray:
        """The given mesh for a cage (c, 3) or cage sequence (F, c, 3)."""
        return self.weld.spread(cage_deform(self.weights, cages))


def _check_mesh(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    if len(v) < 4 or len(f) < 4:
        raise MeshError(f"vertices: a mesh needs at least 4 vertices and 4 faces, got {len(v)} "
                        f"and {len(f)}")
    bad = np.flatnonzero(~np.isfinite(v).all(axis=1))
    if bad.size:
        raise MeshError(f"vertices: vertex {bad[0]} has a NaN or infinite coordinate")
    bad = np.flatnonzero(((f < 0) | (f >= len(v))).any(axis=1))
    if bad.size:
        raise MeshError(f"faces: face {bad[0]} has a vertex index out of range (the mesh has "
                        f"{len(v)} vertices)")
    return v, f


def fitted_cage(skeleton: Skeleton, vertices: np.ndarray, faces: np.ndarray,
                layout=None) -> tuple[Cage, np.ndarray]:
    """The skeleton-driven cage of the rest mesh located by `skeleton`,
    fitted round the mesh region by region, and the region each vertex is
    bound in (n,). `layout`: another cage's layout (seqmorph.cage.build)."""
    cage = initial_cage(skeleton, vertices, faces, layout)
    tree = tree_regions(skeleton.rig, skeleton.sections)
    labels = region_labels(segment(skeleton, vertices, faces), tree, skeleton, vertices)
    # the cage holds the surface: a stray vertex in no face (a helper point
    # far off) would blow its region up; it is carried by its region's cage
    surface = np.flatnonzero(used_vertices(faces, len(vertices)))
    labels[surface] = enclose(cage, vertices[surface], labels[surface])
    return cage, labels


def build_cage(skeleton: Skeleton, vertices, faces, layout=None) -> Cage:
    """The skeleton-driven cage of the rest mesh (vertices, faces) located
    by `skeleton`, each region's part of it holding that region's vertices
    (seqmorph.cage.enclosure). `layout`: another cage's `layout`, for a rig
    outside the standard skeletons that must get that cage's faces."""
    v, f = _check_mesh(vertices, faces)
    return fitted_cage(skeleton, v, f, layout)[0]


def cage_mesh(vertices, faces, rig: Rig, layout=None, like: Rig | None = None) -> CagedMesh:
    """Locate the joints of the rest mesh (vertices (n, 3), faces (m, 3))
    and build its cage: bind's first two stages, all that either mesh of a
    cross-parameterization needs (bind's weights took a third of its
    binding's time). The rig is `rig` rooted and ordered as seqmorph binds
    it (seqmorph.skeleton.rig.bound_rig), or as `like` (another binding's
    rig) is. `layout`: see build_cage."""
    return _caged(vertices, faces, rig, layout, like)


def _caged(vertices, faces, rig: Rig, layout, like: Rig | None) -> CagedMesh:
    """cage_mesh's work, for it and bind alike: a wrong up's warning names
    the line that called either (two frames above this one)."""
    given, input_faces = _check_mesh(vertices, faces)
    rig.check(len(given))
    timings = {}
    start = time.perf_counter()
    v, f, welded = weld(given, input_faces)
    rig = bound_rig(dataclasses.replace(rig, markers=np.where(
        rig.markers >= 0, welded.index[np.maximum(rig.markers, 0)], -1).astype(np.int32)), like)
    skeleton = locate_joints(v, f, rig)
    warn_of_a_wrong_up(v, f, rig, stacklevel=4)
    timings["skeleton"] = time.perf_counter() - start
    start = time.perf_counter()
    cage, labels = fitted_cage(skeleton, v, f, layout)
    timings["cage"] = time.perf_counter() - start
    return CagedMesh(v, f, welded, input_faces, skeleton, cage, labels, timings)


def bind(vertices, faces, rig: Rig, layout=None, like: Rig | None = None) -> Binding:
    """Locate the joints, build the cage (cage_mesh, whose arguments these
    are) and compute the weights of the rest mesh."""
    caged = _caged(vertices, faces, rig, layout, like)
    v, cage, skeleton = caged.vertices, caged.cage, caged.skeleton
    start = time.perf_counter()
    roots = caged._limb_roots()
    weights, quality = region_weights(cage, v, caged.labels, roots)
    timings = {**caged.timings, "mvc": time.perf_counter() - start}
    positions = skeleton.positions(v)
    return Binding(**{**vars(caged), "timings": timings}, limb_roots=roots, weights=weights,
                   quality=quality, rest_pose=(positions, bone_frames(positions, caged.rig)))


def warn_of_a_wrong_up(vertices: np.ndarray, faces: np.ndarray, rig: Rig,
                       stacklevel: int = 3) -> None:
    """A RigWarning when the rig's up does not look like the mesh's
    (seqmorph.skeleton.up_axis): given by bind, and again for a binding
    read back from a cache; `stacklevel` as warnings.warn's, counted from
    this function's caller (the default names the line that called it)."""
    found = better_up(vertices, faces, rig)
    if found is not None:
        axis, there, along_up = found
        name = ("+" if axis.sum() > 0 else "-") + "xyz"[int(np.argmax(np.abs(axis)))]
        warnings.warn(f"rig: its up {np.round(rig.up, 3).tolist()} may not be the mesh's: "
                      f"{along_up} of its limb ends are at the bottom of the mesh along it, "
                      f"{there} along {name}; if the character stands along {name} (a Z-up "
                      "export, a rig made for a Y-up mesh), give the rig that up (a rest pose "
                      "lying down also looks like this)", RigWarning, stacklevel=stacklevel)


def bind_pair(source: tuple, target: tuple) -> tuple[Binding, Binding]:
    """Bindings of a source and a target rest mesh, each given as (vertices,
    faces, rig), whose cages correspond: the target's branch regions are
    laid out like the source's (for standard skeletons that is the canonical
    layout either way; for other rigs, such as those made from armatures, it
    is what makes the two cages' faces the same)."""
    first = bind(*source)
    return first, bind(*target, layout=first.cage.layout, like=first.rig)


def bind_on(binding: Binding, vertices, faces, like: Binding) -> Binding:
    """Another mesh lying on `binding`'s rest surface (a compatible mesh:
    the welded mesh of binding `like` with its vertices on another's shape)
    bound to that binding's skeleton and cage: each of its vertices in the
    region, and with the share in a limb at a limb's root, of the bound
    mesh's vertex nearest it. It performs motions exactly as the surface
    it lies on would, given back in `like`'s input vertex order. Its
    skeleton is the other mesh's: it can perform a motion but not read one
    off its own frames."""
    v, f = _check_mesh(vertices, faces)
    start = time.perf_counter()
    nearest = TriangleTree(binding.vertices, binding.faces).closest_points(v)
    corners = binding.faces[nearest.face]
    closest = corners[np.arange(len(v)), np.argmin(
        np.linalg.norm(binding.vertices[corners] - v[:, None], axis=2), axis=1)]
    labels = binding.labels[closest]
    roots = binding.limb_roots.of(closest)
    weights, quality = region_weights(binding.cage, v, labels, roots)
    return dataclasses.replace(binding, vertices=v, faces=f, weld=like.weld,
                               input_faces=like.input_faces, labels=labels, limb_roots=roots,
                               weights=weights, quality=quality,
                               timings={"mvc": time.perf_counter() - start},
                               own_skeleton=False, derived={}, fitted_from=None)


def carried_cages(binding: Binding, frames: np.ndarray, pose=None) -> np.ndarray:
    """The rest cage carried rigidly by each joint's frame: (F, c, 3).
    pose: the sequence's (positions, frames), binding.pose(frames), where
    the caller has it already."""
    x0, rest = binding.rest_pose                            # (J, 3), (J, 3, 3)
    x, moving = binding.pose(frames) if pose is None else pose  # (F, J, 3), (F, J, 3, 3)
    j = binding.cage.joint
    local = np.einsum("cab,cb->ca", rest[j], binding.cage.vertices - x0[j])  # (c, 3)
    return x[:, j] + np.einsum("fcba,cb->fca", moving[:, j], local)


def extract_cages(binding: Binding, frames, pose=None) -> np.ndarray:
    """Cages (F, c, 3) for a sequence (F, n_input, 3) of the bound mesh, by
    regularized least squares with one factorization; `pose` as for
    carried_cages. A binding fitted to frames (seqmorph.cage.fitting)
    extracts with its rest binding's weights, so every motion of the mesh
    is read from the same cages, whichever binding reads it."""
    q = as_float64(frames, "frames")
    check_shape(q, "frames", (None, binding.input_count, 3))
    check_finite(q, "frames")
    prior = carried_cages(binding, q, pose)                             # (F, c, 3)
    q = binding.weld.merge(q)
    rest = binding.rest_binding
    normal, rhs = _normal_equations(rest.weights, rest.labels, side_by_side(q))
    lam = REGULARIZATION * np.trace(normal) / len(normal)
    normal[np.diag_indices_from(normal)] += lam
    rhs += lam * side_by_side(prior)                                     # (c, 3F)
    # One factorization of the small dense (c, c) matrix, every frame's
    # three coordinates as right-hand sides.
    solved = np.linalg.solve(normal, rhs)
    return solved.reshape(len(normal), len(q), 3).transpose(1, 0, 2).copy()


def _normal_equations(weights: np.ndarray, labels: np.ndarray,
                      positions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """W^T W (c, c) and W^T Q (c, k) for the weights W (n, c) of vertices
    in regions `labels` (n,) and their positions Q (n, k), a region's rows
    at a time, each on the cage vertices its rows use (used_columns): the
    dense products were mostly of zeros (the cat's 9 poses: 21 -> 6 ms)."""
    normal = np.zeros((weights.shape[1], weights.shape[1]))
    rhs = np.zeros((weights.shape[1], positions.shape[1]))
    order = np.argsort(labels, kind="stable")
    for rows in np.split(order, np.flatnonzero(np.diff(labels[order])) + 1):
        used, part = used_columns(weights[rows])
        normal[np.ix_(used, used)] += part.T @ part
        rhs[used] += part.T @ positions[rows]
    return normal, rhs


def check_pair(source: CagedMesh, target: CagedMesh) -> None:
    """RigError naming the first joint whose tree differs, MeshError when
    the two cages differ in connectivity."""
    check_same_tree(source.rig, target.rig)
    check_compatible(source.cage, target.cage, source.rig)


def check_finite(q: np.ndarray, name: str) -> None:
    """MeshError naming the first frame of `q` (F, n, 3) with a NaN or
    infinite coordinate."""
    if not np.isfinite(q).all():
        bad = int(np.flatnonzero(~np.isfinite(q).all(axis=(1, 2)))[0])
        raise MeshError(f"{name}: frame {bad} contains NaN or infinite coordinates")


def checked_frames(binding: Binding, frames, name: str = "frames"):
    """A sequence (F, n_input, 3) of the bound mesh as float64, refused
    (naming `name`, and the frame) when its shape does not fit, it has no
    frames, a frame holds NaN or infinite coordinates, or a frame is
    UNITS_APART times larger or smaller than the rest mesh (frames in other
    units than the rest pose: every edge of the result stretched)."""
    q = as_float64(frames, name)
    check_shape(q, name, (None, binding.input_count, 3))
    if len(q) == 0:
        raise MeshError(f"{name}: the sequence has no frames")
    check_finite(q, name)
    rest = np.linalg.norm(extents(binding.vertices))
    ratio = np.linalg.norm(extents(q), axis=1) / max(rest, 1e-300)
    apart = np.flatnonzero((ratio > UNITS_APART) | (ratio < 1 / UNITS_APART))
    if apart.size:
        raise ArgumentError(f"{name}: frame {apart[0]} is {ratio[apart[0]]:.3g} times the size of "
                            "the rest mesh: are the frames and the rest pose in other units?")
    return q
