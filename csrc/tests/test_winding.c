/* Winding numbers of the octahedron: 1 inside, 0 outside, -1 when the
 * faces are turned inward; four points at a time (lanes) the same to the
 * bit as one at a time, at a vertex, on an edge and on a face too; and the
 * error paths. */
#include <string.h>

#include "check.h"

int main(void)
{
    const double points[] = {0, 0, 0, 0.2, -0.3, 0.1, 2, 0, 0, 0.4, 0.4, 0.4, 0, 0, -5};
    const double expect[] = {1, 1, 0, 0, 0};
    double w[5];
    CHECK(sm_winding_numbers(w, octahedron_vertices, 6, octahedron_faces, 8, points, 5) == SM_OK);
    for (int i = 0; i < 5; i++)
        CHECK(fabs(w[i] - expect[i]) < 1e-12);

    int32_t inward[24];
    for (int f = 0; f < 8; f++) {
        inward[3 * f] = octahedron_faces[3 * f];
        inward[3 * f + 1] = octahedron_faces[3 * f + 2];
        inward[3 * f + 2] = octahedron_faces[3 * f + 1];
    }
    CHECK(sm_winding_numbers(w, octahedron_vertices, 6, inward, 8, points, 1) == SM_OK);
    CHECK(fabs(w[0] + 1) < 1e-12);

    /* One face removed: the surface is open, the origin sees 7/8 of it. */
    CHECK(sm_winding_numbers(w, octahedron_vertices, 6, octahedron_faces, 7, points, 1) == SM_OK);
    CHECK(fabs(w[0] - 0.875) < 1e-12);

    /* Eleven points: two batches of four, then three alone; each compared
     * with a call for it alone (which takes the one-point path). */
    const double many[] = {0, 0, 0,     0.2, -0.3, 0.1, 2, 0, 0,      0.4, 0.4, 0.4,
                           1, 0, 0,     0.5, 0.5, 0,    1.0 / 3, 1.0 / 3, 1.0 / 3,
                           -0.7, 0.1, 0.05, 0, 0, -5,   0, -1, 0,     0.3, 0.3, -0.3};
    double together[11], alone;
    CHECK(sm_winding_numbers(together, octahedron_vertices, 6, octahedron_faces, 8, many, 11) ==
          SM_OK);
    for (int i = 0; i < 11; i++) {
        CHECK(sm_winding_numbers(&alone, octahedron_vertices, 6, octahedron_faces, 8,
                                 many + 3 * i, 1) == SM_OK);
        CHECK(memcmp(&alone, together + i, sizeof alone) == 0);
    }

    int32_t bad_faces[24];
    memcpy(bad_faces, octahedron_faces, sizeof bad_faces);
    bad_faces[5] = 6;
    CHECK(sm_winding_numbers(w, octahedron_vertices, 6, bad_faces, 8, points, 1) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    double nan_point[3] = {0, NAN, 0};
    CHECK(sm_winding_numbers(w, octahedron_vertices, 6, octahedron_faces, 8, nan_point, 1) ==
          SM_ERR_NOT_FINITE);
    CHECK(sm_winding_numbers(w, octahedron_vertices, 6, octahedron_faces, 0, points, 1) ==
          SM_ERR_BAD_COUNT);
    return check_report("test_winding");
}
