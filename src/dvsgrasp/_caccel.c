/* dvsgrasp._caccel: optional compiled loops for the per-window hot spots (docs/pipeline.md, "Speed").
 *
 * Each function here is the per-event loop that a numpy function in dvsgrasp states as its semantics; the numpy
 * function stays the reference and the fallback (dvsgrasp._accel chooses), and the tests compare the two
 * on the same inputs. Plain C and the buffer protocol only: no numpy headers, so building needs nothing but a
 * C compiler and Python's headers, and the package installs without it (setup.py marks it optional).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>

/* ba_filter(events, itemsize, off_t, off_x, off_y, support, w2, dt_us, keep)
 *
 * The background-activity filter of jAER (BackgroundActivityFilter): in stream order, an event at pixel p passes
 * when t - support[p] <= dt_us, then it stamps its time into its 8 neighbours' cells. `events` is a C-contiguous
 * buffer of records of `itemsize` bytes (t int64 at off_t, x and y int16 at off_x / off_y), already checked to
 * lie inside the sensor; `support` the int64 memory of a (h + 2) x w2 canvas with a one-pixel frame (w2 = w + 2),
 * updated in place; `keep` a writable byte buffer, one per event. */
static PyObject *ba_filter(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer ev, sup, keep;
    Py_ssize_t itemsize, off_t, off_x, off_y, w2;
    long long dt;
    if (!PyArg_ParseTuple(args, "y*nnnnw*nLw*", &ev, &itemsize, &off_t, &off_x, &off_y, &sup, &w2, &dt, &keep))
        return NULL;
    Py_ssize_t n = itemsize > 0 ? ev.len / itemsize : 0;
    Py_ssize_t cells = sup.len / (Py_ssize_t)sizeof(int64_t);
    PyObject *result = NULL;
    if (itemsize <= 0 || off_t < 0 || off_x < 0 || off_y < 0 || off_t + 8 > itemsize || off_x + 2 > itemsize ||
        off_y + 2 > itemsize || keep.len < n || w2 < 3) {
        PyErr_SetString(PyExc_ValueError, "ba_filter: inconsistent buffer layout");
        goto done;
    }
    {
        const char *rec = (const char *)ev.buf;
        int64_t *s = (int64_t *)sup.buf;
        unsigned char *k = (unsigned char *)keep.buf;
        const Py_ssize_t off[8] = {-w2 - 1, -w2, -w2 + 1, -1, 1, w2 - 1, w2, w2 + 1};
        for (Py_ssize_t i = 0; i < n; i++, rec += itemsize) {
            int64_t t;
            int16_t x, y;
            memcpy(&t, rec + off_t, 8);
            memcpy(&x, rec + off_x, 2);
            memcpy(&y, rec + off_y, 2);
            Py_ssize_t p = ((Py_ssize_t)y + 1) * w2 + (Py_ssize_t)x + 1;
            if (x < 0 || y < 0 || p - w2 - 1 < 0 || p + w2 + 1 >= cells) {
                PyErr_SetString(PyExc_ValueError, "ba_filter: an event lies outside the sensor");
                goto done;
            }
            k[i] = (unsigned char)(t - s[p] <= dt);
            for (int j = 0; j < 8; j++) s[p + off[j]] = t;
        }
    }
    Py_INCREF(Py_None);
    result = Py_None;
done:
    PyBuffer_Release(&ev);
    PyBuffer_Release(&sup);
    PyBuffer_Release(&keep);
    return result;
}

static PyMethodDef methods[] = {
    {"ba_filter", ba_filter, METH_VARARGS, "The background-activity filter's per-event loop (see the C source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_caccel", "Optional compiled loops of dvsgrasp.", -1, methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__caccel(void) { return PyModule_Create(&module); }
