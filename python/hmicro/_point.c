/*
 * hmicro._point: the compiled entry of a material point from Python (MaterialPoint.trial and
 * update, and MaterialPoint.compiled()). A thin translation layer over the bind(C) entry
 * hmicro_update (fortran/abi/hm_capi.f90, include/hmicro.h); no physics.
 *
 * One Point object holds PROPS, its own state (stress, STATEV, strain, DDSDDE), the outputs
 * of a trial and the kernel's details of the last refusal, all in one block of memory checked
 * once at creation. Python sees them as NumPy views made once; their base is a capsule that
 * owns the block, so the memory lives as long as the Point or any view of it, and no one can
 * resize it (a capsule exports no buffer and owns no NumPy data).
 *
 * A call checks only its arguments (the increment, and the arrays of the *_from entries):
 * float64, 1-D, NTENS (NSTATV) entries; anything else is a TypeError or ValueError before the
 * kernel is called. A refused call leaves the state as it came in (the kernel's rule, and the
 * tangent is written to the trial buffer first) and returns the status: the caller raises.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <string.h>

#ifndef NPY_NO_DEPRECATED_API
#define NPY_NO_DEPRECATED_API NPY_1_9_API_VERSION
#endif
#include <numpy/arrayobject.h>

#include "hmicro.h"

#define NTENS_MAX 6

/* The capsule that owns the block of doubles. */
static const char *BLOCK = "hmicro._point.block";

static void block_free(PyObject *cap) { PyMem_Free(PyCapsule_GetPointer(cap, BLOCK)); }

enum { V_PROPS, V_STRESS, V_STATEV, V_STRAIN, V_DDSDDE, V_TSTRESS, V_TSTATEV, V_TDDSDDE,
       V_INFO, NVIEW };

typedef struct {
    PyObject_HEAD
    int ntens, nstatv, nprops;
    int nsub;            /* sub-increments of the last successful update or commit */
    int trial_nsub;      /* of the last trial (trial, trial_from, trial_into) */
    int trial_ok;        /* the trial buffers hold a successful trial from the state */
    int commit_nsub;     /* of the trial in the trial buffers (trial_from/into do not touch it) */
    double *props, *stress, *statev, *strain, *ddsdde;
    double *tstress, *tstatev, *tddsdde, *info;
    double tdstrain[NTENS_MAX];
    PyObject *block;     /* capsule owning the memory */
    PyObject *view[NVIEW];
} PointObject;

/* ----------------------------------------------------------------- argument checks ----- */

/* dstrain into d[ntens]: a float64 1-D array of ntens entries (any stride), or a list or
 * tuple of ntens numbers. NaN and infinities go through (the kernel refuses them). */
static int get_dstrain(PyObject *o, int ntens, double *d)
{
    if (PyArray_Check(o)) {
        PyArrayObject *a = (PyArrayObject *)o;
        if (PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != ntens) {
            PyErr_Format(PyExc_ValueError, "dstrain must have %d components (a 1-D array), "
                         "got %d dimensions of %zd entries", ntens, PyArray_NDIM(a),
                         (Py_ssize_t)PyArray_SIZE(a));
            return -1;
        }
        if (PyArray_TYPE(a) != NPY_DOUBLE || !PyArray_ISNOTSWAPPED(a)) {
            PyErr_SetString(PyExc_TypeError, "dstrain must be a float64 array (native byte "
                            "order) or a sequence of numbers");
            return -1;
        }
        const char *p = PyArray_BYTES(a);
        npy_intp s = PyArray_STRIDE(a, 0);
        for (int i = 0; i < ntens; i++)
            memcpy(&d[i], p + i*s, sizeof(double));
        return 0;
    }
    if (PyList_CheckExact(o) || PyTuple_CheckExact(o)) {
        Py_ssize_t n = PySequence_Fast_GET_SIZE(o);
        if (n != ntens) {
            PyErr_Format(PyExc_ValueError, "dstrain must have %d components, got %zd", ntens, n);
            return -1;
        }
        PyObject **items = PySequence_Fast_ITEMS(o);
        for (int i = 0; i < ntens; i++) {
            PyObject *x = items[i];
            if (PyFloat_CheckExact(x)) {
                d[i] = PyFloat_AS_DOUBLE(x);
            } else if (PyLong_CheckExact(x) || PyFloat_Check(x)) {
                d[i] = PyFloat_AsDouble(x);
                if (d[i] == -1.0 && PyErr_Occurred()) {
                    /* an int beyond the float range: TypeError like any other item not taken */
                    PyErr_Clear();
                    PyErr_SetString(PyExc_TypeError, "dstrain: an item is not a float64 number");
                    return -1;
                }
            } else {
                PyErr_SetString(PyExc_TypeError, "dstrain must be a float64 array or a list or "
                                "tuple of floats and ints");
                return -1;
            }
        }
        return 0;
    }
    PyErr_SetString(PyExc_TypeError, "dstrain must be a float64 array or a list or tuple of "
                    "numbers");
    return -1;
}

/* A float64 array of n entries in one contiguous block (C order for 1-D, Fortran order for
 * the n x n DDSDDE when square != 0); writable when out != 0. Returns its data or NULL. */
static double *get_array(PyObject *o, npy_intp n, int square, int out, const char *name)
{
    if (!PyArray_Check(o)) {
        PyErr_Format(PyExc_TypeError, "%s must be a float64 NumPy array", name);
        return NULL;
    }
    PyArrayObject *a = (PyArrayObject *)o;
    int ok = PyArray_TYPE(a) == NPY_DOUBLE && PyArray_ISNOTSWAPPED(a) && PyArray_ISALIGNED(a);
    if (square)
        ok = ok && PyArray_NDIM(a) == 2 && PyArray_DIM(a, 0) == n && PyArray_DIM(a, 1) == n &&
             PyArray_IS_F_CONTIGUOUS(a);
    else
        ok = ok && PyArray_NDIM(a) == 1 && PyArray_DIM(a, 0) == n && PyArray_IS_C_CONTIGUOUS(a);
    if (!ok) {
        if (square)
            PyErr_Format(PyExc_ValueError, "%s must be a float64 (%zd, %zd) array in Fortran "
                         "order", name, (Py_ssize_t)n, (Py_ssize_t)n);
        else
            PyErr_Format(PyExc_ValueError, "%s must be a contiguous float64 array of %zd "
                         "entries", name, (Py_ssize_t)n);
        return NULL;
    }
    if (out && !PyArray_ISWRITEABLE(a)) {
        PyErr_Format(PyExc_ValueError, "%s must be writable", name);
        return NULL;
    }
    return (double *)PyArray_DATA(a);
}

static int overlap(const double *a, npy_intp na, const double *b, npy_intp nb)
{
    return a < b + nb && b < a + na;
}

/* ------------------------------------------------------------------- the kernel call --- */

/* stress0/statev0 -> stress/statev (unless the same memory), then one UMAT call. */
static int call_kernel(PointObject *self, const double *stress0, const double *statev0,
                       const double *d, double *stress, double *statev, double *ddsdde,
                       int *nsub)
{
    int status = 0;
    if (stress != stress0)
        memcpy(stress, stress0, sizeof(double)*(size_t)self->ntens);
    if (statev != statev0)
        memcpy(statev, statev0, sizeof(double)*(size_t)self->nstatv);
    hmicro_update(self->ntens, self->nstatv, self->nprops, stress, statev, ddsdde, d,
                  self->props, nsub, &status, self->info);
    return status;
}

/* ------------------------------------------------------------------- own-state entries - */

PyDoc_STRVAR(trial_doc,
"trial(dstrain) -> status\n\n"
"One UMAT call from the point's state into the trial arrays (trial_stress, trial_statev,\n"
"trial_ddsdde); the state is not changed. dstrain: float64 array (any stride) or list or\n"
"tuple of NTENS numbers. Returns the kernel's status (0: done; else refused, the trial\n"
"arrays hold the state and info the details: hmicro.kernel.api.check raises).");

static PyObject *Point_trial(PointObject *self, PyObject *dstrain)
{
    double d[NTENS_MAX];
    if (get_dstrain(dstrain, self->ntens, d) < 0)
        return NULL;
    int status = call_kernel(self, self->stress, self->statev, d, self->tstress, self->tstatev,
                             self->tddsdde, &self->trial_nsub);
    self->trial_ok = status == 0;
    self->commit_nsub = self->trial_nsub;
    memcpy(self->tdstrain, d, sizeof(double)*(size_t)self->ntens);
    return PyLong_FromLong(status);
}

PyDoc_STRVAR(update_doc,
"update(dstrain) -> status\n\n"
"One UMAT call that updates the point's state in place (stress, statev, ddsdde; strain +=\n"
"dstrain) when the kernel accepts it; when refused (status != 0) the state is left as it\n"
"came in. The trial arrays are not kept (trial_ddsdde is overwritten).");

static PyObject *Point_update(PointObject *self, PyObject *dstrain)
{
    double d[NTENS_MAX];
    int nsub = 0;
    if (get_dstrain(dstrain, self->ntens, d) < 0)
        return NULL;
    self->trial_ok = 0;
    /* in place: a refused call leaves STRESS and STATEV as they came in (the kernel's rule);
     * the tangent goes to the trial buffer and is kept only when the call succeeds */
    int status = call_kernel(self, self->stress, self->statev, d, self->stress, self->statev,
                             self->tddsdde, &nsub);
    if (status == 0) {
        memcpy(self->ddsdde, self->tddsdde, sizeof(double)*(size_t)(self->ntens*self->ntens));
        for (int i = 0; i < self->ntens; i++)
            self->strain[i] = self->strain[i] + d[i];
        self->nsub = nsub;
    }
    return PyLong_FromLong(status);
}

PyDoc_STRVAR(commit_doc,
"commit()\n\n"
"Make the last trial the point's state (stress, statev, ddsdde; strain += its dstrain).\n"
"ValueError when there is no successful trial from the current state.");

static PyObject *Point_commit(PointObject *self, PyObject *Py_UNUSED(ignored))
{
    if (!self->trial_ok) {
        PyErr_SetString(PyExc_ValueError, "commit: no successful trial from the current state "
                        "(call trial(dstrain) first; update and set_state discard a trial)");
        return NULL;
    }
    memcpy(self->stress, self->tstress, sizeof(double)*(size_t)self->ntens);
    memcpy(self->statev, self->tstatev, sizeof(double)*(size_t)self->nstatv);
    memcpy(self->ddsdde, self->tddsdde, sizeof(double)*(size_t)(self->ntens*self->ntens));
    for (int i = 0; i < self->ntens; i++)
        self->strain[i] = self->strain[i] + self->tdstrain[i];
    self->nsub = self->commit_nsub;
    self->trial_ok = 0;
    Py_RETURN_NONE;
}

/* Copy array_like `o` (n entries, converted to float64 as numpy does) into dst. */
static int copy_in(PyObject *o, double *dst, npy_intp n, int square, const char *name)
{
    PyArrayObject *a = (PyArrayObject *)PyArray_FROMANY(o, NPY_DOUBLE, 0, 0,
                                                        square ? NPY_ARRAY_FARRAY_RO
                                                               : NPY_ARRAY_CARRAY_RO);
    if (a == NULL)
        return -1;
    int ok = square ? (PyArray_NDIM(a) == 2 && PyArray_DIM(a, 0) == n && PyArray_DIM(a, 1) == n)
                    : (PyArray_NDIM(a) == 1 && PyArray_DIM(a, 0) == n);
    if (!ok) {
        if (square)
            PyErr_Format(PyExc_ValueError, "%s must be (%zd, %zd)", name, (Py_ssize_t)n,
                         (Py_ssize_t)n);
        else
            PyErr_Format(PyExc_ValueError, "%s must have %zd entries", name, (Py_ssize_t)n);
        Py_DECREF(a);
        return -1;
    }
    memcpy(dst, PyArray_DATA(a), sizeof(double)*(size_t)(square ? n*n : n));
    Py_DECREF(a);
    return 0;
}

PyDoc_STRVAR(set_state_doc,
"set_state(stress, statev, strain=None, ddsdde=None)\n\n"
"Copy a state into the point (array_like, converted to float64; strain and ddsdde are left\n"
"as they are when not given). Discards a trial.");

static PyObject *Point_set_state(PointObject *self, PyObject *args, PyObject *kw)
{
    static char *names[] = {"stress", "statev", "strain", "ddsdde", NULL};
    PyObject *s, *v, *e = Py_None, *dd = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "OO|OO:set_state", names, &s, &v, &e, &dd))
        return NULL;
    /* checked into temporaries first: a refused set_state leaves the point as it was */
    size_t n = (size_t)self->ntens, nv = (size_t)self->nstatv;
    double *tmp = PyMem_Malloc(sizeof(double)*(2*n + nv + n*n));
    if (tmp == NULL)
        return PyErr_NoMemory();
    double *ts = tmp, *te = tmp + n, *tv = tmp + 2*n, *td = tmp + 2*n + nv;
    int bad = copy_in(s, ts, (npy_intp)n, 0, "stress") < 0 ||
              copy_in(v, tv, (npy_intp)nv, 0, "statev") < 0 ||
              (e != Py_None && copy_in(e, te, (npy_intp)n, 0, "strain") < 0) ||
              (dd != Py_None && copy_in(dd, td, (npy_intp)n, 1, "ddsdde") < 0);
    if (!bad) {
        memcpy(self->stress, ts, sizeof(double)*n);
        memcpy(self->statev, tv, sizeof(double)*nv);
        if (e != Py_None)
            memcpy(self->strain, te, sizeof(double)*n);
        if (dd != Py_None)
            memcpy(self->ddsdde, td, sizeof(double)*n*n);
        self->trial_ok = 0;
    }
    PyMem_Free(tmp);
    if (bad)
        return NULL;
    Py_RETURN_NONE;
}

/* ----------------------------------------------------- entries from a given state ------ */

/* A start state argument: None for the point's own (stress: which = 0, statev: 1, strain: 2),
 * else a contiguous float64 array of that size. */
static double *state_arg(PointObject *self, PyObject *o, int which)
{
    static const char *names[] = {"stress0", "statev0", "strain0"};
    double *own[] = {self->stress, self->statev, self->strain};
    if (o == Py_None)
        return own[which];
    return get_array(o, which == 1 ? self->nstatv : self->ntens, 0, 0, names[which]);
}

PyDoc_STRVAR(update_from_doc,
"update_from(stress0, statev0, strain0, dstrain) -> (status, stress, ddsdde, nsub)\n\n"
"update(dstrain) from the given start state (None: the point's own; given arrays are\n"
"copied into the point's state first, which therefore holds them when the call is\n"
"refused). On success the state is the new one and stress and ddsdde are new arrays (copies\n"
"of it, ddsdde in Fortran order); when refused they are None and nsub 0.");

static PyObject *Point_update_from(PointObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double d[NTENS_MAX];
    if (nargs != 4) {
        PyErr_SetString(PyExc_TypeError, "update_from(stress0, statev0, strain0, dstrain): 4 "
                        "arguments");
        return NULL;
    }
    const double *src[3];
    for (int i = 0; i < 3; i++) {
        src[i] = state_arg(self, args[i], i);
        if (src[i] == NULL)
            return NULL;
    }
    if (get_dstrain(args[3], self->ntens, d) < 0)
        return NULL;
    size_t n = (size_t)self->ntens, nn = n*n;
    /* the results are allocated before anything changes: a MemoryError leaves the point as
     * it was (not updated with no way to read the update) */
    npy_intp dims[2] = {(npy_intp)n, (npy_intp)n};
    PyObject *sc = PyArray_SimpleNew(1, dims, NPY_DOUBLE);
    PyObject *dc = PyArray_New(&PyArray_Type, 2, dims, NPY_DOUBLE, NULL, NULL, 0,
                               NPY_ARRAY_F_CONTIGUOUS, NULL);
    PyObject *res = PyTuple_New(4);
    if (sc == NULL || dc == NULL || res == NULL) {
        Py_XDECREF(sc);
        Py_XDECREF(dc);
        Py_XDECREF(res);
        return NULL;
    }
    /* memmove: a given array may be a view of this point's own memory */
    memmove(self->stress, src[0], sizeof(double)*n);
    memmove(self->statev, src[1], sizeof(double)*(size_t)self->nstatv);
    memmove(self->strain, src[2], sizeof(double)*n);
    self->trial_ok = 0;
    int nsub = 0;
    int status = call_kernel(self, self->stress, self->statev, d, self->stress, self->statev,
                             self->tddsdde, &nsub);
    if (status != 0) {
        Py_DECREF(sc);
        Py_DECREF(dc);
        Py_DECREF(res);
        return Py_BuildValue("(iOOi)", status, Py_None, Py_None, 0);
    }
    memcpy(self->ddsdde, self->tddsdde, sizeof(double)*nn);
    for (size_t i = 0; i < n; i++)
        self->strain[i] = self->strain[i] + d[i];
    self->nsub = nsub;
    memcpy(PyArray_DATA((PyArrayObject *)sc), self->stress, sizeof(double)*n);
    memcpy(PyArray_DATA((PyArrayObject *)dc), self->ddsdde, sizeof(double)*nn);
    PyTuple_SET_ITEM(res, 0, PyLong_FromLong(0));
    PyTuple_SET_ITEM(res, 1, sc);
    PyTuple_SET_ITEM(res, 2, dc);
    PyTuple_SET_ITEM(res, 3, PyLong_FromLong(nsub));
    return res;
}

PyDoc_STRVAR(trial_from_doc,
"trial_from(stress0, statev0, dstrain) -> (stress, statev, ddsdde, nsub, status)\n\n"
"One UMAT call from the given state (float64 arrays of NTENS and NSTATV entries, left as\n"
"they are; None: the point's own) into three new arrays (ddsdde in Fortran order); the point's own state is not\n"
"used. The arguments and results of hmicro._kernel.hm_trial; info gets the details.");

static PyObject *Point_trial_from(PointObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double d[NTENS_MAX];
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "trial_from(stress0, statev0, dstrain): 3 arguments");
        return NULL;
    }
    const double *s0 = state_arg(self, args[0], 0);
    if (s0 == NULL)
        return NULL;
    const double *v0 = state_arg(self, args[1], 1);
    if (v0 == NULL || get_dstrain(args[2], self->ntens, d) < 0)
        return NULL;
    npy_intp n = self->ntens, nv = self->nstatv, dims2[2] = {n, n};
    PyObject *s = PyArray_SimpleNew(1, &n, NPY_DOUBLE);
    PyObject *v = PyArray_SimpleNew(1, &nv, NPY_DOUBLE);
    PyObject *dd = PyArray_New(&PyArray_Type, 2, dims2, NPY_DOUBLE, NULL, NULL, 0,
                               NPY_ARRAY_F_CONTIGUOUS, NULL);
    if (s == NULL || v == NULL || dd == NULL) {
        Py_XDECREF(s);
        Py_XDECREF(v);
        Py_XDECREF(dd);
        return NULL;
    }
    int nsub = 0;
    int status = call_kernel(self, s0, v0, d, PyArray_DATA((PyArrayObject *)s),
                             PyArray_DATA((PyArrayObject *)v), PyArray_DATA((PyArrayObject *)dd),
                             &nsub);
    self->trial_nsub = nsub;
    PyObject *res = PyTuple_New(5);
    if (res == NULL) {
        Py_DECREF(s);
        Py_DECREF(v);
        Py_DECREF(dd);
        return NULL;
    }
    PyTuple_SET_ITEM(res, 0, s);
    PyTuple_SET_ITEM(res, 1, v);
    PyTuple_SET_ITEM(res, 2, dd);
    PyTuple_SET_ITEM(res, 3, PyLong_FromLong(nsub));
    PyTuple_SET_ITEM(res, 4, PyLong_FromLong(status));
    return res;
}

PyDoc_STRVAR(trial_into_doc,
"trial_into(stress0, statev0, dstrain, stress, ddsdde, statev) -> status\n\n"
"trial_from into the caller's arrays (float64, contiguous, ddsdde (NTENS, NTENS) in Fortran\n"
"order; none may share memory with stress0, statev0 or another): no array is made. When\n"
"refused they hold the start state.");

static PyObject *Point_trial_into(PointObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    double d[NTENS_MAX];
    if (nargs != 6) {
        PyErr_SetString(PyExc_TypeError, "trial_into(stress0, statev0, dstrain, stress, "
                        "ddsdde, statev): 6 arguments");
        return NULL;
    }
    npy_intp n = self->ntens, nv = self->nstatv;
    const double *s0 = state_arg(self, args[0], 0);
    const double *v0 = s0 ? state_arg(self, args[1], 1) : NULL;
    double *s = v0 ? get_array(args[3], n, 0, 1, "out stress") : NULL;
    double *dd = s ? get_array(args[4], n, 1, 1, "out ddsdde") : NULL;
    double *v = dd ? get_array(args[5], nv, 0, 1, "out statev") : NULL;
    if (v == NULL || get_dstrain(args[2], self->ntens, d) < 0)
        return NULL;
    if (overlap(s, n, s0, n) || overlap(s, n, v0, nv) || overlap(v, nv, s0, n) ||
        overlap(v, nv, v0, nv) || overlap(dd, n*n, s0, n) || overlap(dd, n*n, v0, nv) ||
        overlap(s, n, v, nv) || overlap(s, n, dd, n*n) || overlap(v, nv, dd, n*n)) {
        PyErr_SetString(PyExc_ValueError, "the out arrays must not share memory with the "
                        "start state nor with each other");
        return NULL;
    }
    /* the kernel writes the point's info and reads its PROPS during the call */
    if (overlap(s, n, self->info, 4) || overlap(v, nv, self->info, 4) ||
        overlap(dd, n*n, self->info, 4) || overlap(s, n, self->props, self->nprops) ||
        overlap(v, nv, self->props, self->nprops) || overlap(dd, n*n, self->props, self->nprops)) {
        PyErr_SetString(PyExc_ValueError, "the out arrays must not share memory with the "
                        "point's info or props");
        return NULL;
    }
    int status = call_kernel(self, s0, v0, d, s, v, dd, &self->trial_nsub);
    return PyLong_FromLong(status);
}

/* ---------------------------------------------------------------------- the type ------- */

static PyObject *make_view(PointObject *self, double *data, int nd, npy_intp n, int fortran,
                           int writable)
{
    npy_intp dims[2] = {n, n};
    int flags = (fortran ? NPY_ARRAY_F_CONTIGUOUS : NPY_ARRAY_C_CONTIGUOUS) | NPY_ARRAY_ALIGNED;
    if (writable)
        flags |= NPY_ARRAY_WRITEABLE;
    PyObject *a = PyArray_New(&PyArray_Type, nd, dims, NPY_DOUBLE, NULL, data, 0, flags, NULL);
    if (a == NULL)
        return NULL;
    Py_INCREF(self->block);
    if (PyArray_SetBaseObject((PyArrayObject *)a, self->block) < 0) {
        Py_DECREF(a);
        return NULL;
    }
    return a;
}

/* Everything is made here (no tp_init): a Point is never seen uninitialised. */
static int Point_setup(PointObject *self, PyObject *props, int ntens, int nstatv)
{
    if (ntens != 4 && ntens != 6) {
        PyErr_Format(PyExc_ValueError, "Point: ntens must be 4 or 6, not %d", ntens);
        return -1;
    }
    if (nstatv < 1) {
        PyErr_Format(PyExc_ValueError, "Point: nstatv must be >= 1, not %d", nstatv);
        return -1;
    }
    PyArrayObject *p = (PyArrayObject *)PyArray_FROMANY(props, NPY_DOUBLE, 1, 1,
                                                        NPY_ARRAY_CARRAY_RO);
    if (p == NULL)
        return -1;
    npy_intp np_ = PyArray_DIM(p, 0);
    if (np_ < 1 || np_ > 100000) {
        Py_DECREF(p);
        PyErr_Format(PyExc_ValueError, "Point: props must have 1 to 100000 entries, not %zd",
                     (Py_ssize_t)np_);
        return -1;
    }
    size_t n = (size_t)ntens, nv = (size_t)nstatv, nn = n*n;
    size_t total = (size_t)np_ + 2*n + nv + nn + n + nv + nn + 4;
    double *mem = PyMem_Calloc(total, sizeof(double));
    if (mem == NULL) {
        Py_DECREF(p);
        PyErr_NoMemory();
        return -1;
    }
    self->block = PyCapsule_New(mem, BLOCK, block_free);
    if (self->block == NULL) {
        PyMem_Free(mem);
        Py_DECREF(p);
        return -1;
    }
    self->ntens = ntens;
    self->nstatv = nstatv;
    self->nprops = (int)np_;
    self->props = mem;
    self->stress = self->props + np_;
    self->strain = self->stress + n;
    self->statev = self->strain + n;
    self->ddsdde = self->statev + nv;
    self->tstress = self->ddsdde + nn;
    self->tstatev = self->tstress + n;
    self->tddsdde = self->tstatev + nv;
    self->info = self->tddsdde + nn;
    memcpy(self->props, PyArray_DATA(p), sizeof(double)*(size_t)np_);
    Py_DECREF(p);
    struct { double *d; int nd; npy_intp n; int f, w; } v[NVIEW] = {
        [V_PROPS] = {self->props, 1, np_, 0, 0},
        [V_STRESS] = {self->stress, 1, ntens, 0, 1},
        [V_STATEV] = {self->statev, 1, nstatv, 0, 1},
        [V_STRAIN] = {self->strain, 1, ntens, 0, 1},
        [V_DDSDDE] = {self->ddsdde, 2, ntens, 1, 1},
        [V_TSTRESS] = {self->tstress, 1, ntens, 0, 1},
        [V_TSTATEV] = {self->tstatev, 1, nstatv, 0, 1},
        [V_TDDSDDE] = {self->tddsdde, 2, ntens, 1, 1},
        [V_INFO] = {self->info, 1, 4, 0, 1},
    };
    for (int i = 0; i < NVIEW; i++) {
        self->view[i] = make_view(self, v[i].d, v[i].nd, v[i].n, v[i].f, v[i].w);
        if (self->view[i] == NULL)
            return -1;
    }
    return 0;
}

static PyObject *Point_new(PyTypeObject *type, PyObject *args, PyObject *kw)
{
    static char *names[] = {"props", "ntens", "nstatv", NULL};
    PyObject *props;
    int ntens, nstatv;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "Oii:Point", names, &props, &ntens, &nstatv))
        return NULL;
    PointObject *self = (PointObject *)type->tp_alloc(type, 0);
    if (self == NULL)
        return NULL;
    if (Point_setup(self, props, ntens, nstatv) < 0) {
        Py_DECREF(self);
        return NULL;
    }
    return (PyObject *)self;
}

static void Point_dealloc(PointObject *self)
{
    for (int i = 0; i < NVIEW; i++)
        Py_XDECREF(self->view[i]);
    Py_XDECREF(self->block);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static PyObject *get_view(PointObject *self, void *which)
{
    PyObject *v = self->view[(Py_intptr_t)which];
    Py_INCREF(v);
    return v;
}

static PyObject *get_int(PointObject *self, void *which)
{
    switch ((Py_intptr_t)which) {
    case 0: return PyLong_FromLong(self->ntens);
    case 1: return PyLong_FromLong(self->nstatv);
    case 2: return PyLong_FromLong(self->nsub);
    default: return PyLong_FromLong(self->trial_nsub);
    }
}

#define VIEW(name, i, doc) {name, (getter)get_view, NULL, PyDoc_STR(doc), (void *)(Py_intptr_t)(i)}
static PyGetSetDef Point_getset[] = {
    VIEW("props", V_PROPS, "PROPS (read-only copy)"),
    VIEW("stress", V_STRESS, "the state's stress (tension positive), a view"),
    VIEW("statev", V_STATEV, "the state's STATEV, a view"),
    VIEW("strain", V_STRAIN, "the state's strain (engineering shear), a view"),
    VIEW("ddsdde", V_DDSDDE, "the tangent of the last update or commit (Fortran order), a view"),
    VIEW("trial_stress", V_TSTRESS, "stress after the last trial, a view"),
    VIEW("trial_statev", V_TSTATEV, "STATEV after the last trial, a view"),
    VIEW("trial_ddsdde", V_TDDSDDE, "tangent of the last trial (Fortran order), a view"),
    VIEW("info", V_INFO, "the kernel's details of the last refusal (for its message), a view"),
    {"ntens", (getter)get_int, NULL, PyDoc_STR("NTENS"), (void *)0},
    {"nstatv", (getter)get_int, NULL, PyDoc_STR("NSTATV"), (void *)1},
    {"nsub", (getter)get_int, NULL, PyDoc_STR("sub-increments of the last update or commit"),
     (void *)2},
    {"trial_nsub", (getter)get_int, NULL, PyDoc_STR("sub-increments of the last trial"),
     (void *)3},
    {NULL, NULL, NULL, NULL, NULL},
};

static PyMethodDef Point_methods[] = {
    {"trial", (PyCFunction)Point_trial, METH_O, trial_doc},
    {"update", (PyCFunction)Point_update, METH_O, update_doc},
    {"commit", (PyCFunction)Point_commit, METH_NOARGS, commit_doc},
    {"set_state", (PyCFunction)(void (*)(void))Point_set_state, METH_VARARGS | METH_KEYWORDS,
     set_state_doc},
    {"trial_from", (PyCFunction)(void (*)(void))Point_trial_from, METH_FASTCALL, trial_from_doc},
    {"trial_into", (PyCFunction)(void (*)(void))Point_trial_into, METH_FASTCALL, trial_into_doc},
    {"update_from", (PyCFunction)(void (*)(void))Point_update_from, METH_FASTCALL,
     update_from_doc},
    {NULL, NULL, 0, NULL},
};

PyDoc_STRVAR(Point_doc,
"Point(props, ntens, nstatv)\n\n"
"A material point in compiled memory: PROPS (copied), the state (stress, statev, strain,\n"
"ddsdde, zero at first) and the outputs of a trial, exposed as NumPy views of memory the\n"
"point owns (they stay valid after the point is deleted). PROPS are not checked here\n"
"(hmicro.kernel.api.compiled_point does); every call gives the kernel's status.");

static PyTypeObject PointType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "hmicro._point.Point",
    .tp_basicsize = sizeof(PointObject),
    .tp_dealloc = (destructor)Point_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = Point_doc,
    .tp_methods = Point_methods,
    .tp_getset = Point_getset,
    .tp_new = Point_new,
};

static struct PyModuleDef point_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "hmicro._point",
    .m_doc = "The compiled entry of a material point (a thin layer over hmicro_update).",
    .m_size = -1,
};

PyMODINIT_FUNC PyInit__point(void)
{
    import_array();
    if (PyType_Ready(&PointType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&point_module);
    if (m == NULL)
        return NULL;
    Py_INCREF(&PointType);
    if (PyModule_AddObject(m, "Point", (PyObject *)&PointType) < 0) {
        Py_DECREF(&PointType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
