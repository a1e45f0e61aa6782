"""The grasp CNNs' input: a window's ROI, rotated back by the estimated orientation, as a 64 × 64 frame.

The paper (Sec. III) rotates each ROI frame by the estimated orientation, then "down-samples to
64 × 64, unrolled and padded". We do the same in one exact step on the event *coordinates* instead of
rotating a pixel image (which would blur it twice and cut its corners):

1. rotate every event about the window's centroid by −angle_deg, so the estimated grasp axis points
   along +y (up);
2. take the paper's spatial ROI in that rotated frame: on each side of the centroid (up, down, left,
   right) the box reaches to the 98 % quantile of the events on that side; the ≈2 % beyond are dropped
   (stray noise events);
3. centre a square on the box: by default of the sensor's size (128 px onto 64 cells — the paper's
   "down-sampled to 64 × 64"; the apparent size of the object is kept, and with it the strongest cue
   for power versus pinch), or (``scale="roi"``) the box padded to a square ("padded": the aspect
   ratio is kept, the size normalised away); events outside the square are dropped;
4. bin into ``size × size`` cells with bilinear splatting (each event spreads over the four nearest
   cells, so the sub-pixel positions that rotation creates do not alias into moiré);
5. scale so that the 99th percentile of the occupied cells is 1 and clip there (one hot pixel must not
   darken the whole frame).

Polarity is ignored: as the paper notes for orientation, it depends on the direction of motion, not on
the object. ("Unrolled" in the paper refers to flattening for its network's input layer; our CNNs take
the 2-D frame.)
"""

from __future__ import annotations

from typing import Iterable

import numpy as np

from .. import _accel
from ..events import check_events

__all__ = ["grasp_input", "grasp_inputs", "INPUT_SIZE"]

#: Side of the square grasp input in cells.
INPUT_SIZE = 64


def _quantile(a: np.ndarray, q: float) -> float:
    """``np.quantile(a, q)`` (linear interpolation) for a non-empty 1-D array, via partition (≈5× faster)."""
    pos = (len(a) - 1) * q
    i = int(pos)
    j = min(i + 1, len(a) - 1)
    part = np.partition(a, (i, j))
    return float(part[i] + (pos - i) * (part[j] - part[i]))


def _side_bounds(d: np.ndarray, fraction: float) -> tuple[float, float]:
    """Lower and upper bound of the paper's per-side quantile box along one axis (centroid at 0)."""
    neg = -d[d < 0]
    pos = d[d > 0]
    lo = -_quantile(neg, fraction) if len(neg) else 0.0
    hi = _quantile(pos, fraction) if len(pos) else 0.0
    return lo, hi


def grasp_input(
    events: np.ndarray,
    angle_deg: float,
    sensor_size: tuple[int, int] = (128, 128),
    size: int = INPUT_SIZE,
    roi_fraction: float = 0.98,
    scale: str = "sensor",
) -> np.ndarray:
    """One window's back-rotated, square-padded ROI as a ``(size, size)`` float32 frame in [0, 1].

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE, shape (n,)
        One window (the paper uses 2000 events). Coordinates in pixels, y up.
    angle_deg : float
        The estimated grasp-axis orientation (degrees from +y, counter-clockwise positive).
    sensor_size : (int, int)
        ``(width, height)`` of the sensor; events outside it are rejected.
    size : int
        Side of the output frame (64 as in the paper).
    roi_fraction : float
        Fraction of the events each side of the centroid that the ROI box keeps (0.98 as in the paper).
    scale : {"sensor", "roi"}
        ``"sensor"`` (default): a fixed scale, the sensor's larger side onto ``size`` cells (128 px → 64
        cells, the paper's "down-sampled to 64 × 64"), centred on the ROI box — the object's apparent size,
        a strong cue for power against pinch, is kept; ``"roi"``: the square-padded ROI box fills the frame
        (apparent size normalised away).

    Returns
    -------
    ndarray of float32, shape (size, size)
        ``frame[row, col]`` with row = rotated y (up, so plot with ``origin="lower"``), col = rotated x.
        The estimated axis is vertical through the middle. All zeros for a window with no events.

    Convention
    ----------
    A point at offset ``(dx, dy)`` from the centroid goes to ``(dx cos θ + dy sin θ, −dx sin θ + dy cos θ)``
    with θ = angle_deg: the axis direction ``(−sin θ, cos θ)`` goes to ``(0, 1)``. A shape rotated by α and
    back-rotated by α is therefore the upright shape again (up to the sensor's pixel grid).

    Raises
    ------
    ValueError
        ``events`` is not an EVENT_DTYPE array, an event lies outside ``sensor_size``, ``size < 2`` or
        ``roi_fraction`` is not in (0, 1].
    """
    fast = _accel.compiled()
    if fast is not None and (size > _accel.MAX_FRAME or not np.isfinite(angle_deg)):
        fast = None  # beyond the compiled loop's frames: numpy's
    # the compiled loop checks the coordinates as it reads them
    check_events(events, sensor_size, what="grasp_input", within_sensor=fast is None)
    if size < 2:
        raise ValueError(f"size must be at least 2, got {size}")
    if not 0.0 < roi_fraction <= 1.0:
        raise ValueError(f"roi_fraction must be in (0, 1], got {roi_fraction}")
    if scale not in ("roi", "sensor"):
        raise ValueError(f"scale must be 'roi' or 'sensor', got {scale!r}")
    frame = np.zeros((size, size), dtype=np.float32)
    if len(events) == 0:
        return frame
    width, height = sensor_size
    th = np.deg2rad(float(angle_deg))
    c, s = np.cos(th), np.sin(th)
    if fast is not None:  # steps 1-5 compiled (dvsgrasp._accel), in the order of operations below: the same frame
        with _accel.naming_off_sensor(events, sensor_size, "grasp_input"):
            fast.grasp_frame(*_accel.records(events, "x", "y"), int(width), int(height), float(c), float(s),
                             float(roi_fraction), scale == "roi", float(max(width, height)), int(size), frame)
        return frame
    x = events["x"].astype(np.float64)
    y = events["y"].astype(np.float64)
    dx = x - x.mean()
    dy = y - y.mean()
    xr = dx * c + dy * s
    yr = -dx * s + dy * c

    x0, x1 = _side_bounds(xr, roi_fraction)
    y0, y1 = _side_bounds(yr, roi_fraction)
    # One sensor pixel of margin: an event's pixel has extent, and a one-pixel-wide line must not vanish.
    x0, x1, y0, y1 = x0 - 0.5, x1 + 0.5, y0 - 0.5, y1 + 0.5
    keep = (xr >= x0) & (xr <= x1) & (yr >= y0) & (yr <= y1)
    xr, yr = xr[keep], yr[keep]
    side = max(x1 - x0, y1 - y0) if scale == "roi" else float(max(width, height))
    cx, cy = 0.5 * (x0 + x1), 0.5 * (y0 + y1)
    if scale == "sensor":  # the fixed square may be smaller than a long object's box: crop to it
        half = 0.5 * side
        keep = (np.abs(xr - cx) < half) & (np.abs(yr - cy) < half)
        xr, yr = xr[keep], yr[keep]

    # Cell coordinates: integer k is the centre of cell k.
    u = (xr - (cx - 0.5 * side)) / side * size - 0.5
    v = (yr - (cy - 0.5 * side)) / side * size - 0.5
    u0 = np.floor(u)
    v0 = np.floor(v)
    fu = u - u0
    fv = v - v0
    u0 = u0.astype(np.intp)
    v0 = v0.astype(np.intp)
    # Splat into a frame with a one-cell border so that u0 = -1 or u0 + 1 = size need no special case.
    stride = size + 2
    base = (v0 + 1) * stride + (u0 + 1)
    idx = np.concatenate((base, base + 1, base + stride, base + stride + 1))
    w = np.concatenate(((1 - fu) * (1 - fv), fu * (1 - fv), (1 - fu) * fv, fu * fv))
    acc = np.bincount(idx, weights=w, minlength=stride * stride)[: stride * stride]
    img = acc.reshape(stride, stride)[1:-1, 1:-1]
    occupied = img[img > 0]
    if len(occupied) == 0:
        return frame
    scale = _quantile(occupied, 0.99)
    np.minimum(img / scale, 1.0, out=img)
    frame[:] = img
    return frame


def grasp_inputs(
    windows: Iterable[np.ndarray],
    angles_deg: Iterable[float],
    sensor_size: tuple[int, int] = (128, 128),
    size: int = INPUT_SIZE,
    roi_fraction: float = 0.98,
    scale: str = "sensor",
) -> np.ndarray:
    """:func:`grasp_input` for many windows: ``(n, size, size)`` float32."""
    frames = [grasp_input(w, a, sensor_size, size, roi_fraction, scale) for w, a in zip(windows, angles_deg, strict=True)]
    if not frames:
        return np.zeros((0, size, size), dtype=np.float32)
    return np.stack(frames)
