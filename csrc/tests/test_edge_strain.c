/* The edges beyond their bounds: on a square stretched in one frame and
 * squashed in another, every pair found in order, a short output buffer
 * still counts them all, NaN counts as beyond, bad input is refused. */
#include "check.h"

int main(void)
{
    /* 4 vertices x 2 frames x 3: frame 0 stretches x by 3, frame 1 squashes y to 0.3 */
    const double rest[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
    double positions[24];
    for (int v = 0; v < 4; v++) {
        positions[6 * v + 0] = 3 * rest[3 * v], positions[6 * v + 1] = rest[3 * v + 1];
        positions[6 * v + 3] = rest[3 * v], positions[6 * v + 4] = 0.3 * rest[3 * v + 1];
        positions[6 * v + 2] = positions[6 * v + 5] = 0.0;
    }
    const int32_t edges[8] = {0, 1, 1, 2, 2, 3, 3, 0}; /* x, y, x, y */
    const double squares[4] = {1, 1, 1, 1}, low[2] = {0.25, 0.25}, high[2] = {4, 4};
    int32_t out_edges[4], out_frames[4];
    size_t found = 99;
    CHECK(sm_edges_beyond(positions, 4, 2, edges, 4, squares, low, high, 4, out_edges,
                          out_frames, &found) == SM_OK);
    /* x edges 3x in frame 0 (9 > 4); y edges 0.3x in frame 1 (0.09 < 0.25) */
    CHECK(found == 4);
    const int32_t want_edges[4] = {0, 1, 2, 3}, want_frames[4] = {0, 1, 0, 1};
    for (int k = 0; k < 4; k++)
        CHECK(out_edges[k] == want_edges[k] && out_frames[k] == want_frames[k]);

    /* wider bounds in frame 0 only: its x edges pass */
    const double wide[2] = {16, 4};
    CHECK(sm_edges_beyond(positions, 4, 2, edges, 4, squares, low, wide, 4, out_edges,
                          out_frames, &found) == SM_OK);
    CHECK(found == 2 && out_frames[0] == 1 && out_frames[1] == 1);

    /* no room: still counted */
    CHECK(sm_edges_beyond(positions, 4, 2, edges, 4, squares, low, high, 1, out_edges,
                          out_frames, &found) == SM_OK);
    CHECK(found == 4 && out_edges[0] == 0);

    /* a NaN position is beyond */
    positions[6 * 2 + 3] = NAN; /* vertex 2, frame 1 */
    CHECK(sm_edges_beyond(positions, 4, 2, edges, 4, squares, low, wide, 4, out_edges,
                          out_frames, &found) == SM_OK);
    CHECK(found == 3 && out_edges[0] == 1 && out_edges[1] == 2 && out_edges[2] == 3);

    const int32_t past[2] = {0, 4};
    /* the totals: frame 0 has x edges 3 long, y edges 1; frame 1 x 1, y 0.3 */
    double totals[2];
    positions[6 * 2 + 3] = 1.0; /* vertex 2, frame 1 back in place */
    CHECK(sm_edge_length_totals(positions, 4, 2, edges, 4, totals) == SM_OK);
    CHECK_CLOSE(totals[0], 8.0, 1e-12);
    CHECK_CLOSE(totals[1], 2.6, 1e-12);
    CHECK(sm_edge_length_totals(positions, 4, 2, past, 1, totals) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_edge_length_totals(positions, 4, 0, edges, 4, totals) == SM_ERR_BAD_COUNT);
    /* each edge's lengths, frame by frame: they sum to the totals */
    double lengths[8];
    CHECK(sm_edge_lengths(positions, 4, 2, edges, 4, lengths) == SM_OK);
    CHECK_CLOSE(lengths[0] + lengths[2] + lengths[4] + lengths[6], totals[0], 1e-12);
    CHECK_CLOSE(lengths[1] + lengths[3] + lengths[5] + lengths[7], totals[1], 1e-12);
    CHECK(sm_edge_lengths(positions, 4, 2, past, 1, lengths) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_edge_lengths(positions, 4, 0, edges, 4, lengths) == SM_ERR_BAD_COUNT);

    /* bad input */
    const int32_t negative[2] = {-1, 0};
    const double nan_square[1] = {NAN};
    CHECK(sm_edges_beyond(positions, 4, 2, past, 1, squares, low, high, 4, out_edges,
                          out_frames, &found) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_edges_beyond(positions, 4, 2, negative, 1, squares, low, high, 4, out_edges,
                          out_frames, &found) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_edges_beyond(positions, 4, 2, edges, 1, nan_square, low, high, 4, out_edges,
                          out_frames, &found) == SM_ERR_NOT_FINITE);
    CHECK(sm_edges_beyond(positions, 0, 2, edges, 0, squares, low, high, 4, out_edges,
                          out_frames, &found) == SM_ERR_BAD_COUNT);
    CHECK(sm_edges_beyond(positions, 4, 0, edges, 4, squares, low, high, 4, out_edges,
                          out_frames, &found) == SM_ERR_BAD_COUNT);
    return check_report("test_edge_strain");
}
