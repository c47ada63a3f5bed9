/* Barycentric coordinates of points in triangles of a mesh, 2-D or 3-D:
 * the unfolding asks for them some 230 times a compatible mesh (a point's
 * place in a target triangle carried into a disk, and back), the fitting
 * once a round. In numpy they took some 25 calls over small arrays each,
 * 16 ms of the cat's compatible mesh and 105 ms of the 135k horse's. The
 * operations are sm_barycentric's, numpy's in its order, so either gives
 * the same bits. */
#include "inside_triangle.h"
#include "seqmorph.h"

sm_status sm_barycentric_coordinates(double *weights, const double *points,
                                     const double *vertices, size_t vertex_count,
                                     const int32_t *corners, size_t count, int dimension)
{
    if (dimension != 2 && dimension != 3)
        return SM_ERR_BAD_COUNT;
    sm_status status = sm_check_face_indices(corners, count, vertex_count, NULL);
    if (status != SM_OK)
        return status;
    size_t d = (size_t)dimension;
    for (size_t k = 0; k < count; k++) {
        /* a 2-D point and corners as 3-D ones on z = 0: the products with
         * the zero coordinates add nothing */
        double p[3] = {0, 0, 0}, at[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        for (size_t axis = 0; axis < d; axis++) {
            p[axis] = points[d * k + axis];
            for (int c = 0; c < 3; c++)
                at[c][axis] = vertices[d * (size_t)corners[3 * k + c] + axis];
        }
        sm_barycentric(weights + 3 * k, p, at[0], at[1], at[2]);
    }
    return SM_OK;
}
