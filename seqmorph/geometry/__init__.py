"""Geometry under every stage: the C kernels' numpy wrappers (mean value
coordinates, cage deformation, winding numbers, rays, closest points,
components, plane untangling), sparse factorizations, per-triangle
measures, rotations, convex hulls, plane cross-sections, surface nets and
primitive surfaces.

May import: numpy, seqmorph._core, seqmorph._arrays, seqmorph.errors.
Nothing here knows about rigs, cages or motions.
"""
