"""Orientation estimation (paper Section II-B): PRST+NDIST, and the PCA baseline.

:func:`estimate_orientation` takes one window of events and returns an :class:`OrientationResult` holding the
grasp-appropriate axis angle and every intermediate result (the ROI frame, I_s, the S(θ) curve, the candidates,
their edge check and W_D). The per-step functions live in :mod:`dvsgrasp.orientation._prst`.

Convention
----------
Angles in degrees from the sensor's +y axis, counter-clockwise positive, wrapped to [−90, 90); an orientation
is an axis, so errors are circular mod 180° (:func:`angle_error`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import FormatError
from ..events import EVENT_DTYPE, Recording
from ..roi import DEFAULT_ROI_FRACTION, DEFAULT_ROI_SIZE, roi_frame
from ..windows import BackgroundActivityFilter, background_activity_filter
from ._pca import pca_axis
from ._prst import (
    DEFAULT_EDGE_THRESHOLD,
    DEFAULT_MARGIN,
    DEFAULT_N_AXES,
    DEFAULT_SIGMA,
    DEFAULT_STRIDE,
    edge_scores,
    frame_centroid,
    local_maxima,
    refine_peak,
    smooth,
    symmetry_curve,
    weighted_distances,
)
from ._result import OrientationResult, angle_error, wrap_angle

__all__ = [
    "estimate_orientation",
    "OrientationResult",
    "angle_error",
    "wrap_angle",
    "METHODS",
    "DEFAULT_NOISE_FILTER",
    "DEFAULT_MIN_SYMMETRY",
]

#: The estimators :func:`estimate_orientation` knows.
METHODS = ("prst", "pca")

#: Default of ``noise_filter``: no filter inside a single-window call (see docs/orientation.md for the
#: evidence); the pipeline runs a streaming :class:`~dvsgrasp.windows.BackgroundActivityFilter` instead.
DEFAULT_NOISE_FILTER = None

#: Default of ``candidates`` (see docs/orientation.md for the evidence).
DEFAULT_CANDIDATES = "strong"
#: Default of ``min_symmetry`` (see docs/orientation.md for the evidence).
DEFAULT_MIN_SYMMETRY = 0.9
#: Default of ``min_peak_symmetry``.
DEFAULT_MIN_PEAK_SYMMETRY = 0.9

_NAN = float("nan")


def _apply_noise_filter(ev: np.ndarray, sensor_size: tuple[int, int], noise_filter: Any) -> np.ndarray:
    if noise_filter is None or noise_filter is False or noise_filter == 0:
        return ev
    if isinstance(noise_filter, BackgroundActivityFilter):
        return noise_filter(ev)
    if isinstance(noise_filter, (int, np.integer)) and not isinstance(noise_filter, bool):
        return background_activity_filter(ev, sensor_size, int(noise_filter))
    if callable(noise_filter):
        return noise_filter(ev)
    raise TypeError(f"noise_filter must be None, a time in µs, or a BackgroundActivityFilter; got {noise_filter!r}")


def estimate_orientation(
    events: Any,
    sensor_size: tuple[int, int] = (128, 128),
    method: str = "prst",
    *,
    size: int = DEFAULT_ROI_SIZE,
    fraction: float = DEFAULT_ROI_FRACTION,
    sigma: float = DEFAULT_SIGMA,
    n_axes: int = DEFAULT_N_AXES,
    margin: int = DEFAULT_MARGIN,
    stride: int = DEFAULT_STRIDE,
    mirror_step: int = 2,
    edge_threshold: float = DEFAULT_EDGE_THRESHOLD,
    candidates: str = DEFAULT_CANDIDATES,
    perpendicular_tol_deg: float = 15.0,
    min_symmetry: float = DEFAULT_MIN_SYMMETRY,
    refine: bool = True,
    min_peak_symmetry: float = DEFAULT_MIN_PEAK_SYMMETRY,
    noise_filter: Any = DEFAULT_NOISE_FILTER,
    pad_square: bool = True,
    min_events: int = 10,
    line_std_px: float = 0.5,
) -> OrientationResult:
    """The grasp-appropriate orientation of the object seen in one window of events.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
        One window (the paper: 2000 events). A Recording brings its own sensor size.
    sensor_size : (width, height)
        Used by the noise filter when ``events`` is a plain array.
    method : {"prst", "pca"}
        PRST+NDIST (the paper's method) or the PCA baseline (first principal axis of the ROI's events).
    size, fraction, pad_square
        The spatial ROI (:func:`dvsgrasp.roi.roi_frame`): a ``size × size`` frame of the box enclosing
        ``fraction`` of the events on every side of the centroid, padded to a square.
    sigma : float
        σ of the smoothing (eq. 1), frame pixels.
    n_axes : int
        Axes over 180° (36: 5° apart).
    margin : int
        Frame pixels by which I_s is extended beyond the frame for the reflections (ours; 0 = the frame only).
    stride : int
        Sample step of the S sum over the disc (2: a quarter of the pixels; 1: all).
    mirror_step : int
        Sample step of the mirror matrices for the edge check and W_D (2: every second pixel in u and v).
    edge_threshold : float
        The Sobel edge check passes a candidate whose mirror matrix has at least this share of its gradient
        energy across the axis, i.e. in edges parallel to it (:func:`~dvsgrasp.orientation._prst.edge_scores`).
        When no candidate passes, all compete on W_D.
    candidates : {"strong", "all", "perpendicular"}
        Which candidates compete on W_D after the edge check (when none passes, all do). ``"all"``: every
        local maximum (the paper). ``"strong"`` (default): only those whose S reaches ``min_symmetry`` (below).
        ``"perpendicular"``: the strongest axis and the local maximum nearest its perpendicular (within
        ``perpendicular_tol_deg``), for objects with one or two perpendicular mirror axes.
    perpendicular_tol_deg : float
        For ``candidates="perpendicular"``.
    min_symmetry : float
        For ``candidates="strong"``: of the candidates that passed the edge check, only those whose S rises at least this share of the way
        from S's minimum to the best of them compete on W_D (ours; 0 = the paper: all of them). Weak maxima
        are not symmetry axes (the diagonals of a box-like object), and W_D, which is smaller along a diagonal
        of a near-square shape, would pick them.
    refine : bool
        Refine the chosen grid axis by a parabola through S(θ) at it and its neighbours (ours, not the paper's).
    min_peak_symmetry : float
        A chosen axis whose S is below this marks the window unreliable: no strong mirror symmetry (clutter,
        a hand, the whole scene moving). Ours; on the benchmark 99 % of windows score ≥ 0.97.
    noise_filter : None, int or BackgroundActivityFilter
        None: no filter. An int: a background-activity filter with that support time (µs) over this window
        alone. A :class:`~dvsgrasp.windows.BackgroundActivityFilter`: applied with its memory (it spans calls).
    min_events : int
        Fewer events (after the filter) make the estimate unreliable.
    line_std_px : float
        Events whose spread across their principal axis is below this (sensor pixels) lie on a single straight
        line: unreliable.

    Returns
    -------
    OrientationResult
        Degenerate windows (empty, fewer than ``min_events`` events, every event in one pixel, a single straight
        line) give ``reliable=False`` and never raise.

    Raises
    ------
    FormatError
        ``events`` is not an event array or a Recording.
    ValueError
        ``method`` is unknown.
    """
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")
    if isinstance(events, Recording):
        sensor_size = events.sensor_size
        ev = events.events
    else:
        ev = events
    if not isinstance(ev, np.ndarray) or ev.dtype != EVENT_DTYPE:
        raise FormatError(f"expected an event array of dtype {EVENT_DTYPE} or a Recording, got {getattr(ev, 'dtype', type(ev))}")
    n_events = len(ev)

    def unreliable(reason: str, angle: float = _NAN, **kw: Any) -> OrientationResult:
        return OrientationResult(angle_deg=angle, reliable=False, method=method, reason=reason, n_events=n_events, **kw)

    if n_events == 0:
        return unreliable("empty window")
    ev = _apply_noise_filter(ev, sensor_size, noise_filter)
    if len(ev) == 0:
        return unreliable("no event passed the noise filter")
    x, y = ev["x"], ev["y"]
    if (x == x[0]).all() and (y == y[0]).all():
        return unreliable("every event in one pixel", n_used=len(ev))

    roi = roi_frame(ev, size, fraction, pad_square=pad_square)
    xi, yi = x[roi.inside], y[roi.inside]
    n_used = len(xi)
    pca_angle, eig, mean = pca_axis(xi, yi)
    reason = ""
    if n_used < min_events:
        reason = f"fewer than {min_events} events"
    elif not np.sqrt(max(eig[1], 0.0)) >= line_std_px:
        reason = "the events lie on a single straight line"

    if method == "pca":
        return OrientationResult(
            angle_deg=pca_angle,
            reliable=not reason and np.isfinite(pca_angle),
            method="pca",
            reason=reason if np.isfinite(pca_angle) or reason else "fewer than two events in the ROI",
            n_events=n_events,
            n_used=n_used,
            roi=roi,
            centroid=mean,
            eigenvalues=eig,
        )

    image = roi.image
    if np.count_nonzero(image) < 2:
        return unreliable("fewer than two event pixels in the frame", n_used=n_used, roi=roi, eigenvalues=eig)
    smoothed = smooth(image, sigma)
    centroid = frame_centroid(image)
    axes, sym, reflector = symmetry_curve(smoothed, centroid, n_axes, sigma, margin, stride)
    centre = reflector.centre
    cand = local_maxima(sym)
    if len(cand) == 0:  # a flat S (a disc): every axis is as good; take the first maximum
        cand = np.array([int(np.argmax(sym))])
    cand_deg = axes[cand]
    # the edge check and W_D on every mirror_step-th pixel: W_k varies over σ = 10 pixels
    mirrors = smoothed[None, ::mirror_step, ::mirror_step] * reflector.reflect_axes(cand, mirror_step)
    scores = edge_scores(mirrors, cand_deg)
    ok = scores >= edge_threshold
    wd = weighted_distances(mirrors, cand_deg, centre, mirror_step)
    if candidates == "perpendicular":
        # a household object has one mirror axis or two perpendicular ones: the strongest axis, and the
        # candidate nearest to its perpendicular (if within tolerance); spurious maxima in between (the
        # diagonals of a box) do not compete
        best = int(np.argmax(sym[cand]))
        pool = np.zeros(len(cand), dtype=bool)
        pool[best] = True
        off = np.abs(((cand_deg - cand_deg[best]) % 180.0) - 90.0)
        off[best] = np.inf
        near = int(np.argmin(off))
        if off[near] <= perpendicular_tol_deg:
            pool[near] = True
        passing = pool & ok
        if passing.any():
            pool = passing
    elif candidates == "strong":
        pool = ok if ok.any() else np.ones_like(ok)
        if min_symmetry > 0:
            # of the candidates left, only the strong symmetry axes compete on W_D
            lo = float(sym.min())
            hi = float(sym[cand][pool].max())
            pool = pool & ((sym[cand] - lo) >= min_symmetry * (hi - lo))
    elif candidates == "all":
        pool = ok if ok.any() else np.ones_like(ok)
    else:
        raise ValueError(f"candidates must be 'perpendicular', 'strong' or 'all', got {candidates!r}")
    j = int(np.argmin(np.where(pool, wd, np.inf)))
    grid_angle = float(cand_deg[j])
    peak = float(sym[cand[j]])
    if not reason and peak < min_peak_symmetry:
        reason = f"no strong mirror symmetry (S = {peak:.3f} < {min_peak_symmetry})"
    angle = grid_angle
    if refine:
        angle = grid_angle + refine_peak(sym, int(cand[j])) * (180.0 / n_axes)
    return OrientationResult(
        angle_deg=wrap_angle(angle),
        reliable=not reason,
        method="prst",
        reason=reason,
        n_events=n_events,
        n_used=n_used,
        axes_deg=axes,
        symmetry=sym,
        candidates_deg=cand_deg,
        wd=wd,
        edge_ok=ok,
        edge_score=scores,
        chosen=j,
        grid_angle_deg=grid_angle,
        peak_symmetry=peak,
        roi=roi,
        smoothed=smoothed,
        mirror=mirrors[j] if mirror_step == 1 else smoothed * reflector.reflect_axes(cand[j : j + 1])[0],
        centroid=centre,
        eigenvalues=eig,
    )
