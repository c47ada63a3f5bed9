/* Vertex graphs and the parts a set of vertices encloses, on a line of
 * vertices: the smaller side enclosed, the larger (grown only until it is
 * too large) not, a held vertex or a limit keeping a part out, edges given
 * twice or from a vertex to itself, and the error paths. */
#include <string.h>

#include "check.h"

#define COUNT 41

/* 1 for vertices in [first, last] and 0 elsewhere: whether `got` is that */
static int marks_exactly(const unsigned char *got, int first, int last)
{
    for (int v = 0; v < COUNT; v++)
        if (got[v] != (v >= first && v <= last))
            return 0;
    return 1;
}

int main(void)
{
    /* a line 0 - 1 - ... - 40, the edge (5, 6) twice and a loop at 7 */
    int32_t edges[2 * (COUNT + 1)];
    for (int v = 0; v + 1 < COUNT; v++) {
        edges[2 * v] = v;
        edges[2 * v + 1] = v + 1;
    }
    edges[2 * (COUNT - 1)] = 6;
    edges[2 * (COUNT - 1) + 1] = 5;
    edges[2 * COUNT] = 7;
    edges[2 * COUNT + 1] = 7;
    sm_vertex_graph *graph = NULL;
    CHECK(sm_vertex_graph_build(&graph, COUNT, edges, COUNT + 1) == SM_OK);
    CHECK(sm_vertex_graph_vertex_count(graph) == COUNT);

    unsigned char inside[COUNT] = {0}, held[COUNT] = {0}, enclosed[COUNT];
    memset(inside + 10, 1, 3); /* 0..9 on one side (10 vertices), 13..40 on the other (28) */
    /* both sides grown whole (more than 4 rings, so doubled): the smaller enclosed */
    CHECK(sm_enclosed_parts(graph, inside, held, 20.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, 0, 9));
    /* with a limit of 12 the larger side stops growing at 13 vertices, still
     * the largest part */
    CHECK(sm_enclosed_parts(graph, inside, held, 12.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, 0, 9));
    /* no part smaller than the limit */
    CHECK(sm_enclosed_parts(graph, inside, held, 10.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, -1, -1));
    /* a held vertex there: another part of the body */
    held[4] = 1;
    CHECK(sm_enclosed_parts(graph, inside, held, 20.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, -1, -1));
    held[4] = 0;
    /* two sides of one size: the one with the lower vertex is the largest */
    memset(inside, 0, COUNT);
    memset(inside + 3, 1, 35); /* 0..2 and 38..40 */
    CHECK(sm_enclosed_parts(graph, inside, held, 10.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, 38, 40));
    /* nothing inside, or everything: nothing enclosed */
    memset(inside, 0, COUNT);
    CHECK(sm_enclosed_parts(graph, inside, held, 10.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, -1, -1));
    memset(inside, 1, COUNT);
    CHECK(sm_enclosed_parts(graph, inside, held, 10.0, enclosed) == SM_OK);
    CHECK(marks_exactly(enclosed, -1, -1));
    sm_vertex_graph_free(graph);
    sm_vertex_graph_free(NULL);

    CHECK(sm_vertex_graph_build(&graph, COUNT - 1, edges, COUNT + 1) ==
          SM_ERR_INDEX_OUT_OF_RANGE && graph == NULL);
    const int32_t negative[] = {0, -1};
    CHECK(sm_vertex_graph_build(&graph, 3, negative, 1) == SM_ERR_INDEX_OUT_OF_RANGE);
    CHECK(sm_vertex_graph_build(&graph, 0, edges, 0) == SM_ERR_BAD_COUNT);
    CHECK(sm_vertex_graph_build(&graph, 3, edges, 0) == SM_OK); /* no edges: fine */
    memset(inside, 0, 3);
    inside[1] = 1;
    CHECK(sm_enclosed_parts(graph, inside, held, 10.0, enclosed) == SM_OK);
    CHECK(!enclosed[0] && !enclosed[1] && !enclosed[2]);
    sm_vertex_graph_free(graph);
    return check_report("test_vertex_graph");
}
