"""Mesh sequence files: OBJ meshes and sequences, PC2 and MDD point caches,
and the atomic writing every output goes through.

May import: numpy, seqmorph._arrays, seqmorph.errors.
"""
from .obj import read_obj, write_obj
from .pointcache import PointCache, read_mdd, read_pc2, write_mdd, write_pc2
from .sequence import MeshSequence, read_sequence, write_sequence

__all__ = ["read_obj", "write_obj", "MeshSequence", "read_sequence", "write_sequence",
           "PointCache", "read_pc2", "write_pc2", "read_mdd", "write_mdd"]
