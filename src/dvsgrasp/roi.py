"""The spatial ROI (paper Section II-A): the 98 % box around the centroid, as a 60 × 60 occupancy frame.

The paper: "a rectangular spatial ROI was estimated according to a dynamic bounding box that enclosed 98 % of
the events on every side (up, down, left and right) of a centroid. The spatial ROI is then resized to 60 × 60
[...] All the events outside of the ROIs are not utilized."

What this module does, step by step
-----------------------------------
1. The centroid ``(cx, cy)`` is the mean of the events' pixel centres (``x + 0.5``, ``y + 0.5``).
2. On each side of it separately, the box edge is put where it encloses ``fraction`` of the events on that
   side: the left edge keeps 98 % of the events left of ``cx``, the right edge 98 % of those right of it, and
   the same for below / above ``cy``. Events outside the box are dropped.
3. The box is **padded to a square** (side = its longer side, centred on the box) before it is resized, so that
   the resize is uniform: a non-uniform resize would shear the object and change every angle measured in the
   frame. The padding is empty.
4. The square is resized to ``size × size`` (60 × 60) as an occupancy image (polarity ignored): 1 where an
   event fell, else 0. When the square is smaller than the frame (up-sampling) each frame pixel takes its
   nearest sensor pixel; when larger, each event lands in the frame pixel that contains its pixel centre, so
   no event is lost.

Convention
----------
Frame coordinates ``(u, v)`` run like the sensor's ``(x, y)`` (u right, v **up**), ``image[v, u]``, unit = one
frame pixel; pixel ``(u, v)`` covers ``[u, u+1) × [v, v+1)``. A sensor point ``(x, y)`` maps to
``u = (x - origin_x) * scale``, ``v = (y - origin_y) * scale``. Angles are the same in both.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from .events import check_events

__all__ = ["RoiFrame", "roi_frame", "roi_box", "DEFAULT_ROI_SIZE", "DEFAULT_ROI_FRACTION"]

#: The paper's frame size.
DEFAULT_ROI_SIZE = 60
#: The paper's box: 98 % of the events on every side of the centroid.
DEFAULT_ROI_FRACTION = 0.98


@dataclass(frozen=True, eq=False)
class RoiFrame:
    """One window's spatial ROI as a square occupancy frame.

    Attributes
    ----------
    image : ndarray, shape (size, size), float32
        Occupancy, 1.0 where an event fell, ``image[v, u]`` (row = v, v up).
    box : (x0, y0, x1, y1)
        The 98 % box in sensor pixels, inclusive on both ends.
    origin : (x, y)
        The sensor point (in pixel units, continuous) at the frame's corner ``(u, v) = (0, 0)``.
    scale : float
        Frame pixels per sensor pixel along u (and along v: the box is padded to a square).
    scale_y : float
        Frame pixels per sensor pixel along v; differs from ``scale`` only with ``pad_square=False``.
    centroid : (cx, cy)
        Mean pixel centre of the window's events, sensor coordinates.
    inside : ndarray of bool
        Which of the window's events lie in the box (those the frame shows).
    n_events : int
        Events in the window (inside the box or not).
    """

    image: np.ndarray
    box: tuple[int, int, int, int]
    origin: tuple[float, float]
    scale: float
    scale_y: float
    centroid: tuple[float, float]
    inside: np.ndarray
    n_events: int

    @property
    def size(self) -> int:
        return int(self.image.shape[0])

    @property
    def n_inside(self) -> int:
        return int(np.count_nonzero(self.inside))

    def to_frame(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """Sensor coordinates (continuous pixel units; a pixel's centre is ``x + 0.5``) to frame ``(u, v)``."""
        return (np.asarray(x) - self.origin[0]) * self.scale, (np.asarray(y) - self.origin[1]) * self.scale_y

    def to_sensor(self, u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
        """Frame coordinates ``(u, v)`` to sensor coordinates (continuous pixel units)."""
        return np.asarray(u) / self.scale + self.origin[0], np.asarray(v) / self.scale_y + self.origin[1]


def _side_edges(counts: np.ndarray, centre: float, fraction: float) -> tuple[int, int]:
    """Lower and upper box edge (inclusive pixel indices) enclosing ``fraction`` of each side's events.

    ``counts[i]`` is the number of events in pixel column (or row) ``i``; pixel ``i``'s centre is ``i + 0.5``.
    Events whose pixel centre lies on the centroid count on both sides.
    """
    cum = np.cumsum(counts)
    n = int(cum[-1])
    split_lo = int(np.floor(centre - 0.5))  # last pixel with centre <= centroid
    split_hi = int(np.ceil(centre - 0.5))  # first pixel with centre >= centroid
    n_low = int(cum[split_lo]) if split_lo >= 0 else 0
    n_high = n - (int(cum[split_hi - 1]) if split_hi >= 1 else 0)
    k_low = max(1, int(np.ceil(fraction * n_low - 1e-9)))
    k_high = max(1, int(np.ceil(fraction * n_high - 1e-9)))
    # lo: the largest i with (events in [i, split_lo]) >= k_low, i.e. cum[i-1] <= n_low - k_low
    lo = int(np.searchsorted(cum, n_low - k_low, side="right")) if n_low else split_hi
    # hi: the smallest i with (events in [split_hi, i]) >= k_high, i.e. cum[i] >= n - n_high + k_high
    hi = int(np.searchsorted(cum, n - n_high + k_high, side="left")) if n_high else split_lo
    return lo, hi


def roi_box(x: np.ndarray, y: np.ndarray, fraction: float = DEFAULT_ROI_FRACTION) -> tuple[tuple[int, int, int, int], tuple[float, float]]:
    """The box ``(x0, y0, x1, y1)`` (inclusive) enclosing ``fraction`` of the events on every side of their
    centroid, and the centroid ``(cx, cy)`` (mean pixel centre). ``x``, ``y`` must not be empty; negative
    coordinates are not allowed."""
    cx_counts = np.bincount(x)
    cy_counts = np.bincount(y)
    n = len(x)
    cx = float(cx_counts @ np.arange(len(cx_counts))) / n + 0.5
    cy = float(cy_counts @ np.arange(len(cy_counts))) / n + 0.5
    x0, x1 = _side_edges(cx_counts, cx, fraction)
    y0, y1 = _side_edges(cy_counts, cy, fraction)
    return (x0, y0, x1, y1), (cx, cy)


@lru_cache(maxsize=8)
def _centres(size: int) -> np.ndarray:
    return np.arange(size, dtype=np.float64) + 0.5


def roi_frame(
    events: Any,
    size: int = DEFAULT_ROI_SIZE,
    fraction: float = DEFAULT_ROI_FRACTION,
    *,
    pad_square: bool = True,
) -> RoiFrame:
    """The window's spatial ROI (the 98 % box around the centroid) as a ``size × size`` occupancy frame.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
        One window; must hold at least one event.
    size : int
        Frame side in pixels (the paper's 60).
    fraction : float
        Share of the events on each side of the centroid that the box encloses, in (0, 1].
    pad_square : bool
        Pad the box to a square before resizing (default, keeps angles). ``False`` stretches the box to the
        square frame as a plain image resize would — only for comparisons: it changes angles.

    Returns
    -------
    RoiFrame

    Raises
    ------
    ValueError
        No events, ``size`` < 2, or ``fraction`` outside (0, 1].
    FormatError
        ``events`` is not an event array.
    """
    ev, _ = check_events(events, what="roi_frame")
    if len(ev) == 0:
        raise ValueError("roi_frame needs at least one event")
    if size < 2:
        raise ValueError(f"size must be >= 2, got {size}")
    if not 0.0 < fraction <= 1.0:
        raise ValueError(f"fraction must be in (0, 1], got {fraction}")
    x = ev["x"]
    y = ev["y"]
    (x0, y0, x1, y1), centroid = roi_box(x, y, fraction)
    inside = (x >= x0) & (x <= x1) & (y >= y0) & (y <= y1)
    xi, yi = x[inside], y[inside]
    bw, bh = x1 - x0 + 1, y1 - y0 + 1
    if pad_square:
        side_x = side_y = max(bw, bh)
    else:
        side_x, side_y = bw, bh
    ox = (x0 + x1 + 1) / 2.0 - side_x / 2.0
    oy = (y0 + y1 + 1) / 2.0 - side_y / 2.0
    sx, sy = size / side_x, size / side_y
    image = np.zeros((size, size), dtype=np.float32)
    if sx >= 1.0 and sy >= 1.0:
        # up-sampling: every frame pixel takes the sensor pixel under its centre
        centres = _centres(size)
        # +1: one spare (empty) row/column on each side of the box, read by the padding
        cols = np.floor(ox + centres / sx).astype(np.intp) - (x0 - 1)
        rows = np.floor(oy + centres / sy).astype(np.intp) - (y0 - 1)
        local = np.zeros((bh + 2, bw + 2), dtype=np.float32)
        local[yi - (y0 - 1), xi - (x0 - 1)] = 1.0
        np.clip(rows, 0, bh + 1, out=rows)
        np.clip(cols, 0, bw + 1, out=cols)
        image = local[rows[:, None], cols[None, :]]
    else:
        # down-sampling: every event lands in the frame pixel containing its pixel centre
        u = np.minimum(((xi + 0.5 - ox) * sx).astype(np.int64), size - 1)
        v = np.minimum(((yi + 0.5 - oy) * sy).astype(np.int64), size - 1)
        image[v, u] = 1.0
    return RoiFrame(
        image=image,
        box=(int(x0), int(y0), int(x1), int(y1)),
        origin=(float(ox), float(oy)),
        scale=float(sx),
        scale_y=float(sy),
        centroid=centroid,
        inside=inside,
        n_events=int(len(ev)),
    )
