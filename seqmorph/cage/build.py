"""The skeleton-driven cage (DESIGN.md step 3, paper Sec. 3.2 and [CF14]).

Every joint that is not a branch gets a ring of RING_SIZE cage vertices in
the plane of its cross-section, at the directions cos(a) v + sin(a) w of its
partition frame (a = 0, 45, ... degrees; a = 0, 90, 180, 270 are the four
partition points), far enough out that the ring encloses the mesh there.
Consecutive rings of a limb are joined by a tube of quads; an end joint's
ring is closed by a pyramid whose apex lies beyond the tip (the ring is sized
so that the pyramid holds the whole tip region); a branch joint's
neighbouring rings are joined by their convex hull, the rings themselves
left open, together with up to four bulge vertices of the branch's own
(along +-v, +-w of its frame where no bone leaves, as far out as the mesh
reaches: the back and belly of a trunk, the sides of a skirt), which give
the cage room and freedom where a hull face alone would span a whole torso.
Whatever is still outside then pushes the cage faces it leaves through.

Connectivity: tubes and caps depend on the joint tree only. A branch region
is triangulated from the hull of a normalized configuration (each opening
ring placed at unit distance along its bone, at a fixed radius, each bulge
beyond the openings' rims, nearly coplanar facets merged and triangulated by vertex index), which depends on
the tree and on the rough directions of the bones at the branch only: two
characters of one kind (quadrupeds with the standard joints) get identical
faces. A rig outside the standard skeletons has no canonical pose; its
branches are laid out from its own rest pose, or from another cage's layout
(`build_cage(..., layout=other.layout)`: the pose of the mesh it must match),
and `check_compatible` says which branch differs otherwise.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import MeshError, RigError
from ..geometry.hull import hull_polygons
from ..geometry.kernels import ray_hits, winding_numbers
from ..skeleton.frames import joint_axes, minimal_rotation, partition_frames
from ..skeleton.joints import BRANCH, END, Skeleton, neighbours
from ..skeleton.standard import CANONICAL_UP, canonical_positions
from .segmentation import segment

__all__ = ["Cage", "build_cage", "check_compatible", "ring_frames", "RING_SIZE"]

RING_SIZE = 8
RING_ANGLES = np.arange(RING_SIZE) * 2 * np.pi / RING_SIZE  # in the (v, w) plane
MARGIN = 1.12          # rings sit this much outside the mesh
OPENING_RADIUS = 0.3   # ring radius in the normalized branch configuration
APEX_REACH = 2.0       # an end cap's apex, in multiples of the tip region's reach
BULGE_CLEARANCE = np.radians(40.0)  # a bulge's least angle to the bones at its branch
BULGE_LAYOUT = 1.25                 # bulge distance in the normalized branch layout
INFLATE_ROUNDS = 30
INFLATE_TOLERANCE = 5e-4  # fraction of mesh vertices that may stay outside


@dataclasses.dataclass
class Cage:
    """vertices (c, 3), faces (m, 3) int32 outward; joint (c,) int32: the
    joint each vertex is attached to; rings: joint -> its ring's vertex
    indices (partition points at 0, 2, 4, 6); apex: end joint -> vertex;
    bulges: branch joint -> its bulge vertices; branch_faces: branch joint
    -> the faces of its region; layout: the joint positions (J, 3) and
    partition frames (J, 3, 3) the branch regions were laid out from."""

    vertices: np.ndarray
    faces: np.ndarray
    joint: np.ndarray
    rings: dict[int, np.ndarray]
    apex: dict[int, int]
    bulges: dict[int, np.ndarray]
    branch_faces: dict[int, np.ndarray]
    layout: tuple[np.ndarray, np.ndarray]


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


def _bulge_directions(rig, j: int, positions: np.ndarray, frames: np.ndarray) -> list[tuple]:
    """The (row, sign) of branch j's partition-frame axes (+-v, +-w) that
    point at least BULGE_CLEARANCE away from every bone at j in the layout
    pose: the directions of its bulge vertices."""
    bones = np.array([positions[k] - positions[j] for k in neighbours(rig, j)])
    bones /= np.linalg.norm(bones, axis=1, keepdims=True)
    return [(row, sign) for row in (1, 2) for sign in (1.0, -1.0)
            if (bones @ (sign * frames[j][row])).max() < np.cos(BULGE_CLEARANCE)]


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


def _branch(rig, j: int, rings: dict, positions: np.ndarray, frames: np.ndarray,
            bulges: dict) -> list[list[int]]:
    """Triangles of branch j's region: the convex hull of its neighbours'
    rings and its bulge vertices (`bulges`: (row, sign) -> cage vertex) in a
    normalized configuration of the layout pose (`positions`, `frames`), the
    rings themselves left open."""
    around = neighbours(rig, j)
    for k in around:
        if k not in rings:
            raise RigError(f"joint {rig.names[j]!r}: branch joints {rig.names[j]!r} and "
                           f"{rig.names[k]!r} are neighbours; insert a joint between them")
    ids = np.concatenate([rings[k] for k in around] + [list(bulges.values())]).astype(np.int64)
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
    normalized += [[BULGE_LAYOUT * sign * frames[j][row]] for row, sign in bulges]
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
        start = polygon.index(min(polygon))  # fan from the lowest index: deterministic
        polygon = polygon[start:] + polygon[:start]
        faces += [[ids[polygon[0]], ids[polygon[i]], ids[polygon[i + 1]]]
                  for i in range(1, len(polygon) - 1)]
    return faces


def build_cage(skeleton: Skeleton, vertices, faces, layout=None) -> Cage:
    """The skeleton-driven cage of the rest mesh (vertices, faces) located
    by `skeleton`; rings are pushed outwards until (nearly) every mesh
    vertex is inside. `layout`: another cage's `layout`, for a rig outside
    the standard skeletons that must get that cage's faces."""
    rig = skeleton.rig
    root = int(np.flatnonzero(rig.parents < 0)[0])
    if skeleton.kinds[root] != BRANCH:
        raise RigError(f"joint {rig.names[root]!r}: the root of a rig needs three or more "
                       "neighbours (pelvis: spine, hips, tail); re-root the rig there")
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    axes = _ring_axes(skeleton)
    frames = ring_frames(skeleton)

    cage_vertices, joint, rings, apex = [], [], {}, {}
    for j, kind in enumerate(skeleton.kinds):
        if kind == BRANCH:
            continue
        centre = skeleton.rest[j]
        points = _sizing_points(skeleton, v, j)
        if kind == END:
            reach = max(float(((points - centre) @ axes[j]).max()), 0.0)
            apex_distance = APEX_REACH * MARGIN * reach + 1e-9 * np.linalg.norm(np.ptp(v, axis=0))
            points = _cap_sizing_points(points, centre, axes[j], apex_distance)
        radii = _ring_radii(points, centre, frames[j])
        if not np.isfinite(radii).all() or radii.max() <= 1e-9 * np.linalg.norm(np.ptp(v, axis=0)):
            raise MeshError(f"joint {rig.names[j]!r}: the mesh around it has no extent across "
                            "its bone (is its marker on another limb than its neighbours'?)")
        rings[j] = np.arange(len(cage_vertices), len(cage_vertices) + RING_SIZE)
        cage_vertices += list(centre + radii[:, None] * _ring_directions(frames[j]))
        joint += [j] * RING_SIZE
        if kind == END:
            apex[j] = len(cage_vertices)
            cage_vertices.append(centre + apex_distance * axes[j])
            joint.append(j)

    cage_faces = []
    for j, parent in enumerate(rig.parents):
        if parent >= 0 and j in rings and int(parent) in rings:
            cage_faces += _tube(rings[int(parent)], rings[j])
        if j in apex:
            ring = rings[j]
            cage_faces += [[ring[k], ring[(k + 1) % RING_SIZE], apex[j]] for k in range(RING_SIZE)]
    branch_faces, branch_bulges = {}, {}
    layout_positions, layout_frames = _layout_pose(skeleton, frames, layout)
    for j, kind in enumerate(skeleton.kinds):
        if kind == BRANCH:
            bulges = {}
            for row, sign in _bulge_directions(rig, j, layout_positions, layout_frames):
                direction = sign * frames[j][row]
                bulges[row, sign] = len(cage_vertices)
                cage_vertices.append(skeleton.rest[j] + MARGIN * direction *
                                     _bulge_reach(skeleton, v, f, j, direction))
                joint.append(j)
            branch_bulges[j] = np.array(list(bulges.values()), dtype=np.int64)
            branch = _branch(rig, j, rings, layout_positions, layout_frames, bulges)
            branch_faces[j] = np.array(branch, dtype=np.int32)
            cage_faces += branch
    cage = Cage(np.array(cage_vertices), np.array(cage_faces, dtype=np.int32),
                np.array(joint, dtype=np.int32), rings, apex, branch_bulges, branch_faces,
                (layout_positions, layout_frames))
    layers = _inflate(cage, skeleton, v, f)
    _check_single_layer(layers, skeleton, v)
    return cage


def _check_single_layer(layers: np.ndarray, skeleton: Skeleton, vertices: np.ndarray) -> None:
    """Raise MeshError when parts of the cage overlap around the mesh (a
    mesh vertex with winding number `layers` 2 or more): mean value weights
    there are meaningless, so every result built on them would be too."""
    doubled = layers > 1.5
    if doubled.mean() <= INFLATE_TOLERANCE:
        return
    nearest = np.argmin(np.linalg.norm(vertices[doubled, None] - skeleton.rest[None], axis=2), axis=1)
    joints, counts = np.unique(nearest, return_counts=True)
    worst = [skeleton.rig.names[j] for j in joints[np.argsort(-counts)][:3]]
    raise MeshError(f"the cage overlaps itself around {', '.join(worst)} "
                    f"({100 * doubled.mean():.1f} % of the mesh lies inside two parts of it): "
                    "body parts there are too close for their rings; move those joints' markers "
                    "to where the parts stand apart")


def _inflate(cage: Cage, skeleton: Skeleton, vertices: np.ndarray,
             faces: np.ndarray) -> np.ndarray:
    """Push cage faces out until (nearly) every mesh vertex is inside: a
    mesh vertex still outside moves the last cage face crossed by the segment
    to it from the nearest point of the bones of its own mesh region (so an
    arm hanging beside a skirt does not push the arm's cage into the skirt's)
    out along that face's normal, past it with MARGIN's room. A pushed vertex
    can tilt a neighbouring face inwards, so every round tests the whole mesh
    again. Returns the mesh vertices' final winding numbers."""
    regions = segment(skeleton, vertices, faces)
    for _ in range(INFLATE_ROUNDS):
        layers = winding_numbers(cage.vertices, cage.faces, vertices)
        outside = np.flatnonzero(layers < 0.5)
        if len(outside) <= INFLATE_TOLERANCE * len(vertices):
            break
        points = vertices[outside]
        origins = regions.nearest_bone_points(skeleton.rest, points, outside)
        # The last cage face crossed on the way from the bone to the vertex.
        face = ray_hits(cage.vertices, cage.faces, origins, points - origins, 1.0).last_face
        crossing = face >= 0
        face, point, origin = face[crossing], points[crossing], origins[crossing]
        tri = cage.vertices[cage.faces[face]]
        normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        normal /= np.linalg.norm(normal, axis=1, keepdims=True)
        needed = (np.einsum("ki,ki->k", point - tri[:, 0], normal) +
                  (MARGIN - 1.0) * np.linalg.norm(point - origin, axis=1))
        # Each cage vertex moves by the largest push asked of it, along the
        # mean of the normals of the faces asking.
        amount = np.zeros(len(cage.vertices))
        direction = np.zeros(cage.vertices.shape)
        for corner in range(3):
            ids = cage.faces[face, corner]
            np.maximum.at(amount, ids, needed)
            np.add.at(direction, ids, needed[:, None] * normal)
        length = np.linalg.norm(direction, axis=1, keepdims=True)
        cage.vertices += amount[:, None] * direction / np.maximum(length, 1e-300)
    return layers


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
