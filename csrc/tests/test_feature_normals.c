/* Pseudo-normals at closest points: a face's normal inside it, the sum of
 * the two faces' normals on an edge, the angle-weighted sum at a corner,
 * on the octahedron; every adjacency index out of range refused. And the
 * triangles facing against them (sm_faces_against). */
#include <string.h>

#include "check.h"

#define FACES 8
#define EDGES 12

/* The octahedron's edges, each face's sides ab, bc, ca as edge indices and
 * the faces around each edge and each vertex, in faces_around's layout. */
typedef struct {
    int32_t sides[3 * FACES], edge_start[EDGES + 1], edge_faces[3 * FACES];
    int32_t vertex_start[7], vertex_faces[3 * FACES];
    double face_normals[3 * FACES];
} adjacency;

static void build(adjacency *a)
{
    int32_t ends[2 * EDGES];
    int edge_count = 0;
    for (int f = 0; f < FACES; f++)
        for (int s = 0; s < 3; s++) {
            int32_t p = octahedron_faces[3 * f + s], q = octahedron_faces[3 * f + (s + 1) % 3];
            int32_t lo = p < q ? p : q, hi = p < q ? q : p;
            int e = 0;
            while (e < edge_count && !(ends[2 * e] == lo && ends[2 * e + 1] == hi))
                e++;
            if (e == edge_count) {
                ends[2 * e] = lo;
                ends[2 * e + 1] = hi;
                edge_count++;
            }
            a->sides[3 * f + s] = e;
        }
    CHECK(edge_count == EDGES);
    int filled = 0;
    for (int e = 0; e < EDGES; e++) {
        a->edge_start[e] = filled;
        for (int k = 0; k < 3 * FACES; k++)
            if (a->sides[k] == e)
                a->edge_faces[filled++] = k / 3;
    }
    a->edge_start[EDGES] = filled;
    filled = 0;
    for (int v = 0; v < 6; v++) {
        a->vertex_start[v] = filled;
        for (int k = 0; k < 3 * FACES; k++)
            if (octahedron_faces[k] == v)
                a->vertex_faces[filled++] = k / 3;
    }
    a->vertex_start[6] = filled;
    for (int f = 0; f < FACES; f++) {
        const double *p = octahedron_vertices + 3 * octahedron_faces[3 * f];
        const double *q = octahedron_vertices + 3 * octahedron_faces[3 * f + 1];
        const double *r = octahedron_vertices + 3 * octahedron_faces[3 * f + 2];
        double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
        double w[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
        double n[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                       u[0] * w[1] - u[1] * w[0]};
        double length = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int k = 0; k < 3; k++)
            a->face_normals[3 * f + k] = n[k] / length;
    }
}

static sm_feature_mesh mesh_of(const adjacency *a)
{
    sm_feature_mesh mesh = {octahedron_vertices, 6, octahedron_faces, a->face_normals, FACES,
                            a->sides, a->edge_start, EDGES, a->edge_faces, 3 * FACES,
                            a->vertex_start, a->vertex_faces, 3 * FACES};
    return mesh;
}

int main(void)
{
    adjacency a;
    build(&a);
    sm_feature_mesh mesh = mesh_of(&a);
    const double third = 1.0 / 3.0, root3 = sqrt(3.0);
    /* face 0 is (x, y, z) = (1,0,0) (0,1,0) (0,0,1): its centre, the middle
     * of its side to (0,1,0) from (1,0,0), its corner (0,0,1) */
    double points[9] = {third, third, third, 0.5, 0.5, 0.0, 0.0, 0.0, 1.0}, normals[9];
    int32_t on[3] = {0, 0, 0};
    CHECK(sm_feature_normals(normals, &mesh, points, on, 3) == SM_OK);
    for (int k = 0; k < 3; k++)
        CHECK_CLOSE(normals[k], 1.0 / root3, 1e-15);
    /* the side is face 0's and face 4's (0,1,0) (1,0,0) (0,0,-1): (2, 2, 0) / sqrt 3 */
    CHECK_CLOSE(normals[3], 2.0 / root3, 1e-15);
    CHECK_CLOSE(normals[4], 2.0 / root3, 1e-15);
    CHECK_CLOSE(normals[5], 0.0, 1e-15);
    /* four faces meet at the top, each at an angle of pi / 3, their z 1 / sqrt 3 */
    CHECK_CLOSE(normals[6], 0.0, 1e-15);
    CHECK_CLOSE(normals[7], 0.0, 1e-15);
    CHECK_CLOSE(normals[8], 4.0 * (acos(0.5)) / root3, 1e-14); /* acos 1/2 = pi / 3 */
    /* the same corner named by another face around it: the same normal */
    double again[3];
    int32_t other = 2; /* (-1,0,0) (0,-1,0) (0,0,1) */
    CHECK(sm_feature_normals(again, &mesh, points + 6, &other, 1) == SM_OK);
    CHECK(memcmp(again, normals + 6, sizeof again) == 0);

    /* indices out of range, each refused (ASan catches a read past the end) */
    int32_t past[2] = {-1, FACES};
    for (int k = 0; k < 2; k++)
        CHECK(sm_feature_normals(normals, &mesh, points, past + k, 1) ==
              SM_ERR_INDEX_OUT_OF_RANGE);
    adjacency broken;
    for (int trial = 0; trial < 5; trial++) {
        broken = a;
        sm_feature_mesh bad = mesh_of(&broken);
        int32_t bad_faces[3 * FACES];
        memcpy(bad_faces, octahedron_faces, sizeof bad_faces);
        switch (trial) {
        case 0: broken.sides[3 * 0 + 0] = EDGES; break;             /* side to no edge */
        case 1: broken.edge_start[broken.sides[0] + 1] = 3 * FACES + 1; break;
        case 2: broken.edge_faces[broken.edge_start[broken.sides[0]]] = FACES; break;
        case 3: broken.vertex_faces[broken.vertex_start[4]] = -1; break;
        case 4: bad_faces[3 * 1 + 1] = 6; bad.faces = bad_faces; break; /* a corner past */
        }
        /* the side's middle reads cases 0-2, the corner cases 3-4 */
        CHECK(sm_feature_normals(normals, &bad, trial < 3 ? points + 3 : points + 6, on, 1) ==
              SM_ERR_INDEX_OUT_OF_RANGE);
    }
    CHECK(sm_feature_normals(normals, &mesh, points, on, 0) == SM_OK);

    /* faces_against: the octahedron's own faces face with it, reversed
     * ones against it, with the faces their corners lie on named wrongly (a
     * hint only, searched) or not at all; a corner out of range is refused */
    sm_triangle_tree *tree = NULL;
    CHECK(sm_triangle_tree_build(&tree, octahedron_vertices, 6, octahedron_faces, FACES) ==
          SM_OK);
    int32_t reversed[3 * FACES], against[FACES], hints[3 * FACES];
    for (int f = 0; f < FACES; f++) {
        reversed[3 * f] = octahedron_faces[3 * f];
        reversed[3 * f + 1] = octahedron_faces[3 * f + 2];
        reversed[3 * f + 2] = octahedron_faces[3 * f + 1];
        hints[3 * f] = hints[3 * f + 1] = hints[3 * f + 2] = FACES - 1 - f;
    }
    CHECK(sm_faces_against(against, tree, &mesh, octahedron_vertices, 6, octahedron_faces, FACES,
                           NULL) == SM_OK);
    for (int f = 0; f < FACES; f++)
        CHECK(against[f] == 0);
    CHECK(sm_faces_against(against, tree, &mesh, octahedron_vertices, 6, reversed, FACES,
                           hints) == SM_OK);
    for (int f = 0; f < FACES; f++)
        CHECK(against[f] == 1);
    /* Small triangles inside each face, all three corners on it and named
     * so (no search), half of them turned over: against where turned; and
     * one straddling an edge, its corners on two faces (searched). Each as
     * the search finds it with no faces named. */
    double inner[3 * 3 * (FACES + 1)];
    int32_t small[3 * (FACES + 1)], on_faces[3 * (FACES + 1)];
    int32_t small_against[FACES + 1], searched[FACES + 1];
    static const double shares[3][3] = {{0.6, 0.2, 0.2}, {0.2, 0.6, 0.2}, {0.2, 0.2, 0.6}};
    for (int f = 0; f <= FACES; f++) {
        for (int c = 0; c < 3; c++) {
            int face = f < FACES ? f : c == 0 ? 0 : 1; /* faces 0 and 1 share an edge */
            for (int d = 0; d < 3; d++) {
                double x = 0.0;
                for (int k = 0; k < 3; k++)
                    x += shares[c][k] * octahedron_vertices[3 * octahedron_faces[3 * face + k] + d];
                inner[9 * f + 3 * c + d] = x;
            }
            small[3 * f + c] = 3 * f + (f % 2 ? 2 - c : c);
            on_faces[3 * f + c] = face;
        }
    }
    CHECK(sm_faces_against(small_against, tree, &mesh, inner, 3 * (FACES + 1), small,
                           FACES + 1, on_faces) == SM_OK);
    CHECK(sm_faces_against(searched, tree, &mesh, inner, 3 * (FACES + 1), small, FACES + 1,
                           NULL) == SM_OK);
    for (int f = 0; f <= FACES; f++)
        CHECK(small_against[f] == searched[f] && (f == FACES || small_against[f] == f % 2));
    on_faces[3] = on_faces[4] = on_faces[5] = 7; /* named wrongly: searched, the same answer */
    CHECK(sm_faces_against(small_against, tree, &mesh, inner, 3 * (FACES + 1), small,
                           FACES + 1, on_faces) == SM_OK && small_against[1] == 1);
    reversed[4] = 6;
    CHECK(sm_faces_against(against, tree, &mesh, octahedron_vertices, 6, reversed, FACES,
                           NULL) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_faces_against(against, tree, &mesh, octahedron_vertices, 6, reversed, 0, NULL) ==
          SM_OK);
    sm_triangle_tree_free(tree);
    return check_report("test_feature_normals");
}
