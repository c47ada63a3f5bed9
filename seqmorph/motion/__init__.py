"""Steps 6 and 8 of the pipeline (paper Secs. 3.4-3.5): motions read off a
bound sequence and performed by another binding (skeleton, cage and mesh
recovery, Eq. 2), time warping of two skeleton sequences, and blending of
motions along the warp.

May import: seqmorph.cage, seqmorph.skeleton, seqmorph.geometry,
seqmorph._arrays, seqmorph.errors.
"""
