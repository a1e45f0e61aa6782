"""The PCA baseline: the first principal component of the ROI's event coordinates (paper Section III)."""

from __future__ import annotations

import numpy as np

__all__ = ["pca_axis"]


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
    mx, my = float(m[0]), float(m[1])
    sxx, syy, sxy = float(c[0, 0]), float(c[1, 1]), float(c[0, 1])
    # closed form of the 2 × 2 symmetric eigenproblem
    half_tr = 0.5 * (sxx + syy)
    disc = np.hypot(0.5 * (sxx - syy), sxy)
    ev = np.array([half_tr + disc, max(half_tr - disc, 0.0)])
    # major-axis direction angle phi from +x: tan(2 phi) = 2 sxy / (sxx - syy); from +y CCW: theta = phi - 90
    phi = 0.5 * np.degrees(np.arctan2(2.0 * sxy, sxx - syy))
    angle = (phi - 90.0 + 90.0) % 180.0 - 90.0
    return float(angle), ev, (float(mx), float(my))
