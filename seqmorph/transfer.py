"""Skeleton-driven cage-based deformation transfer (DESIGN.md step 6, paper
Sec. 3.5, Eq. 2, Fig. 7): the motion of a source mesh sequence performed by
a target rest mesh whose rig has the same joint tree.

The source sequence is read as a Motion (seqmorph.motion.motion: each
joint's turn from its rest frame in the character's ground frame, each
bone's stretch, the root's travel, each cage vertex's relative change in
its joint frame, the turns of the rings where limbs leave the trunk) and
the target performs it: skeleton recovery (each target joint turned about
its body's axes as the source's is, the target's own bones stretched as the
source's, root travel scaled by skeleton size), cage recovery (Eq. 2: the
target cage's rest offsets turned with their joints, those rings turned as
the source's, plus the source's changes scaled to the target's local
size), and mesh
recovery (W_t Q_t, all frames in one product, the cages seated so the
mesh's joints sit on the posed skeleton: seqmorph.motion.seating).
Transferring a sequence onto its own rest mesh gives back its cage
representation exactly; onto another, the source's cage changes are
softly bounded (seqmorph.motion.motion.CHANGE_LIMIT).
"""
from __future__ import annotations

import numpy as np

from .cage.binding import Binding, check_pair, checked_frames
from .correspondence.refinement import face_correspondence, prepare_refinement, refined_frames
from .correspondence.xparam import cross_parameterize
from .motion.motion import Pose, motion_of, perform, pose_of
from .motion.placement import placement

__all__ = ["transfer", "transfer_skeleton", "cage_transfer"]


def transfer_skeleton(source: Binding, target: Binding, frames) -> Pose:
    """The target skeleton posed like the source sequence `frames`."""
    check_pair(source, target)
    return pose_of(target, motion_of(source, checked_frames(source, frames)))


def cage_transfer(source: Binding, target: Binding, frames, guard: bool = True,
                  cages: np.ndarray | None = None) -> tuple[np.ndarray, Pose]:
    """transfer without refinement, (F, n_target, 3), and the posed target
    skeleton its cages are seated on (what a refinement is seated on too),
    from one reading of the source's motion; `guard`: see motion.perform;
    `cages`: the source frames' cage sequence, where the caller has it."""
    check_pair(source, target)
    motion = motion_of(source, checked_frames(source, frames), cages)
    return perform(target, motion, guard=guard), pose_of(target, motion)


def transfer(source: Binding, target: Binding, frames, *, refine: bool = False,
             compatible=None):
    """The target rest mesh performing the source sequence `frames`
    (F, n_source, 3, with the source rest mesh's connectivity): (F, n_target, 3).

    `source` and `target` are the two meshes' bindings (`seqmorph.bind`),
    computed once and reusable; their rigs must have the same joint tree
    (RigError naming the first joint that differs otherwise).

    With `refine`, the cage result is refined triangle by triangle so
    the target deforms as the source does (seqmorph.correspondence.
    refinement), through the pair's compatible mesh: `compatible`, its
    vertices (seqmorph.MorphPair.compatible.vertices, kept in a cache by
    seqmorph.prepare), or made here (seqmorph.correspondence.xparam) when
    it is not given."""
    performed, pose = cage_transfer(source, target, frames, guard=not refine)
    if not refine:
        return performed
    if compatible is None:
        compatible = cross_parameterize(source, target).vertices
    faces = face_correspondence(source, target, np.asarray(compatible, dtype=np.float64))
    refinement = prepare_refinement(source, target, faces, placement=placement(source, target))
    return refined_frames(refinement, frames, performed, pose)
