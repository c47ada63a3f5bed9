"""Bindings on disk, for caches (seqmorph.prepare's `cache`, the Blender
add-on's folder beside the .blend): one .npz file holding every array of the
binding and a JSON manifest of how they nest.

No pickle: a cache file beside a .blend may come from anywhere, and loading
one must never run code. The manifest can only name the dataclasses listed
in _TYPES; anything else, a damaged or changed file (seqmorph.io.cache_file
checks its digest), reads as absent (None), and the binding is computed
again.
"""
from __future__ import annotations

import dataclasses
import json
import os

import numpy as np

from ..geometry.cross_section import CrossSection
from ..geometry.weld import Weld
from ..io.cache_file import load_entry, save_entry
from ..skeleton.joints import Skeleton
from ..skeleton.rig import Rig
from .binding import Binding
from .build import Cage, CageRegion
from .limb_roots import LimbRoots
from .weights import WeightQuality

__all__ = ["save_binding", "load_binding"]

_TYPES = {cls.__name__: cls for cls in (Binding, Skeleton, CrossSection, Cage, CageRegion,
                                        LimbRoots, WeightQuality, Weld, Rig)}
_FORMAT = "seqmorph-binding-5"  # 5: up to eight bulges a branch; older caches are made again


def _encode(value, arrays: dict):
    if isinstance(value, np.ndarray):
        key = f"a{len(arrays)}"
        arrays[key] = value
        return {"array": key}
    if dataclasses.is_dataclass(value):
        return {"dataclass": type(value).__name__,
                "fields": {f.name: _encode(getattr(value, f.name), arrays)
                           for f in dataclasses.fields(value) if f.metadata.get("stored", True)}}
    if isinstance(value, dict):
        return {"dict": [[_encode(k, arrays), _encode(v, arrays)] for k, v in value.items()]}
    if isinstance(value, (list, tuple)):
        return {type(value).__name__: [_encode(v, arrays) for v in value]}
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        return {"value": value}
    raise TypeError(f"a binding cannot hold a {type(value).__name__}")


def _decode(node, arrays):
    if "array" in node:
        return arrays[node["array"]]
    if "dataclass" in node:
        cls = _TYPES[node["dataclass"]]  # KeyError for any other name: refused
        return cls(**{name: _decode(v, arrays) for name, v in node["fields"].items()})
    if "dict" in node:
        return {_decode(k, arrays): _decode(v, arrays) for k, v in node["dict"]}
    if "list" in node:
        return [_decode(v, arrays) for v in node["list"]]
    if "tuple" in node:
        return tuple(_decode(v, arrays) for v in node["tuple"])
    return node["value"]


def save_binding(path: str | os.PathLike, binding: Binding) -> None:
    """Write `binding` to `path` (.npz), atomically."""
    arrays: dict[str, np.ndarray] = {}
    manifest = json.dumps({"format": _FORMAT, "binding": _encode(binding, arrays)})
    save_entry(path, {"manifest": np.frombuffer(manifest.encode(), dtype=np.uint8), **arrays})


def load_binding(path: str | os.PathLike) -> Binding | None:
    """The binding stored at `path`, or None when it is absent, damaged or
    not a binding file."""
    arrays = load_entry(path)
    if arrays is None or "manifest" not in arrays:
        return None
    try:
        manifest = json.loads(arrays.pop("manifest").tobytes().decode("utf-8"))
        if manifest.get("format") != _FORMAT:
            return None
        binding = _decode(manifest["binding"], arrays)
    except (ValueError, KeyError, TypeError, AttributeError, RecursionError):
        return None
    return binding if isinstance(binding, Binding) else None
