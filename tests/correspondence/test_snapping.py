"""Snapping the corners of flipped triangles onto target vertices
(seqmorph.correspondence.snapping): a triangle dragged across a sharp rim of a thin plate
is laid back along it."""
import numpy as np

from seqmorph.geometry.kernels import TriangleTree, closest_points
from seqmorph.correspondence.snapping import snap_to_target_vertices
from seqmorph.geometry.pseudo_normals import FeatureNormals
from seqmorph.geometry.triangles import areas
from seqmorph.correspondence.unfolding import flipped_against


REACH = 0.1  # a target vertex farther from the compatible surface is uncovered


def _box(cells: int, size) -> tuple[np.ndarray, np.ndarray]:
    """A closed box centred at 0, each side a cells x cells grid, faces
    outward."""
    grid = np.linspace(0.0, 1.0, cells + 1)
    index = np.arange((cells + 1) ** 2).reshape(cells + 1, cells + 1)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    square = np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])
    x, y, z = np.diag(np.asarray(size, float))
    corner = -0.5 * (x + y + z)
    sides = [(corner, y, x), (corner + z, x, y), (corner, x, z), (corner + y, z, x),
             (corner, z, y), (corner + x, y, z)]
    vertices, faces = [], []
    for origin, u, v in sides:
        faces.append(square + len(vertices) * len(grid) ** 2)
        vertices.append(origin + grid[None, :, None] * u + grid[:, None, None] * v)
    vertices = np.concatenate([side.reshape(-1, 3) for side in vertices])
    _, first, welded = np.unique(np.round(vertices * 1e9).astype(np.int64), axis=0,
                                 return_index=True, return_inverse=True)
    return vertices[first], welded.ravel()[np.concatenate(faces)]


class _Plate:
    """A thin plate (the target), a coarse box of its size landed on it,
    and that box with its top corner dragged round the rim onto the
    underside, landed too: its triangles there face against the plate."""

    def __init__(self):
        self.vertices, self.faces = _box(8, (1.0, 1.0, 0.05))
        self.tree = TriangleTree(self.vertices, self.faces)
        self.normals = FeatureNormals(self.vertices, self.faces)
        self.coarse, self.coarse_faces = _box(2, (1.0, 1.0, 0.05))
        self.corner = int(np.argmax(self.coarse @ [1.0, 1.0, 1.0]))
        dragged = self.coarse.copy()
        dragged[self.corner] = [0.3, 0.3, -0.025]  # round the rim, onto the underside
        self.landed = self.tree.closest_points(dragged)

    def snap(self, landed, faces=None, held=None, reach=REACH):
        faces = self.coarse_faces if faces is None else faces
        held = np.zeros(len(self.coarse), dtype=bool) if held is None else held
        return snap_to_target_vertices(landed, faces, held, self.vertices, self.faces, self.tree,
                                       self.normals, 1e-12, reach)

    def flipped(self, points):
        return flipped_against(points, self.coarse_faces, self.tree, self.normals)


def test_a_corner_dragged_under_a_thin_plate_is_laid_back_on_its_vertices():
    plate = _Plate()
    landed = plate.landed
    assert plate.flipped(landed.points).sum() >= 1
    snapped = plate.snap(landed)
    assert not plate.flipped(snapped.points).any()
    assert (areas(snapped.points, plate.coarse_faces) > 1e-6).all()
    moved = np.flatnonzero((snapped.points != landed.points).any(axis=1))
    assert moved.size >= 1
    gap = np.linalg.norm(snapped.points[moved, None] - plate.vertices[None], axis=2).min(axis=1)
    np.testing.assert_array_equal(gap, 0.0)  # onto target vertices
    np.testing.assert_array_equal(snapped.distance[moved], 0.0)
    np.testing.assert_array_equal(plate.tree.closest_points(snapped.points).distance < 1e-12,
                                  True)


def test_held_vertices_stay_and_nothing_moves_without_a_flip():
    plate = _Plate()
    flat = plate.tree.closest_points(plate.coarse)
    np.testing.assert_array_equal(plate.snap(flat).points, flat.points)
    held = np.ones(len(plate.coarse), dtype=bool)
    np.testing.assert_array_equal(plate.snap(plate.landed, held=held).points, plate.landed.points)


def test_a_triangle_with_a_corner_twice_beside_the_dragged_corner_is_laid_back_as_well():
    # (corner, other, corner): a degenerate face as meshes have them. Both
    # of its slots of the moved corner move with it (one did, and the
    # arrays' lengths disagreed).
    plate = _Plate()
    corner, faces = plate.corner, plate.coarse_faces
    beside = faces[(faces == corner).any(axis=1)][0]
    other = int(beside[beside != corner][0])
    snapped = plate.snap(plate.landed, faces=np.vstack([faces, [corner, other, corner]]))
    assert not plate.flipped(snapped.points).any()
    assert (snapped.points[corner] != plate.landed.points[corner]).any()


def test_a_snap_that_would_leave_target_vertices_uncovered_is_not_taken():
    # Snapping the corners round the plate's rim lays some triangles as
    # chords over plate vertices that lie on the compatible surface now:
    # within a reach of 0.1 they stay covered and every snap is taken;
    # within 1e-6 those snaps would uncover them and are not taken, the
    # others still are.
    plate = _Plate()
    landed = plate.landed

    def lost_and_moved(reach):
        snapped = plate.snap(landed, reach=reach)
        before = closest_points(landed.points, plate.coarse_faces, plate.vertices).distance
        after = closest_points(snapped.points, plate.coarse_faces, plate.vertices).distance
        return ((before <= 1e-6) & (after > 1e-6)).sum(), set(np.flatnonzero(
            (snapped.points != landed.points).any(axis=1)))

    lost_far, moved_far = lost_and_moved(REACH)
    lost_near, moved_near = lost_and_moved(1e-6)
    assert lost_far > 0 and lost_near == 0
    assert moved_near and moved_near < moved_far


def test_the_coverage_check_follows_moves_that_no_target_point_is_near():
    # Moves whose triangles no target point is nearest need no check, but
    # the check's own surface must move with them: it kept their old
    # places, and later answers near them were asked of the wrong surface.
    from seqmorph.correspondence.snapping import _Covered
    from seqmorph.geometry.triangles import faces_around
    plate = _Plate()
    vertices = plate.landed.points.copy()
    points = np.array([[-0.5, -0.5, 0.03]])  # by one corner of the plate only
    covered = _Covered(vertices, plate.coarse_faces, points, REACH)
    start, around = faces_around(plate.coarse_faces, len(vertices))
    moved = np.array([plate.corner])
    target = plate.vertices[[int(np.argmax(plate.vertices @ [1.0, 1.0, 1.0]))]]
    assert covered.kept(moved, target, start, around).all()
    vertices[moved] = target  # as the caller does with the moves kept
    np.testing.assert_allclose(covered.tree.closest_points(vertices).distance, 0.0, atol=1e-12)
