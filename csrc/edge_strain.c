/* The edges of a mesh sequence that stretch or shrink past given bounds, and
 * each frame's total edge length (its size): what the stretch guard reads
 * of every frame, over edges x frames (some 1.4 million pairs for a
 * 10k-vertex mesh and 48 frames), which in numpy took several passes over
 * arrays of that size. And every edge's length in every frame, for the
 * stretch the commands print. */
#include <math.h>

#include "seqmorph.h"

static sm_status check_edges(size_t vertex_count, size_t frame_count, const int32_t *edges,
                             size_t edge_count)
{
    if (vertex_count == 0 || frame_count == 0 || edge_count > INT32_MAX ||
        frame_count > INT32_MAX || vertex_count > SIZE_MAX / (3 * frame_count))
        return SM_ERR_BAD_COUNT;
    if (sm_check_indices(edges, 2 * edge_count, vertex_count, NULL) != SM_OK)
        return SM_ERR_INDEX_OUT_OF_RANGE;
    return SM_OK;
}

/* The squared length in frame f of the edge between the vertices whose
 * frames start at a and b. */
static inline double edge_square(const double *a, const double *b, size_t f)
{
    const double dx = b[3 * f] - a[3 * f], dy = b[3 * f + 1] - a[3 * f + 1],
                 dz = b[3 * f + 2] - a[3 * f + 2];
    return dx * dx + dy * dy + dz * dz;
}

sm_status sm_edge_length_totals(const double *positions, size_t vertex_count, size_t frame_count,
                                const int32_t *edges, size_t edge_count, double *totals)
{
    sm_status status = check_edges(vertex_count, frame_count, edges, edge_count);
    if (status != SM_OK)
        return status;
    const size_t row = 3 * frame_count;
    for (size_t f = 0; f < frame_count; f++)
        totals[f] = 0.0;
    for (size_t e = 0; e < edge_count; e++) {
        const double *a = positions + (size_t)edges[2 * e] * row;
        const double *b = positions + (size_t)edges[2 * e + 1] * row;
        for (size_t f = 0; f < frame_count; f++)
            totals[f] += sqrt(edge_square(a, b, f));
    }
    return SM_OK;
}

sm_status sm_edge_lengths(const double *positions, size_t vertex_count, size_t frame_count,
                          const int32_t *edges, size_t edge_count, double *lengths)
{
    sm_status status = check_edges(vertex_count, frame_count, edges, edge_count);
    if (status != SM_OK)
        return status;
    const size_t row = 3 * frame_count;
    for (size_t e = 0; e < edge_count; e++) {
        const double *a = positions + (size_t)edges[2 * e] * row;
        const double *b = positions + (size_t)edges[2 * e + 1] * row;
        for (size_t f = 0; f < frame_count; f++)
            lengths[e * frame_count + f] = sqrt(edge_square(a, b, f));
    }
    return SM_OK;
}

sm_status sm_edges_beyond(const double *positions, size_t vertex_count, size_t frame_count,
                          const int32_t *edges, size_t edge_count, const double *rest_squares,
                          const double *low, const double *high, size_t capacity,
                          int32_t *out_edges, int32_t *out_frames, size_t *found)
{
    *found = 0;
    sm_status status = check_edges(vertex_count, frame_count, edges, edge_count);
    if (status == SM_OK)
        status = sm_check_finite(rest_squares, edge_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(low, frame_count, NULL);
    if (status == SM_OK)
        status = sm_check_finite(high, frame_count, NULL);
    if (status != SM_OK)
        return status;
    /* One thread: the loop streams each edge's two rows of frames once and is
     * bound by memory (8 ms for 30,000 edges x 48 frames, bench_kernels.py:
     * numpy's passes 5.7x that), and its pairs come out in order without a
     * second pass. */
    const size_t row = 3 * frame_count;
    size_t count = 0;
    for (size_t e = 0; e < edge_count; e++) {
        const double *a = positions + (size_t)edges[2 * e] * row;
        const double *b = positions + (size_t)edges[2 * e + 1] * row;
        for (size_t f = 0; f < frame_count; f++) {
            const double square = edge_square(a, b, f);
            /* written so that NaN counts as beyond */
            if (!(square >= low[f] * rest_squares[e] && square <= high[f] * rest_squares[e])) {
                if (count < capacity) {
                    out_edges[count] = (int32_t)e;
                    out_frames[count] = (int32_t)f;
                }
                count++;
            }
        }
    }
    *found = count;
    return SM_OK;
}
