"""seqmorph: morph one animated mesh into another.

numpy in, numpy out. The kernels run in C (seqmorph._core) without the GIL.
"""
from . import io
from .cage.binding import Binding, bind, bind_pair, build_cage, extract_cages
from .cage.build import Cage, check_compatible
from .errors import (CacheWarning, FormatError, MeshError, RigError, SeqmorphError, SizeError,
                     SolverError)
from .geometry.kernels import cage_deform, mvc_weights, winding_numbers
from .geometry.sparse import CholeskyFactor, LUFactor
from .morph import MorphPair, MorphResult, MorphSession, morph, prepare
from .motion.blend import blend, weight_curve
from .motion.fidelity import PoseFidelity, pose_fidelity
from .motion.timewarp import timewarp
from .skeleton.armature import rig_from_bones
from .skeleton.joints import Skeleton, locate_joints
from .skeleton.rig import Rig, check_same_tree, load_rig, save_rig
from .transfer import transfer

__version__ = "0.1.0"

__all__ = ["io", "mvc_weights", "cage_deform", "winding_numbers", "CholeskyFactor", "LUFactor",
           "Rig", "load_rig", "save_rig", "check_same_tree", "rig_from_bones", "Skeleton", "locate_joints",
           "Cage", "build_cage", "check_compatible", "Binding", "bind", "bind_pair", "extract_cages",
           "transfer", "pose_fidelity", "PoseFidelity", "timewarp", "blend", "weight_curve",
           "prepare", "morph", "MorphPair", "MorphSession",
           "MorphResult",
           "SeqmorphError", "MeshError", "SolverError", "FormatError", "RigError", "SizeError",
           "CacheWarning"]
