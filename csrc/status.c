/* Human-readable messages for sm_status codes. */
#include "seqmorph.h"

const char *sm_status_message(sm_status status)
{
    switch (status) {
    case SM_OK: return "ok";
    case SM_ERR_NO_MEMORY: return "out of memory";
    case SM_ERR_BAD_COUNT: return "count is empty, too small or too large";
    case SM_ERR_NOT_FINITE: return "value is NaN or infinite";
    case SM_ERR_INDEX_OUT_OF_RANGE: return "index out of range";
    case SM_ERR_DEGENERATE_FACE: return "face uses the same vertex twice";
    case SM_ERR_OPEN_SURFACE: return "surface is not closed (an edge is not shared by exactly two faces)";
    case SM_ERR_INCONSISTENT_ORIENTATION: return "faces are not consistently oriented";
    case SM_ERR_UNDEFINED_WEIGHTS: return "coordinates are undefined for a point (weights sum to zero)";
    case SM_ERR_NOT_POSITIVE_DEFINITE: return "matrix is not positive definite";
    case SM_ERR_SINGULAR: return "matrix is singular";
    case SM_ERR_SOLVER: return "sparse solver failed";
    case SM_ERR_NO_PATH: return "no time warp satisfies the stall and window limits";
    case SM_ERR_UNANCHORED: return "a part of the vertices to place reaches no held vertex";
    case SM_STATUS_COUNT: break;
    }
    return "unknown status";
}
