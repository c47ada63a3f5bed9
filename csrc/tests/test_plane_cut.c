/* Plane cross-sections: a closed loop round an octahedron, an open chain
 * where a face is missing, t on the edges, and the error paths. */
#include "check.h"

/* +x, -x, +y, -y, +z, -z; faces counter-clockwise seen from outside. */
static const int32_t octahedron[] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                     2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};

int main(void)
{
    /* Signed distances to the plane z = -0.25: the four equator vertices and
     * +z above it, -z 0.75 below, so each edge (k, 5) from the equator to -z
     * is cut at t = d_k / (d_k - d_5) = 1/4. */
    const double distance[] = {0.25, 0.25, 0.25, 0.25, 1.25, -0.75};
    int32_t edges[4 * 8], ends[8], closed[8];
    double t[2 * 8];
    size_t points = 0, chains = 0;
    CHECK(sm_plane_sections(edges, t, ends, closed, &points, &chains, distance, 6, octahedron,
                            8) == SM_OK);
    CHECK(points == 4 && chains == 1 && ends[0] == 4 && closed[0]);
    int seen[4] = {0};
    for (size_t k = 0; k < points; k++) {
        CHECK(edges[2 * k + 1] == 5 && edges[2 * k] >= 0 && edges[2 * k] < 4);
        CHECK_CLOSE(t[k], 0.25, 1e-15);
        seen[edges[2 * k]]++;
    }
    CHECK(seen[0] == 1 && seen[1] == 1 && seen[2] == 1 && seen[3] == 1);

    /* Without the face (0, 3, 5) the loop opens: one chain of the same four
     * points, from one end of the gap (edge 0-5 or 3-5) to the other. */
    CHECK(sm_plane_sections(edges, t, ends, closed, &points, &chains, distance, 6, octahedron,
                            7) == SM_OK);
    CHECK(points == 4 && chains == 1 && !closed[0]);
    CHECK((edges[0] == 0 && edges[6] == 3) || (edges[0] == 3 && edges[6] == 0));

    /* A plane missing the mesh cuts nothing. */
    const double above[] = {1, 1, 1, 1, 1, 1};
    CHECK(sm_plane_sections(edges, t, ends, closed, &points, &chains, above, 6, octahedron,
                            8) == SM_OK);
    CHECK(points == 0 && chains == 0);

    const int32_t out_of_range[] = {0, 2, 6};
    CHECK(sm_plane_sections(edges, t, ends, closed, &points, &chains, distance, 6, out_of_range,
                            1) == SM_ERR_INDEX_OUT_OF_RANGE);
    const double not_finite[] = {0.25, NAN, 0.25, 0.25, 1.25, -0.75};
    CHECK(sm_plane_sections(edges, t, ends, closed, &points, &chains, not_finite, 6, octahedron,
                            8) == SM_ERR_NOT_FINITE);
    CHECK(sm_plane_sections(edges, t, ends, closed, &points, &chains, distance, 0, octahedron,
                            0) == SM_ERR_BAD_COUNT);
    return check_report("test_plane_cut");
}
