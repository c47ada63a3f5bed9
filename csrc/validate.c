/* Input validation shared by all kernels: finiteness, face indices and
 * triplet matrices. Closedness is checked in edge_table.c. */
#include <math.h>
#include <stdlib.h>

#include "seqmorph.h"

static void set_index(size_t *bad_index, size_t value)
{
    if (bad_index)
        *bad_index = value;
}

sm_status sm_check_finite(const double *values, size_t count, size_t *bad_index)
{
    for (size_t i = 0; i < count; i++) {
        if (!isfinite(values[i])) {
            set_index(bad_index, i);
            return SM_ERR_NOT_FINITE;
        }
    }
    return SM_OK;
}

sm_status sm_check_face_indices(const int32_t *faces, size_t face_count,
                                size_t vertex_count, size_t *bad_index)
{
    for (size_t k = 0; k < 3 * face_count; k++) {
        if (faces[k] < 0 || (size_t)faces[k] >= vertex_count) {
            set_index(bad_index, k / 3);
            return SM_ERR_INDEX_OUT_OF_RANGE;
        }
    }
    return SM_OK;
}

sm_status sm_check_triangles(const int32_t *faces, size_t face_count,
                             size_t vertex_count, size_t *bad_index)
{
    sm_status status = sm_check_face_indices(faces, face_count, vertex_count, bad_index);
    if (status != SM_OK)
        return status;
    for (size_t f = 0; f < face_count; f++) {
        const int32_t *t = faces + 3 * f;
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) {
            set_index(bad_index, f);
            return SM_ERR_DEGENERATE_FACE;
        }
    }
    return SM_OK;
}

sm_status sm_check_triplets(const sm_triplets *m, size_t *bad_index)
{
    if (m->row_count == 0 || m->col_count == 0 || m->row_count > INT32_MAX ||
        m->col_count > INT32_MAX || m->entry_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    for (size_t e = 0; e < m->entry_count; e++) {
        if (m->rows[e] < 0 || (size_t)m->rows[e] >= m->row_count || m->cols[e] < 0 ||
            (size_t)m->cols[e] >= m->col_count) {
            set_index(bad_index, e);
            return SM_ERR_INDEX_OUT_OF_RANGE;
        }
    }
    return sm_check_finite(m->values, m->entry_count, bad_index);
}
