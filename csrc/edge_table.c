/* Undirected edges of a closed, consistently oriented triangle surface,
 * found by sorting the faces' directed edges. */
#include <stdlib.h>

#include "edge_table.h"

/* One directed edge of a face, keyed by its undirected vertex pair. */
typedef struct half_edge {
    uint64_t key;     /* (min vertex << 32) | max vertex */
    uint32_t slot;    /* 3 * face + corner */
    uint32_t forward; /* 1 when the face traverses it from min to max */
} half_edge;

static int compare_half_edges(const void *a, const void *b)
{
    const half_edge *x = a, *y = b;
    if (x->key != y->key)
        return x->key < y->key ? -1 : 1;
    return (int)x->forward - (int)y->forward;
}

sm_status sm_edge_table_build(sm_edge_table *table, const int32_t *faces,
                              size_t face_count, size_t *bad_face)
{
    if (face_count == 0 || face_count > INT32_MAX / 3)
        return SM_ERR_BAD_COUNT;
    size_t slot_count = 3 * face_count;
    half_edge *half = malloc(slot_count * sizeof *half);
    int32_t *face_edges = malloc(slot_count * sizeof *face_edges);
    /* A closed surface has exactly 3F/2 edges. */
    int32_t *edge_vertices = malloc(slot_count * sizeof *edge_vertices);
    if (!half || !face_edges || !edge_vertices) {
        free(half);
        free(face_edges);
        free(edge_vertices);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t slot = 0; slot < slot_count; slot++) {
        size_t f = slot / 3, k = slot % 3;
        uint32_t a = (uint32_t)faces[3 * f + k];
        uint32_t b = (uint32_t)faces[3 * f + (k + 1) % 3];
        half[slot].forward = a < b;
        half[slot].key = a < b ? ((uint64_t)a << 32) | b : ((uint64_t)b << 32) | a;
        half[slot].slot = (uint32_t)slot;
    }
    qsort(half, slot_count, sizeof *half, compare_half_edges);

    sm_status status = SM_OK;
    size_t edge_count = 0;
    for (size_t i = 0; i < slot_count;) {
        size_t j = i;
        while (j < slot_count && half[j].key == half[i].key)
            j++;
        if (j - i != 2)
            status = SM_ERR_OPEN_SURFACE;
        else if (half[i].forward == half[i + 1].forward)
            status = SM_ERR_INCONSISTENT_ORIENTATION;
        if (status != SM_OK) {
            if (bad_face)
                *bad_face = half[i].slot / 3;
            break;
        }
        edge_vertices[2 * edge_count] = (int32_t)(half[i].key >> 32);
        edge_vertices[2 * edge_count + 1] = (int32_t)(half[i].key & 0xffffffffu);
        face_edges[half[i].slot] = (int32_t)edge_count;
        face_edges[half[i + 1].slot] = (int32_t)edge_count;
        edge_count++;
        i = j;
    }
    free(half);
    if (status != SM_OK) {
        free(face_edges);
        free(edge_vertices);
        return status;
    }
    table->edge_count = edge_count;
    table->edge_vertices = edge_vertices;
    table->face_edges = face_edges;
    return SM_OK;
}

void sm_edge_table_free(sm_edge_table *table)
{
    free(table->edge_vertices);
    free(table->face_edges);
    table->edge_vertices = table->face_edges = NULL;
    table->edge_count = 0;
}

sm_status sm_check_closed_surface(const int32_t *faces, size_t face_count,
                                  size_t *bad_index)
{
    sm_edge_table table;
    sm_status status = sm_edge_table_build(&table, faces, face_count, bad_index);
    if (status == SM_OK)
        sm_edge_table_free(&table);
    return status;
}
