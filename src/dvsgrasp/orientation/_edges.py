"""Straight edges near an axis: ``combined``'s last step with ``edges=True`` (ours, not the paper's; not yet the default).

A mirror axis is the grasp axis of an object seen square-on. Turned in depth, a box's outline is a parallelogram:
its mirror symmetry is gone, PRST and PCA follow the parallelogram's diagonal, and the long edges, which the hand
closes across, lie up to 20° away (the real phone, docs/real.md). Those edges stay straight and, under the near-
orthographic view of a wrist camera, parallel. So the object's most prominent straight edge on each side of the
axis, looked for within ``EDGE_RANGE_DEG`` of it, sets the axis where both are prominent: the mean of their two
directions (for a tapered glass or closed scissors, whose sides lean by ±a, that mean is the axis too).

*Prominence* of a line (direction θ, offset ρ from the centroid): the object's fired pixels in a 2-pixel band
along it, less the mean of the bands 4–5 pixels to either side (a textured face fills those as much), over the
object's length along the axis; about 1 for a crisp edge as long as the object, 0 for none.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["EDGE_RANGE_DEG", "MIN_EDGE_PROMINENCE", "straight_edges", "fired_pixels", "offset_counts"]

#: How far from the symmetry axis the straight edges are looked for, degrees (chosen: docs/orientation.md).
EDGE_RANGE_DEG = 10.0
#: A straight edge counts where its prominence (module notes) reaches this (chosen: docs/orientation.md).
MIN_EDGE_PROMINENCE = 0.3

_BAND = 2      # the band's width across the line, pixels
_PLATEAU = 0.95  # directions whose prominence is within this share of the best hold the same edge
_SIDE = (4, 5)  # the bands either side whose mean is the background, pixels away


def fired_pixels(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Each fired pixel once, ``(2, n)`` float: x and y about their mean, in (x, y) order (a Hough transform's
    points: a pixel that fired ten times is one point of a line, not ten)."""
    px = np.unique((np.asarray(x, dtype=np.int64) << 32) | (np.asarray(y, dtype=np.int64) & 0xFFFFFFFF))
    pts = np.empty((2, len(px)))
    pts[0] = px >> 32
    pts[1] = px & 0xFFFFFFFF
    pts -= pts.mean(axis=1, keepdims=True) if len(px) else 0.0
    return pts


def offset_counts(bins: np.ndarray) -> tuple[np.ndarray, int]:
    """A Hough accumulator: ``bins`` ``(K, n)`` integer offset bins of n points under K directions; returns the
    counts ``(K, nb)`` of every bin from the lowest, and the lowest bin's value."""
    lo = int(bins.min())
    nb = int(bins.max()) - lo + 1
    k = bins.shape[0]
    acc = np.bincount((bins - lo + np.arange(k)[:, None] * nb).ravel(), minlength=k * nb)
    return acc.reshape(k, nb).astype(np.float64), lo


def straight_edges(x: np.ndarray, y: np.ndarray, axis_deg: float, range_deg: float = EDGE_RANGE_DEG,
                   step_deg: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The most prominent straight edge on each side of an axis through the points' centroid.

    Parameters
    ----------
    x, y : ndarray
        The object's events (sensor pixels, y up); each fired pixel counts once.
    axis_deg : float
        The axis (degrees from +y, counter-clockwise); edges are looked for within ``range_deg`` of it, every
        ``step_deg``.

    Returns
    -------
    directions_deg : ndarray, shape (2,)
        The direction of the best edge on the axis' left and right (same convention, not wrapped: within
        ``range_deg`` of ``axis_deg``).
    prominence : ndarray, shape (2,)
        Theirs (module notes); 0 where a side has no pixels.

    Examples
    --------
    >>> t = np.arange(60.0)
    >>> x = np.r_[np.full(60, 40.0), np.full(60, 60.0)] - np.r_[t, t] * np.tan(np.radians(5))   # two sides, 5°
    >>> d, p = straight_edges(np.rint(x), np.r_[t, t] + 30, axis_deg=-3.0)
    >>> d.tolist(), bool((p > 0.9).all())
    ([5.0, 5.0], True)
    """
    pts = fired_pixels(x, y)
    if pts.shape[1] < 2:
        return np.full(2, float(axis_deg)), np.zeros(2)
    a = math.radians(axis_deg)
    along = -math.sin(a) * pts[0] + math.cos(a) * pts[1]
    first, last = np.percentile(along, (2.0, 98.0))
    length = max(float(last - first), 1.0)  # the object's length along the axis
    deg = axis_deg + np.arange(-range_deg, range_deg + 0.5 * step_deg, step_deg)
    t = np.radians(deg)
    rho = np.floor(np.cos(t)[:, None] * pts[0] + np.sin(t)[:, None] * pts[1]).astype(np.int64)  # across each line
    counts, lo = offset_counts(rho)
    pad = _SIDE[1] + _BAND  # empty bins either side, so that every bin has its side bands
    acc = np.pad(counts, ((0, 0), (pad, pad)))
    r0 = lo - pad
    band = acc[:, :-1] + acc[:, 1:]  # band i: offsets r0 + i and r0 + i + 1
    i = np.arange(_SIDE[1], band.shape[1] - _SIDE[1])
    side = sum(band[:, i - s] + band[:, i + s] for s in _SIDE) / (2.0 * len(_SIDE))
    prom = band[:, i] - side
    centre = (i + r0 + 1).astype(np.float64)  # the band's middle, pixels across from the centroid
    out_d, out_p = np.empty(2), np.zeros(2)
    for k, on_side in enumerate((centre < -_BAND, centre > _BAND)):
        if not on_side.any():
            out_d[k] = axis_deg
            continue
        p = np.where(on_side[None, :], prom, -np.inf).max(axis=1)
        j = int(np.argmax(p))
        # a 2-pixel band holds a line over a few neighbouring directions, nearly as well: the middle of the run
        # of directions within _PLATEAU of the best (the best alone lands on either end of it)
        lo_j, hi_j = j, j
        while lo_j > 0 and p[lo_j - 1] >= _PLATEAU * p[j]:
            lo_j -= 1
        while hi_j + 1 < len(p) and p[hi_j + 1] >= _PLATEAU * p[j]:
            hi_j += 1
        out_d[k], out_p[k] = 0.5 * (deg[lo_j] + deg[hi_j]), max(float(p[j]), 0.0) / length
    return out_d, out_p
