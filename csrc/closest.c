/* Closest points on a triangle mesh: a bounding-volume hierarchy over the
 * triangles (median splits along the longest axis), built per call, then
 * every query in parallel with nearest-first pruning. Used to project
 * vertices onto a surface and to pair vertices of two surfaces. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "seqmorph.h"

#define LEAF_SIZE 4
#define MAX_DEPTH 64

typedef struct node {
    double lo[3], hi[3];
    size_t first, count; /* a leaf: triangles order[first .. first + count) */
    size_t left, right;  /* an inner node (count == 0): children */
} node;

typedef struct keyed {
    double key;
    size_t triangle;
} keyed;

typedef struct tree {
    node *nodes;
    size_t node_count;
    size_t *order;
    double *centre;
    keyed *keyed; /* scratch for sorting a node's triangles */
} tree;

/* x before y: by key, ties by triangle (deterministic). */
static int before(const keyed *x, const keyed *y)
{
    return x->key < y->key || (x->key == y->key && x->triangle < y->triangle);
}

/* Reorders items[0 .. count) so that the `nth` first are the smallest
 * (Hoare's selection with a median-of-three pivot): a split needs the
 * lower half, not a sorted node, so building stays O(n log n). */
static void select_lowest(keyed *items, size_t count, size_t nth)
{
    size_t lo = 0, hi = count - 1;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        keyed a = items[lo], b = items[mid], c = items[hi], pivot;
        if (before(&a, &b))
            pivot = before(&b, &c) ? b : (before(&a, &c) ? c : a);
        else
            pivot = before(&a, &c) ? a : (before(&b, &c) ? c : b);
        size_t i = lo, j = hi;
        while (i <= j) {
            while (before(&items[i], &pivot))
                i++;
            while (before(&pivot, &items[j]))
                j--;
            if (i <= j) {
                keyed swap = items[i];
                items[i] = items[j];
                items[j] = swap;
                i++;
                if (j == 0)
                    break;
                j--;
            }
        }
        if (nth <= j)
            hi = j;
        else if (nth >= i)
            lo = i;
        else
            return;
    }
}

static void bound(node *n, const tree *t, const double *v, const int32_t *f)
{
    for (int d = 0; d < 3; d++) {
        n->lo[d] = INFINITY;
        n->hi[d] = -INFINITY;
    }
    for (size_t k = n->first; k < n->first + n->count; k++)
        for (int c = 0; c < 3; c++) {
            const double *p = v + 3 * (size_t)f[3 * t->order[k] + c];
            for (int d = 0; d < 3; d++) {
                n->lo[d] = fmin(n->lo[d], p[d]);
                n->hi[d] = fmax(n->hi[d], p[d]);
            }
        }
}

/* Splits node `at` until leaves are small; recursion depth is bounded by
 * the median split (log2 of the triangle count). */
static void split(tree *t, size_t at, const double *v, const int32_t *f, int depth)
{
    node *n = &t->nodes[at];
    bound(n, t, v, f);
    if (n->count <= LEAF_SIZE || depth >= MAX_DEPTH)
        return;
    int axis = 0;
    for (int d = 1; d < 3; d++)
        if (n->hi[d] - n->lo[d] > n->hi[axis] - n->lo[axis])
            axis = d;
    /* the lower half of the centres along the axis go left */
    size_t first = n->first, count = n->count, half = count / 2;
    for (size_t k = 0; k < count; k++) {
        t->keyed[k].key = t->centre[3 * t->order[first + k] + axis];
        t->keyed[k].triangle = t->order[first + k];
    }
    select_lowest(t->keyed, count, half);
    for (size_t k = 0; k < count; k++)
        t->order[first + k] = t->keyed[k].triangle;
    size_t left = t->node_count++, right = t->node_count++;
    t->nodes[left] = (node){.first = first, .count = half};
    t->nodes[right] = (node){.first = first + half, .count = count - half};
    n = &t->nodes[at];
    n->count = 0;
    n->left = left;
    n->right = right;
    split(t, left, v, f, depth + 1);
    split(t, right, v, f, depth + 1);
}

/* Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision
 * Detection, 5.1.5). */
static void closest_on_triangle(double out[3], const double p[3], const double a[3],
                                const double b[3], const double c[3])
{
    double ab[3], ac[3], ap[3];
    for (int d = 0; d < 3; d++) {
        ab[d] = b[d] - a[d];
        ac[d] = c[d] - a[d];
        ap[d] = p[d] - a[d];
    }
#define DOT(x, y) ((x)[0] * (y)[0] + (x)[1] * (y)[1] + (x)[2] * (y)[2])
    double d1 = DOT(ab, ap), d2 = DOT(ac, ap);
    if (d1 <= 0 && d2 <= 0) {
        memcpy(out, a, 3 * sizeof *out);
        return;
    }
    double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
    double d3 = DOT(ab, bp), d4 = DOT(ac, bp);
    if (d3 >= 0 && d4 <= d3) {
        memcpy(out, b, 3 * sizeof *out);
        return;
    }
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        double s = d1 / (d1 - d3);
        for (int d = 0; d < 3; d++)
            out[d] = a[d] + s * ab[d];
        return;
    }
    double cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    double d5 = DOT(ab, cp), d6 = DOT(ac, cp);
    if (d6 >= 0 && d5 <= d6) {
        memcpy(out, c, 3 * sizeof *out);
        return;
    }
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        double s = d2 / (d2 - d6);
        for (int d = 0; d < 3; d++)
            out[d] = a[d] + s * ac[d];
        return;
    }
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
        double s = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        for (int d = 0; d < 3; d++)
            out[d] = b[d] + s * (c[d] - b[d]);
        return;
    }
    double denominator = va + vb + vc;
    if (denominator == 0) { /* degenerate triangle: its first corner */
        memcpy(out, a, 3 * sizeof *out);
        return;
    }
    double sv = vb / denominator, sw = vc / denominator;
    for (int d = 0; d < 3; d++)
        out[d] = a[d] + sv * ab[d] + sw * ac[d];
#undef DOT
}

static double box_distance2(const node *n, const double p[3])
{
    double total = 0.0;
    for (int d = 0; d < 3; d++) {
        double gap = fmax(fmax(n->lo[d] - p[d], p[d] - n->hi[d]), 0.0);
        total += gap * gap;
    }
    return total;
}

sm_status sm_closest_points(double *points, int32_t *face_of, double *distance,
                            const double *vertices, size_t vertex_count, const int32_t *faces,
                            size_t face_count, const double *queries, size_t query_count)
{
    if (vertex_count == 0 || face_count == 0 || face_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(vertices, vertex_count * 3, NULL)) != SM_OK ||
        (status = sm_check_finite(queries, query_count * 3, NULL)) != SM_OK)
        return status;
    if ((status = sm_check_face_indices(faces, face_count, vertex_count, NULL)) != SM_OK)
        return status;
    tree t = {malloc(2 * face_count * sizeof(node)), 1, malloc(face_count * sizeof(size_t)),
              malloc(3 * face_count * sizeof(double)), malloc(face_count * sizeof(keyed))};
    if (!t.nodes || !t.order || !t.centre || !t.keyed) {
        free(t.nodes);
        free(t.order);
        free(t.centre);
        free(t.keyed);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t k = 0; k < face_count; k++) {
        t.order[k] = k;
        for (int d = 0; d < 3; d++)
            t.centre[3 * k + d] = (vertices[3 * (size_t)faces[3 * k] + d] +
                                   vertices[3 * (size_t)faces[3 * k + 1] + d] +
                                   vertices[3 * (size_t)faces[3 * k + 2] + d]) / 3.0;
    }
    t.nodes[0] = (node){.first = 0, .count = face_count};
    split(&t, 0, vertices, faces, 0);
    ptrdiff_t n = (ptrdiff_t)query_count;
#pragma omp parallel for schedule(dynamic, 64)
    for (ptrdiff_t q = 0; q < n; q++) {
        const double *p = queries + 3 * q;
        double best = INFINITY, best_point[3] = {0, 0, 0};
        int32_t best_face = -1;
        size_t stack[2 * MAX_DEPTH + 2], top = 0;
        stack[top++] = 0;
        while (top) {
            const node *at = &t.nodes[stack[--top]];
            if (box_distance2(at, p) >= best)
                continue;
            if (at->count == 0) { /* visit the nearer child first */
                size_t near = at->left, far = at->right;
                if (box_distance2(&t.nodes[far], p) < box_distance2(&t.nodes[near], p)) {
                    near = at->right;
                    far = at->left;
                }
                stack[top++] = far;
                stack[top++] = near;
                continue;
            }
            for (size_t k = at->first; k < at->first + at->count; k++) {
                const int32_t *tri = faces + 3 * t.order[k];
                double c[3];
                closest_on_triangle(c, p, vertices + 3 * (size_t)tri[0],
                                    vertices + 3 * (size_t)tri[1], vertices + 3 * (size_t)tri[2]);
                double d2 = (c[0] - p[0]) * (c[0] - p[0]) + (c[1] - p[1]) * (c[1] - p[1]) +
                            (c[2] - p[2]) * (c[2] - p[2]);
                if (d2 < best) {
                    best = d2;
                    best_face = (int32_t)t.order[k];
                    memcpy(best_point, c, sizeof best_point);
                }
            }
        }
        memcpy(points + 3 * q, best_point, sizeof best_point);
        face_of[q] = best_face;
        distance[q] = sqrt(best);
    }
    free(t.nodes);
    free(t.order);
    free(t.centre);
    free(t.keyed);
    return SM_OK;
}
