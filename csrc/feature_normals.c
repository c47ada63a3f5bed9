/* The pseudo-normal of a mesh at closest points (Baerentzen and Aanaes
 * 2005): the triangle's normal inside it, the sum of the normals of the
 * triangles around an edge on one, their angle-weighted sum at a corner.
 * The compatible mesh's unfolding asks for them some 180 times a run, a
 * few hundred points each, where numpy's dozen array operations a call
 * cost 0.3 ms.
 *
 * Which feature a point lies on follows from its barycentric coordinates
 * in the named triangle (a coordinate at most SM_ON_FEATURE puts it on the
 * opposite side), computed as seqmorph.geometry.triangles.barycentric
 * does, so both give the same answer to the last bit. The mesh's
 * adjacency comes in faces_around's layout; each index is checked where it
 * is read, so a call costs what its points need, not the mesh.
 *
 * sm_faces_against asks, of triangles of another mesh, which face against
 * these normals at the points nearest their centres: the unfolding's test
 * of every placing it tries, its centres, closest points, normals and
 * signs in one pass (0.31 -> 0.23 ms for 300 triangles). Told the faces
 * each triangle's corners lie on, it takes a triangle with all three on one
 * face, its centre inside it, to that face's normal without a search: half
 * the triangles the unfolding judges at 135k vertices, whose compatible
 * mesh is finer than the target. */
#include <math.h>
#include <stdlib.h>

#include "inside_triangle.h"
#include "seqmorph.h"

/* The angle of the triangle with corners `corners` (in range) at its corner `vertex`. */
static double angle_at(const sm_feature_mesh *mesh, const int32_t corners[3], int32_t vertex)
{
    int slot = corners[0] == vertex ? 0 : corners[1] == vertex ? 1 : corners[2] == vertex ? 2 : 0;
    const double *here = mesh->vertices + 3 * (size_t)corners[slot];
    const double *next = mesh->vertices + 3 * (size_t)corners[(slot + 1) % 3];
    const double *last = mesh->vertices + 3 * (size_t)corners[(slot + 2) % 3];
    double u[3], w[3];
    for (int k = 0; k < 3; k++) {
        u[k] = next[k] - here[k];
        w[k] = last[k] - here[k];
    }
    double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2],
           z = u[0] * w[1] - u[1] * w[0];
    return atan2(sqrt(x * x + y * y + z * z), u[0] * w[0] + u[1] * w[1] + u[2] * w[2]);
}

/* The corners of face `face` (in range) into `corners`, each read once
 * (another thread may change the caller's arrays); 0 where one is out of
 * range. */
static int corners_of(int32_t corners[3], const sm_feature_mesh *mesh, int32_t face)
{
    for (int k = 0; k < 3; k++) {
        corners[k] = mesh->faces[3 * (size_t)face + k];
        if (corners[k] < 0 || (size_t)corners[k] >= mesh->vertex_count)
            return 0;
    }
    return 1;
}

/* The entries [*first, *last) of item `item` of a faces_around layout with
 * `item_count` items over `entry_count` entries. */
static int span_of(const int32_t *start, size_t item_count, size_t entry_count, int64_t item,
                   int32_t *first, int32_t *last)
{
    if (item < 0 || (size_t)item >= item_count)
        return 0;
    *first = start[item];
    *last = start[item + 1];
    return *first >= 0 && *first <= *last && (size_t)*last <= entry_count;
}

/* The normal at one point on face `face` (in range); 0 where an adjacency
 * index is out of range. */
static int normal_at(double out[3], const sm_feature_mesh *mesh, const double *point,
                     int32_t face)
{
    int32_t corners[3];
    if (!corners_of(corners, mesh, face))
        return 0;
    double w[3];
    sm_barycentric(w, point, mesh->vertices + 3 * (size_t)corners[0],
                mesh->vertices + 3 * (size_t)corners[1], mesh->vertices + 3 * (size_t)corners[2]);
    int off[3] = {w[0] <= SM_ON_FEATURE, w[1] <= SM_ON_FEATURE, w[2] <= SM_ON_FEATURE};
    int off_count = off[0] + off[1] + off[2];
    int32_t first, last;
    out[0] = out[1] = out[2] = 0.0;
    if (off_count == 1) {
        /* on the side opposite the corner off it: sides ab, bc, ca */
        int side = ((off[0] ? 0 : off[1] ? 1 : 2) + 1) % 3;
        if (!span_of(mesh->edge_start, mesh->edge_count, mesh->edge_face_count,
                     mesh->sides[3 * (size_t)face + side], &first, &last))
            return 0;
        for (int32_t e = first; e < last; e++) {
            int32_t around = mesh->edge_faces[e];
            if (around < 0 || (size_t)around >= mesh->face_count)
                return 0;
            for (int k = 0; k < 3; k++)
                out[k] += mesh->face_normals[3 * (size_t)around + k];
        }
    } else if (off_count >= 2) {
        /* at the corner of the largest coordinate (the first of equals) */
        int slot = w[1] > w[0] ? 1 : 0;
        slot = w[2] > w[slot] ? 2 : slot;
        int32_t vertex = corners[slot];
        if (!span_of(mesh->vertex_start, mesh->vertex_count, mesh->vertex_face_count, vertex,
                     &first, &last))
            return 0;
        for (int32_t e = first; e < last; e++) {
            int32_t around = mesh->vertex_faces[e];
            if (around < 0 || (size_t)around >= mesh->face_count)
                return 0;
            int32_t around_corners[3];
            if (!corners_of(around_corners, mesh, around))
                return 0;
            double angle = angle_at(mesh, around_corners, vertex);
            for (int k = 0; k < 3; k++)
                out[k] += angle * mesh->face_normals[3 * (size_t)around + k];
        }
    } else {
        for (int k = 0; k < 3; k++)
            out[k] = mesh->face_normals[3 * (size_t)face + k];
    }
    return 1;
}

sm_status sm_feature_normals(double *normals, const sm_feature_mesh *mesh, const double *points,
                             const int32_t *point_faces, size_t point_count)
{
    for (size_t i = 0; i < point_count; i++) {
        int32_t face = point_faces[i];
        if (face < 0 || (size_t)face >= mesh->face_count ||
            !normal_at(normals + 3 * i, mesh, points + 3 * i, face))
            return SM_ERR_INDEX_OUT_OF_RANGE;
    }
    return SM_OK;
}

/* Face k's corners into f, each read once (another thread may change the
 * caller's faces); 0 where one is out of range. */
static int face_in_range(int32_t f[3], const int32_t *faces, size_t k, size_t vertex_count)
{
    for (int c = 0; c < 3; c++) {
        f[c] = faces[3 * k + c];
        if (f[c] < 0 || (size_t)f[c] >= vertex_count)
            return 0;
    }
    return 1;
}

/* Whether the centre of a triangle whose corners lie on face `face` (in
 * range) lies on that face (within SM_ON_SURFACE of its extent, of its
 * plane) and well inside it (sm_well_inside): then its closest point is on
 * that face, inside it, where the pseudo-normal is the face's own normal,
 * and no search is needed. */
static int inside_face(const sm_feature_mesh *mesh, int32_t face, const double centre[3])
{
    int32_t corners[3];
    if (!corners_of(corners, mesh, face))
        return 0;
    const double *a = mesh->vertices + 3 * (size_t)corners[0],
                 *b = mesh->vertices + 3 * (size_t)corners[1],
                 *c = mesh->vertices + 3 * (size_t)corners[2], *n = mesh->face_normals + 3 * face;
    double extent = sm_extent(a, b, c), off = 0.0;
    for (int d = 0; d < 3; d++)
        off += (centre[d] - a[d]) * n[d];
    return n[0] * n[0] + n[1] * n[1] + n[2] * n[2] > 0.5 && fabs(off) <= SM_ON_SURFACE * extent &&
           sm_well_inside(centre, a, b, c, extent);
}

sm_status sm_faces_against(int32_t *against, const sm_triangle_tree *tree,
                           const sm_feature_mesh *mesh, const double *vertices,
                           size_t vertex_count, const int32_t *faces, size_t face_count,
                           const int32_t *corner_faces)
{
    if (face_count == 0)
        return SM_OK;
    if (face_count > SIZE_MAX / (3 * sizeof(double)))
        return SM_ERR_BAD_COUNT;
    sm_status status = SM_OK;
    double *normals = malloc(3 * face_count * sizeof *normals);
    /* the triangles searched for, their centres and hints, gathered */
    size_t *searched = malloc(face_count * sizeof *searched);
    double *centres = malloc(3 * face_count * sizeof *centres);
    int32_t *hints = malloc(face_count * sizeof *hints);
    double *points = malloc(3 * face_count * sizeof *points);
    double *found_normals = malloc(3 * face_count * sizeof *found_normals);
    double *distance = malloc(face_count * sizeof *distance);
    int32_t *face_of = malloc(face_count * sizeof *face_of);
    if (!normals || !searched || !centres || !hints || !points || !found_normals || !distance ||
        !face_of) {
        status = SM_ERR_NO_MEMORY;
        goto done;
    }
    int32_t f[3];
    size_t search_count = 0;
    for (size_t k = 0; k < face_count; k++) {
        if (!face_in_range(f, faces, k, vertex_count)) {
            status = SM_ERR_INDEX_OUT_OF_RANGE;
            goto done;
        }
        double centre[3];
        for (int d = 0; d < 3; d++)
            centre[d] = (vertices[3 * (size_t)f[0] + d] + vertices[3 * (size_t)f[1] + d] +
                         vertices[3 * (size_t)f[2] + d]) / 3.0;
        /* each named face read once: another thread may change the caller's arrays */
        int32_t under[3] = {-1, -1, -1};
        if (corner_faces)
            for (int c = 0; c < 3; c++)
                under[c] = corner_faces[3 * k + c];
        int on_one = under[0] >= 0 && (size_t)under[0] < mesh->face_count &&
                     under[1] == under[0] && under[2] == under[0];
        if (on_one && inside_face(mesh, under[0], centre)) {
            for (int d = 0; d < 3; d++)
                normals[3 * k + d] = mesh->face_normals[3 * (size_t)under[0] + d];
            continue;
        }
        searched[search_count] = k;
        hints[search_count] = under[0];
        for (int d = 0; d < 3; d++)
            centres[3 * search_count + d] = centre[d];
        search_count++;
    }
    if (search_count &&
        ((status = sm_triangle_tree_closest(tree, points, face_of, distance, centres,
                                            search_count, hints)) != SM_OK ||
         (status = sm_feature_normals(found_normals, mesh, points, face_of, search_count)) !=
             SM_OK))
        goto done;
    for (size_t i = 0; i < search_count; i++)
        for (int d = 0; d < 3; d++)
            normals[3 * searched[i] + d] = found_normals[3 * i + d];
    for (size_t k = 0; k < face_count; k++) {
        if (!face_in_range(f, faces, k, vertex_count)) {
            status = SM_ERR_INDEX_OUT_OF_RANGE;
            goto done;
        }
        const double *a = vertices + 3 * (size_t)f[0], *b = vertices + 3 * (size_t)f[1],
                     *c = vertices + 3 * (size_t)f[2], *n = normals + 3 * k;
        double u[3], w[3];
        for (int d = 0; d < 3; d++) {
            u[d] = b[d] - a[d];
            w[d] = c[d] - a[d];
        }
        /* numpy's cross and dot, in their order: the same sign to the last bit */
        double along = (u[1] * w[2] - u[2] * w[1]) * n[0] + (u[2] * w[0] - u[0] * w[2]) * n[1] +
                       (u[0] * w[1] - u[1] * w[0]) * n[2];
        against[k] = along < 0;
    }
done:
    free(normals);
    free(searched);
    free(centres);
    free(hints);
    free(points);
    free(found_normals);
    free(distance);
    free(face_of);
    return status;
}
