/* Random calls of every kernel with hostile input (a fixed seed, a few
 * seconds): meshes of 0-24 vertices with indices past either end, repeated
 * corners, NaN, infinities, huge and tiny coordinates, random hints and
 * triplets. Run under AddressSanitizer and UndefinedBehaviorSanitizer by
 * `make test-sanitize`, where any memory error or undefined behaviour
 * aborts. Besides that, every call must return a known status, and where
 * it succeeds on finite input its outputs must be finite: a closest point
 * or a winding number that is NaN fails here. */
#include <string.h>
#include <time.h>

#include "check.h"

#define MAX_VERTICES 24
#define MAX_FACES 40
#define MAX_POINTS 16
#define SECONDS 3.0

static unsigned state = 20261214u;

static unsigned next(unsigned bound)
{
    state = state * 1103515245u + 12345u;
    return bound ? (state >> 8) % bound : 0;
}

/* A coordinate: mostly ordinary, sometimes hostile. */
static double coordinate(int hostile)
{
    if (hostile) {
        switch (next(8)) {
        case 0: return NAN;
        case 1: return INFINITY;
        case 2: return -1e300;
        case 3: return 1e-300;
        default: break;
        }
    }
    switch (next(6)) {
    case 0: return 0.0; /* coincident corners and flat triangles */
    case 1: return (double)next(3);
    default: return uniform(&state, -2.0, 2.0);
    }
}

static int known(sm_status status)
{
    return status >= SM_OK && status < SM_STATUS_COUNT;
}

static int all_finite(const double *x, size_t count)
{
    for (size_t k = 0; k < count; k++)
        if (!isfinite(x[k]))
            return 0;
    return 1;
}

/* Finite and small enough that squared distances do not overflow. */
static int all_ordinary(const double *x, size_t count)
{
    for (size_t k = 0; k < count; k++)
        if (!(fabs(x[k]) < 1e100))
            return 0;
    return 1;
}

int main(void)
{
    double vertices[3 * MAX_VERTICES], points[3 * MAX_POINTS], directions[3 * MAX_POINTS];
    int32_t faces[3 * MAX_FACES], hints[MAX_POINTS], labels[MAX_VERTICES];
    double weights[MAX_POINTS * MAX_VERTICES], out[3 * MAX_POINTS * MAX_VERTICES];
    double t_first[MAX_POINTS], t_last[MAX_POINTS], distance[MAX_POINTS];
    int32_t face_first[MAX_POINTS], face_last[MAX_POINTS], face_of[MAX_POINTS];
    long calls = 0;
    clock_t start = clock();
    while ((double)(clock() - start) / CLOCKS_PER_SEC < SECONDS) {
        int hostile = next(4) == 0;
        size_t nv = next(MAX_VERTICES + 1), nf = next(MAX_FACES + 1), np = 1 + next(MAX_POINTS);
        for (size_t k = 0; k < 3 * nv; k++)
            vertices[k] = coordinate(hostile);
        for (size_t k = 0; k < 3 * nf; k++) /* mostly in range, sometimes one past either end */
            faces[k] = next(10) ? (int32_t)next((unsigned)nv + 1) - (nv == 0)
                                : (int32_t)next(7) - 3 + (next(2) ? (int32_t)nv : 0);
        for (size_t k = 0; k < 3 * np; k++) {
            points[k] = coordinate(hostile && next(2));
            directions[k] = coordinate(0);
        }
        for (size_t k = 0; k < np; k++)
            hints[k] = (int32_t)next((unsigned)nf + 4) - 2;
        int finite = all_ordinary(vertices, 3 * nv) && all_ordinary(points, 3 * np);
        memset(weights, 0, sizeof weights);

        size_t bad = 0;
        sm_status s = sm_mvc_weights(weights, vertices, nv, faces, nf, points, np, &bad);
        CHECK(known(s));
        if (s == SM_OK)
            CHECK(all_finite(weights, np * nv));

        s = sm_winding_numbers(distance, vertices, nv, faces, nf, points, np);
        CHECK(known(s));
        if (s == SM_OK && finite)
            CHECK(all_finite(distance, np));

        s = sm_ray_hits(face_first, t_first, face_last, t_last, vertices, nv, faces, nf,
                        points, directions, np, next(2) ? INFINITY : 3.0);
        CHECK(known(s));

        sm_triangle_tree *tree = NULL;
        s = sm_triangle_tree_build(&tree, vertices, nv, faces, nf);
        CHECK(known(s));
        if (s == SM_OK) {
            for (int round = 0; round < 2; round++) {
                s = sm_triangle_tree_closest(tree, out, face_of, distance, points, np,
                                             next(2) ? hints : NULL);
                CHECK(known(s));
                if (s == SM_OK && finite && nf > 0) {
                    CHECK(all_finite(distance, np) && all_finite(out, 3 * np));
                    for (size_t k = 0; k < np; k++)
                        CHECK(face_of[k] >= 0 && (size_t)face_of[k] < nf);
                }
                for (size_t k = 0; k < 3 * nv; k++)
                    vertices[k] += uniform(&state, -0.5, 0.5);
                CHECK(known(sm_triangle_tree_move(tree, vertices)));
                int32_t some[3];
                for (int k = 0; k < 3; k++)
                    some[k] = (int32_t)next(nv + 4) - 2; /* past either end at times */
                CHECK(known(sm_triangle_tree_move_some(tree, some, points,
                                                       next(np < 3 ? np + 1 : 4))));
            }
            sm_triangle_tree_free(tree);
        }

        size_t components = 0;
        s = sm_connected_components(labels, &components, nv, faces, (3 * nf) / 2);
        CHECK(known(s));
        if (s == SM_OK)
            CHECK(components <= nv);

        {   /* the faces' corners as edges; every enclosed vertex outside */
            sm_vertex_graph *graph = NULL;
            s = sm_vertex_graph_build(&graph, nv, faces, (3 * nf) / 2);
            CHECK(known(s));
            CHECK((s == SM_OK) == (graph != NULL));
            if (s == SM_OK) {
                unsigned char inside[MAX_VERTICES], held[MAX_VERTICES], enclosed[MAX_VERTICES];
                for (size_t k = 0; k < nv; k++) {
                    inside[k] = next(2);
                    held[k] = next(8) == 0;
                }
                CHECK(sm_enclosed_parts(graph, inside, held, next(2) ? NAN : next(12),
                                        enclosed) == SM_OK);
                for (size_t k = 0; k < nv; k++)
                    CHECK(!(enclosed[k] && (inside[k] || held[k])));
                /* rings grown in a part (the inside; a place out of range at times):
                 * what was reached stays reached */
                int32_t ids[MAX_VERTICES], local_of[MAX_VERTICES];
                unsigned char reached[MAX_VERTICES], before[MAX_VERTICES];
                size_t part = 0;
                for (size_t k = 0; k < nv; k++)
                    local_of[k] = inside[k] ? (ids[part] = (int32_t)k, (int32_t)part++) : -1;
                if (nv && next(4) == 0)
                    local_of[next((unsigned)nv)] = (int32_t)nv;
                for (size_t k = 0; k < part; k++)
                    before[k] = reached[k] = next(3) == 0;
                CHECK(known(sm_vertex_graph_grow(graph, local_of, ids, part, next(4), reached)));
                for (size_t k = 0; k < part; k++)
                    CHECK(reached[k] >= before[k]);
                sm_vertex_graph_free(graph);
            }
        }

        {   /* the faces' corners as entries, about half the vertices placed */
            unsigned char placed[MAX_VERTICES];
            double uv[2 * MAX_VERTICES], entry_weights[3 * MAX_FACES];
            size_t entries = (3 * nf) / 2;
            for (size_t k = 0; k < nv; k++) {
                placed[k] = next(2);
                uv[2 * k] = coordinate(hostile);
                uv[2 * k + 1] = coordinate(0);
            }
            for (size_t k = 0; k < entries; k++)
                entry_weights[k] = hostile && next(6) == 0 ? NAN : uniform(&state, 0.0, 2.0);
            s = sm_place_by_weights(uv, nv, placed, faces, faces + entries, entry_weights,
                                    entries, next(2));
            CHECK(known(s));
            int32_t w_rows[6 * MAX_FACES], w_cols[6 * MAX_FACES];
            double w[6 * MAX_FACES];
            s = sm_mean_value_weights(w_rows, w_cols, w, vertices, nv, faces, nf);
            CHECK(known(s));
            if (s == SM_OK)
                for (size_t k = 0; k < 6 * nf; k++)
                    CHECK(!(w[k] < 0.0) && (size_t)w_rows[k] < nv && (size_t)w_cols[k] < nv);
        }

        {   /* the vertices as one or two loops, the points against them */
            int32_t which[MAX_POINTS], ends[2] = {(int32_t)(nv / 2), (int32_t)nv};
            double fraction[MAX_POINTS];
            size_t loop_count = 1 + next(2);
            if (loop_count == 1)
                ends[0] = (int32_t)nv;
            s = sm_nearest_on_loops(which, fraction, points, np, vertices, ends, loop_count);
            CHECK(known(s));
            for (size_t k = 0; s == SM_OK && k < np; k++)
                CHECK(which[k] >= 0 && (size_t)which[k] < loop_count &&
                      !(fraction[k] < 0.0) && !(fraction[k] > 1.0 + 1e-12));
        }

        {   /* the vertices' first two coordinates as a plane mesh */
            double plane[2 * MAX_VERTICES], doubled[MAX_FACES];
            for (size_t k = 0; k < nv; k++) {
                plane[2 * k] = vertices[3 * k];
                plane[2 * k + 1] = vertices[3 * k + 1];
            }
            CHECK(known(sm_plane_doubled_areas(doubled, plane, nv, faces, nf)));
            /* each face's centre in it, in the plane and in 3-D: finite where
             * the corners are ordinary */
            double centres[3 * MAX_FACES], weights[3 * MAX_FACES];
            for (int dimension = 2; dimension <= 3; dimension++) {
                const double *mesh = dimension == 2 ? plane : vertices;
                for (size_t k = 0; k < nf; k++)
                    for (int d = 0; d < dimension; d++) {
                        centres[dimension * k + d] = 0.0;
                        for (int c = 0; c < 3 && faces[3 * k + c] >= 0 &&
                                        (size_t)faces[3 * k + c] < nv; c++)
                            centres[dimension * k + d] +=
                                mesh[dimension * (size_t)faces[3 * k + c] + d] / 3.0;
                    }
                s = sm_barycentric_coordinates(weights, centres, mesh, nv, faces, nf, dimension);
                CHECK(known(s));
                if (s == SM_OK && all_ordinary(vertices, 3 * nv))
                    CHECK(all_finite(weights, 3 * nf));
            }
        }

        {   /* normals: none longer than a unit (shorter where the triangles are tiny) */
            double face_normals[3 * MAX_FACES], vertex_normals[3 * MAX_VERTICES];
            s = sm_surface_normals(face_normals, vertex_normals, vertices, nv, faces, nf);
            CHECK(known(s));
            for (size_t k = 0; s == SM_OK && k < nf + nv; k++) {
                const double *n = k < nf ? face_normals + 3 * k : vertex_normals + 3 * (k - nf);
                double length = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                CHECK(!isfinite(length) || length <= 1.0 + 1e-12);
            }
            CHECK(known(sm_surface_normals(NULL, vertex_normals, vertices, nv, faces, nf)));
            CHECK(known(sm_surface_normals(face_normals, NULL, vertices, nv, faces, nf)));
        }

        {   /* edges: strictly ascending, each side on its own */
            int32_t pairs[2 * 3 * MAX_FACES], sides[3 * MAX_FACES];
            size_t pair_count = 0;
            s = sm_face_edges(pairs, &pair_count, sides, faces, nf, nv);
            CHECK(known(s) && pair_count <= 3 * nf);
            for (size_t k = 0; s == SM_OK && k < pair_count; k++)
                CHECK(pairs[2 * k] <= pairs[2 * k + 1] &&
                      (k == 0 || pairs[2 * k - 2] < pairs[2 * k] ||
                       (pairs[2 * k - 2] == pairs[2 * k] && pairs[2 * k - 1] < pairs[2 * k + 1])));
            for (size_t e = 0; s == SM_OK && e < 3 * nf; e++) {
                int32_t a = faces[e], b = faces[e - e % 3 + (e % 3 + 1) % 3];
                const int32_t *p = pairs + 2 * sides[e];
                CHECK(sides[e] >= 0 && (size_t)sides[e] < pair_count &&
                      p[0] == (a < b ? a : b) && p[1] == (a < b ? b : a));
            }
        }

        {   /* each vertex's faces: every face once at each corner, ascending */
            int32_t start[MAX_VERTICES + 1], around[3 * MAX_FACES];
            s = sm_faces_around(start, around, faces, nf, 3, nv);
            CHECK(known(s));
            for (size_t v = 0; s == SM_OK && v < nv; v++)
                for (int32_t e = start[v]; e < start[v + 1]; e++) {
                    const int32_t *f = faces + 3 * around[e];
                    CHECK(around[e] >= 0 && (size_t)around[e] < nf &&
                          (f[0] == (int32_t)v || f[1] == (int32_t)v || f[2] == (int32_t)v));
                    CHECK(e == start[v] || around[e - 1] <= around[e]);
                }
            CHECK(s != SM_OK || (size_t)start[nv] == 3 * nf);
            /* the faces around some vertices: each once, ascending, each holding one */
            int32_t some[MAX_POINTS], near[MAX_FACES];
            size_t some_count = next(MAX_POINTS), near_count = 0;
            for (size_t k = 0; k < some_count; k++)
                some[k] = (int32_t)next((unsigned)nv + 2) - 1;
            sm_status near_status = s == SM_OK ? sm_faces_of(near, &near_count, start, around,
                                                             3 * nf, nv, nf, some, some_count)
                                               : SM_ERR_BAD_COUNT; /* nothing to ask */
            CHECK(known(near_status) && near_count <= nf);
            for (size_t k = 0; near_status == SM_OK && k < near_count; k++) {
                CHECK(k == 0 || near[k - 1] < near[k]);
                int holds = 0;
                for (size_t j = 0; j < some_count; j++)
                    for (int c = 0; c < 3; c++)
                        holds |= faces[3 * near[k] + c] == some[j];
                CHECK(holds);
            }
            size_t holding = 0; /* and none left out */
            for (size_t k = 0; near_status == SM_OK && k < nf; k++) {
                int holds = 0;
                for (size_t j = 0; j < some_count; j++)
                    for (int c = 0; c < 3; c++)
                        holds |= faces[3 * k + c] == some[j];
                holding += holds;
            }
            CHECK(near_status != SM_OK || holding == near_count);
        }

        {   /* every boundary edge is a side of a face */
            int32_t boundary[2 * 3 * MAX_FACES];
            size_t boundary_count = 0;
            s = sm_boundary_edges(boundary, &boundary_count, faces, nf, nv);
            CHECK(known(s));
            CHECK(s == SM_OK || boundary_count == 0);
            CHECK(boundary_count <= 3 * nf);
            for (size_t k = 0; s == SM_OK && k < boundary_count; k++)
                CHECK(boundary[2 * k] != boundary[2 * k + 1] &&
                      (size_t)boundary[2 * k] < nv && (size_t)boundary[2 * k + 1] < nv);
            /* walked into loops: every vertex in one, the loops ending in order */
            int32_t loop_vertices[3 * MAX_FACES], loop_ends[3 * MAX_FACES];
            size_t loops = 0;
            int fault = 0;
            s = sm_boundary_loops(loop_vertices, loop_ends, &loops, &fault, boundary,
                                  boundary_count, nv);
            CHECK(s == SM_OK || boundary_count == 0);
            CHECK(fault >= 0 && fault <= 2 && (fault == 0 || loops == 0));
            for (size_t k = 0; k < loops; k++)
                CHECK(loop_ends[k] > (k ? loop_ends[k - 1] : 0) &&
                      (size_t)loop_ends[k] <= boundary_count);
            CHECK(fault || boundary_count == 0 || (size_t)loop_ends[loops - 1] == boundary_count);
        }

        {   /* shortest edge paths: the faces' corners as edges, the hints as seeds */
            double path[MAX_VERTICES], path_start[MAX_POINTS];
            double limit = next(4) ? uniform(&state, 0.0, 4.0) : next(2) ? INFINITY : NAN;
            for (size_t k = 0; k < np; k++)
                path_start[k] = coordinate(hostile);
            s = sm_edge_path_distances(path, vertices, nv, faces, (3 * nf) / 2, hints, path_start,
                                       np, limit);
            CHECK(known(s));
            for (size_t k = 0; s == SM_OK && k < nv; k++)
                CHECK(path[k] == INFINITY || path[k] < limit);
        }

        {   /* fold depths: the hints as queries, the faces' corners as the pool */
            double depth[MAX_POINTS], along[MAX_VERTICES];
            for (size_t k = 0; k < nv; k++)
                along[k] = coordinate(hostile);
            s = sm_fold_depths(depth, vertices, nv, along, hints, np, faces, nf,
                               next(4) ? uniform(&state, 0.0, 2.0) : coordinate(1));
            CHECK(known(s));
            for (size_t k = 0; s == SM_OK && k < np; k++)
                CHECK(depth[k] >= 0.0);
        }

        {   /* the faces' first corners as edges; vertices as nv / 2 vertices x 2 frames */
            double rest[MAX_FACES], low[2] = {0.25, 0.5}, high[2] = {4.0, 2.0};
            int32_t beyond_edges[4], beyond_frames[4];
            size_t found = 0, edge_count = (2 * nf) / 3;
            for (size_t k = 0; k < edge_count; k++)
                rest[k] = hostile && next(4) == 0 ? NAN : uniform(&state, 0.0, 2.0);
            s = sm_edges_beyond(vertices, nv / 2, 2, faces, edge_count, rest, low, high,
                                next(5), beyond_edges, beyond_frames, &found);
            CHECK(known(s));
            if (s == SM_OK)
                CHECK(found <= 2 * edge_count);
            double totals[2];
            s = sm_edge_length_totals(vertices, nv / 2, 2, faces, edge_count, totals);
            CHECK(known(s));
            if (s == SM_OK && finite)
                CHECK(all_finite(totals, 2));
            double lengths[2 * MAX_FACES];
            s = sm_edge_lengths(vertices, nv / 2, 2, faces, edge_count, lengths);
            CHECK(known(s));
            if (s == SM_OK && finite)
                CHECK(all_finite(lengths, 2 * edge_count));
        }

        {
            int32_t point_edges[4 * MAX_FACES], chain_ends[MAX_FACES], chain_closed[MAX_FACES];
            double point_t[2 * MAX_FACES];
            size_t cut_points = 0, chains = 0;
            s = sm_plane_sections(point_edges, point_t, chain_ends, chain_closed, &cut_points,
                                  &chains, vertices, nv, faces, nf);
            CHECK(known(s));
            if (s == SM_OK) {
                CHECK(cut_points <= 2 * nf && chains <= nf);
                for (size_t k = 0; k < cut_points; k++)
                    CHECK(point_edges[2 * k] < point_edges[2 * k + 1] &&
                          (size_t)point_edges[2 * k + 1] < nv && point_t[k] >= 0.0 &&
                          point_t[k] <= 1.0);
                for (size_t k = 0; k < chains; k++)
                    CHECK(chain_ends[k] > (k ? chain_ends[k - 1] : 0) &&
                          (size_t)chain_ends[k] <= cut_points);
            }
        }

        if (nv) {
            double uv[2 * MAX_VERTICES];
            int32_t movable[MAX_VERTICES];
            size_t folded = 0;
            for (size_t k = 0; k < nv; k++) {
                uv[2 * k] = vertices[3 * k];
                uv[2 * k + 1] = vertices[3 * k + 1];
                movable[k] = (int32_t)next(2);
            }
            s = sm_untangle_plane(uv, nv, faces, nf, movable, next(2) ? 1e-3 : -1.0,
                                  next(4) ? 1e-4 : 0.0, 1 + next(5), &folded);
            CHECK(known(s));
            if (s == SM_OK)
                CHECK(folded <= nf);
        }

        {   /* pseudo-normals over a random adjacency: counts and indices mostly in
             * range, sometimes past either end or out of order */
            int32_t sides[3 * MAX_FACES], edge_start[MAX_FACES + 2], edge_faces[MAX_FACES];
            int32_t vertex_start[MAX_VERTICES + 1], vertex_faces[MAX_FACES], on[MAX_POINTS];
            double face_normals[3 * MAX_FACES];
            size_t edges = next(MAX_FACES + 1), edge_faces_count = next(MAX_FACES + 1);
            size_t vertex_faces_count = next(MAX_FACES + 1);
            for (size_t k = 0; k < 3 * nf; k++) {
                sides[k] = (int32_t)next((unsigned)edges + 2) - 1;
                face_normals[k] = coordinate(hostile);
            }
            for (size_t k = 0; k <= edges; k++)
                edge_start[k] = (int32_t)next((unsigned)edge_faces_count + 2) - (next(8) == 0);
            for (size_t k = 0; k <= nv; k++)
                vertex_start[k] = (int32_t)next((unsigned)vertex_faces_count + 2) - (next(8) == 0);
            for (size_t k = 0; k < MAX_FACES; k++) {
                edge_faces[k] = (int32_t)next((unsigned)nf + 2) - 1;
                vertex_faces[k] = (int32_t)next((unsigned)nf + 2) - 1;
            }
            for (size_t k = 0; k < np; k++)
                on[k] = (int32_t)next((unsigned)nf + 2) - 1;
            sm_feature_mesh mesh = {vertices, nv, faces, face_normals, nf, sides, edge_start,
                                    edges, edge_faces, edge_faces_count, vertex_start,
                                    vertex_faces, vertex_faces_count};
            s = sm_feature_normals(out, &mesh, points, on, np);
            CHECK(s == SM_OK || s == SM_ERR_INDEX_OUT_OF_RANGE);
            /* and the mesh's own faces against it, through a tree of it */
            sm_triangle_tree *tree = NULL;
            if (sm_triangle_tree_build(&tree, vertices, nv, faces, nf) == SM_OK) {
                /* the faces under each triangle's corners: any, in range or
                 * not, often one face for all three (the search skipped) */
                int32_t against[MAX_FACES], face_hints[3 * MAX_FACES];
                for (size_t k = 0; k < 3 * nf; k++)
                    face_hints[k] = k % 3 && next(2) ? face_hints[k - 1]
                                                     : (int32_t)next((unsigned)nf + 4) - 2;
                s = sm_faces_against(against, tree, &mesh, vertices, nv, faces, nf,
                                     next(2) ? face_hints : NULL);
                CHECK(known(s));
                if (s == SM_OK)
                    for (size_t k = 0; k < nf; k++)
                        CHECK(against[k] == 0 || against[k] == 1);
                sm_triangle_tree_free(tree);
            }
        }

        {   /* the coordinates as 3 x 3 matrices */
            size_t count = (3 * nv) / 9;
            double u[9 * (3 * MAX_VERTICES / 9)], sv[3 * (3 * MAX_VERTICES / 9)];
            double vt[9 * (3 * MAX_VERTICES / 9)];
            s = sm_svd3(u, sv, vt, vertices, count);
            CHECK(known(s));
            if (s == SM_OK && finite) {
                CHECK(all_finite(u, 9 * count) && all_finite(sv, 3 * count) &&
                      all_finite(vt, 9 * count));
                for (size_t k = 0; k < count; k++)
                    CHECK(sv[3 * k] >= sv[3 * k + 1] && sv[3 * k + 1] >= sv[3 * k + 2] &&
                          sv[3 * k + 2] >= 0.0);
            }
        }

        size_t frames_a = next(6), frames_b = next(6), joints = 1 + next(3), pair_count = 0;
        int32_t pairs[2 * 12];
        s = sm_timewarp(pairs, &pair_count, vertices, frames_a, points, frames_b,
                        joints * 3 * frames_a <= 3 * nv && joints * 3 * frames_b <= 3 * np
                            ? joints : 0,
                        next(4), next(3) ? 0.0 : uniform(&state, 0.0, 1.0));
        CHECK(known(s));
        if (s == SM_OK)
            CHECK(pair_count >= 1 && pair_count <= frames_a + frames_b - 1);

        if (nv) {
            size_t cage = nv < 8 ? nv : 8, frames = 1 + next(2);
            s = sm_cage_deform(out, weights, np, cage, vertices, frames * cage <= nv ? frames : 1);
            CHECK(known(s));
        }

        /* Sparse: random triplets over a small square matrix. */
        size_t n = 1 + next(5), entries = next(12);
        int32_t rows[12], cols[12];
        double values[12], rhs[5], x[5];
        for (size_t k = 0; k < entries; k++) {
            rows[k] = (int32_t)next((unsigned)n + 2) - 1;
            cols[k] = (int32_t)next((unsigned)n + 2) - 1;
            values[k] = coordinate(hostile);
        }
        for (size_t k = 0; k < n; k++)
            rhs[k] = uniform(&state, -1, 1);
        sm_triplets matrix = {n, n, entries, rows, cols, values};
        CHECK(known(sm_check_triplets(&matrix, &bad)));
        sm_cholesky *cholesky = NULL;
        s = next(2) ? sm_cholesky_factor_spd(&cholesky, &matrix, 1)
                    : sm_cholesky_factor_least_squares(&cholesky, &matrix,
                                                       next(2) ? 1e-3 : -1.0);
        CHECK(known(s));
        if (s == SM_OK) {
            CHECK(known(sm_cholesky_solve(cholesky, x, rhs, 1)));
            double again[12];
            for (size_t k = 0; k < entries; k++)
                again[k] = next(4) ? values[k] : coordinate(hostile);
            CHECK(known(sm_cholesky_refactor(cholesky, again, next(4) ? entries : entries + 1)));
            CHECK(known(sm_cholesky_solve(cholesky, x, rhs, 1)));
            sm_cholesky_free(cholesky);
        }
        /* The same entries by rows (their rows' counts as starts), and
         * their Gram matrix. */
        int32_t starts[6] = {0}, gram_starts[6], gram_cols[25];
        double gram_values[25];
        for (size_t k = 0; k < entries; k++)
            starts[1 + (size_t)next((unsigned)n)]++;
        for (size_t r = 0; r < n; r++)
            starts[r + 1] += starts[r];
        sm_rows by_rows = {n, n, starts, cols, values};
        size_t gram_count = 0;
        s = sm_rows_gram_count(&by_rows, &gram_count);
        CHECK(known(s));
        if (s == SM_OK) {
            CHECK(gram_count <= n * (n + 1) / 2);
            CHECK(sm_rows_gram(&by_rows, gram_starts, gram_cols, gram_values, gram_count) ==
                  SM_OK);
        }
        sm_lu *lu = NULL;
        s = sm_lu_factor(&lu, &matrix);
        CHECK(known(s));
        if (s == SM_OK) {
            CHECK(known(sm_lu_solve(lu, x, rhs, 1)));
            sm_lu_free(lu);
        }
        calls += 18;
    }
    printf("fuzz_kernels: %ld calls\n", calls);
    return check_report("fuzz_kernels");
}
