"""Skeletons from rig markers (DESIGN.md step 1, paper Sec. 3.2).

Every joint is located on the rest mesh in a way that can be replayed on any
frame with the rest mesh's connectivity, which turns a whole mesh sequence
into a skeleton sequence at once:

- a *section* joint (one parent, one child) is the length-weighted centroid
  of the cross-section through its marker, the plane's normal being the limb
  direction (parent to child), refined over a few rounds; the section is
  stored as (edge, t) pairs;
- a section joint where a limb leaves a branch inside the trunk (a
  person's hip or shoulder: the plane through its marker cuts the whole
  pelvis or chest) is *raised*: its cross-section slides down the limb to
  where the loop holds no other limb (below the crotch), and the joint sits
  on the limb's axis (from the next joint through that loop's centroid)
  back at its marker's plane, as far beyond the centroid in every frame;
- an *end* joint (no children) is the centroid of its tip region: the part
  of the mesh beyond its parent's cross-section that holds its marker;
- a *branch* joint (three or more neighbours) is the mean of its
  neighbouring section and end joints, the centre of the loops around it;
- a *virtual* joint sits at its given position, carried by its parent's bone
  from frame to frame, or without one at the mean of its neighbours.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import as_float64, as_int32, check_shape
from ..errors import MeshError, RigError
from ..geometry.cross_section import CrossSection, nearest_section, plane_sections
from ..geometry.kernels import connected_components
from ..geometry.triangles import all_of, any_of, edges, surface_pieces, used_vertices
from .frames import joint_axes, minimal_rotation
from .rig import Rig

__all__ = ["Skeleton", "locate_joints", "neighbours", "skeleton_size", "SECTION", "END", "BRANCH",
           "VIRTUAL"]

SECTION, END, BRANCH, VIRTUAL = "section", "end", "branch", "virtual"
ROUNDS = 4  # refinements of the cross-section normals
UNCROSS_ROUNDS = 4  # rounds more, turning crossing cross-sections towards their bone
SLIDE_STEPS = 12    # places a cross-section holding another limb is tried further down its limb
SLIDE_REACH = 0.6   # of the way to the limb's next joint, the farthest tried
SEARCH_TILTS = np.radians([15.0, 30.0, 45.0])  # planes tried off the limb's direction where
SEARCH_TURNS = 8                               # the first ones went astray (_searched_normal)


@dataclasses.dataclass
class Skeleton:
    """How each joint of `rig` is found on a mesh with the rest mesh's
    connectivity.

    kinds : per joint, SECTION, END, BRANCH or VIRTUAL; sections : section
    joint -> its CrossSection; planes : section joint -> (origin, normal) of
    its rest cutting plane; regions : end joint -> vertex indices of its tip
    region; raised : raised section joint -> (its limb's next joint, the
    distance of the joint beyond its cross-section's centroid); rest : (J,
    3) joint positions on the rest mesh; centres : (J, 3) where each joint's
    cross-section is centred (its own position but for raised joints), which
    is where the cage puts its rings.
    """

    rig: Rig
    kinds: list[str]
    sections: dict[int, CrossSection]
    planes: dict[int, tuple[np.ndarray, np.ndarray]]
    regions: dict[int, np.ndarray]
    raised: dict[int, tuple[int, float]]
    rest: np.ndarray
    centres: np.ndarray

    def positions(self, vertices) -> np.ndarray:
        """Joint positions for one pose (n, 3) -> (J, 3), or for a sequence
        (F, n, 3) -> (F, J, 3)."""
        v = np.asarray(vertices, dtype=np.float64)
        x = np.empty(v.shape[:-2] + (len(self.rig), 3))
        for j, section in self.sections.items():
            x[..., j, :] = section.centroid(v)
        for j, region in self.regions.items():
            x[..., j, :] = v[..., region, :].mean(axis=-2)
        for j, (next_joint, distance) in self.raised.items():
            x[..., j, :] = _raise(x[..., j, :], x[..., next_joint, :], distance)
        _place_derived(x, self.kinds, self.rig, self.rest)
        return x

    def reading_rows(self, vertices) -> tuple[tuple, list[int]]:
        """The section and end joints as a linear map of mesh positions:
        triplets (rows, columns, values, (K, n)) with the sections' length
        weights of `vertices` (n, 3) held (CrossSection.centroid_weights),
        and the joints (K,) in row order; a raised joint's row gives its
        section's centroid. Branch and virtual joints are not in it."""
        v = np.asarray(vertices, dtype=np.float64)
        rows, cols, values, joints = [], [], [], []
        for j, section in self.sections.items():
            weights = section.centroid_weights(v)
            rows.append(np.full(2 * len(weights), len(joints)))
            cols += [section.edges[:, 0], section.edges[:, 1]]
            values += [(1 - section.t) * weights, section.t * weights]
            joints.append(j)
        for j, region in self.regions.items():
            rows.append(np.full(len(region), len(joints)))
            cols.append(region)
            values.append(np.full(len(region), 1.0 / len(region)))
            joints.append(j)
        empty = [np.empty(0, dtype=np.int64)]
        return ((np.concatenate(rows + empty).astype(np.int64),
                 np.concatenate(cols + empty).astype(np.int64),
                 np.concatenate(values + [np.empty(0)]), (len(joints), len(v))), joints)

    def read_centres(self, vertices, joints: list[int]) -> np.ndarray:
        """What the joints `joints` (section or end joints) are read from on
        positions (..., n, 3): each section's centroid (before a raise),
        each tip region's mean: (..., K, 3)."""
        v = np.asarray(vertices, dtype=np.float64)
        return np.stack([self.sections[j].centroid(v) if j in self.sections else
                         v[..., self.regions[j], :].mean(axis=-2) for j in joints], axis=-2)

    def wanted_centres(self, positions, joints: list[int]) -> np.ndarray:
        """Where read_centres must be for the joints read off a mesh to sit
        at `positions` (..., J, 3): the joint itself, or for a raised joint
        the point its raise carries onto it; (..., K, 3)."""
        x = np.asarray(positions, dtype=np.float64)
        out = []
        for j in joints:
            if j not in self.raised:
                out.append(x[..., j, :])
                continue
            next_joint, distance = self.raised[j]
            axis = x[..., j, :] - x[..., next_joint, :]
            length = np.linalg.norm(axis, axis=-1, keepdims=True)
            out.append(x[..., next_joint, :] +
                       (length - distance) * axis / np.maximum(length, 1e-300))
        return np.stack(out, axis=-2)

    def markers(self, vertices) -> np.ndarray:
        """Marker positions (..., J, 3); a virtual joint without a marker
        gives its own position."""
        v = np.asarray(vertices, dtype=np.float64)
        m = v[..., np.maximum(self.rig.markers, 0), :]
        none = self.rig.markers < 0
        if none.any():
            m[..., none, :] = self.positions(v)[..., none, :]
        return m


def neighbours(rig: Rig, j: int) -> list[int]:
    """Joint j's parent (if any) followed by its children."""
    parent = int(rig.parents[j])
    return ([parent] if parent >= 0 else []) + rig.children(j)


def skeleton_size(joints, rig: Rig) -> float:
    """The size of a skeleton (J, 3) of `rig`: the largest distance between
    two joints that have children (end joints sit at tip-region centroids,
    which depend on the mesh, not on the skeleton), whatever the pose's
    orientation. Root motion scales with it between characters."""
    x = np.asarray(joints, dtype=np.float64)[[j for j in range(len(rig)) if rig.children(j)]]
    return float(np.linalg.norm(x[:, None] - x[None], axis=2).max())


def _kinds(rig: Rig) -> list[str]:
    kinds = []
    for j in range(len(rig)):
        valence = len(neighbours(rig, j))
        kinds.append(VIRTUAL if rig.virtual[j] else
                     END if valence == 1 else SECTION if valence == 2 else BRANCH)
    return kinds


def _raise(centroid: np.ndarray, next_joint: np.ndarray, distance: float) -> np.ndarray:
    """A raised joint: `distance` beyond its cross-section's centroid along
    the limb's axis, the line from its next joint through the centroid."""
    axis = centroid - next_joint
    return centroid + distance * axis / np.linalg.norm(axis, axis=-1, keepdims=True)


def _place_derived(x: np.ndarray, kinds: list[str], rig: Rig, rest: np.ndarray) -> None:
    """Fill in branch and virtual joints of x (..., J, 3) from the others."""
    for j, kind in enumerate(kinds):
        if kind == BRANCH:
            located = [k for k in neighbours(rig, j) if kinds[k] in (SECTION, END)]
            x[..., j, :] = x[..., located, :].mean(axis=-2)
    for j, kind in enumerate(kinds):
        if kind != VIRTUAL:
            continue
        if np.isfinite(rig.positions[j]).all() and rig.parents[j] >= 0:
            # Carried by the parent's bone: the rest offset turned as that bone turns.
            p = int(rig.parents[j])
            turn = minimal_rotation(joint_axes(rest, rig)[p], joint_axes(x, rig)[..., p, :])
            x[..., j, :] = x[..., p, :] + np.einsum("...ij,j->...i", turn, rest[j] - rest[p])
        elif np.isfinite(rig.positions[j]).all():
            x[..., j, :] = rig.positions[j]  # a virtual root stays put
        else:
            x[..., j, :] = x[..., neighbours(rig, j), :].mean(axis=-2)


def _region(faces: np.ndarray, allowed: np.ndarray, seed: int) -> np.ndarray:
    """Vertices reachable from `seed` through faces whose vertices are all
    `allowed`."""
    inside = np.zeros(len(allowed), dtype=bool)
    inside[seed] = True
    usable = faces[all_of(allowed, faces)]
    while True:
        touching = usable[any_of(inside, usable)]
        grown = inside.copy()
        grown[touching.ravel()] = True
        if grown.sum() == inside.sum():
            return np.flatnonzero(inside)
        inside = grown


def _check_rig_shape(rig: Rig, kinds: list[str]) -> None:
    for j, kind in enumerate(kinds):
        if kind == VIRTUAL and not np.isfinite(rig.positions[j]).all():
            if any(kinds[k] == VIRTUAL for k in neighbours(rig, j)):
                raise RigError(f"joint {rig.names[j]!r}: a virtual joint without a position "
                               "needs neighbours that are not virtual")
        if kind == BRANCH and not any(kinds[k] in (SECTION, END) for k in neighbours(rig, j)):
            raise RigError(f"joint {rig.names[j]!r}: a branch joint needs at least one "
                           "neighbour with one parent and at most one child")


def locate_joints(vertices, faces, rig: Rig) -> Skeleton:
    """Find every joint of `rig` on the rest mesh (see the module docstring).

    Raises RigError naming the joint when a marker is out of range or in
    no face, a cutting plane misses the mesh or a tip region cannot be found.
    """
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    if not np.isfinite(v).all():
        raise MeshError("vertices: contains NaN or infinite coordinates")
    if f.size and (f.min() < 0 or f.max() >= len(v)):
        raise MeshError("faces: index out of range")
    rig.check_markers(len(v))
    used = used_vertices(f, len(v))
    for j in np.flatnonzero((rig.markers >= 0) & ~used[np.maximum(rig.markers, 0)]):
        raise RigError(f"joint {rig.names[j]!r}: its marker, vertex {rig.markers[j]}, is in no "
                       "face of the mesh (a hole there?); mark a vertex of the surface")
    kinds = _kinds(rig)
    _check_rig_shape(rig, kinds)

    x = np.where(rig.markers[:, None] >= 0, v[np.maximum(rig.markers, 0)], 0.0)
    for j in np.flatnonzero(rig.virtual):
        if np.isfinite(rig.positions[j]).all():
            x[j] = rig.positions[j]
    _place_derived(x, kinds, rig, x.copy())
    # Where a plane across a limb's direction only touched the mesh at its
    # marker (a knee bent double), or cut round more than the limb so that
    # joints landed on other limbs, every cross-section is searched for
    # once more (see _searched_normal): a plane that went astray moves its
    # joint, and so the planes of its neighbours, which may look right and
    # still be astray. If that fails too, the first failure is reported;
    # two joints marked on one vertex is a marker misplaced, not searched.
    first = _attempt(v, f, rig, kinds, x, False)
    marked = rig.markers[rig.markers >= 0]
    shared = len(np.unique(marked)) < len(marked)
    failed = isinstance(first, RigError)
    if (failed and not shared) or (not failed and first[1]):
        second = _attempt(v, f, rig, kinds, x, True)
        if not isinstance(second, RigError) and not second[1]:
            first = second
    if isinstance(first, RigError):
        raise first
    (sections, planes, regions, raised, x, pieces), wrong, held = first
    if wrong:
        _raise_wrong_pairs(rig, wrong, held, f, len(v))
    centres = x.copy()
    for j in raised:
        centres[j] = sections[j].centroid(v)
    skeleton = Skeleton(rig, kinds, sections, planes, regions, raised, x, centres)
    # Replayed once more, so the rest pose is what every frame's replay
    # gives (a raised joint above followed its next joint's previous round).
    skeleton.rest = skeleton.positions(v)
    return skeleton


def _attempt(v, f, rig: Rig, kinds: list[str], x: np.ndarray, search: bool):
    """(_rounds' result, the pairs found on other limbs, the markers each
    tip holds (_wrong_pairs)), or the RigError _rounds raised."""
    try:
        found = _rounds(v, f, rig, kinds, x.copy(), search)
    except RigError as error:
        return error
    sections, _, regions, _, _, pieces = found
    return (found, *_wrong_pairs(rig, sections, regions, pieces))


def _rounds(v, f, rig: Rig, kinds: list[str], x: np.ndarray, search: bool):
    """The joints found from their first places `x` (J, 3) over the rounds
    (see locate_joints): (sections, planes, regions, raised, x, pieces).
    With `search`, the section joints' planes are found by _searched_normal
    in the first round and kept: refined towards their neighbours' direction,
    or turned towards a bone, they would turn back to where they cut round
    more than their limb, or round a tuft beside it."""
    negligible = 1e-9 * np.linalg.norm(np.ptp(v, axis=0))  # a section this long only touches
    edge_keys = _edge_keys(f, len(v))

    sections: dict[int, CrossSection] = {}
    planes: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    regions: dict[int, np.ndarray] = {}
    raised: dict[int, tuple[int, float]] = {}
    lean: dict[tuple[int, int], float] = {}  # how far a crossing pair's planes turn to their bone
    found_normals: dict[int, np.ndarray] = {}  # with `search`, found in the first round
    for round_ in range(ROUNDS + UNCROSS_ROUNDS):
        if round_ >= ROUNDS:
            crossing = _crossing_sections(v, rig, kinds, sections, planes, x)
            if not crossing:
                break
            for pair in crossing:
                lean[pair] = min(1.0, lean.get(pair, 0.0) + 1.0 / UNCROSS_ROUNDS)
        for j, kind in enumerate(kinds):
            if kind == SECTION:
                if search and j not in found_normals:
                    a, b = neighbours(rig, j)
                    if (x[b] != x[a]).any():  # else _section names the two
                        apart = (_markers_beyond(rig, j, a), _markers_beyond(rig, j, b))
                        found_normals[j] = _searched_normal(
                            v, f, v[rig.markers[j]], x[b] - x[a], (x[a], x[b]), negligible,
                            apart if all(side.size for side in apart) else None, edge_keys)
                sections[j], planes[j], raise_by = _section(v, f, rig, kinds, x, j, lean,
                                                              negligible, found_normals.get(j))
                x[j] = sections[j].centroid(v)
                raised.pop(j, None)
                if raise_by is not None:
                    raised[j] = raise_by
                    x[j] = _raise(x[j], x[raise_by[0]], raise_by[1])
        pieces = _pieces(v, edge_keys, sections)
        for j, kind in enumerate(kinds):
            if kind == END:
                regions[j] = _tip_region(v, f, rig, kinds, sections, planes, pieces, x, j)
                x[j] = v[regions[j]].mean(axis=0)
        _place_derived(x, kinds, rig, x.copy())
    return sections, planes, regions, raised, x, pieces


def _section(v, f, rig: Rig, kinds: list[str], x: np.ndarray, j: int, lean: dict,
             negligible: float, given: np.ndarray | None = None):
    """Section joint j's cross-section, cutting plane and how it is raised
    (None, or (next joint, distance); see the module docstring): the plane
    through its marker across the limb (its neighbours' direction), turned
    by `lean` towards the bone to a neighbour whose cross-section it
    crossed, or with the normal `given` as it is, slid down the limb when
    it holds another limb. `negligible`: the length below which a section only
    touches the mesh."""
    a, b = neighbours(rig, j)
    normal = x[b] - x[a]
    if np.linalg.norm(normal) == 0:
        raise RigError(f"joint {rig.names[j]!r}: its neighbours "
                       f"{rig.names[a]!r} and {rig.names[b]!r} coincide")
    normal = normal / np.linalg.norm(normal) if given is None else given
    for k in (a, b) if given is None else ():
        share = lean.get((min(j, k), max(j, k)), 0.0)
        if share:
            bone = x[b] - x[j] if k == b else x[j] - x[a]
            normal = (1 - share) * normal + share * bone / max(np.linalg.norm(bone), 1e-300)
            normal /= np.linalg.norm(normal)
    origin = v[rig.markers[j]]
    cut = plane_sections(v, f, origin, normal)
    section = nearest_section(cut, v, origin) if cut else None
    if section is None or section.length(v) <= negligible:
        raise RigError(f"joint {rig.names[j]!r}: the plane through its marker (vertex "
                       f"{rig.markers[j]}) across the limb {'misses' if section is None else 'only touches'}"
                       " the mesh; move the marker onto the side of the limb beside the joint")
    slid = _slid_section(v, f, rig, kinds, x, j, section, origin, normal)
    if slid is None:
        return section, (origin, normal), None
    next_joint, section, moved = slid
    centroid = section.centroid(v)
    axis = centroid - x[next_joint]
    axis /= np.linalg.norm(axis)
    # As far along the axis as puts the joint back on its marker's plane.
    distance = float((origin - centroid) @ normal / (axis @ normal))
    return section, (moved, normal), (next_joint, max(distance, 0.0))


def _searched_normal(v, f, origin: np.ndarray, normal: np.ndarray, axis: tuple,
                     negligible: float, apart: tuple | None = None,
                     edge_keys: tuple | None = None) -> np.ndarray:
    """Of `normal` and the normals tilted from it by SEARCH_TILTS in
    SEARCH_TURNS directions, the one whose section through `origin` is the
    shortest closed loop that parts the markers `apart` (two arrays, those
    of the joints on either side of the joint in the tree: cut along the
    loop alone, the mesh holds them in pieces of their own), or, where no
    loop does, the shortest that the limb's `axis` (the segment between the
    joint's neighbours) passes through; `normal` when none is. Where the
    neighbours' direction cuts round more than the limb (a head held low
    before a deep mane: its slanted plane runs on down into the chest),
    the shortest loop round the limb is its cross-section; where the limb
    bends sharply at the joint (a horse's head hung from a long neck,
    marked at the poll, with no neck joint), the segment between the
    neighbours runs outside it, and the loop that parts the head from the
    body is its cross-section."""
    normal = normal / np.linalg.norm(normal)
    side = np.cross(normal, [1.0, 0.0, 0.0] if abs(normal[0]) < 0.9 else [0.0, 1.0, 0.0])
    side /= np.linalg.norm(side)
    other = np.cross(normal, side)
    turns = 2 * np.pi * np.arange(SEARCH_TURNS) / SEARCH_TURNS
    candidates = [normal] + [np.cos(t) * normal + np.sin(t) * (np.cos(u) * side + np.sin(u) * other)
                             for t in SEARCH_TILTS for u in turns]
    closed = []  # (length, normal, section) of the closed loops through the marker
    for n in candidates:
        cut = plane_sections(v, f, origin, n)
        if cut:
            section = nearest_section(cut, v, origin)
            length = section.length(v)
            if negligible < length and section.closed:
                closed.append((length, n, section))
    closed.sort(key=lambda item: item[0])
    if apart is not None:
        # the shortest first: the first that parts them is the answer (each
        # test is a pass over the mesh's edges, `edge_keys`: _edge_keys)
        for _, n, section in closed:
            if _parts(v, edge_keys, section, apart):
                return n
    return next((n for _, n, section in closed if _holds_any(section, v, origin, n, [axis])),
                normal)


def _parts(v, edge_keys: tuple, section: CrossSection, apart: tuple) -> bool:
    """Whether the mesh (its _edge_keys) cut along `section` alone holds the
    markers of apart[0] and of apart[1] in no piece together."""
    pieces = _pieces(v, edge_keys, {0: section})
    return not set(pieces[apart[0]].tolist()) & set(pieces[apart[1]].tolist())


def _markers_beyond(rig: Rig, j: int, k: int) -> np.ndarray:
    """The markers of the joints reached from j's neighbour k without
    passing j (k among them)."""
    seen, frontier = {j, k}, [k]
    while frontier:
        frontier = [m for n in frontier for m in neighbours(rig, n) if m not in seen]
        seen.update(frontier)
    seen.discard(j)
    found = rig.markers[sorted(seen)]
    return found[found >= 0]


def _slid_section(v, f, rig: Rig, kinds: list[str], x: np.ndarray, j: int,
                  section: CrossSection, origin: np.ndarray, normal: np.ndarray):
    """Where a limb leaves a branch inside the trunk (a person's hip: the
    plane through its marker cuts the whole pelvis, round the other leg
    too), the first cross-section down the limb, towards its next joint,
    that holds no other limb: (next joint, that section, its plane's
    origin). None when the section holds no other limb, or j is not where
    a limb leaves a branch, or no such section is found within SLIDE_REACH."""
    around = neighbours(rig, j)
    branches = [k for k in around if kinds[k] == BRANCH]
    if len(branches) != 1:
        return None
    branch = branches[0]
    next_joint = next(k for k in around if k != branch)
    others = _other_limbs(rig, x, branch, j)
    if not _holds_any(section, v, origin, normal, others):
        return None
    down = normal if (x[next_joint] - origin) @ normal > 0 else -normal
    reach = SLIDE_REACH * float((x[next_joint] - origin) @ down)
    if not reach > 0:
        return None
    for s in np.arange(1, SLIDE_STEPS + 1) / SLIDE_STEPS:
        moved = origin + s * reach * down
        cut = plane_sections(v, f, moved, normal)
        if not cut:
            return None
        candidate = nearest_section(cut, v, moved)
        if candidate.closed and not _holds_any(candidate, v, moved, normal, others):
            return next_joint, candidate, moved
    return None


def _other_limbs(rig: Rig, x: np.ndarray, branch: int, j: int) -> list[tuple]:
    """The first two bones, as (start, end) points, of every limb leaving
    `branch` other than joint j's."""
    bones = []
    for k in neighbours(rig, branch):
        if k == j:
            continue
        bones.append((x[branch], x[k]))
        bones += [(x[k], x[m]) for m in neighbours(rig, k) if m != branch]
    return bones


def _holds_any(section: CrossSection, v: np.ndarray, origin: np.ndarray, normal: np.ndarray,
               bones: list[tuple]) -> bool:
    """Whether any of the bones passes through the plane inside the closed
    loop `section` (its winding number about the crossing point, in the
    plane, is not zero)."""
    if not section.closed:
        return False
    n = normal / np.linalg.norm(normal)
    e1 = np.cross(n, [1.0, 0.0, 0.0] if abs(n[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(n, e1)
    loop = section.points(v) - origin
    loop = np.stack([loop @ e1, loop @ e2], axis=1)
    for a, b in bones:
        da, db = (a - origin) @ n, (b - origin) @ n
        if da * db > 0 or da == db:
            continue
        crossing = a + da / (da - db) * (b - a) - origin
        p = loop - np.array([crossing @ e1, crossing @ e2])
        angles = np.arctan2(p[:, 1], p[:, 0])
        turn = np.mod(np.diff(np.append(angles, angles[0])) + np.pi, 2 * np.pi) - np.pi
        if abs(turn.sum()) > np.pi:
            return True
    return False


def _crossing_sections(v, rig: Rig, kinds: list[str], sections: dict, planes: dict,
                       x: np.ndarray) -> list[tuple[int, int]]:
    """Pairs (lower, higher joint) of neighbouring section joints whose
    cross-sections cross (a short, sharply bent bone: an elephant's neck to
    its head): each loop must lie wholly on its own side of the other's
    plane, or the mesh between them is no tube."""
    pairs = []
    for b, a in enumerate(rig.parents):
        if a < 0 or kinds[a] != SECTION or kinds[b] != SECTION:
            continue
        bone = x[b] - x[a]
        (oa, na), (ob, nb) = planes[a], planes[b]
        na, nb = (n if n @ bone > 0 else -n for n in (na, nb))
        if ((sections[b].points(v) - oa) @ na <= 0).any() or \
                ((sections[a].points(v) - ob) @ nb >= 0).any():
            pairs.append((min(a, b), max(a, b)))
    return pairs


def _wrong_pairs(rig: Rig, sections: dict, regions: dict, pieces: np.ndarray
                 ) -> tuple[list[tuple[int, int]], np.ndarray]:
    """Pairs of neighbouring joints found on different limbs (a left
    wrist's marker on the right wrist puts the joint there), and how many
    other joints' markers each tip holds: the mesh cut along every
    cross-section must have a piece between each two neighbouring
    cross-sections, and an end joint's tip must start at its neighbour's
    cross-section. A limb that curls (a tail round a body) keeps its
    pieces, so it is not mistaken for one. A tip that holds another joint's
    marker (most of the body beyond a plane put across the wrong limb) is
    wrong too."""
    touching = {j: set(pieces[s.edges.ravel()].tolist()) for j, s in sections.items()}
    wrong, held = [], np.zeros(len(rig), dtype=int)
    for b, a in enumerate(rig.parents):
        if a >= 0 and b in touching and int(a) in touching and not touching[b] & touching[int(a)]:
            wrong.append((int(a), b))
    for j, region in regions.items():
        neighbour = neighbours(rig, j)[0]
        # markers of joints other than it and its neighbour (whose plane runs through its own)
        held[j] = np.isin(np.delete(rig.markers, [j, neighbour]), region).sum()
        if held[j] or neighbour in sections and not np.isin(sections[neighbour].edges, region).any():
            wrong.append((neighbour, j))
    return wrong, held


def _raise_wrong_pairs(rig: Rig, wrong: list[tuple[int, int]], held: np.ndarray,
                       faces: np.ndarray, vertex_count: int) -> None:
    """Raise RigError naming the joint most to blame for the `wrong` pairs
    (_wrong_pairs), or the two joints of a pair whose markers lie on
    separate pieces of the mesh (faces (m, 3)), which no edge joins."""
    piece = surface_pieces(faces, vertex_count)
    for a, b in wrong:
        ma, mb = rig.markers[a], rig.markers[b]
        if ma >= 0 and mb >= 0 and piece[ma] != piece[mb]:
            raise RigError(f"joints {rig.names[a]!r} and {rig.names[b]!r}: their markers "
                           f"(vertices {ma} and {mb}) lie on separate pieces of the mesh, which "
                           f"has {len(np.unique(piece[faces]))} pieces that no edge joins; join "
                           "the pieces (merge their vertices where they meet)")
    blamed = np.zeros(len(rig), dtype=int)
    for a, b in wrong:
        blamed[[a, b]] += 1
    # The joint in the most such pairs; of equals, the tip holding most
    # markers, then one with a marker, deepest first.
    j = max(range(len(rig)), key=lambda k: (blamed[k], held[k], rig.markers[k] >= 0, k))
    others = [rig.names[a if b == j else b] for a, b in wrong if j in (a, b)]
    raise RigError(f"joint {rig.names[j]!r}: its cross-section is not on the same limb as that "
                   f"of {' and '.join(repr(n) for n in others)}: its marker (vertex "
                   f"{rig.markers[j]}) seems to be on another limb; move it onto the same limb as "
                   "its neighbours' markers")


def _tip_region(v, f, rig, kinds, sections, planes, pieces, x, j) -> np.ndarray:
    """The vertices of end joint j's tip: the piece of the mesh holding its
    marker once the mesh is cut along every cross-section (`pieces`), when its
    neighbour's (its parent's, or its one child's where the end is the root
    of a chain) is a closed loop; else (a hole in that loop, or no
    cross-section there) the part of that piece beyond the neighbour's
    cutting plane, or the plane halfway from the neighbour to the marker,
    connected to the marker. A plane alone is not enough: one put at a slant
    across a head runs on through the body below it."""
    neighbour = neighbours(rig, j)[0]
    marker = int(rig.markers[j])
    if marker < 0:
        raise RigError(f"joint {rig.names[j]!r}: an end joint needs a marker at its tip")
    piece = pieces == pieces[marker]
    if neighbour in sections and sections[neighbour].closed:
        return np.flatnonzero(piece)
    if kinds[neighbour] == SECTION:
        origin, normal = planes[neighbour]
        normal = normal if normal @ (v[marker] - origin) >= 0 else -normal
    else:
        origin = 0.5 * (x[neighbour] + v[marker])
        normal = v[marker] - x[neighbour]
    allowed = piece & ((v - origin) @ normal > 0)
    if not allowed[marker]:
        raise RigError(f"joint {rig.names[j]!r}: its marker (vertex {marker}) is not beyond "
                       f"the cross-section of {rig.names[neighbour]!r}; mark the tip's vertex")
    return _region(f, allowed, marker)


def _edge_keys(f: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """The mesh's edges (triangles.edges: each once, lower vertex first) and
    their keys low * vertex_count + high: what _pieces cuts."""
    mesh_edges = edges(f, vertex_count).astype(np.int64)
    return mesh_edges, mesh_edges[:, 0] * vertex_count + mesh_edges[:, 1]


def _pieces(v: np.ndarray, edge_keys: tuple[np.ndarray, np.ndarray],
            sections: dict) -> np.ndarray:
    """Labels (n,) of the pieces the mesh (its _edge_keys) falls into when
    it is cut along every cross-section in `sections`."""
    mesh_edges, keys = edge_keys
    cut = np.concatenate([s.edges for s in sections.values()] + [np.empty((0, 2), np.int32)])
    cut = np.sort(cut, axis=1).astype(np.int64)
    return connected_components(len(v), mesh_edges[~_among(keys, cut[:, 0] * len(v) + cut[:, 1])])


def _among(keys: np.ndarray, few: np.ndarray) -> np.ndarray:
    """np.isin(keys, few) for `few` much shorter than `keys`: a binary search
    of each key among the few sorted, instead of a sort of both together."""
    few = np.sort(few)
    if few.size == 0:
        return np.zeros(len(keys), dtype=bool)
    at = np.minimum(np.searchsorted(few, keys), len(few) - 1)
    return few[at] == keys
