"""Rigs: a tree of named joints, each with a marker vertex on the rest mesh.

File format (JSON, DESIGN.md):

    {"format": "seqmorph-rig", "version": 1, "up": [0, 1, 0],
     "joints": [{"name": "pelvis", "parent": null, "marker": 1234},
                {"name": "spine", "parent": "pelvis", "marker": 1300},
                {"name": "hip_l", "parent": "pelvis", "virtual": true,
                 "position": [0.1, 0.5, 0.0]}, ...]}

Joints of two rigs correspond by name. A joint marked "virtual" (inserted so
two skeletons get the same branching, paper Sec. 3.2) needs no marker: its
position is given explicitly, or, without one, derived from its neighbours.
"""
from __future__ import annotations

import dataclasses
import json
import math
import os

import numpy as np

from ..errors import RigError
from ..io.atomic import atomic_file

__all__ = ["Rig", "load_rig", "rig_from_dict", "save_rig", "check_same_tree", "bound_rig"]

FORMAT = "seqmorph-rig"
VERSION = 1


@dataclasses.dataclass
class Rig:
    """Joints in depth-first order from the root (a parent precedes its
    children; siblings keep the file's order).

    names : joint names; parents : (J,) int32, -1 for the root; markers :
    (J,) int32 vertex indices, -1 where a virtual joint has none; virtual :
    (J,) bool; positions : (J, 3) explicit positions of virtual joints, NaN
    elsewhere; up : (3,) unit vector, the character's up axis.
    """

    names: list[str]
    parents: np.ndarray
    markers: np.ndarray
    virtual: np.ndarray
    positions: np.ndarray
    up: np.ndarray

    def __len__(self) -> int:
        return len(self.names)

    @property
    def root(self) -> int:
        return int(np.flatnonzero(self.parents < 0)[0])

    def index(self, name: str) -> int:
        try:
            return self.names.index(name)
        except ValueError:
            raise RigError(f"no joint named {name!r}") from None

    def children(self, joint: int) -> list[int]:
        return [int(j) for j in np.flatnonzero(self.parents == joint)]

    def check_markers(self, vertex_count: int) -> None:
        """Raise RigError naming the first joint whose marker is not a vertex
        of a mesh with `vertex_count` vertices."""
        for name, marker in zip(self.names, self.markers):
            if marker >= vertex_count:
                raise RigError(f"joint {name!r}: marker {marker} is out of range (the mesh has "
                               f"{vertex_count} vertices)")

    def check(self, vertex_count: int) -> None:
        """check_markers, and, for a rig made in code rather than read by
        load_rig, whatever load_rig would refuse (an up of zero, a joint with
        neither a marker nor `virtual`, a cycle)."""
        self.check_markers(vertex_count)
        try:
            data = self.to_dict()
        except (IndexError, TypeError, ValueError):
            raise RigError("rig: its parents, markers and positions do not match its "
                           f"{len(self.names)} joints") from None
        rig_from_dict(data, "rig", vertex_count)

    def to_dict(self) -> dict:
        joints = []
        for j, name in enumerate(self.names):
            entry = {"name": name,
                     "parent": None if self.parents[j] < 0 else self.names[self.parents[j]]}
            if self.markers[j] >= 0:
                entry["marker"] = int(self.markers[j])
            if self.virtual[j]:
                entry["virtual"] = True
                if np.isfinite(self.positions[j]).all():
                    entry["position"] = [float(x) for x in self.positions[j]]
            joints.append(entry)
        return {"format": FORMAT, "version": VERSION, "up": [float(x) for x in self.up],
                "joints": joints}


def _number_triple(value, what: str) -> np.ndarray | None:
    if (not isinstance(value, (list, tuple)) or len(value) != 3 or
            not all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)
                    for x in value)):
        return None
    return np.array(value, dtype=np.float64)


MAX_MARKER = 2**31 - 1  # markers are int32 vertex indices


def rig_from_dict(data, source: str = "rig", vertex_count: int | None = None) -> Rig:
    """Validate a rig given as parsed JSON. Errors are RigError naming
    `source` and the joint. With `vertex_count`, markers are checked too."""
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise RigError(f"{source}: not a seqmorph rig (\"format\" must be {FORMAT!r})")
    if data.get("version") != VERSION:
        raise RigError(f"{source}: unsupported rig version {data.get('version')!r}")
    up = _number_triple(data.get("up", [0, 1, 0]), "up")
    if up is None or not np.abs(up).max() > 0:
        raise RigError(f"{source}: \"up\" must be three finite numbers, not all zero")
    up = up / np.abs(up).max()  # [1e308, 1e308, 0] has no finite length
    joints = data.get("joints")
    if not isinstance(joints, list) or not joints:
        raise RigError(f"{source}: \"joints\" must be a non-empty list")

    by_name: dict[str, dict] = {}
    for position, joint in enumerate(joints):
        if not isinstance(joint, dict) or not isinstance(joint.get("name"), str) or not joint["name"]:
            raise RigError(f"{source}: joint #{position} has no name")
        name = joint["name"]
        if name in by_name:
            raise RigError(f"{source}: joint {name!r}: duplicate name")
        parent = joint.get("parent")
        if parent is not None and not isinstance(parent, str):
            raise RigError(f"{source}: joint {name!r}: parent must be a joint name or null")
        virtual = joint.get("virtual", False)
        if not isinstance(virtual, bool):
            raise RigError(f"{source}: joint {name!r}: \"virtual\" must be true or false")
        marker = joint.get("marker")
        if marker is not None and (not isinstance(marker, int) or isinstance(marker, bool)
                                   or not 0 <= marker <= MAX_MARKER):
            shown = repr(marker) if len(repr(marker)) < 40 else repr(marker)[:30] + "..."
            raise RigError(f"{source}: joint {name!r}: marker must be a vertex index from 0 to "
                           f"{MAX_MARKER}, got {shown}")
        if marker is None and not virtual:
            raise RigError(f"{source}: joint {name!r}: needs a marker (only virtual joints may "
                           "omit it)")
        if "position" in joint:
            if not virtual:
                raise RigError(f"{source}: joint {name!r}: only virtual joints take a position")
            if _number_triple(joint["position"], "position") is None:
                raise RigError(f"{source}: joint {name!r}: position must be three finite numbers")
        by_name[name] = joint

    roots = [name for name, joint in by_name.items() if joint.get("parent") is None]
    if len(roots) != 1:
        if not roots:
            raise RigError(f"{source}: no root joint (one joint must have parent null)")
        raise RigError(f"{source}: joints {roots[0]!r} and {roots[1]!r} are both roots; a rig "
                       "has exactly one")
    for name, joint in by_name.items():
        parent = joint.get("parent")
        if parent is not None and parent not in by_name:
            raise RigError(f"{source}: joint {name!r}: unknown parent {parent!r}")
    children: dict[str, list[str]] = {name: [] for name in by_name}
    for name, joint in by_name.items():
        if joint.get("parent") is not None:
            children[joint["parent"]].append(name)
    order, stack = [], [roots[0]]
    while stack:
        name = stack.pop()
        order.append(name)
        stack.extend(reversed(children[name]))
    index = {name: i for i, name in enumerate(order)}
    if len(order) < len(by_name):  # what the root does not reach hangs in a cycle
        chain = [next(name for name in by_name if name not in index)]
        seen = {chain[0]}
        while (current := by_name[chain[-1]]["parent"]) not in seen:
            chain.append(current)
            seen.add(current)
        loop = " -> ".join(chain[chain.index(current):] + [current])
        raise RigError(f"{source}: joint {current!r}: parents form a cycle ({loop})")

    rig = Rig(
        names=order,
        parents=np.array([-1 if by_name[n].get("parent") is None else index[by_name[n]["parent"]]
                          for n in order], dtype=np.int32),
        markers=np.array([-1 if by_name[n].get("marker") is None else by_name[n]["marker"]
                          for n in order], dtype=np.int32),
        virtual=np.array([by_name[n].get("virtual", False) for n in order], dtype=bool),
        positions=np.array([by_name[n].get("position", [np.nan] * 3) for n in order],
                           dtype=np.float64),
        up=up / np.linalg.norm(up))
    if vertex_count is not None:
        try:
            rig.check_markers(vertex_count)
        except RigError as exc:
            raise RigError(f"{source}: {exc}") from None
    return rig


def load_rig(path: str | os.PathLike, vertex_count: int | None = None) -> Rig:
    """Read and validate a rig file (see the module docstring)."""
    path = os.fspath(path)
    try:
        with open(path, encoding="utf-8") as handle:
            data = json.load(handle)
    except OSError as exc:
        raise RigError(f"{path}: {exc.strerror or exc}") from None
    except json.JSONDecodeError as exc:
        raise RigError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg})") from None
    except UnicodeDecodeError as exc:
        raise RigError(f"{path}: byte {exc.start}: not UTF-8 text (save the rig as UTF-8 "
                       "JSON)") from None
    except ValueError as exc:  # a number of thousands of digits
        raise RigError(f"{path}: not a rig ({exc})") from None
    except RecursionError:
        raise RigError(f"{path}: not a rig (its JSON is nested thousands deep)") from None
    return rig_from_dict(data, source=path, vertex_count=vertex_count)


def save_rig(path: str | os.PathLike, rig: Rig) -> None:
    """Write a rig file atomically."""
    with atomic_file(path, "w") as handle:
        json.dump(rig.to_dict(), handle, indent=1)
        handle.write("\n")


def _adjacency(rig: Rig) -> dict[str, set[str]]:
    """Each joint's neighbours, by name: the tree without its root."""
    around = {name: set() for name in rig.names}
    for j, p in enumerate(rig.parents):
        if p >= 0:
            around[rig.names[j]].add(rig.names[p])
            around[rig.names[p]].add(rig.names[j])
    return around


def check_same_tree(a: Rig, b: Rig) -> None:
    """Raise RigError naming the first joint (in `a`'s order) where the two
    joint trees differ: a joint missing from `b`, with other neighbours, or a
    joint of `b` that `a` lacks. Where each tree is rooted does not matter
    (seqmorph binds a rig rooted where it likes, see bound_rig)."""
    around_a, around_b = _adjacency(a), _adjacency(b)
    for name in a.names:
        if name not in around_b:
            raise RigError(f"joint {name!r}: missing from the other rig")
    extra = [name for name in b.names if name not in around_a]
    if extra:
        raise RigError(f"joint {extra[0]!r}: missing from the first rig")
    differ = [n for n in a.names if around_a[n] != around_b[n]]
    if differ:
        # The joint that moved: it lost a neighbour and gained another.
        name = next((n for n in differ if around_a[n] - around_b[n] and around_b[n] - around_a[n]),
                    differ[0])
        lost, gained = sorted(around_a[name] - around_b[name]), sorted(around_b[name] - around_a[name])
        raise RigError(f"joint {name!r}: joined to {', '.join(map(repr, lost)) or 'nothing else'} "
                       f"in one rig and to {', '.join(map(repr, gained)) or 'nothing else'} in "
                       "the other")


def _hops(around: dict[str, set[str]], start: str) -> dict[str, int]:
    """Tree distance in bones from `start` to every joint."""
    hops, frontier = {start: 0}, [start]
    while frontier:
        following = []
        for name in frontier:
            for n in around[name]:
                if n not in hops:
                    hops[n] = hops[name] + 1
                    following.append(n)
        frontier = following
    return hops


def _internal_root(rig: Rig, around: dict[str, set[str]]) -> str:
    """Where seqmorph roots a rig: its own root when three or more bones
    meet there (a pelvis); else the nearest such branch joint to it (the
    hips below an armature's root bone), nearer the tree's centre among
    equals, then by name; a chain (a worm, a tail) at the end whose name
    comes first, wherever the rig was rooted."""
    own = rig.names[rig.root]
    hops = _hops(around, own)
    branches = [n for n in rig.names if len(around[n]) >= 3]
    if own in branches:
        return own
    if branches:
        return min(branches, key=lambda n: (hops[n], max(_hops(around, n).values()), n))
    return min(n for n in rig.names if len(around[n]) <= 1)


def bound_rig(rig: Rig, like: Rig | None = None) -> Rig:
    """The rig as seqmorph binds it: without virtual joints at the ends of
    the tree (an armature's root bone below the hips: no part of the mesh
    lies beyond them); rooted at a branch joint (see _internal_root) or,
    with `like`, where `like` is rooted (which must have the same joint
    tree); a virtual joint halfway between any two branch
    joints that are neighbours (a cage region needs a ring between them),
    named "A>B"; joints in depth-first order with the root's biggest limb
    first, other children by name. Two rigs of one tree, however each was
    written and rooted, come out in one order, so their cages correspond."""
    rig = _without_virtual_leaves(rig)
    around = _adjacency(rig)
    names, markers = list(rig.names), list(rig.markers)
    virtual, positions = list(rig.virtual), [p for p in rig.positions]
    if like is not None:
        check_same_tree(rig, _without_inserted(like))
        root = like.names[like.root]
    else:
        root = _internal_root(rig, around)
    for a in sorted(around):
        for b in sorted(around[a]):
            if a < b and len(around[a]) >= 3 and len(around[b]) >= 3:
                middle = f"{a}>{b}"
                around[a].discard(b)
                around[b].discard(a)
                around[middle] = {a, b}
                around[a].add(middle)
                around[b].add(middle)
                names.append(middle)
                markers.append(-1)
                virtual.append(True)
                positions.append(np.full(3, np.nan))
    sizes: dict[tuple[str, str], int] = {}

    def size(name: str, parent: str | None) -> int:
        if (name, parent) not in sizes:
            sizes[name, parent] = 1 + sum(size(n, name) for n in around[name] if n != parent)
        return sizes[name, parent]

    order, parent_of, stack = [], {root: None}, [root]
    while stack:
        name = stack.pop()
        order.append(name)
        kids = sorted((n for n in around[name] if n != parent_of[name]),
                      key=lambda n: ((-size(n, name), n) if name == root else (0, n)))
        for kid in kids:
            parent_of[kid] = name
        stack.extend(reversed(kids))
    index = {name: i for i, name in enumerate(order)}
    source = {name: i for i, name in enumerate(names)}
    pick = [source[n] for n in order]
    return Rig(names=order,
               parents=np.array([-1 if parent_of[n] is None else index[parent_of[n]]
                                 for n in order], dtype=np.int32),
               markers=np.array([markers[i] for i in pick], dtype=np.int32),
               virtual=np.array([virtual[i] for i in pick], dtype=bool),
               positions=np.array([positions[i] for i in pick], dtype=np.float64).reshape(-1, 3),
               up=rig.up.copy())


def _subtree(rig: Rig, names: list[str]) -> Rig:
    """The rig with only the joints `names`, each hanging from its nearest
    kept ancestor (the root when none is kept)."""
    keep = [rig.index(n) for n in names]
    parents = []
    for j in keep:
        p = int(rig.parents[j])
        while p >= 0 and rig.names[p] not in names:
            p = int(rig.parents[p])
        parents.append(-1 if p < 0 else names.index(rig.names[p]))
    parents = np.array(parents, dtype=np.int32)
    if (parents < 0).sum() > 1:  # the root was left out: its first kept child roots the rest
        first = int(np.flatnonzero(parents < 0)[0])
        parents[(parents < 0) & (np.arange(len(parents)) != first)] = first
    return Rig(names, parents, rig.markers[keep], rig.virtual[keep], rig.positions[keep], rig.up)


def _without_virtual_leaves(rig: Rig) -> Rig:
    """The rig without virtual joints at the ends of the tree, again and
    again while there are such."""
    while True:
        around = _adjacency(rig)
        leaves = {n for n in rig.names if rig.virtual[rig.index(n)] and len(around[n]) <= 1}
        if not leaves or len(leaves) == len(rig.names):
            return rig
        rig = _subtree(rig, [n for n in rig.names if n not in leaves])


def _without_inserted(rig: Rig) -> Rig:
    """A bound rig without the virtual joints bound_rig inserted between
    branches: the tree a user's rig has."""
    around = _adjacency(rig)
    return _subtree(rig, [n for n in rig.names if not (">" in n and rig.virtual[rig.index(n)]
                                                       and len(around[n]) == 2)])
