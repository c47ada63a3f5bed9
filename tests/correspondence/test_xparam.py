"""The compatible mesh (cross-parameterization, issue 5 in progress): the
properties that hold already, on the synthetic pair, and its failure modes."""
import dataclasses

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.binding import Binding, cage_mesh
from seqmorph._arrays import abs_row_sums
from seqmorph.geometry.kernels import closest_points, mvc_weights
from seqmorph.correspondence.xparam import (WHOLE_CAGE_SUM, WHOLE_CAGE_SUM_BAND, _aligned,
                                            _undegenerate, cross_parameterize, surface_quality)


@pytest.mark.parametrize("source_name, target_name", [("tabby", "hound"), ("hound", "tabby")])
def test_compatible_mesh_lies_on_the_target_and_covers_it(pair, source_name, target_name):
    source, target = pair[source_name][1], pair[target_name][1]
    compatible = cross_parameterize(source, target)
    assert compatible.vertices.shape == source.vertices.shape
    assert np.array_equal(compatible.faces, source.faces)
    quality = surface_quality(compatible, source, target)
    assert quality["max distance to target"] < 1e-3
    assert quality["target vertices beyond 1 %"] < 0.01
    assert quality["max marker distance"] < 0.01
    assert quality["flipped triangles"] < 0.005  # the bound
    assert quality["new degenerate triangles"] == 0


def _tip_spacing(vertices, faces, tip):
    around = np.unique(faces[(faces == tip).any(axis=1)])
    return np.linalg.norm(vertices[around[around != tip]] - vertices[tip], axis=1).mean()


def test_compatible_mesh_is_as_fine_at_the_tips_as_the_target(pair):
    # A tip vertex alone at a snout's point with its neighbours far back makes a spike
    # in every shape blended between the source and the compatible mesh.
    source, target = pair["tabby"][1], pair["hound"][1]
    compatible = cross_parameterize(source, target)
    for j, kind in enumerate(source.skeleton.kinds):
        if kind == "end":
            fitted = _tip_spacing(compatible.vertices, source.faces, source.rig.markers[j])
            own = _tip_spacing(target.vertices, target.faces, target.rig.markers[j])
            assert fitted < 2.0 * own, source.rig.names[j]


def test_a_target_only_caged_gives_the_compatible_mesh_its_binding_gives(pair):
    # The xparam command cages its target without weighting it (cage_mesh): nothing
    # a binding holds beyond its cage may be read, nor the cage differ from bind's.
    source = pair["tabby"][1]
    character, target = pair["hound"]
    caged = cage_mesh(character.vertices, character.faces, character.rig)
    assert not isinstance(caged, Binding) and not hasattr(caged, "weights")
    assert np.array_equal(caged.cage.vertices, target.cage.vertices)
    assert np.array_equal(caged.labels, target.labels)
    assert set(target.timings) - set(caged.timings) == {"mvc"}
    assert np.array_equal(cross_parameterize(source, caged).vertices,
                          cross_parameterize(source, target).vertices)


def test_a_source_only_caged_is_aligned_as_its_binding_is(pair):
    # The xparam command cages its source without weights too: the alignment makes the
    # region weights of the rows it mixes in (where the whole cage passes too close),
    # so a caged source and its binding start the fitting from the same mesh.
    character, source = pair["sphinx"]
    caged = cage_mesh(character.vertices, character.faces, character.rig)
    target_cage = pair["elephant"][1].cage.vertices
    whole = mvc_weights(source.cage.vertices, source.cage.faces, source.vertices)
    assert (abs_row_sums(whole) > WHOLE_CAGE_SUM).sum() > 100  # rows that mix them in
    aligned = _aligned(caged, target_cage)
    assert np.array_equal(aligned, _aligned(source, target_cage))
    # the binding's own rows, as a product over them all, give the same mesh to rounding
    mix = np.clip((abs_row_sums(whole) - WHOLE_CAGE_SUM) / WHOLE_CAGE_SUM_BAND, 0, 1)[:, None]
    expected = (1 - mix) * (whole @ target_cage) + mix * (source.weights @ target_cage)
    assert np.allclose(aligned, expected, rtol=0, atol=1e-12)


def test_cli_xparam_writes_the_compatible_mesh_and_its_figures(tmp_path, capsys):
    from seqmorph.cli import main as cli_main
    for name in ("tabby", "hound"):
        c = synthetic.make_character(name)
        seqmorph.io.write_obj(tmp_path / f"{name}.obj", c.vertices, c.faces)
        seqmorph.save_rig(tmp_path / f"{name}.json", c.rig)
    args = ["xparam", "--source-rest", str(tmp_path / "tabby.obj"),
            "--source-rig", str(tmp_path / "tabby.json"),
            "--target-rest", str(tmp_path / "hound.obj"),
            "--target-rig", str(tmp_path / "hound.json"), "--out", str(tmp_path / "c.obj")]
    assert cli_main(args) == 0
    vertices, faces = seqmorph.io.read_obj(tmp_path / "c.obj")
    tabby = synthetic.make_character("tabby")
    assert np.array_equal(faces, tabby.faces) and vertices.shape == tabby.vertices.shape
    printed = capsys.readouterr().out
    assert "template fitting" in printed and "flipped triangles" in printed


def _marker_moved(rig, joint, onto):
    markers = rig.markers.copy()
    names = list(rig.names)
    markers[names.index(joint)] = rig.markers[names.index(onto)]
    return dataclasses.replace(rig, markers=markers)


@pytest.mark.parametrize("joint, onto", [("wrist_l", "wrist_r"), ("front_foot_l", "hind_foot_l")])
def test_a_marker_on_the_wrong_limb_is_refused_before_any_fitting(joint, onto):
    tabby = synthetic.make_character("tabby")
    with pytest.raises(seqmorph.RigError, match=rf"joint '{joint}'.*not on the same limb.*another limb"):
        seqmorph.bind(tabby.vertices, tabby.faces, _marker_moved(tabby.rig, joint, onto))


def _holed(character, centre, radius):
    """The character's faces without those within `radius` (of the diagonal) of `centre`."""
    diagonal = np.linalg.norm(np.ptp(character.vertices, axis=0))
    near = np.linalg.norm(character.vertices - centre, axis=1) < radius * diagonal
    return character.faces[~near[character.faces].all(axis=1)]


def test_a_hole_in_the_target_at_a_marker_is_refused_naming_the_joint():
    hound = synthetic.make_character("hound")
    snout = hound.rig.markers[list(hound.rig.names).index("head_end")]
    faces = _holed(hound, hound.vertices[snout], 0.04)
    with pytest.raises(seqmorph.RigError, match="'head_end'.*in no face"):
        seqmorph.bind(hound.vertices, faces, hound.rig)


def test_a_hole_in_a_branch_region_of_the_target_is_spanned_by_the_source_triangles(pair):
    # The documented fallback (xparam's docstring): nothing fails, the source's
    # triangles span the hole with their corners on the surface around it.
    source, hound = pair["tabby"][1], pair["hound"][0]
    chest = pair["hound"][1].skeleton.rest[list(hound.rig.names).index("chest")]
    # the underside of the chest, on the midline between the front legs (y is up)
    midline = np.flatnonzero(np.abs(hound.vertices[:, [0, 2]] - chest[[0, 2]]).max(axis=1) <
                             0.02 * np.linalg.norm(np.ptp(hound.vertices, axis=0)))
    underside = hound.vertices[midline[np.argmin(hound.vertices[midline, 1])]]
    faces = _holed(hound, underside, 0.04)
    assert len(faces) < len(hound.faces) - 50
    target = seqmorph.bind(hound.vertices, faces, hound.rig, layout=source.cage.layout)
    compatible = cross_parameterize(source, target)
    quality = surface_quality(compatible, source, target)
    assert quality["max distance to target"] < 1e-3
    assert quality["target vertices beyond 1 %"] < 0.01
    assert quality["max marker distance"] < 0.01
    assert quality["flipped triangles"] < 0.02


def test_triangles_flattened_by_the_projection_are_opened_on_the_target_surface():
    # A target square (two triangles) and a source fan whose projection puts
    # two neighbours on one point and three corners on one line.
    from types import SimpleNamespace
    target = SimpleNamespace(vertices=np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float),
                             faces=np.array([[0, 1, 2], [0, 2, 3]]))
    landed = np.array([[0.2, 0.2, 0], [0.2, 0.2, 0], [0.6, 0.3, 0],   # 0 and 1 coincide
                       [0.3, 0.5, 0], [0.5, 0.5, 0], [0.7, 0.5, 0]])  # 3, 4, 5 on one line
    faces = np.array([[0, 1, 2], [3, 4, 5], [1, 2, 4]])
    source = SimpleNamespace(vertices=landed + np.random.default_rng(0).normal(0, 0.05, (6, 3)))
    projected = closest_points(target.vertices, target.faces, landed)
    opened = _undegenerate(projected, faces, source, target, 1e-10)
    tri = opened[faces]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    assert (area > 1e-4).all()
    assert np.allclose(opened[:, 2], 0)
    assert (opened[:, :2] >= 0).all() and (opened[:, :2] <= 1).all()
    assert np.linalg.norm(opened - landed, axis=1).max() < 0.2


def test_a_fold_in_an_end_cap_is_undone_in_the_cap_parameter_disk(pair):
    from seqmorph.correspondence.unfolding import flipped_against, unfold
    from seqmorph.geometry.kernels import TriangleTree
    from seqmorph.geometry.pseudo_normals import FeatureNormals
    from seqmorph.geometry.triangles import edges
    hound = pair["hound"][1]
    v, f = hound.vertices, hound.faces
    head_end = list(hound.rig.names).index("head_end")
    head = hound.skeleton.regions[head_end]
    # push three snout vertices through their neighbours: the target's own mesh, folded
    snout = head[np.argsort(np.linalg.norm(v[head] - v[hound.rig.markers[head_end]], axis=1))]
    folded = v.copy()
    mesh_edges = edges(f, len(v))
    for vertex in snout[[20, 60, 100]]:
        edge = mesh_edges[(mesh_edges == vertex).any(axis=1)][0]
        neighbour = edge[edge != vertex][0]
        folded[vertex] = v[vertex] + 1.8 * (v[neighbour] - v[vertex])
    tree = TriangleTree(v, f)
    landed = tree.closest_points(folded)
    normals = FeatureNormals(v, f)
    before = flipped_against(landed.points, f, tree, normals).sum()
    held = np.zeros(len(v), dtype=bool)
    held[hound.rig.markers] = True
    diagonal = np.linalg.norm(np.ptp(v, axis=0))
    unfolded = unfold(landed, f, mesh_edges, held, v, hound, tree, normals, 0.01 * diagonal)
    assert before >= 6 and flipped_against(unfolded.points, f, tree, normals).sum() == 0
    assert np.abs(tree.closest_points(unfolded.points).distance).max() < 1e-9 * diagonal
    moved = np.linalg.norm(unfolded.points - landed.points, axis=1) > 0
    assert np.isin(np.flatnonzero(moved), head).all() and not moved[held].any()


def test_a_cap_touching_itself_at_a_vertex_is_cut_to_one_disk():
    from seqmorph.correspondence.unfolding import _disk_like
    from seqmorph.correspondence.parameterization import boundary_loops

    def grid(n, offset):
        index = np.arange(n * n).reshape(n, n) + offset
        return [[index[i, j], index[i + 1, j], index[i + 1, j + 1]] for i in range(n - 1)
                for j in range(n - 1)] + [[index[i, j], index[i + 1, j + 1], index[i, j + 1]]
                                          for i in range(n - 1) for j in range(n - 1)]
    small, large = np.array(grid(3, 0)), np.array(grid(5, 9))
    large[large == 9] = 8  # the large grid's first corner is the small one's last
    faces = np.vstack([small, large])
    with pytest.raises(seqmorph.MeshError, match="twice"):
        boundary_loops(faces)
    keep = _disk_like(faces)
    assert keep[len(small):].sum() >= len(large) - 2 and not keep[:len(small)].any()
    assert len(boundary_loops(faces[keep])) == 1


def test_placing_by_the_source_shape_puts_a_fold_of_the_target_itself_back_exactly(pair):
    # With the target's own mesh as the source, the source's mean value weights are
    # those of the disk's parameterization, so the pushed vertices return to their place.
    from seqmorph.geometry.kernels import TriangleTree, VertexGraph
    from seqmorph.geometry.triangles import barycentric, edges, faces_around
    from seqmorph.correspondence.parameterization import mean_value_weights, place_by_weights
    from seqmorph.correspondence.unfolding import RINGS, _lay_in_disk, _lift, _untangle
    hound = pair["hound"][1]
    v, f = hound.vertices, hound.faces
    head_end = list(hound.rig.names).index("head_end")
    head = hound.skeleton.regions[head_end]
    inside = np.zeros(len(v), dtype=bool)
    inside[head] = True
    cap = np.flatnonzero(inside[f].all(axis=1))
    snout = head[np.argsort(np.linalg.norm(v[head] - v[hound.rig.markers[head_end]], axis=1))]
    mesh_edges = edges(f, len(v))
    folded = v.copy()
    for vertex in snout[[20, 60, 100]]:
        edge = mesh_edges[(mesh_edges == vertex).any(axis=1)][0]
        folded[vertex] = v[vertex] + 1.8 * (v[edge[edge != vertex][0]] - v[vertex])
    landed = TriangleTree(v, f).closest_points(folded)
    in_cap = np.zeros(len(f), dtype=bool)
    in_cap[cap] = True
    lifted = _lift(landed, f, mesh_edges, np.zeros(len(v), dtype=bool),
                   _lay_in_disk(v, f, in_cap), v, faces_around(f, len(v)),
                   faces_around(mesh_edges, len(v)), VertexGraph(len(v), mesh_edges))
    np.testing.assert_array_equal(lifted.ids, np.sort(lifted.ids))
    weights = mean_value_weights(v[lifted.ids], lifted.faces)
    moved, positions, lies_on = _untangle(
        lifted, lambda uv, placed: place_by_weights(uv, placed, *weights), RINGS)
    assert set(snout[[20, 60, 100]]) <= set(moved)
    np.testing.assert_allclose(positions, v[moved], atol=1e-9 * np.ptp(v))
    # each on the target face it names, one of the cap's (a cap has no hole's fan)
    assert lies_on.min() >= 0 and in_cap[lies_on].all()
    corners = v[f[lies_on]]
    inside_face = barycentric(positions, v, f[lies_on])
    assert (inside_face >= -1e-9).all()
    np.testing.assert_allclose(np.einsum("ij,ijk->ik", inside_face, corners), positions,
                               atol=1e-9 * np.ptp(v))


def test_a_finer_compatible_mesh_places_more_rings_around_its_folds(pair):
    # as many rings as RINGS up to FINE_SOURCE compatible edges per target edge,
    # then as many more as it is finer, so the neighbourhood spans as much target
    from seqmorph.geometry.triangles import edges
    from seqmorph.correspondence.unfolding import FINE_SOURCE, RINGS, _fold_rings
    hound = pair["hound"][1]
    own = edges(hound.faces, len(hound.vertices))
    assert _fold_rings(hound.vertices, own, hound) == RINGS
    assert _fold_rings(hound.vertices / FINE_SOURCE, own, hound) == RINGS
    assert _fold_rings(hound.vertices / (2 * FINE_SOURCE), own, hound) == 2 * RINGS
    assert _fold_rings(hound.vertices / (4 * FINE_SOURCE), own, hound) == 4 * RINGS


def test_a_folded_piece_with_nothing_held_around_it_is_left_as_it_is(pair):
    # A separate little closed piece (an eye, say) lying inside-out on the snout: every
    # one of its vertices could move, so no placing is unique; unfolding must not fail.
    from seqmorph.geometry.kernels import TriangleTree
    from seqmorph.geometry.pseudo_normals import FeatureNormals
    from seqmorph.geometry.triangles import edges
    from seqmorph.correspondence.unfolding import unfold
    from conftest import icosphere
    hound = pair["hound"][1]
    v, f = hound.vertices, hound.faces
    tip = v[hound.rig.markers[list(hound.rig.names).index("head_end")]]
    ball_v, ball_f = icosphere(1)
    diagonal = np.linalg.norm(np.ptp(v, axis=0))
    near_tip = tip + 0.002 * diagonal * ball_v - 0.004 * diagonal * (tip - v.mean(axis=0)) / \
        np.linalg.norm(tip - v.mean(axis=0))
    both_v = np.vstack([v, near_tip])
    both_f = np.vstack([f, ball_f[:, ::-1] + len(v)])  # inside-out
    tree = TriangleTree(v, f)
    landed = tree.closest_points(both_v)
    held = np.zeros(len(both_v), dtype=bool)
    held[hound.rig.markers] = True
    unfolded = unfold(landed, both_f, edges(both_f, len(both_v)), held, both_v, hound, tree,
                      FeatureNormals(v, f), 0.01 * diagonal)
    assert np.isfinite(unfolded.points).all()
    np.testing.assert_array_equal(unfolded.points[:len(v)], landed.points[:len(v)])


def _grid(n: int, first: int = 0) -> tuple[np.ndarray, np.ndarray]:
    index = first + np.arange(n * n).reshape(n, n)
    faces = np.array([[index[i, j], index[i + 1, j], index[i + 1, j + 1]]
                      for i in range(n - 1) for j in range(n - 1)] +
                     [[index[i, j], index[i + 1, j + 1], index[i, j + 1]]
                      for i in range(n - 1) for j in range(n - 1)])
    return index, faces


def _enclosed_by_whole_components(inside, grid_edges, held, limit):
    """The parts next to the piece that _enclosed must find, from every
    outside part of the whole mesh at once: small, not the largest, no
    marker."""
    from seqmorph.geometry.kernels import connected_components
    outside = ~inside
    keep = outside[grid_edges].all(axis=1)
    part = connected_components(len(inside), grid_edges[keep])
    size = np.bincount(part[outside], minlength=part.max() + 1)
    next_to = np.zeros(len(size), dtype=bool)
    touching = grid_edges[inside[grid_edges].any(axis=1)].ravel()
    next_to[part[touching[outside[touching]]]] = True
    enclosed = next_to & (size > 0) & (size < limit)
    enclosed[size.argmax()] = False
    enclosed[part[held & outside]] = False
    return enclosed[part] & outside


@pytest.mark.parametrize("width, border, dip", [(9, 1, 2), (60, 10, 12)])
def test_a_piece_a_fold_carried_out_of_the_region_is_lifted_unless_it_holds_a_marker(
        width, border, dip):
    # The second case: a dip deeper than the first rings grown (they are doubled),
    # and a rest of the body grown only until it is too large to be enclosed.
    from seqmorph.geometry.kernels import VertexGraph
    from seqmorph.geometry.triangles import edges
    from seqmorph.correspondence.unfolding import ISLAND_FRACTION, _enclosed
    index, faces = _grid(width)
    count = width * width
    grid_edges = edges(faces, count)
    graph = VertexGraph(count, grid_edges)
    inside = np.zeros((width, width), dtype=bool)
    inside[border:-border, border:-border] = True  # the border is the rest of the body
    at = slice(width // 2 - dip // 2, width // 2 - dip // 2 + dip)
    inside[at, at] = False                          # a block landed outside: a fold's dip
    inside = inside.ravel()
    held = np.zeros(count, dtype=bool)
    enclosed = _enclosed(inside, graph, held)
    np.testing.assert_array_equal(np.flatnonzero(enclosed), np.sort(index[at, at].ravel()))
    np.testing.assert_array_equal(enclosed, _enclosed_by_whole_components(
        inside, grid_edges, held, ISLAND_FRACTION * inside.sum()))
    held[index[at, at][0, 0]] = True   # a marker there: another part of the body, not a dip
    assert not _enclosed(inside, graph, held).any()
    # nothing outside, or nothing inside: nothing enclosed
    assert not _enclosed(np.ones(count, dtype=bool), graph, held).any()
    assert not _enclosed(np.zeros(count, dtype=bool), graph, held).any()


def test_enclosed_parts_match_every_outside_part_of_the_whole_mesh(rng):
    # random pieces of a grid: the parts grown from the piece are those the whole
    # mesh's components give
    from seqmorph.geometry.kernels import VertexGraph
    from seqmorph.geometry.triangles import edges
    from seqmorph.correspondence.unfolding import ISLAND_FRACTION, _enclosed
    index, faces = _grid(30)
    grid_edges = edges(faces, 900)
    graph = VertexGraph(900, grid_edges)
    for _ in range(40):
        inside = rng.random(900) < rng.uniform(0.3, 0.9)
        held = rng.random(900) < 0.01
        np.testing.assert_array_equal(
            _enclosed(inside, graph, held),
            _enclosed_by_whole_components(inside, grid_edges, held,
                                          ISLAND_FRACTION * inside.sum()))


def test_a_separate_shell_is_not_enclosed_by_a_piece_and_stays_where_it_landed_in_one():
    # An eye: a small part of the mesh of its own. Away from the piece it is no dip of
    # a fold (lifting it left every placing without a unique answer); landed in the
    # piece, nothing around it holds it, so it keeps its place.
    from seqmorph.geometry.kernels import ClosestPoints, VertexGraph
    from seqmorph.geometry.triangles import edges, faces_around
    from seqmorph.correspondence.unfolding import ISLAND_FRACTION, _Disk, _enclosed, _lift
    width = 15
    index, faces = _grid(width)
    grid_count = width * width
    eye_index, eye_faces = _grid(3, first=grid_count)
    both = np.vstack([faces, eye_faces])
    count = grid_count + 9
    both_edges = edges(both, count)
    faces_at, edges_at = faces_around(both, count), faces_around(both_edges, count)
    graph = VertexGraph(count, both_edges)
    inside = np.zeros(count, dtype=bool)
    inside[index[1:-1, 1:-1].ravel()] = True
    held = np.zeros(count, dtype=bool)
    assert 9 < ISLAND_FRACTION * inside.sum()  # small enough to be enclosed, were it a dip
    assert not _enclosed(inside, graph, held).any()
    # the grid is the target too, its inner faces the piece; the eye landed on one
    grid = np.column_stack([index.ravel() % width, index.ravel() // width,
                            np.zeros(grid_count)]).astype(float)
    piece = np.flatnonzero(inside[faces].all(axis=1))
    corners = np.unique(faces[piece])
    disk = _Disk(piece, corners, np.searchsorted(corners, faces[piece]), [],
                 grid[corners, :2] / width, grid[corners], None, None, grid[corners])
    first_face = faces_at[1][faces_at[0][:grid_count]]   # a triangle at each grid vertex
    middle = index[width // 2, width // 2]
    landed = ClosestPoints(np.vstack([grid, np.tile(grid[middle], (9, 1))]),
                           np.concatenate([first_face, np.full(9, piece[0])]), np.zeros(count))
    lifted = _lift(landed, both, both_edges, held, disk, grid, faces_at, edges_at, graph)
    eye = np.isin(lifted.ids, eye_index.ravel())
    assert eye.sum() == 9 and lifted.fixed[eye].all()
    assert not lifted.fixed[~eye].all()
    # nothing landed in the disk: nothing to lift
    elsewhere = ClosestPoints(landed.points, np.full(count, len(faces) - 1), landed.distance)
    assert _lift(elsewhere, both, both_edges, held, disk, grid, faces_at, edges_at,
                 graph) is None


def test_coverage_counts_a_placing_tried_and_follows_the_one_kept():
    from conftest import icosphere
    from seqmorph.geometry.kernels import closest_points
    from seqmorph.correspondence.unfolding import _Coverage
    from seqmorph.geometry.triangles import faces_around
    vertices, faces = icosphere(3)
    points = vertices * 1.02
    reach = 0.03
    mesh = vertices.copy()
    coverage = _Coverage(mesh, faces, reach, faces_around(faces, len(mesh)))

    def fresh(placed):
        return int((closest_points(placed, faces, points).distance > reach).sum())

    assert coverage.uncovered(points) == fresh(mesh) == 0
    moved = np.flatnonzero(vertices[:, 2] > 0.7)
    pushed = vertices[moved] * 0.8
    tried = mesh.copy()
    tried[moved] = pushed
    assert coverage.uncovered(points, moved, pushed) == fresh(tried) > 0
    assert coverage.uncovered(points) == 0          # the tree is back as the mesh is
    mesh[moved] = pushed                            # the placing kept
    coverage.moved(moved)
    assert coverage.uncovered(points) == fresh(tried)
    # tried against the surface as it is now, which it has counted: a placing
    # that covers its uncovered points again, and one that uncovers others
    # while those stay uncovered, count as a query of every point does
    assert coverage.uncovered(points, moved, vertices[moved]) == fresh(vertices) == 0
    lowered = np.flatnonzero(vertices[:, 2] < -0.7)
    both = tried.copy()
    both[lowered] = vertices[lowered] * 0.8
    assert coverage.uncovered(points, lowered, both[lowered]) == fresh(both) > fresh(tried)


def test_an_eye_of_its_own_does_not_keep_the_body_from_unfolding(pair, monkeypatch):
    # hound -> elephant, the hound with a small closed shell in its head: the eye was
    # lifted as a dip of every piece, every placing failed, and the unfolding undid
    # none of the body's folds; now it undoes about a third (163 -> 112), and the
    # body flips about as much as without the eye (a few triangles either way, as
    # the fitting's rounding goes: 24-35 against 26-35)
    import seqmorph.correspondence.xparam as xparam
    from conftest import icosphere
    from seqmorph.geometry.kernels import TriangleTree
    from seqmorph.geometry.pseudo_normals import FeatureNormals
    from seqmorph.correspondence.unfolding import flipped_against
    hound, plain = pair["hound"]
    target = pair["elephant"][1]
    head = hound.vertices[hound.rig.markers[list(hound.rig.names).index("head")]]
    ball_v, ball_f = icosphere(1)
    size = 0.01 * np.linalg.norm(np.ptp(hound.vertices, axis=0))
    with_eye = seqmorph.bind(np.vstack([hound.vertices, head + size * ball_v]),
                             np.vstack([hound.faces, ball_f + len(hound.vertices)]), hound.rig)
    tree = TriangleTree(target.vertices, target.faces)
    normals = FeatureNormals(target.vertices, target.faces)
    body = hound.faces
    seen = {}
    unfold = xparam.unfold

    def watched(landed, *rest):
        seen["landed"], seen["unfolded"] = landed, unfold(landed, *rest)
        return seen["unfolded"]
    monkeypatch.setattr(xparam, "unfold", watched)
    flipped = [flipped_against(m.vertices, body, tree, normals).sum()
               for m in (cross_parameterize(with_eye, target), cross_parameterize(plain, target))]
    xparam.cross_parameterize(with_eye, target)
    before, after = (flipped_against(seen[k].points[:len(hound.vertices)], body, tree,
                                     normals).sum() for k in ("landed", "unfolded"))
    assert after <= 0.8 * before
    assert flipped[0] <= 1.3 * flipped[1] + 3


def test_a_rim_that_zigzags_across_the_cross_section_is_laid_on_it_in_order(pair):
    # The hound's head cap as its own compatible mesh, the landing places of some
    # rim vertices swapped with their neighbours' so the rim runs back and forth.
    from seqmorph.correspondence.parameterization import boundary_loops
    from seqmorph.correspondence.unfolding import _lay_in_disk, _ordered_rims
    hound = pair["hound"][1]
    v, f = hound.vertices, hound.faces
    inside = np.zeros(len(v), dtype=bool)
    inside[hound.skeleton.regions[list(hound.rig.names).index("head_end")]] = True
    in_cap = inside[f].all(axis=1)
    cap = f[in_cap]
    disk = _lay_in_disk(v, f, in_cap)
    rim = boundary_loops(cap)[0]
    landed = v.copy()
    for i in range(0, len(rim) - 1, 5):
        landed[[rim[i], rim[i + 1]]] = landed[[rim[i + 1], rim[i]]]
    ids, uv = _ordered_rims(landed, cap, v, disk, v, np.zeros(len(v), dtype=bool))
    assert len(ids) == len(rim) and set(ids) == set(rim)
    np.testing.assert_allclose(np.linalg.norm(uv, axis=1), 1.0, atol=1e-12)
    angle = np.unwrap(np.arctan2(uv[:, 1], uv[:, 0]))
    assert (np.diff(angle) > 0).all() and angle[-1] - angle[0] < 2 * np.pi
    # the source is the target here: each lands back at its own place in the disk
    np.testing.assert_allclose(uv, disk.uv[np.searchsorted(disk.corners, ids)], atol=0.02)


def test_seam_bands_hold_every_triangle_that_crosses_a_seam(pair):
    from seqmorph.cage.segmentation import segment
    from seqmorph.correspondence.unfolding import SEAM_BANDS, _pieces
    hound = pair["hound"][1]
    labels = segment(hound.skeleton, hound.vertices, hound.faces).labels
    pieces = _pieces(labels, hound.faces)
    corner = labels[hound.faces]
    crossing = (corner != corner[:, :1]).any(axis=1)
    regions = len(np.unique(labels))
    bands = pieces[regions:]
    assert len(bands) % len(SEAM_BANDS) == 0
    assert np.logical_or.reduce(bands)[crossing].all()
    for band in bands:
        assert len(np.unique(corner[band])) == 2      # two regions meet in it
        assert crossing[band].any() and not band.all()
    narrow, wide = bands[0], bands[len(bands) // len(SEAM_BANDS)]
    assert (narrow <= wide).all() and wide.sum() > narrow.sum()


def test_a_fold_across_a_seam_is_undone(pair):
    from seqmorph.geometry.kernels import TriangleTree
    from seqmorph.cage.segmentation import segment
    from seqmorph.geometry.pseudo_normals import FeatureNormals
    from seqmorph.geometry.triangles import edges
    from seqmorph.correspondence.unfolding import flipped_against, unfold
    hound = pair["hound"][1]
    v, f = hound.vertices, hound.faces
    labels = segment(hound.skeleton, v, f).labels
    corner = labels[f]
    # vertices on the seams: every one of them has triangles in two regions
    on_seam = np.unique(f[(corner != corner[:, :1]).any(axis=1)])
    mesh_edges = edges(f, len(v))
    folded = v.copy()
    for vertex in on_seam[::max(1, len(on_seam) // 6)][:6]:
        edge = mesh_edges[(mesh_edges == vertex).any(axis=1)][0]
        folded[vertex] = v[vertex] + 1.8 * (v[edge[edge != vertex][0]] - v[vertex])
    tree = TriangleTree(v, f)
    landed = tree.closest_points(folded)
    normals = FeatureNormals(v, f)
    before = flipped_against(landed.points, f, tree, normals)
    assert (before & (corner != corner[:, :1]).any(axis=1)).sum() >= 6
    held = np.zeros(len(v), dtype=bool)
    held[hound.rig.markers] = True
    diagonal = np.linalg.norm(np.ptp(v, axis=0))
    unfolded = unfold(landed, f, mesh_edges, held, v, hound, tree, normals, 0.01 * diagonal)
    assert flipped_against(unfolded.points, f, tree, normals).sum() == 0
    assert not (unfolded.points[held] != landed.points[held]).any()


def test_an_inside_out_source_or_target_fits_as_well_and_keeps_its_own_winding(pair):
    # elephant -> hound with the faces of either wound inward (a mirrored object, a
    # flipped export), or a third of the elephant's: normals are compared across the
    # two meshes, and an inside-out horse put 13 % of its triangles against the
    # lion's (here 24 % against 0.006 %)
    elephant, elephant_binding = pair["elephant"]
    hound, hound_binding = pair["hound"]
    inverted = {name: seqmorph.bind(c.vertices, c.faces[:, ::-1], c.rig)
                for name, c in (("elephant", elephant), ("hound", hound))}
    mixed = elephant.faces.copy()
    some = np.random.default_rng(3).choice(len(mixed), len(mixed) // 3, replace=False)
    mixed[some] = mixed[some, ::-1]  # a third of the faces reversed (a careless export)
    inverted["mixed"] = seqmorph.bind(elephant.vertices, mixed, elephant.rig)
    base = surface_quality(cross_parameterize(elephant_binding, hound_binding),
                           elephant_binding, hound_binding)["flipped triangles"]
    for source, target in ((inverted["elephant"], hound_binding),
                           (elephant_binding, inverted["hound"]),
                           (inverted["mixed"], hound_binding)):
        compatible = cross_parameterize(source, target)
        np.testing.assert_array_equal(compatible.faces, source.faces)
        flipped = surface_quality(compatible, source, target)["flipped triangles"]
        assert flipped <= base + 0.002


def test_a_shell_floating_apart_from_the_target_pulls_nothing_onto_it(pair):
    # a halo above the hound's head (a prop, an accessory): no marker on it, and
    # farther from the marked body than ATTACHED; the horse's head was dragged up
    # onto such a ball above the lion's (183 vertices)
    from conftest import icosphere
    tabby, tabby_binding = pair["tabby"]
    hound, plain = pair["hound"]
    span = np.linalg.norm(np.ptp(hound.vertices, axis=0))
    head = hound.vertices[hound.rig.markers[list(hound.rig.names).index("head")]]
    ball_v, ball_f = icosphere(2)
    centre, radius = head + 0.1 * span * np.asarray(hound.rig.up), 0.03 * span
    with_halo = seqmorph.bind(np.vstack([hound.vertices, centre + radius * ball_v]),
                              np.vstack([hound.faces, ball_f + len(hound.vertices)]), hound.rig)
    compatible = cross_parameterize(tabby_binding, with_halo)
    on_halo = np.abs(np.linalg.norm(compatible.vertices - centre, axis=1) - radius) < 1e-3 * span
    assert on_halo.sum() == 0
    flipped = [surface_quality(cross_parameterize(tabby_binding, target), tabby_binding,
                               target)["flipped triangles"] for target in (with_halo, plain)]
    assert flipped[0] <= flipped[1] + 0.002
    # the source with a halo of its own, which nothing now pulls: it stays where it
    # was aligned (the fitting's system was singular there)
    tabby_head = tabby.vertices[tabby.rig.markers[list(tabby.rig.names).index("head")]]
    tabby_span = np.linalg.norm(np.ptp(tabby.vertices, axis=0))
    both = seqmorph.bind(np.vstack([tabby.vertices, tabby_head + 0.1 * tabby_span *
                                    np.asarray(tabby.rig.up) + 0.03 * tabby_span * ball_v]),
                         np.vstack([tabby.faces, ball_f + len(tabby.vertices)]), tabby.rig)
    compatible = cross_parameterize(both, with_halo)
    assert np.isfinite(compatible.vertices).all()
    assert surface_quality(compatible, both, with_halo)["flipped triangles"] < 0.05


def test_the_fitting_turns_with_the_source(pair, monkeypatch):
    # A character turned about its up axis is the same character: the fitted
    # mesh must turn with it. The pairs' normals were compared on whichever
    # target triangle a closest point on an edge or a corner named, a tie
    # that rounding breaks: horse -> lion's fit moved 2-4 % of the diagonal
    # turned; compared at the feature's pseudo-normal it moves by rounding
    # only.
    import seqmorph.correspondence.xparam as xparam
    fitted = []
    original = xparam.unfold

    def keep_the_fit(projected, *args, **kwargs):
        fitted.append(projected.points.copy())
        return original(projected, *args, **kwargs)

    monkeypatch.setattr(xparam, "unfold", keep_the_fit)
    (hound, plain_source), (elephant, target) = pair["hound"], pair["elephant"]
    up = np.asarray(hound.rig.up, float) / np.linalg.norm(hound.rig.up)
    assert np.allclose(up, np.asarray(elephant.rig.up) / np.linalg.norm(elephant.rig.up))
    turn = np.outer(up, up) + np.cross(up, np.eye(3))  # a quarter turn about up (Rodrigues)
    assert np.allclose(turn @ turn.T, np.eye(3))
    cross_parameterize(plain_source, target)
    cross_parameterize(seqmorph.bind(hound.vertices @ turn.T, hound.faces, hound.rig),
                       seqmorph.bind(elephant.vertices @ turn.T, elephant.faces, elephant.rig))
    diagonal = np.linalg.norm(np.ptp(target.vertices, axis=0))
    gap = np.linalg.norm(fitted[1] - fitted[0] @ turn.T, axis=1).max() / diagonal
    assert gap < 1e-6


def test_snapping_leaves_no_target_vertex_uncovered_that_the_unfolding_covered(pair):
    # Hound -> elephant: snapping moved 63 corners more than 1 % of the
    # diagonal onto target vertices a few target edges away, and the target
    # vertices farther than 1 % from the compatible surface went 14 -> 199
    # (1.2 %); snaps that uncover one are not taken now.
    source, target = pair["hound"][1], pair["elephant"][1]
    quality = surface_quality(cross_parameterize(source, target), source, target)
    assert quality["target vertices beyond 1 %"] < 0.002
    assert quality["flipped triangles"] < 0.005


def test_the_alignment_made_a_block_of_rows_at_a_time_is_that_of_the_whole_cage_at_once(
        pair, monkeypatch):
    # The whole cage's weights are made a block of rows at a time (all at
    # once were a 285 MB array at 135k vertices): blocks that cut the mesh
    # anywhere, the last one short, give the positions of all at once.
    import seqmorph.correspondence.xparam as xparam
    from seqmorph.geometry.kernels import mvc_weights
    source, target = pair["sphinx"][1], pair["elephant"][1]
    whole = mvc_weights(source.cage.vertices, source.cage.faces, source.vertices)
    mix = np.clip((np.abs(whole).sum(axis=1) - xparam.WHOLE_CAGE_SUM) /
                  xparam.WHOLE_CAGE_SUM_BAND, 0.0, 1.0)[:, None]
    assert 0 < (mix > 0).sum() < len(mix)  # both ways of aligning are in use
    at_once = ((1 - mix) * (whole @ target.cage.vertices) +
               mix * (source.weights @ target.cage.vertices))
    for block in (97, len(source.vertices) - 1, len(source.vertices) + 5):
        monkeypatch.setattr(xparam, "ALIGN_BLOCK", block)
        assert np.allclose(xparam._aligned(source, target.cage.vertices), at_once,
                           rtol=0, atol=1e-12)


def test_target_pieces_laid_ahead_are_those_laid_on_demand_and_fail_where_asked(pair,
                                                                                monkeypatch):
    # The unfolding's disks are laid on a thread while the fitting runs, all of them: each
    # the disk the unfolding laid itself, and a piece that cannot be laid fails only the
    # unfolding that asks for it, as it did when laid on demand.
    import seqmorph.correspondence.unfolding as unfolding
    target = pair["hound"][1]
    real = unfolding._lay_in_disk
    calls = []

    def lay(vertices, faces, in_piece):
        calls.append(in_piece)
        if len(calls) == 2:
            raise seqmorph.SolverError("this piece cannot be laid")
        return real(vertices, faces, in_piece)

    monkeypatch.setattr(unfolding, "_lay_in_disk", lay)
    laid = unfolding.TargetPieces(target)
    pieces = laid.pieces()
    assert len(calls) == len(pieces) > 2
    for index in (0, 2):
        disk, alone = laid.disk(index), real(target.vertices, target.faces, pieces[index])
        assert np.array_equal(disk.uv, alone.uv) and np.array_equal(disk.face_ids, alone.face_ids)
    with pytest.raises(seqmorph.SolverError, match="cannot be laid"):
        laid.disk(1)
    # a failure before any piece (the segmentation's) is raised where the pieces are asked for
    monkeypatch.setattr(unfolding, "segment", lambda *args: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        unfolding.TargetPieces(target).pieces()


def test_the_ordered_rim_is_tried_in_the_first_pass_only_and_a_later_pass_flips_no_more(
        pair, monkeypatch):
    # hound -> elephant has folds left after the first pass: the later passes try the
    # held placings only (unfolding.RIM_PASSES), and flip no more triangles than
    # trying the ordered rim in every pass does
    import seqmorph.correspondence.unfolding as unfolding
    source, target = pair["hound"][1], pair["elephant"][1]
    seen, laid = [], []
    best_placing, ordered_rims = unfolding._best_placing, unfolding._ordered_rims

    def watched_placing(*arguments):
        seen.append(arguments[-1])
        return best_placing(*arguments)

    def watched_rims(*arguments):
        laid.append(seen[-1])
        return ordered_rims(*arguments)
    monkeypatch.setattr(unfolding, "_best_placing", watched_placing)
    monkeypatch.setattr(unfolding, "_ordered_rims", watched_rims)
    first_only = surface_quality(cross_parameterize(source, target), source, target)
    assert unfolding.RIM_PASSES < unfolding.PASSES
    assert True in seen and False in seen and seen.index(False) > seen.index(True)
    assert laid and all(laid)  # a rim laid only while the ordered rim may be tried
    monkeypatch.setattr(unfolding, "RIM_PASSES", unfolding.PASSES)
    every_pass = surface_quality(cross_parameterize(source, target), source, target)
    assert first_only["flipped triangles"] <= every_pass["flipped triangles"]
    assert first_only["target vertices beyond 1 %"] <= every_pass["target vertices beyond 1 %"]
