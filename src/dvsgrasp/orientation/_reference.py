"""The orientation method written the plain way — the reference the benchmarks time ours against.

Same ROI, candidate rule, edge check and W_D as :func:`dvsgrasp.estimate_orientation`, but I_s from
``scipy.ndimage.distance_transform_edt`` and ``np.exp``, S(θ) by reflecting the image with
``scipy.ndimage.affine_transform`` once per axis, and the mirror matrices' gradients with ``scipy.ndimage.sobel``.
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage as ndi

from ..roi import roi_frame
from ._prst import (
    DEFAULT_EDGE_THRESHOLD,
    DEFAULT_SIGMA,
    local_maxima,
    refine_peak,
    symmetry_curve_reference,
    weighted_distances,
)
from ._result import wrap_angle

__all__ = ["straightforward_prst"]


def straightforward_prst(events: np.ndarray, min_symmetry: float = 0.9) -> float:
    """The same method written the plain way: scipy per-axis reflection, scipy EDT distances, scipy Sobel."""
    roi = roi_frame(events)
    img = roi.image
    d = ndi.distance_transform_edt(img == 0)
    smoothed = np.exp(-(d**2) / DEFAULT_SIGMA**2)
    v, u = np.nonzero(img)
    centroid = (u.mean() + 0.5, v.mean() + 0.5)
    axes = -90.0 + 5.0 * np.arange(36)
    sym = symmetry_curve_reference(smoothed, centroid, axes)
    cand = local_maxima(sym)
    if len(cand) == 0:
        cand = np.array([int(np.argmax(sym))])
    centre = (round(2 * centroid[0]) / 2, round(2 * centroid[1]) / 2)
    mirrors, scores = [], []
    for k in cand:
        a = np.radians(axes[k])
        c, s = np.cos(a), np.sin(a)
        r = np.array([[2 * c * c - 1, -2 * s * c], [-2 * s * c, 2 * s * s - 1]])
        ci = np.array([centre[1] - 0.5, centre[0] - 0.5])
        refl = ndi.affine_transform(smoothed, r, offset=ci - r @ ci, order=0, mode="nearest")
        w = smoothed * refl
        gu = ndi.sobel(w, axis=1)[1:-1, 1:-1]
        gv = ndi.sobel(w, axis=0)[1:-1, 1:-1]
        gn = gu * c + gv * s
        scores.append(float((gn**2).sum() / max((gu**2 + gv**2).sum(), 1e-30)))
        mirrors.append(w)
    ok = np.array(scores) >= DEFAULT_EDGE_THRESHOLD
    wd = weighted_distances(np.array(mirrors, dtype=np.float32), axes[cand], centre)
    pool = ok if ok.any() else np.ones_like(ok)
    lo, hi = sym.min(), sym[cand][pool].max()
    pool &= (sym[cand] - lo) >= min_symmetry * (hi - lo)
    j = int(np.argmin(np.where(pool, wd, np.inf)))
    return wrap_angle(axes[cand[j]] + 5.0 * refine_peak(sym, int(cand[j])))
