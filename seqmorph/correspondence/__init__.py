"""Step 7 of the pipeline (paper Sec. 3.3): the compatible mesh G_c, the
source's connectivity on the target's surface, by cage alignment,
template fitting, mean value parameterization of the target's pieces
(unfolding) and snapping.

May import: seqmorph.cage, seqmorph.skeleton, seqmorph.geometry,
seqmorph._arrays, seqmorph.errors.
"""
