/* Validation of finiteness, face indices (in blocks) and closed surfaces. */
#include <float.h>
#include <stdint.h>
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

    /* Many values, checked by blocks: the largest and smallest finite ones
     * pass, and the first NaN or infinity is named wherever it is. */
    enum { VALUES = 5000 };
    static double many_values[VALUES];
    for (size_t i = 0; i < VALUES; i++)
        many_values[i] = i % 3 == 0 ? DBL_MAX : i % 3 == 1 ? -DBL_MIN / 4 : -0.0;
    CHECK(sm_check_finite(many_values, VALUES, &bad) == SM_OK);
    const size_t value_at[] = {0, 1023, 1024, 3333, VALUES - 1};
    const double not_finite[] = {NAN, INFINITY, -INFINITY, -NAN, INFINITY};
    for (size_t i = 0; i < sizeof value_at / sizeof value_at[0]; i++) {
        double kept = many_values[value_at[i]];
        many_values[value_at[i]] = not_finite[i];
        bad = 99;
        CHECK(sm_check_finite(many_values, VALUES, &bad) == SM_ERR_NOT_FINITE &&
              bad == value_at[i]);
        many_values[value_at[i]] = kept;
    }
    many_values[4000] = NAN;
    many_values[2000] = -INFINITY;
    CHECK(sm_check_finite(many_values, VALUES, &bad) == SM_ERR_NOT_FINITE && bad == 2000);

    int32_t faces[24];
    memcpy(faces, octahedron_faces, sizeof faces);
    CHECK(sm_check_triangles(faces, 8, 6, NULL) == SM_OK);
    CHECK(sm_check_closed_surface(faces, 8, NULL) == SM_OK);
    CHECK(sm_check_triangles(faces, 8, 5, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 4);
    faces[4] = -1;
    CHECK(sm_check_triangles(faces, 8, 6, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 1);
    faces[4] = faces[3];
    CHECK(sm_check_triangles(faces, 8, 6, &bad) == SM_ERR_DEGENERATE_FACE && bad == 1);

    /* Many faces, checked by blocks: the first face out of range is named
     * wherever it is (a later block, the last corner, two blocks with one),
     * a negative index and one equal to the count are both out of range, and
     * past INT32_MAX vertices every index that is not negative is in range. */
    enum { MANY = 3000 };
    static int32_t many[3 * MANY];
    for (size_t k = 0; k < 3 * MANY; k++)
        many[k] = (int32_t)(k % 7);
    CHECK(sm_check_face_indices(many, MANY, 7, &bad) == SM_OK);
    const size_t at[] = {0, 1023, 1024, 5000, 3 * MANY - 1};
    for (size_t i = 0; i < sizeof at / sizeof at[0]; i++) {
        many[at[i]] = i % 2 ? 7 : INT32_MIN;
        bad = 99;
        CHECK(sm_check_face_indices(many, MANY, 7, &bad) == SM_ERR_INDEX_OUT_OF_RANGE &&
              bad == at[i] / 3);
        many[at[i]] = 0;
    }
    many[7000] = -1;
    many[2100] = 9;
    CHECK(sm_check_face_indices(many, MANY, 7, &bad) == SM_ERR_INDEX_OUT_OF_RANGE &&
          bad == 700);
    many[2100] = 0;
    many[7000] = INT32_MAX;
    CHECK(sm_check_face_indices(many, MANY, (size_t)INT32_MAX, &bad) ==
          SM_ERR_INDEX_OUT_OF_RANGE && bad == 7000 / 3);
    if (SIZE_MAX > (size_t)INT32_MAX + 1u)
        CHECK(sm_check_face_indices(many, MANY, (size_t)INT32_MAX + 5u, &bad) == SM_OK);
    many[7000] = -1;
    CHECK(sm_check_face_indices(many, MANY, (size_t)INT32_MAX + 5u, &bad) ==
          SM_ERR_INDEX_OUT_OF_RANGE && bad == 7000 / 3);
    /* A plain index list names the entry itself, whatever its length; an
     * empty one is in range of anything, and nothing is in range of 0. */
    many[7000] = 0;
    many[1025] = 7;
    CHECK(sm_check_indices(many, 1025, 7, &bad) == SM_OK);
    CHECK(sm_check_indices(many, 1026, 7, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 1025);
    many[1025] = 0;
    CHECK(sm_check_indices(many, 0, 0, NULL) == SM_OK);
    CHECK(sm_check_indices(many, 1, 0, &bad) == SM_ERR_INDEX_OUT_OF_RANGE && bad == 0);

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
