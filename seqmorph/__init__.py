"""seqmorph: morph one animated mesh into another.

numpy in, numpy out. The kernels run in C (seqmorph._core) without the GIL.
"""
from . import io
from .errors import FormatError, MeshError, RigError, SeqmorphError, SolverError
from .kernels import cage_deform, mvc_weights
from .rig import Rig, check_same_tree, load_rig, save_rig
from .sparse import CholeskyFactor, LUFactor

__version__ = "0.1.0"

__all__ = ["io", "mvc_weights", "cage_deform", "CholeskyFactor", "LUFactor",
           "Rig", "load_rig", "save_rig", "check_same_tree",
           "SeqmorphError", "MeshError", "SolverError", "FormatError", "RigError"]
