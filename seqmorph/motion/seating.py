"""Seating a performed cage so the mesh's joints sit on the skeleton that
posed it (issue 17: where the lost joint rotations went).

A skeleton performing a motion carries the source's joint turns exactly,
but the mesh that follows its cage does not put its joints there: the
joints read off it (cross-section centroids, tip-region means: seqmorph.
skeleton.joints) sit off the posed ones, most at short bones and bent
joints, where a cross-section's points take their weights from the cage
rings on both sides. On a lion performing a cat's poses the knee read off
the mesh lay 10-33 % of the thigh's length from the posed knee, and its
bone turned 17 degrees from the source's on average.

seat_cages changes each frame's cage by the least amount (in the sum of
squared cage-vertex moves) that puts every section and end joint read off
the reconstructed mesh on the posed one. A joint read off the mesh is
linear in the cage (mesh = W Q) but for the section's length weights;
those are taken from the cage as it stands and the change found again,
SEATING_ROUNDS times. A raised joint's centroid is seated where the
raise puts the joint on the posed one. Branch and virtual joints follow
their neighbours.

Only for a motion played on another mesh than the one it was read off: on
its own mesh a sequence gets its cage representation back exactly.
"""
from __future__ import annotations

import numpy as np

from ..cage.binding import Binding
from ..geometry.cross_section import centroid_weights

__all__ = ["seat_cages"]

SEATING_ROUNDS = 2    # the second round settles the length weights (0.03 % of the diagonal left)
SEATING_RIDGE = 1e-9  # of the mean diagonal of A A^T: two joints with one row stay solvable
SEATING_CHUNK = 256   # frames seated at once: bounds the (frames, joints, cage) rows' memory


def _joint_rows(binding: Binding):
    """The section and end joints, in the order of their rows; the weights
    over the cage vertices of every section's points, stacked (k_all, c),
    with each section's slice and whether it is closed; the end joints'
    rows over the cage vertices (E, c)."""
    skeleton, w = binding.skeleton, binding.weights
    joints, points, slices, start = [], [], [], 0
    for j, s in skeleton.sections.items():
        points.append((1 - s.t)[:, None] * w[s.edges[:, 0]] + s.t[:, None] * w[s.edges[:, 1]])
        slices.append((slice(start, start + len(s.t)), s.closed))
        start += len(s.t)
        joints.append(j)
    joints += list(skeleton.regions)
    ends = np.array([w[region].mean(axis=0) for region in skeleton.regions.values()])
    return (joints, np.concatenate(points) if points else np.empty((0, w.shape[1])), slices,
            ends.reshape(len(skeleton.regions), w.shape[1]))


def seat_cages(binding: Binding, positions, cages) -> np.ndarray:
    """`cages` (F, c, 3) of `binding` (bound on its own mesh) changed least
    so that the joints read off binding.reconstruct(result) sit at
    `positions` (F, J, 3) (see the module docstring)."""
    joints, points, slices, ends = _joint_rows(binding)
    out = np.array(cages, dtype=np.float64)
    if not joints:
        return out
    wanted = binding.skeleton.wanted_centres(positions, joints)            # (F, K, 3)
    for start in range(0, len(out), SEATING_CHUNK):
        block = slice(start, start + SEATING_CHUNK)
        out[block] = _seated(points, slices, ends, wanted[block], out[block])
    return out


def _seated(points, slices, ends, wanted, cages) -> np.ndarray:
    """seat_cages for a block of frames: cages (F, c, 3) to wanted (F, K, 3)."""
    out = cages.copy()
    end_rows = np.broadcast_to(ends, (len(out),) + ends.shape)
    for _ in range(SEATING_ROUNDS):
        at = points @ out                                                   # (F, k_all, 3)
        centroid_rows = [centroid_weights(at[:, part], closed)[:, None] @ points[part]
                         for part, closed in slices]                        # each (F, 1, c)
        a = np.concatenate(centroid_rows + [end_rows], axis=1)              # (F, K, c)
        gram = a @ np.swapaxes(a, 1, 2)                                      # (F, K, K)
        diagonal = np.arange(gram.shape[1])
        gram[:, diagonal, diagonal] += (SEATING_RIDGE * np.trace(gram, axis1=1, axis2=2) /
                                        gram.shape[1])[:, None]
        out += np.swapaxes(a, 1, 2) @ np.linalg.solve(gram, wanted - a @ out)
    return out
