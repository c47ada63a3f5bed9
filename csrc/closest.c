/* Closest points on a triangle mesh: a bounding-volume hierarchy over the
 * triangles, built once and queried in parallel with nearest-first
 * pruning, refitted when the mesh moves. Used to project vertices onto a
 * surface and to pair vertices of two surfaces, round after round of a fit.
 *
 * Split by the surface area heuristic, and laid out for the queries,
 * which read nodes and triangles and nothing else: a node is 32 bytes (its
 * box in floats, rounded outwards, so a box holds its triangles and its
 * distance never exceeds theirs: pruning stays exact), two children side
 * by side in one cache line, each leaf's triangles' corners stored together
 * in leaf order rather than looked up through the faces. Measured (points
 * near the surface, one thread): on the lion's 10k triangles, boxes opened
 * a query 35.6 -> 27.8, triangles tried 18.1 -> 14.3, 2.6 -> 1.5-1.9 us
 * (the split; the layout alone changed nothing there); on the lion split
 * to 160k, queries in random order, 8.3-11.4 -> 4.2-4.5 us (the layout:
 * the split alone 6.9-10.4). Building takes 1.5-2x as long (lion 2.1 ->
 * 3.2 ms), refitting 2-3x (the corners copied): in the 135k-vertex
 * compatible mesh, queries 4.4 -> 3.7 s but builds and refits 0.4 -> 0.7 s.
 *
 * Queries walk the tree four children at a time (wide nodes, made from the
 * binary tree by opening its larger boxes; the four boxes tested at once
 * in SSE2): half the nodes to open. The binary tree stays: it is what is
 * built and refitted, and each refitted box is copied to its lane. The
 * answers are the same to the bit (they do not depend on the order of the
 * search). Measured on the lion's 10k triangles, one thread: a query near
 * the surface 1.46 -> 1.07 us, one far off 2.27 -> 1.91 us. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "inside_triangle.h"
#include "parallel.h"
#include "seqmorph.h"

#define LEAF_SIZE 4
#define MAX_DEPTH 64

/* max and min of two finite values, inline: libm's fmax and fmin handle NaN
 * and so are calls, six per box tested, which took half a query's time. */
static inline double larger(double a, double b) { return a > b ? a : b; }
static inline double smaller(double a, double b) { return a < b ? a : b; }

typedef struct node {
    float lo[3], hi[3];
    uint32_t first; /* a leaf: triangles order[first .. first + count); an inner
                     * node (count == 0): its children, first and first + 1 */
    uint32_t count;
} node;

/* Up to WIDTH children's boxes, axis by axis so that each axis loads as
 * lanes; a child is a leaf (count > 0: triangles order[first .. first +
 * count)) or an inner node (count == 0: wide node `first`). */
#define WIDTH 4
typedef struct wide_node {
    float lo[3][WIDTH], hi[3][WIDTH];
    uint32_t first[WIDTH], count[WIDTH];
    uint32_t used; /* children in lanes 0 .. used */
} wide_node;

typedef struct keyed {
    double key;
    size_t triangle;
} keyed; /* scratch for selecting a node's lower half */

struct sm_triangle_tree {
    node *nodes;
    size_t node_count;
    wide_node *wide; /* what queries walk; wide[0] the root */
    size_t wide_count;
    int64_t *lane_of; /* each node's lane among the wide nodes' children (WIDTH * wide
                       * node + lane), -1 for a node opened into its children */
    size_t *order;     /* triangles in leaf order */
    double *corners;   /* (face_count, 3, 3): each triangle's corners, in leaf order */
    double *vertices;  /* the tree's own copies */
    int32_t *faces;
    size_t vertex_count, face_count;
    /* For moving a few vertices (sm_triangle_tree_move_some), made on its
     * first call: each vertex's triangles (vertex_start, vertex_faces),
     * each triangle's place in leaf order and its leaf, each node's parent,
     * and scratch to collect the boxes to refit. */
    size_t *vertex_start, *slot_of, *leaf_of, *parent, *stale;
    int32_t *vertex_faces;
    unsigned char *is_stale;
};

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

/* x as a float no larger (float_below), or no smaller (float_above), than
 * x; beyond a float's range, its largest value or an infinity. */
static float float_below(double x)
{
    if (x >= FLT_MAX)
        return FLT_MAX;
    if (x < -FLT_MAX)
        return -INFINITY;
    float f = (float)x;
    return (double)f > x ? nextafterf(f, -INFINITY) : f;
}

static float float_above(double x)
{
    if (x <= -FLT_MAX)
        return -FLT_MAX;
    if (x > FLT_MAX)
        return INFINITY;
    float f = (float)x;
    return (double)f < x ? nextafterf(f, INFINITY) : f;
}

/* The corners of the triangle at leaf-order place `slot`, from the vertices. */
static void copy_corners(sm_triangle_tree *t, size_t slot)
{
    const int32_t *tri = t->faces + 3 * t->order[slot];
    for (int c = 0; c < 3; c++)
        memcpy(t->corners + 9 * slot + 3 * c, t->vertices + 3 * (size_t)tri[c],
               3 * sizeof *t->corners);
}

/* The box of a leaf's triangles, or of an inner node's two children. */
static void bound(node *n, const sm_triangle_tree *t)
{
    if (n->count == 0) {
        const node *l = &t->nodes[n->first], *r = &t->nodes[n->first + 1];
        for (int d = 0; d < 3; d++) {
            n->lo[d] = l->lo[d] < r->lo[d] ? l->lo[d] : r->lo[d];
            n->hi[d] = l->hi[d] > r->hi[d] ? l->hi[d] : r->hi[d];
        }
        return;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = n->first; k < (size_t)n->first + n->count; k++)
        for (int c = 0; c < 3; c++) {
            const double *p = t->corners + 9 * k + 3 * c;
            for (int d = 0; d < 3; d++) {
                lo[d] = smaller(lo[d], p[d]);
                hi[d] = larger(hi[d], p[d]);
            }
        }
    for (int d = 0; d < 3; d++) {
        n->lo[d] = float_below(lo[d]);
        n->hi[d] = float_above(hi[d]);
    }
}

/* A node's box from its triangles or children, copied to its lane. */
static void refit(sm_triangle_tree *t, size_t k)
{
    node *n = &t->nodes[k];
    bound(n, t);
    int64_t lane = t->lane_of[k];
    if (lane < 0)
        return;
    wide_node *w = &t->wide[lane / WIDTH];
    for (int d = 0; d < 3; d++) {
        w->lo[d][lane % WIDTH] = n->lo[d];
        w->hi[d][lane % WIDTH] = n->hi[d];
    }
}

/* Every box from the current vertices: children come after their parent
 * in `nodes`, so one backward pass sees children first. */
static void bound_all(sm_triangle_tree *t)
{
    for (size_t k = t->node_count; k-- > 0;)
        refit(t, k);
}

static double box_half_area(const node *n)
{
    double x = (double)n->hi[0] - n->lo[0], y = (double)n->hi[1] - n->lo[1],
           z = (double)n->hi[2] - n->lo[2];
    return x * y + y * z + z * x;
}

/* The wide node of inner node `at` and, depth first, those below it: its
 * two children, then, while fewer than WIDTH, the inner one of largest box
 * area opened into its own two (the one a query is likeliest to open).
 * Returns the wide node's index. */
static uint32_t widen(sm_triangle_tree *t, size_t at)
{
    size_t children[WIDTH] = {t->nodes[at].first, (size_t)t->nodes[at].first + 1};
    uint32_t used = 2;
    while (used < WIDTH) {
        int widest = -1;
        double area = -1.0;
        for (uint32_t i = 0; i < used; i++) {
            const node *c = &t->nodes[children[i]];
            if (c->count == 0 && box_half_area(c) > area) {
                area = box_half_area(c);
                widest = (int)i;
            }
        }
        if (widest < 0)
            break;
        size_t opened = children[widest];
        children[widest] = t->nodes[opened].first;
        children[used++] = (size_t)t->nodes[opened].first + 1;
    }
    uint32_t w = (uint32_t)t->wide_count++;
    memset(&t->wide[w], 0, sizeof t->wide[w]); /* the unused lanes are read, not used */
    t->wide[w].used = used;
    for (uint32_t i = 0; i < used; i++) {
        const node *c = &t->nodes[children[i]];
        t->lane_of[children[i]] = (int64_t)WIDTH * w + i;
        for (int d = 0; d < 3; d++) {
            t->wide[w].lo[d][i] = c->lo[d];
            t->wide[w].hi[d][i] = c->hi[d];
        }
        t->wide[w].count[i] = c->count;
        t->wide[w].first[i] = c->count ? c->first : widen(t, children[i]);
    }
    return w;
}

/* The wide nodes over the binary tree, its boxes made: a root that is a
 * leaf is the one child of a wide root. */
static void widen_all(sm_triangle_tree *t)
{
    t->wide_count = 0;
    if (t->nodes[0].count == 0) {
        widen(t, 0);
        return;
    }
    wide_node *root = &t->wide[t->wide_count++];
    memset(root, 0, sizeof *root);
    root->used = 1;
    root->first[0] = t->nodes[0].first;
    root->count[0] = t->nodes[0].count;
    t->lane_of[0] = 0;
    for (int d = 0; d < 3; d++) {
        root->lo[d][0] = t->nodes[0].lo[d];
        root->hi[d][0] = t->nodes[0].hi[d];
    }
}

/* What the build reads of each triangle, 9 doubles: its centre, then its
 * box's low and high corners. */
#define CENTRE(shapes, f) ((shapes) + 9 * (f))
#define BOX_LO(shapes, f) ((shapes) + 9 * (f) + 3)
#define BOX_HI(shapes, f) ((shapes) + 9 * (f) + 6)

/* The surface area heuristic: of splitting triangles order[first ..
 * first + count) into two boxes, the split whose sum over both sides of
 * triangles times the box's area is least is queried fastest (a query
 * opens a box about as often as its area says). The centres' range
 * lo .. hi along `axis` (their longest: cutting along all three opened
 * 6 % fewer boxes a query, at twice the build's cost)
 * is cut into BINS; returns how many triangles went to the low side,
 * reordered there, or 0 where no cut parts them (all centres in one bin). */
#define BINS 12

typedef struct bin {
    double lo[3], hi[3];
    size_t count;
} bin;

static void bin_clear(bin *b)
{
    for (int d = 0; d < 3; d++) {
        b->lo[d] = INFINITY;
        b->hi[d] = -INFINITY;
    }
    b->count = 0;
}

static void bin_take(bin *into, const bin *b)
{
    for (int d = 0; d < 3; d++) {
        into->lo[d] = smaller(into->lo[d], b->lo[d]);
        into->hi[d] = larger(into->hi[d], b->hi[d]);
    }
    into->count += b->count;
}

static double half_area(const bin *b)
{
    double x = b->hi[0] - b->lo[0], y = b->hi[1] - b->lo[1], z = b->hi[2] - b->lo[2];
    return x * y + y * z + z * x;
}

/* The bin of a centre's coordinate c, the cast to int defined whatever
 * the product (NaN or huge, from a range of huge coordinates). */
static int bin_of(double c, double lo, double scale)
{
    double at = (c - lo) * scale;
    return at >= 0.0 ? (at < BINS ? (int)at : BINS - 1) : 0;
}

static size_t surface_area_split(sm_triangle_tree *t, size_t first, size_t count,
                                 const double *shapes, int axis, double lo, double hi,
                                 keyed *scratch)
{
    double scale = BINS / (hi - lo), best_cost = INFINITY;
    if (!(hi > lo) || !isfinite(scale) || !(scale > 0.0))
        return 0; /* one point, or a range too small or too large to cut */
    int best_cut = 0;
    bin bins[BINS], above[BINS];
    for (int b = 0; b < BINS; b++)
        bin_clear(&bins[b]);
    for (size_t k = first; k < first + count; k++) {
        size_t f = t->order[k];
        bin *b = &bins[bin_of(CENTRE(shapes, f)[axis], lo, scale)];
        b->count++;
        for (int d = 0; d < 3; d++) {
            b->lo[d] = smaller(b->lo[d], BOX_LO(shapes, f)[d]);
            b->hi[d] = larger(b->hi[d], BOX_HI(shapes, f)[d]);
        }
    }
    bin_clear(&above[BINS - 1]);
    bin_take(&above[BINS - 1], &bins[BINS - 1]);
    for (int b = BINS - 2; b > 0; b--) {
        above[b] = above[b + 1];
        bin_take(&above[b], &bins[b]);
    }
    bin below;
    bin_clear(&below);
    for (int cut = 1; cut < BINS; cut++) { /* bins [0, cut) below, [cut, BINS) above */
        bin_take(&below, &bins[cut - 1]);
        if (below.count == 0 || above[cut].count == 0)
            continue;
        double cost = (double)below.count * half_area(&below) +
                      (double)above[cut].count * half_area(&above[cut]);
        if (cost < best_cost) {
            best_cost = cost;
            best_cut = cut;
        }
    }
    if (best_cut == 0)
        return 0;
    /* a stable partition through the scratch: the low side first */
    size_t low = 0, high = count;
    for (size_t k = first; k < first + count; k++) {
        size_t f = t->order[k];
        if (bin_of(CENTRE(shapes, f)[axis], lo, scale) < best_cut)
            scratch[low++].triangle = f;
        else
            scratch[--high].triangle = f;
    }
    for (size_t k = 0; k < low; k++)
        t->order[first + k] = scratch[k].triangle;
    for (size_t k = low; k < count; k++) /* the high side was filled from the end */
        t->order[first + k] = scratch[count - 1 - (k - low)].triangle;
    return low;
}

/* Splits node `at` by the surface area heuristic, or at the median of its
 * triangles' centres along their longest extent where no cut parts them,
 * until leaves are small or MAX_DEPTH is reached. Boxes are left to
 * bound_all. */
static void split(sm_triangle_tree *t, size_t at, const double *shapes, keyed *scratch,
                  int depth)
{
    node *n = &t->nodes[at];
    if (n->count <= LEAF_SIZE || depth >= MAX_DEPTH)
        return;
    size_t first = n->first, count = n->count;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t k = first; k < first + count; k++)
        for (int d = 0; d < 3; d++) {
            lo[d] = smaller(lo[d], CENTRE(shapes, t->order[k])[d]);
            hi[d] = larger(hi[d], CENTRE(shapes, t->order[k])[d]);
        }
    int axis = 0;
    for (int d = 1; d < 3; d++)
        if (hi[d] - lo[d] > hi[axis] - lo[axis])
            axis = d;
    size_t half = surface_area_split(t, first, count, shapes, axis, lo[axis], hi[axis], scratch);
    if (half == 0) {
        half = count / 2;
        for (size_t k = 0; k < count; k++) {
            scratch[k].key = CENTRE(shapes, t->order[first + k])[axis];
            scratch[k].triangle = t->order[first + k];
        }
        select_lowest(scratch, count, half);
        for (size_t k = 0; k < count; k++)
            t->order[first + k] = scratch[k].triangle;
    }
    size_t left = t->node_count;
    t->node_count += 2;
    t->nodes[left] = (node){.first = (uint32_t)first, .count = (uint32_t)half};
    t->nodes[left + 1] = (node){.first = (uint32_t)(first + half), .count = (uint32_t)(count - half)};
    n->count = 0;
    n->first = (uint32_t)left;
    split(t, left, shapes, scratch, depth + 1);
    split(t, left + 1, shapes, scratch, depth + 1);
}

#define DOT(x, y) ((x)[0] * (y)[0] + (x)[1] * (y)[1] + (x)[2] * (y)[2])

/* Squared distance from p to segment (a, b), the closest point in out; a
 * zero-length segment is its point. */
static double closest_on_segment(double out[3], const double p[3], const double a[3],
                                 const double b[3])
{
    double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double length2 = DOT(ab, ab), s = length2 > 0 ? DOT(ab, ap) / length2 : 0.0;
    s = s < 0 ? 0 : (s > 1 ? 1 : s);
    double gap = 0.0;
    for (int d = 0; d < 3; d++) {
        out[d] = a[d] + s * ab[d];
        gap += (p[d] - out[d]) * (p[d] - out[d]);
    }
    return gap;
}

/* Closest point to p on triangle (a, b, c) (Ericson, Real-Time Collision
 * Detection, 5.1.5). A triangle without area (its corners on one line or
 * point; fuzzing found them, and xparam passes such answers back as hints)
 * is its three edges: Ericson's ratios would divide zero by zero there. */
static void closest_on_triangle(double out[3], const double p[3], const double a[3],
                                const double b[3], const double c[3])
{
    double ab[3], ac[3], ap[3];
    for (int d = 0; d < 3; d++) {
        ab[d] = b[d] - a[d];
        ac[d] = c[d] - a[d];
        ap[d] = p[d] - a[d];
    }
    double normal[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2],
                        ab[0] * ac[1] - ab[1] * ac[0]};
    if (!(DOT(normal, normal) > 1e-24 * DOT(ab, ab) * DOT(ac, ac))) {
        double candidate[3], best = closest_on_segment(out, p, a, b);
        const double *ends[2][2] = {{b, c}, {c, a}};
        for (int e = 0; e < 2; e++) {
            double gap = closest_on_segment(candidate, p, ends[e][0], ends[e][1]);
            if (gap < best) {
                best = gap;
                memcpy(out, candidate, sizeof candidate);
            }
        }
        return;
    }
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
}
#undef DOT

/* The squared distances from p to a wide node's children's boxes, the
 * same operations in the same order as one box at a time: two lanes at a
 * time with SSE2, which every x86-64 has (GCC's generic vectors compared
 * and selected lane by lane there: queries 1.46 -> 1.73 us, slower than
 * one box at a time). MAXPD is `larger`: the first operand where it is
 * greater, else the second. */
static void box_distances2(double out[WIDTH], const wide_node *n, const double p[3])
{
#ifdef __SSE2__
    __m128d total_low = _mm_setzero_pd(), total_high = _mm_setzero_pd();
    for (int d = 0; d < 3; d++) {
        __m128 lo = _mm_loadu_ps(n->lo[d]), hi = _mm_loadu_ps(n->hi[d]);
        __m128d at = _mm_set1_pd(p[d]), zero = _mm_setzero_pd();
        __m128d lo_low = _mm_cvtps_pd(lo), lo_high = _mm_cvtps_pd(_mm_movehl_ps(lo, lo));
        __m128d hi_low = _mm_cvtps_pd(hi), hi_high = _mm_cvtps_pd(_mm_movehl_ps(hi, hi));
        __m128d gap_low = _mm_max_pd(_mm_max_pd(_mm_sub_pd(lo_low, at), _mm_sub_pd(at, hi_low)),
                                     zero);
        __m128d gap_high = _mm_max_pd(
            _mm_max_pd(_mm_sub_pd(lo_high, at), _mm_sub_pd(at, hi_high)), zero);
        total_low = _mm_add_pd(total_low, _mm_mul_pd(gap_low, gap_low));
        total_high = _mm_add_pd(total_high, _mm_mul_pd(gap_high, gap_high));
    }
    _mm_storeu_pd(out, total_low);
    _mm_storeu_pd(out + 2, total_high);
#else
    for (int k = 0; k < WIDTH; k++)
        out[k] = 0.0;
    for (int d = 0; d < 3; d++)
        for (int k = 0; k < WIDTH; k++) {
            double gap = larger(larger(n->lo[d][k] - p[d], p[d] - n->hi[d][k]), 0.0);
            out[k] += gap * gap;
        }
#endif
}

void sm_triangle_tree_free(sm_triangle_tree *t)
{
    if (!t)
        return;
    free(t->nodes);
    free(t->wide);
    free(t->lane_of);
    free(t->order);
    free(t->corners);
    free(t->vertices);
    free(t->faces);
    free(t->vertex_start);
    free(t->slot_of);
    free(t->leaf_of);
    free(t->parent);
    free(t->stale);
    free(t->vertex_faces);
    free(t->is_stale);
    free(t);
}

sm_status sm_triangle_tree_build(sm_triangle_tree **out, const double *vertices,
                                 size_t vertex_count, const int32_t *faces, size_t face_count)
{
    if (vertex_count == 0 || face_count == 0 || face_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    sm_status status;
    if ((status = sm_check_finite(vertices, vertex_count * 3, NULL)) != SM_OK ||
        (status = sm_check_face_indices(faces, face_count, vertex_count, NULL)) != SM_OK)
        return status;
    sm_triangle_tree *t = calloc(1, sizeof *t);
    double *shapes = malloc(9 * face_count * sizeof *shapes);
    keyed *scratch = malloc(face_count * sizeof *scratch);
    if (t) {
        t->nodes = malloc(2 * face_count * sizeof *t->nodes);
        t->order = malloc(face_count * sizeof *t->order);
        t->corners = malloc(9 * face_count * sizeof *t->corners);
        t->vertices = malloc(3 * vertex_count * sizeof *t->vertices);
        t->faces = malloc(3 * face_count * sizeof *t->faces);
    }
    if (!t || !shapes || !scratch || !t->nodes || !t->order || !t->corners || !t->vertices ||
        !t->faces) {
        sm_triangle_tree_free(t);
        free(shapes);
        free(scratch);
        return SM_ERR_NO_MEMORY;
    }
    memcpy(t->vertices, vertices, 3 * vertex_count * sizeof *vertices);
    memcpy(t->faces, faces, 3 * face_count * sizeof *faces);
    t->vertex_count = vertex_count;
    t->face_count = face_count;
    for (size_t k = 0; k < face_count; k++) {
        t->order[k] = k;
        for (int d = 0; d < 3; d++) {
            double a = vertices[3 * (size_t)faces[3 * k] + d];
            double b = vertices[3 * (size_t)faces[3 * k + 1] + d];
            double c = vertices[3 * (size_t)faces[3 * k + 2] + d];
            CENTRE(shapes, k)[d] = (a + b + c) / 3.0;
            BOX_LO(shapes, k)[d] = smaller(smaller(a, b), c);
            BOX_HI(shapes, k)[d] = larger(larger(a, b), c);
        }
    }
    t->nodes[0] = (node){.first = 0, .count = (uint32_t)face_count};
    t->node_count = 1;
    split(t, 0, shapes, scratch, 0);
    free(shapes);
    free(scratch);
    /* a wide node opens at least one inner node of its own, and there are
     * (node_count - 1) / 2 of them */
    t->wide = malloc((t->node_count / 2 + 1) * sizeof *t->wide);
    t->lane_of = malloc(t->node_count * sizeof *t->lane_of);
    if (!t->wide || !t->lane_of) {
        sm_triangle_tree_free(t);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t k = 0; k < face_count; k++)
        copy_corners(t, k);
    for (size_t k = 0; k < t->node_count; k++)
        t->lane_of[k] = -1;
    bound_all(t);
    widen_all(t);
    *out = t;
    return SM_OK;
}

size_t sm_triangle_tree_vertex_count(const sm_triangle_tree *t) { return t->vertex_count; }

sm_status sm_triangle_tree_move(sm_triangle_tree *t, const double *vertices)
{
    sm_status status = sm_check_finite(vertices, t->vertex_count * 3, NULL);
    if (status != SM_OK)
        return status;
    memcpy(t->vertices, vertices, 3 * t->vertex_count * sizeof *vertices);
    for (size_t k = 0; k < t->face_count; k++)
        copy_corners(t, k);
    bound_all(t);
    return SM_OK;
}

/* The maps sm_triangle_tree_move_some needs, once. */
static sm_status make_move_maps(sm_triangle_tree *t)
{
    if (t->vertex_start)
        return SM_OK;
    size_t *start = calloc(t->vertex_count + 1, sizeof *start);
    size_t *slot_of = malloc(t->face_count * sizeof *slot_of);
    size_t *leaf_of = malloc(t->face_count * sizeof *leaf_of);
    size_t *parent = malloc(t->node_count * sizeof *parent);
    size_t *stale = malloc(t->node_count * sizeof *stale);
    int32_t *around = malloc(3 * t->face_count * sizeof *around);
    unsigned char *is_stale = calloc(t->node_count, 1);
    if (!start || !slot_of || !leaf_of || !parent || !stale || !around || !is_stale) {
        free(start);
        free(slot_of);
        free(leaf_of);
        free(parent);
        free(stale);
        free(around);
        free(is_stale);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t e = 0; e < 3 * t->face_count; e++)
        start[(size_t)t->faces[e] + 1]++;
    for (size_t v = 0; v < t->vertex_count; v++)
        start[v + 1] += start[v];
    /* each start is the cursor of its vertex's list, so it ends at the
     * next one's start: shifted back by one after */
    for (size_t e = 0; e < 3 * t->face_count; e++)
        around[start[(size_t)t->faces[e]]++] = (int32_t)(e / 3);
    for (size_t v = t->vertex_count; v > 0; v--)
        start[v] = start[v - 1];
    start[0] = 0;
    parent[0] = 0;
    for (size_t k = 0; k < t->node_count; k++) {
        const node *n = &t->nodes[k];
        if (n->count == 0) {
            parent[n->first] = parent[n->first + 1] = k;
            continue;
        }
        for (size_t i = n->first; i < (size_t)n->first + n->count; i++) {
            slot_of[t->order[i]] = i;
            leaf_of[t->order[i]] = k;
        }
    }
    t->vertex_start = start;
    t->slot_of = slot_of;
    t->leaf_of = leaf_of;
    t->parent = parent;
    t->stale = stale;
    t->vertex_faces = around;
    t->is_stale = is_stale;
    return SM_OK;
}

/* Stale nodes fewer than 1 / STALE_SORTED of all are sorted, more are found
 * by a pass over every node. */
#define STALE_SORTED 16

static int later_node(const void *x, const void *y)
{
    size_t a = *(const size_t *)x, b = *(const size_t *)y;
    return a < b ? 1 : a > b ? -1 : 0;
}

sm_status sm_triangle_tree_move_some(sm_triangle_tree *t, const int32_t *ids,
                                     const double *positions, size_t count)
{
    sm_status status;
    if ((status = sm_check_finite(positions, 3 * count, NULL)) != SM_OK)
        return status;
    if ((status = sm_check_indices(ids, count, t->vertex_count, NULL)) != SM_OK)
        return status;
    if ((status = make_move_maps(t)) != SM_OK)
        return status;
    /* the leaves holding the moved vertices' triangles, then their
     * ancestors (the list grows as it is read) */
    size_t stale_count = 0;
    for (size_t k = 0; k < count; k++) {
        size_t v = (size_t)ids[k];
        memcpy(t->vertices + 3 * v, positions + 3 * k, 3 * sizeof *positions);
        for (size_t i = t->vertex_start[v]; i < t->vertex_start[v + 1]; i++) {
            copy_corners(t, t->slot_of[t->vertex_faces[i]]);
            size_t leaf = t->leaf_of[t->vertex_faces[i]];
            if (!t->is_stale[leaf]) {
                t->is_stale[leaf] = 1;
                t->stale[stale_count++] = leaf;
            }
        }
    }
    for (size_t i = 0; i < stale_count; i++) {
        size_t up = t->parent[t->stale[i]];
        if (t->stale[i] != 0 && !t->is_stale[up]) {
            t->is_stale[up] = 1;
            t->stale[stale_count++] = up;
        }
    }
    /* Children come after their parent in `nodes`: refitted last first, the
     * few sorted, the many found by one pass down all the nodes (the
     * unfolding's moves of thousands of vertices of the 135k-vertex horse,
     * where the sort took 0.13 s). Either way in the same order. */
    if (stale_count * STALE_SORTED < t->node_count) {
        qsort(t->stale, stale_count, sizeof *t->stale, later_node);
        for (size_t i = 0; i < stale_count; i++) {
            refit(t, t->stale[i]);
            t->is_stale[t->stale[i]] = 0;
        }
    } else {
        for (size_t k = t->node_count; k-- > 0;)
            if (t->is_stale[k]) {
                refit(t, k);
                t->is_stale[k] = 0;
            }
    }
    return SM_OK;
}

/* The squared distance from p to the triangle with these corners (3, 3),
 * its closest point in `out`. */
static double triangle_distance2(double out[3], const double *corners, const double p[3])
{
    closest_on_triangle(out, p, corners, corners + 3, corners + 6);
    return (out[0] - p[0]) * (out[0] - p[0]) + (out[1] - p[1]) * (out[1] - p[1]) +
           (out[2] - p[2]) * (out[2] - p[2]);
}

/* A hinted face's corners, from the vertices (the hint is a face, not a
 * place in leaf order). */
static double face_distance2(double out[3], const sm_triangle_tree *t, size_t f,
                             const double p[3])
{
    const int32_t *tri = t->faces + 3 * f;
    double corners[9];
    for (int c = 0; c < 3; c++)
        memcpy(corners + 3 * c, t->vertices + 3 * (size_t)tri[c], sizeof corners / 3);
    return triangle_distance2(out, corners, p);
}

/* Whether a query whose hinted face f is at squared distance d2, its
 * closest point `on` that face, has its answer there without a search: the
 * query lies on the face (within SM_ON_SURFACE of its extent) and well
 * inside it (sm_well_inside). Only a surface passing that near itself could
 * have another face as near. The unfolding asks where points it placed on
 * the target's faces, and on its disks' triangles in their plane, lie: most
 * already lie on their hinted face. */
static int settled_by_hint(const sm_triangle_tree *t, size_t f, const double on[3], double d2)
{
    const int32_t *tri = t->faces + 3 * f;
    const double *a = t->vertices + 3 * (size_t)tri[0], *b = t->vertices + 3 * (size_t)tri[1],
                 *c = t->vertices + 3 * (size_t)tri[2];
    double extent = sm_extent(a, b, c), reach = SM_ON_SURFACE * extent;
    return d2 <= reach * reach && sm_well_inside(on, a, b, c, extent);
}

sm_status sm_triangle_tree_closest(const sm_triangle_tree *t, double *points, int32_t *face_of,
                                   double *distance, const double *queries, size_t query_count,
                                   const int32_t *hints)
{
    sm_status status = sm_check_finite(queries, query_count * 3, NULL);
    if (status != SM_OK)
        return status;
    ptrdiff_t n = (ptrdiff_t)query_count;
/* A query visits some 256 boxes and triangles of a tree of thousands. */
#pragma omp parallel for schedule(dynamic, 64) if (256.0 * (double)n >= SM_PARALLEL_WORK)
    for (ptrdiff_t q = 0; q < n; q++) {
        const double *p = queries + 3 * q;
        double best = INFINITY, best_point[3] = {0, 0, 0};
        int32_t best_face = -1;
        /* A hinted triangle (the answer of a nearby query) starts the
         * search with a tight bound, so most boxes are pruned at once. */
        size_t top = 0;
        if (hints && hints[q] >= 0 && (size_t)hints[q] < t->face_count) {
            best = face_distance2(best_point, t, (size_t)hints[q], p);
            best_face = hints[q];
            if (settled_by_hint(t, (size_t)hints[q], best_point, best))
                goto found;
        }
        /* The answer is the least (distance, face index) over all faces:
         * boxes are pruned only when strictly farther, and a tie goes to the
         * lower face. So it does not depend on the hint or the order of the
         * search (but for settled_by_hint's surface passing within 1e-12 of
         * itself): a hinted query answers as an unhinted one does. */
        /* Each pending child (WIDTH * wide node + lane) keeps its box's
         * distance, found once when its parent was opened; a child is opened
         * only while that distance is within the best found so far. A wide
         * node's children within it are pushed farthest first, so the
         * nearest is opened next. */
        size_t stack[WIDTH * (MAX_DEPTH + 2)];
        double stack_distance[WIDTH * (MAX_DEPTH + 2)];
        size_t open = 0; /* the wide node to open, or SIZE_MAX to take from the stack */
        for (;;) {
            if (open != SIZE_MAX) {
                const wide_node *n = &t->wide[open];
                double d[WIDTH];
                box_distances2(d, n, p);
                size_t pushed = top;
                for (uint32_t k = 0; k < n->used; k++) {
                    if (!(d[k] <= best))
                        continue;
                    size_t at = top++; /* sorted in, farthest lowest */
                    while (at > pushed && stack_distance[at - 1] < d[k]) {
                        stack[at] = stack[at - 1];
                        stack_distance[at] = stack_distance[at - 1];
                        at--;
                    }
                    stack[at] = WIDTH * open + k;
                    stack_distance[at] = d[k];
                }
                open = SIZE_MAX;
            }
            if (!top)
                break;
            top--;
            if (stack_distance[top] > best)
                continue;
            const wide_node *n = &t->wide[stack[top] / WIDTH];
            size_t lane = stack[top] % WIDTH;
            if (n->count[lane] == 0) {
                open = n->first[lane];
                continue;
            }
            for (size_t k = n->first[lane]; k < (size_t)n->first[lane] + n->count[lane]; k++) {
                double c[3], d2 = triangle_distance2(c, t->corners + 9 * k, p);
                if (d2 < best || (d2 == best && (int32_t)t->order[k] < best_face)) {
                    best = d2;
                    best_face = (int32_t)t->order[k];
                    memcpy(best_point, c, sizeof best_point);
                }
            }
        }
    found:
        memcpy(points + 3 * q, best_point, sizeof best_point);
        face_of[q] = best_face;
        distance[q] = sqrt(best);
    }
    return SM_OK;
}

sm_status sm_closest_points(double *points, int32_t *face_of, double *distance,
                            const double *vertices, size_t vertex_count, const int32_t *faces,
                            size_t face_count, const double *queries, size_t query_count)
{
    sm_triangle_tree *t = NULL;
    sm_status status = sm_triangle_tree_build(&t, vertices, vertex_count, faces, face_count);
    if (status != SM_OK)
        return status;
    status = sm_triangle_tree_closest(t, points, face_of, distance, queries, query_count, NULL);
    sm_triangle_tree_free(t);
    return status;
}
