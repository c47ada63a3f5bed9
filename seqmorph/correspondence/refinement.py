"""Deformation-gradient refinement of a transfer (Sumner & Popovic 2004,
in the gradient form of Botsch et al. 2006), from the dense correspondence
the compatible mesh gives, with no markers beyond the rig's.

The compatible mesh G_c lies on the target with the source's triangles, so
each target triangle corresponds to the source triangle of G_c under its
centre. For every frame, each source triangle's deformation gradient S
(rest to frame, its normal as the third edge) is what the corresponding
target triangle should do: the target's vertices X minimise

    sum over target triangles t of  area_t |grad_t X - S_t P_t|^2
        + anchor |X - X_cage|^2,

where grad_t X is X's gradient on the rest triangle t and P_t projects onto
its plane: a Poisson system whose matrix (the cotangent Laplacian plus the
anchor) is the same for every frame, factored once (CHOLMOD), each frame
one solve; the right-hand side is a fixed sparse map of the source's
positions and triangle normals (prepare_refinement), so a frame costs two
sparse products and a solve.

The anchor holds the cage transfer's placement (Sumner pins a vertex; here
every vertex is held, by ANCHOR of the Laplacian's mean diagonal). It only
has to fix the translation the gradients leave free, and it is kept that
weak: bending a long limb or a tail costs the gradient term little, so a
heavier anchor (1e-3 was tried) held the limbs near the cage result's
bends and the refinement lost the very rotations it is for (a tail that
should curl round the body stayed out). At ANCHOR a source turned and
scaled as a whole gives the output turned and scaled to 3e-5 of its size.

The gradients fix the shape but leave short bones free to drift: on a
lion performing a cat's poses the joints read off the refined mesh turned
7.5 degrees from the cat's on average. Given the posed skeleton, the
refined mesh is seated on it: its joints read off the mesh (section
centroids, tip-region means) are moved onto the posed ones by the least
change of the solve's energy, X = X0 + Z (J Z)^-1 (x - read(X0)), J the
reading as a linear map with the rest sections' length weights held
(Skeleton.reading_rows), Z = M^-1 J^T, repeated SEAT_ROUNDS times as the
lengths move. Z costs one solve per joint, once; a frame, (K, K) solves.
Where the gradients already put the joints there (a sequence refined onto
its own mesh) nothing moves. A compatible mesh (bound on another mesh's
skeleton) is not seated.

A source gradient is a turn in the source's world: the output triangles
take it where they stand in the source's frame, so an output that faces
another way (or is in other units) is refined placed into the source's
frame (`placement`, seqmorph.motion.placement) and given back in its own.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import as_float64, check_shape
from ..cage.binding import Binding
from ..errors import MeshError
from ..geometry.kernels import TriangleTree
from ..geometry.similarity import Similarity
from ..geometry.sparse import CholeskyFactor, SparseRows

__all__ = ["Refinement", "prepare_refinement", "face_correspondence", "refined_frames", "ANCHOR"]

ANCHOR = 1e-8  # weight of the cage result, of the Laplacian's mean diagonal (see above)
SEAT_ROUNDS = 2  # seating steps per frame: the second settles the sections' lengths


@dataclasses.dataclass
class Refinement:
    """The per-pair part of the refinement of one output mesh driven by the
    source, everything that does not change from frame to frame: the
    right-hand side of each frame is `edges` times the source's (welded)
    positions plus `normals` times the scaled normals of the source
    triangles `faces` (both sparse, rows by output vertex: see
    refined_frames), plus the anchor's weight times the cage result; the
    factored system; the placement of the output's frame in the source's."""

    source: Binding
    output: Binding
    faces: np.ndarray
    edges: SparseRows
    normals: SparseRows
    factor: CholeskyFactor
    anchor: float
    placement: Similarity
    seat: tuple | None  # (joints (K,), Z (n, K), J Z (K, K)), None when not seated


def face_correspondence(source: Binding, target: Binding, compatible_vertices) -> np.ndarray:
    """The source triangle (m_target,) of each target triangle: the one of
    the compatible mesh (the source's welded faces on the target's surface)
    under its centre."""
    g_c = np.asarray(compatible_vertices, dtype=np.float64)
    if g_c.shape != source.vertices.shape:
        raise MeshError(f"compatible mesh: {len(g_c)} vertices, the source has "
                        f"{len(source.vertices)}; make it for this pair")
    centres = target.vertices[target.faces].mean(axis=1)
    return TriangleTree(g_c, source.faces).closest_points(centres).face


def _scaled_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's normal scaled by the square root of twice its area,
    as Sumner's fourth vertex is (so that it grows with the triangle's
    edges), (..., m, 3) for positions (..., n, 3)."""
    a, b, c = (vertices[..., faces[:, k], :] for k in range(3))
    e1, e2 = b - a, c - a
    n = np.stack([e1[..., 1] * e2[..., 2] - e1[..., 2] * e2[..., 1],
                  e1[..., 2] * e2[..., 0] - e1[..., 0] * e2[..., 2],
                  e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]], axis=-1)
    return n / np.sqrt(np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300))


def _vertex_gradients(vertices: np.ndarray, faces: np.ndarray):
    """Per triangle the gradients (m, 3 corners, 3) of its three hat
    functions, its area (m,) and its plane's projector (m, 3, 3)."""
    p = vertices[faces]                                      # (m, 3, 3)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    double = np.linalg.norm(normal, axis=1)
    unit = normal / np.maximum(double, 1e-300)[:, None]
    # grad of corner k's hat = (unit x opposite edge) / (2 area)
    opposite = np.stack([p[:, 2] - p[:, 1], p[:, 0] - p[:, 2], p[:, 1] - p[:, 0]], axis=1)
    gradients = np.cross(unit[:, None], opposite) / np.maximum(double, 1e-300)[:, None, None]
    projectors = np.eye(3) - unit[:, :, None] * unit[:, None, :]
    return gradients, 0.5 * double, projectors


def prepare_refinement(source: Binding, output: Binding, source_face: np.ndarray,
                       anchor: float = ANCHOR, placement: Similarity | None = None
                       ) -> Refinement:
    """The per-pair refinement of `output` (the target's binding, or the
    compatible mesh's, seqmorph.cage.binding.bind_on) driven by `source`,
    each output triangle by the source triangle `source_face` names
    (face_correspondence; the same index for the compatible mesh), the
    output placed into the source's frame by `placement` (none: it stands
    in it already).

    Each source triangle's gradient is S = E R^-1, E its frame's edges
    and scaled normal as columns, R the same at rest; output triangle t
    wants P_t S^T (P_t: onto its plane), and vertex v of t gets
    area_t grad_v . P_t S^T on its right-hand side. That is K E^T with
    K = area_t grad_v^T P_t R^-T fixed, so the edges' part is a fixed
    sparse matrix of the source's positions and the normals' part one of
    the source's normals."""
    placement = Similarity.identity() if placement is None else placement
    ov, of = placement.apply(output.vertices), output.faces
    sv, sf = source.vertices, source.faces
    used, face_of = np.unique(np.asarray(source_face), return_inverse=True)
    corners = sf[used][face_of]                                         # (t, 3)
    a, b, c = (sv[corners[:, k]] for k in range(3))
    rest = np.stack([b - a, c - a, _scaled_normals(sv, corners.astype(np.int64))], axis=-1)
    keep = np.abs(np.linalg.det(rest)) > 0
    inverse = np.zeros_like(rest)
    inverse[keep] = np.linalg.inv(rest[keep])    # a degenerate source triangle tells nothing
    gradients, areas, projectors = _vertex_gradients(ov, of)
    k = areas[:, None, None] * gradients @ projectors @ np.swapaxes(inverse, -1, -2)  # (t, 3, 3)
    # Corner (t, i): K[t, i, 0] (x_b - x_a) + K[t, i, 1] (x_c - x_a) + K[t, i, 2] n.
    # (t, output corner, source corner a, b, c): rows, columns and values.
    rows = np.repeat(of[:, :, None], 3, axis=2)
    columns = np.broadcast_to(corners[:, None, :], rows.shape)
    values = np.stack([-(k[:, :, 0] + k[:, :, 1]), k[:, :, 0], k[:, :, 1]], axis=2)
    edge_rows = SparseRows((rows.ravel(), columns.ravel(), values.ravel(), (len(ov), len(sv))))
    normal_rows = SparseRows((of.ravel(), np.repeat(face_of, 3), k[:, :, 2].ravel(),
                              (len(ov), len(used))))
    # The cotangent Laplacian: sum over triangles of area * grad_a . grad_b.
    block = areas[:, None, None] * np.einsum("tai,tbi->tab", gradients, gradients)
    lap_rows = np.repeat(of, 3, axis=1).ravel()
    lap_cols = np.tile(of, (1, 3)).ravel()
    same = lap_rows == lap_cols
    diagonal = np.bincount(lap_rows[same], block.reshape(-1)[same], len(ov))
    weight = anchor * float(diagonal.mean())
    matrix = (np.concatenate([lap_rows, np.arange(len(ov))]),
              np.concatenate([lap_cols, np.arange(len(ov))]),
              np.concatenate([block.ravel(), np.full(len(ov), weight)]), (len(ov), len(ov)))
    factor = CholeskyFactor.spd(matrix)
    return Refinement(source, output, sf[used], edge_rows, normal_rows, factor, weight, placement,
                      _seat(output, factor))


def _seat(output: Binding, factor: CholeskyFactor) -> tuple | None:
    """The joint map J, Z = M^-1 J^T and J Z of the module docstring, for an
    output on its own skeleton; None otherwise."""
    if not output.own_skeleton:
        return None
    (rows, cols, values, shape), joints = output.skeleton.reading_rows(output.vertices)
    if shape[0] == 0:
        return None
    transposed = np.zeros((shape[1], shape[0]))
    np.add.at(transposed, (cols, rows), values)
    spread = factor.solve(transposed)
    gram = SparseRows((rows, cols, values, shape)).times(spread)
    return joints, spread, gram + 1e-12 * np.trace(gram) / len(gram) * np.eye(len(gram))


def refined_frames(refinement: Refinement, source_frames, performed,
                   skeleton_pose=None) -> np.ndarray:
    """The output's frames `performed` (F, n_output_input, 3: the cage
    result) refined so that each output triangle deforms as its source
    triangle does in `source_frames` (F, n_source_input, 3), the source
    performing the same motion, and seated on the output's posed joint
    positions `skeleton_pose` (F, J, 3) when given (see the module
    docstring)."""
    r = refinement
    source = r.source.weld.merge(np.asarray(source_frames, dtype=np.float64))
    cage = r.placement.apply(r.output.weld.merge(np.asarray(performed, dtype=np.float64)))
    count = len(cage)

    def side_by_side(x: np.ndarray) -> np.ndarray:          # (F, k, 3) -> (k, 3F)
        return x.transpose(1, 0, 2).reshape(x.shape[1], -1)

    def side_by_side_inverse(x: np.ndarray, frames: int) -> np.ndarray:  # (k, 3F) -> (F, k, 3)
        return x.reshape(len(x), frames, 3).transpose(1, 0, 2)

    rhs = (r.edges.times(side_by_side(source)) +
           r.normals.times(side_by_side(_scaled_normals(source, r.faces))) +
           r.anchor * side_by_side(cage))
    solved = side_by_side_inverse(r.factor.solve(rhs), count)
    if r.seat is not None and skeleton_pose is not None:
        pose = as_float64(skeleton_pose, "skeleton_pose")
        check_shape(pose, "skeleton_pose", (count, len(r.output.rig), 3))
        if not np.isfinite(pose).all():
            raise ValueError("skeleton_pose: contains NaN or infinite coordinates")
        joints, spread, gram = r.seat
        skeleton = r.output.skeleton
        wanted = skeleton.wanted_centres(r.placement.apply(pose), joints)    # (F, K, 3)
        for _ in range(SEAT_ROUNDS):
            miss = side_by_side(wanted - skeleton.read_centres(solved, joints))  # (K, 3F)
            solved += side_by_side_inverse(spread @ np.linalg.solve(gram, miss), count)
    return r.output.weld.spread(r.placement.inverse().apply(solved))
