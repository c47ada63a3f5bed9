/* The boundary of a triangle patch: its directed edges that no face runs
 * the other way. The unfolding asks it of every piece it lays in a disk and
 * of every lifted mesh whose rim it orders (some 140 patches a compatible
 * mesh); sorting the undirected edges in numpy took 0.2 ms a patch. */
#include <stdlib.h>
#include <string.h>

#include "seqmorph.h"

sm_status sm_boundary_edges(int32_t *boundary, size_t *boundary_count, const int32_t *faces,
                            size_t face_count, size_t vertex_count)
{
    *boundary_count = 0;
    if (vertex_count == 0 || vertex_count > INT32_MAX || face_count > INT32_MAX / 3)
        return SM_ERR_BAD_COUNT;
    if (face_count == 0)
        return SM_OK;
    int32_t *start = calloc(vertex_count + 1, sizeof *start);
    int32_t *ends = malloc(3 * face_count * sizeof *ends);
    sm_status status = SM_OK;
    if (!start || !ends) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }
    if ((status = sm_check_face_indices(faces, face_count, vertex_count, NULL)) != SM_OK)
        goto done;
    /* each vertex's edges out, by their ends (an edge from a vertex to
     * itself is no side of anything) */
    for (size_t e = 0; e < 3 * face_count; e++) {
        int32_t a = faces[e], b = faces[e % 3 == 2 ? e - 2 : e + 1];
        if (a != b)
            start[a + 1]++;
    }
    for (size_t v = 0; v < vertex_count; v++)
        start[v + 1] += start[v];
    for (size_t e = 0; e < 3 * face_count; e++) {
        int32_t a = faces[e], b = faces[e % 3 == 2 ? e - 2 : e + 1];
        if (a != b)
            ends[start[a]++] = b;
    }
    /* the fill moved each start on to the next vertex's: shifted back */
    memmove(start + 1, start, vertex_count * sizeof *start);
    start[0] = 0;
    /* In the order of every face's first side, then every second, then
     * every third (as triangles.boundary_edges gave them in numpy). */
    size_t count = 0;
    for (int side = 0; side < 3; side++) {
        for (size_t k = 0; k < face_count; k++) {
            int32_t a = faces[3 * k + side], b = faces[3 * k + (side + 1) % 3];
            if (a == b)
                continue;
            int32_t i = start[b];
            while (i < start[b + 1] && ends[i] != a)
                i++;
            if (i < start[b + 1])
                continue; /* some face runs it back */
            boundary[2 * count] = a;
            boundary[2 * count + 1] = b;
            count++;
        }
    }
    *boundary_count = count;
done:
    free(start);
    free(ends);
    return status;
}

sm_status sm_boundary_loops(int32_t *vertices, int32_t *loop_ends, size_t *loop_count,
                            int *fault, const int32_t *boundary, size_t boundary_count,
                            size_t vertex_count)
{
    *loop_count = 0;
    *fault = 0;
    if (vertex_count == 0 || vertex_count > INT32_MAX || boundary_count > INT32_MAX)
        return SM_ERR_BAD_COUNT;
    if (sm_check_indices(boundary, 2 * boundary_count, vertex_count, NULL) != SM_OK)
        return SM_ERR_INDEX_OUT_OF_RANGE;
    if (boundary_count == 0)
        return SM_OK;
    int32_t *next = malloc(vertex_count * sizeof *next);
    unsigned char *seen = calloc(vertex_count, 1);
    if (!next || !seen) {
        free(next);
        free(seen);
        return SM_ERR_NO_MEMORY;
    }
    for (size_t v = 0; v < vertex_count; v++)
        next[v] = -1;
    /* Each vertex starts one edge, or the boundary passes it twice (judged
     * before any walk, as the first fault found). */
    for (size_t e = 0; e < boundary_count && !*fault; e++) {
        if (next[boundary[2 * e]] >= 0)
            *fault = 1;
        next[boundary[2 * e]] = boundary[2 * e + 1];
    }
    /* loops walked from each edge's start not yet seen, in the edges' order */
    size_t count = 0;
    for (size_t e = 0; e < boundary_count && !*fault; e++) {
        int32_t start = boundary[2 * e];
        if (seen[start])
            continue;
        vertices[count++] = start;
        seen[start] = 1;
        for (int32_t step = next[start]; step != start && !*fault; step = next[step]) {
            if (seen[step] || next[step] < 0) {
                *fault = 2; /* it runs into a loop already walked, or stops */
                break;
            }
            vertices[count++] = step;
            seen[step] = 1;
        }
        loop_ends[(*loop_count)++] = (int32_t)count;
    }
    if (*fault)
        *loop_count = 0;
    free(next);
    free(seen);
    return SM_OK;
}
