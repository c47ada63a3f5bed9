/* Untangling a plane mesh: a centre vertex pushed out of its star comes
 * back inside it with every triangle open, held vertices stay put, a mesh
 * whose sweeps fold more than they open is given back no more folded than
 * it came, and the error paths; and the doubled signed areas. */
#include "check.h"

/* An n x n grid on [0, 1]^2, counter-clockwise triangles. */
static void grid(int n, double *uv, int32_t *faces)
{
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) {
            uv[2 * (n * j + i)] = (double)i / (n - 1);
            uv[2 * (n * j + i) + 1] = (double)j / (n - 1);
        }
    int k = 0;
    for (int j = 0; j < n - 1; j++)
        for (int i = 0; i < n - 1; i++) {
            int32_t a = n * j + i, b = a + 1, c = a + n + 1, d = a + n;
            int32_t cell[6] = {a, b, c, a, c, d};
            for (int e = 0; e < 6; e++)
                faces[k++] = cell[e];
        }
}

static double doubled_area(const double *uv, const int32_t *f)
{
    const double *a = uv + 2 * f[0], *b = uv + 2 * f[1], *c = uv + 2 * f[2];
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

static size_t folded_in(const double *uv, const int32_t *faces, size_t face_count)
{
    size_t folded = 0;
    for (size_t k = 0; k < face_count; k++)
        folded += doubled_area(uv, faces + 3 * k) <= 0.0;
    return folded;
}

/* A 4 x 4 grid with its four inner vertices thrown about (found by a random
 * search), two of them movable: one triangle folded. Settling the two
 * vertices, sweep after sweep, left two folded (every one of 30 sweeps
 * kept); the fewest seen are given back, and counted. */
static void fewest_folds_kept(void)
{
    double uv[32];
    int32_t faces[54], movable[16] = {0};
    grid(4, uv, faces);
    const double inner[4][2] = {{0.11445129647581029, 0.06765312627862485},
                                {0.4369708227724115, 1.1951486884368048},
                                {0.7143782655248505, 0.7137444529957069},
                                {0.8881367141301331, 0.8532025033592342}};
    const int32_t inner_ids[4] = {5, 6, 9, 10};
    for (int i = 0; i < 4; i++) {
        uv[2 * inner_ids[i]] = inner[i][0];
        uv[2 * inner_ids[i] + 1] = inner[i][1];
    }
    movable[5] = movable[10] = 1;
    size_t before = folded_in(uv, faces, 18), folded = 99;
    CHECK(before == 1);
    CHECK(sm_untangle_plane(uv, 16, faces, 18, movable, 0.02, 0.005, 30, &folded) == SM_OK);
    CHECK(folded <= before);
    CHECK(folded == folded_in(uv, faces, 18));
}

int main(void)
{
    double uv[18], start[18];
    int32_t faces[24], movable[9] = {0};
    grid(3, uv, faces);
    uv[8] = 1.7; /* the centre, vertex 4, pushed out through the right side */
    uv[9] = 0.8;
    movable[4] = 1;
    for (int i = 0; i < 18; i++)
        start[i] = uv[i];
    size_t folded = 0, before = 0;
    for (int k = 0; k < 8; k++)
        before += doubled_area(uv, faces + 3 * k) <= 0.0;
    CHECK(before >= 2);
    CHECK(sm_untangle_plane(uv, 9, faces, 8, movable, 0.05, 0.01, 20, &folded) == SM_OK);
    CHECK(folded == 0);
    for (int k = 0; k < 8; k++)
        CHECK(doubled_area(uv, faces + 3 * k) >= 0.05);
    CHECK(uv[8] > 0.0 && uv[8] < 1.0 && uv[9] > 0.0 && uv[9] < 1.0);
    for (int i = 0; i < 18; i++)
        if (i != 8 && i != 9)
            CHECK(uv[i] == start[i]);

    /* nothing movable: the folds stay and are counted */
    int32_t none[9] = {0};
    for (int i = 0; i < 18; i++)
        uv[i] = start[i];
    CHECK(sm_untangle_plane(uv, 9, faces, 8, none, 0.05, 0.01, 20, &folded) == SM_OK);
    CHECK(folded == before && uv[8] == start[8]);

    fewest_folds_kept();

    /* errors */
    int32_t bad_faces[24];
    for (int i = 0; i < 24; i++)
        bad_faces[i] = faces[i];
    bad_faces[5] = 9;
    CHECK(sm_untangle_plane(uv, 9, bad_faces, 8, movable, 0.05, 0.01, 20, &folded) ==
          SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_untangle_plane(uv, 9, faces, 8, movable, -1.0, 0.01, 20, &folded) ==
          SM_ERR_NOT_FINITE);
    CHECK(sm_untangle_plane(uv, 9, faces, 8, movable, 0.05, 0.0, 20, &folded) ==
          SM_ERR_NOT_FINITE);
    uv[3] = NAN;
    CHECK(sm_untangle_plane(uv, 9, faces, 8, movable, 0.05, 0.01, 20, &folded) ==
          SM_ERR_NOT_FINITE);
    CHECK(sm_untangle_plane(uv, 0, faces, 0, movable, 0.05, 0.01, 20, &folded) ==
          SM_ERR_BAD_COUNT);

    /* the doubled signed areas: the unit right triangle counter-clockwise
     * and clockwise, a corner out of range refused */
    const double corners[] = {0, 0, 1, 0, 0, 1};
    const int32_t both_ways[] = {0, 1, 2, 0, 2, 1}, past[] = {0, 1, 3};
    double doubled[2];
    CHECK(sm_plane_doubled_areas(doubled, corners, 3, both_ways, 2) == SM_OK);
    CHECK(doubled[0] == 1.0 && doubled[1] == -1.0);
    CHECK(sm_plane_doubled_areas(doubled, corners, 3, past, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    return check_report("test_untangle");
}
