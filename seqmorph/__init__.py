"""seqmorph: morph one animated mesh into another.

numpy in, numpy out. The kernels run in C (seqmorph._core) without the GIL.

Threads: the kernels' OpenMP threads wait passively (OMP_WAIT_POLICY, unless
set): spinning ones took the core a Blender session, a render or another
job needed, and made the compatible mesh twice as slow with one core busy
(3.1 s quiet, 6.2 s busy; passive: 3.5 s busy). SEQMORPH_THREADS=N, or
seqmorph.set_threads(N), sets how many threads they use. OpenBLAS's pool
(numpy's dense products and LAPACK) runs one thread unless the user set
OPENBLAS_NUM_THREADS: seqmorph sets it, before numpy loads OpenBLAS, and
sets the pool of an OpenBLAS numpy loaded already. Its products are small
beside its own kernels, and the pool's threads spin between them, which
cost more than they gave (Strategy I cat -> lion, cold: 0.60 s quiet
either way; with one core busy 1.2 s with two BLAS threads, 0.56 s with
one; xparam no faster with two).
"""
import os as _os

from ._allocator import tune_in_place as _tune_in_place

_tune_in_place()  # a `python -m seqmorph` command: before numpy loads (seqmorph/_allocator.py)
_os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")  # read when _core loads OpenMP
_ONE_BLAS_THREAD = "OPENBLAS_NUM_THREADS" not in _os.environ
if _ONE_BLAS_THREAD:  # read when numpy loads OpenBLAS, if it has not yet
    _os.environ["OPENBLAS_NUM_THREADS"] = "1"

from . import io  # noqa: E402
from .cage.binding import Binding, bind, bind_pair, build_cage, extract_cages
from .cage.build import Cage, check_compatible
from .cage.fitting import fit_to_frames
from .errors import (ArgumentError, CacheWarning, FormatError, MeshError, RigError,
                     RigWarning, SeqmorphError, SizeError, SolverError)
from .geometry.kernels import cage_deform, mvc_weights, set_threads, winding_numbers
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

if _ONE_BLAS_THREAD:  # numpy may have loaded OpenBLAS before seqmorph
    from . import _core as _blas

    _blas.set_blas_threads(1)

if _os.environ.get("SEQMORPH_THREADS"):
    try:
        set_threads(int(_os.environ["SEQMORPH_THREADS"]))
    except ValueError:
        import warnings as _warnings

        _warnings.warn(f"SEQMORPH_THREADS={_os.environ['SEQMORPH_THREADS']!r}: not a count of "
                       "threads from 1; left as it was", RuntimeWarning, stacklevel=2)

__all__ = ["io", "set_threads", "mvc_weights", "cage_deform", "winding_numbers", "CholeskyFactor",
           "LUFactor",
           "Rig", "load_rig", "save_rig", "check_same_tree", "rig_from_bones", "Skeleton", "locate_joints",
           "Cage", "build_cage", "check_compatible", "Binding", "bind", "bind_pair", "extract_cages",
           "fit_to_frames",
           "transfer", "pose_fidelity", "PoseFidelity", "timewarp", "blend", "weight_curve",
           "prepare", "morph", "MorphPair", "MorphSession",
           "MorphResult",
           "SeqmorphError", "ArgumentError", "MeshError", "SolverError", "FormatError", "RigError",
           "SizeError", "CacheWarning", "RigWarning"]
