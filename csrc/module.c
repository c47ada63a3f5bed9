/* seqmorph._core: the CPython face of the C kernels.
 *
 * Arguments arrive through the buffer protocol only (no NumPy C API), so one
 * binary built against the stable ABI serves NumPy 1.x and 2.x. Every
 * argument is checked here for type, shape and contiguity and named in the
 * error; the kernels check the values. Results are written into buffers the
 * caller (seqmorph's Python layer) allocates. The GIL is released around
 * every kernel and every buffer is released on every path. */
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include "seqmorph.h"

typedef struct module_state {
    PyObject *mesh_error;   /* bad geometry or counts */
    PyObject *solver_error; /* a linear system cannot be solved */
} module_state;

static module_state *state_of(PyObject *module)
{
    return (module_state *)PyModule_GetState(module);
}

/* ---- buffers ---- */

#define ANY (-1)

/* A buffer of float64 ('d'), int32 ('i') or bool ('?') values with `ndim` dimensions
 * whose sizes match `shape` where it is not ANY. On failure raises naming
 * the argument and leaves `view` released. */
static int get_array(PyObject *obj, Py_buffer *view, const char *name, char type, int ndim,
                     const Py_ssize_t *shape, int writable)
{
    if (!PyObject_CheckBuffer(obj)) {
        PyErr_Format(PyExc_TypeError, "%s: expected an array (an object with the buffer protocol)",
                     name);
        return -1;
    }
    int flags = PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, view, flags) < 0) {
        PyErr_Clear();
        PyErr_Format(PyExc_ValueError, "%s: must be a C-contiguous%s array", name,
                     writable ? ", writable" : "");
        return -1;
    }
    const char *format = view->format ? view->format : "B";
    if (*format == '@' || *format == '=' || *format == '<')
        format++;
    Py_ssize_t itemsize = type == 'd' ? 8 : type == 'i' ? 4 : 1;
    if (format[0] != type || format[1] != '\0' || view->itemsize != itemsize) {
        PyErr_Format(PyExc_ValueError, "%s: dtype must be %s", name,
                     type == 'd' ? "float64" : type == 'i' ? "int32" : "bool");
        goto fail;
    }
    if (view->ndim != ndim) {
        PyErr_Format(PyExc_ValueError, "%s: must have %d dimensions, got %d", name, ndim,
                     view->ndim);
        goto fail;
    }
    for (int d = 0; d < ndim; d++) {
        if (shape[d] != ANY && view->shape[d] != shape[d]) {
            PyErr_Format(PyExc_ValueError, "%s: dimension %d must be %zd, got %zd", name, d,
                         shape[d], view->shape[d]);
            goto fail;
        }
    }
    return 0;
fail:
    PyBuffer_Release(view);
    return -1;
}

static void release_all(Py_buffer *views, int count)
{
    for (int i = 0; i < count; i++)
        PyBuffer_Release(&views[i]);
}

/* One argument's layout for get_arrays: its name, dtype ('d', 'i' or '?'),
 * dimensions and their sizes (ANY where any), and whether it is written. */
typedef struct {
    const char *name;
    char type;
    int ndim;
    Py_ssize_t shape[3];
    int writable;
} array_spec;

/* objs[first .. count) into v[first .. count) as specs[first .. count)
 * describe them; on failure raises and releases every view from v[0] on. */
static int get_arrays(PyObject *const *objs, Py_buffer *v, const array_spec *specs, int first,
                      int count)
{
    for (int i = first; i < count; i++) {
        const array_spec *a = &specs[i];
        if (get_array(objs[i], &v[i], a->name, a->type, a->ndim, a->shape, a->writable) < 0) {
            release_all(v, i);
            return -1;
        }
    }
    return 0;
}

static PyObject *exception_for(PyObject *module, sm_status status)
{
    switch (status) {
    case SM_ERR_NO_MEMORY: return PyExc_MemoryError;
    case SM_ERR_NOT_POSITIVE_DEFINITE:
    case SM_ERR_SINGULAR:
    case SM_ERR_SOLVER: return state_of(module)->solver_error;
    default: return state_of(module)->mesh_error;
    }
}

/* Raises for `status`, naming `name` and, when `row` is not (size_t)-1, the row. */
static PyObject *raise_status(PyObject *module, sm_status status, const char *name, size_t row)
{
    if (row == (size_t)-1)
        PyErr_Format(exception_for(module, status), "%s: %s", name, sm_status_message(status));
    else
        PyErr_Format(exception_for(module, status), "%s: %s (row %zu)", name,
                     sm_status_message(status), row);
    return NULL;
}

/* If the float64 buffer holds a non-finite value, raises naming `name` and
 * its row (of `columns` values) and returns 1. */
static int raise_if_not_finite(PyObject *module, const Py_buffer *view, const char *name,
                               size_t columns)
{
    size_t bad;
    if (sm_check_finite(view->buf, (size_t)view->len / sizeof(double), &bad) == SM_OK)
        return 0;
    raise_status(module, SM_ERR_NOT_FINITE, name, bad / columns);
    return 1;
}

/* ---- mean value coordinates and cage deformation ---- */

/* The buffers of a triangle surface and query points, (vertices (v, 3)
 * float64, faces (m, 3) int32, points (n, 3) float64, each named for its
 * errors) into v[0..2]; on failure none is held. */
static int get_surface_and_points(PyObject **objs, Py_buffer *v, const char *vertices_name,
                                  const char *faces_name, const char *points_name)
{
    Py_ssize_t vshape[2] = {ANY, 3}, fshape[2] = {ANY, 3}, pshape[2] = {ANY, 3};
    if (get_array(objs[0], &v[0], vertices_name, 'd', 2, vshape, 0) < 0)
        return -1;
    if (get_array(objs[1], &v[1], faces_name, 'i', 2, fshape, 0) < 0) {
        release_all(v, 1);
        return -1;
    }
    if (get_array(objs[2], &v[2], points_name, 'd', 2, pshape, 0) < 0) {
        release_all(v, 2);
        return -1;
    }
    return 0;
}

/* What a kernel over a triangle surface says of too few vertices or faces. */
static const char surface_count_message[] = "faces: a surface needs at least one vertex and one face";

/* Raises for the input errors the kernels over a triangle surface share:
 * NaN in its vertices v[0] or in the point buffers after its faces v[1]
 * (v[2] ... v[1 + point_count], named `point_names`), a face index out of
 * range or repeated in a face. Returns 0, raising nothing, otherwise. */
static int raise_surface_input_error(PyObject *module, sm_status status, Py_buffer *v,
                                     const char *vertices_name, const char *faces_name,
                                     const char *const *point_names, int point_count)
{
    size_t bad = (size_t)-1;
    switch (status) {
    case SM_ERR_NOT_FINITE:
        if (raise_if_not_finite(module, &v[0], vertices_name, 3))
            return 1;
        for (int k = 0; k < point_count; k++)
            if (raise_if_not_finite(module, &v[2 + k], point_names[k], 3))
                return 1;
        return 0;
    case SM_ERR_INDEX_OUT_OF_RANGE:
        sm_check_face_indices(v[1].buf, (size_t)v[1].shape[0], (size_t)v[0].shape[0], &bad);
        raise_status(module, status, faces_name, bad);
        return 1;
    case SM_ERR_DEGENERATE_FACE:
        sm_check_triangles(v[1].buf, (size_t)v[1].shape[0], (size_t)v[0].shape[0], &bad);
        raise_status(module, status, faces_name, bad);
        return 1;
    default:
        return 0;
    }
}

static const char *const points_only[] = {"points"};

PyDoc_STRVAR(mvc_weights_doc,
             "mvc_weights(cage_vertices, cage_faces, points, out)\n\n"
             "Write the mean value coordinates of `points` (n, 3) float64 with respect to the\n"
             "closed cage (`cage_vertices` (c, 3) float64, `cage_faces` (m, 3) int32) into\n"
             "`out` (n, c) float64.");

static PyObject *py_mvc_weights(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"cage_vertices", "cage_faces", "points", "out", NULL};
    PyObject *objs[4];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3]))
        return NULL;
    Py_buffer v[4];
    if (get_surface_and_points(objs, v, "cage_vertices", "cage_faces", "points") < 0)
        return NULL;
    Py_ssize_t oshape[2] = {v[2].shape[0], v[0].shape[0]};
    if (get_array(objs[3], &v[3], "out", 'd', 2, oshape, 1) < 0) {
        release_all(v, 3);
        return NULL;
    }
    size_t c = (size_t)v[0].shape[0], m = (size_t)v[1].shape[0], n = (size_t)v[2].shape[0];
    size_t bad = (size_t)-1;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_mvc_weights(v[3].buf, v[0].buf, c, v[1].buf, m, v[2].buf, n, &bad);
    Py_END_ALLOW_THREADS

    PyObject *result = NULL;
    switch (status) {
    case SM_OK:
        result = Py_None;
        Py_INCREF(result);
        break;
    case SM_ERR_BAD_COUNT:
        PyErr_Format(state_of(module)->mesh_error,
                     "cage_vertices: a cage needs at least 4 vertices and 4 faces, got %zu "
                     "vertices and %zu faces", c, m);
        break;
    case SM_ERR_OPEN_SURFACE:
    case SM_ERR_INCONSISTENT_ORIENTATION:
        sm_check_closed_surface(v[1].buf, m, &bad);
        raise_status(module, status, "cage_faces", bad);
        break;
    case SM_ERR_UNDEFINED_WEIGHTS:
        raise_status(module, status, "points", bad);
        break;
    default:
        if (!raise_surface_input_error(module, status, v, "cage_vertices", "cage_faces",
                                       points_only, 1))
            raise_status(module, status, "mvc_weights", (size_t)-1);
    }
    release_all(v, 4);
    return result;
}

PyDoc_STRVAR(cage_deform_doc,
             "cage_deform(weights, cages, out)\n\n"
             "Write `weights` (n, c) float64 times each of `cages` (F, c, 3) float64 into\n"
             "`out` (F, n, 3) float64, all frames in one BLAS product.");

static PyObject *py_cage_deform(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"weights", "cages", "out", NULL};
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO", keywords, &objs[0], &objs[1],
                                     &objs[2]))
        return NULL;
    Py_buffer v[3];
    Py_ssize_t wshape[2] = {ANY, ANY};
    if (get_array(objs[0], &v[0], "weights", 'd', 2, wshape, 0) < 0)
        return NULL;
    Py_ssize_t cshape[3] = {ANY, v[0].shape[1], 3};
    if (get_array(objs[1], &v[1], "cages", 'd', 3, cshape, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    Py_ssize_t oshape[3] = {v[1].shape[0], v[0].shape[0], 3};
    if (get_array(objs[2], &v[2], "out", 'd', 3, oshape, 1) < 0) {
        release_all(v, 2);
        return NULL;
    }
    size_t n = (size_t)v[0].shape[0], c = (size_t)v[0].shape[1], frames = (size_t)v[1].shape[0];
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_cage_deform(v[2].buf, v[0].buf, n, c, v[1].buf, frames);
    Py_END_ALLOW_THREADS

    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (status == SM_ERR_NOT_FINITE) {
        /* rows of the weights; frames of the cages */
        if (!raise_if_not_finite(module, &v[0], "weights", c))
            raise_if_not_finite(module, &v[1], "cages", 3 * c);
    } else if (status == SM_ERR_BAD_COUNT) {
        PyErr_Format(state_of(module)->mesh_error,
                     "weights: needs at least one point, one cage vertex and one frame");
    } else {
        raise_status(module, status, "cage_deform", (size_t)-1);
    }
    release_all(v, 3);
    return result;
}

PyDoc_STRVAR(winding_numbers_doc,
             "winding_numbers(vertices, faces, points, out)\n\n"
             "Write the generalized winding number of each of `points` (n, 3) float64 with\n"
             "respect to the triangle surface (`vertices` (v, 3) float64, `faces` (m, 3)\n"
             "int32) into `out` (n,) float64.");

static PyObject *py_winding_numbers(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "faces", "points", "out", NULL};
    PyObject *objs[4];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3]))
        return NULL;
    Py_buffer v[4];
    if (get_surface_and_points(objs, v, "vertices", "faces", "points") < 0)
        return NULL;
    Py_ssize_t oshape[1] = {v[2].shape[0]};
    if (get_array(objs[3], &v[3], "out", 'd', 1, oshape, 1) < 0) {
        release_all(v, 3);
        return NULL;
    }
    size_t nv = (size_t)v[0].shape[0], m = (size_t)v[1].shape[0], n = (size_t)v[2].shape[0];
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_winding_numbers(v[3].buf, v[0].buf, nv, v[1].buf, m, v[2].buf, n);
    Py_END_ALLOW_THREADS

    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (status == SM_ERR_BAD_COUNT) {
        PyErr_SetString(state_of(module)->mesh_error, surface_count_message);
    } else if (!raise_surface_input_error(module, status, v, "vertices", "faces", points_only,
                                          1)) {
        raise_status(module, status, "winding_numbers", (size_t)-1);
    }
    release_all(v, 4);
    return result;
}

/* ---- sparse factorisations ---- */

#define CHOLESKY_CAPSULE "seqmorph._core.cholesky"
#define LU_CAPSULE "seqmorph._core.lu"

static void free_cholesky_capsule(PyObject *capsule)
{
    sm_cholesky_free(PyCapsule_GetPointer(capsule, CHOLESKY_CAPSULE));
}

static void free_lu_capsule(PyObject *capsule)
{
    sm_lu_free(PyCapsule_GetPointer(capsule, LU_CAPSULE));
}

/* A capsule owning `factor`; frees it when the capsule cannot be made. */
static PyObject *cholesky_capsule(sm_cholesky *factor)
{
    PyObject *capsule = PyCapsule_New(factor, CHOLESKY_CAPSULE, free_cholesky_capsule);
    if (!capsule)
        sm_cholesky_free(factor);
    return capsule;
}

static PyObject *lu_capsule(sm_lu *factor)
{
    PyObject *capsule = PyCapsule_New(factor, LU_CAPSULE, free_lu_capsule);
    if (!capsule)
        sm_lu_free(factor);
    return capsule;
}

/* Triplet buffers (rows, cols int32; values float64, all of one length). */
static int get_triplets(PyObject *rows, PyObject *cols, PyObject *values, Py_buffer *v,
                        sm_triplets *t, Py_ssize_t row_count, Py_ssize_t col_count)
{
    if (row_count <= 0 || col_count <= 0) {
        PyErr_Format(PyExc_ValueError, "shape: must be positive, got (%zd, %zd)", row_count,
                     col_count);
        return -1;
    }
    Py_ssize_t any[1] = {ANY};
    if (get_array(rows, &v[0], "rows", 'i', 1, any, 0) < 0)
        return -1;
    Py_ssize_t same[1] = {v[0].shape[0]};
    if (get_array(cols, &v[1], "cols", 'i', 1, same, 0) < 0) {
        release_all(v, 1);
        return -1;
    }
    if (get_array(values, &v[2], "values", 'd', 1, same, 0) < 0) {
        release_all(v, 2);
        return -1;
    }
    t->row_count = (size_t)row_count;
    t->col_count = (size_t)col_count;
    t->entry_count = (size_t)v[0].shape[0];
    t->rows = v[0].buf;
    t->cols = v[1].buf;
    t->values = v[2].buf;
    return 0;
}

/* Raises for a failed factorisation, naming the offending triplet entry. */
static PyObject *raise_factor_error(PyObject *module, sm_status status, const sm_triplets *t)
{
    size_t bad = (size_t)-1;
    if (status == SM_ERR_INDEX_OUT_OF_RANGE || status == SM_ERR_NOT_FINITE ||
        status == SM_ERR_BAD_COUNT) {
        sm_check_triplets(t, &bad);
        const char *name = status == SM_ERR_NOT_FINITE ? "values" : "rows/cols";
        if (bad == (size_t)-1)
            PyErr_Format(PyExc_ValueError, "%s: %s", name, sm_status_message(status));
        else
            PyErr_Format(PyExc_ValueError, "%s: %s (entry %zu)", name, sm_status_message(status), bad);
        return NULL;
    }
    return raise_status(module, status, "matrix", (size_t)-1);
}

PyDoc_STRVAR(cholesky_factor_doc,
             "cholesky_factor(rows, cols, values, row_count, col_count, least_squares, "
             "regularization, like=None, refactorable=False)\n\n"
             "Factor a sparse matrix given as triplets: the SPD matrix itself (upper triangle\n"
             "read), or with `least_squares` A^T A + regularization * I, in the fill-reducing\n"
             "order of the least-squares factor `like` when given; an SPD factor\n"
             "`refactorable` keeps its pattern for cholesky_refactor. Returns a capsule.");

static PyObject *py_cholesky_factor(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"rows", "cols", "values", "row_count", "col_count",
                               "least_squares", "regularization", "like", "refactorable", NULL};
    PyObject *rows, *cols, *values, *like_capsule = Py_None;
    Py_ssize_t row_count, col_count;
    int least_squares, refactorable = 0;
    double regularization;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOnnpd|Op", keywords, &rows, &cols, &values,
                                     &row_count, &col_count, &least_squares, &regularization,
                                     &like_capsule, &refactorable))
        return NULL;
    if (!least_squares && row_count != col_count) {
        PyErr_Format(PyExc_ValueError, "shape: an SPD matrix must be square, got (%zd, %zd)",
                     row_count, col_count);
        return NULL;
    }
    const sm_cholesky *like = NULL;
    if (like_capsule != Py_None) {
        if (!PyCapsule_IsValid(like_capsule, CHOLESKY_CAPSULE)) {
            PyErr_SetString(PyExc_TypeError, "like: expected a factor from cholesky_factor");
            return NULL;
        }
        like = PyCapsule_GetPointer(like_capsule, CHOLESKY_CAPSULE);
        if (!least_squares) {
            PyErr_SetString(PyExc_ValueError, "like: only a least-squares factor takes an order");
            return NULL;
        }
        if ((Py_ssize_t)sm_cholesky_unknown_count(like) != col_count) {
            PyErr_Format(PyExc_ValueError, "like: a factor of %zu unknowns for %zd columns",
                         sm_cholesky_unknown_count(like), col_count);
            return NULL;
        }
    }
    Py_buffer v[3];
    sm_triplets t;
    if (get_triplets(rows, cols, values, v, &t, row_count, col_count) < 0)
        return NULL;
    sm_cholesky *factor = NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = least_squares ? sm_cholesky_factor_least_squares_like(&factor, &t, regularization, like)
                           : sm_cholesky_factor_spd(&factor, &t, refactorable);
    Py_END_ALLOW_THREADS
    PyObject *result =
        status == SM_OK ? cholesky_capsule(factor) : raise_factor_error(module, status, &t);
    release_all(v, 3);
    return result;
}

PyDoc_STRVAR(cholesky_refactor_doc,
             "cholesky_refactor(factor, values)\n\n"
             "Factor anew, in place, an SPD factor's matrix with new `values` (float64, one per\n"
             "triplet it was made from, in their order; rows and cols unchanged), keeping its\n"
             "ordering and symbolic analysis. On failure the factor cannot solve until a\n"
             "refactorization succeeds.");

static PyObject *py_cholesky_refactor(PyObject *module, PyObject *args)
{
    PyObject *capsule, *values;
    if (!PyArg_ParseTuple(args, "OO", &capsule, &values))
        return NULL;
    if (!PyCapsule_IsValid(capsule, CHOLESKY_CAPSULE)) {
        PyErr_SetString(PyExc_TypeError, "factor: expected a factor from cholesky_factor");
        return NULL;
    }
    sm_cholesky *factor = PyCapsule_GetPointer(capsule, CHOLESKY_CAPSULE);
    Py_buffer v;
    Py_ssize_t any[1] = {ANY};
    if (get_array(values, &v, "values", 'd', 1, any, 0) < 0)
        return NULL;
    Py_ssize_t count = v.shape[0];
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_cholesky_refactor(factor, v.buf, (size_t)count);
    Py_END_ALLOW_THREADS
    release_all(&v, 1);
    if (status == SM_OK)
        Py_RETURN_NONE;
    if (status == SM_ERR_BAD_COUNT)
        return PyErr_Format(PyExc_ValueError, "values: expected one per triplet of the factored "
                            "matrix, got %zd", count);
    if (status == SM_ERR_SOLVER)
        return PyErr_Format(PyExc_ValueError, "factor: only a refactorable SPD factor can be "
                            "refactored");
    return raise_status(module, status, "values", (size_t)-1);
}

/* The buffers of a sparse matrix by rows (starts (rows + 1,) int32, cols
 * and values (entries,) int32 and float64) into v[0..2] and `a`; on
 * failure raises and holds no buffer. */
static int get_rows(PyObject *starts, PyObject *cols, PyObject *values, Py_ssize_t col_count,
                    Py_buffer *v, sm_rows *a)
{
    if (col_count <= 0 || col_count >= INT32_MAX) {
        PyErr_Format(PyExc_ValueError, "col_count: must be from 1 to %d, got %zd", INT32_MAX - 1,
                     col_count);
        return -1;
    }
    Py_ssize_t any[1] = {ANY};
    if (get_array(starts, &v[0], "starts", 'i', 1, any, 0) < 0)
        return -1;
    if (v[0].shape[0] < 2) {
        PyErr_Format(PyExc_ValueError, "starts: needs at least 2 entries, got %zd", v[0].shape[0]);
        release_all(v, 1);
        return -1;
    }
    if (get_array(cols, &v[1], "cols", 'i', 1, any, 0) < 0) {
        release_all(v, 1);
        return -1;
    }
    Py_ssize_t same[1] = {v[1].shape[0]};
    if (get_array(values, &v[2], "values", 'd', 1, same, 0) < 0) {
        release_all(v, 2);
        return -1;
    }
    const int32_t *first = v[0].buf;
    *a = (sm_rows){(size_t)v[0].shape[0] - 1, (size_t)col_count, first, v[1].buf, v[2].buf};
    if (first[a->row_count] != v[1].shape[0]) {
        PyErr_Format(PyExc_ValueError, "starts: the last start must be the number of entries "
                     "(%zd), got %d", v[1].shape[0], (int)first[a->row_count]);
        release_all(v, 3);
        return -1;
    }
    return 0;
}

/* Raises the error `status` of a matrix by rows, naming the entry at fault. */
static PyObject *raise_rows_error(const sm_rows *a, sm_status status)
{
    size_t bad = (size_t)-1;
    sm_check_rows(a, &bad);
    const char *name = status == SM_ERR_NOT_FINITE ? "values"
                       : status == SM_ERR_INDEX_OUT_OF_RANGE ? "cols" : "starts";
    if (bad == (size_t)-1)
        PyErr_Format(PyExc_ValueError, "%s: %s", name, sm_status_message(status));
    else
        PyErr_Format(PyExc_ValueError, "%s: %s (entry %zu)", name, sm_status_message(status),
                     bad);
    return NULL;
}

PyDoc_STRVAR(rows_times_doc,
             "rows_times(starts, cols, values, col_count, x, out)\n\n"
             "Write the sparse matrix given by rows (`starts` (rows + 1,) int32, `cols` and\n"
             "`values` (entries,) int32 and float64) times `x` (col_count, k) float64 into\n"
             "`out` (rows, k) float64.");

static PyObject *py_rows_times(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"starts", "cols", "values", "col_count", "x", "out", NULL};
    PyObject *objs[5];
    Py_ssize_t col_count;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOnOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &col_count, &objs[3], &objs[4]))
        return NULL;
    Py_buffer v[5];
    sm_rows a;
    if (get_rows(objs[0], objs[1], objs[2], col_count, v, &a) < 0)
        return NULL;
    Py_ssize_t xshape[2] = {col_count, ANY};
    if (get_array(objs[3], &v[3], "x", 'd', 2, xshape, 0) < 0) {
        release_all(v, 3);
        return NULL;
    }
    Py_ssize_t oshape[2] = {(Py_ssize_t)a.row_count, v[3].shape[1]};
    if (get_array(objs[4], &v[4], "out", 'd', 2, oshape, 1) < 0) {
        release_all(v, 4);
        return NULL;
    }
    PyObject *result = NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_rows_times(&a, v[3].buf, (size_t)v[3].shape[1], v[4].buf);
    Py_END_ALLOW_THREADS
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (status == SM_ERR_NOT_FINITE && raise_if_not_finite(module, &v[3], "x",
                                                                  (size_t)v[3].shape[1])) {
        /* raised, naming the row of x */
    } else {
        raise_rows_error(&a, status);
    }
    release_all(v, 5);
    return result;
}

PyDoc_STRVAR(rows_gram_count_doc,
             "rows_gram_count(starts, cols, values, col_count) -> int\n\n"
             "How many entries the upper triangle of A^T A has (rows_gram), A given by rows\n"
             "as rows_times takes it.");

static PyObject *py_rows_gram_count(PyObject *module, PyObject *args)
{
    (void)module;
    PyObject *objs[3];
    Py_ssize_t col_count;
    if (!PyArg_ParseTuple(args, "OOOn", &objs[0], &objs[1], &objs[2], &col_count))
        return NULL;
    Py_buffer v[3];
    sm_rows a;
    if (get_rows(objs[0], objs[1], objs[2], col_count, v, &a) < 0)
        return NULL;
    size_t count = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_rows_gram_count(&a, &count);
    Py_END_ALLOW_THREADS
    PyObject *result = status == SM_OK ? PyLong_FromSize_t(count) : raise_rows_error(&a, status);
    release_all(v, 3);
    return result;
}

PyDoc_STRVAR(rows_gram_doc,
             "rows_gram(starts, cols, values, col_count, out_starts, out_cols, out_values)\n\n"
             "Write the upper triangle (j >= i) of A^T A, A given by rows as rows_times takes\n"
             "it, by rows, each row's columns ascending: out_starts (col_count + 1,) int32,\n"
             "out_cols int32 and out_values float64 (rows_gram_count entries each).");

static PyObject *py_rows_gram(PyObject *module, PyObject *args)
{
    (void)module;
    PyObject *objs[6];
    Py_ssize_t col_count;
    if (!PyArg_ParseTuple(args, "OOOnOOO", &objs[0], &objs[1], &objs[2], &col_count, &objs[3],
                          &objs[4], &objs[5]))
        return NULL;
    Py_buffer v[6];
    sm_rows a;
    if (get_rows(objs[0], objs[1], objs[2], col_count, v, &a) < 0)
        return NULL;
    Py_ssize_t starts_shape[1] = {col_count + 1}, any[1] = {ANY};
    if (get_array(objs[3], &v[3], "out_starts", 'i', 1, starts_shape, 1) < 0) {
        release_all(v, 3);
        return NULL;
    }
    if (get_array(objs[4], &v[4], "out_cols", 'i', 1, any, 1) < 0) {
        release_all(v, 4);
        return NULL;
    }
    Py_ssize_t same[1] = {v[4].shape[0]};
    if (get_array(objs[5], &v[5], "out_values", 'd', 1, same, 1) < 0) {
        release_all(v, 5);
        return NULL;
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_rows_gram(&a, v[3].buf, v[4].buf, v[5].buf, (size_t)v[4].shape[0]);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (status == SM_ERR_BAD_COUNT && sm_check_rows(&a, NULL) == SM_OK) {
        PyErr_SetString(PyExc_ValueError, "out_cols: not as many entries as rows_gram_count gives");
    } else {
        raise_rows_error(&a, status);
    }
    release_all(v, 6);
    return result;
}

PyDoc_STRVAR(lu_factor_doc,
             "lu_factor(rows, cols, values, n)\n\n"
             "Factor a square sparse matrix given as triplets with KLU, or UMFPACK where the\n"
             "factorization is large. Returns a capsule.");

static PyObject *py_lu_factor(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"rows", "cols", "values", "n", NULL};
    PyObject *rows, *cols, *values;
    Py_ssize_t n;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOn", keywords, &rows, &cols, &values, &n))
        return NULL;
    Py_buffer v[3];
    sm_triplets t;
    if (get_triplets(rows, cols, values, v, &t, n, n) < 0)
        return NULL;
    sm_lu *factor = NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_lu_factor(&factor, &t);
    Py_END_ALLOW_THREADS
    PyObject *result = status == SM_OK ? lu_capsule(factor) : raise_factor_error(module, status, &t);
    release_all(v, 3);
    return result;
}

PyDoc_STRVAR(factor_solve_doc,
             "factor_solve(factor, b, out)\n\n"
             "Solve with a capsule from cholesky_factor or lu_factor: `b` (rows, k) float64,\n"
             "`out` (unknowns, k) float64.");

static PyObject *py_factor_solve(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"factor", "b", "out", NULL};
    PyObject *capsule, *b_obj, *out_obj;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO", keywords, &capsule, &b_obj, &out_obj))
        return NULL;
    sm_cholesky *cholesky = NULL;
    sm_lu *lu = NULL;
    if (PyCapsule_IsValid(capsule, CHOLESKY_CAPSULE))
        cholesky = PyCapsule_GetPointer(capsule, CHOLESKY_CAPSULE);
    else if (PyCapsule_IsValid(capsule, LU_CAPSULE))
        lu = PyCapsule_GetPointer(capsule, LU_CAPSULE);
    else {
        PyErr_SetString(PyExc_TypeError, "factor: expected a factor from cholesky_factor or lu_factor");
        return NULL;
    }
    Py_ssize_t rhs_rows = (Py_ssize_t)(cholesky ? sm_cholesky_rhs_row_count(cholesky)
                                                : sm_lu_unknown_count(lu));
    Py_ssize_t unknowns = (Py_ssize_t)(cholesky ? sm_cholesky_unknown_count(cholesky)
                                                : sm_lu_unknown_count(lu));
    Py_buffer v[2];
    Py_ssize_t bshape[2] = {rhs_rows, ANY};
    if (get_array(b_obj, &v[0], "b", 'd', 2, bshape, 0) < 0)
        return NULL;
    Py_ssize_t oshape[2] = {unknowns, v[0].shape[1]};
    if (get_array(out_obj, &v[1], "out", 'd', 2, oshape, 1) < 0) {
        release_all(v, 1);
        return NULL;
    }
    size_t k = (size_t)v[0].shape[1];
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = cholesky ? sm_cholesky_solve(cholesky, v[1].buf, v[0].buf, k)
                      : sm_lu_solve(lu, v[1].buf, v[0].buf, k);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (status == SM_ERR_NOT_FINITE) {
        raise_if_not_finite(module, &v[0], "b", k);
    } else if (status == SM_ERR_BAD_COUNT) {
        PyErr_SetString(PyExc_ValueError, "b: needs at least one right-hand side column");
    } else {
        raise_status(module, status, "factor_solve", (size_t)-1);
    }
    release_all(v, 2);
    return result;
}

static const char *const ray_buffers[] = {"origins", "directions"};

PyDoc_STRVAR(ray_hits_doc,
             "ray_hits(vertices, faces, origins, directions, t_max, first_face, first_t,\n"
             "         last_face, last_t)\n\n"
             "For each ray `origins` (k, 3) + t `directions` (k, 3) float64 with 0 < t <= t_max,\n"
             "write the first and last crossed triangle of (`vertices` (v, 3) float64, `faces`\n"
             "(m, 3) int32) into `first_face`, `last_face` (k,) int32 (-1: none) and their\n"
             "parameters into `first_t`, `last_t` (k,) float64 (inf, -inf: none).");

static PyObject *py_ray_hits(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "faces", "origins", "directions", "t_max",
                               "first_face", "first_t", "last_face", "last_t", NULL};
    PyObject *objs[8];
    double t_max;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOdOOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &t_max, &objs[4], &objs[5], &objs[6],
                                     &objs[7]))
        return NULL;
    Py_buffer v[8];
    if (get_surface_and_points(objs, v, "vertices", "faces", "origins") < 0)
        return NULL;
    Py_ssize_t dshape[2] = {v[2].shape[0], 3}, kshape[1] = {v[2].shape[0]};
    static const char *names[] = {"directions", "first_face", "first_t", "last_face", "last_t"};
    static const char types[] = {'d', 'i', 'd', 'i', 'd'};
    int held = 3;
    for (int a = 0; a < 5; a++, held++) {
        if (get_array(objs[3 + a], &v[3 + a], names[a], types[a], a == 0 ? 2 : 1,
                      a == 0 ? dshape : kshape, a > 0) < 0) {
            release_all(v, held);
            return NULL;
        }
    }
    size_t nv = (size_t)v[0].shape[0], m = (size_t)v[1].shape[0], k = (size_t)v[2].shape[0];
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_ray_hits(v[4].buf, v[5].buf, v[6].buf, v[7].buf, v[0].buf, nv, v[1].buf, m,
                         v[2].buf, v[3].buf, k, t_max);
    Py_END_ALLOW_THREADS

    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (status == SM_ERR_BAD_COUNT) {
        PyErr_Format(state_of(module)->mesh_error,
                     "vertices: needs at least one vertex, and t_max must not be NaN");
    } else if (!raise_surface_input_error(module, status, v, "vertices", "faces", ray_buffers,
                                          2)) {
        raise_status(module, status, "ray_hits", (size_t)-1);
    }
    release_all(v, 8);
    return result;
}

#define TREE_CAPSULE "seqmorph._core.triangle_tree"

static void free_tree_capsule(PyObject *capsule)
{
    sm_triangle_tree_free(PyCapsule_GetPointer(capsule, TREE_CAPSULE));
}

static sm_triangle_tree *tree_of(PyObject *capsule)
{
    if (!PyCapsule_IsValid(capsule, TREE_CAPSULE)) {
        PyErr_SetString(PyExc_TypeError, "tree: expected a capsule from triangle_tree");
        return NULL;
    }
    return PyCapsule_GetPointer(capsule, TREE_CAPSULE);
}

PyDoc_STRVAR(triangle_tree_doc,
             "triangle_tree(vertices, faces)\n\n"
             "A bounding-volume hierarchy over the triangle mesh (`vertices` (v, 3) float64,\n"
             "`faces` (m, 3) int32), as a capsule for triangle_tree_closest.");

static PyObject *py_triangle_tree(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "faces", NULL};
    PyObject *vertices, *faces;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO", keywords, &vertices, &faces))
        return NULL;
    Py_buffer v[2];
    Py_ssize_t vshape[2] = {ANY, 3}, fshape[2] = {ANY, 3};
    if (get_array(vertices, &v[0], "vertices", 'd', 2, vshape, 0) < 0)
        return NULL;
    if (get_array(faces, &v[1], "faces", 'i', 2, fshape, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    size_t nv = (size_t)v[0].shape[0], m = (size_t)v[1].shape[0];
    sm_triangle_tree *tree = NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_triangle_tree_build(&tree, v[0].buf, nv, v[1].buf, m);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = PyCapsule_New(tree, TREE_CAPSULE, free_tree_capsule);
        if (!result)
            sm_triangle_tree_free(tree);
    } else if (status == SM_ERR_BAD_COUNT) {
        PyErr_SetString(state_of(module)->mesh_error, surface_count_message);
    } else if (!raise_surface_input_error(module, status, v, "vertices", "faces", NULL, 0)) {
        raise_status(module, status, "triangle_tree", (size_t)-1);
    }
    release_all(v, 2);
    return result;
}

PyDoc_STRVAR(triangle_tree_move_doc,
             "triangle_tree_move(tree, vertices)\n\n"
             "New positions (v, 3) float64 of the tree's vertices; its boxes are refitted.");

static PyObject *py_triangle_tree_move(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"tree", "vertices", NULL};
    PyObject *capsule, *vertices;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OO", keywords, &capsule, &vertices))
        return NULL;
    sm_triangle_tree *tree = tree_of(capsule);
    if (!tree)
        return NULL;
    Py_buffer v[1];
    Py_ssize_t vshape[2] = {(Py_ssize_t)sm_triangle_tree_vertex_count(tree), 3};
    if (get_array(vertices, &v[0], "vertices", 'd', 2, vshape, 0) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_triangle_tree_move(tree, v[0].buf);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (!raise_if_not_finite(module, &v[0], "vertices", 3)) {
        raise_status(module, status, "triangle_tree_move", (size_t)-1);
    }
    release_all(v, 1);
    return result;
}

PyDoc_STRVAR(triangle_tree_move_some_doc,
             "triangle_tree_move_some(tree, ids, positions)\n\n"
             "New positions (k, 3) float64 of the tree's vertices `ids` (k,) int32 only;\n"
             "the boxes over their triangles are refitted.");

static PyObject *py_triangle_tree_move_some(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"tree", "ids", "positions", NULL};
    PyObject *capsule, *objs[2];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO", keywords, &capsule, &objs[0],
                                     &objs[1]))
        return NULL;
    sm_triangle_tree *tree = tree_of(capsule);
    if (!tree)
        return NULL;
    Py_buffer v[2];
    Py_ssize_t id_shape[1] = {ANY};
    if (get_array(objs[0], &v[0], "ids", 'i', 1, id_shape, 0) < 0)
        return NULL;
    Py_ssize_t position_shape[2] = {v[0].shape[0], 3};
    if (get_array(objs[1], &v[1], "positions", 'd', 2, position_shape, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_triangle_tree_move_some(tree, v[0].buf, v[1].buf, (size_t)v[0].shape[0]);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (!raise_if_not_finite(module, &v[1], "positions", 3)) {
        raise_status(module, status, status == SM_ERR_INDEX_OUT_OF_RANGE ? "ids" : "positions",
                     (size_t)-1);
    }
    release_all(v, 2);
    return result;
}

PyDoc_STRVAR(triangle_tree_closest_doc,
             "triangle_tree_closest(tree, queries, hints, points, face_of, distance)\n\n"
             "For each of `queries` (k, 3) float64, write the closest point of the tree's mesh\n"
             "into `points` (k, 3) float64, its triangle into `face_of` (k,) int32 and the\n"
             "distance into `distance` (k,). `hints`: None or (k,) int32, a triangle near each\n"
             "query (-1: none), which only speeds the search (a query on its hinted triangle\n"
             "and inside it is answered there at once).");

static PyObject *py_triangle_tree_closest(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"tree", "queries", "hints", "points", "face_of", "distance",
                               NULL};
    PyObject *capsule, *objs[5];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOOO", keywords, &capsule, &objs[0],
                                     &objs[1], &objs[2], &objs[3], &objs[4]))
        return NULL;
    sm_triangle_tree *tree = tree_of(capsule);
    if (!tree)
        return NULL;
    Py_buffer v[5];
    int held = 0;
    Py_ssize_t qshape[2] = {ANY, 3};
    if (get_array(objs[0], &v[held], "queries", 'd', 2, qshape, 0) < 0)
        return NULL;
    held++;
    Py_ssize_t k = v[0].shape[0], pshape[2] = {k, 3}, kshape[1] = {k};
    int hinted = objs[1] != Py_None;
    if (hinted) {
        if (get_array(objs[1], &v[held], "hints", 'i', 1, kshape, 0) < 0)
            goto fail;
        held++;
    }
    if (get_array(objs[2], &v[held], "points", 'd', 2, pshape, 1) < 0)
        goto fail;
    held++;
    if (get_array(objs[3], &v[held], "face_of", 'i', 1, kshape, 1) < 0)
        goto fail;
    held++;
    if (get_array(objs[4], &v[held], "distance", 'd', 1, kshape, 1) < 0)
        goto fail;
    held++;
    int out = hinted ? 2 : 1;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_triangle_tree_closest(tree, v[out].buf, v[out + 1].buf, v[out + 2].buf, v[0].buf,
                                      (size_t)k, hinted ? v[1].buf : NULL);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (!raise_if_not_finite(module, &v[0], "queries", 3)) {
        raise_status(module, status, "triangle_tree_closest", (size_t)-1);
    }
    release_all(v, held);
    return result;
fail:
    release_all(v, held);
    return NULL;
}

PyDoc_STRVAR(connected_components_doc,
             "connected_components(vertex_count, edges, labels) -> int\n\n"
             "Write the connected component of each of `vertex_count` vertices of the graph\n"
             "with `edges` (e, 2) int32 into `labels` (vertex_count,) int32, numbered in the\n"
             "order of their lowest vertex; return their number.");

static PyObject *py_connected_components(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertex_count", "edges", "labels", NULL};
    Py_ssize_t n;
    PyObject *objs[2];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "nOO", keywords, &n, &objs[0], &objs[1]))
        return NULL;
    Py_buffer v[2];
    Py_ssize_t eshape[2] = {ANY, 2}, lshape[1] = {n};
    if (get_array(objs[0], &v[0], "edges", 'i', 2, eshape, 0) < 0)
        return NULL;
    if (get_array(objs[1], &v[1], "labels", 'i', 1, lshape, 1) < 0) {
        release_all(v, 1);
        return NULL;
    }
    size_t count = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_connected_components(v[1].buf, &count, (size_t)n, v[0].buf,
                                     (size_t)v[0].shape[0]);
    Py_END_ALLOW_THREADS
    release_all(v, 2);
    if (status != SM_OK)
        return raise_status(module, status, status == SM_ERR_BAD_COUNT ? "vertex_count" : "edges",
                            (size_t)-1);
    return PyLong_FromSize_t(count);
}

PyDoc_STRVAR(face_edges_doc,
             "face_edges(faces, vertex_count, edges, sides) -> int\n\n"
             "Write the undirected edges of `faces` (m, 3) int32 over `vertex_count` vertices,\n"
             "each once, ordered by lower then higher vertex, into `edges` (3 m, 2) int32,\n"
             "and each face's sides (corner k to k + 1) as edge numbers into `sides` (m, 3)\n"
             "int32; return how many edges.");

static PyObject *py_face_edges(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"faces", "vertex_count", "edges", "sides", NULL};
    Py_ssize_t n;
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnOO", keywords, &objs[0], &n, &objs[1],
                                     &objs[2]))
        return NULL;
    if (n < 0)
        return raise_status(module, SM_ERR_BAD_COUNT, "vertex_count", (size_t)-1);
    Py_buffer v[3];
    array_spec specs[3] = {{"faces", 'i', 2, {ANY, 3}, 0}, {"edges", 'i', 2, {ANY, 2}, 1},
                           {"sides", 'i', 2, {ANY, 3}, 1}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    specs[1].shape[0] = 3 * v[0].shape[0];
    specs[2].shape[0] = v[0].shape[0];
    if (get_arrays(objs, v, specs, 1, 3) < 0) /* releases the faces too */
        return NULL;
    size_t count = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_face_edges(v[1].buf, &count, v[2].buf, v[0].buf, (size_t)v[0].shape[0],
                           (size_t)n);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status, status == SM_ERR_BAD_COUNT ? "vertex_count" : "faces",
                            (size_t)-1);
    return PyLong_FromSize_t(count);
}

PyDoc_STRVAR(faces_around_doc,
             "faces_around(faces, vertex_count, start, ids)\n\n"
             "Write each vertex's faces of `faces` (m, w) int32 (w corners each) over\n"
             "`vertex_count` vertices: vertex v's are ids[start[v]:start[v + 1]], ascending;\n"
             "start (vertex_count + 1,) and ids (m w,) int32.");

static PyObject *py_faces_around(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"faces", "vertex_count", "start", "ids", NULL};
    Py_ssize_t n;
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnOO", keywords, &objs[0], &n, &objs[1],
                                     &objs[2]))
        return NULL;
    if (n < 0 || n >= INT32_MAX)
        return raise_status(module, SM_ERR_BAD_COUNT, "vertex_count", (size_t)-1);
    Py_buffer v[3];
    Py_ssize_t fshape[2] = {ANY, ANY}, sshape[1] = {n + 1};
    if (get_array(objs[0], &v[0], "faces", 'i', 2, fshape, 0) < 0)
        return NULL;
    Py_ssize_t ishape[1] = {v[0].shape[0] * v[0].shape[1]};
    if (get_array(objs[1], &v[1], "start", 'i', 1, sshape, 1) < 0) {
        release_all(v, 1);
        return NULL;
    }
    if (get_array(objs[2], &v[2], "ids", 'i', 1, ishape, 1) < 0) {
        release_all(v, 2);
        return NULL;
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_faces_around(v[1].buf, v[2].buf, v[0].buf, (size_t)v[0].shape[0],
                             (size_t)v[0].shape[1], (size_t)n);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status, "faces", (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(faces_of_doc,
             "faces_of(start, ids, face_count, vertices, out) -> int\n\n"
             "Write the faces around `vertices` (k,) int32, in faces_around's layout (start,\n"
             "ids) int32 of faces below `face_count`, into `out` (face_count,) int32, each\n"
             "once, ascending; return how many.");

static PyObject *py_faces_of(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"start", "ids", "face_count", "vertices", "out", NULL};
    Py_ssize_t face_count;
    PyObject *objs[4];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOnOO", keywords, &objs[0], &objs[1],
                                     &face_count, &objs[2], &objs[3]))
        return NULL;
    if (face_count < 0)
        return raise_status(module, SM_ERR_BAD_COUNT, "face_count", (size_t)-1);
    Py_buffer v[4];
    Py_ssize_t any[1] = {ANY}, oshape[1] = {face_count};
    if (get_array(objs[0], &v[0], "start", 'i', 1, any, 0) < 0)
        return NULL;
    if (v[0].shape[0] < 1) {
        release_all(v, 1);
        return raise_status(module, SM_ERR_BAD_COUNT, "start", (size_t)-1);
    }
    if (get_array(objs[1], &v[1], "ids", 'i', 1, any, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    if (get_array(objs[2], &v[2], "vertices", 'i', 1, any, 0) < 0) {
        release_all(v, 2);
        return NULL;
    }
    if (get_array(objs[3], &v[3], "out", 'i', 1, oshape, 1) < 0) {
        release_all(v, 3);
        return NULL;
    }
    size_t count = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_faces_of(v[3].buf, &count, v[0].buf, v[1].buf, (size_t)v[1].shape[0],
                         (size_t)v[0].shape[0] - 1, (size_t)face_count, v[2].buf,
                         (size_t)v[2].shape[0]);
    Py_END_ALLOW_THREADS
    release_all(v, 4);
    if (status != SM_OK)
        return raise_status(module, status, "vertices", (size_t)-1);
    return PyLong_FromSize_t(count);
}

PyDoc_STRVAR(boundary_edges_doc,
             "boundary_edges(faces, vertex_count, boundary) -> int\n\n"
             "Write the directed sides (a, b) of `faces` (m, 3) int32 over `vertex_count`\n"
             "vertices that no face runs as (b, a), a != b, into `boundary` (3 m, 2) int32:\n"
             "every face's first side, then second, then third; return how many.");

static PyObject *py_boundary_edges(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"faces", "vertex_count", "boundary", NULL};
    Py_ssize_t n;
    PyObject *objs[2];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnO", keywords, &objs[0], &n, &objs[1]))
        return NULL;
    if (n < 0)
        return raise_status(module, SM_ERR_BAD_COUNT, "vertex_count", (size_t)-1);
    Py_buffer v[2];
    array_spec specs[2] = {{"faces", 'i', 2, {ANY, 3}, 0}, {"boundary", 'i', 2, {ANY, 2}, 1}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    specs[1].shape[0] = 3 * v[0].shape[0];
    if (get_arrays(objs, v, specs, 1, 2) < 0)
        return NULL;
    size_t count = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_boundary_edges(v[1].buf, &count, v[0].buf, (size_t)v[0].shape[0], (size_t)n);
    Py_END_ALLOW_THREADS
    release_all(v, 2);
    if (status != SM_OK)
        return raise_status(module, status, status == SM_ERR_BAD_COUNT ? "vertex_count" : "faces",
                            (size_t)-1);
    return PyLong_FromSize_t(count);
}

PyDoc_STRVAR(boundary_loops_doc,
             "boundary_loops(boundary, vertex_count, vertices, loop_ends)\n"
             "    -> (loop_count, fault)\n\n"
             "Walk the boundary edges `boundary` (b, 2) int32 (boundary_edges') of\n"
             "`vertex_count` vertices into loops:\n"
             "their vertices one loop after another into `vertices` (b,) int32, where each\n"
             "ends into `loop_ends` (b,) int32. fault: 0, 1 where a vertex starts two\n"
             "edges, 2 where a walk does not close (no loops then).");

static PyObject *py_boundary_loops(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"boundary", "vertex_count", "vertices", "loop_ends", NULL};
    Py_ssize_t n;
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnOO", keywords, &objs[0], &n, &objs[1],
                                     &objs[2]))
        return NULL;
    if (n < 0)
        return raise_status(module, SM_ERR_BAD_COUNT, "vertex_count", (size_t)-1);
    Py_buffer v[3];
    array_spec specs[3] = {{"boundary", 'i', 2, {ANY, 2}, 0}, {"vertices", 'i', 1, {ANY}, 1},
                           {"loop_ends", 'i', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    specs[1].shape[0] = specs[2].shape[0] = v[0].shape[0];
    if (get_arrays(objs, v, specs, 1, 3) < 0)
        return NULL;
    size_t count = 0;
    int fault = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_boundary_loops(v[1].buf, v[2].buf, &count, &fault, v[0].buf,
                               (size_t)v[0].shape[0], (size_t)n);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_BAD_COUNT ? "vertex_count" : "boundary", (size_t)-1);
    return Py_BuildValue("ni", (Py_ssize_t)count, fault);
}

PyDoc_STRVAR(nearest_on_loops_doc,
             "nearest_on_loops(points, loop_points, loop_ends, which, fraction)\n\n"
             "For `points` (k, 3) float64, write into `which` (k,) int32 the closed polyline\n"
             "of `loop_points` (p, 3) float64, polyline l ending before point loop_ends[l]\n"
             "((l,) int32), whose nearest point is nearest, and into `fraction` (k,) float64\n"
             "where along it that point lies, as a fraction of its length.");

static PyObject *py_nearest_on_loops(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"points", "loop_points", "loop_ends", "which", "fraction", NULL};
    PyObject *objs[5];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &objs[4]))
        return NULL;
    Py_buffer v[5];
    array_spec specs[5] = {{"points", 'd', 2, {ANY, 3}, 0}, {"loop_points", 'd', 2, {ANY, 3}, 0},
                           {"loop_ends", 'i', 1, {ANY}, 0}, {"which", 'i', 1, {ANY}, 1},
                           {"fraction", 'd', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    specs[3].shape[0] = specs[4].shape[0] = v[0].shape[0];
    if (get_arrays(objs, v, specs, 1, 5) < 0)
        return NULL;
    size_t loop_count = (size_t)v[2].shape[0];
    const int32_t *ends = v[2].buf;
    if (loop_count && (ends[loop_count - 1] < 0 || ends[loop_count - 1] > v[1].shape[0])) {
        release_all(v, 5);
        return raise_status(module, SM_ERR_INDEX_OUT_OF_RANGE, "loop_ends", (size_t)-1);
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_nearest_on_loops(v[3].buf, v[4].buf, v[0].buf, (size_t)v[0].shape[0], v[1].buf,
                                 ends, loop_count);
    Py_END_ALLOW_THREADS
    release_all(v, 5);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_NOT_FINITE ? "points and loop_points" : "loop_ends",
                            (size_t)-1);
    Py_RETURN_NONE;
}

#define GRAPH_CAPSULE "seqmorph._core.vertex_graph"

static void free_graph_capsule(PyObject *capsule)
{
    sm_vertex_graph_free(PyCapsule_GetPointer(capsule, GRAPH_CAPSULE));
}

PyDoc_STRVAR(vertex_graph_doc,
             "vertex_graph(vertex_count, edges)\n\n"
             "The `vertex_count` vertices and `edges` (e, 2) int32 between them, as a capsule\n"
             "for enclosed_parts.");

static PyObject *py_vertex_graph(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertex_count", "edges", NULL};
    Py_ssize_t n;
    PyObject *edges;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "nO", keywords, &n, &edges))
        return NULL;
    if (n < 0)
        return raise_status(module, SM_ERR_BAD_COUNT, "vertex_count", (size_t)-1);
    Py_buffer v[1];
    Py_ssize_t eshape[2] = {ANY, 2};
    if (get_array(edges, &v[0], "edges", 'i', 2, eshape, 0) < 0)
        return NULL;
    sm_vertex_graph *graph = NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_vertex_graph_build(&graph, (size_t)n, v[0].buf, (size_t)v[0].shape[0]);
    Py_END_ALLOW_THREADS
    release_all(v, 1);
    if (status != SM_OK)
        return raise_status(module, status, status == SM_ERR_BAD_COUNT ? "vertex_count" : "edges",
                            (size_t)-1);
    PyObject *result = PyCapsule_New(graph, GRAPH_CAPSULE, free_graph_capsule);
    if (!result)
        sm_vertex_graph_free(graph);
    return result;
}

/* The graph in a capsule from vertex_graph, or NULL with TypeError set. */
static const sm_vertex_graph *graph_of(PyObject *capsule)
{
    if (PyCapsule_IsValid(capsule, GRAPH_CAPSULE))
        return PyCapsule_GetPointer(capsule, GRAPH_CAPSULE);
    PyErr_SetString(PyExc_TypeError, "graph: expected a capsule from vertex_graph");
    return NULL;
}

PyDoc_STRVAR(enclosed_parts_doc,
             "enclosed_parts(graph, inside, held, limit, enclosed)\n\n"
             "Mark in `enclosed` (v,) bool the vertices outside `inside` (v,) bool in a part\n"
             "the inside encloses, of fewer than `limit` vertices and holding no `held` (v,)\n"
             "bool vertex (see seqmorph.h).");

static PyObject *py_enclosed_parts(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"graph", "inside", "held", "limit", "enclosed", NULL};
    PyObject *capsule, *objs[3];
    double limit;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOdO", keywords, &capsule, &objs[0],
                                     &objs[1], &limit, &objs[2]))
        return NULL;
    const sm_vertex_graph *graph = graph_of(capsule);
    if (!graph)
        return NULL;
    Py_ssize_t n = (Py_ssize_t)sm_vertex_graph_vertex_count(graph);
    Py_buffer v[3];
    const array_spec specs[3] = {{"inside", '?', 1, {n}, 0}, {"held", '?', 1, {n}, 0},
                                 {"enclosed", '?', 1, {n}, 1}};
    if (get_arrays(objs, v, specs, 0, 3) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_enclosed_parts(graph, v[0].buf, v[1].buf, limit, v[2].buf);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status, "enclosed_parts", (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(vertex_graph_grow_doc,
             "vertex_graph_grow(graph, local_of, ids, rings, reached)\n\n"
             "Mark in `reached` (k,) bool every vertex of the part `ids` (k,) int32 (each\n"
             "graph vertex's place in it `local_of` (n,) int32, -1 outside) within `rings`\n"
             "edges of one already reached, through the part only.");

static PyObject *py_vertex_graph_grow(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"graph", "local_of", "ids", "rings", "reached", NULL};
    PyObject *capsule, *objs[3];
    Py_ssize_t rings;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOnO", keywords, &capsule, &objs[0],
                                     &objs[1], &rings, &objs[2]))
        return NULL;
    const sm_vertex_graph *graph = graph_of(capsule);
    if (!graph)
        return NULL;
    if (rings < 0)
        return raise_status(module, SM_ERR_BAD_COUNT, "rings", (size_t)-1);
    Py_ssize_t n = (Py_ssize_t)sm_vertex_graph_vertex_count(graph);
    Py_buffer v[3];
    array_spec specs[3] = {{"local_of", 'i', 1, {n}, 0}, {"ids", 'i', 1, {ANY}, 0},
                           {"reached", '?', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 2) < 0)
        return NULL;
    specs[2].shape[0] = v[1].shape[0];
    if (get_arrays(objs, v, specs, 2, 3) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_vertex_graph_grow(graph, v[0].buf, v[1].buf, (size_t)v[1].shape[0],
                                  (size_t)rings, v[2].buf);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status, "ids", (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(surface_normals_doc,
             "surface_normals(vertices, faces, face_normals, vertex_normals)\n\n"
             "Write the unit normals of the mesh `vertices` (n, 3) float64, `faces` (m, 3)\n"
             "int32: each face's into `face_normals` (m, 3) float64, each vertex's area-\n"
             "weighted one into `vertex_normals` (n, 3) float64; either may be None.");

static PyObject *py_surface_normals(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "faces", "face_normals", "vertex_normals", NULL};
    PyObject *objs[4];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3]))
        return NULL;
    Py_buffer v[4];
    array_spec specs[4] = {{"vertices", 'd', 2, {ANY, 3}, 0}, {"faces", 'i', 2, {ANY, 3}, 0},
                           {"face_normals", 'd', 2, {ANY, 3}, 1},
                           {"vertex_normals", 'd', 2, {ANY, 3}, 1}};
    if (get_arrays(objs, v, specs, 0, 2) < 0)
        return NULL;
    specs[2].shape[0] = v[1].shape[0];
    specs[3].shape[0] = v[0].shape[0];
    /* the outputs asked for, packed after the inputs */
    int held = 2;
    double *out[2] = {NULL, NULL};
    for (int i = 0; i < 2; i++) {
        if (objs[2 + i] == Py_None)
            continue;
        if (get_array(objs[2 + i], &v[held], specs[2 + i].name, 'd', 2, specs[2 + i].shape, 1) <
            0) {
            release_all(v, held);
            return NULL;
        }
        out[i] = v[held++].buf;
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_surface_normals(out[0], out[1], v[0].buf, (size_t)v[0].shape[0], v[1].buf,
                                (size_t)v[1].shape[0]);
    Py_END_ALLOW_THREADS
    release_all(v, held);
    if (status != SM_OK)
        return raise_status(module, status, "faces", (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(plane_doubled_areas_doc,
             "plane_doubled_areas(uv, faces, areas)\n\n"
             "Write each triangle's doubled signed area (counter-clockwise positive) of the\n"
             "plane mesh `uv` (n, 2) float64, `faces` (m, 3) int32 into `areas` (m,) float64.");

static PyObject *py_plane_doubled_areas(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"uv", "faces", "areas", NULL};
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO", keywords, &objs[0], &objs[1],
                                     &objs[2]))
        return NULL;
    Py_buffer v[3];
    array_spec specs[3] = {{"uv", 'd', 2, {ANY, 2}, 0}, {"faces", 'i', 2, {ANY, 3}, 0},
                           {"areas", 'd', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 2) < 0)
        return NULL;
    specs[2].shape[0] = v[1].shape[0];
    if (get_arrays(objs, v, specs, 2, 3) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_plane_doubled_areas(v[2].buf, v[0].buf, (size_t)v[0].shape[0], v[1].buf,
                                    (size_t)v[1].shape[0]);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status, "faces", (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(barycentric_doc,
             "barycentric(points, vertices, corners, weights)\n\n"
             "Write the barycentric coordinates of `points` (k, d) float64 in their\n"
             "triangles `corners` (k, 3) int32 of `vertices` (n, d) float64, d 2 or 3,\n"
             "into `weights` (k, 3) float64.");

static PyObject *py_barycentric(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"points", "vertices", "corners", "weights", NULL};
    PyObject *objs[4];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3]))
        return NULL;
    Py_buffer v[4];
    array_spec specs[4] = {{"points", 'd', 2, {ANY, ANY}, 0}, {"vertices", 'd', 2, {ANY, ANY}, 0},
                           {"corners", 'i', 2, {ANY, 3}, 0}, {"weights", 'd', 2, {ANY, 3}, 1}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    Py_ssize_t count = v[0].shape[0], dimension = v[0].shape[1];
    specs[1].shape[1] = dimension;
    specs[2].shape[0] = specs[3].shape[0] = count;
    if (get_arrays(objs, v, specs, 1, 4) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    /* any other dimension is refused whole, not cut to an int */
    status = sm_barycentric_coordinates(v[3].buf, v[0].buf, v[1].buf, (size_t)v[1].shape[0],
                                        v[2].buf, (size_t)count,
                                        dimension == 2 || dimension == 3 ? (int)dimension : 0);
    Py_END_ALLOW_THREADS
    release_all(v, 4);
    if (status != SM_OK)
        return raise_status(module, status, status == SM_ERR_BAD_COUNT ? "points" : "corners",
                            (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(mean_value_weights_doc,
             "mean_value_weights(vertices, faces, rows, cols, weights)\n\n"
             "Write Floater's mean value weights of the patch (`vertices` (n, 3) float64,\n"
             "`faces` (m, 3) int32) into `rows`, `cols` (6 m,) int32 and `weights` (6 m,)\n"
             "float64 (see seqmorph.h for their order).");

static PyObject *py_mean_value_weights(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "faces", "rows", "cols", "weights", NULL};
    PyObject *objs[5];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &objs[4]))
        return NULL;
    Py_buffer v[5];
    array_spec specs[5] = {{"vertices", 'd', 2, {ANY, 3}, 0}, {"faces", 'i', 2, {ANY, 3}, 0},
                           {"rows", 'i', 1, {ANY}, 1}, {"cols", 'i', 1, {ANY}, 1},
                           {"weights", 'd', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 2) < 0)
        return NULL;
    specs[2].shape[0] = specs[3].shape[0] = specs[4].shape[0] = 6 * v[1].shape[0];
    if (get_arrays(objs, v, specs, 2, 5) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_mean_value_weights(v[2].buf, v[3].buf, v[4].buf, v[0].buf, (size_t)v[0].shape[0],
                                   v[1].buf, (size_t)v[1].shape[0]);
    Py_END_ALLOW_THREADS
    release_all(v, 5);
    if (status != SM_OK)
        return raise_status(module, status, status == SM_ERR_NOT_FINITE ? "vertices" : "faces",
                            (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(place_by_weights_doc,
             "place_by_weights(uv, placed, rows, cols, weights, symmetric)\n\n"
             "Move every `placed` (n,) bool vertex of `uv` (n, 2) float64, in place, to the\n"
             "weighted mean of its neighbours over the entries `rows`, `cols` (e,) int32 and\n"
             "`weights` (e,) float64, the others held (see seqmorph.h).");

static PyObject *py_place_by_weights(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"uv", "placed", "rows", "cols", "weights", "symmetric", NULL};
    PyObject *objs[5];
    int symmetric;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOOp", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &objs[4], &symmetric))
        return NULL;
    Py_buffer v[5];
    array_spec specs[5] = {{"uv", 'd', 2, {ANY, 2}, 1}, {"placed", '?', 1, {ANY}, 0},
                           {"rows", 'i', 1, {ANY}, 0}, {"cols", 'i', 1, {ANY}, 0},
                           {"weights", 'd', 1, {ANY}, 0}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    specs[1].shape[0] = v[0].shape[0];
    if (get_arrays(objs, v, specs, 1, 3) < 0)
        return NULL;
    specs[3].shape[0] = specs[4].shape[0] = v[2].shape[0]; /* one per entry, as rows */
    if (get_arrays(objs, v, specs, 3, 5) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_place_by_weights(v[0].buf, (size_t)v[0].shape[0], v[1].buf, v[2].buf, v[3].buf,
                                 v[4].buf, (size_t)v[2].shape[0], symmetric);
    Py_END_ALLOW_THREADS
    release_all(v, 5);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "rows and cols"
                            : status == SM_ERR_NOT_FINITE       ? "uv and weights"
                            : status == SM_ERR_BAD_COUNT        ? "uv"
                                                                : "place_by_weights",
                            (size_t)-1);
    Py_RETURN_NONE;
}

/* The positions (n, F, 3) float64 and edges (e, 2) int32 of objs[0] and
 * objs[1] into v[0] and v[1], as the edge kernels take them; -1 (raised,
 * nothing held) when either is refused. */
static int get_positions_and_edges(PyObject *const *objs, Py_buffer *v)
{
    Py_ssize_t pshape[3] = {ANY, ANY, 3}, eshape[2] = {ANY, 2};
    if (get_array(objs[0], &v[0], "positions", 'd', 3, pshape, 0) < 0)
        return -1;
    if (get_array(objs[1], &v[1], "edges", 'i', 2, eshape, 0) < 0) {
        release_all(v, 1);
        return -1;
    }
    return 0;
}

PyDoc_STRVAR(edges_beyond_doc,
             "edges_beyond(positions, edges, rest_squares, low, high, out_edges, out_frames)\n"
             "-> int\n\n"
             "The (edge, frame) pairs of `edges` (e, 2) int32 whose squared length in\n"
             "`positions` (n, F, 3) float64 (each vertex's frames side by side) leaves\n"
             "[low[f], high[f]] ((F,) float64 each) times `rest_squares` (e,) float64, or is\n"
             "NaN: the first of them written into out_edges and out_frames (k,) int32, edge by\n"
             "edge; returns how many there are in all.");

static PyObject *py_edges_beyond(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"positions", "edges", "rest_squares", "low", "high",
                               "out_edges", "out_frames", NULL};
    PyObject *objs[7];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &objs[4], &objs[5], &objs[6]))
        return NULL;
    Py_buffer v[7];
    if (get_positions_and_edges(objs, v) < 0)
        return NULL;
    Py_ssize_t rshape[1] = {v[1].shape[0]}, fshape[1] = {v[0].shape[1]}, oshape[1] = {ANY};
    const char *names[7] = {"positions", "edges", "rest_squares", "low", "high", "out_edges",
                            "out_frames"};
    for (int k = 2; k < 7; k++) {
        int out = k >= 5;
        if (get_array(objs[k], &v[k], names[k], out ? 'i' : 'd', 1,
                      k == 2 ? rshape : out ? oshape : fshape, out) < 0) {
            release_all(v, k);
            return NULL;
        }
    }
    if (v[5].shape[0] != v[6].shape[0]) {
        PyErr_Format(PyExc_ValueError, "out_frames: must have the %zd entries of out_edges, "
                     "got %zd", v[5].shape[0], v[6].shape[0]);
        release_all(v, 7);
        return NULL;
    }
    size_t found = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_edges_beyond(v[0].buf, (size_t)v[0].shape[0], (size_t)v[0].shape[1], v[1].buf,
                             (size_t)v[1].shape[0], v[2].buf, v[3].buf, v[4].buf,
                             (size_t)v[5].shape[0], v[5].buf, v[6].buf, &found);
    Py_END_ALLOW_THREADS
    release_all(v, 7);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "edges"
                            : status == SM_ERR_NOT_FINITE ? "rest_squares, low or high"
                                                          : "positions",
                            (size_t)-1);
    return PyLong_FromSize_t(found);
}

PyDoc_STRVAR(edge_length_totals_doc,
             "edge_length_totals(positions, edges, totals)\n\n"
             "Write each frame's sum of the lengths of `edges` (e, 2) int32 in `positions`\n"
             "(n, F, 3) float64 (each vertex's frames side by side) into `totals` (F,) float64.");

static PyObject *py_edge_length_totals(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"positions", "edges", "totals", NULL};
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO", keywords, &objs[0], &objs[1],
                                     &objs[2]))
        return NULL;
    Py_buffer v[3];
    if (get_positions_and_edges(objs, v) < 0)
        return NULL;
    Py_ssize_t tshape[1] = {v[0].shape[1]};
    if (get_array(objs[2], &v[2], "totals", 'd', 1, tshape, 1) < 0) {
        release_all(v, 2);
        return NULL;
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_edge_length_totals(v[0].buf, (size_t)v[0].shape[0], (size_t)v[0].shape[1],
                                   v[1].buf, (size_t)v[1].shape[0], v[2].buf);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "edges" : "positions",
                            (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(edge_path_distances_doc,
             "edge_path_distances(vertices, edges, seeds, start, limit, distance)\n\n"
             "Write into `distance` (n,) float64 each vertex's shortest path length along\n"
             "`edges` (e, 2) int32 of `vertices` (n, 3) float64 from any of `seeds` (k,) int32,\n"
             "seed i being start[i] ((k,) float64) away from where the paths begin; inf where\n"
             "no path is shorter than `limit`.");

static PyObject *py_edge_path_distances(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "edges", "seeds", "start", "limit", "distance", NULL};
    PyObject *objs[5];
    double limit;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOdO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &limit, &objs[4]))
        return NULL;
    Py_buffer v[5];
    array_spec specs[5] = {{"vertices", 'd', 2, {ANY, 3}, 0}, {"edges", 'i', 2, {ANY, 2}, 0},
                           {"seeds", 'i', 1, {ANY}, 0}, {"start", 'd', 1, {ANY}, 0},
                           {"distance", 'd', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 3) < 0)
        return NULL;
    specs[3].shape[0] = v[2].shape[0];
    specs[4].shape[0] = v[0].shape[0];
    if (get_arrays(objs, v, specs, 3, 5) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_edge_path_distances(v[4].buf, v[0].buf, (size_t)v[0].shape[0], v[1].buf,
                                    (size_t)v[1].shape[0], v[2].buf, v[3].buf,
                                    (size_t)v[2].shape[0], limit);
    Py_END_ALLOW_THREADS
    release_all(v, 5);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "edges" : "vertices",
                            (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(fold_depths_doc,
             "fold_depths(points, along, queries, pool, near, depth)\n\n"
             "Write into `depth` (k,) float64, for each of `queries` (k,) int32, the most by\n"
             "which a vertex of `pool` (p,) int32 of `points` (n, 3) float64 nearer than `near`\n"
             "to it is farther along the surface (`along` (n,) float64), beyond their distance\n"
             "apart; 0 where none is.");

static PyObject *py_fold_depths(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"points", "along", "queries", "pool", "near", "depth", NULL};
    PyObject *objs[5];
    double near;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOdO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &near, &objs[4]))
        return NULL;
    Py_buffer v[5];
    array_spec specs[5] = {{"points", 'd', 2, {ANY, 3}, 0}, {"along", 'd', 1, {ANY}, 0},
                           {"queries", 'i', 1, {ANY}, 0}, {"pool", 'i', 1, {ANY}, 0},
                           {"depth", 'd', 1, {ANY}, 1}};
    if (get_arrays(objs, v, specs, 0, 1) < 0)
        return NULL;
    specs[1].shape[0] = v[0].shape[0];
    if (get_arrays(objs, v, specs, 1, 4) < 0)
        return NULL;
    specs[4].shape[0] = v[2].shape[0];
    if (get_arrays(objs, v, specs, 4, 5) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_fold_depths(v[4].buf, v[0].buf, (size_t)v[0].shape[0], v[1].buf, v[2].buf,
                            (size_t)v[2].shape[0], v[3].buf, (size_t)v[3].shape[0], near);
    Py_END_ALLOW_THREADS
    release_all(v, 5);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "queries and pool"
                                                                : "points, along and near",
                            (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(edge_lengths_doc,
             "edge_lengths(positions, edges, lengths)\n\n"
             "Write the length of each of `edges` (e, 2) int32 in each frame of `positions`\n"
             "(n, F, 3) float64 (each vertex's frames side by side) into `lengths` (e, F)\n"
             "float64.");

static PyObject *py_edge_lengths(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"positions", "edges", "lengths", NULL};
    PyObject *objs[3];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOO", keywords, &objs[0], &objs[1],
                                     &objs[2]))
        return NULL;
    Py_buffer v[3];
    if (get_positions_and_edges(objs, v) < 0)
        return NULL;
    Py_ssize_t lshape[2] = {v[1].shape[0], v[0].shape[1]};
    if (get_array(objs[2], &v[2], "lengths", 'd', 2, lshape, 1) < 0) {
        release_all(v, 2);
        return NULL;
    }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_edge_lengths(v[0].buf, (size_t)v[0].shape[0], (size_t)v[0].shape[1], v[1].buf,
                             (size_t)v[1].shape[0], v[2].buf);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "edges" : "positions",
                            (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(svd3_doc,
             "svd3(matrices, u, s, vt)\n\n"
             "The singular value decompositions matrices[k] = u[k] diag(s[k]) vt[k] of\n"
             "`matrices` (k, 3, 3) float64, written into u and vt (k, 3, 3) and s (k, 3) float64:\n"
             "s descending and >= 0, u and vt orthogonal.");

static PyObject *py_svd3(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"matrices", "u", "s", "vt", NULL};
    PyObject *objs[4];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3]))
        return NULL;
    Py_buffer v[4];
    Py_ssize_t mshape[3] = {ANY, 3, 3};
    if (get_array(objs[0], &v[0], "matrices", 'd', 3, mshape, 0) < 0)
        return NULL;
    Py_ssize_t k = v[0].shape[0], square[3] = {k, 3, 3}, triple[2] = {k, 3};
    static const char *names[] = {"u", "s", "vt"};
    for (int i = 1; i < 4; i++)
        if (get_array(objs[i], &v[i], names[i - 1], 'd', i == 2 ? 2 : 3,
                      i == 2 ? triple : square, 1) < 0) {
            release_all(v, i);
            return NULL;
        }
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_svd3(v[1].buf, v[2].buf, v[3].buf, v[0].buf, (size_t)k);
    Py_END_ALLOW_THREADS
    release_all(v, 4);
    if (status != SM_OK)
        return raise_status(module, status, "matrices", (size_t)-1);
    Py_RETURN_NONE;
}

/* The buffers of a feature mesh (objs[0..7]: vertices, faces, face_normals,
 * sides, edge_start, edge_faces, vertex_start, vertex_faces) into v[0..7]
 * and `mesh`; on failure none is held. */
static int get_feature_mesh(PyObject **objs, Py_buffer *v, sm_feature_mesh *mesh)
{
    array_spec specs[8] = {{"vertices", 'd', 2, {ANY, 3}, 0}, {"faces", 'i', 2, {ANY, 3}, 0},
                           {"face_normals", 'd', 2, {ANY, 3}, 0}, {"sides", 'i', 2, {ANY, 3}, 0},
                           {"edge_start", 'i', 1, {ANY}, 0}, {"edge_faces", 'i', 1, {ANY}, 0},
                           {"vertex_start", 'i', 1, {ANY}, 0},
                           {"vertex_faces", 'i', 1, {ANY}, 0}};
    if (get_arrays(objs, v, specs, 0, 2) < 0)
        return -1;
    /* the other shapes follow from the vertices' and the faces' counts */
    Py_ssize_t n = v[0].shape[0], m = v[1].shape[0];
    specs[2].shape[0] = specs[3].shape[0] = m;
    specs[6].shape[0] = n + 1;
    if (get_arrays(objs, v, specs, 2, 8) < 0)
        return -1;
    if (v[4].shape[0] < 1) {
        PyErr_SetString(PyExc_ValueError, "edge_start: needs at least one entry");
        release_all(v, 8);
        return -1;
    }
    sm_feature_mesh got = {v[0].buf, (size_t)n, v[1].buf, v[2].buf, (size_t)m, v[3].buf,
                           v[4].buf, (size_t)v[4].shape[0] - 1, v[5].buf, (size_t)v[5].shape[0],
                           v[6].buf, v[7].buf, (size_t)v[7].shape[0]};
    *mesh = got;
    return 0;
}

#define FEATURE_MESH_ARGUMENTS                                                              \
    "vertices, faces, face_normals, sides, edge_start, edge_faces, vertex_start, vertex_faces"
#define FEATURE_MESH_DOC                                                                    \
    "The mesh: `vertices` (n, 3) float64, `faces` (m, 3) int32, their unit `face_normals`\n" \
    "(m, 3) float64, each face's sides (m, 3) int32 as edges, the faces around each edge\n"  \
    "(edge_start (e + 1,), edge_faces) and around each vertex (vertex_start (n + 1,),\n"     \
    "vertex_faces), all int32, in faces_around's layout."

PyDoc_STRVAR(feature_normals_doc,
             "feature_normals(" FEATURE_MESH_ARGUMENTS ", points, point_faces, normals)\n\n"
             "Write into `normals` (k, 3) float64 the pseudo-normal of the mesh at `points`\n"
             "(k, 3) float64 lying on faces `point_faces` (k,) int32.\n" FEATURE_MESH_DOC);

static PyObject *py_feature_normals(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"vertices", "faces", "face_normals", "sides", "edge_start",
                               "edge_faces", "vertex_start", "vertex_faces", "points",
                               "point_faces", "normals", NULL};
    PyObject *objs[11];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOOOOOOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &objs[4], &objs[5], &objs[6], &objs[7],
                                     &objs[8], &objs[9], &objs[10]))
        return NULL;
    Py_buffer v[11];
    sm_feature_mesh mesh;
    if (get_feature_mesh(objs, v, &mesh) < 0)
        return NULL;
    array_spec specs[11] = {[8] = {"points", 'd', 2, {ANY, 3}, 0},
                            [9] = {"point_faces", 'i', 1, {ANY}, 0},
                            [10] = {"normals", 'd', 2, {ANY, 3}, 1}};
    if (get_arrays(objs, v, specs, 8, 9) < 0)
        return NULL;
    Py_ssize_t k = v[8].shape[0];
    specs[9].shape[0] = specs[10].shape[0] = k;
    if (get_arrays(objs, v, specs, 9, 11) < 0)
        return NULL;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_feature_normals(v[10].buf, &mesh, v[8].buf, v[9].buf, (size_t)k);
    Py_END_ALLOW_THREADS
    release_all(v, 11);
    if (status != SM_OK)
        return raise_status(module, status, "point_faces or the adjacency", (size_t)-1);
    Py_RETURN_NONE;
}

PyDoc_STRVAR(faces_against_doc,
             "faces_against(tree, " FEATURE_MESH_ARGUMENTS ",\n"
             "              triangle_vertices, triangles, corner_faces, against)\n\n"
             "Write into `against` (k,) int32 1 for each of `triangles` (k, 3) int32 of\n"
             "`triangle_vertices` (p, 3) float64 whose right-hand normal points against the\n"
             "mesh's pseudo-normal at the point of `tree` (a triangle_tree of the mesh) nearest\n"
             "its centre, else 0; corner_faces: None or (k, 3) int32, the mesh's faces the\n"
             "triangles' corners lie on (-1 where not known): one face under all three, the\n"
             "centre on it and inside it, gives that face's normal without a search.\n"
             FEATURE_MESH_DOC);

static PyObject *py_faces_against(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"tree", "vertices", "faces", "face_normals", "sides",
                               "edge_start", "edge_faces", "vertex_start", "vertex_faces",
                               "triangle_vertices", "triangles", "corner_faces", "against",
                               NULL};
    PyObject *capsule, *objs[12];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOOOOOOOOOO", keywords, &capsule,
                                     &objs[0], &objs[1], &objs[2], &objs[3], &objs[4], &objs[5],
                                     &objs[6], &objs[7], &objs[8], &objs[9], &objs[10],
                                     &objs[11]))
        return NULL;
    sm_triangle_tree *tree = tree_of(capsule);
    if (!tree)
        return NULL;
    Py_buffer v[12];
    sm_feature_mesh mesh;
    if (get_feature_mesh(objs, v, &mesh) < 0)
        return NULL;
    int held = 8;
    Py_ssize_t vshape[2] = {ANY, 3}, tshape[2] = {ANY, 3};
    if (get_array(objs[8], &v[held], "triangle_vertices", 'd', 2, vshape, 0) < 0)
        goto fail;
    held++;
    if (get_array(objs[9], &v[held], "triangles", 'i', 2, tshape, 0) < 0)
        goto fail;
    held++;
    Py_ssize_t k = v[9].shape[0], kshape[1] = {k}, cornershape[2] = {k, 3};
    int hinted = objs[10] != Py_None;
    if (hinted) {
        if (get_array(objs[10], &v[held], "corner_faces", 'i', 2, cornershape, 0) < 0)
            goto fail;
        held++;
    }
    if (get_array(objs[11], &v[held], "against", 'i', 1, kshape, 1) < 0)
        goto fail;
    held++;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_faces_against(v[held - 1].buf, tree, &mesh, v[8].buf, (size_t)v[8].shape[0],
                              v[9].buf, (size_t)k, hinted ? v[10].buf : NULL);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK) {
        result = Py_None;
        Py_INCREF(result);
    } else if (!raise_if_not_finite(module, &v[8], "triangle_vertices", 3)) {
        raise_status(module, status, "triangles, the tree or the adjacency", (size_t)-1);
    }
    release_all(v, held);
    return result;
fail:
    release_all(v, held);
    return NULL;
}

PyDoc_STRVAR(plane_sections_doc,
             "plane_sections(distance, faces, point_edges, point_t, chain_ends, chain_closed)\n"
             "-> (points, chains)\n\n"
             "The cut of the mesh `faces` (m, 3) int32 by the plane at signed `distance` (n,)\n"
             "float64 from each vertex, as chains of points on edges: written into\n"
             "point_edges (2m, 2) int32, point_t (2m,) float64, and per chain its end\n"
             "chain_ends (m,) int32 and chain_closed (m,) int32; returns how many points and\n"
             "chains were written.");

static PyObject *py_plane_sections(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"distance", "faces", "point_edges", "point_t", "chain_ends",
                               "chain_closed", NULL};
    PyObject *objs[6];
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOOOO", keywords, &objs[0], &objs[1],
                                     &objs[2], &objs[3], &objs[4], &objs[5]))
        return NULL;
    Py_buffer v[6];
    Py_ssize_t dshape[1] = {ANY}, fshape[2] = {ANY, 3};
    if (get_array(objs[0], &v[0], "distance", 'd', 1, dshape, 0) < 0)
        return NULL;
    if (get_array(objs[1], &v[1], "faces", 'i', 2, fshape, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    /* The outputs: 2 points a face at most, a chain a face. */
    Py_ssize_t m = v[1].shape[0];
    Py_ssize_t shapes[4][2] = {{2 * m, 2}, {2 * m}, {m}, {m}};
    static const char *names[] = {"point_edges", "point_t", "chain_ends", "chain_closed"};
    static const char types[] = {'i', 'd', 'i', 'i'};
    for (int a = 0; a < 4; a++) {
        if (get_array(objs[2 + a], &v[2 + a], names[a], types[a], a == 0 ? 2 : 1, shapes[a],
                      1) < 0) {
            release_all(v, 2 + a);
            return NULL;
        }
    }
    size_t points = 0, chains = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_plane_sections(v[2].buf, v[3].buf, v[4].buf, v[5].buf, &points, &chains,
                               v[0].buf, (size_t)v[0].shape[0], v[1].buf, (size_t)m);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK)
        result = Py_BuildValue("nn", (Py_ssize_t)points, (Py_ssize_t)chains);
    else
        raise_status(module, status,
                     status == SM_ERR_INDEX_OUT_OF_RANGE ? "faces"
                     : status == SM_ERR_NO_MEMORY        ? "plane_sections"
                                                         : "distance",
                     (size_t)-1);
    release_all(v, 6);
    return result;
}

PyDoc_STRVAR(untangle_plane_doc,
             "untangle_plane(uv, faces, movable, min_area, smoothing, sweeps) -> int\n\n"
             "Move the vertices of the plane mesh uv (n, 2) float64 (in place) whose\n"
             "`movable` (n,) int32 is not 0, so that its triangles `faces` (m, 3) int32 reach\n"
             "a doubled area of `min_area`; return how many are still folded.");

static PyObject *py_untangle_plane(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"uv", "faces", "movable", "min_area", "smoothing", "sweeps",
                               NULL};
    PyObject *objs[3];
    double min_area, smoothing;
    Py_ssize_t sweeps;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOOddn", keywords, &objs[0], &objs[1],
                                     &objs[2], &min_area, &smoothing, &sweeps))
        return NULL;
    if (sweeps < 0) {
        PyErr_SetString(PyExc_ValueError, "sweeps: must not be negative");
        return NULL;
    }
    Py_buffer v[3];
    Py_ssize_t uv_shape[2] = {ANY, 2}, face_shape[2] = {ANY, 3};
    if (get_array(objs[0], &v[0], "uv", 'd', 2, uv_shape, 1) < 0)
        return NULL;
    Py_ssize_t movable_shape[1] = {v[0].shape[0]};
    if (get_array(objs[1], &v[1], "faces", 'i', 2, face_shape, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    if (get_array(objs[2], &v[2], "movable", 'i', 1, movable_shape, 0) < 0) {
        release_all(v, 2);
        return NULL;
    }
    size_t folded = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_untangle_plane(v[0].buf, (size_t)v[0].shape[0], v[1].buf, (size_t)v[1].shape[0],
                               v[2].buf, min_area, smoothing, (size_t)sweeps, &folded);
    Py_END_ALLOW_THREADS
    release_all(v, 3);
    if (status != SM_OK)
        return raise_status(module, status,
                            status == SM_ERR_INDEX_OUT_OF_RANGE ? "faces"
                            : status == SM_ERR_NOT_FINITE       ? "uv, min_area or smoothing"
                                                                : "uv",
                            (size_t)-1);
    return PyLong_FromSize_t(folded);
}

PyDoc_STRVAR(timewarp_doc,
             "timewarp(a, b, max_stall, window, pairs) -> int\n\n"
             "Dynamic time warping of the normalised skeleton sequences `a` (Fa, J, 3) and `b`\n"
             "(Fb, J, 3) float64: write the path's frame pairs into `pairs` (Fa + Fb - 1, 2)\n"
             "int32 and return how many there are.");

static PyObject *py_timewarp(PyObject *module, PyObject *args, PyObject *kwargs)
{
    static char *keywords[] = {"a", "b", "max_stall", "window", "pairs", NULL};
    PyObject *objs[3];
    Py_ssize_t max_stall;
    double window;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OOndO", keywords, &objs[0], &objs[1],
                                     &max_stall, &window, &objs[2]))
        return NULL;
    if (max_stall < 0 || max_stall > 64) {
        PyErr_SetString(PyExc_ValueError, "max_stall: must be 0..64");
        return NULL;
    }
    Py_buffer v[3];
    Py_ssize_t ashape[3] = {ANY, ANY, 3};
    if (get_array(objs[0], &v[0], "a", 'd', 3, ashape, 0) < 0)
        return NULL;
    Py_ssize_t bshape[3] = {ANY, v[0].shape[1], 3};
    if (get_array(objs[1], &v[1], "b", 'd', 3, bshape, 0) < 0) {
        release_all(v, 1);
        return NULL;
    }
    Py_ssize_t pshape[2] = {v[0].shape[0] + v[1].shape[0] - 1, 2};
    if (get_array(objs[2], &v[2], "pairs", 'i', 2, pshape, 1) < 0) {
        release_all(v, 2);
        return NULL;
    }
    size_t count = 0;
    sm_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sm_timewarp(v[2].buf, &count, v[0].buf, (size_t)v[0].shape[0], v[1].buf,
                         (size_t)v[1].shape[0], (size_t)v[0].shape[1], (size_t)max_stall, window);
    Py_END_ALLOW_THREADS
    PyObject *result = NULL;
    if (status == SM_OK)
        result = PyLong_FromSize_t(count);
    else if (status == SM_ERR_NOT_FINITE) {
        if (!raise_if_not_finite(module, &v[0], "a", 3 * (size_t)v[0].shape[1]))
            raise_if_not_finite(module, &v[1], "b", 3 * (size_t)v[1].shape[1]);
    } else
        raise_status(module, status, status == SM_ERR_BAD_COUNT ? "a, b" : "timewarp",
                     (size_t)-1);
    release_all(v, 3);
    return result;
}

/* ---- threads ---- */

PyDoc_STRVAR(set_threads_doc,
             "set_threads(count)\n\n"
             "The threads the kernels started from this thread use from now on (OpenMP);\n"
             "count >= 1. Returns the count in force before.");

/* The body of set_threads and set_blas_threads: `what` names the count in
 * the error, `get` and `set` read and change it. */
static PyObject *set_count(PyObject *arg, const char *what, int (*get)(void),
                           sm_status (*set)(int))
{
    long count = PyLong_AsLong(arg);
    if (count == -1 && PyErr_Occurred())
        return NULL;
    int before = get();
    if (count < 1 || count > 4096 || set((int)count) != SM_OK) {
        PyErr_Format(PyExc_ValueError, "%s: must be 1 to 4096, got %ld", what, count);
        return NULL;
    }
    return PyLong_FromLong(before);
}

static PyObject *py_set_threads(PyObject *module, PyObject *arg)
{
    (void)module;
    return set_count(arg, "threads", sm_thread_count, sm_set_thread_count);
}

PyDoc_STRVAR(set_blas_threads_doc,
             "set_blas_threads(count)\n\n"
             "The threads of OpenBLAS's pool from now on, where OpenBLAS is the BLAS\n"
             "(otherwise nothing is done); count >= 1. Returns the count in force before,\n"
             "-1 where the BLAS is not OpenBLAS.");

static PyObject *py_set_blas_threads(PyObject *module, PyObject *arg)
{
    (void)module;
    return set_count(arg, "BLAS threads", sm_blas_thread_count, sm_set_blas_thread_count);
}

/* ---- module ---- */

static PyMethodDef methods[] = {
    {"set_threads", py_set_threads, METH_O, set_threads_doc},
    {"set_blas_threads", py_set_blas_threads, METH_O, set_blas_threads_doc},
    {"mvc_weights", (PyCFunction)(void (*)(void))py_mvc_weights, METH_VARARGS | METH_KEYWORDS,
     mvc_weights_doc},
    {"cage_deform", (PyCFunction)(void (*)(void))py_cage_deform, METH_VARARGS | METH_KEYWORDS,
     cage_deform_doc},
    {"winding_numbers", (PyCFunction)(void (*)(void))py_winding_numbers,
     METH_VARARGS | METH_KEYWORDS, winding_numbers_doc},
    {"ray_hits", (PyCFunction)(void (*)(void))py_ray_hits, METH_VARARGS | METH_KEYWORDS,
     ray_hits_doc},
    {"triangle_tree", (PyCFunction)(void (*)(void))py_triangle_tree,
     METH_VARARGS | METH_KEYWORDS, triangle_tree_doc},
    {"triangle_tree_move", (PyCFunction)(void (*)(void))py_triangle_tree_move,
     METH_VARARGS | METH_KEYWORDS, triangle_tree_move_doc},
    {"triangle_tree_move_some", (PyCFunction)(void (*)(void))py_triangle_tree_move_some,
     METH_VARARGS | METH_KEYWORDS, triangle_tree_move_some_doc},
    {"triangle_tree_closest", (PyCFunction)(void (*)(void))py_triangle_tree_closest,
     METH_VARARGS | METH_KEYWORDS, triangle_tree_closest_doc},
    {"connected_components", (PyCFunction)(void (*)(void))py_connected_components,
     METH_VARARGS | METH_KEYWORDS, connected_components_doc},
    {"face_edges", (PyCFunction)(void (*)(void))py_face_edges, METH_VARARGS | METH_KEYWORDS,
     face_edges_doc},
    {"faces_around", (PyCFunction)(void (*)(void))py_faces_around,
     METH_VARARGS | METH_KEYWORDS, faces_around_doc},
    {"faces_of", (PyCFunction)(void (*)(void))py_faces_of, METH_VARARGS | METH_KEYWORDS,
     faces_of_doc},
    {"boundary_loops", (PyCFunction)(void (*)(void))py_boundary_loops,
     METH_VARARGS | METH_KEYWORDS, boundary_loops_doc},
    {"boundary_edges", (PyCFunction)(void (*)(void))py_boundary_edges,
     METH_VARARGS | METH_KEYWORDS, boundary_edges_doc},
    {"surface_normals", (PyCFunction)(void (*)(void))py_surface_normals,
     METH_VARARGS | METH_KEYWORDS, surface_normals_doc},
    {"plane_doubled_areas", (PyCFunction)(void (*)(void))py_plane_doubled_areas,
     METH_VARARGS | METH_KEYWORDS, plane_doubled_areas_doc},
    {"barycentric", (PyCFunction)(void (*)(void))py_barycentric, METH_VARARGS | METH_KEYWORDS,
     barycentric_doc},
    {"mean_value_weights", (PyCFunction)(void (*)(void))py_mean_value_weights,
     METH_VARARGS | METH_KEYWORDS, mean_value_weights_doc},
    {"place_by_weights", (PyCFunction)(void (*)(void))py_place_by_weights,
     METH_VARARGS | METH_KEYWORDS, place_by_weights_doc},
    {"nearest_on_loops", (PyCFunction)(void (*)(void))py_nearest_on_loops,
     METH_VARARGS | METH_KEYWORDS, nearest_on_loops_doc},
    {"vertex_graph", (PyCFunction)(void (*)(void))py_vertex_graph,
     METH_VARARGS | METH_KEYWORDS, vertex_graph_doc},
    {"enclosed_parts", (PyCFunction)(void (*)(void))py_enclosed_parts,
     METH_VARARGS | METH_KEYWORDS, enclosed_parts_doc},
    {"vertex_graph_grow", (PyCFunction)(void (*)(void))py_vertex_graph_grow,
     METH_VARARGS | METH_KEYWORDS, vertex_graph_grow_doc},
    {"edges_beyond", (PyCFunction)(void (*)(void))py_edges_beyond, METH_VARARGS | METH_KEYWORDS,
     edges_beyond_doc},
    {"svd3", (PyCFunction)(void (*)(void))py_svd3, METH_VARARGS | METH_KEYWORDS, svd3_doc},
    {"feature_normals", (PyCFunction)(void (*)(void))py_feature_normals,
     METH_VARARGS | METH_KEYWORDS, feature_normals_doc},
    {"faces_against", (PyCFunction)(void (*)(void))py_faces_against,
     METH_VARARGS | METH_KEYWORDS, faces_against_doc},
    {"edge_path_distances", (PyCFunction)(void (*)(void))py_edge_path_distances,
     METH_VARARGS | METH_KEYWORDS, edge_path_distances_doc},
    {"fold_depths", (PyCFunction)(void (*)(void))py_fold_depths, METH_VARARGS | METH_KEYWORDS,
     fold_depths_doc},
    {"edge_lengths", (PyCFunction)(void (*)(void))py_edge_lengths, METH_VARARGS | METH_KEYWORDS,
     edge_lengths_doc},
    {"edge_length_totals", (PyCFunction)(void (*)(void))py_edge_length_totals,
     METH_VARARGS | METH_KEYWORDS, edge_length_totals_doc},
    {"plane_sections", (PyCFunction)(void (*)(void))py_plane_sections,
     METH_VARARGS | METH_KEYWORDS, plane_sections_doc},
    {"untangle_plane", (PyCFunction)(void (*)(void))py_untangle_plane,
     METH_VARARGS | METH_KEYWORDS, untangle_plane_doc},
    {"timewarp", (PyCFunction)(void (*)(void))py_timewarp, METH_VARARGS | METH_KEYWORDS,
     timewarp_doc},
    {"cholesky_factor", (PyCFunction)(void (*)(void))py_cholesky_factor,
     METH_VARARGS | METH_KEYWORDS, cholesky_factor_doc},
    {"cholesky_refactor", py_cholesky_refactor, METH_VARARGS, cholesky_refactor_doc},
    {"rows_gram_count", py_rows_gram_count, METH_VARARGS, rows_gram_count_doc},
    {"rows_gram", py_rows_gram, METH_VARARGS, rows_gram_doc},
    {"rows_times", (PyCFunction)(void (*)(void))py_rows_times, METH_VARARGS | METH_KEYWORDS,
     rows_times_doc},
    {"lu_factor", (PyCFunction)(void (*)(void))py_lu_factor, METH_VARARGS | METH_KEYWORDS,
     lu_factor_doc},
    {"factor_solve", (PyCFunction)(void (*)(void))py_factor_solve, METH_VARARGS | METH_KEYWORDS,
     factor_solve_doc},
    {NULL, NULL, 0, NULL} /* sentinel */
};

static int module_traverse(PyObject *module, visitproc visit, void *arg)
{
    module_state *s = state_of(module);
    Py_VISIT(s->mesh_error);
    Py_VISIT(s->solver_error);
    return 0;
}

static int module_clear(PyObject *module)
{
    module_state *s = state_of(module);
    Py_CLEAR(s->mesh_error);
    Py_CLEAR(s->solver_error);
    return 0;
}

static void module_free(void *module)
{
    module_clear((PyObject *)module);
}

static struct PyModuleDef module_def = {
    PyModuleDef_HEAD_INIT, "_core",
    "C kernels of seqmorph (mean value coordinates, cage deformation, sparse solvers).",
    sizeof(module_state), methods, NULL, module_traverse, module_clear, module_free,
};

/* Exceptions live here so the kernels can raise them; seqmorph.errors
 * re-exports them beside the Python-side errors. */
PyMODINIT_FUNC PyInit__core(void)
{
    PyObject *module = PyModule_Create(&module_def);
    if (!module)
        return NULL;
    module_state *s = state_of(module);
    PyObject *base = PyErr_NewExceptionWithDoc(
        "seqmorph.SeqmorphError", "Base class of every error seqmorph raises.", NULL, NULL);
    if (!base)
        goto fail;
    PyObject *mesh_bases = PyTuple_Pack(2, base, PyExc_ValueError);
    PyObject *solver_bases = PyTuple_Pack(2, base, PyExc_ValueError);
    if (mesh_bases && solver_bases) {
        s->mesh_error = PyErr_NewExceptionWithDoc(
            "seqmorph.MeshError", "A mesh, cage or coordinate array is unusable.", mesh_bases, NULL);
        s->solver_error = PyErr_NewExceptionWithDoc(
            "seqmorph.SolverError", "A linear system is singular or not positive definite.",
            solver_bases, NULL);
    }
    Py_XDECREF(mesh_bases);
    Py_XDECREF(solver_bases);
    if (!s->mesh_error || !s->solver_error || PyModule_AddObjectRef(module, "SeqmorphError", base) < 0 ||
        PyModule_AddObjectRef(module, "MeshError", s->mesh_error) < 0 ||
        PyModule_AddObjectRef(module, "SolverError", s->solver_error) < 0 ||
        PyModule_AddIntConstant(module, "VERSION", SEQMORPH_VERSION) < 0) {
        Py_DECREF(base);
        goto fail;
    }
    Py_DECREF(base);
    return module;
fail:
    Py_DECREF(module);
    return NULL;
}
