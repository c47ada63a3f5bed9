/* Input validation shared by all kernels: finiteness, indices, face
 * indices and triplet matrices. Closedness is checked in edge_table.c. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "seqmorph.h"

static void set_index(size_t *bad_index, size_t value)
{
    if (bad_index)
        *bad_index = value;
}

/* The checks below go a block at a time: the block is tested whole in a
 * loop without an early exit, which the compiler vectorizes, and only a
 * block that fails is gone over again for the first bad entry. Every
 * kernel checks its input on every call: the plain loops were 2.2 % of a
 * whole Strategy I transfer's instructions. */
#define CHECK_BLOCK 1024

static size_t block_end(size_t begin, size_t total)
{
    return total - begin < CHECK_BLOCK ? total : begin + CHECK_BLOCK;
}

sm_status sm_check_finite(const double *values, size_t count, size_t *bad_index)
{
    for (size_t begin = 0; begin < count; begin += CHECK_BLOCK) {
        size_t end = block_end(begin, count);
        /* A double is infinite or NaN when its exponent's bits are all set:
         * then adding one to its exponent carries into the sign bit. */
        uint64_t carried = 0;
        for (size_t i = begin; i < end; i++) {
            uint64_t bits;
            memcpy(&bits, values + i, sizeof bits);
            carried |= (bits & 0x7ff0000000000000u) + 0x0010000000000000u;
        }
        if (!(carried >> 63))
            continue;
        for (size_t i = begin; i < end; i++) {
            if (!isfinite(values[i])) {
                set_index(bad_index, i);
                return SM_ERR_NOT_FINITE;
            }
        }
    }
    return SM_OK;
}

sm_status sm_check_indices(const int32_t *indices, size_t count, size_t limit,
                           size_t *bad_index)
{
    /* taken as unsigned, a negative index is past any count */
    const uint32_t past_last = limit > (size_t)INT32_MAX ? (uint32_t)INT32_MAX + 1u
                                                         : (uint32_t)limit;
    for (size_t begin = 0; begin < count; begin += CHECK_BLOCK) {
        size_t end = block_end(begin, count);
        int past = 0;
        for (size_t k = begin; k < end; k++)
            past |= (uint32_t)indices[k] >= past_last;
        if (!past)
            continue;
        for (size_t k = begin; k < end; k++) {
            if ((uint32_t)indices[k] >= past_last) {
                set_index(bad_index, k);
                return SM_ERR_INDEX_OUT_OF_RANGE;
            }
        }
    }
    return SM_OK;
}

sm_status sm_check_face_indices(const int32_t *faces, size_t face_count,
                                size_t vertex_count, size_t *bad_index)
{
    size_t corner = 0;
    sm_status status = sm_check_indices(faces, 3 * face_count, vertex_count, &corner);
    if (status != SM_OK)
        set_index(bad_index, corner / 3);
    return status;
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
