"""The PCA baseline: the first principal component of the ROI's event coordinates (paper Section III).

Event coordinates are integers, so :func:`event_pca` sums their moments exactly (int64) and rounds once: the axis
does not depend on the order of summation, and the compiled loop (dvsgrasp._accel) gives the same floats as numpy.
"""

from __future__ import annotations

import math

import numpy as np

from .. import _accel

__all__ = ["pca_axis", "event_pca"]


def pca_axis(x: np.ndarray, y: np.ndarray) -> tuple[float, np.ndarray, tuple[float, float]]:
    """Angle of the first principal axis of the points ``(x, y)`` (y up).

    Returns
    -------
    angle_deg : float
        From +y, counter-clockwise positive, in [−90, 90); NaN for fewer than two points.
    eigenvalues : ndarray, shape (2,)
        Of the 2 × 2 covariance, largest first (pixels²).
    mean : (x, y)
    """
    n = len(x)
    if n < 2:
        return float("nan"), np.full(2, np.nan), (float("nan"), float("nan"))
    p = np.empty((2, n))
    p[0] = x
    p[1] = y
    m = p.sum(axis=1) / n
    p -= m[:, None]  # centred first: no cancellation in the second moments
    c = (p @ p.T) / n
    return _principal_axis(float(m[0]), float(m[1]), float(c[0, 0]), float(c[1, 1]), float(c[0, 1]))


def event_pca(events: np.ndarray, mask: np.ndarray | None = None) -> tuple[float, np.ndarray, tuple[float, float]]:
    """:func:`pca_axis` of events' pixel coordinates (those where ``mask`` is True), from exact integer moments."""
    fast = _accel.compiled()
    if fast is not None:
        m = b"" if mask is None else np.ascontiguousarray(mask, dtype=bool).view(np.uint8)
        n, sx, sy, sxx, syy, sxy = fast.moments(*_accel.records(events, "x", "y"), m)
    else:
        x, y = events["x"].astype(np.int64), events["y"].astype(np.int64)
        if mask is not None:
            x, y = x[mask], y[mask]
        n, sx, sy = len(x), int(x.sum()), int(y.sum())
        sxx, syy, sxy = int(x @ x), int(y @ y), int(x @ y)
    if n < 2:
        return float("nan"), np.full(2, np.nan), (float("nan"), float("nan"))
    # centred moments from exact integers (Python's int arithmetic), one rounding each
    nn = n * n
    return _principal_axis(sx / n, sy / n, (n * sxx - sx * sx) / nn, (n * syy - sy * sy) / nn, (n * sxy - sx * sy) / nn)


def _principal_axis(mx: float, my: float, sxx: float, syy: float, sxy: float
                    ) -> tuple[float, np.ndarray, tuple[float, float]]:
    """The angle, eigenvalues and mean of :func:`pca_axis` from the mean and the 2 × 2 covariance."""
    # closed form of the 2 × 2 symmetric eigenproblem
    half_tr = 0.5 * (sxx + syy)
    disc = float(np.hypot(0.5 * (sxx - syy), sxy))
    ev = np.array([half_tr + disc, max(half_tr - disc, 0.0)])
    # major-axis direction angle phi from +x: tan(2 phi) = 2 sxy / (sxx - syy); from +y CCW: theta = phi - 90
    # (scalars: math's atan2 and degrees are numpy's, without the cost of numpy scalars)
    phi = 0.5 * math.degrees(math.atan2(2.0 * sxy, sxx - syy))
    angle = (phi - 90.0 + 90.0) % 180.0 - 90.0
    return float(angle), ev, (float(mx), float(my))
