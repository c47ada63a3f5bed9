"""A compatible mesh from joint-like markers only (DESIGN.md step 7, paper
Sec. 3.3, Eq. 1): the source's connectivity with every vertex on the
target's surface.

1. Initial alignment by the cages. The two cages have the same faces and
   corresponding vertices, so the source rest mesh's weights, applied to
   the target's rest cage, carry every source vertex to the matching place
   around the target (each cage vertex of a leg's ring to the target leg's
   ring, and so on); mean value coordinates in the whole cage where they
   are tame, the binding's region weights where they are not
   (_aligned).
2. Non-rigid ICP with LS-mesh solves (Eq. 1): keep the aligned mesh's
   Laplacian coordinates (its detail) while every vertex is pulled to its
   closest target point and every target vertex pulls the closest point of
   the fitted surface (so no part of the target is left out), each pair
   rejected when the normals disagree or it spans over 10 % of the
   diagonal (the normals of both meshes taken outward, whichever way their
   faces are wound; at a closest point the feature's pseudo-normal, so
   that a turned or renumbered mesh fits the same: geometry/
   pseudo_normals.py); the markers are held on the target's markers. Only
   the target's body pulls and is pulled to: the pieces holding markers
   and those near them, not a prop floating apart (_body); a faint anchor
   keeps each vertex near where it was aligned, so that a piece of the
   source nothing pulls stays put. Constraint weights grow over the
   rounds (stiff first, close last). Every round's normal equations share
   one pattern (fitting_system.py): CHOLMOD analyses it in the first round
   and only refactors it after; the closest points come from two trees
   kept through the rounds (the fitted mesh's refitted as it moves), each
   query started from its answer of the round before. Six rounds: eight
   gave 0.1-0.5 points fewer flipped triangles on the real pairs for a
   third more time (bench/bench_xparam.py).
3. Every vertex is projected onto the target surface.
4. Folds left are undone piece by piece (regions, then bands across the
   seams between them) in the target pieces' mean value parameter disks
   (seqmorph/correspondence/unfolding.py).
5. The corners of triangles still flipped, most of them across a sharp
   crease of the target, are moved onto target vertices where that flips
   fewer of their triangles (seqmorph/correspondence/snapping.py).
6. The few triangles projection flattened (two corners on one spike's tip,
   three on one crease) are opened inside the target triangles they landed
   on.

A hole in the target (an open belly, a missing patch) is no failure: the
source's triangles span it, their corners on the surface around it, and the
rest of the mesh is fitted as usual. A hole where a marker sits is refused
when binding, naming the joint.

The paper's S1 half is used for repair only. The paper maps end caps and
branch regions through parameterized patches and fits only the tubes. End caps mapped one to one
through mean value disk maps were built and measured (git history,
seqmorph/disk_map.py, now gone), and holding them made every measure worse: the two
parameterizations crowd a snout's inside differently, so one character's
ring around its nose landed far down the other's, which made a spike in
blended shapes; coverage, flipped and degenerate triangles and marker
distances were all worse than fitting the whole mesh as here (issue 5's
note has the figures). The quad-patch layouts of branch regions are not
built.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from .._arrays import abs_row_sums
from ..cage.binding import CagedMesh, check_pair
from ..geometry.kernels import ClosestPoints, TriangleTree, closest_points, mvc_weights
from ..geometry.pseudo_normals import FeatureNormals
from ..geometry.triangles import (areas, barycentric, edges, outward, scatter_add,
                                  surface_diagonal, surface_pieces, used_vertices, vertex_normals)
from .fitting_system import FittingSystem
from .snapping import snap_to_target_vertices
from .unfolding import TargetPieces, flipped_against, unfold

__all__ = ["CompatibleMesh", "cross_parameterize", "surface_quality"]

ROUNDS = 6
WHOLE_CAGE_SUM = 1.25          # sum of |w| up to which the whole cage aligns a vertex
WHOLE_CAGE_SUM_BAND = 0.5       # over which the region weights take over from it
ALIGN_BLOCK = 4096              # rows of the whole cage's weights at a time
REJECT_DISTANCE = 0.10          # of the target's bounding-box diagonal
WEIGHTS = np.geomspace(0.3, 10.0, ROUNDS)  # closest-point constraints, per round
MARKER_WEIGHT = 30.0
SEPARATION = 0.2               # how far into its triangle a flattening vertex moves
TINY_AREA = 1e-10              # a degenerate triangle, of the diagonal squared
COVER_DISTANCE = 0.01          # a target vertex farther from the compatible surface is uncovered
ATTACHED = 0.02                # of the diagonal: an unmarked piece this near the marked is body
ANCHOR_WEIGHT = 1e-4           # of every vertex to its aligned place: no piece left free


@dataclasses.dataclass
class CompatibleMesh:
    """vertices (n_source, 3) on the target surface, with the source's faces;
    timings: seconds per stage."""

    vertices: np.ndarray
    faces: np.ndarray
    timings: dict[str, float]


def _uniform_laplacian(vertex_count: int, edges: np.ndarray):
    """Rows of L = I - mean of neighbours, as triplets."""
    both = np.concatenate([edges, edges[:, ::-1]])
    degree = np.bincount(both[:, 0], minlength=vertex_count).astype(np.float64)
    degree[degree == 0] = 1.0
    rows = np.concatenate([np.arange(vertex_count), both[:, 0]])
    cols = np.concatenate([np.arange(vertex_count), both[:, 1]])
    values = np.concatenate([np.ones(vertex_count), -1.0 / degree[both[:, 0]]])
    return rows, cols, values


def _undegenerate(projected: ClosestPoints, faces: np.ndarray, source: CagedMesh, target: CagedMesh,
                  tiny_area: float, rounds: int = 3) -> np.ndarray:
    """Projection flattens a few triangles that the source did not have
    flat: two neighbours sent to one point where the target has a spike
    (every point in front of a mane strand's tip is closest to the tip), or
    three corners sent onto one crease line. In each, the corner opposite
    the longest edge (one of a coinciding pair, or the middle of three on
    a line) is moved a little into the target triangle it landed on,
    towards that triangle's centre."""
    out = projected.points.copy()
    landed = target.vertices[target.faces[projected.face]].mean(axis=1)
    flat_in_source = areas(source.vertices, faces) < tiny_area
    for _ in range(rounds):
        flat = np.flatnonzero((areas(out, faces) < tiny_area) & ~flat_in_source)
        if flat.size == 0:
            break
        corners = out[faces[flat]]                                        # (k, 3, 3)
        opposite = np.linalg.norm(corners[:, [1, 2, 0]] - corners[:, [2, 0, 1]], axis=2)
        moved = np.unique(faces[flat, np.argmax(opposite, axis=1)])
        out[moved] += SEPARATION * (landed[moved] - out[moved])
    return out


def _body(vertices: np.ndarray, faces: np.ndarray, markers: np.ndarray,
          diagonal: float) -> np.ndarray:
    """Which vertices (n,) bool the fitting pulls and is pulled to: those of
    the pieces of the mesh (connected by its faces) that hold a marker, or
    that come within ATTACHED of them (an eye, a separate hand); not a
    piece that floats apart (a halo, a prop: it dragged the source's head
    up onto it), nor a stray vertex in no face."""
    on_surface = used_vertices(faces, len(vertices))
    piece = surface_pieces(faces, len(vertices))
    marked = np.isin(piece, piece[markers[markers >= 0]]) & on_surface
    loose = np.flatnonzero(on_surface & ~marked)
    if not marked.any() or not loose.size:
        return on_surface if not marked.any() else marked
    near = TriangleTree(vertices, faces[marked[faces[:, 0]]]).closest_points(vertices[loose])
    attached = np.unique(piece[loose[near.distance < ATTACHED * diagonal]])
    return (marked | np.isin(piece, attached)) & on_surface


def _aligned(source: CagedMesh, target_cage: np.ndarray) -> np.ndarray:
    """The source rest mesh carried into the target's cage (c, 3) for the
    first guess: by mean value coordinates in the whole cage where they are
    tame (sum of |w| up to WHOLE_CAGE_SUM), which vary smoothly across the
    cross-sections and give the fitting a start without creases; by the
    binding's own region weights where the whole cage passes too close
    (two legs' cages overlapping); the two positions mixed in between
    (mixing the (n, c) weights instead took 0.47-1.58 s against 0.42 s at
    135k vertices, for three more arrays of that size). The whole cage's
    weights are made ALIGN_BLOCK rows at a time and only their positions
    kept: all of them at once were an (n, c) array used once (285 MB at
    135k vertices, 0.3-0.6 s of first touch alone). The region weights
    are made for the rows mixed in only (CagedMesh.weights_of: the cat's
    139 of 7,207), so the source needs no weights of its own."""
    points, out = source.vertices, np.empty((len(source.vertices), 3))
    mix = np.empty((len(points), 1))
    for start in range(0, len(points), ALIGN_BLOCK):
        block = slice(start, start + ALIGN_BLOCK)
        whole = mvc_weights(source.cage.vertices, source.cage.faces, points[block])
        mix[block] = np.clip((abs_row_sums(whole) - WHOLE_CAGE_SUM) / WHOLE_CAGE_SUM_BAND,
                             0.0, 1.0)[:, None]
        out[block] = (1.0 - mix[block]) * (whole @ target_cage)
    wild = np.flatnonzero(mix[:, 0] > 0)
    out[wild] += mix[wild] * (source.weights_of(wild) @ target_cage)
    return out


def _fitted(aligned: np.ndarray, faces: np.ndarray, mesh_edges: np.ndarray,
            marker_rows: np.ndarray, marker_targets: np.ndarray, target: CagedMesh,
            target_tree: TriangleTree, target_features: FeatureNormals,
            diagonal: float) -> tuple[np.ndarray, np.ndarray]:
    """Step 2: the aligned source (vertices (n, 3), outward `faces`, their
    edges) fitted onto the target (its outward faces; its tree and
    normals) over the rounds; (fitted vertices, the target face each was
    last closest to). Its own system and the fitted mesh's tree are gone
    when it returns: the factor alone was 220 MB at 135k vertices, and the
    unfolding takes that memory again instead of fresh."""
    n = len(aligned)
    tv, tf = target.vertices, target.faces
    target_vertex_normals = vertex_normals(tv, tf)
    body = _body(tv, tf, target.rig.markers, diagonal)
    lap_rows, lap_cols, lap_values = _uniform_laplacian(n, mesh_edges)
    detail = scatter_add(lap_rows, lap_values[:, None] * aligned[lap_cols], n)
    current = aligned
    # The fitted mesh's tree lives through the rounds, refitted as it moves.
    fitted_tree = TriangleTree(current, faces)
    forward_faces = backward_faces = None
    # each pair's normals compared at the feature its closest point lies on
    fitted_features = FeatureNormals(current, faces)
    system = FittingSystem((lap_rows, lap_cols, lap_values), detail, faces)
    everywhere = np.arange(n)
    for weight in WEIGHTS:
        # every fitted vertex to its closest target point
        forward = target_tree.closest_points(current, forward_faces)
        forward_faces = forward.face
        keep = ((forward.distance < REJECT_DISTANCE * diagonal) & body[tf[forward.face, 0]] &
                (np.einsum("ij,ij->i", vertex_normals(current, faces),
                           target_features.at(forward)) > 0))
        pulled = np.flatnonzero(keep)
        # every target vertex to its closest point of the fitted surface
        fitted_tree.move(current)
        backward = fitted_tree.closest_points(tv, backward_faces)
        backward_faces = backward.face
        fitted_features = fitted_features.moved(current)
        keep = ((backward.distance < REJECT_DISTANCE * diagonal) & body &
                (np.einsum("ij,ij->i", fitted_features.at(backward),
                           target_vertex_normals) > 0))
        pulling = np.flatnonzero(keep)
        bary = barycentric(backward.points[pulling], current, faces[backward.face[pulling]])
        values, rhs = system.equations(
            [(pulled, weight, forward.points[pulled]),
             (marker_rows, MARKER_WEIGHT, marker_targets),  # markers on markers
             # A piece of the source that nothing pulls (its own prop, where the
             # target's floats apart) stays where it was aligned: the Laplacian
             # alone leaves it free to shift, and the system singular.
             (everywhere, ANCHOR_WEIGHT, aligned)],
            (backward.face[pulling], bary, weight, tv[pulling]))
        # Every round's normal matrix has one pattern (FittingSystem): it
        # is analysed in the first round only, then refactored.
        current = system.solve(values, rhs)
    return current, forward_faces


def cross_parameterize(source: CagedMesh, target: CagedMesh) -> CompatibleMesh:
    """The source rest mesh's connectivity with every vertex placed on the
    target rest mesh's surface (see the module docstring). It reads the
    meshes, skeletons and cages, and the source's weights of a few rows it
    makes itself: each side a Binding, or a CagedMesh (seqmorph.cage.
    binding.cage_mesh) where its weights are not wanted, alike."""
    check_pair(source, target)
    # Normals are compared across the two meshes: each is taken outward
    # (an inside-out source or target flipped 13 % of the triangles).
    target_faces = outward(target.vertices, target.faces)
    if target_faces is not target.faces:
        target = dataclasses.replace(target, faces=target_faces)
    laid = TargetPieces(target)  # the unfolding's disks, laid while the fitting runs
    timings = {}
    start = time.perf_counter()
    aligned = _aligned(source, target.cage.vertices)
    timings["alignment"] = time.perf_counter() - start

    start = time.perf_counter()
    n = len(aligned)
    faces = outward(source.vertices, source.faces)
    tv, tf = target.vertices, target.faces
    diagonal = surface_diagonal(tv, tf)
    mesh_edges = edges(faces, n)
    markers = source.rig.markers >= 0
    marker_rows = source.rig.markers[markers]
    # The target's tree and normals serve every stage; each query starts from its last answer.
    target_tree, target_features = TriangleTree(tv, tf), FeatureNormals(tv, tf)
    current, forward_faces = _fitted(aligned, faces, mesh_edges, marker_rows,
                                     tv[target.rig.markers[markers]], target, target_tree,
                                     target_features, diagonal)
    timings["template fitting"] = time.perf_counter() - start
    start = time.perf_counter()
    projected = target_tree.closest_points(current, forward_faces)
    timings["projection"] = time.perf_counter() - start
    start = time.perf_counter()
    held = np.zeros(n, dtype=bool)
    held[marker_rows] = True
    unfolded = unfold(projected, faces, mesh_edges, held, source.vertices, target, target_tree,
                      target_features, COVER_DISTANCE * diagonal, laid)
    timings["unfolding"] = time.perf_counter() - start
    start = time.perf_counter()
    snapped = snap_to_target_vertices(unfolded, faces, held, tv, tf, target_tree, target_features,
                                      TINY_AREA * diagonal ** 2, COVER_DISTANCE * diagonal)
    timings["snapping"] = time.perf_counter() - start
    projected = _undegenerate(snapped, faces, source, target, TINY_AREA * diagonal ** 2)
    return CompatibleMesh(projected, source.faces.copy(), timings)


def surface_quality(compatible: CompatibleMesh, source: CagedMesh, target: CagedMesh) -> dict:
    """The measures of issue 5, each as a fraction of the target's diagonal
    or of a count: vertices' distance to the target surface (max), target
    vertices (of its faces) farther than 1 % from the compatible surface, flipped and
    degenerate triangles, marker distances (max)."""
    tv, tf = target.vertices, outward(target.vertices, target.faces)
    diagonal = surface_diagonal(tv, tf)
    target_tree = TriangleTree(tv, tf)
    on = target_tree.closest_points(compatible.vertices)
    cover = closest_points(compatible.vertices, compatible.faces, tv[used_vertices(tf, len(tv))])
    flipped = flipped_against(compatible.vertices, outward(source.vertices, compatible.faces),
                              target_tree, FeatureNormals(tv, tf))
    area = areas(compatible.vertices, compatible.faces)
    source_area = areas(source.vertices, source.faces)
    tiny = TINY_AREA * diagonal ** 2
    markers = (source.rig.markers >= 0) & (target.rig.markers >= 0)
    marker_gap = np.linalg.norm(compatible.vertices[source.rig.markers[markers]] -
                                tv[target.rig.markers[markers]], axis=1)
    return {"max distance to target": float(on.distance.max() / diagonal),
            "target vertices beyond 1 %":
                float((cover.distance > COVER_DISTANCE * diagonal).mean()),
            "flipped triangles": float(flipped.mean()),
            "new degenerate triangles": int(((area < tiny) & (source_area >= tiny)).sum()),
            "max marker distance": float(marker_gap.max() / diagonal)}
