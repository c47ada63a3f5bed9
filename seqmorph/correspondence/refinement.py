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
one solve. The anchor holds the cage transfer's placement (Sumner pins a
vertex; here every vertex is held lightly, by ANCHOR of the Laplacian's
mean diagonal), so the result starts from and keeps the cage result's
place and takes its shape, triangle by triangle, from the source.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..cage.binding import Binding
from ..errors import MeshError
from ..geometry.kernels import TriangleTree
from ..geometry.sparse import CholeskyFactor

__all__ = ["Refinement", "prepare_refinement", "face_correspondence", "refined_frames", "ANCHOR"]

ANCHOR = 1e-3  # weight of the cage result, of the Laplacian's mean diagonal


@dataclasses.dataclass
class Refinement:
    """The per-pair part of the refinement of one output mesh driven by the
    source: the source triangle driving each output triangle (m_o,); the
    source rest triangles' frames, inverted (m_s, 3, 3); the output rest
    triangles' hat-function gradients (m_o, 3 corners, 3), areas (m_o,) and
    plane projectors (m_o, 3, 3); the factored system; the anchor's weight."""

    source: Binding
    output: Binding
    source_face: np.ndarray
    source_inverse: np.ndarray
    gradients: np.ndarray
    areas: np.ndarray
    projectors: np.ndarray
    factor: CholeskyFactor
    anchor: float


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


def _frames(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's two edges and its normal, scaled as Sumner's fourth
    vertex is (so that it shrinks and grows with the triangle), as the
    columns of (..., m, 3, 3), for positions (..., n, 3)."""
    a, b, c = (vertices[..., faces[:, k], :] for k in range(3))
    e1, e2 = b - a, c - a
    n = np.cross(e1, e2)
    n = n / np.sqrt(np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300))
    return np.stack([e1, e2, n], axis=-1)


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
                       anchor: float = ANCHOR) -> Refinement:
    """The per-pair refinement of `output` (the target's binding, or the
    compatible mesh's, seqmorph.cage.binding.bind_on) driven by `source`,
    each output triangle by the source triangle `source_face` names
    (face_correspondence; the same index for the compatible mesh)."""
    ov, of = output.vertices, output.faces
    rest = _frames(source.vertices, source.faces)
    keep = np.abs(np.linalg.det(rest)) > 0
    inverse = np.zeros_like(rest)
    inverse[keep] = np.linalg.inv(rest[keep])    # a degenerate source triangle tells nothing
    gradients, areas, projectors = _vertex_gradients(ov, of)
    # The cotangent Laplacian: sum over triangles of area * grad_a . grad_b.
    block = areas[:, None, None] * np.einsum("tai,tbi->tab", gradients, gradients)
    rows = np.repeat(of, 3, axis=1).ravel()
    cols = np.tile(of, (1, 3)).ravel()
    same = rows == cols
    diagonal = np.bincount(rows[same], block.reshape(-1)[same], len(ov))
    weight = anchor * float(diagonal.mean())
    matrix = (np.concatenate([rows, np.arange(len(ov))]),
              np.concatenate([cols, np.arange(len(ov))]),
              np.concatenate([block.ravel(), np.full(len(ov), weight)]), (len(ov), len(ov)))
    return Refinement(source, output, np.asarray(source_face), inverse, gradients, areas,
                      projectors, CholeskyFactor.spd(matrix), weight)


def refined_frames(refinement: Refinement, source_frames, performed) -> np.ndarray:
    """The output's frames `performed` (F, n_output_input, 3: the cage
    result) refined so that each output triangle deforms as its source
    triangle does in `source_frames` (F, n_source_input, 3), the source
    performing the same motion (see the module docstring)."""
    r = refinement
    source = r.source.weld.merge(np.asarray(source_frames, dtype=np.float64))
    cage = r.output.weld.merge(np.asarray(performed, dtype=np.float64))
    # Each source triangle's deformation gradient S = V_frame V_rest^-1, per frame.
    s = _frames(source, r.source.faces) @ r.source_inverse                    # (F, m_s, 3, 3)
    wanted = r.projectors @ np.swapaxes(s[:, r.source_face], -1, -2)         # P S^T, (F, t, 3, 3)
    # G^T A B: each corner of each triangle gets area * its gradient . the wanted gradient,
    # summed by vertex for every frame at once.
    corner = (r.areas[:, None, None] * r.gradients) @ wanted                 # (F, t, 3, 3)
    corner = corner.transpose(1, 2, 0, 3).reshape(-1, len(cage) * 3)
    order = np.argsort(r.output.faces.ravel(), kind="stable")
    starts = np.searchsorted(r.output.faces.ravel()[order], np.arange(len(r.output.vertices)))
    rhs = np.add.reduceat(corner[order], starts, axis=0)                      # (n, 3F)
    rhs += r.anchor * cage.transpose(1, 0, 2).reshape(len(r.output.vertices), -1)
    solved = r.factor.solve(rhs).reshape(len(r.output.vertices), len(cage), 3)
    return r.output.weld.spread(solved.transpose(1, 0, 2))
