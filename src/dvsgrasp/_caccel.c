/* dvsgrasp._caccel: optional compiled loops for the per-window hot spots (docs/pipeline.md, "Speed").
 *
 * Each function here is the plain loop of a step that numpy or scipy carries out elsewhere in dvsgrasp; that code
 * stays the reference and the fallback (dvsgrasp._accel chooses), and the tests compare the two on the same inputs.
 * Each loop follows the numpy code's order of operations, so it gives the same floats (setup.py turns off fused
 * multiply-add); PRST's float64 sums add the same exact products in another order and agree to about 1e-14.
 * Plain C and the buffer protocol only: no numpy headers, so building needs nothing but a C compiler and Python's
 * headers, and the package installs without it (setup.py marks it optional). After editing: pip install -e .
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <string.h>
#include <math.h>

/* An int16 field of a record (no alignment assumed). */
static int16_t field16(const char *rec, Py_ssize_t off) {
    int16_t v;
    memcpy(&v, rec + off, 2);
    return v;
}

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
        for (Py_ssize_t i = 0; i < n; i++) { /* every event on the sensor first: an error leaves the memory as it was */
            const int16_t x = field16(rec + i * itemsize, off_x), y = field16(rec + i * itemsize, off_y);
            const Py_ssize_t p = ((Py_ssize_t)y + 1) * w2 + (Py_ssize_t)x + 1;
            if (x < 0 || y < 0 || x >= w2 - 2 || p - w2 - 1 < 0 || p + w2 + 1 >= cells) {
                PyErr_SetString(PyExc_ValueError, "ba_filter: an event lies outside the sensor");
                goto done;
            }
        }
        for (Py_ssize_t i = 0; i < n; i++, rec += itemsize) {
            int64_t t;
            int16_t x, y;
            memcpy(&t, rec + off_t, 8);
            memcpy(&x, rec + off_x, 2);
            memcpy(&y, rec + off_y, 2);
            Py_ssize_t p = ((Py_ssize_t)y + 1) * w2 + (Py_ssize_t)x + 1;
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
        /* only the box around the foreground is visited (raster order inside it is raster order overall) */
        Py_ssize_t y0 = h, y1 = -1, x0 = w, x1 = -1;
        for (Py_ssize_t y = 0; y < h; y++) {
            const unsigned char *row = mk + y * w;
            Py_ssize_t a = 0, b = w - 1;
            while (a < w && !row[a]) a++;
            if (a == w) continue;
            while (!row[b]) b--;
            if (y < y0) y0 = y;
            y1 = y;
            if (a < x0) x0 = a;
            if (b > x1) x1 = b;
        }
        memset(L, 0, sizeof(int32_t) * (size_t)(h * w));
        for (Py_ssize_t y = y0; y <= y1; y++) {
            for (Py_ssize_t x = x0; x <= x1; x++) {
                Py_ssize_t i = y * w + x;
                if (!mk[i]) continue;
                /* the neighbours already visited: left d, upper left a, up b, upper right c. Those that touch
                 * each other were joined when the later of them was visited (b touches a, c and d; a touches d),
                 * so at most one union is left to do (Wu, Otoo and Suzuki's decision tree) */
                const int d = x > x0 && mk[i - 1];
                const int a = y > y0 && x > x0 && mk[i - w - 1];
                const int b = y > y0 && mk[i - w];
                const int c = y > y0 && x < x1 && mk[i - w + 1];
                if (b) {
                    L[i] = L[i - w];
                } else if (c && (a || d)) {
                    Py_ssize_t r = find_root(parent, L[i - w + 1]);
                    Py_ssize_t q = find_root(parent, a ? L[i - w - 1] : L[i - 1]);
                    if (q < r) {
                        parent[r] = (int32_t)q;
                        r = q;
                    } else if (q > r) {
                        parent[q] = (int32_t)r;
                    }
                    L[i] = (int32_t)r;
                } else if (c) {
                    L[i] = L[i - w + 1];
                } else if (a) {
                    L[i] = L[i - w - 1];
                } else if (d) {
                    L[i] = L[i - 1];
                } else {
                    parent[next] = next;
                    L[i] = next++;
                }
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
        for (Py_ssize_t y = y0; y <= y1; y++) {
            for (Py_ssize_t x = x0; x <= x1; x++) {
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
        /* down the columns, then up, a whole row at a time (the inner loops run along rows, in memory order):
         * each pixel's distance to the nearest feature in its column */
        int any = 0;
        for (Py_ssize_t x = 0; x < w; x++) {
            any |= mk[x] != 0;
            g[x] = mk[x] ? 0 : inf;
        }
        for (Py_ssize_t y = 1; y < h; y++) {
            const unsigned char *mr = mk + y * w;
            const int64_t *up = g + (y - 1) * w;
            int64_t *gr = g + y * w;
            for (Py_ssize_t x = 0; x < w; x++) {
                any |= mr[x] != 0;
                gr[x] = mr[x] ? 0 : (up[x] < inf ? up[x] + 1 : inf);
            }
        }
        for (Py_ssize_t y = h - 2; y >= 0; y--) {
            const int64_t *down = g + (y + 1) * w;
            int64_t *gr = g + y * w;
            for (Py_ssize_t x = 0; x < w; x++)
                if (down[x] + 1 < gr[x]) gr[x] = down[x] + 1;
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

/* The k-th smallest of a[0..n) (0 <= k < n), the array partially reordered so that a[i] <= a[k] for i < k and
 * a[i] >= a[k] for i > k: what numpy.partition(a, k)[k] gives (the values, not the order). No NaN comes here. */
static double select_kth(double *a, Py_ssize_t n, Py_ssize_t k) {
    Py_ssize_t lo = 0, hi = n - 1;
    while (hi > lo) {
        /* median of three as the pivot, then Hoare's partition */
        Py_ssize_t mid = lo + (hi - lo) / 2;
        double p0 = a[lo], p1 = a[mid], p2 = a[hi];
        double pivot = p0 < p1 ? (p1 < p2 ? p1 : (p0 < p2 ? p2 : p0)) : (p0 < p2 ? p0 : (p1 < p2 ? p2 : p1));
        Py_ssize_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pivot) i++;
            while (a[j] > pivot) j--;
            if (i <= j) {
                double tmp = a[i];
                a[i] = a[j];
                a[j] = tmp;
                i++;
                j--;
            }
        }
        if (k <= j) hi = j;
        else if (k >= i) lo = i;
        else break; /* a[j+1 .. i-1] all equal the pivot: k is among them */
    }
    return a[k];
}

/* Sift the root of the min-heap h[0..k) down into place. */
static void sift_down(double *h, Py_ssize_t k) {
    Py_ssize_t i = 0;
    double v = h[0];
    for (;;) {
        Py_ssize_t c = 2 * i + 1;
        if (c >= k) break;
        if (c + 1 < k && h[c + 1] < h[c]) c++;
        if (!(h[c] < v)) break;
        h[i] = h[c];
        i = c;
    }
    h[i] = v;
}

/* The order statistics i and i + 1 (i + 1 capped at n - 1) of a[0..n), 0 <= i < n, reordering a. Near the top
 * (the 98 and 99 % quantiles here) a min-heap of the n - i largest values finds them in one pass, mostly one
 * comparison per value; elsewhere quickselect. */
#define HEAP_MAX 256
static void order_pair(double *a, Py_ssize_t n, Py_ssize_t i, double *vi, double *vj) {
    Py_ssize_t k = n - i; /* the heap's size: a[i] is the k-th largest */
    if (k <= HEAP_MAX) {
        double h[HEAP_MAX];
        for (Py_ssize_t j = 0; j < k; j++) h[j] = a[j];
        for (Py_ssize_t j = k / 2; j-- > 0;) { /* heapify: sift each inner node down */
            Py_ssize_t p = j;
            double v = h[p];
            for (;;) {
                Py_ssize_t c = 2 * p + 1;
                if (c >= k) break;
                if (c + 1 < k && h[c + 1] < h[c]) c++;
                if (!(h[c] < v)) break;
                h[p] = h[c];
                p = c;
            }
            h[p] = v;
        }
        for (Py_ssize_t j = k; j < n; j++)
            if (a[j] > h[0]) {
                h[0] = a[j];
                sift_down(h, k);
            }
        *vi = h[0];
        *vj = k == 1 ? h[0] : (k == 2 || h[1] < h[2] ? h[1] : h[2]);
        return;
    }
    *vi = select_kth(a, n, i);
    double m = i + 1 < n ? a[i + 1] : *vi;
    for (Py_ssize_t j = i + 2; j < n; j++)
        if (a[j] < m) m = a[j];
    *vj = m;
}

/* dvsgrasp.grasp._input._quantile: numpy's linear quantile q of a[0..n) (n >= 1), reordering a. */
static double linear_quantile(double *a, Py_ssize_t n, double q) {
    double pos = (double)(n - 1) * q;
    Py_ssize_t i = (Py_ssize_t)pos;
    double vi, vj;
    order_pair(a, n, i, &vi, &vj);
    return vi + (pos - (double)i) * (vj - vi);
}

/* floor(v) for |v| < 2**52, without a call into libm where the build targets plain x86-64 (no SSE4.1 round):
 * the same value, but -0.0 comes out as 0.0, which no caller here tells apart. */
static inline double floor_(double v) {
    double t = (double)(int64_t)v;
    return t > v ? t - 1.0 : t;
}

/* Check a record buffer's layout (x and y int16 at off_x / off_y); the number of records, or -1 with an error. */
static Py_ssize_t records(const Py_buffer *ev, Py_ssize_t itemsize, Py_ssize_t off_x, Py_ssize_t off_y,
                          const char *what) {
    if (itemsize < 2 || off_x < 0 || off_y < 0 || off_x > itemsize - 2 || off_y > itemsize - 2) {
        PyErr_Format(PyExc_ValueError, "%s: inconsistent buffer layout", what);
        return -1;
    }
    return ev->len / itemsize;
}

/* grasp_frame(events, itemsize, off_x, off_y, width, height, c, s, fraction, roi_scale, sensor_side, size, out)
 *
 * dvsgrasp.grasp.grasp_input's steps 1-5 for a non-empty window, in its order of operations (so the same floats):
 * the events turned by the angle whose cosine and sine are c and s about their mean, the per-side quantile box
 * (fraction) with half a pixel of margin, the square (the box's longer side with roi_scale, else sensor_side),
 * bilinear splatting into `size` x `size` cells, scaled so that the 0.99 quantile of the occupied cells is 1 and
 * clipped there. `out` is the writable float32 frame (size * size), overwritten. An event off the width x height
 * sensor is a ValueError. */
static PyObject *grasp_frame(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer ev, out;
    Py_ssize_t itemsize, off_x, off_y, size, width, height;
    double c, s, fraction, sensor_side;
    int roi_scale;
    if (!PyArg_ParseTuple(args, "y*nnnnndddpdnw*", &ev, &itemsize, &off_x, &off_y, &width, &height, &c, &s, &fraction,
                          &roi_scale, &sensor_side, &size, &out))
        return NULL;
    PyObject *result = NULL;
    double *xr = NULL, *yr = NULL, *tmp = NULL, *acc = NULL;
    Py_ssize_t n = records(&ev, itemsize, off_x, off_y, "grasp_frame");
    if (n < 0) goto done;
    if (n == 0 || size < 2 || size > 4096 || out.len != size * size * (Py_ssize_t)sizeof(float)) {
        PyErr_SetString(PyExc_ValueError, "grasp_frame: inconsistent buffer sizes");
        goto done;
    }
    {
        const Py_ssize_t stride = size + 2, cells = stride * stride;
        xr = (double *)PyMem_Malloc(sizeof(double) * (size_t)n);
        yr = (double *)PyMem_Malloc(sizeof(double) * (size_t)n);
        tmp = (double *)PyMem_Malloc(sizeof(double) * (size_t)(n > size * size ? n : size * size));
        acc = (double *)PyMem_Calloc((size_t)cells, sizeof(double));
        if (!xr || !yr || !tmp || !acc) {
            PyErr_NoMemory();
            goto done;
        }
        const char *rec = (const char *)ev.buf;
        double sx = 0.0, sy = 0.0; /* integer sums: exact, as numpy's pairwise ones */
        for (Py_ssize_t i = 0; i < n; i++) {
            const int16_t x = field16(rec + i * itemsize, off_x), y = field16(rec + i * itemsize, off_y);
            if (x < 0 || y < 0 || x >= width || y >= height) {
                PyErr_SetString(PyExc_ValueError, "grasp_frame: an event lies outside the sensor");
                goto done;
            }
            sx += x;
            sy += y;
        }
        const double mx = sx / (double)n, my = sy / (double)n;
        for (Py_ssize_t i = 0; i < n; i++) {
            double dx = (double)field16(rec + i * itemsize, off_x) - mx;
            double dy = (double)field16(rec + i * itemsize, off_y) - my;
            xr[i] = dx * c + dy * s;
            yr[i] = -dx * s + dy * c;
        }
        double bounds[4]; /* x0, x1, y0, y1: _side_bounds */
        for (int axis = 0; axis < 2; axis++) {
            const double *d = axis ? yr : xr;
            for (int side = 0; side < 2; side++) {
                Py_ssize_t m = 0;
                /* branch-free: each value is written, and kept (m advances) only on its side */
                if (side == 0)
                    for (Py_ssize_t i = 0; i < n; i++) {
                        tmp[m] = -d[i];
                        m += d[i] < 0;
                    }
                else
                    for (Py_ssize_t i = 0; i < n; i++) {
                        tmp[m] = d[i];
                        m += d[i] > 0;
                    }
                double q = m ? linear_quantile(tmp, m, fraction) : 0.0;
                bounds[2 * axis + side] = side == 0 ? (m ? -q : 0.0) : q;
            }
        }
        const double x0 = bounds[0] - 0.5, x1 = bounds[1] + 0.5, y0 = bounds[2] - 0.5, y1 = bounds[3] + 0.5;
        double side = sensor_side;
        if (roi_scale) side = (x1 - x0) > (y1 - y0) ? (x1 - x0) : (y1 - y0);
        const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1), half = 0.5 * side;
        Py_ssize_t m = 0; /* the kept events, compacted into xr, yr in order */
        for (Py_ssize_t i = 0; i < n; i++) {
            double a = xr[i], b = yr[i];
            if (!(a >= x0 && a <= x1 && b >= y0 && b <= y1)) continue;
            if (!roi_scale && !(fabs(a - cx) < half && fabs(b - cy) < half)) continue;
            xr[m] = a;
            yr[m] = b;
            m++;
        }
        const double su = cx - 0.5 * side, sv = cy - 0.5 * side, dsize = (double)size;
        /* the cells and weights once per event (in place of xr, yr and tmp), then four passes, one per corner
         * weight, in the order numpy's bincount adds them */
        Py_ssize_t *base = (Py_ssize_t *)PyMem_Malloc(sizeof(Py_ssize_t) * (size_t)(m ? m : 1));
        if (!base) {
            PyErr_NoMemory();
            goto done;
        }
        for (Py_ssize_t i = 0; i < m; i++) {
            double u = (xr[i] - su) / side * dsize - 0.5;
            double v = (yr[i] - sv) / side * dsize - 0.5;
            double u0 = floor_(u), v0 = floor_(v);
            xr[i] = u - u0;
            yr[i] = v - v0;
            base[i] = ((Py_ssize_t)v0 + 1) * stride + ((Py_ssize_t)u0 + 1);
        }
        for (int corner = 0; corner < 4; corner++) {
            const int cu = corner & 1, cv = corner >> 1;
            const Py_ssize_t shift = cv * stride + cu;
            for (Py_ssize_t i = 0; i < m; i++) {
                Py_ssize_t idx = base[i] + shift;
                if (idx < 0 || idx >= cells) continue; /* bincount's cells beyond the frame are cut off */
                const double fu = xr[i], fv = yr[i];
                acc[idx] += (cu ? fu : 1 - fu) * (cv ? fv : 1 - fv);
            }
        }
        PyMem_Free(base);
        float *F = (float *)out.buf;
        Py_ssize_t k = 0;
        for (Py_ssize_t r = 0; r < size; r++)
            for (Py_ssize_t q = 0; q < size; q++) {
                double a = acc[(r + 1) * stride + q + 1];
                if (a > 0) tmp[k++] = a;
            }
        if (k == 0) {
            memset(F, 0, sizeof(float) * (size_t)(size * size));
        } else {
            double scale = linear_quantile(tmp, k, 0.99);
            for (Py_ssize_t r = 0; r < size; r++)
                for (Py_ssize_t q = 0; q < size; q++) {
                    double a = acc[(r + 1) * stride + q + 1] / scale;
                    F[r * size + q] = (float)(a < 1.0 ? a : 1.0);
                }
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyMem_Free(xr);
    PyMem_Free(yr);
    PyMem_Free(tmp);
    PyMem_Free(acc);
    PyBuffer_Release(&ev);
    PyBuffer_Release(&out);
    return result;
}

/* One side of the turned box (dvsgrasp.roi._side_edge): the ceil(fraction * m)-th smallest of d[0..m), 0 for m = 0. */
static double side_edge(double *d, Py_ssize_t m, double fraction) {
    if (m == 0) return 0.0;
    Py_ssize_t k = (Py_ssize_t)ceil(fraction * (double)m - 1e-9);
    if (k < 1) k = 1;
    double v, unused;
    order_pair(d, m, k - 1, &v, &unused);
    return v;
}

/* turned_roi(events, itemsize, off_x, off_y, c, s, fraction, size, pad_square, image, inside)
 *     -> (cx, cy, left, right, low, high)
 *
 * dvsgrasp.roi._turned_frame's per-event and per-pixel steps, in its order of operations: the centroid (cx, cy) of
 * the pixel centres (the exact integer sums over n, plus 0.5), the pixel centres turned by the frame's angle
 * (cosine c, sine s) about it, the four side edges, the events
 * inside the box (`inside`, one byte each) and the occupancy frame (`image`, float32 size * size, overwritten).
 * The caller derives the box's other numbers from the four edges, as _turned_frame does. */
static PyObject *turned_roi(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer ev, img, ins;
    Py_ssize_t itemsize, off_x, off_y, size;
    double c, s, fraction;
    int pad_square;
    if (!PyArg_ParseTuple(args, "y*nnndddnpw*w*", &ev, &itemsize, &off_x, &off_y, &c, &s, &fraction, &size,
                          &pad_square, &img, &ins))
        return NULL;
    PyObject *result = NULL;
    double *du = NULL, *dv = NULL, *tmp = NULL;
    Py_ssize_t *cols = NULL, *rows = NULL;
    unsigned char *local = NULL;
    Py_ssize_t n = records(&ev, itemsize, off_x, off_y, "turned_roi");
    if (n < 0) goto done;
    if (n == 0 || size < 2 || size > 4096 || img.len != size * size * (Py_ssize_t)sizeof(float) || ins.len != n) {
        PyErr_SetString(PyExc_ValueError, "turned_roi: inconsistent buffer sizes");
        goto done;
    }
    {
        du = (double *)PyMem_Malloc(sizeof(double) * (size_t)n);
        dv = (double *)PyMem_Malloc(sizeof(double) * (size_t)n);
        tmp = (double *)PyMem_Malloc(sizeof(double) * (size_t)(n > 5 * size ? n : 5 * size));
        if (!du || !dv || !tmp) {
            PyErr_NoMemory();
            goto done;
        }
        const char *rec = (const char *)ev.buf;
        long long sum_x = 0, sum_y = 0;
        for (Py_ssize_t i = 0; i < n; i++) {
            sum_x += field16(rec + i * itemsize, off_x);
            sum_y += field16(rec + i * itemsize, off_y);
        }
        const double cx = (double)sum_x / (double)n + 0.5, cy = (double)sum_y / (double)n + 0.5;
        const double ox_ = 0.5 - cx, oy_ = 0.5 - cy;
        for (Py_ssize_t i = 0; i < n; i++) {
            double dx = (double)field16(rec + i * itemsize, off_x) + ox_;
            double dy = (double)field16(rec + i * itemsize, off_y) + oy_;
            du[i] = c * dx + s * dy;
            dv[i] = c * dy - s * dx;
        }
        double e[4]; /* left, right, low, high */
        for (int j = 0; j < 4; j++) {
            const double *d = j < 2 ? du : dv;
            Py_ssize_t m = 0;
            if (j % 2 == 0) /* branch-free, as in grasp_frame */
                for (Py_ssize_t i = 0; i < n; i++) {
                    tmp[m] = -d[i];
                    m += d[i] <= 0;
                }
            else
                for (Py_ssize_t i = 0; i < n; i++) {
                    tmp[m] = d[i];
                    m += d[i] >= 0;
                }
            e[j] = side_edge(tmp, m, fraction);
        }
        const double left = e[0], right = e[1], low = e[2], high = e[3], eps = 1e-9;
        unsigned char *in = (unsigned char *)ins.buf;
        for (Py_ssize_t i = 0; i < n; i++)
            in[i] = (unsigned char)(du[i] >= -left - eps && du[i] <= right + eps && dv[i] >= -low - eps &&
                                    dv[i] <= high + eps);
        const double bw = left + right + 1.0, bh = low + high + 1.0;
        double side_x = bw, side_y = bh;
        if (pad_square) side_x = side_y = bh > bw ? bh : bw;
        const double ou = (right - left) / 2.0 - side_x / 2.0, ov = (high - low) / 2.0 - side_y / 2.0;
        const double sx = (double)size / side_x, sy = (double)size / side_y;
        float *F = (float *)img.buf;
        memset(F, 0, sizeof(float) * (size_t)(size * size));
        if (sx >= 1.0 && sy >= 1.0) {
            /* every frame pixel takes the sensor pixel under its centre: an event's pixel among the inside ones */
            const Py_ssize_t nn = size * size;
            cols = (Py_ssize_t *)PyMem_Malloc(sizeof(Py_ssize_t) * (size_t)nn);
            rows = (Py_ssize_t *)PyMem_Malloc(sizeof(Py_ssize_t) * (size_t)nn);
            if (!cols || !rows) {
                PyErr_NoMemory();
                goto done;
            }
            Py_ssize_t px0 = PY_SSIZE_T_MAX, py0 = PY_SSIZE_T_MAX, px1 = PY_SSIZE_T_MIN, py1 = PY_SSIZE_T_MIN;
            /* the terms of numpy's outer sums, each rounded as numpy rounds it */
            double *tu = tmp, *a_v = tmp + size, *b_u = tmp + 2 * size, *c_v = tmp + 3 * size, *d_u = tmp + 4 * size;
            for (Py_ssize_t j = 0; j < size; j++) {
                tu[j] = ou + ((double)j + 0.5) / sx;
                const double tv = ov + ((double)j + 0.5) / sy;
                a_v[j] = -s * tv;
                c_v[j] = c * tv;
            }
            for (Py_ssize_t j = 0; j < size; j++) {
                b_u[j] = c * tu[j];
                d_u[j] = s * tu[j];
            }
            for (Py_ssize_t v = 0; v < size; v++) {
                for (Py_ssize_t u = 0; u < size; u++) {
                    Py_ssize_t q = (Py_ssize_t)floor_((a_v[v] + b_u[u]) + cx);
                    Py_ssize_t r = (Py_ssize_t)floor_((c_v[v] + d_u[u]) + cy);
                    cols[v * size + u] = q;
                    rows[v * size + u] = r;
                    if (q < px0) px0 = q;
                    if (q > px1) px1 = q;
                    if (r < py0) py0 = r;
                    if (r > py1) py1 = r;
                }
            }
            for (Py_ssize_t i = 0; i < n; i++) {
                if (!in[i]) continue;
                Py_ssize_t x = field16(rec + i * itemsize, off_x), y = field16(rec + i * itemsize, off_y);
                if (x < px0) px0 = x;
                if (x > px1) px1 = x;
                if (y < py0) py0 = y;
                if (y > py1) py1 = y;
            }
            const Py_ssize_t lw = px1 - px0 + 1, lh = py1 - py0 + 1;
            if (lw <= 0 || lh <= 0 || lw > 1 << 20 || lh > 1 << 20 || lw * lh > 1 << 26) {
                PyErr_SetString(PyExc_ValueError, "turned_roi: the frame spans too many sensor pixels");
                goto done;
            }
            local = (unsigned char *)PyMem_Calloc((size_t)(lw * lh), 1);
            if (!local) {
                PyErr_NoMemory();
                goto done;
            }
            for (Py_ssize_t i = 0; i < n; i++)
                if (in[i])
                    local[(field16(rec + i * itemsize, off_y) - py0) * lw + field16(rec + i * itemsize, off_x) - px0] = 1;
            for (Py_ssize_t p = 0; p < nn; p++)
                if (local[(rows[p] - py0) * lw + cols[p] - px0]) F[p] = 1.0f;
        }
        /* every event lands in the frame pixel containing its pixel centre */
        for (Py_ssize_t i = 0; i < n; i++) {
            if (!in[i]) continue;
            int64_t u = (int64_t)((du[i] - ou) * sx), v = (int64_t)((dv[i] - ov) * sy);
            if (u > size - 1) u = size - 1;
            if (v > size - 1) v = size - 1;
            if (u < 0 || v < 0) continue; /* cannot happen: the box lies inside the frame */
            F[v * size + u] = 1.0f;
        }
        result = Py_BuildValue("dddddd", cx, cy, left, right, low, high);
    }
done:
    PyMem_Free(du);
    PyMem_Free(dv);
    PyMem_Free(tmp);
    PyMem_Free(cols);
    PyMem_Free(rows);
    PyMem_Free(local);
    PyBuffer_Release(&ev);
    PyBuffer_Release(&img);
    PyBuffer_Release(&ins);
    return result;
}

/* moments(events, itemsize, off_x, off_y, mask) -> (n, sx, sy, sxx, syy, sxy)
 *
 * The exact integer moments of the events' pixel coordinates (x, y int16 at off_x / off_y): their count and the
 * sums of x, y, x*x, y*y and x*y, over the events whose byte in `mask` is nonzero (an empty buffer: every event).
 * Exact in int64 for up to 2**33 events, so the PCA built on them does not depend on the order of summation. */
static PyObject *moments(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer ev, mk;
    Py_ssize_t itemsize, off_x, off_y;
    if (!PyArg_ParseTuple(args, "y*nnny*", &ev, &itemsize, &off_x, &off_y, &mk)) return NULL;
    PyObject *result = NULL;
    Py_ssize_t n = records(&ev, itemsize, off_x, off_y, "moments");
    if (n < 0) goto done;
    if (mk.len != 0 && mk.len != n) {
        PyErr_SetString(PyExc_ValueError, "moments: the mask does not fit the events");
        goto done;
    }
    {
        const char *rec = (const char *)ev.buf;
        const unsigned char *m = (const unsigned char *)mk.buf;
        long long c = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
        for (Py_ssize_t i = 0; i < n; i++) {
            if (mk.len && !m[i]) continue;
            long long x = field16(rec + i * itemsize, off_x), y = field16(rec + i * itemsize, off_y);
            c++;
            sx += x;
            sy += y;
            sxx += x * x;
            syy += y * y;
            sxy += x * y;
        }
        result = Py_BuildValue("LLLLLL", c, sx, sy, sxx, syy, sxy);
    }
done:
    PyBuffer_Release(&ev);
    PyBuffer_Release(&mk);
    return result;
}

/* The order statistics i and i + 1 (i + 1 capped at n - 1) counted from the bottom, through order_pair on the
 * negated values (exact), so that a low quantile also finds them with a small heap. Negates a in place. */
static void order_pair_low(double *a, Py_ssize_t n, Py_ssize_t i, double *vi, double *vj) {
    for (Py_ssize_t j = 0; j < n; j++) a[j] = -a[j];
    if (i + 1 >= n) { /* the top itself: both are the largest value, the smallest of the negated */
        double m = a[0];
        for (Py_ssize_t j = 1; j < n; j++)
            if (a[j] < m) m = a[j];
        *vi = *vj = -m;
        return;
    }
    double u, w; /* the negated values' order statistics n - 2 - i and n - 1 - i */
    order_pair(a, n, n - 2 - i, &u, &w);
    *vi = -w;
    *vj = -u;
}

/* numpy's linear quantile q from the order statistics at floor((n - 1) q) and the next, with numpy's _lerp
 * (dvsgrasp.orientation._percentiles_2_98): the same float. */
static double lerp_quantile(double *a, Py_ssize_t n, double q, int low) {
    double h = (double)(n - 1) * q;
    Py_ssize_t k = (Py_ssize_t)floor(h);
    double t = h - (double)k, lo, hi;
    if (low) order_pair_low(a, n, k, &lo, &hi);
    else order_pair(a, n, k, &lo, &hi);
    double d = hi - lo;
    return t >= 0.5 ? hi - d * (1.0 - t) : lo + d * t;
}

/* extent_ratios(x, y, c, s, out)
 *
 * dvsgrasp.orientation._extent_ratios: for each axis j (cosine c[j], sine s[j], float64), the points' (x, y,
 * float64, n >= 1) length along the axis, -s x + c y, over their width across it, c x + s y, each the 98th minus
 * the 2nd percentile (numpy's linear rule), the width at least 1e-9; written to out[j] (float64). The numpy
 * code's products and sums, without fused multiply-adds, so the same floats. */
static PyObject *extent_ratios(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer bx, by, bc, bs, bo;
    if (!PyArg_ParseTuple(args, "y*y*y*y*w*", &bx, &by, &bc, &bs, &bo)) return NULL;
    PyObject *result = NULL;
    double *buf = NULL;
    Py_ssize_t n = bx.len / (Py_ssize_t)sizeof(double), k = bc.len / (Py_ssize_t)sizeof(double);
    if (n < 1 || by.len != bx.len || bs.len != bc.len || bo.len != bc.len) {
        PyErr_SetString(PyExc_ValueError, "extent_ratios: inconsistent buffers");
        goto done;
    }
    buf = (double *)PyMem_Malloc((size_t)n * sizeof(double));
    if (buf == NULL) {
        PyErr_NoMemory();
        goto done;
    }
    {
        const double *x = (const double *)bx.buf, *y = (const double *)by.buf;
        const double *cc = (const double *)bc.buf, *ss = (const double *)bs.buf;
        double *out = (double *)bo.buf;
        for (Py_ssize_t j = 0; j < k; j++) {
            double c = cc[j], s = ss[j], span[2];
            for (int side = 0; side < 2; side++) {
                /* along: (-s) x + c y; across: c x + s y (np.outer's products, then their sum) */
                double ax = side == 0 ? -s : c, ay = side == 0 ? c : s;
                for (Py_ssize_t i = 0; i < n; i++) {
                    double p = ax * x[i];
                    double q = ay * y[i];
                    buf[i] = p + q;
                }
                double hi = lerp_quantile(buf, n, 0.98, 0);
                double lo = lerp_quantile(buf, n, 0.02, 1); /* buf's values are the same multiset, negated after */
                span[side] = hi - lo;
            }
            out[j] = span[0] / (span[1] > 1e-9 ? span[1] : 1e-9);
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyMem_Free(buf);
    PyBuffer_Release(&bx);
    PyBuffer_Release(&by);
    PyBuffer_Release(&bc);
    PyBuffer_Release(&bs);
    PyBuffer_Release(&bo);
    return result;
}

/* valid_events(events, itemsize, off_t, off_x, off_y, off_p, w, h, last_t, ok) -> latest
 *
 * dvsgrasp.Pipeline's check of a chunk: an event is kept (its byte in `ok` set) when it lies on the w x h sensor,
 * its polarity is 0 or 1 and it is not older than the latest kept-or-valid event before it (nor than last_t).
 * Returns the latest time seen, the next chunk's last_t. */
static PyObject *valid_events(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer ev, ok;
    Py_ssize_t itemsize, off_t, off_x, off_y, off_p, w, h;
    long long last;
    if (!PyArg_ParseTuple(args, "y*nnnnnnnLw*", &ev, &itemsize, &off_t, &off_x, &off_y, &off_p, &w, &h, &last, &ok))
        return NULL;
    PyObject *result = NULL;
    Py_ssize_t n = records(&ev, itemsize, off_x, off_y, "valid_events");
    if (n < 0) goto done;
    if (itemsize < 8 || off_t < 0 || off_t > itemsize - 8 || off_p < 0 || off_p > itemsize - 1 || ok.len != n) {
        PyErr_SetString(PyExc_ValueError, "valid_events: inconsistent buffer layout");
        goto done;
    }
    {
        const char *rec = (const char *)ev.buf;
        unsigned char *k = (unsigned char *)ok.buf;
        int64_t latest = last;
        for (Py_ssize_t i = 0; i < n; i++, rec += itemsize) {
            int64_t t;
            int8_t p;
            memcpy(&t, rec + off_t, 8);
            memcpy(&p, rec + off_p, 1);
            const Py_ssize_t x = field16(rec, off_x), y = field16(rec, off_y);
            const int good = x >= 0 && x < w && y >= 0 && y < h && (p == 0 || p == 1);
            k[i] = (unsigned char)(good && t >= latest);
            if (good && t > latest) latest = t;
        }
        result = PyLong_FromLongLong(latest);
    }
done:
    PyBuffer_Release(&ev);
    PyBuffer_Release(&ok);
    return result;
}

/* fired_dilated(events, itemsize, off_x, off_y, w, h, r, out)
 *
 * dvsgrasp.select's mask: the pixels where an event fired (x, y already checked to lie on the w x h sensor),
 * dilated by a (2r + 1) x (2r + 1) square (nothing beyond the border), into `out` (h * w bytes, C order). */
static PyObject *fired_dilated(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer ev, out;
    Py_ssize_t itemsize, off_x, off_y, w, h, r;
    if (!PyArg_ParseTuple(args, "y*nnnnnnw*", &ev, &itemsize, &off_x, &off_y, &w, &h, &r, &out)) return NULL;
    PyObject *result = NULL;
    unsigned char *rows = NULL;
    Py_ssize_t n = records(&ev, itemsize, off_x, off_y, "fired_dilated");
    if (n < 0) goto done;
    if (w < 1 || h < 1 || w > 32768 || h > 32768 || r < 0 || out.len != w * h) {
        PyErr_SetString(PyExc_ValueError, "fired_dilated: inconsistent buffer sizes");
        goto done;
    }
    {
        unsigned char *M = (unsigned char *)out.buf;
        rows = (unsigned char *)PyMem_Calloc((size_t)(w * h), 1);
        if (!rows) {
            PyErr_NoMemory();
            goto done;
        }
        memset(M, 0, (size_t)(w * h));
        const char *rec = (const char *)ev.buf;
        for (Py_ssize_t i = 0; i < n; i++) {
            const Py_ssize_t x = field16(rec + i * itemsize, off_x), y = field16(rec + i * itemsize, off_y);
            if (x < 0 || y < 0 || x >= w || y >= h) {
                PyErr_SetString(PyExc_ValueError, "fired_dilated: an event lies outside the sensor");
                goto done;
            }
            M[y * w + x] = 1;
        }
        /* down the columns, then along the rows: each output row (pixel) ORs the 2r + 1 rows (pixels) around it,
         * whole rows at a time; local sizes and restrict pointers (a byte store may alias anything) let the
         * compiler vectorise the inner loops */
        const Py_ssize_t W = w, H = h, R = r < (w > h ? w : h) ? r : (w > h ? w : h); /* beyond the image: all */
        for (Py_ssize_t y = 0; y < H; y++) {
            unsigned char *restrict dst = rows + y * W;
            const Py_ssize_t a = y - R < 0 ? 0 : y - R, b = y + R + 1 > H ? H : y + R + 1;
            for (Py_ssize_t k = a; k < b; k++) {
                const unsigned char *restrict src = M + k * W;
                for (Py_ssize_t x = 0; x < W; x++) dst[x] |= src[x];
            }
        }
        memset(M, 0, (size_t)(W * H));
        for (Py_ssize_t y = 0; y < H; y++) {
            const unsigned char *restrict src = rows + y * W;
            unsigned char *restrict dst = M + y * W;
            for (Py_ssize_t k = -R; k <= R; k++) {
                const Py_ssize_t x0 = k < 0 ? -k : 0, x1 = k > 0 ? W - k : W; /* dst[x] |= src[x + k] inside */
                for (Py_ssize_t x = x0; x < x1; x++) dst[x] |= src[x + k];
            }
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyMem_Free(rows);
    PyBuffer_Release(&ev);
    PyBuffer_Release(&out);
    return result;
}

/* symmetry_sums(canvas, disc, maps, inverse, out)
 *
 * dvsgrasp.orientation._prst.symmetry_curve's sums, in float64: with f = canvas[disc] and g_a = canvas[maps[a]]
 * (a < n_half = len(maps) / len(disc)), out[a] = (g_a . f) / (f . f) and, where `inverse` is not empty,
 * out[n_half + a] = (g_a . canvas[inverse]) / (f . f). `canvas` is float32, the index arrays Py_ssize_t (numpy's
 * intp), `out` float64 of n_half or 2 n_half values. Every index is checked against the canvas. */
static PyObject *symmetry_sums(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer cv, dk, mp, iv, out;
    if (!PyArg_ParseTuple(args, "y*y*y*y*w*", &cv, &dk, &mp, &iv, &out)) return NULL;
    PyObject *result = NULL;
    double *f = NULL, *j = NULL;
    const Py_ssize_t nc = cv.len / (Py_ssize_t)sizeof(float), nd = dk.len / (Py_ssize_t)sizeof(Py_ssize_t);
    const Py_ssize_t nh = nd ? mp.len / (Py_ssize_t)sizeof(Py_ssize_t) / nd : 0;
    const int inv = iv.len != 0;
    if (nd == 0 || nh == 0 || mp.len != nh * nd * (Py_ssize_t)sizeof(Py_ssize_t) ||
        (inv && iv.len != dk.len) || out.len != (inv ? 2 : 1) * nh * (Py_ssize_t)sizeof(double)) {
        PyErr_SetString(PyExc_ValueError, "symmetry_sums: inconsistent buffer sizes");
        goto done;
    }
    {
        const float *C = (const float *)cv.buf;
        const Py_ssize_t *D = (const Py_ssize_t *)dk.buf, *M = (const Py_ssize_t *)mp.buf, *I = (const Py_ssize_t *)iv.buf;
        double *O = (double *)out.buf;
        f = (double *)PyMem_Malloc(sizeof(double) * (size_t)nd);
        j = (double *)PyMem_Malloc(sizeof(double) * (size_t)nd);
        if (!f || !j) {
            PyErr_NoMemory();
            goto done;
        }
        double den = 0.0;
        for (Py_ssize_t i = 0; i < nd; i++) {
            if (D[i] < 0 || D[i] >= nc || (inv && (I[i] < 0 || I[i] >= nc))) {
                PyErr_SetString(PyExc_ValueError, "symmetry_sums: an index lies off the canvas");
                goto done;
            }
            f[i] = C[D[i]];
            j[i] = inv ? C[I[i]] : 0.0;
            den += f[i] * f[i];
        }
        for (Py_ssize_t a = 0; a < nh; a++) {
            const Py_ssize_t *row = M + a * nd;
            /* four partial sums each: the additions are not one chain waiting on the last. The indices are checked
             * as they are read (one pass over the tables, not two); the unsigned compare also catches a negative */
            double sf[4] = {0.0, 0.0, 0.0, 0.0}, sj[4] = {0.0, 0.0, 0.0, 0.0};
            size_t bad = 0;
            Py_ssize_t i = 0;
            for (; i + 4 <= nd; i += 4)
                for (int q = 0; q < 4; q++) {
                    const size_t r = (size_t)row[i + q];
                    bad |= r >= (size_t)nc;
                    const double g = C[r < (size_t)nc ? r : 0];
                    sf[q] += g * f[i + q];
                    sj[q] += g * j[i + q];
                }
            for (; i < nd; i++) {
                const size_t r = (size_t)row[i];
                bad |= r >= (size_t)nc;
                const double g = C[r < (size_t)nc ? r : 0];
                sf[0] += g * f[i];
                sj[0] += g * j[i];
            }
            if (bad) {
                PyErr_SetString(PyExc_ValueError, "symmetry_sums: an index lies off the canvas");
                goto done;
            }
            O[a] = ((sf[0] + sf[1]) + (sf[2] + sf[3])) / den;
            if (inv) O[nh + a] = ((sj[0] + sj[1]) + (sj[2] + sj[3])) / den;
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyMem_Free(f);
    PyMem_Free(j);
    PyBuffer_Release(&cv);
    PyBuffer_Release(&dk);
    PyBuffer_Release(&mp);
    PyBuffer_Release(&iv);
    PyBuffer_Release(&out);
    return result;
}

/* mirror_checks(canvas, fmap, k, cand, ou, ov, size, step, smoothed, cos, sin, cu, cv, mirrors, scores, wd)
 *
 * dvsgrasp.orientation._prst's steps 4-5 for K candidate axes, on every step-th frame pixel (m = ceil(size / step)
 * per side): the mirror matrices W = I_s * Gamma(I_s) (`mirrors`, float32 K * m * m: smoothed (float32 size * size)
 * times the canvas (float32 k * k) read through the candidate's reflection map, int32 (n_axes, k, k) `fmap`, at
 * canvas offset (ou, ov)), their Sobel edge scores (`scores`) and W_D (`wd`), float64 K each, as
 * edge_scores and weighted_distances compute them: the same float32 Sobel gradients and distances, the sums in
 * float64. `cos` and `sin` (float64 K) are those of the candidates' angles, (cu, cv) the centre. */
static PyObject *mirror_checks(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer cv_, fm, cd, sm, co, si, mi, sc, wdb;
    Py_ssize_t k, ou, ov, size, step;
    double cu, cvv;
    if (!PyArg_ParseTuple(args, "y*y*ny*nnnny*y*y*ddw*w*w*", &cv_, &fm, &k, &cd, &ou, &ov, &size, &step, &sm, &co, &si,
                          &cu, &cvv, &mi, &sc, &wdb))
        return NULL;
    PyObject *result = NULL;
    float *sv = NULL, *su = NULL;
    const Py_ssize_t K = cd.len / (Py_ssize_t)sizeof(Py_ssize_t);
    const Py_ssize_t m = step > 0 ? (size + step - 1) / step : 0;
    const Py_ssize_t kk = k * k, n_axes = kk > 0 ? fm.len / (Py_ssize_t)sizeof(int32_t) / kk : 0;
    if (k < 1 || k > 65536 || step < 1 || size < 1 || size > 4096 || ou < 0 || ov < 0 || ou + (m - 1) * step >= k ||
        ov + (m - 1) * step >= k || cv_.len != kk * (Py_ssize_t)sizeof(float) ||
        fm.len != n_axes * kk * (Py_ssize_t)sizeof(int32_t) || sm.len != size * size * (Py_ssize_t)sizeof(float) ||
        co.len != K * (Py_ssize_t)sizeof(double) || si.len != co.len || mi.len != K * m * m * (Py_ssize_t)sizeof(float) ||
        sc.len != K * (Py_ssize_t)sizeof(double) || wdb.len != sc.len) {
        PyErr_SetString(PyExc_ValueError, "mirror_checks: inconsistent buffer sizes");
        goto done;
    }
    {
        const float *C = (const float *)cv_.buf, *S = (const float *)sm.buf;
        const int32_t *F = (const int32_t *)fm.buf;
        const Py_ssize_t *cand = (const Py_ssize_t *)cd.buf;
        const double *cs = (const double *)co.buf, *sn = (const double *)si.buf;
        float *W = (float *)mi.buf;
        double *score = (double *)sc.buf, *wd = (double *)wdb.buf;
        sv = (float *)PyMem_Malloc(sizeof(float) * (size_t)(m * m));
        su = (float *)PyMem_Malloc(sizeof(float) * (size_t)(m * m));
        if (!sv || !su) {
            PyErr_NoMemory();
            goto done;
        }
        for (Py_ssize_t q = 0; q < K; q++) {
            if (cand[q] < 0 || cand[q] >= n_axes) {
                PyErr_SetString(PyExc_ValueError, "mirror_checks: a candidate beyond the axes");
                goto done;
            }
            const int32_t *map = F + cand[q] * kk;
            float *w = W + q * m * m;
            for (Py_ssize_t a = 0; a < m; a++)
                for (Py_ssize_t b = 0; b < m; b++) {
                    const int32_t j = map[(ov + a * step) * k + ou + b * step];
                    if (j < 0 || j >= kk) {
                        PyErr_SetString(PyExc_ValueError, "mirror_checks: an index lies off the canvas");
                        goto done;
                    }
                    w[a * m + b] = S[(a * step) * size + b * step] * C[j];
                }
            /* Sobel on the interior, as _sobel: [1 2 1] across, then the difference along */
            double suu = 0.0, svv = 0.0, suv = 0.0;
            if (m >= 3) {
                for (Py_ssize_t a = 0; a + 2 < m; a++)
                    for (Py_ssize_t b = 0; b < m; b++)
                        sv[a * m + b] = (w[a * m + b] + 2.0f * w[(a + 1) * m + b]) + w[(a + 2) * m + b];
                for (Py_ssize_t a = 0; a < m; a++)
                    for (Py_ssize_t b = 0; b + 2 < m; b++)
                        su[a * m + b] = (w[a * m + b] + 2.0f * w[a * m + b + 1]) + w[a * m + b + 2];
                for (Py_ssize_t a = 0; a + 2 < m; a++)
                    for (Py_ssize_t b = 0; b + 2 < m; b++) {
                        const float gu = sv[a * m + b + 2] - sv[a * m + b];
                        const float gv = su[(a + 2) * m + b] - su[a * m + b];
                        suu += (double)gu * gu;
                        svv += (double)gv * gv;
                        suv += (double)gu * gv;
                    }
            }
            const double c = cs[q], s = sn[q], total = suu + svv;
            const double across = c * c * suu + 2 * c * s * suv + s * s * svv;
            score[q] = total > 0 ? across / (total > 1e-30 ? total : 1e-30) : 0.0;
            /* W_D: the float32 distances from the axis, the sums in float64 */
            double den = 0.0, num = 0.0;
            for (Py_ssize_t a = 0; a < m; a++) {
                const float dv = (float)(((double)(a * step) + 0.5 - cvv) * s);
                for (Py_ssize_t b = 0; b < m; b++) {
                    const float du = (float)(((double)(b * step) + 0.5 - cu) * c);
                    const float x = w[a * m + b];
                    den += x;
                    num += (double)x * fabsf(du + dv);
                }
            }
            wd[q] = den > 0 ? num / (den > 1e-30 ? den : 1e-30) : HUGE_VAL;
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyMem_Free(sv);
    PyMem_Free(su);
    PyBuffer_Release(&cv_);
    PyBuffer_Release(&fm);
    PyBuffer_Release(&cd);
    PyBuffer_Release(&sm);
    PyBuffer_Release(&co);
    PyBuffer_Release(&si);
    PyBuffer_Release(&mi);
    PyBuffer_Release(&sc);
    PyBuffer_Release(&wdb);
    return result;
}

/* occupancy_sums(image, h, w) -> (n, su, sv)
 *
 * The event pixels of a float32 frame (h x w, C order; nonzero = an event): their number and the sums of their
 * pixel centres u + 0.5 and v + 0.5 (u the column, v the row). Exact in float64 for any frame this package makes:
 * every term is a multiple of 0.5. */
static PyObject *occupancy_sums(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer im;
    Py_ssize_t h, w;
    if (!PyArg_ParseTuple(args, "y*nn", &im, &h, &w)) return NULL;
    PyObject *result = NULL;
    if (h < 1 || w < 1 || h > 32768 || w > 32768 || im.len != h * w * (Py_ssize_t)sizeof(float)) {
        PyErr_SetString(PyExc_ValueError, "occupancy_sums: inconsistent buffer sizes");
        goto done;
    }
    {
        const float *F = (const float *)im.buf;
        long long n = 0;
        double su = 0.0, sv = 0.0;
        for (Py_ssize_t v = 0; v < h; v++)
            for (Py_ssize_t u = 0; u < w; u++)
                if (F[v * w + u] != 0.0f) {
                    n++;
                    su += (double)u + 0.5;
                    sv += (double)v + 0.5;
                }
        result = Py_BuildValue("Ldd", n, su, sv);
    }
done:
    PyBuffer_Release(&im);
    return result;
}

/* reflector_canvas(smoothed, size, margin, falloff, k, ou, ov, canvas)
 *
 * dvsgrasp.orientation._prst.make_reflector's canvas: the frame's I_s (float32 size x size) extended by `margin`
 * pixels on every side with its border values times `falloff` (float32, (size + 2 margin)^2), placed with frame
 * pixel (0, 0) at canvas pixel (ou, ov) of the float32 k x k `canvas`, zero elsewhere (overwritten). */
static PyObject *reflector_canvas(PyObject *self, PyObject *args) {
    (void)self;
    Py_buffer sm, fo, cv;
    Py_ssize_t size, margin, k, ou, ov;
    if (!PyArg_ParseTuple(args, "y*nny*nnnw*", &sm, &size, &margin, &fo, &k, &ou, &ov, &cv)) return NULL;
    PyObject *result = NULL;
    const Py_ssize_t e = size + 2 * margin;
    if (size < 1 || size > 4096 || margin < 0 || margin > 4096 || k < 1 || k > 65536 || ou - margin < 0 ||
        ov - margin < 0 || ou - margin + e > k || ov - margin + e > k || sm.len != size * size * (Py_ssize_t)sizeof(float) ||
        fo.len != e * e * (Py_ssize_t)sizeof(float) || cv.len != k * k * (Py_ssize_t)sizeof(float)) {
        PyErr_SetString(PyExc_ValueError, "reflector_canvas: inconsistent buffer sizes");
        goto done;
    }
    {
        const float *S = (const float *)sm.buf, *FO = (const float *)fo.buf;
        float *C = (float *)cv.buf;
        memset(C, 0, sizeof(float) * (size_t)(k * k));
        for (Py_ssize_t a = 0; a < e; a++) {
            Py_ssize_t r = a - margin;
            r = r < 0 ? 0 : (r > size - 1 ? size - 1 : r); /* the nearest frame row (edge padding) */
            float *dst = C + (ov - margin + a) * k + (ou - margin);
            for (Py_ssize_t b = 0; b < e; b++) {
                Py_ssize_t q = b - margin;
                q = q < 0 ? 0 : (q > size - 1 ? size - 1 : q);
                dst[b] = S[r * size + q] * FO[a * e + b];
            }
        }
        Py_INCREF(Py_None);
        result = Py_None;
    }
done:
    PyBuffer_Release(&sm);
    PyBuffer_Release(&fo);
    PyBuffer_Release(&cv);
    return result;
}

static PyMethodDef methods[] = {
    {"ba_filter", ba_filter, METH_VARARGS, "The background-activity filter's per-event loop (see the C source)."},
    {"label8", label8, METH_VARARGS, "8-connected components numbered as scipy.ndimage.label (see the C source)."},
    {"sqdist", sqdist, METH_VARARGS, "Exact squared Euclidean distance to the nearest nonzero pixel (the C source)."},
    {"grasp_frame", grasp_frame, METH_VARARGS, "The grasp input's turn, box and bilinear splatting (see the C source)."},
    {"turned_roi", turned_roi, METH_VARARGS, "The turned ROI frame's box and occupancy (see the C source)."},
    {"symmetry_sums", symmetry_sums, METH_VARARGS, "PRST's S(theta) sums over the disc, float64 (see the C source)."},
    {"mirror_checks", mirror_checks, METH_VARARGS, "PRST's mirror matrices, edge scores and W_D (see the C source)."},
    {"occupancy_sums", occupancy_sums, METH_VARARGS, "A frame's event pixels and their centres' sums (the C source)."},
    {"reflector_canvas", reflector_canvas, METH_VARARGS, "PRST's extended I_s on its canvas (see the C source)."},
    {"moments", moments, METH_VARARGS, "Exact integer moments of event coordinates (see the C source)."},
    {"extent_ratios", extent_ratios, METH_VARARGS, "Length over width along axes, 2nd-98th percentile (see the C source)."},
    {"valid_events", valid_events, METH_VARARGS, "The pipeline's check of a chunk of events (see the C source)."},
    {"fired_dilated", fired_dilated, METH_VARARGS, "The selection's dilated mask of fired pixels (see the C source)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_caccel", "Optional compiled loops of dvsgrasp.", -1, methods, NULL, NULL, NULL, NULL,
};

/* Raised whenever a function's arguments change, so that dvsgrasp._accel never calls a stale in-place build. */
#define CACCEL_VERSION 2

PyMODINIT_FUNC PyInit__caccel(void) {
    PyObject *m = PyModule_Create(&module);
    if (m != NULL && PyModule_AddIntConstant(m, "VERSION", CACCEL_VERSION) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
