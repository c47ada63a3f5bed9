/*
 * seqmorph: C kernels for mesh sequence morphing.
 *
 * Conventions (see DESIGN.md):
 *   - Positions are float64, row-major, 3 per vertex: array[i * 3 + k].
 *   - Faces are int32 triangles, 0-based, 3 per face.
 *   - The caller owns every buffer; each function documents the size it
 *     reads or writes. No function keeps a pointer it was given.
 *   - Every function returns sm_status (SM_OK = 0) and never prints, exits
 *     or aborts on bad input. Functions keep no global state and are safe to
 *     call from several threads at once.
 */
#ifndef SEQMORPH_H
#define SEQMORPH_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SEQMORPH_VERSION 100 /* 0.1.0 */

typedef enum sm_status {
    SM_OK = 0,
    SM_ERR_NO_MEMORY,          /* an allocation failed */
    SM_ERR_BAD_COUNT,          /* a count is zero, too small or too large */
    SM_ERR_NOT_FINITE,         /* a coordinate or value is NaN or infinite */
    SM_ERR_INDEX_OUT_OF_RANGE, /* an index is negative or >= its count */
    SM_ERR_DEGENERATE_FACE,    /* a face uses the same vertex twice */
    SM_ERR_OPEN_SURFACE,       /* an edge is not shared by exactly two faces */
    SM_ERR_INCONSISTENT_ORIENTATION, /* two faces traverse an edge the same way */
    SM_ERR_UNDEFINED_WEIGHTS,  /* coordinates of a point cannot be normalised */
    SM_ERR_NOT_POSITIVE_DEFINITE,
    SM_ERR_SINGULAR,
    SM_ERR_SOLVER,             /* the sparse solver failed for another reason */
    SM_ERR_NO_PATH,            /* no time warp satisfies the stall and window limits */
    SM_ERR_UNANCHORED,         /* a part of the vertices to place reaches no held one */
    SM_STATUS_COUNT
} sm_status;

/* A static, human-readable explanation of a status code. */
const char *sm_status_message(sm_status status);

/* ---- validation (used by every kernel; exported so callers can name the
 *      offending argument). `bad_index`, when not NULL, receives the first
 *      offending row (vertex, face or entry). ---- */

/* All `count` values finite. */
sm_status sm_check_finite(const double *values, size_t count, size_t *bad_index);

/* Every one of `count` indices in [0, limit). */
sm_status sm_check_indices(const int32_t *indices, size_t count, size_t limit,
                           size_t *bad_index);

/* Every index of `face_count` triangles in [0, vertex_count). */
sm_status sm_check_face_indices(const int32_t *faces, size_t face_count,
                                size_t vertex_count, size_t *bad_index);

/* Every index of `face_count` triangles in [0, vertex_count), no repeated
 * index within a face. */
sm_status sm_check_triangles(const int32_t *faces, size_t face_count,
                             size_t vertex_count, size_t *bad_index);

/* Triangles form a closed, consistently oriented surface: every undirected
 * edge is used by exactly two faces, once in each direction. Expects faces
 * that already pass sm_check_triangles. `bad_index` receives a face on the
 * offending edge. */
sm_status sm_check_closed_surface(const int32_t *faces, size_t face_count,
                                  size_t *bad_index);

/* ---- mean value coordinates (Ju, Schaefer, Warren 2005) ---- */

/*
 * weights: out, point_count * cage_vertex_count doubles, row i holds the
 *          coordinates of point i; every row sums to 1 and reproduces the
 *          point from the cage vertices (linear precision), inside and
 *          outside the cage, on a face, on an edge and at a vertex.
 * The cage must be a closed, consistently oriented triangle surface with at
 * least 4 vertices and 4 faces; it is validated. Runs in parallel over
 * points when built with OpenMP. `bad_index` (may be NULL) receives the
 * point whose coordinates are undefined on SM_ERR_UNDEFINED_WEIGHTS.
 */
sm_status sm_mvc_weights(double *weights,
                         const double *cage_vertices, size_t cage_vertex_count,
                         const int32_t *cage_faces, size_t cage_face_count,
                         const double *points, size_t point_count,
                         size_t *bad_index);

/* ---- cage deformation ---- */

/*
 * out: frame_count * point_count * 3 doubles, out[f] = weights @ cages[f].
 * weights: point_count * cage_vertex_count; cages: frame_count *
 * cage_vertex_count * 3. All frames are computed with one BLAS product.
 */
sm_status sm_cage_deform(double *out, const double *weights, size_t point_count,
                         size_t cage_vertex_count, const double *cages,
                         size_t frame_count);

/* ---- generalized winding numbers ---- */
/*
 * winding: out, point_count doubles: 1 inside and 0 outside a closed,
 * outward-oriented triangle surface (-1 inside an inward-oriented one);
 * fractional near holes of an open one. Runs in parallel over points.
 */
sm_status sm_winding_numbers(double *winding, const double *vertices, size_t vertex_count,
                             const int32_t *faces, size_t face_count, const double *points,
                             size_t point_count);

/* ---- ray crossings ---- */
/*
 * For each ray origins[i] + t directions[i] with 0 < t <= t_max (t_max may
 * be INFINITY), the first and the last of the `face_count` triangles it
 * crosses: first_face, last_face (ray_count int32 each, -1 when the ray
 * crosses none) and first_t, last_t (ray_count doubles, the parameters;
 * INFINITY and -INFINITY when none). Degenerate triangles are never
 * crossed; faces need valid indices only. Runs in parallel over rays.
 */
sm_status sm_ray_hits(int32_t *first_face, double *first_t, int32_t *last_face, double *last_t,
                      const double *vertices, size_t vertex_count, const int32_t *faces,
                      size_t face_count, const double *origins, const double *directions,
                      size_t ray_count, double t_max);

/* ---- closest points on a triangle mesh ---- */
/*
 * A bounding-volume hierarchy over a triangle mesh (open, non-manifold and
 * degenerate triangles are fine), built once and queried many times. It
 * keeps its own copies of the vertices and faces.
 */
typedef struct sm_triangle_tree sm_triangle_tree;

sm_status sm_triangle_tree_build(sm_triangle_tree **out, const double *vertices,
                                 size_t vertex_count, const int32_t *faces, size_t face_count);
size_t sm_triangle_tree_vertex_count(const sm_triangle_tree *tree);

/* New positions (vertex_count * 3 doubles) of the tree's vertices: boxes
 * are refitted, the hierarchy kept. Answers stay exact; queries only slow
 * down if the mesh moved far. Not concurrently with queries on the tree. */
sm_status sm_triangle_tree_move(sm_triangle_tree *tree, const double *vertices);

/* New positions (count * 3 doubles) of the vertices `ids` (count int32)
 * only: the boxes over their triangles are refitted, in time that grows
 * with count, not with the mesh (the maps it needs are made on the first
 * call). The boxes equal those a full move would give. Not concurrently
 * with queries or other moves of the tree. */
sm_status sm_triangle_tree_move_some(sm_triangle_tree *tree, const int32_t *ids,
                                     const double *positions, size_t count);

/*
 * For each of `query_count` points, the closest point of the mesh: points
 * (query_count * 3 doubles), face_of (query_count int32, the triangle it
 * lies on) and distance (query_count doubles), all out. hints: NULL, or
 * query_count int32, a triangle near each query (-1 or out of range: none),
 * which only speeds the search: where several triangles are equally near
 * (a query on an edge they share) the lowest-numbered is the answer, hint
 * or not. A query lying on its hinted triangle (within 1e-12 of its size)
 * and inside it is answered there without a search, which only a surface
 * passing that near itself could make differ. Queries run in parallel;
 * several threads may query one tree at once.
 */
sm_status sm_triangle_tree_closest(const sm_triangle_tree *tree, double *points,
                                   int32_t *face_of, double *distance, const double *queries,
                                   size_t query_count, const int32_t *hints);
void sm_triangle_tree_free(sm_triangle_tree *tree);

/* One-off queries: build a tree, query it, free it. */
sm_status sm_closest_points(double *points, int32_t *face_of, double *distance,
                            const double *vertices, size_t vertex_count, const int32_t *faces,
                            size_t face_count, const double *queries, size_t query_count);

/* ---- connected components ---- */
/*
 * labels: out, vertex_count int32, the component of each vertex of the graph
 * with `edge_count` edges (pairs of vertex indices); components are
 * numbered 0, 1, ... in the order of their lowest vertex. component_count:
 * out, their number.
 */
sm_status sm_connected_components(int32_t *labels, size_t *component_count, size_t vertex_count,
                                  const int32_t *edges, size_t edge_count);

/* ---- face and vertex normals ---- */
/*
 * face_normals: out, face_count * 3, or NULL: each triangle's unit normal
 * by the right-hand rule; vertex_normals: out, vertex_count * 3, or NULL:
 * each vertex's unit area-weighted mean of its triangles' normals (0 for a
 * vertex in none, and a degenerate triangle's normal 0). vertices:
 * vertex_count * 3; faces: face_count * 3.
 */
sm_status sm_surface_normals(double *face_normals, double *vertex_normals,
                             const double *vertices, size_t vertex_count, const int32_t *faces,
                             size_t face_count);

/*
 * weights: out, count * 3: the barycentric coordinates of each of `count`
 * points (count * dimension) in the plane of its triangle, whose corners
 * `corners` (count * 3) index `vertices` (vertex_count * dimension);
 * dimension 2 or 3; finite, if meaningless, for a degenerate triangle.
 */
sm_status sm_barycentric_coordinates(double *weights, const double *points,
                                     const double *vertices, size_t vertex_count,
                                     const int32_t *corners, size_t count, int dimension);

/* ---- a mesh's edges ---- */
/*
 * edges: out, room for 3 * face_count pairs; edge_count: out, how many: the
 * undirected edges (lower vertex, higher vertex) of the triangles `faces`
 * (face_count * 3, each corner below vertex_count), each once, ordered by
 * the lower vertex, then the higher (a side from a vertex to itself is an
 * edge too); sides: out, face_count * 3, the edge that side k of each face
 * (corner k to corner k + 1) runs along.
 */
sm_status sm_face_edges(int32_t *edges, size_t *edge_count, int32_t *sides,
                        const int32_t *faces, size_t face_count, size_t vertex_count);

/* ---- each vertex's faces ---- */
/*
 * start: out, vertex_count + 1; ids: out, face_count * width: the faces
 * (face_count * width int32, width corners each: 3 for triangles, 2 for
 * edges) around each vertex v are ids[start[v]] .. ids[start[v + 1] - 1],
 * ascending, a face with a corner twice listed twice there. Every corner
 * must be below vertex_count (SM_ERR_INDEX_OUT_OF_RANGE, the outputs then
 * unfinished).
 */
sm_status sm_faces_around(int32_t *start, int32_t *ids, const int32_t *faces, size_t face_count,
                          size_t width, size_t vertex_count);

/*
 * out: out, room for face_count; out_count: out, how many written: the
 * faces around `vertices` (count) in the layout sm_faces_around made
 * (start, vertex_count + 1; ids, id_count, of faces below face_count), each
 * once, ascending. SM_ERR_INDEX_OUT_OF_RANGE for a vertex not below
 * vertex_count, a span of start not within ids, or an id not below
 * face_count.
 */
sm_status sm_faces_of(int32_t *out, size_t *out_count, const int32_t *start, const int32_t *ids,
                      size_t id_count, size_t vertex_count, size_t face_count,
                      const int32_t *vertices, size_t count);

/* ---- patch boundaries ---- */
/*
 * boundary: out, room for 2 x 3 x face_count int32, the directed edges (a, b)
 * of the faces (corner k to corner k + 1, a != b) that no face runs as
 * (b, a): a consistently oriented patch's boundary, in its faces'
 * orientation; every face's first side, then every second, then every
 * third. boundary_count: out, how many. Faces index vertex_count vertices;
 * a face may repeat a corner.
 */
sm_status sm_boundary_edges(int32_t *boundary, size_t *boundary_count, const int32_t *faces,
                            size_t face_count, size_t vertex_count);

/*
 * The boundary edges (boundary_count pairs (a, b) of vertex_count vertices,
 * as sm_boundary_edges gives them) walked into loops, from each edge's
 * start not walked yet, in the edges' order: vertices: out, boundary_count,
 * the loops' vertices one loop after another; loop_ends: out, room for
 * boundary_count, where each loop's end is in `vertices`; loop_count: out.
 * fault: out, 0, or 1 where a vertex starts two edges (the boundary passes
 * it twice), 2 where a walk does not close (it runs into a walked loop, or
 * stops): no loops then.
 */
sm_status sm_boundary_loops(int32_t *vertices, int32_t *loop_ends, size_t *loop_count,
                            int *fault, const int32_t *boundary, size_t boundary_count,
                            size_t vertex_count);

/* ---- nearest points on closed polylines ---- */
/*
 * which, fraction: out, point_count each: for each point (3 doubles), the
 * closed polyline whose nearest point is nearest (the first of equally near
 * ones), and where along it that point lies as a fraction of its length from
 * its first point (0 for a polyline of no length). The polylines' points lie
 * one after another in loop_points (3 doubles each); polyline l ends before
 * point loop_ends[l] (ascending, each loop at least one point).
 */
sm_status sm_nearest_on_loops(int32_t *which, double *fraction, const double *points,
                              size_t point_count, const double *loop_points,
                              const int32_t *loop_ends, size_t loop_count);

/* ---- vertex graphs ---- */
/*
 * A mesh's vertices and the edges between them (edge_count pairs of vertex
 * indices), built once for questions about parts of the mesh grown ring
 * by ring, whose cost follows the part. Read-only once built: threads may
 * share it.
 */
typedef struct sm_vertex_graph sm_vertex_graph;
sm_status sm_vertex_graph_build(sm_vertex_graph **out, size_t vertex_count, const int32_t *edges,
                                size_t edge_count);
void sm_vertex_graph_free(sm_vertex_graph *graph);
size_t sm_vertex_graph_vertex_count(const sm_vertex_graph *graph);
/* vertex's neighbours (vertex below the vertex count), `count` of them:
 * each edge's other end, in the order of the edges. */
const int32_t *sm_vertex_graph_neighbours(const sm_vertex_graph *graph, size_t vertex,
                                          size_t *count);

/*
 * enclosed: out, one byte per vertex, 1 for the vertices outside `inside`
 * (one byte per vertex, nonzero inside) that belong to a part the inside
 * encloses: a connected part of the outside vertices next to the inside,
 * grown from it ring by ring (4 rings, then twice as many each time)
 * until every part still growing has at least `limit` vertices, that has
 * stopped growing, has fewer than `limit` vertices, is not the largest
 * part (the lowest-numbered of equally large ones), and holds no `held`
 * vertex (one byte per vertex).
 */
sm_status sm_enclosed_parts(const sm_vertex_graph *graph, const unsigned char *inside,
                            const unsigned char *held, double limit, unsigned char *enclosed);

/*
 * reached: in/out, one byte per vertex of a part of the graph's vertices:
 * the part's `count` vertices are ids (their numbers in the graph), and
 * local_of (one int32 per graph vertex) gives each graph vertex's place in
 * the part, -1 outside it. Marks every vertex of the part within `rings`
 * edges of one reached, through the part's own vertices only.
 */
sm_status sm_vertex_graph_grow(const sm_vertex_graph *graph, const int32_t *local_of,
                               const int32_t *ids, size_t count, size_t rings,
                               unsigned char *reached);

/* ---- shortest paths along edges ---- */
/*
 * distance: out, vertex_count, each vertex's shortest path length along the
 * edges (edge_count pairs of vertex indices) from any of the seeds
 * (seed_count vertex indices), seed s being start[s] away from where the
 * paths begin: the least over paths of the start plus each edge's length
 * (the square root of dx^2 + dy^2 + dz^2 of its ends' vertices, 3 doubles
 * each) added in the path's order; INFINITY where no path is shorter than
 * `limit`. Seeds whose start is not below the limit (or NaN) start nothing.
 * SM_ERR_BAD_COUNT for no vertices.
 */
sm_status sm_edge_path_distances(double *distance, const double *vertices, size_t vertex_count,
                                 const int32_t *edges, size_t edge_count, const int32_t *seeds,
                                 const double *start, size_t seed_count, double limit);

/* ---- fold depths ---- */
/*
 * depth: out, query_count: for each vertex queries[q] of `points`
 * (point_count x 3), the most by which a vertex of `pool` (pool_count
 * indices) nearer than `near` to it in space is farther along the surface
 * (along, point_count), beyond their distance apart: (along[o] - along[q])
 * - |o - q|, 0 where none is (or the largest is below 0).
 * SM_ERR_NOT_FINITE for NaN or infinite points or along, a `near` not
 * above 0, or a point beyond 2^52 cells of `near` from the origin.
 */
sm_status sm_fold_depths(double *depth, const double *points, size_t point_count,
                         const double *along, const int32_t *queries, size_t query_count,
                         const int32_t *pool, size_t pool_count, double near);

/* ---- edge strain ---- */
/*
 * The (edge, frame) pairs whose squared length leaves [low[f], high[f]]
 * times the edge's rest square (or is NaN): positions holds each vertex's
 * frames side by side (vertex_count x frame_count x 3, row-major), edges 2
 * vertex indices per edge, rest_squares one per edge. The first `capacity`
 * pairs, edge by edge and frame by frame within an edge, go to out_edges
 * and out_frames; found: out, how many there are in all (call again with
 * more room when it exceeds capacity).
 */
sm_status sm_edges_beyond(const double *positions, size_t vertex_count, size_t frame_count,
                          const int32_t *edges, size_t edge_count, const double *rest_squares,
                          const double *low, const double *high, size_t capacity,
                          int32_t *out_edges, int32_t *out_frames, size_t *found);

/* lengths: out, edge_count * frame_count, each edge's length in each frame
 * (positions and edges as for sm_edges_beyond), the square root of
 * dx^2 + dy^2 + dz^2 summed in that order (numpy's norm along the last axis). */
sm_status sm_edge_lengths(const double *positions, size_t vertex_count, size_t frame_count,
                          const int32_t *edges, size_t edge_count, double *lengths);

/* totals: out, frame_count, each frame's sum of its edges' lengths
 * (positions and edges as for sm_edges_beyond). */
sm_status sm_edge_length_totals(const double *positions, size_t vertex_count, size_t frame_count,
                                const int32_t *edges, size_t edge_count, double *totals);

/* ---- plane cross-sections ---- */
/*
 * The cut of the triangle mesh (faces, face_count * 3, indices below
 * vertex_count) by a plane, given each vertex's signed distance to it
 * (distance, vertex_count; a vertex at 0 counts as on the positive side).
 * Writes the cut as chains of points, each on an edge (low, high) crossing
 * the plane at (1 - t) V[low] + t V[high], t in [0, 1]: point_edges
 * (2 per point) and point_t, chain i ending (exclusive) at chain_ends[i],
 * chain_closed[i] != 0 when its last point joins its first. Open chains
 * (through holes) come first. Buffers: point_edges 4 * face_count int32,
 * point_t 2 * face_count, chain_ends and chain_closed face_count each.
 * point_count, chain_count: out, what was written.
 */
sm_status sm_plane_sections(int32_t *point_edges, double *point_t, int32_t *chain_ends,
                            int32_t *chain_closed, size_t *point_count, size_t *chain_count,
                            const double *distance, size_t vertex_count, const int32_t *faces,
                            size_t face_count);

/* ---- untangling a plane mesh ---- */
/*
 * uv: in/out, vertex_count * 2, a plane triangle mesh (faces, face_count *
 * 3; counter-clockwise is positive). Moves the vertices with movable[v] != 0
 * (int32, vertex_count) so that the triangles reach a doubled signed area of
 * min_area (>= 0): at most `sweeps` sweeps over the movable corners of the
 * triangles still below it, each vertex taking damped Newton steps on a
 * convex penalty of its triangles' areas that is smooth over `smoothing`
 * (> 0, an area); the sweeps end early once several in a row have left no
 * fewer folded triangles, and uv is given back as it was with the fewest
 * (never more than it came with). folded_left: out, the triangles of that
 * uv at or below zero area. SM_ERR_NOT_FINITE also for a negative min_area
 * or a smoothing not above zero.
 */
sm_status sm_untangle_plane(double *uv, size_t vertex_count, const int32_t *faces,
                            size_t face_count, const int32_t *movable, double min_area,
                            double smoothing, size_t sweeps, size_t *folded_left);

/* areas: out, face_count: each plane triangle's doubled signed area
 * (counter-clockwise positive), for uv (vertex_count * 2) and faces
 * (face_count * 3). */
sm_status sm_plane_doubled_areas(double *areas, const double *uv, size_t vertex_count,
                                 const int32_t *faces, size_t face_count);

/* ---- time warping ---- */
/*
 * The least-cost monotone path of frame pairs (i, j) from (0, 0) to
 * (frames_a - 1, frames_b - 1) through the matrix of frame distances (the
 * summed distances between corresponding joints of a (frames_a *
 * joint_count * 3) and b (frames_b * joint_count * 3), which the caller has
 * normalised). Each step advances i, j or both; neither advances alone more
 * than `max_stall` (<= 64) times in a row (0: always both, which needs equal
 * frame counts). window > 0 keeps |i / (frames_a - 1) - j / (frames_b - 1)|
 * <= window. pairs: out, room for frames_a + frames_b - 1 pairs of int32;
 * pair_count: out, how many. SM_ERR_NO_PATH when the limits leave no path.
 */
sm_status sm_timewarp(int32_t *pairs, size_t *pair_count, const double *a, size_t frames_a,
                      const double *b, size_t frames_b, size_t joint_count, size_t max_stall,
                      double window);

/* ---- sparse matrices and solvers ----
 * Matrices come as triplets (row, col, value); duplicates are summed. */

typedef struct sm_triplets {
    size_t row_count, col_count, entry_count;
    const int32_t *rows, *cols;
    const double *values;
} sm_triplets;

/* Checks counts, index ranges and finiteness of a triplet matrix. */
sm_status sm_check_triplets(const sm_triplets *matrix, size_t *bad_index);

/* A sparse matrix by rows (CSR): row r's entries are starts[r] to
 * starts[r + 1] - 1 of cols and values; starts has row_count + 1 entries,
 * the first 0, never decreasing. */
typedef struct sm_rows {
    size_t row_count, col_count;
    const int32_t *starts, *cols;
    const double *values;
} sm_rows;

/* Checks counts, the starts' order, column ranges and finiteness; `bad_index`
 * receives the offending row (a decreasing start) or entry. */
sm_status sm_check_rows(const sm_rows *matrix, size_t *bad_index);

/* out (row_count x width, row-major) = A times x (col_count x width,
 * row-major, finite). Runs in parallel over rows when built with OpenMP. */
sm_status sm_rows_times(const sm_rows *a, const double *x, size_t width, double *out);

/* The upper triangle (j >= i) of A^T A (col_count x col_count), by rows,
 * each row's columns ascending: count its entries with
 * sm_rows_gram_count, then fill starts (col_count + 1), cols and values
 * (entry_count each) with sm_rows_gram (SM_ERR_BAD_COUNT, having written
 * no more than entry_count, when that is not the count). */
sm_status sm_rows_gram_count(const sm_rows *a, size_t *entry_count);
sm_status sm_rows_gram(const sm_rows *a, int32_t *starts, int32_t *cols, double *values,
                       size_t entry_count);

/* A sparse Cholesky factorisation (CHOLMOD), factor once, solve many. */
typedef struct sm_cholesky sm_cholesky;

/* Factor the symmetric positive definite square matrix A (entries below
 * the diagonal are ignored, as in CHOLMOD). `refactorable`: keep its
 * pattern, and where each triplet went in it, for sm_cholesky_refactor. */
sm_status sm_cholesky_factor_spd(sm_cholesky **out, const sm_triplets *a, int refactorable);

/* Factor anew, in place, the matrix of a refactorable SPD factor's
 * triplets (their rows and cols) with new `values` (entry_count, their
 * order): the ordering and symbolic analysis are kept (for the rounds of
 * an iteration, half a factorization's time at 135k unknowns). If it fails
 * (not positive definite), solving fails until a refactorization
 * succeeds. Not with another factor (SM_ERR_SOLVER), nor while the same
 * factor solves in another thread. */
sm_status sm_cholesky_refactor(sm_cholesky *factor, const double *values, size_t entry_count);

/* Factor A^T A + regularization * I for the least-squares problem
 * min ||A x - b||^2 + regularization ||x||^2 (A is row_count x col_count). */
sm_status sm_cholesky_factor_least_squares(sm_cholesky **out, const sm_triplets *a,
                                           double regularization);

/* The same, in the fill-reducing order of `like` (NULL: one of its own),
 * a factor with as many unknowns: for a sequence of matrices of one
 * pattern, as the rounds of an iteration, the ordering is found once (it
 * is most of the analysis: 10 ms at 6k unknowns, 2 ms with the order
 * given; 270 and 90 ms at 135k). Any pattern is factored correctly; a very
 * different one only fills in more. */
sm_status sm_cholesky_factor_least_squares_like(sm_cholesky **out, const sm_triplets *a,
                                                double regularization, const sm_cholesky *like);

/* Number of unknowns n (the columns of A) and, for a least-squares factor,
 * the number of rows of A that a right-hand side must have (else n). */
size_t sm_cholesky_unknown_count(const sm_cholesky *factor);
size_t sm_cholesky_rhs_row_count(const sm_cholesky *factor);

/* x: out, unknown_count * rhs_count doubles (row-major); b: rhs_row_count *
 * rhs_count doubles (row-major). Safe to call concurrently on one factor. */
sm_status sm_cholesky_solve(const sm_cholesky *factor, double *x, const double *b,
                            size_t rhs_count);

void sm_cholesky_free(sm_cholesky *factor);

/* A sparse LU factorisation of a square non-symmetric matrix: KLU's where
 * the work is small, UMFPACK's where it is large (csrc/sparse_lu.c). */
typedef struct sm_lu sm_lu;

sm_status sm_lu_factor(sm_lu **out, const sm_triplets *a);
size_t sm_lu_unknown_count(const sm_lu *factor);

/* x: out, n * rhs_count; b: n * rhs_count, both row-major. Safe to call
 * concurrently on one factor (KLU's solves on one factor take turns). */
sm_status sm_lu_solve(const sm_lu *factor, double *x, const double *b, size_t rhs_count);
void sm_lu_free(sm_lu *factor);

/* ---- placing vertices by weights ---- */
/*
 * uv: in and out, vertex_count x 2: every vertex with `placed` nonzero (one
 * byte per vertex) moved to the weighted mean of its neighbours j over the
 * directed entries (rows i, cols j, weights, entry_count each; duplicates
 * summed), the others held: one sparse solve, by Cholesky when `symmetric`
 * (the weights the same both ways along every edge, so the system is SPD),
 * by LU otherwise. With the held vertices on a convex polygon around the
 * placed ones and positive weights, no triangle folds (Tutte, Floater).
 * SM_ERR_UNANCHORED when a part of the placed vertices (along entries
 * between them) has no entry to a held one; the solvers' statuses when the
 * system is singular; uv is then unchanged.
 */
sm_status sm_place_by_weights(double *uv, size_t vertex_count, const unsigned char *placed,
                              const int32_t *rows, const int32_t *cols, const double *weights,
                              size_t entry_count, int symmetric);

/*
 * rows, cols, weights: out, 6 x face_count each: for every corner i of each
 * face, the mean value weights (Floater: (tan(a/2) + tan(b/2)) / |edge|,
 * summed over an edge's faces) of its two neighbours j along the face, each
 * corner's half tan(a/2) / |ij|: first every face's corner 0 towards corner 1,
 * then corner 0 towards corner 2, then corner 1 towards 2 and 0, then
 * corner 2 towards 0 and 1. The vertices (vertex_count x 3) must be finite.
 */
sm_status sm_mean_value_weights(int32_t *rows, int32_t *cols, double *weights,
                                const double *vertices, size_t vertex_count,
                                const int32_t *faces, size_t face_count);

/* ---- pseudo-normals at closest points ---- */
/*
 * A triangle mesh with its unit face normals and its adjacency, in the
 * layout of seqmorph.geometry.triangles.faces_around: the faces around
 * edge e are edge_faces[edge_start[e] .. edge_start[e + 1] - 1] (edge_start
 * has edge_count + 1 entries), those around vertex v likewise in
 * vertex_faces; sides (face_count * 3) are each face's sides ab, bc, ca as
 * edge indices. Every index is checked where it is read.
 */
typedef struct sm_feature_mesh {
    const double *vertices; /* vertex_count * 3 */
    size_t vertex_count;
    const int32_t *faces;       /* face_count * 3 */
    const double *face_normals; /* face_count * 3 */
    size_t face_count;
    const int32_t *sides;
    const int32_t *edge_start;
    size_t edge_count;
    const int32_t *edge_faces;
    size_t edge_face_count;
    const int32_t *vertex_start; /* vertex_count + 1 */
    const int32_t *vertex_faces;
    size_t vertex_face_count;
} sm_feature_mesh;

/*
 * normals (point_count * 3, out): the angle-weighted pseudo-normal of the
 * mesh at each of `point_count` points (3 doubles each) lying on the face
 * point_faces[i]: that face's normal inside it, the sum of the normals of
 * the faces around the side it lies on (a barycentric coordinate <= 1e-9),
 * the angle-weighted sum around the corner it lies at (two such). Not of
 * unit length. SM_ERR_INDEX_OUT_OF_RANGE for a face or adjacency index out
 * of range.
 */
sm_status sm_feature_normals(double *normals, const sm_feature_mesh *mesh, const double *points,
                             const int32_t *point_faces, size_t point_count);

/*
 * against (face_count int32, out): 1 for each triangle `faces` (face_count
 * * 3) of `vertices` (vertex_count * 3) whose right-hand normal points
 * against the mesh's pseudo-normal at the point of `tree` nearest the
 * triangle's centre, else 0; `tree` is over the mesh `mesh` describes.
 * corner_faces: NULL or face_count * 3 int32, the mesh's faces each
 * triangle's corners lie on (-1 where not known): a triangle with all three
 * on one face, whose centre lies on it (within 1e-12 of its longest edge)
 * and inside it, takes that face's normal without a search; for the others
 * the first corner's face hints the search (sm_triangle_tree_closest).
 */
sm_status sm_faces_against(int32_t *against, const sm_triangle_tree *tree,
                           const sm_feature_mesh *mesh, const double *vertices,
                           size_t vertex_count, const int32_t *faces, size_t face_count,
                           const int32_t *corner_faces);

/* ---- 3 x 3 singular value decompositions ---- */
/*
 * a = u diag(s) vt for each of `count` row-major 3 x 3 matrices (9 doubles
 * each): s (3 each) descending and >= 0, u and vt (9 each) orthogonal
 * (either may be a reflection). SM_ERR_NOT_FINITE for a NaN or infinity.
 */
sm_status sm_svd3(double *u, double *s, double *vt, const double *a, size_t count);

/* ---- threads ---- */
/* The threads kernels started from the calling thread use from now on
 * (OpenMP's team); count >= 1. */
sm_status sm_set_thread_count(int count);
int sm_thread_count(void);
/* The threads of OpenBLAS's pool (the dense products numpy and LAPACK run),
 * where OpenBLAS is the BLAS, else nothing is done; count >= 1. The count
 * in force, or -1 where the BLAS is not OpenBLAS. */
sm_status sm_set_blas_thread_count(int count);
int sm_blas_thread_count(void);

#ifdef __cplusplus
}
#endif
#endif /* SEQMORPH_H */
