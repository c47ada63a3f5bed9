/* Barycentric coordinates in 3-D and in the plane: a point inside, one
 * off the plane (its foot's coordinates), a corner, and a degenerate
 * triangle (finite); the plane answer the same bits as the 3-D one on
 * z = 0; the error paths. */
#include "check.h"

int main(void)
{
    const double flat[8] = {0, 0, 2, 0, 0, 4, 2, 4}, space[12] = {0, 0, 0, 2, 0, 0, 0, 4, 0,
                                                                  2, 4, 0};
    const int32_t corners[9] = {0, 1, 2, 0, 1, 2, 1, 3, 3};
    const double plane_points[6] = {0.5, 1.0, 2.0, 0.0, 1.0, 2.0};
    const double space_points[9] = {0.5, 1.0, 7.0, 2.0, 0.0, -3.0, 1.0, 2.0, 0.0};
    double in_plane[9], in_space[9];
    CHECK(sm_barycentric_coordinates(in_plane, plane_points, flat, 4, corners, 3, 2) == SM_OK);
    CHECK(sm_barycentric_coordinates(in_space, space_points, space, 4, corners, 3, 3) == SM_OK);
    /* (0.5, 1) in (0,0) (2,0) (0,4): 1/4 towards b, 1/4 towards c; off the
     * plane by 7 in z, the same */
    const double inside[3] = {0.5, 0.25, 0.25}, at_b[3] = {0.0, 1.0, 0.0};
    for (int k = 0; k < 3; k++) {
        CHECK_CLOSE(in_plane[k], inside[k], 1e-15);
        CHECK_CLOSE(in_space[k], inside[k], 1e-15);
        CHECK_CLOSE(in_plane[3 + k], at_b[k], 1e-15);
        CHECK_CLOSE(in_space[3 + k], at_b[k], 1e-15);
    }
    /* a triangle with a corner twice: finite, summing to 1 */
    CHECK(isfinite(in_plane[6]) && isfinite(in_plane[7]) && isfinite(in_plane[8]));
    CHECK_CLOSE(in_plane[6] + in_plane[7] + in_plane[8], 1.0, 1e-15);
    /* the first point on z = 0 in 3-D: the plane's bits */
    const double on_floor[3] = {0.5, 1.0, 0.0};
    double floor_weights[3];
    CHECK(sm_barycentric_coordinates(floor_weights, on_floor, space, 4, corners, 1, 3) == SM_OK);
    for (int k = 0; k < 3; k++)
        CHECK(floor_weights[k] == in_plane[k]);
    /* errors */
    const int32_t past_end[3] = {0, 1, 4}, negative[3] = {0, -1, 2};
    CHECK(sm_barycentric_coordinates(in_plane, plane_points, flat, 4, past_end, 1, 2) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_barycentric_coordinates(in_plane, plane_points, flat, 4, negative, 1, 2) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_barycentric_coordinates(in_plane, plane_points, flat, 4, corners, 1, 4) ==
          SM_ERR_BAD_COUNT);
    CHECK(sm_barycentric_coordinates(in_plane, plane_points, flat, 4, corners, 0, 2) == SM_OK);
    return check_report("test_barycentric");
}
