/* dvsgrasp._caccel: optional compiled loops for the per-window hot spots (docs/pipeline.md, "Speed").
 *
 * Each function here is the plain loop of a step that numpy or scipy carries out elsewhere in dvsgrasp; that code
 * stays the reference and the fallback (dvsgrasp._accel chooses), and the tests compare the two on the same inputs. Plain C and the buffer protocol only: no numpy headers, so building needs nothing but a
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
    /* each field inside a record (written so that no sum can overflow) */
    if (itemsize < 8 || off_t < 0 || off_x < 0 || off_y < 0 || off_t > itemsize - 8 || off_x > itemsize - 2 ||
        off_y > itemsize - 2 || keep.len < n || w2 < 3) {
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
            /* the difference wraps as numpy's int64 does (unsigned arithmetic: no undefined overflow) */
            k[i] = (unsigned char)((int64_t)((uint64_t)t - (uint64_t)s[p]) <= dt);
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

/* label8(mask, h, w, labels) -> (n, boxes)
 *
 * The 8-connected components of the nonzero bytes of `mask` (h x w, C order), as scipy.ndimage.label with a 3 x 3
 * structure numbers them: 1..n in the raster order of each component's first pixel; `labels` (writable int32,
 * h * w) receives them, 0 on the background. `boxes` is bytes of n records of four int32, (row start, row stop,
 * column start, column stop) with stop exclusive, as scipy.ndimage.find_objects gives them.
 * Two passes with union-find: a component's first pixel in raster order opens its smallest provisional label, and
 * unions keep the smaller root, so numbering the roots in increasing order numbers the components as scipy does. */
static Py_ssize_t find_root(int32_t *parent, Py_ssize_t a) {
    while (parent[a] != a) {
        parent[a] = parent[parent[a]];  /* path halving */
        a = parent[a];
    }
    return a;
}

static PyObject *label8(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer m, lab;
    Py_ssize_t h, w;
    if (!PyArg_ParseTuple(args, "y*nnw*", &m, &h, &w, &lab)) return NULL;
    PyObject *result = NULL;
    int32_t *parent = NULL, *final = NULL;
    /* the size first, before any product can overflow */
    if (h < 1 || w < 1 || h > (INT32_MAX - 1) / w || m.len != h * w || lab.len != h * w * (Py_ssize_t)sizeof(int32_t)) {
        PyErr_SetString(PyExc_ValueError, "label8: inconsistent buffer sizes");
        goto done;
    }
    {
        const unsigned char *mk = (const unsigned char *)m.buf;
        int32_t *L = (int32_t *)lab.buf;
        /* at most one provisional label per foreground pixel, plus the background's 0 */
        parent = (int32_t *)PyMem_Malloc(sizeof(int32_t) * (size_t)(h * w + 1));
        if (parent == NULL) {
            PyErr_NoMemory();
            goto done;
        }
        int32_t next = 1;
        parent[0] = 0;
        for (Py_ssize_t y = 0; y < h; y++) {
            for (Py_ssize_t x = 0; x < w; x++) {
                Py_ssize_t i = y * w + x;
                if (!mk[i]) {
                    L[i] = 0;
                    continue;
                }
                /* the neighbours already visited: left, upper left, up, upper right */
                int32_t nb[4];
                int k = 0;
                if (x > 0 && mk[i - 1]) nb[k++] = L[i - 1];
                if (y > 0) {
                    if (x > 0 && mk[i - w - 1]) nb[k++] = L[i - w - 1];
                    if (mk[i - w]) nb[k++] = L[i - w];
                    if (x + 1 < w && mk[i - w + 1]) nb[k++] = L[i - w + 1];
                }
                if (k == 0) {
                    parent[next] = next;
                    L[i] = next++;
                    continue;
                }
                Py_ssize_t r = find_root(parent, nb[0]);
                for (int j = 1; j < k; j++) {
                    Py_ssize_t q = find_root(parent, nb[j]);
                    if (q < r) {
                        parent[r] = (int32_t)q;
                        r = q;
                    } else if (q > r) {
                        parent[q] = (int32_t)r;
                    }
                }
                L[i] = (int32_t)r;
            }
        }
        final = (int32_t *)PyMem_Malloc(sizeof(int32_t) * (size_t)next);
        if (final == NULL) {
            PyErr_NoMemory();
            goto done;
        }
        int32_t n = 0;
        final[0] = 0;
        for (int32_t a = 1; a < next; a++) {
            Py_ssize_t r = find_root(parent, a);
            final[a] = (r == a) ? ++n : final[r];  /* r < a: numbered already */
        }
        PyObject *boxes = PyBytes_FromStringAndSize(NULL, (Py_ssize_t)n * 4 * (Py_ssize_t)sizeof(int32_t));
        if (boxes == NULL) goto done;
        int32_t *B = (int32_t *)PyBytes_AS_STRING(boxes);
        for (int32_t j = 0; j < n; j++) {
            B[4 * j] = (int32_t)h;
            B[4 * j + 1] = 0;
            B[4 * j + 2] = (int32_t)w;
            B[4 * j + 3] = 0;
        }
        for (Py_ssize_t y = 0; y < h; y++) {
            for (Py_ssize_t x = 0; x < w; x++) {
                Py_ssize_t i = y * w + x;
                if (!L[i]) continue;
                int32_t f = final[L[i]];
                L[i] = f;
                int32_t *b = B + 4 * (f - 1);
                if (y < b[0]) b[0] = (int32_t)y;
                if (y + 1 > b[1]) b[1] = (int32_t)(y + 1);
                if (x < b[2]) b[2] = (int32_t)x;
                if (x + 1 > b[3]) b[3] = (int32_t)(x + 1);
            }
        }
        result = Py_BuildValue("(iN)", (int)n, boxes);
    }
done:
    PyMem_Free(parent);
    PyMem_Free(final);
    PyBuffer_Release(&m);
    PyBuffer_Release(&lab);
    return result;
}

/* sqdist(mask, h, w, out)
 *
 * The exact squared Euclidean distance, in pixels, from every pixel of `mask` (h x w bytes, C order) to the nearest
 * nonzero one (0 there), into `out` (writable int32, h * w): what scipy.ndimage.distance_transform_edt gives
 * squared. Separable and exact (Felzenszwalb and Huttenlocher's lower envelope of parabolas): distances down the
 * columns first, then along each row the lower envelope of the parabolas (x - q)^2 + g(q)^2. The mask must hold a
 * nonzero pixel. */
static PyObject *sqdist(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer m, out;
    Py_ssize_t h, w;
    if (!PyArg_ParseTuple(args, "y*nnw*", &m, &h, &w, &out)) return NULL;
    PyObject *result = NULL;
    int64_t *g = NULL, *f = NULL;
    Py_ssize_t *v = NULL;
    double *z = NULL;
    /* the size first, before any product can overflow: every squared distance must fit an int32 */
    if (h < 1 || w < 1 || h > 32768 || w > 32768 || (int64_t)(h - 1) * (h - 1) + (int64_t)(w - 1) * (w - 1) >= INT32_MAX ||
        m.len != h * w || out.len != h * w * (Py_ssize_t)sizeof(int32_t)) {
        PyErr_SetString(PyExc_ValueError, "sqdist: inconsistent buffer sizes");
        goto done;
    }
    {
        const unsigned char *mk = (const unsigned char *)m.buf;
        int32_t *D = (int32_t *)out.buf;
        const int64_t inf = (int64_t)(h + w) * (h + w) + 1; /* beyond any distance inside the image */
        g = (int64_t *)PyMem_Malloc(sizeof(int64_t) * (size_t)(h * w));
        f = (int64_t *)PyMem_Malloc(sizeof(int64_t) * (size_t)w);
        v = (Py_ssize_t *)PyMem_Malloc(sizeof(Py_ssize_t) * (size_t)w);
        z = (double *)PyMem_Malloc(sizeof(double) * (size_t)(w + 1));
        if (!g || !f || !v || !z) {
            PyErr_NoMemory();
            goto done;
        }
        int any = 0;
        for (Py_ssize_t x = 0; x < w; x++) { /* down each column, then up: the distance to its nearest feature */
            int64_t d = inf;
            for (Py_ssize_t y = 0; y < h; y++) {
                if (mk[y * w + x]) {
                    d = 0;
                    any = 1;
                } else if (d < inf) {
                    d++;
                }
                g[y * w + x] = d;
            }
            d = inf;
            for (Py_ssize_t y = h - 1; y >= 0; y--) {
                if (mk[y * w + x]) d = 0;
                else if (d < inf) d++;
                if (d < g[y * w + x]) g[y * w + x] = d;
            }
        }
        if (!any) {
            PyErr_SetString(PyExc_ValueError, "sqdist: the mask holds no nonzero pixel");
            goto done;
        }
        for (Py_ssize_t y = 0; y < h; y++) {
            const int64_t *gr = g + y * w;
            Py_ssize_t k = -1;
            for (Py_ssize_t q = 0; q < w; q++) { /* the lower envelope of the finite parabolas of this row */
                if (gr[q] >= inf) continue;
                f[q] = gr[q] * gr[q];
                if (k < 0) {
                    k = 0;
                    v[0] = q;
                    z[0] = -1e300;
                    z[1] = 1e300;
                    continue;
                }
                double s;
                for (;;) {
                    Py_ssize_t p = v[k];
                    s = ((double)(f[q] + (int64_t)q * q) - (double)(f[p] + (int64_t)p * p)) / (2.0 * (double)(q - p));
                    if (s <= z[k] && k > 0) k--; /* z[0] is -infinity: the first parabola is never dropped */
                    else break;
                }
                k++;
                v[k] = q;
                z[k] = s;
                z[k + 1] = 1e300;
            }
            Py_ssize_t j = 0;
            for (Py_ssize_t x = 0; x < w; x++) {
                if (k < 0) { /* a row of columns without features: cannot happen when the mask holds one */
                    D[y * w + x] = (int32_t)inf;
                    continue;
                }
                while (z[j + 1] < (double)x) j++;
                int64_t dx = x - v[j];
                D[y * w + x] = (int32_t)(dx * dx + f[v[j]]);
            }
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyMem_Free(g);
    PyMem_Free(f);
    PyMem_Free(v);
    PyMem_Free(z);
    PyBuffer_Release(&m);
    PyBuffer_Release(&out);
    return result;
}

static PyMethodDef methods[] = {
    {"ba_filter", ba_filter, METH_VARARGS, "The background-activity filter's per-event loop (see the C source)."},
    {"label8", label8, METH_VARARGS, "8-connected components numbered as scipy.ndimage.label (see the C source)."},
    {"sqdist", sqdist, METH_VARARGS, "Exact squared Euclidean distance to the nearest nonzero pixel (the C source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_caccel", "Optional compiled loops of dvsgrasp.", -1, methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__caccel(void) { return PyModule_Create(&module); }
