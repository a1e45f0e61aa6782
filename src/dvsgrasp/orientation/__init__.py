"""Orientation estimation (paper Section II-B): a registry of methods, one function each.

:func:`estimate_orientation` takes one window of events and returns an :class:`OrientationResult` holding the
grasp-appropriate axis angle and every intermediate result (the ROI frame, I_s, the S(θ) curve, the candidates,
their edge check and W_D). The per-step functions live in :mod:`dvsgrasp.orientation._prst`.

=============  =======================================================================================
method         what it is
=============  =======================================================================================
``paper``      PRST+NDIST as the paper writes it: S over the frame, every local maximum, edge check 0.5,
               the 5° grid, no abstention
``prst``       PRST+NDIST with our additions: I_s extended beyond the frame, edge check 0.65, only strong
               symmetry axes compete on W_D, sub-grid refinement, abstention when S < 0.9
``pca``        the paper's baseline: the first principal axis of the ROI's events
``combined``   (the default) the object's events first (:func:`dvsgrasp.select.select_object`: no stray blob,
               no second object), then ``prst`` on them, and of its strong symmetry axes the one along which
               the object is longest; unreliable when the object is clearly elongated and its long axis (PCA)
               disagrees with the symmetry axis; with ``edges=True`` (not yet the default), last, the
               straight edges on both sides of the axis, where there are such, set it (a box turned in depth:
               :mod:`dvsgrasp.orientation._edges`)
=============  =======================================================================================

Adding a method is one function ``(events, sensor_size, n_events, **options) -> OrientationResult`` and one
:func:`register_method` call; the CLI choices, ``evaluate --real`` and the pipeline read :data:`METHODS`.

Convention
----------
Angles in degrees from the sensor's +y axis, counter-clockwise positive, wrapped to [−90, 90); an orientation
is an axis, so errors are circular mod 180° (:func:`angle_error`).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable

import numpy as np

from .. import _accel
from ..events import Recording, check_events, compress_events, make_events  # noqa: F401 (make_events: the doctest)
from ..roi import DEFAULT_ROI_FRACTION, DEFAULT_ROI_SIZE, roi_frame
from ..windows import BackgroundActivityFilter, background_activity_filter
from ._edges import MIN_EDGE_PROMINENCE, straight_edges
from ._pca import event_pca
from ._prst import (
    DEFAULT_EDGE_THRESHOLD,
    DEFAULT_MARGIN,
    DEFAULT_N_AXES,
    DEFAULT_SIGMA,
    DEFAULT_STRIDE,
    frame_centroid,
    local_maxima,
    mirror_checks,
    refine_peak,
    smooth,
    symmetry_curve,
)
from ..select import MIN_SELECTED, select_object
from ._result import OrientationResult, angle_error, wrap_angle

__all__ = [
    "estimate_orientation",
    "OrientationResult",
    "OrientationMethod",
    "angle_error",
    "wrap_angle",
    "METHODS",
    "DEFAULT_METHOD",
    "register_method",
    "DEFAULT_NOISE_FILTER",
    "DEFAULT_MIN_SYMMETRY",
    "ELONGATED",
    "orient_file",
    "orient_files",
    "orient_windows",
]


@dataclass(frozen=True)
class OrientationMethod:
    """One entry of :data:`METHODS`: ``estimate(events, sensor_size, n_events, **options)`` takes the window's
    events after the noise filter (``n_events`` counts them before it) and returns an :class:`OrientationResult`
    whose ``method`` is ``name``. ``label`` names it in tables (it says whose it is: "(ours)", "(paper)")."""

    name: str
    estimate: Callable[..., OrientationResult]
    label: str
    description: str = ""


#: The estimators :func:`estimate_orientation` knows, by name (in the order tables list them).
METHODS: dict[str, OrientationMethod] = {}

#: The method :func:`estimate_orientation` and the pipeline use unless told otherwise.
DEFAULT_METHOD = "combined"

#: ``combined``: an object whose principal axes' spread ratio √(λ1/λ2) reaches this is clearly elongated, so its
#: long axis is its grasp axis; a symmetry axis more than 10° away is a conflict (chosen: docs/orientation.md).
ELONGATED = 2.5


def register_method(name: str, estimate: Callable[..., OrientationResult], label: str | None = None,
                    description: str = "") -> OrientationMethod:
    """Add an orientation method (or replace one of that name); returns its entry.

    Examples
    --------
    >>> def vertical(events, sensor_size, n_events, **options):
    ...     return OrientationResult(angle_deg=0.0, reliable=True, method="vertical", n_events=n_events)
    >>> _ = register_method("vertical", vertical, "always vertical")
    >>> estimate_orientation(make_events([0, 1, 2], [1, 2, 3], [1, 2, 3], [1, 1, 0]), method="vertical").angle_deg
    0.0
    >>> del METHODS["vertical"]
    """
    entry = OrientationMethod(name, estimate, label or name, description)
    METHODS[name] = entry
    return entry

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
    method: str = DEFAULT_METHOD,
    *,
    noise_filter: Any = DEFAULT_NOISE_FILTER,
    **options: Any,
) -> OrientationResult:
    """The grasp-appropriate orientation of the object seen in one window of events.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
        One window (the paper: 2000 events). A Recording brings its own sensor size.
    sensor_size : (width, height)
        Used by the noise filter when ``events`` is a plain array.
    method : str
        A name in :data:`METHODS`: ``"combined"`` (the default: object selection, then PRST+NDIST with our
        additions, checked against the long axis), ``"prst"`` (PRST+NDIST with our additions), ``"paper"``
        (PRST+NDIST as the paper writes it) or ``"pca"`` (the baseline: first principal axis of the ROI's events).
        The options below are passed to it; PCA reads only the ROI's and the degeneracy checks'.
    **options
        The method's options; for the PRST-based methods (their defaults in brackets):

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
    frame : {"sensor", "principal"}
        Where the ROI box lies: along the sensor's rows and columns (``"sensor"``, the paper; the default of
        ``prst`` and ``paper``) or along the principal axis of the events (``"principal"``, ours; the default of
        ``combined``). In the principal frame the box, the 36 axes and so the answer turn with the object.
    select : bool
        For ``"combined"``: find the object's events first (:func:`~dvsgrasp.select.select_object`). False when
        the caller has done so already (:class:`dvsgrasp.chain.WindowChain`).
    edges : bool
        For ``"combined"``: let the object's straight edges along the axis set it last
        (:mod:`~dvsgrasp.orientation._edges`; default False, docs/orientation.md, "Straight edges").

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
    entry = METHODS.get(method)
    if entry is None:
        raise ValueError(f"method must be one of {tuple(METHODS)}, got {method!r}")
    unknown = set(options) - _OPTIONS
    if unknown:
        raise TypeError(f"estimate_orientation() got unexpected option(s) {sorted(unknown)}")
    if isinstance(events, Recording):
        sensor_size = events.sensor_size
    ev, _ = check_events(events, what="estimate_orientation")
    n_events = len(ev)
    if n_events == 0:
        return _unreliable(method, n_events, "empty window")
    ev = _apply_noise_filter(ev, sensor_size, noise_filter)
    if len(ev) == 0:
        return _unreliable(method, n_events, "no event passed the noise filter")
    x, y = ev["x"], ev["y"]
    # every event in one pixel: the first and last event's pixels tell most windows apart without a pass
    if x[0] == x[-1] and y[0] == y[-1] and (x == x[0]).all() and (y == y[0]).all():
        return _unreliable(method, n_events, "every event in one pixel", n_used=len(ev))
    return entry.estimate(ev, tuple(sensor_size), n_events, **options)


def _unreliable(method: str, n_events: int, reason: str, angle: float = _NAN, **kw: Any) -> OrientationResult:
    return OrientationResult(angle_deg=angle, reliable=False, method=method, reason=reason, n_events=n_events, **kw)


#: The PRST+NDIST options and their defaults (the ROI's and the degeneracy checks' are shared with PCA).
_PRST_DEFAULTS: dict[str, Any] = dict(
    size=DEFAULT_ROI_SIZE, fraction=DEFAULT_ROI_FRACTION, sigma=DEFAULT_SIGMA, n_axes=DEFAULT_N_AXES,
    margin=DEFAULT_MARGIN, stride=DEFAULT_STRIDE, mirror_step=2, edge_threshold=DEFAULT_EDGE_THRESHOLD,
    candidates=DEFAULT_CANDIDATES, perpendicular_tol_deg=15.0, min_symmetry=DEFAULT_MIN_SYMMETRY, refine=True,
    min_peak_symmetry=DEFAULT_MIN_PEAK_SYMMETRY, pad_square=True, min_events=10, line_std_px=0.5, select=True,
    frame="sensor", edges=False,
)
_OPTIONS = frozenset(_PRST_DEFAULTS)

#: The paper as written (docs/orientation.md, the ablation's first row), and no abstention: the paper has none.
PAPER_OPTIONS: dict[str, Any] = dict(margin=0, min_symmetry=0.0, edge_threshold=0.5, refine=False,
                                     min_peak_symmetry=0.0)


def _frame_deg(ev: np.ndarray, frame: str) -> float:
    """The ROI frame's turn: 0 along the sensor (the paper), or the events' principal axis (ours)."""
    if frame == "sensor":
        return 0.0
    if frame != "principal":
        raise ValueError(f"frame must be 'sensor' or 'principal', got {frame!r}")
    angle = event_pca(ev)[0]
    return float(angle) if np.isfinite(angle) else 0.0


def _roi_and_pca(ev: np.ndarray, o: dict[str, Any]) -> tuple[Any, int, float, np.ndarray, tuple[float, float], str]:
    """The spatial ROI, the PCA axis of its events, and the degeneracy reason ("" when none)."""
    roi = roi_frame(ev, o["size"], o["fraction"], pad_square=o["pad_square"], frame_deg=_frame_deg(ev, o["frame"]))
    n_used = roi.n_inside
    pca_angle, eig, mean = event_pca(ev, roi.inside)
    reason = ""
    if n_used < o["min_events"]:
        reason = f"fewer than {o['min_events']} events"
    elif not np.sqrt(max(eig[1], 0.0)) >= o["line_std_px"]:
        reason = "the events lie on a single straight line"
    return roi, n_used, pca_angle, eig, mean, reason


def _elongation(eig: np.ndarray) -> float:
    return float(np.sqrt(eig[0] / eig[1])) if eig[1] > 0 else float("inf")


def _pca(ev: np.ndarray, sensor_size: tuple[int, int], n_events: int, **options: Any) -> OrientationResult:
    """The PCA baseline: the first principal axis of the ROI's events."""
    o = {**_PRST_DEFAULTS, **options}
    roi, n_used, pca_angle, eig, mean, reason = _roi_and_pca(ev, o)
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
        pca_deg=pca_angle,
        elongation=_elongation(eig),
    )


def _prst(ev: np.ndarray, sensor_size: tuple[int, int], n_events: int, *, method: str = "prst",
          selected_share: float = _NAN, **options: Any) -> OrientationResult:
    """PRST+NDIST with our additions (the option defaults); ``method`` and ``selected_share`` name the result for
    the methods built on it (one result built per window, not one and a copy)."""
    o = {**_PRST_DEFAULTS, **options}
    roi, n_used, pca_angle, eig, mean, reason = _roi_and_pca(ev, o)
    sigma, n_axes, mirror_step, candidates = o["sigma"], o["n_axes"], o["mirror_step"], o["candidates"]
    image = roi.image
    if np.count_nonzero(image) < 2:
        return _unreliable(method, n_events, "fewer than two event pixels in the frame", n_used=n_used, roi=roi,
                           eigenvalues=eig, selected_share=selected_share)
    smoothed = smooth(image, sigma)
    centroid = frame_centroid(image)
    axes, sym, reflector = symmetry_curve(smoothed, centroid, n_axes, sigma, o["margin"], o["stride"])
    centre = reflector.centre
    cand = local_maxima(sym)
    if len(cand) == 0:  # a flat S (a disc): every axis is as good; take the first maximum
        cand = np.array([int(np.argmax(sym))])
    cand_deg = axes[cand]
    # the edge check and W_D on every mirror_step-th pixel: W_k varies over σ = 10 pixels
    mirrors, scores, wd = mirror_checks(smoothed, reflector, cand, cand_deg, mirror_step)
    ok = scores >= o["edge_threshold"]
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
        if off[near] <= o["perpendicular_tol_deg"]:
            pool[near] = True
        passing = pool & ok
        if passing.any():
            pool = passing
    elif candidates == "strong":
        pool = ok if ok.any() else np.ones_like(ok)
        if o["min_symmetry"] > 0:
            # of the candidates left, only the strong symmetry axes compete on W_D
            lo = float(sym.min())
            hi = float(sym[cand][pool].max())
            pool = pool & ((sym[cand] - lo) >= o["min_symmetry"] * (hi - lo))
    elif candidates == "all":
        pool = ok if ok.any() else np.ones_like(ok)
    else:
        raise ValueError(f"candidates must be 'perpendicular', 'strong' or 'all', got {candidates!r}")
    # the least W_D; candidates within rounding of it (an exactly symmetric shape's equivalent axes) are a tie, which
    # goes to the first: so the answer does not depend on the order in which an implementation adds (dvsgrasp._accel)
    pooled = np.where(pool, wd, np.inf)
    j = int(np.argmax(pooled <= pooled.min() * (1.0 + WD_TIE)))
    grid_angle = float(cand_deg[j])
    peak = float(sym[cand[j]])
    if not reason and peak < o["min_peak_symmetry"]:
        reason = f"no strong mirror symmetry (S = {peak:.3f} < {o['min_peak_symmetry']})"
    angle = grid_angle
    if o["refine"]:
        angle = grid_angle + refine_peak(sym, int(cand[j])) * (180.0 / n_axes)
    turn = roi.frame_deg
    if turn:  # frame angles to sensor angles; the axes stay in circular order, from the lowest
        turned = wrap_angle(axes + turn)
        order = np.argsort(turned, kind="stable")
        axes, sym = turned[order], sym[order]
        cand_deg, grid_angle, angle = wrap_angle(cand_deg + turn), float(wrap_angle(grid_angle + turn)), angle + turn
    return OrientationResult(
        angle_deg=wrap_angle(angle),
        reliable=not reason,
        method=method,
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
        pca_deg=pca_angle,
        elongation=_elongation(eig),
        selected_share=selected_share,
    )


def _paper(ev: np.ndarray, sensor_size: tuple[int, int], n_events: int, **options: Any) -> OrientationResult:
    """PRST+NDIST as the paper writes it (:data:`PAPER_OPTIONS` over any options given)."""
    return _prst(ev, sensor_size, n_events, method="paper", **{**options, **PAPER_OPTIONS})


#: Two candidates' W_D within this relative difference are a tie (to rounding: the float64 sums agree to about
#: 1e-14), which goes to the first candidate.
WD_TIE = 1e-9

#: ``combined``: the PRST candidates whose S rises at least this share of the way from S's minimum to the best
#: candidate compete on their extent (chosen: docs/orientation.md).
COMBINED_MIN_SYMMETRY = 0.5


def _percentiles_2_98(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.percentile(a, (2, 98), axis=1)`` (its linear rule, to the last bit) from one partial sort: 4× faster."""
    n = a.shape[1]
    out = []
    for q in (0.02, 0.98):
        h = (n - 1) * q
        k = int(np.floor(h))
        out.append((k, min(k + 1, n - 1), h - k))
    part = np.partition(a, sorted({i for k0, k1, _ in out for i in (k0, k1)}), axis=1)
    res = []
    for k0, k1, t in out:
        lo, hi = part[:, k0], part[:, k1]
        d = hi - lo
        res.append(hi - d * (1 - t) if t >= 0.5 else lo + d * t)  # numpy's _lerp
    return res[0], res[1]


def _extent_ratios(x: np.ndarray, y: np.ndarray, angles_deg: np.ndarray) -> np.ndarray:
    """Per axis: the points' length along it over their width across it (2nd to 98th percentile of each)."""
    t = np.radians(np.asarray(angles_deg, dtype=np.float64))
    c, s = np.cos(t), np.sin(t)
    fast = _accel.compiled()
    if fast is not None and len(x):  # compiled (dvsgrasp._accel): the same products and order statistics
        out = np.empty(len(t))
        fast.extent_ratios(np.ascontiguousarray(x, dtype=np.float64), np.ascontiguousarray(y, dtype=np.float64),
                           c, s, out)
        return out
    proj = np.concatenate([np.outer(-s, x) + np.outer(c, y), np.outer(c, x) + np.outer(s, y)])  # along; across
    lo, hi = _percentiles_2_98(proj)
    span = hi - lo
    k = len(t)
    return span[:k] / np.maximum(span[k:], 1e-9)


def _combined(ev: np.ndarray, sensor_size: tuple[int, int], n_events: int, **options: Any) -> OrientationResult:
    """The default: the object's events, their strong symmetry axes, the one along the object's length.

    Why: stray blobs and a second object pull the 98 % box and the symmetry off the object (the real pens), so
    the object is found first (:func:`~dvsgrasp.select.select_object`). On its events PRST finds the mirror
    axes, in a ROI frame turned to the events' principal axis (``frame="principal"``): a box along the sensor's
    rows changes with the object's angle, so the answer did not turn with the object (real windows turned in
    software: 87 % of pairs, against 95 % in the principal frame, docs/orientation.md). A box-like or squat
    object has two strong mirror axes, and W_D hardly tells them apart (a 1.2 : 1 box), so of the strong
    candidates (S at least ``COMBINED_MIN_SYMMETRY`` of the way up) the one along which the object is longest
    compared with its width wins. For a clearly elongated object (√(λ1/λ2) ≥ ``ELONGATED``) the long
    axis is the grasp axis too, so a symmetry axis more than 10° from it is a conflict: ``reliable=False``.
    Otherwise the window is as reliable as PRST's own answer (its W_D choice's S against ``min_peak_symmetry``),
    also where the extents chose another strong candidate (those rise at least halfway up S). With ``edges=True``
    (not yet the default: docs/orientation.md, "Straight edges"), last, where the object has a prominent straight
    edge on each side of the axis within ``EDGE_RANGE_DEG`` of it (a box turned in depth is a parallelogram whose
    diagonal its symmetry follows; :mod:`~dvsgrasp.orientation._edges`), the mean of the two edges' directions is
    the axis (``edges_deg``).
    """
    if options.get("select", True):
        sel = select_object(ev, sensor_size)
        kept = int(sel.mask.sum())
        share = sel.share if kept >= MIN_SELECTED else 1.0  # too little left: the selection is not used
        used = ev if kept == len(ev) or kept < MIN_SELECTED else compress_events(ev, sel.mask)
    else:  # the caller (the window chain) has selected the object's events already
        share, used = float("nan"), ev
    r = _prst(used, sensor_size, n_events, method="combined", selected_share=share, **{"frame": "principal", **options})
    if r.reliable and len(r.candidates_deg) > 1:
        idx = np.searchsorted(r.axes_deg, r.candidates_deg)  # the axes are sorted; the candidates are among them
        s = r.symmetry[idx]
        ok = r.edge_ok if r.edge_ok.any() else np.ones(len(idx), dtype=bool)
        lo, hi = float(r.symmetry.min()), float(s[ok].max())
        pool = np.flatnonzero(ok & ((s - lo) >= COMBINED_MIN_SYMMETRY * (hi - lo)))
        if len(pool) > 1:
            x = used["x"][r.roi.inside].astype(np.float64)
            y = used["y"][r.roi.inside].astype(np.float64)
            j = int(pool[np.argmax(_extent_ratios(x, y, r.candidates_deg[pool]))])
            if j != r.chosen:
                grid = float(r.candidates_deg[j])
                angle = grid + (refine_peak(r.symmetry, int(idx[j])) * (180.0 / len(r.axes_deg)) if options.get("refine", True)
                                else 0.0)
                r = replace(r, angle_deg=wrap_angle(angle), chosen=j, grid_angle_deg=grid,
                            peak_symmetry=float(s[j]), mirror=None)
    if not r.reason and r.elongation >= ELONGATED and angle_error(r.angle_deg, r.pca_deg) > 10.0:
        r = replace(r, reliable=False, reason=(f"the symmetry axis ({r.angle_deg:+.1f}°) and the long axis "
                                               f"({r.pca_deg:+.1f}°) of an elongated object disagree"))
    if options.get("edges", False) and r.roi is not None and np.isfinite(r.angle_deg):
        # last, the straight edges along the axis set it where both sides have one (._edges: a box turned in
        # depth), on all the object's events: the 98 % box, turned to a parallelogram's diagonal, clips the long
        # edges' ends; the window's reliability stays the symmetry axis'
        d, p = straight_edges(used["x"], used["y"], r.angle_deg)
        if (p >= MIN_EDGE_PROMINENCE).all():
            r = replace(r, angle_deg=wrap_angle(float(d.mean())), edges_deg=tuple(wrap_angle(d).tolist()))
    return r


register_method("combined", _combined, "combined (ours)",
                "object selection, then PRST+NDIST with our additions, checked against the long axis")
register_method("prst", _prst, "PRST+NDIST (ours)", "PRST+NDIST with our additions (docs/orientation.md)")
register_method("paper", _paper, "PRST+NDIST (paper)", "PRST+NDIST as the paper writes it")
register_method("pca", _pca, "PCA", "the first principal axis of the ROI's events (the paper's baseline)")

from ._file import orient_file, orient_files, orient_windows  # noqa: E402  (it calls estimate_orientation, defined above)
