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
``u = (x - origin_x) * scale``, ``v = (y - origin_y) * scale``. Angles are the same in both (in the paper's frame,
which is not turned).

A frame may be **turned** (``frame_deg``, ours, not the paper's): the box is then taken in coordinates turned by
``-frame_deg`` about the centroid, so that its sides follow an axis of the object rather than the sensor's rows.
A box along the object's principal axis turns with the object, so everything measured in the frame does too.
``to_frame`` and ``to_sensor`` include the turn; frame angles are sensor angles minus ``frame_deg``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from . import _accel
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
    frame_deg : float
        The frame's turn: its v axis points along ``frame_deg`` (degrees from the sensor's +y, counter-clockwise),
        0 for the paper's box along the sensor's rows and columns. When it is not 0, :meth:`corners` is the box
        itself and ``box`` the sensor pixels of its axis-aligned bounding box (which may reach beyond the sensor).
    box_uv : (u0, v0, u1, v1)
        The 98 % box in frame coordinates (inside the square frame, which pads it).
    """

    image: np.ndarray
    box: tuple[int, int, int, int]
    origin: tuple[float, float]
    scale: float
    scale_y: float
    centroid: tuple[float, float]
    inside: np.ndarray
    n_events: int
    frame_deg: float = 0.0
    box_uv: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)

    @property
    def size(self) -> int:
        return int(self.image.shape[0])

    @property
    def n_inside(self) -> int:
        return int(np.count_nonzero(self.inside))

    def to_frame(self, x: Any, y: Any) -> tuple[np.ndarray, np.ndarray]:
        """Sensor coordinates (continuous pixel units; a pixel's centre is ``x + 0.5``) to frame ``(u, v)``."""
        x, y = _turn(np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64), -self.frame_deg, self.centroid)
        return (x - self.origin[0]) * self.scale, (y - self.origin[1]) * self.scale_y

    def to_sensor(self, u: Any, v: Any) -> tuple[np.ndarray, np.ndarray]:
        """Frame coordinates ``(u, v)`` to sensor coordinates (continuous pixel units)."""
        x = np.asarray(u, dtype=np.float64) / self.scale + self.origin[0]
        y = np.asarray(v, dtype=np.float64) / self.scale_y + self.origin[1]
        return _turn(x, y, self.frame_deg, self.centroid)

    def corners(self) -> np.ndarray:
        """The 98 % box's outline in sensor coordinates, shape (5, 2): its four corners and the first again
        (turned with the frame)."""
        u0, v0, u1, v1 = self.box_uv
        return np.column_stack(self.to_sensor(np.array([u0, u1, u1, u0, u0]), np.array([v0, v0, v1, v1, v0])))


def _turn(x: np.ndarray, y: np.ndarray, angle_deg: float, pivot: tuple[float, float]) -> tuple[np.ndarray, np.ndarray]:
    """Points turned counter-clockwise by ``angle_deg`` about ``pivot`` (the identity for 0)."""
    if angle_deg == 0.0:
        return x, y
    t = np.radians(angle_deg)
    c, s = np.cos(t), np.sin(t)
    dx, dy = x - pivot[0], y - pivot[1]
    return pivot[0] + c * dx - s * dy, pivot[1] + s * dx + c * dy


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
    frame_deg: float = 0.0,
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
    frame_deg : float
        Turn the box (module notes): 0 (the paper) keeps it along the sensor's rows and columns; an angle in
        degrees (from +y, counter-clockwise) takes it along that axis and its perpendicular.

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
    if frame_deg != 0.0:
        return _turned_frame(ev, size, fraction, pad_square, float(frame_deg))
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
        box_uv=((x0 - ox) * sx, (y0 - oy) * sy, (x1 + 1 - ox) * sx, (y1 + 1 - oy) * sy),
    )


def _side_edge(d: np.ndarray, fraction: float) -> float:
    """How far from the centroid the box edge lies on one side: the farthest of the ``fraction`` of that side's
    events nearest to the centroid (``d``: their distances, ≥ 0). The continuous form of :func:`_side_edges`."""
    if len(d) == 0:
        return 0.0
    k = max(1, int(np.ceil(fraction * len(d) - 1e-9)))
    return float(np.partition(d, k - 1)[k - 1])


def _turned_geometry(edges: tuple[float, float, float, float], size: int,
                     pad_square: bool) -> tuple[float, float, float, float, float, float]:
    """From the turned box's four side edges (left, right, low, high: distances from the centroid): its width and
    height, the frame's corner (turned coordinates relative to the centroid) and the scales."""
    left, right, low, high = edges
    bw, bh = left + right + 1.0, low + high + 1.0
    side_x, side_y = (max(bw, bh),) * 2 if pad_square else (bw, bh)
    ou = (right - left) / 2.0 - side_x / 2.0
    ov = (high - low) / 2.0 - side_y / 2.0
    return bw, bh, ou, ov, size / side_x, size / side_y


def _turned_pixels(ev: np.ndarray, centroid: tuple[float, float], c: float, s: float, fraction: float, size: int,
                   pad_square: bool) -> tuple[tuple[float, float, float, float], np.ndarray, np.ndarray]:
    """The turned box's side edges, which events lie inside it, and the occupancy frame (numpy's loops; the
    compiled ``turned_roi`` gives the same)."""
    x, y = ev["x"], ev["y"]
    cx, cy = centroid
    dx = x + (0.5 - cx)
    dy = y + (0.5 - cy)
    du = c * dx + s * dy  # the pixel centres turned by -frame_deg, relative to the centroid
    dv = c * dy - s * dx
    edges = (_side_edge(-du[du <= 0], fraction), _side_edge(du[du >= 0], fraction),
             _side_edge(-dv[dv <= 0], fraction), _side_edge(dv[dv >= 0], fraction))
    left, right, low, high = edges
    eps = 1e-9  # the farthest kept centre itself is inside
    inside = (du >= -left - eps) & (du <= right + eps) & (dv >= -low - eps) & (dv <= high + eps)
    _, _, ou, ov, sx, sy = _turned_geometry(edges, size, pad_square)
    xi, yi = x[inside], y[inside]
    # every event lands in the frame pixel containing its pixel centre (the down-sampling rule) ...
    u = np.minimum(((du[inside] - ou) * sx).astype(np.int64), size - 1)
    v = np.minimum(((dv[inside] - ov) * sy).astype(np.int64), size - 1)
    if sx >= 1.0 and sy >= 1.0 and len(xi):
        # ... and, up-sampling, every frame pixel also takes the sensor pixel under its centre. Both, because on a
        # turned grid the frame pixels' centres (1/scale apart) can step over a sensor pixel when the scale is
        # below √2: the centres alone would lose events.
        centres = _centres(size)
        tu, tv = ou + centres / sx, ov + centres / sy
        cols = np.floor(np.add.outer(-s * tv, c * tu) + cx).astype(np.intp)  # [v, u]
        rows = np.floor(np.add.outer(c * tv, s * tu) + cy).astype(np.intp)
        px0, py0 = min(int(cols.min()), int(xi.min())), min(int(rows.min()), int(yi.min()))
        local = np.zeros((max(int(rows.max()), int(yi.max())) - py0 + 1, max(int(cols.max()), int(xi.max())) - px0 + 1),
                         dtype=np.float32)
        local[yi - py0, xi - px0] = 1.0
        image = local[rows - py0, cols - px0]
    else:
        image = np.zeros((size, size), dtype=np.float32)
    image[v, u] = 1.0
    return edges, inside, image


def _turned_frame(ev: np.ndarray, size: int, fraction: float, pad_square: bool, frame_deg: float) -> RoiFrame:
    """:func:`roi_frame` with the box turned by ``frame_deg``: the same steps on the pixel centres turned by
    ``-frame_deg`` about the centroid; the box edges fall half a pixel beyond the outermost kept centres, as
    the paper's pixel box does."""
    n = len(ev)
    t = np.radians(frame_deg)
    c, s = float(np.cos(t)), float(np.sin(t))
    fast = _accel.compiled()
    if fast is not None and size <= _accel.MAX_FRAME and np.isfinite(t):  # compiled (dvsgrasp._accel): the same answer
        image = np.empty((size, size), dtype=np.float32)
        inside = np.empty(n, dtype=bool)
        cx, cy, *edges = fast.turned_roi(*_accel.records(ev, "x", "y"), c, s, float(fraction), int(size),
                                         bool(pad_square), image, inside)
        edges = tuple(edges)
    else:
        # the mean pixel centre: the coordinates' sum is an exact integer, so this is the compiled loop's value
        cx = float(np.add.reduce(ev["x"], dtype=np.float64)) / n + 0.5
        cy = float(np.add.reduce(ev["y"], dtype=np.float64)) / n + 0.5
        edges, inside, image = _turned_pixels(ev, (cx, cy), c, s, fraction, size, pad_square)
    left, right, low, high = edges
    bw, bh, ou, ov, sx, sy = _turned_geometry(edges, size, pad_square)
    # the box in frame coordinates, and the sensor pixels its corners span
    bu0, bv0 = (-left - 0.5 - ou) * sx, (-low - 0.5 - ov) * sy
    box_uv = (bu0, bv0, bu0 + bw * sx, bv0 + bh * sy)
    # the corners, rounded to 1e-9 pixel as numpy.round(v, 9) rounds (scaled, to even, scaled back): a corner on a
    # pixel edge stays on it (no extra pixel from rounding); scalars, as the four corners are
    corners = [(cx + c * u - s * v, cy + s * u + c * v) for u, v in
               ((-left - 0.5, -low - 0.5), (right + 0.5, -low - 0.5), (right + 0.5, high + 0.5), (-left - 0.5, high + 0.5))]
    kx = [round(x * 1e9) / 1e9 for x, _ in corners]
    ky = [round(y * 1e9) / 1e9 for _, y in corners]
    box = (math.floor(min(kx)), math.floor(min(ky)), math.ceil(max(kx)) - 1, math.ceil(max(ky)) - 1)
    return RoiFrame(image=image, box=box, origin=(cx + ou, cy + ov), scale=float(sx), scale_y=float(sy),
                    centroid=(cx, cy), inside=inside, n_events=int(n), frame_deg=frame_deg, box_uv=box_uv)
