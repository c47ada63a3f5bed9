/* Closest points on the octahedron: on a face, on an edge, at a vertex,
 * from inside; a tree queried with hints (good, bad and out of range) and
 * moved; a tree of a thousand triangles against every triangle tried, as
 * built, with a few vertices moved, far from the origin and beyond a
 * float's range (its boxes are floats rounded outwards); a tree of one
 * leaf moved; and the error paths. */
#include <string.h>

#include "check.h"

#define SIDE 24 /* a wavy grid of SIDE x SIDE vertices */
#define GRID_FACES (2 * (SIDE - 1) * (SIDE - 1))
#define PROBES 150

/* The grid's vertices, z = sin x cos y over [0, 3]^2, scaled and moved. */
static void wavy_grid(double *vertices, int32_t *faces, double scale, double offset)
{
    for (int i = 0; i < SIDE; i++)
        for (int j = 0; j < SIDE; j++) {
            double x = 3.0 * i / (SIDE - 1), y = 3.0 * j / (SIDE - 1);
            double *v = vertices + 3 * (i * SIDE + j);
            v[0] = offset + scale * x;
            v[1] = offset + scale * y;
            v[2] = offset + scale * sin(x) * cos(y);
        }
    int32_t *f = faces;
    for (int i = 0; i + 1 < SIDE; i++)
        for (int j = 0; j + 1 < SIDE; j++) {
            int32_t a = i * SIDE + j, b = a + 1, c = a + SIDE, d = c + 1;
            int32_t quad[6] = {a, c, b, b, c, d};
            memcpy(f, quad, sizeof quad);
            f += 6;
        }
}

/* Whether the tree answers each of PROBES random queries around the grid
 * (within `reach` of its span) as the nearest of every triangle on its own
 * does: the same distance, and of equally near ones the lowest face. */
static int answers_as_every_triangle(const sm_triangle_tree *tree, const double *vertices,
                                     const int32_t *faces, double scale, double offset,
                                     unsigned seed)
{
    int ok = 1;
    for (int k = 0; k < PROBES; k++) {
        double q[3], point[3], distance, best = INFINITY;
        int32_t face, best_face = -1;
        for (int d = 0; d < 3; d++)
            q[d] = offset + scale * uniform(&seed, -1.0, 4.0);
        if (sm_triangle_tree_closest(tree, point, &face, &distance, q, 1, NULL) != SM_OK)
            return 0;
        for (int32_t f = 0; f < GRID_FACES; f++) {
            double one_point[3], one;
            int32_t one_face;
            if (sm_closest_points(one_point, &one_face, &one, vertices, SIDE * SIDE,
                                  faces + 3 * f, 1, q, 1) != SM_OK)
                return 0;
            if (one < best) {
                best = one;
                best_face = f;
            }
        }
        ok &= distance == best && face == best_face;
    }
    return ok;
}

/* Points on the grid's faces (inside them, and the middles of their
 * sides), each hinted with its own face, answer as unhinted queries do to
 * the bit: a hint settles a point inside its face at once, and a point on
 * a side, between two faces, goes to the lower-numbered one either way. */
static void check_hints_on_the_surface(const sm_triangle_tree *tree, const double *vertices,
                                       const int32_t *faces)
{
    enum { ON = 2 * GRID_FACES };
    static double on[3 * ON], hinted[3 * ON], plain[3 * ON];
    static double hinted_distance[ON], plain_distance[ON];
    static int32_t hints[ON], hinted_face[ON], plain_face[ON];
    for (int f = 0; f < GRID_FACES; f++)
        for (int kind = 0; kind < 2; kind++) { /* inside, then the middle of side ab */
            double share[3] = {kind ? 0.5 : 0.2, kind ? 0.5 : 0.3, kind ? 0.0 : 0.5};
            for (int d = 0; d < 3; d++) {
                double x = 0.0;
                for (int c = 0; c < 3; c++)
                    x += share[c] * vertices[3 * faces[3 * f + c] + d];
                on[3 * (2 * f + kind) + d] = x;
            }
            hints[2 * f + kind] = f;
        }
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, on, ON, hints) ==
          SM_OK);
    CHECK(sm_triangle_tree_closest(tree, plain, plain_face, plain_distance, on, ON, NULL) ==
          SM_OK);
    int same = 1, own = 1;
    for (int q = 0; q < ON; q++) {
        same &= memcmp(hinted + 3 * q, plain + 3 * q, 3 * sizeof *hinted) == 0 &&
                hinted_face[q] == plain_face[q] && hinted_distance[q] == plain_distance[q];
        own &= q % 2 || hinted_face[q] == q / 2;
    }
    CHECK(same);
    CHECK(own);
}

static void check_against_every_triangle(double scale, double offset)
{
    static double vertices[3 * SIDE * SIDE];
    static int32_t faces[3 * GRID_FACES];
    wavy_grid(vertices, faces, scale, offset);
    sm_triangle_tree *tree = NULL;
    CHECK(sm_triangle_tree_build(&tree, vertices, SIDE * SIDE, faces, GRID_FACES) == SM_OK);
    CHECK(answers_as_every_triangle(tree, vertices, faces, scale, offset, 7u));
    check_hints_on_the_surface(tree, vertices, faces);
    /* a bump raised through a few vertices: their triangles' corners and
     * boxes follow */
    const int32_t raised[] = {SIDE * (SIDE / 2) + SIDE / 2, SIDE * (SIDE / 2) + SIDE / 2 + 1, 5};
    double positions[9];
    for (int k = 0; k < 3; k++) {
        memcpy(positions + 3 * k, vertices + 3 * raised[k], 3 * sizeof *positions);
        positions[3 * k + 2] += 2.0 * scale;
        memcpy(vertices + 3 * raised[k], positions + 3 * k, 3 * sizeof *positions);
    }
    CHECK(sm_triangle_tree_move_some(tree, raised, positions, 3) == SM_OK);
    CHECK(answers_as_every_triangle(tree, vertices, faces, scale, offset, 11u));
    /* every third vertex lowered: most boxes go stale, refitted by a pass
     * over all the nodes rather than a sort of them */
    static int32_t many[SIDE * SIDE / 3 + 1];
    static double lowered[3 * (SIDE * SIDE / 3 + 1)];
    int moved = 0;
    for (int v = 0; v < SIDE * SIDE; v += 3, moved++) {
        many[moved] = v;
        vertices[3 * v + 2] -= (0.5 + (v % 7) / 7.0) * scale;
        memcpy(lowered + 3 * moved, vertices + 3 * v, 3 * sizeof *lowered);
    }
    CHECK(sm_triangle_tree_move_some(tree, many, lowered, (size_t)moved) == SM_OK);
    CHECK(answers_as_every_triangle(tree, vertices, faces, scale, offset, 13u));
    sm_triangle_tree_free(tree);
}

/* A tree of fewer triangles than a leaf holds (its root a leaf, the one
 * child of its wide root) follows a vertex moved, as a new tree would:
 * hinted with the second of two faces as near, its root's box must be
 * the moved one not to be pruned before the first is found. */
static void check_a_tree_of_one_leaf(void)
{
    double square[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    const int32_t halves[6] = {0, 1, 2, 0, 2, 3};
    sm_triangle_tree *tree = NULL;
    CHECK(sm_triangle_tree_build(&tree, square, 4, halves, 2) == SM_OK);
    const int32_t corner[] = {2};
    const double lifted[] = {1.0, 1.0, 5.0}, query[] = {1.0, 1.0, 6.0};
    CHECK(sm_triangle_tree_move_some(tree, corner, lifted, 1) == SM_OK);
    memcpy(square + 6, lifted, sizeof lifted);
    double point[3], fresh_point[3], distance, fresh_distance;
    int32_t face, fresh_face;
    const int32_t second[] = {1};
    CHECK(sm_triangle_tree_closest(tree, point, &face, &distance, query, 1, second) == SM_OK);
    CHECK(sm_closest_points(fresh_point, &fresh_face, &fresh_distance, square, 4, halves, 2, query,
                            1) == SM_OK);
    CHECK_CLOSE(distance, 1.0, 1e-12);
    CHECK(distance == fresh_distance && face == fresh_face);
    sm_triangle_tree_free(tree);
}

int main(void)
{
    const double queries[] = {1, 1, 1, 2, 2, 0, 3, 0, 0, 0.1, 0, 0};
    double points[12], distance[4];
    int32_t face[4];
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, octahedron_faces, 8,
                            queries, 4) == SM_OK);
    /* (1, 1, 1): the centre of face x + y + z = 1 */
    for (int d = 0; d < 3; d++)
        CHECK_CLOSE(points[d], 1.0 / 3.0, 1e-12);
    CHECK_CLOSE(distance[0], sqrt(3.0) * 2.0 / 3.0, 1e-12);
    /* (2, 2, 0): the middle of the edge from (1, 0, 0) to (0, 1, 0) */
    CHECK_CLOSE(points[3], 0.5, 1e-12);
    CHECK_CLOSE(points[4], 0.5, 1e-12);
    CHECK_CLOSE(points[5], 0.0, 1e-12);
    /* (3, 0, 0): the vertex (1, 0, 0) */
    CHECK_CLOSE(points[6], 1.0, 1e-12);
    CHECK_CLOSE(distance[2], 2.0, 1e-12);
    /* from inside, near (0.1, 0, 0): a face at distance (1 - 0.1) / sqrt(3) */
    CHECK_CLOSE(distance[3], 0.9 / sqrt(3.0), 1e-12);
    for (int q = 0; q < 4; q++)
        CHECK(face[q] >= 0 && face[q] < 8);
    /* A tree answers the same with any hints, and follows a moved mesh. */
    sm_triangle_tree *tree = NULL;
    CHECK(sm_triangle_tree_build(&tree, octahedron_vertices, 6, octahedron_faces, 8) == SM_OK);
    const int32_t hints[] = {face[0], 7, -1, 1000};
    double hinted[12], hinted_distance[4];
    int32_t hinted_face[4];
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, queries, 4, hints) ==
          SM_OK);
    for (int q = 0; q < 4; q++)
        CHECK_CLOSE(hinted_distance[q], distance[q], 1e-12);
    double moved[18];
    for (int k = 0; k < 18; k++)
        moved[k] = 2.0 * octahedron_vertices[k] + (k % 3 == 0 ? 5.0 : 0.0);
    CHECK(sm_triangle_tree_move(tree, moved) == SM_OK);
    const double outside[] = {5 + 2, 2, 2};
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, outside, 1, NULL) ==
          SM_OK);
    for (int d = 0; d < 3; d++) /* the centre of the moved face x + y + z = 2 (x from 5) */
        CHECK_CLOSE(hinted[d], (d == 0 ? 5.0 : 0.0) + 2.0 / 3.0, 1e-12);
    /* one vertex pushed far out: its triangles' boxes follow it */
    const int32_t tip[] = {0};
    const double far_out[] = {20.0, 0.0, 0.0}, beyond[] = {21.0, 0.0, 0.0};
    CHECK(sm_triangle_tree_move_some(tree, tip, far_out, 1) == SM_OK);
    CHECK(sm_triangle_tree_closest(tree, hinted, hinted_face, hinted_distance, beyond, 1, NULL) ==
          SM_OK);
    CHECK_CLOSE(hinted_distance[0], 1.0, 1e-12);
    const int32_t past_end[] = {6}, negative[] = {-1};
    CHECK(sm_triangle_tree_move_some(tree, past_end, far_out, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_triangle_tree_move_some(tree, negative, far_out, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_position[] = {0.0, NAN, 0.0};
    CHECK(sm_triangle_tree_move_some(tree, tip, nan_position, 1) == SM_ERR_NOT_FINITE);
    CHECK(sm_triangle_tree_move_some(tree, tip, far_out, 0) == SM_OK);
    const double nan_vertices[18] = {NAN};
    CHECK(sm_triangle_tree_move(tree, nan_vertices) == SM_ERR_NOT_FINITE);
    sm_triangle_tree_free(tree);
    sm_triangle_tree_free(NULL);
    check_against_every_triangle(1.0, 0.0);
    check_against_every_triangle(1e-3, 1e7); /* far from the origin: coarse float boxes */
    check_against_every_triangle(1e38, 0.0); /* past a float's largest value */
    check_a_tree_of_one_leaf();
    /* errors */
    const int32_t bad[] = {0, 1, 6};
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, bad, 1, queries, 1) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    const double nan_query[] = {0, NAN, 0};
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, octahedron_faces, 8,
                            nan_query, 1) == SM_ERR_NOT_FINITE);
    CHECK(sm_closest_points(points, face, distance, octahedron_vertices, 6, octahedron_faces, 0,
                            queries, 1) == SM_ERR_BAD_COUNT);
    return check_report("test_closest");
}
