"""Pairing two armatures' bones by structure, for rigs made from bones
(seqmorph.skeleton.armature): a fox's `b_LeftLeg01_015` with a hound's
`hip_l`, Mixamo's `mixamorig:LeftUpLeg` with Rigify's `DEF-thigh.L`.

Each bone tree is cut into chains: runs of bones with one child each,
from a branching bone (or the root) down to the next branching bone or
leaf. Two trees are matched from their roots down: the chains leaving two
matched bones are paired by where they go (their start, middle and end
positions, the skeleton put at its root and divided by its size), with
names as a hint (the same plain name lowers the cost a little; opposite
sides, `.L` against `Right`, raise it a lot), and a chain left without a
partner costs its length, so legs are always paired and fingers, face
bones and helpers are left out when the other armature has none. Facing
does not matter: the target is tried turned about the up axis in 16 steps
and the cheapest turn wins. Two paired chains of different lengths (a
4-bone leg against a 3-bone one) pair their last bones where chains branch
off below them, and their other bones in order, as many as the shorter
chain has, by their place along the path from the bone the chain hangs
from (as fractions of it); the longer chain's extra bones are merged into their
neighbours (left out): a Mixamo arm's clavicle against an arm without one.

Bones whose head sits on their parent's head add no joint
(seqmorph.skeleton.armature) and are not paired.
"""
from __future__ import annotations

import functools
import re

import numpy as np

__all__ = ["pair_bones", "plain_name", "side_of"]

TURNS = 16             # facings of the target tried about the up axis
LEAVE_OUT = 2.0        # cost of leaving a chain out, per skeleton size of its subtree
NAME_BONUS = 0.05      # cost taken off per bone pair of the same plain name
SIDE_CLASH = 1.0       # cost added per bone pair named for opposite sides
MAX_EXACT = 10         # chains leaving a bone (on the side with fewer) paired exactly up to this

_PREFIX = re.compile(r"^(mixamorig\d*[:_]|def[-_.]|org[-_.]|mch[-_.]|b_|bip\d*[ _]?|bn_)", re.I)
# A side: the words Left/Right (also inside camel case: LeftUpLeg), or a lone
# l/r between separators (thigh.L, hand_r, Bip01 R Thigh), or a capital L/R
# ending a word (ShoulderR).
_SIDE = re.compile(r"(?i:left|right)(?=$|[^a-z]|[A-Z])|(?<![A-Za-z])[LlRr](?![A-Za-z])"
                   r"|(?<=[a-z])[LR]$")


@functools.lru_cache(maxsize=4096)
def side_of(name: str) -> str | None:
    """'l', 'r' or None: the side a bone's name says (`.L`, `_l`, `Left`,
    `LeftUpLeg`, `thigh_R`...)."""
    base = _PREFIX.sub("", name)
    found = None
    for match in _SIDE.finditer(base):
        found = match.group(0)[0].lower()
    return found


@functools.lru_cache(maxsize=4096)
def plain_name(name: str) -> str:
    """A bone name without prefixes, side, numbering, case and separators:
    `b_LeftLeg01_015` -> `leg`, `DEF-thigh.L` -> `thigh`."""
    base = _PREFIX.sub("", name)
    base = _SIDE.sub("", base)
    base = re.sub(r"[_.\-: ]*\d+$", "", base)       # b_..._NN numbering, .001
    return re.sub(r"[^a-z]", "", re.sub(r"\d+", "", base.lower()))


class _Tree:
    """One armature's bones as chains, positions normalised."""

    def __init__(self, bones: dict):
        names = list(bones["names"])
        index = {n: i for i, n in enumerate(names)}
        parents = [-1 if p is None else index[p] for p in bones["parents"]]
        heads = np.asarray(bones["heads"], dtype=np.float64)
        tails = np.asarray(bones["tails"], dtype=np.float64)
        points = np.vstack([heads, tails])
        size = max(float(np.linalg.norm(np.ptp(points, axis=0))), 1e-300)
        # bones adding no joint (their head on their parent's) hand their children up
        kept = [i for i in range(len(names)) if parents[i] < 0 or
                np.linalg.norm(heads[i] - heads[parents[i]]) > 1e-4 * size]
        keep = set(kept)

        def up_to_kept(i):
            i = parents[i]
            while i >= 0 and i not in keep:
                i = parents[i]
            return i

        self.names = names
        self.parent = {i: up_to_kept(i) for i in kept}
        roots = [i for i in kept if self.parent[i] < 0]
        self.root = roots[0]  # an armature whose deform bones have two roots keeps the first
        self.children = {i: [] for i in kept}
        for i in kept:
            if self.parent[i] >= 0:
                self.children[self.parent[i]].append(i)
        origin = heads[self.root]
        self.heads = (heads - origin) / size
        self.tails = (tails - origin) / size
        self.lengths = np.linalg.norm(self.tails - self.heads, axis=1)
        self._landmarks: dict[tuple[int, ...], np.ndarray] = {}  # per chain, asked per facing
        self._fractions: dict[tuple[int, ...], np.ndarray] = {}
        self.subtree = {}
        for i in sorted(kept, key=self._depth, reverse=True):
            self.subtree[i] = self.lengths[i] + sum(self.subtree[c] for c in self.children[i])

    def _depth(self, i: int) -> int:
        depth = 0
        while self.parent.get(i, -1) >= 0:
            i, depth = self.parent[i], depth + 1
        return depth

    def chains(self, bone: int) -> list[list[int]]:
        """The chains leaving `bone`: runs of one-child bones down to the
        next branching bone or leaf (included)."""
        found = []
        for child in self.children[bone]:
            chain = [child]
            while len(self.children[chain[-1]]) == 1:
                chain.append(self.children[chain[-1]][0])
            found.append(chain)
        return found

    def fractions(self, chain: list[int]) -> np.ndarray:
        """Where each bone's head lies along the path from the head of the
        bone the chain hangs from to the chain's tip, 0 to 1: a clavicle
        starts near 0, the arm after it about where another character's
        shoulder does."""
        key = tuple(chain)
        if key in self._fractions:
            return self._fractions[key]
        above = self.parent.get(chain[0], -1)
        lead = float(np.linalg.norm(self.heads[chain[0]] - self.heads[above])) if above >= 0 \
            else 0.0
        along = lead + np.concatenate([[0.0], np.cumsum(self.lengths[chain])[:-1]])
        self._fractions[key] = along / max(lead + float(self.lengths[chain].sum()), 1e-300)
        return self._fractions[key]

    def landmarks(self, chain: tuple[int, ...]) -> np.ndarray:
        """The chain's start, middle and end (3, 3): the points at 0, 1/2
        and 1 of the way along its heads and last tail."""
        if chain in self._landmarks:
            return self._landmarks[chain]
        path = np.vstack([self.heads[list(chain)], self.tails[chain[-1]]])
        along = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        points = []
        for fraction in (0.0, 0.5, 1.0):
            at = fraction * along[-1]
            k = min(int(np.searchsorted(along, at, side="right")) - 1, len(path) - 2)
            share = (at - along[k]) / max(along[k + 1] - along[k], 1e-300)
            points.append((1 - share) * path[k] + share * path[k + 1])
        self._landmarks[chain] = np.array(points)
        return self._landmarks[chain]


def _names_cost(a: str, b: str) -> float:
    cost = -NAME_BONUS if plain_name(a) and plain_name(a) == plain_name(b) else 0.0
    sides = side_of(a), side_of(b)
    if None not in sides and sides[0] != sides[1]:
        cost += SIDE_CLASH
    return cost


def _in_order(cost: np.ndarray) -> list[tuple[int, int]]:
    """Pairs (i, j) of the bones of two chains, increasing in both, as many
    as the shorter chain has, of the least total `cost` (i, j) (a small
    dynamic programme)."""
    m, n = cost.shape
    if m > n:
        return [(i, j) for j, i in _in_order(cost.T)]
    if m == 0:
        return []
    best = np.full((m + 1, n + 1), np.inf)
    best[0, :] = 0.0
    for i in range(1, m + 1):
        for j in range(i, n + 1):
            best[i, j] = min(best[i, j - 1], best[i - 1, j - 1] + cost[i - 1, j - 1])
    pairs, i, j = [], m, n
    while i > 0:
        if j > i and best[i, j] == best[i, j - 1]:
            j -= 1
        else:
            pairs.append((i - 1, j - 1))
            i, j = i - 1, j - 1
    return pairs[::-1]


class _Matcher:
    def __init__(self, source: _Tree, target: _Tree, turn: np.ndarray):
        self.s, self.t, self.turn = source, target, turn
        self.memo: dict[tuple[int, int], tuple[float, list]] = {}

    def chain_pairs(self, cs: list[int], ct: list[int]) -> list[tuple[int, int]]:
        """A chain ending where others branch off pairs its last bones (the
        chains below hang from them); the other bones pair in order, as many
        as the shorter chain has, by their place along the path from the
        bone the chain hangs from (fractions): a clavicle the other arm
        lacks is left out, and of two leaf chains a head pairs with a head,
        not a jaw."""
        branching = bool(self.s.children[cs[-1]] or self.t.children[ct[-1]])
        tail = [(cs[-1], ct[-1])] if branching else []
        free_s, free_t = (cs[:-1], ct[:-1]) if branching else (cs, ct)
        fs, ft = self.s.fractions(cs)[:len(free_s)], self.t.fractions(ct)[:len(free_t)]
        cost = np.abs(fs[:, None] - ft[None, :])
        return [(free_s[i], free_t[j]) for i, j in _in_order(cost)] + tail

    def chain_cost(self, cs: list[int], ct: list[int]) -> float:
        gaps = self.s.landmarks(tuple(cs)) - self.t.landmarks(tuple(ct)) @ self.turn.T
        cost = float(np.sum(gaps ** 2))
        return cost + sum(_names_cost(self.s.names[a], self.t.names[b])
                          for a, b in self.chain_pairs(cs, ct))

    def match(self, bs: int, bt: int) -> tuple[float, list]:
        """(cost, bone pairs) of the subtrees below two paired bones."""
        key = (bs, bt)
        if key in self.memo:
            return self.memo[key]
        chains_s, chains_t = self.s.chains(bs), self.t.chains(bt)
        costs = np.zeros((len(chains_s), len(chains_t)))
        below = {}
        for i, cs in enumerate(chains_s):
            for j, ct in enumerate(chains_t):
                deeper, pairs = self.match(cs[-1], ct[-1])
                costs[i, j] = self.chain_cost(cs, ct) + deeper
                below[i, j] = pairs
        alone_s = [LEAVE_OUT * self.s.subtree[c[0]] for c in chains_s]
        alone_t = [LEAVE_OUT * self.t.subtree[c[0]] for c in chains_t]
        assignment = self._assign(costs, alone_s, alone_t)
        total = sum(alone_s) + sum(alone_t)
        pairs = []
        for i, j in assignment:
            total += costs[i, j] - alone_s[i] - alone_t[j]
            pairs += self.chain_pairs(chains_s[i], chains_t[j]) + below[i, j]
        self.memo[key] = (total, pairs)
        return total, pairs

    @staticmethod
    def _assign(costs, alone_s, alone_t) -> list[tuple[int, int]]:
        """The pairs (i, j) lowering the total most: exactly (a dynamic
        programme over which chains of the smaller side are taken) where
        one side has at most MAX_EXACT chains, else greedily."""
        gain = costs - np.add.outer(alone_s, alone_t)
        if gain.shape[1] > gain.shape[0]:
            return [(i, j) for j, i in _Matcher._assign_rows(gain.T)]
        return _Matcher._assign_rows(gain)

    @staticmethod
    def _assign_rows(gain: np.ndarray) -> list[tuple[int, int]]:
        m, n = gain.shape  # n <= m: masks over the columns
        if n <= MAX_EXACT:
            best = {0: (0.0, ())}  # columns taken -> (total gain, pairs)
            for i in range(m):
                following = dict(best)  # row i left out
                for taken, (total, pairs) in best.items():
                    for j in np.flatnonzero(gain[i] < 0):
                        if not taken >> j & 1:
                            key, value = taken | 1 << int(j), total + gain[i, j]
                            if key not in following or value < following[key][0] - 1e-12:
                                following[key] = (value, pairs + ((i, int(j)),))
                best = following
            return list(min(best.values(), key=lambda kept: kept[0])[1])
        chosen, used_i, used_j = [], set(), set()
        for flat in np.argsort(gain, axis=None):
            i, j = divmod(int(flat), n)
            if gain[i, j] >= 0:
                break
            if i not in used_i and j not in used_j:
                chosen.append((i, j))
                used_i.add(i)
                used_j.add(j)
        return chosen


def _turn(angle: float, up: np.ndarray) -> np.ndarray:
    """The rotation by `angle` about `up` (Rodrigues)."""
    k = np.array([[0, -up[2], up[1]], [up[2], 0, -up[0]], [-up[1], up[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * k @ k


def pair_bones(source: dict, target: dict, up=(0.0, 0.0, 1.0)) -> dict[str, tuple[str, str]]:
    """Source bone -> (target bone, how: "name" where the plain names agree,
    else "structure"), for the bones two armatures share; the rest are left
    out. `source`, `target`: dicts of names, parents (names or None), heads
    and tails (B, 3), in one world (`up`: its up axis). The paired bones
    form the same tree on both sides, so rigs made from them
    (rig_from_bones with the pairs as joint names) have the same joints."""
    up = np.asarray(up, dtype=np.float64) / np.linalg.norm(up)
    s, t = _Tree(source), _Tree(target)
    best = None
    for k in range(TURNS):
        matcher = _Matcher(s, t, _turn(2 * np.pi * k / TURNS, up))
        root_cost = float(np.sum((s.tails[s.root] - matcher.turn @ t.tails[t.root]) ** 2))
        cost, pairs = matcher.match(s.root, t.root)
        if best is None or cost + root_cost < best[0]:
            best = (cost + root_cost, [(s.root, t.root)] + pairs)
    mapping = {}
    for a, b in best[1]:
        sa, tb = s.names[a], t.names[b]
        same = plain_name(sa) == plain_name(tb) and side_of(sa) == side_of(tb)
        mapping[sa] = (tb, "name" if same else "structure")
    return mapping
