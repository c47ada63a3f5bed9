"""Step 1-2 of the pipeline (paper Sec. 3.2): rigs (joint trees with
marker vertices), the standard quadruped and biped, rigs made from an
armature's bones, joints located on a mesh from its markers (and replayed
on every frame), and the local joint frames.

May import: seqmorph.geometry, seqmorph.io, seqmorph._arrays,
seqmorph.errors.
"""
