"""Steps 3-5 of the pipeline (paper Sec. 3.2, [CF14]): the mesh cut into
regions by its cross-sections, the skeleton-driven cage, the binding of
the mesh to it (mean value coordinates), cage sequences extracted from a
mesh sequence, and bindings kept on disk.

May import: seqmorph.skeleton, seqmorph.geometry, seqmorph.io,
seqmorph._arrays, seqmorph.errors.
"""
