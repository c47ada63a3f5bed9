"""A binding's weights fitted to frames of its own mesh, for that mesh to
play its own motion with (past the paper, which keeps the rest pose's mean
value coordinates throughout).

The weights built from the rest pose alone (seqmorph.cage.weights) follow
what the rest shape predicts: skin carried by the cage nearest it. Where a
sequence does more than that, no cage sequence reproduces it with them: a
skirt's front lifted by the knee behind it, a leg's skin sliding against
the chest. Given frames V_f and the cages Q_f extracted from them with the
rest weights (the cages every motion is read from, unchanged), each
vertex's weights are fitted again:

    min over w_i   sum_f |Q_f^T w_i - v_fi|^2 + mu |w_i - w0_i|^2

with w_i kept on its rest weights' cage vertices (its region's cage and
the blends across its borders: a belly vertex still never takes weight
from a leg), and exactly, as constraints, summing to 1 (the mesh moves
with the cage as one) and reproducing the rest mesh from the rest cage
(w_i^T P = its rest position). mu pulls towards the rest weights: FIT_PULL
times the cage vertices' mean squared distance from their frame's cage
centre, summed over the frames (the mean diagonal of sum_f Q_f Q_f^T with
each Q_f centred, so the fit does not change as the sequence moves away
from the origin); vertices sharing one set of cage vertices are solved
together in its constraints' null space. A vertex whose fitted weights
pass FIT_SUM_LIMIT in sum of |w| (or its rest weights' sum, when that is
larger) is moved back towards its rest weights until it does not, so a
motion not in the frames cannot throw it far.

The fitted binding plays the motions read off the frames of the binding it
was fitted from as its own (Binding.fitted_from; seqmorph.motion.motion),
and reads motions as that one does: it extracts cages with the rest
weights (extract_cages), so a transfer from it is the transfer from the
rest binding. A morph or blend plays the source's geometry with it, the
source's own motion and, weighted in, the other's: the held-out figures
below are what keeps a motion outside the frames from going wrong on it.

Measured (representation error: each frame rebuilt from its cages; mean /
max % of the bounding-box diagonal; bound at frame 0): horse-gallop 0.197 /
4.05 -> 0.049 / 0.84, samba 0.203 / 4.36 -> 0.049 / 1.23. Fitted to
samba's first half only, its second half (poses not in the fit) 0.305 /
4.36 -> 0.201 / 2.39; to its first quarter, the rest 0.258 / 4.36 -> 0.240
/ 4.13 (bound at frame 18: 6.42 -> 5.22 %). FIT_PULL 1e-2, 1e-3, 1e-4 gave
samba's second half a max of 2.55, 2.39, 2.26 %, and the horse a largest
sum |w| of 2.28, 2.82 and 3.00 (the limit); 3e-3 gave 2.48 % and 2.38.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import as_float64, check_shape, side_by_side
from .binding import Binding, check_finite, checked_frames, extract_cages

__all__ = ["fit_to_frames", "FIT_PULL", "FIT_SUM_LIMIT"]

FIT_PULL = 1e-3
FIT_SUM_LIMIT = 3.0
CONSTRAINT_RANK = 1e-10  # a singular value below this of the largest: a dependent constraint
LIMIT_STEPS = 40         # bisection steps moving a vertex back towards its rest weights


def fit_to_frames(binding: Binding, frames, name: str = "frames",
                  cages: np.ndarray | None = None) -> Binding:
    """The binding with its weights fitted to `frames` (F, n_input, 3), a
    sequence of its own mesh (see the module docstring); a binding fitted
    before is fitted again from its rest binding's weights. `name` names
    the frames in an error; `cages`: those extracted from them
    (extract_cages), where the caller has them."""
    binding = binding.rest_binding
    q = checked_frames(binding, frames, name)
    if cages is None:
        cages = extract_cages(binding, q)
    cages = as_float64(cages, "cages")
    check_shape(cages, "cages", (len(q), len(binding.cage.vertices), 3))
    check_finite(cages, "cages")
    merged = binding.weld.merge(q)                                       # (F, n, 3)
    rest = binding.weights
    flat = side_by_side(cages)                                          # (c, 3F)
    gram = flat @ flat.T
    # the pull's scale from the cages about their centre in each frame, so
    # that the fit is the same wherever the sequence stands
    centred = cages - cages.mean(axis=1, keepdims=True)
    pull = FIT_PULL * float(np.einsum("fci,fci->", centred, centred)) / len(gram)
    support = rest != 0
    packed = np.packbits(support, axis=1)
    _, first, group = np.unique(packed.view(np.dtype((np.void, packed.shape[1]))).ravel(),
                                return_index=True, return_inverse=True)
    fitted = rest.copy()
    for index, row in enumerate(first):
        ids = np.flatnonzero(group == index)
        cols = np.flatnonzero(support[row])
        constraints = np.vstack([np.ones(len(cols)), binding.cage.vertices[cols].T])  # (4, k)
        _, singular, basis = np.linalg.svd(constraints)
        rank = int((singular > CONSTRAINT_RANK * singular[0]).sum())
        free = basis[rank:].T                                            # (k, k - rank)
        if free.shape[1] == 0:
            continue  # the constraints leave these vertices no freedom
        start = rest[np.ix_(ids, cols)].T                                # (k, m)
        local = gram[np.ix_(cols, cols)]
        # sum_f Q_f (v_f - Q_f^T w0) for every vertex of the group, (k, m)
        residual = (np.tensordot(cages[:, cols], merged[:, ids], axes=([0, 2], [0, 2])) -
                    local @ start)
        system = free.T @ local @ free + pull * np.eye(free.shape[1])
        fitted[np.ix_(ids, cols)] = (start + free @ np.linalg.solve(system,
                                                                    free.T @ residual)).T
    fitted = _limited(rest, fitted)
    quality = dataclasses.replace(binding.quality,
                                  max_abs_sum=float(np.abs(fitted).sum(axis=1).max()))
    return dataclasses.replace(binding, weights=fitted, quality=quality, derived={},
                               fitted_from=binding)


def _limited(rest: np.ndarray, fitted: np.ndarray) -> np.ndarray:
    """`fitted` with each row whose sum of |w| passes FIT_SUM_LIMIT (or its
    rest row's sum, when larger) moved back along the way to its rest row
    until it does not: the sum is convex along that way, so the farthest
    point within the limit is found by bisection. Every point of the way
    keeps the constraints, which both ends meet."""
    limit = np.maximum(FIT_SUM_LIMIT, np.abs(rest).sum(axis=1))
    over = np.flatnonzero(np.abs(fitted).sum(axis=1) > limit)
    if over.size == 0:
        return fitted
    start, step = rest[over], fitted[over] - rest[over]
    low, high = np.zeros(len(over)), np.ones(len(over))
    for _ in range(LIMIT_STEPS):
        middle = 0.5 * (low + high)
        within = np.abs(start + middle[:, None] * step).sum(axis=1) <= limit[over]
        low, high = np.where(within, middle, low), np.where(within, high, middle)
    out = fitted.copy()
    out[over] = start + low[:, None] * step
    return out
