"""The temporal ROI (paper Section II-A) and the noise filters that run before the spatial ROI.

Windows
-------
:func:`count_windows` cuts a stream into consecutive, non-overlapping windows of ``N`` events (the paper's
"constant event window", N = 2000): window ``k`` holds events ``[kN, (k+1)N)`` counted from the first event.
:func:`time_windows` cuts it into windows of a fixed duration instead.

Noise
-----
A real DVS128 emits background activity (isolated events from junction leakage and shot noise, a few Hz per
pixel) and has hot pixels that fire all the time. Both pull the paper's 98 % box towards pixels far from the
object. :func:`background_activity_filter` (and its streaming form :class:`BackgroundActivityFilter`) keeps an
event only when one of its 8 neighbours fired within ``dt_us`` before it — the filter of jAER's
``BackgroundActivityFilter`` and dv-processing's ``BackgroundActivityNoiseFilter``; the streaming form, by default,
gives a slow window a longer support time (a tenth of its span, at most 100 ms). :func:`hot_pixel_mask`
finds pixels that fire far more than their neighbourhood.

Convention
----------
Events are :data:`dvsgrasp.events.EVENT_DTYPE` arrays (x right, y up, t in µs, sorted by t). Boolean pixel
masks are indexed ``mask[y, x]``.
"""

from __future__ import annotations

from typing import Any, Iterator

import numpy as np

from . import _accel
from .events import check_events, compress_events

__all__ = [
    "count_windows",
    "time_windows",
    "background_activity_filter",
    "BackgroundActivityFilter",
    "hot_pixel_mask",
    "drop_pixels",
    "DEFAULT_WINDOW",
    "DEFAULT_BA_DT_US",
    "DEFAULT_BA_SPAN_SHARE",
    "DEFAULT_BA_MAX_DT_US",
]

#: The paper's temporal ROI: 2000 events per window.
DEFAULT_WINDOW = 2000

#: Default support time of the background-activity filter (µs); see docs/orientation.md for the evidence.
DEFAULT_BA_DT_US = 10_000
#: The streaming filter's support time grows with a slow window: at least this share of the window's time span
#: (ours; a window of 2000 events that lasts 300 ms gets 30 ms), chosen on the seen classes of a fast and a slow
#: benchmark and the development real recordings (docs/orientation.md). A window shorter than
#: ``DEFAULT_BA_DT_US / DEFAULT_BA_SPAN_SHARE`` (100 ms) keeps the fixed support time.
DEFAULT_BA_SPAN_SHARE = 0.1
#: ... and at most this (µs).
DEFAULT_BA_MAX_DT_US = 100_000

# A timestamp older than any real one: a pixel that never fired supports nothing.
_NEVER = np.iinfo(np.int64).min // 4


def count_windows(events: Any, n_events: int = DEFAULT_WINDOW, partial: bool = False) -> Iterator[tuple[int, np.ndarray]]:
    """Consecutive, non-overlapping windows of ``n_events`` events.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
    n_events : int
        Events per window (the paper's N = 2000).
    partial : bool
        Also yield the last, shorter window when the stream does not end on a window boundary.

    Yields
    ------
    (k, window) : (int, ndarray)
        Window ``k`` is the view ``events[k*n_events:(k+1)*n_events]``.

    Raises
    ------
    ValueError
        ``n_events`` < 1.
    """
    ev, _ = check_events(events, what="count_windows")
    n_events = int(n_events)
    if n_events < 1:
        raise ValueError(f"n_events must be >= 1, got {n_events}")
    n_full = len(ev) // n_events
    for k in range(n_full):
        yield k, ev[k * n_events : (k + 1) * n_events]
    if partial and len(ev) > n_full * n_events:
        yield n_full, ev[n_full * n_events :]


def time_windows(
    events: Any, duration_us: int, *, start_us: int | None = None, partial: bool = False
) -> Iterator[tuple[int, np.ndarray]]:
    """Consecutive, non-overlapping windows of a fixed duration.

    Window ``k`` holds the events with ``t`` in ``[t0 + k*duration_us, t0 + (k+1)*duration_us)``, where ``t0``
    is ``start_us`` or the first event's timestamp. Empty windows are yielded too, so ``k`` always maps to the
    same time span.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
    duration_us : int
        Window length in µs (> 0).
    start_us : int, optional
        Start of window 0; default the first event's timestamp.
    partial : bool
        Also yield the last window when it reaches past the last event.

    Raises
    ------
    ValueError
        ``duration_us`` <= 0.
    """
    ev, _ = check_events(events, what="time_windows")
    duration_us = int(duration_us)
    if duration_us <= 0:
        raise ValueError(f"duration_us must be > 0, got {duration_us}")
    if len(ev) == 0:
        return
    t = ev["t"]
    t0 = int(t[0]) if start_us is None else int(start_us)
    t_last = int(t[-1])
    n_full = max(0, (t_last - t0 + 1) // duration_us)
    n_all = max(0, -(-(t_last - t0 + 1) // duration_us))
    n_yield = n_all if partial else n_full
    edges = t0 + duration_us * np.arange(n_yield + 1, dtype=np.int64)
    idx = np.searchsorted(t, edges, side="left")
    for k in range(n_yield):
        yield k, ev[idx[k] : idx[k + 1]]


class BackgroundActivityFilter:
    """Streaming background-activity filter: an event passes when one of its 8 neighbours fired within the support
    time before it.

    The memory (the last timestamp of every pixel) spans calls, so feeding a stream window by window gives the
    same result as filtering it whole at the same support time — the form the pipeline uses.

    Parameters
    ----------
    sensor_size : (width, height)
    dt_us : int
        Support time in µs: an event at time t passes if a neighbour (not the pixel itself) fired in
        ``[t - dt_us, t]`` before it in the stream. With ``span_share`` it is the shortest support time.
    span_share : float or None
        Ours: each batch's support time is ``max(dt_us, span_share × the batch's time span)``, at most
        ``max_dt_us`` (default :data:`DEFAULT_BA_SPAN_SHARE`: a 2000-event window that lasts 300 ms gets 30 ms).
        A slowly moving edge passes a pixel rarely, so in a slow window a fixed 10 ms drops signal with the noise
        (the BioLab DVS128 recordings lose half their events to it, docs/realism.md). Then the result depends on
        how the stream is cut into batches: feed it the windows. None: always ``dt_us`` (jAER's filter).
    max_dt_us : int
        The longest support time ``span_share`` may give (never below ``dt_us``).

    Notes
    -----
    As jAER's ``BackgroundActivityFilter`` (which stamps each event's time into its neighbours' cells and
    checks the event's own cell) and dv-processing's ``BackgroundActivityNoiseFilter``: the pixel's own past
    events give no support, so a hot pixel alone does not pass itself. The implementation is vectorised (one
    stable radix sort of 9 records per event and a running maximum) and gives exactly the per-event loop's
    answer at the batch's support time (:meth:`support_us`); where the optional compiled loops were built
    (:mod:`dvsgrasp._accel`) that loop itself runs, compiled.
    """

    # neighbour offsets (dy, dx), the pixel itself excluded
    _OFFSETS = ((-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))

    def __init__(self, sensor_size: tuple[int, int], dt_us: int = DEFAULT_BA_DT_US,
                 span_share: float | None = DEFAULT_BA_SPAN_SHARE, max_dt_us: int = DEFAULT_BA_MAX_DT_US) -> None:
        w, h = (int(v) for v in sensor_size)
        if w < 1 or h < 1:
            raise ValueError(f"sensor_size must be positive, got {sensor_size}")
        if dt_us < 0:
            raise ValueError(f"dt_us must be >= 0, got {dt_us}")
        if span_share is not None and not span_share >= 0:
            raise ValueError(f"span_share must be >= 0 or None, got {span_share}")
        self.sensor_size = (w, h)
        self.dt_us = int(dt_us)
        self.span_share = None if span_share is None else float(span_share)
        self.max_dt_us = max(int(max_dt_us), self.dt_us)  # a longer fixed support is never cut back
        self._w2 = w + 2  # a one-pixel frame so that neighbour offsets never wrap around a row
        self._offsets9 = np.array([0] + [dy * self._w2 + dx for dy, dx in self._OFFSETS], dtype=np.int32)
        self._sort_dtype = np.int16 if (h + 2) * (w + 2) < 2**15 else np.int32  # int16: numpy's radix sort
        # per pixel, the latest time one of its neighbours fired (before the next batch)
        self._support = np.full((h + 2) * (w + 2), _NEVER, dtype=np.int64)

    def reset(self) -> None:
        """Forget every pixel's past."""
        self._support.fill(_NEVER)

    def support_us(self, events: np.ndarray) -> int:
        """The support time (µs) this filter uses for a batch: ``dt_us``, or with ``span_share`` its share of the
        batch's time span, within ``[dt_us, max_dt_us]``."""
        if self.span_share is None or len(events) == 0:
            return self.dt_us
        span = int(events["t"][-1]) - int(events["t"][0])
        return int(min(self.max_dt_us, max(self.dt_us, self.span_share * span)))

    def mask(self, events: np.ndarray) -> np.ndarray:
        """The keep-mask (bool, one per event) of the next batch; updates the memory."""
        n = len(events)
        if n == 0:
            return np.zeros(0, dtype=bool)
        fast = _accel.compiled()
        # the compiled loop checks the coordinates as it reads them (the message, naming the event, comes from numpy)
        check_events(events, self.sensor_size, what="BackgroundActivityFilter", within_sensor=fast is None)
        if fast is not None:  # the per-event loop itself, compiled (dvsgrasp._accel): the same answer
            keep = np.empty(n, dtype=bool)
            # a support time beyond int64 passes every event either way
            with _accel.naming_off_sensor(events, self.sensor_size, "BackgroundActivityFilter"):
                fast.ba_filter(*_accel.records(events, "t", "x", "y"), self._support, self._w2,
                               min(self.support_us(events), 2**63 - 1), keep)
            return keep
        t = events["t"]
        pix = (events["y"].astype(np.int32) + 1) * self._w2 + events["x"] + 1
        # Nine records per event, in stream order: a query at its own pixel, then an emission to each
        # neighbour. A stable sort by pixel keeps stream order inside each pixel, so a running maximum of
        # (pixel, 1 + emitting event) read at a query is the latest earlier neighbour event — no search.
        rec = (pix[:, None] + self._offsets9).ravel()
        order = np.argsort(rec.astype(self._sort_dtype), kind="stable")
        n1 = n + 1
        val = np.zeros((n, 9), dtype=np.int64)
        val[:, 1:] = np.arange(1, n1)[:, None]
        acc = np.maximum.accumulate((rec.astype(np.int64) * n1 + val.ravel())[order])
        where = np.empty_like(order)
        where[order] = np.arange(len(order))
        latest = acc[where[::9]] - pix.astype(np.int64) * n1  # 1 + index of the supporting event, or <= 0
        t_prev = np.where(latest > 0, t[np.maximum(latest - 1, 0)], self._support[pix])
        keep = (t - t_prev) <= self.support_us(events)
        # the support map for the next batch: each pixel's latest neighbour emission (jAER's lastTimesMap)
        srec = rec[order]
        end = np.ones(len(srec), dtype=bool)
        end[:-1] = srec[1:] != srec[:-1]
        last = acc[end] - srec[end].astype(np.int64) * n1
        got = last > 0
        self._support[srec[end][got]] = t[last[got] - 1]
        return keep

    def __call__(self, events: np.ndarray) -> np.ndarray:
        """The events of the next batch that pass (a new array); updates the memory."""
        return compress_events(events, self.mask(events))


def background_activity_filter(
    events: Any,
    sensor_size: tuple[int, int] | None = None,
    dt_us: int = DEFAULT_BA_DT_US,
    *,
    return_mask: bool = False,
) -> np.ndarray:
    """Drop background-activity noise: keep an event only if one of its 8 neighbours fired within ``dt_us``.

    Stateless: the memory starts empty at the first event. To filter a stream window by window with memory
    that spans windows, use :class:`BackgroundActivityFilter`.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
    sensor_size : (width, height), optional
        Taken from the Recording, else ``max + 1`` of x and y.
    dt_us : int
        Support time in µs.
    return_mask : bool
        Return the boolean keep-mask instead of the kept events.

    Returns
    -------
    ndarray
        The kept events (EVENT_DTYPE), or the keep-mask when ``return_mask``.
    """
    ev, size = check_events(events, sensor_size, what="background_activity_filter")
    if size is None:
        size = (int(ev["x"].max()) + 1, int(ev["y"].max()) + 1) if len(ev) else (1, 1)
    keep = BackgroundActivityFilter(size, dt_us, span_share=None).mask(ev)  # one batch: a fixed support time
    return keep if return_mask else compress_events(ev, keep)


def hot_pixel_mask(
    events: Any,
    sensor_size: tuple[int, int] | None = None,
    *,
    ratio: float = 8.0,
    min_count: int = 20,
) -> np.ndarray:
    """Pixels that fire far more than their neighbourhood: True where hot, shape (height, width).

    A pixel is hot when it fired at least ``min_count`` times and more than ``ratio`` times the mean count of
    its 8 neighbours (plus one). An edge sweeping over the sensor excites neighbouring pixels alike, so it
    does not make a pixel hot; a stuck or leaky pixel fires alone. Learn the mask from a stretch of the
    recording (like jAER's ``HotPixelFilter`` learning period) and drop its events with :func:`drop_pixels`.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
    sensor_size : (width, height), optional
    ratio : float
        How many times its neighbourhood's mean a hot pixel's count exceeds.
    min_count : int
        A pixel with fewer events is never hot.
    """
    ev, size = check_events(events, sensor_size, what="hot_pixel_mask")
    if size is None:
        size = (int(ev["x"].max()) + 1, int(ev["y"].max()) + 1) if len(ev) else (1, 1)
    w, h = size
    counts = np.bincount(ev["y"].astype(np.int64) * w + ev["x"], minlength=w * h).reshape(h, w).astype(np.float64)
    pad = np.pad(counts, 1)
    neigh = (
        pad[:-2, :-2] + pad[:-2, 1:-1] + pad[:-2, 2:] + pad[1:-1, :-2]
        + pad[1:-1, 2:] + pad[2:, :-2] + pad[2:, 1:-1] + pad[2:, 2:]
    ) / 8.0
    return (counts >= min_count) & (counts > ratio * (neigh + 1.0))


def drop_pixels(events: Any, mask: np.ndarray) -> np.ndarray:
    """The events whose pixel is not set in ``mask`` (indexed ``mask[y, x]``, e.g. :func:`hot_pixel_mask`)."""
    ev, _ = check_events(events, what="drop_pixels")
    return ev[~mask[ev["y"], ev["x"]]]
