"""Object selection (before the ROI): which events of a window belong to the object, not to stray blobs or a
second object.

The paper's 98 % box takes every event of the window. On a real camera a window also holds stray blobs (a
reflection, flicker, the background behind a moving object) and sometimes a second object; both pull the box and
the symmetry away from the object. :func:`select_object` keeps the object's cluster:

1. the pixels that fired are dilated by ``grow`` pixels (3 on a 128-pixel sensor, scaled with the sensor), so
   that the pieces of one outline join — a DVS sees only the edges that cross the motion, so an outline falls
   apart into pieces a few pixels apart;
2. 8-connected components of that mask; the one holding the most events is the object's core;
3. other components are kept when they hold at least ``min_share`` of the core's events (not a stray blob) and
   lie within ``max_gap`` × the core's bounding-box diagonal of the core's box (not a second object further away).

A component that reaches the sensor's border on two sides and is a thin straight band (its events spread less
than ``line_std_px`` across their principal axis) is a straight edge across the view — a table's edge, a door
frame — and is never the object (``DEFAULT_LINE_STD_PX``), unless the window holds nothing else.

Chosen on the benchmark's seen classes and the development real recordings (docs/orientation.md); the numbers
are ``DEFAULT_GROW_PX``, ``DEFAULT_MIN_SHARE`` and ``DEFAULT_MAX_GAP``.

Nothing to grasp
----------------
A graspable object, seen from where the hand pre-shapes, fills part of the view; a room, a street, a person or a
face seen by a moving camera fire edges over most of it. So a window whose dilated events (step 1) cover more than
``max_coverage`` of the sensor's area (``DEFAULT_MAX_COVERAGE``) shows a scene, not an object: the selection says so
in ``reason`` and the pipeline abstains (docs/scenes.md; the threshold lies above every seen-class window of the
benchmark and every labelled window of the development recordings, chosen on those alone).

Convention
----------
Events are :data:`dvsgrasp.events.EVENT_DTYPE` arrays, x right, y up; masks are over events (``(n,)`` bool).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import _accel
from .events import check_within_sensor

__all__ = ["Selection", "select_object", "components", "DEFAULT_GROW_PX", "DEFAULT_MIN_SHARE", "DEFAULT_MAX_GAP",
           "DEFAULT_MAX_COVERAGE", "DEFAULT_LINE_STD_PX", "MIN_SELECTED"]

#: Dilation that joins an outline's pieces, pixels on a 128-pixel-wide sensor (scaled with the sensor's size).
DEFAULT_GROW_PX = 3
#: A component joins the object when it holds at least this share of the core component's events.
DEFAULT_MIN_SHARE = 0.1
#: ... and its bounding box lies within this share of the core's box diagonal from the core's box.
DEFAULT_MAX_GAP = 0.3
#: A window whose dilated events cover more than this share of the view shows a scene, not one object.
DEFAULT_MAX_COVERAGE = 0.35
#: A component that reaches the border on two sides and spreads less than this across its axis (pixels on a
#: 128-pixel sensor, scaled with it) is a straight edge across the view (a table's edge), not an object.
DEFAULT_LINE_STD_PX = 1.5
#: A selection that keeps fewer events than this is not used (the window's events go on unselected).
MIN_SELECTED = 20

_EIGHT = np.ones((3, 3), dtype=bool)


@dataclass(frozen=True)
class Selection:
    """Which events of a window are the object.

    Attributes
    ----------
    mask : ndarray of bool, shape (n,)
        True for the object's events.
    share : float
        ``mask.mean()``: the object's share of the window's events (1.0 when nothing was dropped).
    n_components : int
        Components after the dilation (1: one cluster; more: stray blobs or other objects).
    n_kept : int
        Components kept as the object.
    coverage : float
        Share of the sensor's area within the dilation of an event of the window (0 to 1).
    reason : str
        Why the window shows a scene rather than one object (``""`` otherwise): the events cover more than
        ``max_coverage`` of the view. An empty window is no scene (the orientation says it is empty).
    """

    mask: np.ndarray
    share: float
    n_components: int
    n_kept: int
    coverage: float = 0.0
    reason: str = ""

    @property
    def found(self) -> bool:
        """True when the window shows one object to grasp."""
        return not self.reason


def _dilate(mask: np.ndarray, r: int) -> np.ndarray:
    """Binary dilation by a (2r+1)² square (as r 3×3 dilations), by shifted ORs along each axis: a few µs on a
    128 × 128 sensor where scipy's filters take ten times as long."""
    h, w = mask.shape
    pad = np.zeros((h + 2 * r, w), dtype=bool)
    pad[r : r + h] = mask
    rows = pad[0:h].copy()
    for k in range(1, 2 * r + 1):
        rows |= pad[k : k + h]
    pad = np.zeros((h, w + 2 * r), dtype=bool)
    pad[:, r : r + w] = rows
    out = pad[:, 0:w].copy()
    for k in range(1, 2 * r + 1):
        out |= pad[:, k : k + w]
    return out


def components(events: np.ndarray, sensor_size: tuple[int, int], grow: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The 8-connected components of the pixels that fired, dilated by ``grow`` pixels.

    Returns ``(per_event, counts, labels)``: each event's component (1..K), the events per component (index 0,
    the background, holds 0) and the ``(height, width)`` label image (0 outside the dilated pixels).
    """
    return _components(events, sensor_size, grow)[:3]


def _components(events: np.ndarray, sensor_size: tuple[int, int], grow: int
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`components` and the components' boxes (:func:`_label`)."""
    w, h = int(sensor_size[0]), int(sensor_size[1])
    x = events["x"].astype(np.intp)
    y = events["y"].astype(np.intp)
    fast = _accel.compiled()
    if fast is not None:  # the fired pixels and their dilation in one compiled pass (dvsgrasp._accel)
        fired = np.empty((h, w), dtype=bool)
        with _accel.naming_off_sensor(events, (w, h), "select_object"):
            fast.fired_dilated(*_accel.records(events, "x", "y"), w, h, max(int(grow), 0), fired)
    else:
        check_within_sensor(events, (w, h), "select_object")
        fired = np.zeros((h, w), dtype=bool)
        fired[y, x] = True
        if grow > 0:
            fired = _dilate(fired, grow)
    lab, boxes = _label(fired)
    per_event = lab.ravel().take(y * w + x)  # lab[y, x], by flat index: a third of the time
    counts = np.bincount(per_event, minlength=len(boxes) + 1)
    counts[0] = 0
    return per_event, counts, lab, boxes


def _label(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``scipy.ndimage.label`` (8-connected) and ``find_objects`` of a 2-D bool mask: the label image (int32, 1..K
    in the raster order of each component's first pixel) and the boxes, (K, 4) int ``(row start, row stop, column
    start, column stop)``, stops exclusive. The compiled loop where it was built (dvsgrasp._accel: the same
    numbers, and scipy is not imported at run time), else scipy's."""
    h, w = mask.shape
    fast = _accel.compiled()
    if fast is not None:
        lab = np.empty((h, w), dtype=np.int32)
        m = np.ascontiguousarray(mask)
        _, boxes = fast.label8(m.view(np.uint8) if m.dtype == bool else m.astype(np.uint8), h, w, lab)
        return lab, np.frombuffer(boxes, dtype=np.int32).reshape(-1, 4)
    from scipy import ndimage  # 0.3 s to import in a new process: only where the compiled loops are missing

    lab, n_lab = ndimage.label(mask, structure=_EIGHT)
    boxes = np.array([(b[0].start, b[0].stop, b[1].start, b[1].stop) for b in ndimage.find_objects(lab)],
                     dtype=np.int32).reshape(-1, 4)
    return lab.astype(np.int32, copy=False), boxes


def _lines_across(events: np.ndarray, per_event: np.ndarray, counts: np.ndarray, boxes: np.ndarray, sensor_size: tuple[int, int],
                  max_std: float) -> np.ndarray:
    """Per component (index 0: the background, never a line): is it a straight edge across the view — it reaches the
    sensor's border on two sides and its events spread less than ``max_std`` pixels across their principal axis?"""
    w, h = sensor_size
    n = len(counts)
    line = np.zeros(n, dtype=bool)
    touches = np.zeros(n, dtype=np.int64)
    touches[1:] = ((boxes[:, 2] == 0).astype(np.int64) + (boxes[:, 3] == w) + (boxes[:, 0] == 0)
                   + (boxes[:, 1] == h))
    cand = np.flatnonzero(touches >= 2)
    if len(cand) == 0:
        return line
    # the candidates' coordinate sums: exact integers either way (float64 holds every one of them), so the
    # compiled moments of each candidate and numpy's weighted counts over all components give the same floats
    fast = _accel.compiled()
    if fast is not None:
        ev = _accel.records(events, "x", "y")
        sums = np.array([fast.moments(*ev, (per_event == j).view(np.uint8))[1:] for j in cand], dtype=np.float64).T
    else:
        x = events["x"].astype(np.float64)
        y = events["y"].astype(np.float64)
        sums = np.array([np.bincount(per_event, weights=wt, minlength=n)[cand] for wt in (x, y, x * x, y * y, x * y)])
    c = np.maximum(counts[cand], 1).astype(np.float64)
    mx, my = sums[0] / c, sums[1] / c
    sxx = sums[2] / c - mx**2
    syy = sums[3] / c - my**2
    sxy = sums[4] / c - mx * my
    minor = 0.5 * (sxx + syy) - np.sqrt(np.maximum(0.25 * (sxx - syy) ** 2 + sxy**2, 0.0))
    line[cand] = np.sqrt(np.maximum(minor, 0.0)) < max_std
    return line


def select_object(
    events: np.ndarray,
    sensor_size: tuple[int, int],
    *,
    grow_px: int = DEFAULT_GROW_PX,
    min_share: float = DEFAULT_MIN_SHARE,
    max_gap: float = DEFAULT_MAX_GAP,
    max_coverage: float = DEFAULT_MAX_COVERAGE,
    line_std_px: float = DEFAULT_LINE_STD_PX,
) -> Selection:
    """The object's events in one window (module notes).

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE
        One window, after the noise filter.
    sensor_size : (width, height)
    grow_px : int
        Dilation in pixels for a 128-pixel sensor; ``round(grow_px × max(width, height) / 128)`` on others.
    min_share, max_gap, max_coverage, line_std_px : float
        See the module notes (``max_coverage=1`` never finds a scene, ``line_std_px=0`` no edge across the view).

    Returns
    -------
    Selection
        An empty window gives an empty mask and share 0 (and no reason: it shows no scene).

    Examples
    --------
    >>> import numpy as np
    >>> from dvsgrasp.events import make_events
    >>> x = np.r_[np.full(50, 20), 100]                   # a line of 50 events and one stray event
    >>> y = np.r_[np.arange(10, 60), 100]
    >>> sel = select_object(make_events(np.arange(51), x, y, np.ones(51)), (128, 128))
    >>> int(sel.mask.sum()), sel.n_components
    (50, 2)
    >>> sel.found, round(sel.coverage, 3)                  # a line covers little of the view
    (True, 0.027)
    """
    n = len(events)
    if n == 0:
        return Selection(np.zeros(0, dtype=bool), 0.0, 0, 0, 0.0, "")
    w, h = int(sensor_size[0]), int(sensor_size[1])
    grow = max(1, int(round(grow_px * max(w, h) / 128.0)))
    per_event, counts, lab, boxes = _components(events, (w, h), grow)
    n_lab = len(counts) - 1
    # one component is the object whatever its shape; with several, a straight edge across the view is not
    line = (_lines_across(events, per_event, counts, boxes, (w, h), line_std_px * max(w, h) / 128.0) if n_lab > 1
            else np.zeros(n_lab + 1, dtype=bool))
    if line[1:].all():
        line[:] = False  # nothing but straight edges: leave the window as it is
    core = int(np.argmax(np.where(line, 0, counts)))
    keep = (counts >= min_share * counts[core]) & ~line
    keep[0] = False
    if n_lab > 1 and keep.sum() > 1:
        cy0, cy1, cx0, cx1 = (int(v) for v in boxes[core - 1])
        reach = max_gap * np.hypot(cy1 - cy0, cx1 - cx0)
        for j in np.flatnonzero(keep):
            if j == core:
                continue
            by0, by1, bx0, bx1 = (int(v) for v in boxes[j - 1])
            gap_y = max(by0 - cy1, cy0 - by1, 0)
            gap_x = max(bx0 - cx1, cx0 - bx1, 0)
            if np.hypot(gap_x, gap_y) > reach:
                keep[j] = False  # a second object, further away than the object's own size
    mask = keep[per_event]
    coverage = float(np.count_nonzero(lab)) / lab.size
    reason = ""
    if coverage > max_coverage:
        reason = f"no single object in view: events cover {coverage:.0%} of it (> {max_coverage:.0%})"
    # the share as a count over n: mean()'s float64 sum of 0s and 1s is this exact count, and 5 µs slower
    return Selection(mask, int(np.count_nonzero(mask)) / n, int(n_lab), int(np.count_nonzero(keep)), coverage, reason)
