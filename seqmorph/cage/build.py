"""The skeleton-driven cage (DESIGN.md step 3, paper Sec. 3.2 and [CF14]).

Every joint that is not a branch gets a ring of RING_SIZE cage vertices in
the plane of its cross-section, at the directions cos(a) v + sin(a) w of its
partition frame (a = 0, 45, ... degrees; a = 0, 90, 180, 270 are the four
partition points), far enough out that the ring encloses the mesh there.
Consecutive rings of a limb are joined by a tube of quads; an end joint's
ring is closed by a pyramid whose apex lies beyond the tip (the ring is sized
so that the pyramid holds the whole tip region). Each limb leaving a branch
gets a root ring where it leaves the trunk (an armpit, a groin: see
_root_section), joined to the limb joint's ring by a short tube, the stump;
a branch's root rings are kept apart, and joined by their convex hull, the
rings themselves left open, together with up to RING_SIZE bulge vertices of
the branch's own (at the ring directions of its frame, every 45 degrees
round its axis, where no bone leaves, as far out as the mesh reaches: the
back and belly of a trunk, the sides and front of a skirt), which give the
cage room and freedom where a hull face alone would span a whole torso.
A bulge is placed along its layout direction turned with the bones at its
branch from the layout pose to the rest pose, so it keeps clear of them in
any rest pose. Four bulges (+-v, +-w only) left the skin between the legs
and over the hips with too little freedom: with up to eight, and root
rings kept apart through the enclosure too (seqmorph.cage.enclosure),
samba's representation error went 4.60 -> 4.36 % (vertices past 3 %:
168 -> 72), the horse's 4.34 -> 4.05 %, the synthetic characters' mean no
worse and their max within 0.04 %.

The cage is cut into regions, those of the joint tree between its
cross-sections (seqmorph.cage.segmentation): each region's own closed cage
(CageRegion) is its faces and a fan closing each ring at its cross-sections.
A mesh vertex is bound in its own region's cage (seqmorph.cage.weights),
which is then fitted round that region's vertices (seqmorph.cage.enclosure),
so parts of the cage may overlap (legs that touch) without harm. This goes
past DESIGN.md step 3, which asks for one cage holding the whole mesh:
binding in one cage refused rest poses where body parts stand close and
let vertices take wild weights (issue 16).

Connectivity: tubes and caps depend on the joint tree only. A branch region
is triangulated from the hull of a normalized configuration (each opening
ring placed at unit distance along its bone, at a fixed radius, each bulge
beyond the openings' rims, nearly coplanar facets merged and triangulated by
vertex index), which depends on the tree and on the rough directions of the
bones at the branch only: two characters of one kind (quadrupeds with the
standard joints) get identical faces. A rig outside the standard skeletons
has no canonical pose; its branches are laid out from its own rest pose, or
from another cage's layout (`initial_cage(..., layout=other.layout)`: the
pose of the mesh it must match), and `check_compatible` says which branch
differs otherwise.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import MeshError, RigError
from ..geometry.cross_section import plane_sections
from ..geometry.hull import hull_polygons
from ..geometry.triangles import boundary_edges
from ..geometry.kernels import ray_hits
from ..skeleton.frames import joint_axes, kabsch, minimal_rotation, partition_frames
from ..skeleton.joints import BRANCH, END, Skeleton, neighbours
from ..skeleton.standard import CANONICAL_UP, canonical_positions
from .segmentation import TreeRegions, tree_regions

__all__ = ["Cage", "CageRegion", "initial_cage", "check_compatible", "ring_frames", "vertex_scales",
           "part_roots", "root_centres",
           "RING_SIZE", "MARGIN"]

RING_SIZE = 8
RING_ANGLES = np.arange(RING_SIZE) * 2 * np.pi / RING_SIZE  # in the (v, w) plane
MARGIN = 1.12          # rings sit this much outside the mesh
OPENING_RADIUS = 0.3   # ring radius in the normalized branch configuration
APEX_REACH = 2.0       # an end cap's apex, in multiples of the tip region's reach
ROOT_REACH = (0.2, 0.5)  # where a limb's root ring may sit, of the way from its joint to the branch
ROOT_STEPS = 7
ROOT_STUMP = 0.2   # where a root ring sits when the limb has no stump of its own
# Of half the distance between two root rings, kept free between them:
# 0.1, 0.2 and 0.3 measured with the rings kept apart through the
# enclosure, binding horse-gallop and samba at five rest frames each: 0.2
# gave a lower largest representation error than four bulges and crossing
# rings at nine of the ten, 0.1 and 0.3 at eight.
ROOT_GAP = 0.2
CUT_INSET = 0.1  # a bone's end on a closing ring, pulled this far into its region
ROOT_JUMP = 1.25        # a loop this much longer than one step nearer the limb has reached the trunk
BULGE_CLEARANCE = np.radians(40.0)  # a bulge's least angle to the bones at its branch
BULGE_LAYOUT = 1.25                 # bulge distance in the normalized branch layout


@dataclasses.dataclass
class Cage:
    """vertices (c, 3), faces (m, 3) int32 outward; joint (c,) int32: the
    joint each vertex is attached to; rings: joint -> its ring's vertex
    indices (partition points at 0, 2, 4, 6); apex: end joint -> vertex;
    bulges: branch joint -> its bulge vertices; branch_faces: branch joint
    -> the faces of its region; layout: the joint positions (J, 3) and
    partition frames (J, 3, 3) the branch regions were laid out from;
    face_region (m,): each face's region; regions: each region's own closed
    cage (CageRegion), in which its mesh vertices are bound (the tree's
    regions, seqmorph.cage.segmentation); roots: (branch, limb joint) ->
    the ring where that limb leaves the branch's part of the body."""

    vertices: np.ndarray
    faces: np.ndarray
    joint: np.ndarray
    rings: dict[int, np.ndarray]
    apex: dict[int, int]
    bulges: dict[int, np.ndarray]
    branch_faces: dict[int, np.ndarray]
    layout: tuple[np.ndarray, np.ndarray]
    face_region: np.ndarray
    regions: list[CageRegion]
    roots: dict[tuple[int, int], np.ndarray]


@dataclasses.dataclass
class CageRegion:
    """One region's own closed cage. Its local vertices are the cage
    vertices `vertices` (k,), then the centre of each ring closing it,
    `cap_rings` (r, RING_SIZE; local ids), beyond which lie the regions
    `across` (r,). faces (f, 3) in local ids, outward; cap_of (f,): the
    ring (0..r-1) a face closes, -1 for the cage's own faces; segments
    (s, 2, 3): the start and end of each of its bones at rest, inside it."""

    vertices: np.ndarray
    across: np.ndarray
    cap_rings: np.ndarray
    faces: np.ndarray
    cap_of: np.ndarray
    segments: np.ndarray

    def positions(self, cage_vertices: np.ndarray) -> np.ndarray:
        """Local vertex positions (k + r, 3) (or (..., k + r, 3) for cage
        sequences (..., c, 3)): its cage vertices, then its ring centres."""
        own = np.asarray(cage_vertices)[..., self.vertices, :]
        centres = own[..., self.cap_rings, :].mean(axis=-2)
        return np.concatenate([own, centres], axis=-2)

    def own(self, local_weights: np.ndarray) -> np.ndarray:
        """Weights (n, k + r) over the local vertices as weights (n, k) over
        the region's cage vertices (`vertices`): a centre's weight shared
        evenly by its ring."""
        k = len(self.vertices)
        own = local_weights[:, :k].copy()
        for i, ring in enumerate(self.cap_rings):
            own[:, ring] += local_weights[:, k + i, None] / len(ring)
        return own


def _ring_axes(skeleton: Skeleton) -> np.ndarray:
    """The normal of each joint's ring: its cutting plane's normal for a
    section joint (parent to child), the bone direction otherwise."""
    axes = joint_axes(skeleton.rest, skeleton.rig)
    for j, (_, normal) in skeleton.planes.items():
        axes[j] = normal
    return axes


def ring_frames(skeleton: Skeleton) -> np.ndarray:
    """Each joint's partition frame (J, 3, 3) on the rest mesh: u across its
    ring, v carried from the root; ring vertex k lies along
    cos(a_k) v + sin(a_k) w. Two meshes with the same tree get matching
    frames, which is what makes their rings correspond."""
    return partition_frames(_ring_axes(skeleton), skeleton.rest, skeleton.rig)


def _ring_radii(points: np.ndarray, centre: np.ndarray, frame: np.ndarray) -> np.ndarray:
    """Radii (RING_SIZE,) of a ring around `centre` in the (v, w) plane of
    `frame` whose polygon contains the points' projections, with MARGIN."""
    p = (points - centre) @ frame[1:].T  # (k, 2) in (v, w)
    directions = np.stack([np.cos(RING_ANGLES), np.sin(RING_ANGLES)], axis=1)
    support = np.maximum((p @ directions.T).max(axis=0), 0.0)
    if support.max() <= 0.0:
        return support  # the points all lie on the bone's line: no ring encloses them
    radii = np.maximum(support, 0.35 * support.max())
    # Scale until every point is inside the polygon: in the sector between
    # directions k and k+1, p = a d_k + b d_k+1 is inside when a/r_k + b/r_k+1 <= 1.
    sector = np.floor(np.mod(np.arctan2(p[:, 1], p[:, 0]), 2 * np.pi) /
                      (2 * np.pi / RING_SIZE)).astype(int) % RING_SIZE
    d0, d1 = directions[sector], directions[(sector + 1) % RING_SIZE]
    det = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
    a = (p[:, 0] * d1[:, 1] - p[:, 1] * d1[:, 0]) / det
    b = (d0[:, 0] * p[:, 1] - d0[:, 1] * p[:, 0]) / det
    scale = max(1.0, float((a / radii[sector] + b / radii[(sector + 1) % RING_SIZE]).max()))
    return radii * scale * MARGIN


def _sizing_points(skeleton: Skeleton, vertices: np.ndarray, j: int) -> np.ndarray:
    """Mesh points a joint's ring must enclose: its cross-section, for an
    end joint its tip region, for a virtual joint the mesh vertices nearer
    than half its shortest bone (at least its 32 nearest)."""
    if j in skeleton.sections:
        return skeleton.sections[j].points(vertices)
    if j in skeleton.regions:
        return vertices[skeleton.regions[j]]
    x = skeleton.rest
    reach = 0.5 * min(np.linalg.norm(x[k] - x[j]) for k in neighbours(skeleton.rig, j))
    distance = np.linalg.norm(vertices - x[j], axis=1)
    near = distance < reach
    return vertices[near] if near.sum() >= 32 else vertices[np.argsort(distance)[:32]]


def _cap_sizing_points(points: np.ndarray, centre: np.ndarray, axis: np.ndarray,
                       apex_distance: float) -> np.ndarray:
    """Tip-region points widened so that a ring enclosing them, closed by
    an apex at `apex_distance` along `axis`, holds the points themselves:
    the pyramid's section at height d is the ring shrunk by (1 - d / D), so
    a point at height d counts as its offset from the axis over (1 - d / D)."""
    height = np.clip((points - centre) @ axis, 0.0, None)
    along = centre + np.outer(height, axis)
    return along + (points - along) / (1.0 - height / apex_distance)[:, None]


def _root_section(skeleton: Skeleton, vertices: np.ndarray, faces: np.ndarray, branch: int,
                  limb: int, axis: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Where the limb of joint `limb` leaves branch joint `branch`'s part of
    the body (an armpit, a groin, the base of a neck or tail): a point on
    the bone from the limb's joint towards the branch, and the mesh points
    its ring must enclose. Planes across the limb (normal `axis`) are cut
    at ROOT_STEPS places between ROOT_REACH of the way along; the root is
    the last before the loop round the bone grows by ROOT_JUMP or more in
    one step (it has reached the trunk), or the farthest tried; where the
    trunk starts before the first, the limb's own ring moved ROOT_STUMP of
    the way (every limb has a root ring, so cages of one tree keep one
    connectivity)."""
    x = skeleton.centres
    bone = x[branch] - x[limb]
    previous = (skeleton.sections[limb].length(vertices) if limb in skeleton.sections else None)
    chosen = None
    for s in np.linspace(*ROOT_REACH, ROOT_STEPS):
        centre = x[limb] + s * bone
        cut = plane_sections(vertices, faces, centre, axis)
        if not cut:
            break
        loop = cut[int(np.argmin([np.linalg.norm(c.centroid(vertices) - centre) for c in cut]))]
        length = loop.length(vertices)
        if previous is not None and length > ROOT_JUMP * previous:
            break
        chosen, previous = (centre, loop.points(vertices)), length
    if chosen is None:  # the trunk starts right at the limb's cross-section: a short stump
        centre = x[limb] + ROOT_STUMP * bone
        chosen = (centre, _sizing_points(skeleton, vertices, limb) + ROOT_STUMP * bone)
    return chosen


def part_roots(vertices: np.ndarray, roots: dict, centres: dict) -> None:
    """Keep the root rings of one branch's limbs apart (two legs as thick as
    the gap between them would have overlapping stumps, and the vertices
    between the legs would follow one leg or the other): each ring vertex
    past the plane ROOT_GAP short of halfway between its ring's centre and
    another root ring's of its branch (`centres`: root -> (3,)) is moved
    back onto that plane along its normal. `vertices` (c, 3) is changed in
    place."""
    for (branch, a), ids in roots.items():
        for (other, b) in roots:
            if other != branch or b == a:
                continue
            gap = centres[branch, b] - centres[branch, a]
            half = 0.5 * np.linalg.norm(gap)
            normal = gap / max(2 * half, 1e-300)
            past = (vertices[ids] - centres[branch, a]) @ normal - (1 - ROOT_GAP) * half
            vertices[ids] -= np.maximum(past, 0.0)[:, None] * normal


def root_centres(vertices: np.ndarray, roots: dict) -> dict:
    """Each root ring's centre: root -> (3,)."""
    return {key: vertices[ids].mean(axis=0) for key, ids in roots.items()}


def _tube(a: np.ndarray, b: np.ndarray) -> list[list[int]]:
    """Outward triangles joining ring a to ring b (both counter-clockwise
    about the direction from a to b)."""
    faces = []
    for k in range(RING_SIZE):
        k1 = (k + 1) % RING_SIZE
        faces += [[a[k], a[k1], b[k1]], [a[k], b[k1], b[k]]]
    return faces


def _ring_directions(frame: np.ndarray) -> np.ndarray:
    """Unit directions (RING_SIZE, 3) of a ring's vertices in its frame."""
    return np.cos(RING_ANGLES)[:, None] * frame[1] + np.sin(RING_ANGLES)[:, None] * frame[2]


def _layout_pose(skeleton: Skeleton, frames: np.ndarray, layout) -> tuple[np.ndarray, np.ndarray]:
    """Joint positions and partition frames that branch layouts are built
    from: `layout` when given (another cage's, so both get the same faces),
    else the canonical pose of a standard skeleton when the rig is one (so
    every mesh with that tree gets the same cage faces), else the rest pose
    of this mesh."""
    rig = skeleton.rig
    if layout is not None:
        positions, layout_frames = (np.asarray(a, dtype=np.float64) for a in layout)
        if positions.shape != (len(rig), 3) or layout_frames.shape != (len(rig), 3, 3):
            raise RigError(f"layout: {len(rig)} joint positions and frames expected, got arrays "
                           f"of shapes {positions.shape} and {layout_frames.shape}")
        return positions, layout_frames
    canonical = canonical_positions(rig.names, rig.parents)
    if canonical is None:
        return skeleton.rest, frames
    axes = joint_axes(canonical, rig)
    for j in skeleton.planes:
        a, b = neighbours(rig, j)
        axes[j] = canonical[b] - canonical[a]
    return canonical, partition_frames(axes, canonical, rig, up=CANONICAL_UP)


def _bulge_directions(rig, j: int, positions: np.ndarray, frames: np.ndarray) -> list[float]:
    """The ring angles (of RING_ANGLES) at which branch j's frame points at
    least BULGE_CLEARANCE away from every bone at j in the layout pose: the
    directions of its bulge vertices."""
    bones = np.array([positions[k] - positions[j] for k in neighbours(rig, j)])
    bones /= np.linalg.norm(bones, axis=1, keepdims=True)
    return [angle for angle in RING_ANGLES
            if (bones @ _bulge_direction(frames[j], angle)).max() < np.cos(BULGE_CLEARANCE)]


def _bulge_direction(frame: np.ndarray, angle: float) -> np.ndarray:
    """The unit direction cos(angle) v + sin(angle) w of a branch's frame."""
    return np.cos(angle) * frame[1] + np.sin(angle) * frame[2]


def _layout_turn(rig, j: int, layout: np.ndarray, rest: np.ndarray) -> np.ndarray:
    """The rotation (3, 3) that best carries the bones at joint j in the
    layout pose onto those in the rest pose (their unit directions)."""
    def units(x):
        bones = np.array([x[k] - x[j] for k in neighbours(rig, j)])
        bones /= np.linalg.norm(bones, axis=1, keepdims=True)
        return np.concatenate([bones, -bones])  # centred on j: a turn about it
    return kabsch(units(layout), units(rest)[None])[0]


def _bulge_reach(skeleton: Skeleton, vertices: np.ndarray, faces: np.ndarray, j: int,
                 direction: np.ndarray) -> float:
    """How far the mesh reaches from branch joint j along `direction`: the
    nearest crossing of the mesh surface by that ray (the trunk's own
    surface, not a limb beyond it); half the branch's shortest bone when the
    ray leaves through a hole."""
    t = ray_hits(vertices, faces, skeleton.rest[j][None], direction[None]).first_t[0]
    if np.isfinite(t):
        return float(t)
    x = skeleton.rest
    return 0.5 * min(np.linalg.norm(x[k] - x[j]) for k in neighbours(skeleton.rig, j))


def _branch(rig, j: int, openings: dict, positions: np.ndarray, frames: np.ndarray,
            bulges: dict) -> list[list[int]]:
    """Triangles of branch j's region: the convex hull of the rings where its
    limbs leave it (`openings`: neighbour joint -> ring) and its bulge
    vertices (`bulges`: ring angle -> cage vertex) in a normalized
    configuration of the layout pose (`positions`, `frames`), the rings
    themselves left open."""
    around = neighbours(rig, j)
    ids = np.concatenate([openings[k] for k in around] + [list(bulges.values())]).astype(np.int64)
    # Each opening sits at unit distance along its bone, in the plane across
    # the bone: its ring directions are turned from the ring's own axis onto
    # the bone, so the opening lies flat on the hull even where a limb leaves
    # the bone at an angle (a biped's arm hangs down from a shoulder bone
    # that points up and out).
    bones = np.array([positions[k] - positions[j] for k in around], dtype=np.float64)
    bones /= np.linalg.norm(bones, axis=1, keepdims=True)
    # Openings of bones closer than 2 atan(OPENING_RADIUS) would overlap:
    # shrink them all to fit the closest pair.
    cosines = np.clip(bones @ bones.T, -1.0, 1.0)[np.triu_indices(len(around), 1)]
    radius = min(OPENING_RADIUS, 0.8 * np.tan(0.5 * np.arccos(cosines.max())))
    normalized = []
    for k, bone in zip(around, bones):
        axis = frames[k][0] if rig.parents[k] == j else -frames[k][0]
        directions = _ring_directions(frames[k]) @ minimal_rotation(axis, bone).T
        normalized.append(bone + radius * directions)
    # Bulges sit beyond every opening's rim, so each is a hull vertex.
    normalized += [[BULGE_LAYOUT * _bulge_direction(frames[j], angle)] for angle in bulges]
    openings = [set(range(i * RING_SIZE, (i + 1) * RING_SIZE)) for i in range(len(around))]
    try:
        polygons = hull_polygons(np.vstack(normalized), required=openings)
    except ValueError:
        raise MeshError(f"joint {rig.names[j]!r}: the bones at this branch are too close to "
                        "one plane or to each other to build a cage around it") from None
    faces = []
    for polygon in polygons:
        if set(polygon) in openings:
            continue
        # a fan from its first, lowest, index: the same for every mesh of the layout
        faces += [[ids[polygon[0]], ids[polygon[i]], ids[polygon[i + 1]]]
                  for i in range(1, len(polygon) - 1)]
    return faces


def initial_cage(skeleton: Skeleton, vertices, faces, layout=None) -> Cage:
    """The skeleton-driven cage of the rest mesh (vertices, faces) located
    by `skeleton`, before it is fitted around the mesh region by region
    (seqmorph.cage.enclosure). `layout`: another cage's `layout`, for a rig
    outside the standard skeletons that must get that cage's faces."""
    rig = skeleton.rig
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    axes = _ring_axes(skeleton)
    frames = ring_frames(skeleton)
    tree = tree_regions(rig, skeleton.sections)
    negligible = 1e-9 * np.linalg.norm(np.ptp(v, axis=0))  # a length, beside the mesh's size

    cage_vertices, joint, rings, apex = [], [], {}, {}
    for j, kind in enumerate(skeleton.kinds):
        if kind == BRANCH:
            continue
        centre = skeleton.centres[j]
        points = _sizing_points(skeleton, v, j)
        if kind == END:
            # The tip points away from the end's one neighbour: its child when
            # it is the root of a chain.
            outward = axes[j] if rig.parents[j] >= 0 else -axes[j]
            reach = max(float(((points - centre) @ outward).max()), 0.0)
            apex_distance = APEX_REACH * MARGIN * reach + negligible
            points = _cap_sizing_points(points, centre, outward, apex_distance)
        radii = _ring_radii(points, centre, frames[j])
        if not np.isfinite(radii).all() or radii.max() <= negligible:
            raise MeshError(f"joint {rig.names[j]!r}: the mesh around it has no extent across "
                            "its bone (is its marker on another limb than its neighbours'?)")
        rings[j] = np.arange(len(cage_vertices), len(cage_vertices) + RING_SIZE)
        cage_vertices += list(centre + radii[:, None] * _ring_directions(frames[j]))
        joint += [j] * RING_SIZE
        if kind == END:
            apex[j] = len(cage_vertices)
            cage_vertices.append(centre + apex_distance * outward)
            joint.append(j)

    cage_faces, face_region = [], []

    def add(new_faces: list, region: int) -> None:
        cage_faces.extend(new_faces)
        face_region.extend([region] * len(new_faces))

    for j, parent in enumerate(rig.parents):
        if parent >= 0 and j in rings and int(parent) in rings:
            add(_tube(rings[int(parent)], rings[j]), tree.region_of(int(parent), j, rig))
        if j in apex:
            # the ring runs counter-clockwise about its axis, so a cap beyond
            # it along the axis turns the ring's way, one behind it the other
            ring = rings[j] if parent >= 0 else rings[j][::-1]
            add([[ring[k], ring[(k + 1) % RING_SIZE], apex[j]] for k in range(RING_SIZE)],
                tree.region_of(j, neighbours(rig, j)[0], rig))
    roots = {}
    for j, kind in enumerate(skeleton.kinds):
        if kind != BRANCH:
            continue
        for k in neighbours(rig, j):
            if k not in rings:
                raise RigError(f"joint {rig.names[j]!r}: branch joints {rig.names[j]!r} and "
                               f"{rig.names[k]!r} are neighbours; insert a joint between them")
            centre, points = _root_section(skeleton, v, f, j, k, axes[k])
            radii = _ring_radii(points, centre, frames[k])
            ids = np.arange(len(cage_vertices), len(cage_vertices) + RING_SIZE)
            roots[j, k] = ids
            cage_vertices += list(centre + radii[:, None] * _ring_directions(frames[k]))
            joint += [j] * RING_SIZE  # it stays with the trunk as the limb folds
            # Rings run counter-clockwise about their joint's axis, parent to child.
            add(_tube(ids, rings[k]) if rig.parents[k] == j else _tube(rings[k], ids),
                tree.region_of(j, k, rig))
    parted = np.array(cage_vertices)
    part_roots(parted, roots, root_centres(parted, roots))
    cage_vertices = list(parted)
    branch_faces, branch_bulges = {}, {}
    layout_positions, layout_frames = _layout_pose(skeleton, frames, layout)
    for j, kind in enumerate(skeleton.kinds):
        if kind == BRANCH:
            bulges = {}
            # A bulge keeps to the rest pose's bones as it did to the
            # layout's, where its clearance was judged: the rest frame's own
            # axes put one of the chest's on a raised shoulder (samba bound
            # at frame 45, 11 % representation error).
            turn = _layout_turn(rig, j, layout_positions, skeleton.rest)
            for angle in _bulge_directions(rig, j, layout_positions, layout_frames):
                direction = turn @ _bulge_direction(layout_frames[j], angle)
                bulges[angle] = len(cage_vertices)
                cage_vertices.append(skeleton.rest[j] + MARGIN * direction *
                                     _bulge_reach(skeleton, v, f, j, direction))
                joint.append(j)
            branch_bulges[j] = np.array(list(bulges.values()), dtype=np.int64)
            openings = {k: roots[j, k] for k in neighbours(rig, j)}
            branch = _branch(rig, j, openings, layout_positions, layout_frames, bulges)
            branch_faces[j] = np.array(branch, dtype=np.int32)
            add(branch, tree.region_of(j, neighbours(rig, j)[0], rig))
    cage_faces = np.array(cage_faces, dtype=np.int32).reshape(-1, 3)
    face_region = np.array(face_region, dtype=np.int64)
    seams, segments = _seams(skeleton, tree, rings)
    return Cage(np.array(cage_vertices), cage_faces, np.array(joint, dtype=np.int32), rings, apex,
                branch_bulges, branch_faces, (layout_positions, layout_frames), face_region,
                _local_cages(cage_faces, face_region, seams, segments), roots)


def _seams(skeleton: Skeleton, tree: TreeRegions, rings: dict) -> tuple[list, list]:
    """The rings that close the cage's regions, as (ring, region on one
    side, region on the other): those of the cross-sections; and each
    region's bone segments (s, 2, 3) at rest, an end on a cross-section
    pulled CUT_INSET inside."""
    rig, x = skeleton.rig, skeleton.centres
    seams = [(rings[j], *(tree.region_of(j, n, rig) for n in neighbours(rig, j)))
             for j in sorted(skeleton.sections)]
    segments = []
    for bones in tree.bones:
        ends = []
        for a, c in bones:
            d = x[c] - x[a]
            ends.append((x[a] + CUT_INSET * d if a in skeleton.sections else x[a],
                         x[c] - CUT_INSET * d if c in skeleton.sections else x[c]))
        segments.append(np.array(ends, dtype=np.float64).reshape(-1, 2, 3))
    return seams, segments


def vertex_scales(cage: Cage) -> np.ndarray:
    """Each cage vertex's local size (c,): its ring's mean radius for a
    ring's or a root ring's vertex and an apex (its end joint's ring), the
    mean distance of a branch's bulges from their centre for a bulge."""
    scale = np.empty(len(cage.vertices))
    for ring in (*cage.rings.values(), *cage.roots.values()):
        corners = cage.vertices[ring]
        scale[ring] = np.linalg.norm(corners - corners.mean(axis=0), axis=1).mean()
    for j, apex in cage.apex.items():
        scale[apex] = scale[cage.rings[j][0]]
    for j, ids in cage.bulges.items():
        if len(ids):
            ring_scales = [scale[cage.roots[key][0]] for key in cage.roots if key[0] == j]
            scale[ids] = np.mean(ring_scales) if ring_scales else 1.0
    return np.maximum(scale, 1e-300)


def _local_cages(faces: np.ndarray, face_region: np.ndarray, seams: list,
                 segments: list) -> list[CageRegion]:
    """Each region's own closed cage: its faces, and a fan closing each
    ring it is open at (`seams`: (ring, region, region)) round the ring's
    centre, turned against the faces beside it so the region's cage is
    closed and outward. Two regions sharing a ring close it with the same
    fan, each facing out of its own side."""
    local = []
    for r in range(len(segments)):
        own = faces[face_region == r]
        closing = [(ring, b if a == r else a) for ring, a, b in seams if r in (a, b)]
        ids = np.unique(np.concatenate([own.ravel()] + [ring for ring, _ in closing]))
        index = np.full(int(faces.max()) + 1, -1, dtype=np.int64)
        index[ids] = np.arange(len(ids))
        open_edges = boundary_edges(own)
        cap_faces, cap_of = [], []
        for i, (ring, _) in enumerate(closing):
            at_ring = np.isin(open_edges, ring).all(axis=1)
            centre = len(ids) + i
            cap_faces += [[centre, index[b], index[a]] for a, b in open_edges[at_ring]]
            cap_of += [i] * len(ring)
        if len(open_edges) != sum(len(ring) for ring, _ in closing) or len(cap_of) != len(open_edges):
            raise MeshError("a region of the cage is open where no ring closes it (a branch "
                            "whose hull misses one of its rings)")
        local.append(CageRegion(
            vertices=ids,
            cap_rings=np.array([index[ring] for ring, _ in closing],
                               dtype=np.int64).reshape(len(closing), RING_SIZE),
            across=np.array([other for _, other in closing], dtype=np.int64),
            faces=np.vstack([index[own]] + ([np.array(cap_faces)] if cap_faces else []))
            .astype(np.int32),
            cap_of=np.concatenate([np.full(len(own), -1), np.array(cap_of, dtype=np.int64)]),
            segments=segments[r]))
    return local


def check_compatible(a: Cage, b: Cage, rig) -> None:
    """Raise MeshError when two cages built for rigs with the same joint
    tree differ in connectivity, naming the branch joint whose faces differ."""
    if a.faces.shape == b.faces.shape and np.array_equal(a.faces, b.faces):
        return
    for j in a.branch_faces:
        if not np.array_equal(a.branch_faces[j], b.branch_faces.get(j)):
            raise MeshError(f"joint {rig.names[j]!r}: the cages differ around this branch (the "
                            "bones leave it in different directions in the two rest meshes; "
                            "bind the second with the first cage's layout)")
    raise MeshError("the cages differ in connectivity")
