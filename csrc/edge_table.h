/* Internal: the undirected edges of a closed triangle surface. */
#ifndef SM_EDGE_TABLE_H
#define SM_EDGE_TABLE_H

#include "seqmorph.h"

typedef struct sm_edge_table {
    size_t edge_count;
    int32_t *edge_vertices; /* 2 per edge */
    int32_t *face_edges;    /* 3 per face: edge k runs from corner k to corner k+1 */
} sm_edge_table;

/* Builds the table of faces that passed sm_check_triangles, and checks that
 * every edge is shared by exactly two faces traversing it in opposite
 * directions. On failure nothing is allocated and `bad_face` (may be NULL)
 * receives a face on the offending edge. */
sm_status sm_edge_table_build(sm_edge_table *table, const int32_t *faces,
                              size_t face_count, size_t *bad_face);
void sm_edge_table_free(sm_edge_table *table);

#endif
