"""The window chain: the stages every window goes through, written once.

::

    raw window → background-activity filter (memory across windows) → select_object (one object in view?)
               → estimate_orientation on the object's events → grasp_input of the object's events

The pipeline (and through it ``evaluate``'s decisions table and ``--real`` commands), the grasp data set builder
and ``bench`` all call this object, so that a model is trained on exactly the inputs it meets at run time. The grasp heads and the fusion are not part of it: a data set
needs the inputs alone, and the pipeline batches nothing.

Why the object's events, not the window's: stray blobs, a second object and the part of a hand that is not joined
to the object widen the ROI and add shapes the grasp heads never saw (on the real pens the share of windows whose
decided grasp is applicable rose from 90 % to 100 % and from 46 % to 63 %; docs/scenes.md). On a clean view the
selection keeps every event, so nothing changes there.

State lives only in the filter (:meth:`WindowChain.reset` forgets it); the stages after it are pure functions.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Iterator, Mapping

import numpy as np

from .events import compress_events
from .orientation import DEFAULT_METHOD, METHODS, OrientationResult, estimate_orientation
from .select import DEFAULT_MAX_COVERAGE, MIN_SELECTED, Selection, select_object

__all__ = ["WindowChain", "WindowResult"]


@dataclass(frozen=True, eq=False)
class WindowResult:
    """What the chain made of one window.

    Attributes
    ----------
    used : ndarray of EVENT_DTYPE
        The window's events after the noise filter.
    selection : Selection
        Which of them are the object, and whether one object is in view (``selection.found``).
    kept : ndarray of bool
        Which of ``used`` the later stages see: the selection's mask, or every event where it keeps fewer than
        ``MIN_SELECTED``.
    events : ndarray of EVENT_DTYPE
        ``used[kept]``: the object's events, those the later stages see.
    orientation : OrientationResult or None
        None when no object is in view.
    input : ndarray (size, size) float32 or None
        The grasp input, back-rotated by the estimated angle; None when there is no object, or the orientation is
        unreliable (nothing to back-rotate by) and no input was asked for all the same.
    """

    used: np.ndarray
    selection: Selection
    kept: np.ndarray
    events: np.ndarray
    orientation: OrientationResult | None
    input: np.ndarray | None

    @property
    def reason(self) -> str:
        """Why the window has no grasp input (``""`` when it has one)."""
        if not self.selection.found:
            return self.selection.reason
        assert self.orientation is not None
        return self.orientation.reason if not self.orientation.reliable else ""


@dataclass
class WindowChain:
    """The stages of one stream of windows (module notes).

    Parameters
    ----------
    sensor_size : (width, height)
    orientation : str
        A method of :data:`dvsgrasp.orientation.METHODS` (default ``"combined"``).
    noise_filter : bool
        Apply the background-activity filter (its memory spans the windows of one stream).
    max_coverage : float
        :func:`dvsgrasp.select.select_object`'s threshold for "no single object in view" (1.0: never).
    input_kwargs : mapping
        :func:`dvsgrasp.grasp.grasp_input`'s ``size`` and ``scale``, as the model was trained
        (``model.input_kwargs``).

    Examples
    --------
    >>> from dvsgrasp.simulate import simulate_recording
    >>> rec = simulate_recording("pen", rotation_deg=30.0)
    >>> chain = WindowChain(rec.sensor_size)
    >>> r = chain(rec.events[:2000])
    >>> r.selection.found, r.orientation.reliable, r.input.shape
    (True, True, (64, 64))
    """

    sensor_size: tuple[int, int]
    orientation: str = DEFAULT_METHOD
    noise_filter: bool = True
    max_coverage: float = DEFAULT_MAX_COVERAGE
    input_kwargs: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.sensor_size = (int(self.sensor_size[0]), int(self.sensor_size[1]))
        if self.orientation not in METHODS:
            raise ValueError(f"orientation must be one of {tuple(METHODS)}, got {self.orientation!r}")
        self.input_kwargs = dict(self.input_kwargs)
        self.reset()

    def reset(self) -> None:
        """Forget the filter's memory: the next window starts a new stream."""
        from .windows import BackgroundActivityFilter

        self._filter = BackgroundActivityFilter(self.sensor_size) if self.noise_filter else None

    def filter_mask(self, window: np.ndarray) -> np.ndarray:
        """Which of the window's events pass the background-activity filter (updates its memory)."""
        return self._filter.mask(window) if self._filter is not None else np.ones(len(window), dtype=bool)

    def filter(self, window: np.ndarray) -> np.ndarray:
        """The window's events that pass the background-activity filter (updates its memory)."""
        return self._filter(window) if self._filter is not None else window

    def __call__(self, window: np.ndarray) -> WindowResult:
        """Every stage for the next raw window of the stream."""
        return self.after_filter(self.filter(window))

    def after_filter(self, used: np.ndarray, angle_deg: float | None = None, always_input: bool = False) -> WindowResult:
        """The stages after the filter. ``angle_deg`` replaces the estimate for the back-rotation (studies with the
        true axis; the orientation is still estimated and reported). ``always_input``: build the grasp input also
        where the orientation is unreliable, from its best guess (a data set keeps every window)."""
        sel = select_object(used, self.sensor_size, max_coverage=self.max_coverage)
        n_kept = int(np.count_nonzero(sel.mask))
        kept = sel.mask if MIN_SELECTED <= n_kept else np.ones(len(used), dtype=bool)
        events = used if kept.all() else compress_events(used, kept)
        if not sel.found:
            return WindowResult(used, sel, kept, events, None, None)
        # combined would select the object again: it is selected already
        r = estimate_orientation(events, self.sensor_size, method=self.orientation, noise_filter=False, select=False)
        if self.orientation == "combined":
            r = replace(r, selected_share=sel.share)  # the chain's selection is combined's
        angle = r.angle_deg if angle_deg is None else angle_deg
        wanted = r.reliable or angle_deg is not None or always_input
        x = self.grasp_input(events, angle) if wanted and np.isfinite(angle) else None
        return WindowResult(used, sel, kept, events, r, x)

    def grasp_input(self, events: np.ndarray, angle_deg: float) -> np.ndarray:
        """:func:`dvsgrasp.grasp.grasp_input` with this chain's sensor and input options."""
        from .grasp import grasp_input

        return grasp_input(events, angle_deg, sensor_size=self.sensor_size, **self.input_kwargs)

    def windows(self, recording: Any, n_events: int) -> Iterator[tuple[int, np.ndarray, WindowResult]]:
        """``(k, raw window, result)`` for every full window of a recording, from a fresh filter."""
        from .windows import count_windows

        self.reset()
        for k, w in count_windows(recording, n_events):
            yield k, w, self(w)
