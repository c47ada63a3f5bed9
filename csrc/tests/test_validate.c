/* Validation of finiteness, face indices and closed surfaces. */
#include <string.h>

#include "check.h"

int main(void)
{
    double values[4] = {0.0, 1.0, NAN, 2.0};
    size_t bad = 99;
    CHECK(sm_check_finite(values, 2, &bad) == SM_OK);
    CHECK(sm_check_finite(values, 4, &bad) == SM_ERR_NOT_FINITE && bad == 2);
    values[2] = INFINITY;
    CHECK(sm_check_finite(values, 4, NULL) == SM_ERR_NOT_FINITE);

    int32_t faces[24];
    memcpy(faces, octahedron_faces, sizeof faces);
    CHECK(sm_check_triangles(faces, 8, 6, NULL) == SM_OK);
    CHECK(sm_check_closed_surface(faces, 8, NULL) == SM_OK);
    CHECK(sm_check_triangles(faces, 8, 5, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 4);
    faces[4] = -1;
    CHECK(sm_check_triangles(faces, 8, 6, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 1);
    faces[4] = faces[3];
    CHECK(sm_check_triangles(faces, 8, 6, &bad) == SM_ERR_DEGENERATE_FACE && bad == 1);

    /* Dropping a face opens the surface; flipping one breaks orientation. */
    memcpy(faces, octahedron_faces, sizeof faces);
    CHECK(sm_check_closed_surface(faces, 7, NULL) == SM_ERR_OPEN_SURFACE);
    int32_t t = faces[0];
    faces[0] = faces[1];
    faces[1] = t;
    CHECK(sm_check_closed_surface(faces, 8, &bad) == SM_ERR_INCONSISTENT_ORIENTATION);
    CHECK(sm_check_closed_surface(faces, 0, NULL) == SM_ERR_BAD_COUNT);

    /* A face repeated makes its edges shared by three faces. */
    int32_t doubled[27];
    memcpy(doubled, octahedron_faces, sizeof octahedron_faces);
    memcpy(doubled + 24, octahedron_faces, 3 * sizeof(int32_t));
    CHECK(sm_check_closed_surface(doubled, 9, NULL) == SM_ERR_OPEN_SURFACE);

    int32_t rows[2] = {0, 3}, cols[2] = {0, 1};
    double vals[2] = {1.0, 2.0};
    sm_triplets m = {3, 3, 2, rows, cols, vals};
    CHECK(sm_check_triplets(&m, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 1);
    rows[1] = 2;
    CHECK(sm_check_triplets(&m, NULL) == SM_OK);
    vals[0] = NAN;
    CHECK(sm_check_triplets(&m, &bad) == SM_ERR_NOT_FINITE && bad == 0);
    m.row_count = 0;
    CHECK(sm_check_triplets(&m, NULL) == SM_ERR_BAD_COUNT);

    for (int s = 0; s < SM_STATUS_COUNT; s++)
        CHECK(strcmp(sm_status_message((sm_status)s), "unknown status") != 0);
    return check_report("test_validate");
}
