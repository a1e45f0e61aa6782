"""The real-time pipeline: events in, one decision per window out, one command per approach.

Data flow per N-event window (window k = events [kN, (k+1)N) of the valid events received)::

    WindowChain: background-activity filter (state spans windows) → select_object (is one object in view?)
        → estimate_orientation → grasp_input, of the object's events → model.predict

Then a :class:`Fuser` collects the windows of one approach and issues a single hand command
(``rotate_wrist(angle_deg)`` then ``set_grasp(grasp)``) once the most recent windows agree and are
confident, or abstains and says why.

Feeding the same events in chunks of any size gives identical decisions: windows are defined by event
counts, and every stateful stage (the noise filter, the fuser) sees the same events in the same order.
Memory is bounded: at most one partial window is buffered, whatever the stream's length.
"""

from __future__ import annotations

import math
import time
import warnings
from collections import deque
from dataclasses import asdict, dataclass, replace
from typing import Any, Callable, Iterable, Iterator, Sequence

import numpy as np

from . import _accel
from .events import EVENT_DTYPE, Recording, check_events, compress_events
from .hand import HandController

__all__ = [
    "PipelineConfig",
    "WindowDecision",
    "Decision",
    "Fuser",
    "Pipeline",
    "StreamStats",
    "axis_mean",
    "paced",
    "run_file",
    "run_files",
    "FileRun",
    "command_hand",
    "source_chunks",
    "LIVE_PREFIXES",
    "is_live",
]

from .grasp import GRASPS
from .grasp._decision import DEFAULT_RULE, decide, rule_scores
from .chain import WindowChain
from .select import DEFAULT_MAX_COVERAGE


#: The sequential rule's clip of a window's probability (:attr:`PipelineConfig.min_evidence`): a float32 sigmoid
#: saturates at 1.0, and a saturated window must not carry unbounded evidence.
EVIDENCE_CLIP = 1e-4
#: The sequential rule's default threshold: the evidence of one window at p = 0.999 (``log(0.999 / 0.001)`` = 6.91;
#: 6.9 a hair below it), carried by the two windows the rule needs at least — two windows at p ≥ 0.97 each. A
#: point of the sweep in docs/pipeline.md (the others: 9.2, the most one window carries, ``log((1 − c) / c)`` for
#: c = ``EVIDENCE_CLIP``; 13.8; 18.4, two such windows, the default until 2026-12-23), chosen as the smallest one
#: that on the validation split and the development real recordings commands no worse than 18.4.
DEFAULT_MIN_EVIDENCE = 6.9


def axis_mean(angles_deg: Sequence[float], weights: Sequence[float] | None = None) -> tuple[float, float]:
    """Circular mean and spread of axes (period 180°).

    Convention: angles in degrees from +y, counter-clockwise positive; the mean is wrapped to [−90, 90).
    The spread is the circular standard deviation of the axes, in degrees (0 when they all agree).

    Returns ``(nan, inf)`` for an empty input.
    """
    a = np.radians(np.asarray(angles_deg, dtype=float)) * 2.0
    if a.size == 0:
        return math.nan, math.inf
    w = np.ones_like(a) if weights is None else np.asarray(weights, dtype=float)
    z = np.sum(w * np.exp(1j * a)) / max(np.sum(w), 1e-12)
    r = min(abs(z), 1.0)
    mean = math.degrees(np.angle(z) / 2.0)
    mean = (mean + 90.0) % 180.0 - 90.0
    spread = math.degrees(math.sqrt(-2.0 * math.log(r)) / 2.0) if r > 0 else math.inf
    return mean, spread


@dataclass(frozen=True)
class PipelineConfig:
    """Every threshold of the pipeline, with the defaults chosen on the benchmark (see docs/pipeline.md).

    Parameters
    ----------
    n_events : events per window (the paper's temporal ROI).
    orientation : a method of :data:`dvsgrasp.orientation.METHODS` (default ``"combined"``; ``"prst"``: PRST+NDIST
        with our additions, ``"paper"``: as the paper writes it, ``"pca"``).
    noise_filter : apply the background-activity filter before the ROI.
    max_coverage : a window whose events cover more than this share of the view shows a scene, not an object: it
        abstains and clears the fused windows (:func:`dvsgrasp.select.select_object`; 1.0 turns the check off).
    min_window_score : a window abstains (``grasp`` = None) when its decided grasp's probability is below this.
    grasp_rule : how a grasp is decided from the heads (:data:`dvsgrasp.grasp.DECISION_RULES`): ``"pinch_first"``
        (the default: pinch wherever the pinch head says yes, else ``"applicable"``; chosen by leave-classes-out
        validation, docs/grasp.md), ``"applicable"`` (the grasp most likely applicable under Table I, tripod wherever
        power is) or ``"argmax"`` (the paper's decision).
    fuse_windows : the fused decision looks at the most recent this-many usable windows.
    min_windows : fewest usable windows before a command may issue.
    min_confidence : the fused probability of the chosen grasp must reach this (0.6 since 2026-12-18, chosen on the
        validation split of the decisions table with the ``"pinch_first"`` rule; 0.95 before; docs/pipeline.md).
    min_evidence : the sequential rule (ours; ``None`` turns it off; docs/pipeline.md). A command may also
        issue before ``min_windows`` windows, from two on, once the fused windows' evidence for the fused grasp —
        the sum over them of its log-odds, ``log(p / (1 − p))`` with p clipped to [``EVIDENCE_CLIP``,
        1 − ``EVIDENCE_CLIP``] — reaches this; the angle spread, the agreement and ``min_confidence`` hold as always.
        One window carries at most ``log((1 − c) / c)`` = 9.21 for c = 1e-4; the default
        (``DEFAULT_MIN_EVIDENCE`` = 6.9, one window's evidence at p = 0.999) asks for two windows at p ≥ 0.97 each.
    min_agreement : fraction of the fused windows whose own grasp equals the fused grasp.
    max_spread_deg : circular spread of the fused windows' angles must not exceed this.
    rearm_us : for a live stream: this long (event time, µs) after a command, a new approach begins and the next
        command may issue. ``None`` (files): one command per stream until :meth:`Pipeline.finish`.
    """

    n_events: int = 2000
    orientation: str = "combined"
    noise_filter: bool = True
    max_coverage: float = DEFAULT_MAX_COVERAGE
    min_window_score: float = 0.5
    grasp_rule: str = DEFAULT_RULE
    fuse_windows: int = 5
    min_windows: int = 3
    min_confidence: float = 0.6
    min_evidence: float | None = DEFAULT_MIN_EVIDENCE
    min_agreement: float = 0.6
    max_spread_deg: float = 5.0
    rearm_us: int | None = None

    def __post_init__(self) -> None:
        if not 0.0 < self.max_coverage <= 1.0:
            raise ValueError(f"max_coverage must be in (0, 1], got {self.max_coverage}")
        if self.n_events < 10:
            raise ValueError(f"n_events must be >= 10, got {self.n_events}")
        from .grasp import DECISION_RULES
        from .orientation import METHODS

        if self.grasp_rule not in DECISION_RULES:
            raise ValueError(f"grasp_rule must be one of {DECISION_RULES}, got {self.grasp_rule!r}")
        if self.orientation not in METHODS:
            raise ValueError(f"orientation must be one of {tuple(METHODS)}, got {self.orientation!r}")
        if not 1 <= self.min_windows <= self.fuse_windows:
            raise ValueError("need 1 <= min_windows <= fuse_windows")
        if self.min_evidence is not None and not self.min_evidence > 0:
            raise ValueError(f"min_evidence must be > 0 or None, got {self.min_evidence}")
        if self.rearm_us is not None and self.rearm_us < 0:
            raise ValueError(f"rearm_us must be >= 0 or None, got {self.rearm_us}")


@dataclass(frozen=True)
class WindowDecision:
    """What one window says. ``grasp`` is None when the window abstains, and ``reason`` says why.

    ``n_events`` counts the window's events, ``n_used`` those the orientation used: inside the spatial ROI of the
    object's events after the noise filter (without the selection, as ``dvsgrasp orient`` counts them, for a
    window whose events are all the object's; for a window with no object: the events after the noise filter). ``object_in_view`` is False when the window
    shows a scene rather than one object (:func:`dvsgrasp.select.select_object`).
    """

    window: int
    t_start_us: int
    t_end_us: int
    n_events: int
    n_used: int
    angle_deg: float | None
    reliable: bool
    grasp: str | None
    scores: dict[str, float]
    confidence: float
    reason: str = ""
    object_in_view: bool = True

    def to_json(self) -> dict[str, Any]:
        # Rounded for reading only; the fuser works on the full values, in which two confident heads
        # (1 − 1e-9 and 1 − 1e-12) still differ.
        d = asdict(self)
        # a window without scores (no reliable orientation) says so as its grasp does: null, not {}
        d["scores"] = {g: round(v, 6) for g, v in self.scores.items()} if self.scores else None
        d["confidence"] = round(self.confidence, 6)
        return d


@dataclass(frozen=True)
class Decision:
    """The command for one approach, or the reason there is none (``issued`` False)."""

    issued: bool
    angle_deg: float | None
    grasp: str | None
    scores: dict[str, float]
    confidence: float  # mean probability of the fused grasp over the fused windows
    agreement: float  # fraction of the fused windows whose own grasp is the fused grasp
    spread_deg: float | None  # circular spread of the fused windows' angles
    n_windows: int
    windows: tuple[int, ...]
    t_us: int | None
    reason: str
    evidence: float | None = None  # the fused grasp's summed log-odds over the fused windows (min_evidence)

    def to_json(self) -> dict[str, Any]:
        d = asdict(self)
        d["windows"] = list(self.windows)
        return d


class Fuser:
    """Fuse the usable windows of one approach into one command (or an abstention).

    A window is usable when its orientation is reliable and its scores exist. A window that shows no object (a
    scene) breaks the approach: the windows before it are dropped. The fuser keeps the
    most recent ``fuse_windows`` usable windows and issues once all of: at least ``min_windows`` of them (or two
    whose evidence for the fused grasp reaches ``min_evidence``: the sequential rule), their angles' circular spread ≤ ``max_spread_deg``, the vote for the fused grasp (the mean scores decided by
    ``grasp_rule``: :func:`dvsgrasp.grasp.decide`) ≥ ``min_agreement`` and its probability ≥ ``min_confidence``. After issuing it stays
    silent until :meth:`reset` (one command per approach).
    """

    def __init__(self, config: PipelineConfig) -> None:
        self.config = config
        self.reset()

    def reset(self) -> None:
        self._recent: deque[WindowDecision] = deque(maxlen=self.config.fuse_windows)
        self.issued: Decision | None = None
        self.n_seen = 0
        self.n_usable = 0
        self.n_no_object = 0

    def _evaluate(self) -> Decision:
        cfg = self.config
        recent = list(self._recent)
        if not recent:
            reason = "no window with a reliable orientation" if self.n_seen else "no complete window"
            return Decision(False, None, None, {}, 0.0, 0.0, None, 0, (), None, reason)
        mean_scores = {g: float(np.mean([w.scores[g] for w in recent])) for g in GRASPS}
        gi, gp = decide([mean_scores[g] for g in GRASPS], cfg.grasp_rule)
        grasp = GRASPS[int(gi)]
        # each window's own grasp under this config's rule (so that a replay with another rule is consistent)
        per_window = [[w.scores[g] for g in GRASPS] for w in recent]
        own, own_p = decide(per_window, cfg.grasp_rule)
        agreement = float(np.mean((own == gi) & (own_p >= cfg.min_window_score)))
        angle, spread = axis_mean([w.angle_deg for w in recent])  # type: ignore[misc]
        p = np.clip(rule_scores(per_window, cfg.grasp_rule)[:, int(gi)], EVIDENCE_CLIP, 1.0 - EVIDENCE_CLIP)
        evidence = float(np.sum(np.log(p / (1.0 - p))))
        problems = []
        # two windows at least: a single angle cannot show that it holds (the spread check needs two)
        sequential = cfg.min_evidence is not None and len(recent) >= 2 and evidence >= cfg.min_evidence
        if len(recent) < cfg.min_windows and not sequential:
            why = f"only {len(recent)} usable window(s), need {cfg.min_windows}"
            if cfg.min_evidence is not None and len(recent) >= 2:  # the sequential rule could have let them through
                why += f" (or evidence {cfg.min_evidence:g}: {evidence:.1f})"
            problems.append(why)
        if spread > cfg.max_spread_deg:
            problems.append(f"angles disagree (spread {spread:.1f} deg > {cfg.max_spread_deg:g})")
        if agreement < cfg.min_agreement:
            problems.append(f"windows disagree on the grasp ({agreement:.0%} < {cfg.min_agreement:.0%})")
        if gp < cfg.min_confidence:
            problems.append(f"low confidence ({float(gp):.2f} < {cfg.min_confidence:g})")
        if problems:
            reason = "; ".join(problems)
        elif len(recent) >= cfg.min_windows and gp >= cfg.min_confidence:
            reason = "recent windows agree"
        else:
            reason = f"evidence {evidence:.1f} >= {cfg.min_evidence:g} (sequential rule)"
        return Decision(
            issued=not problems,
            angle_deg=round(angle, 3),
            grasp=grasp,
            scores={g: round(s, 6) for g, s in mean_scores.items()},
            confidence=round(float(gp), 6),
            agreement=round(agreement, 6),
            spread_deg=round(spread, 3) if math.isfinite(spread) else None,
            n_windows=len(recent),
            windows=tuple(w.window for w in recent),
            t_us=recent[-1].t_end_us,
            reason=reason,
            evidence=round(evidence, 3),
        )

    def add(self, window: WindowDecision) -> Decision | None:
        """Take one window; return the Decision the moment a command issues, else None."""
        self.n_seen += 1
        if self.issued is not None:
            return None
        if not window.object_in_view:
            self.n_no_object += 1
            self._recent.clear()  # the evidence of an approach must come from an unbroken view of the object
            return None
        if not window.reliable or not window.scores:
            return None
        self.n_usable += 1
        self._recent.append(window)
        decision = self._evaluate()
        if decision.issued:
            self.issued = decision
            return decision
        return None

    def final(self) -> Decision:
        """The issued command, or — at the end of an approach — why none issued."""
        if self.issued is not None:
            return self.issued
        d = self._evaluate()
        reason = d.reason
        if self.n_no_object:
            scene = f"no single object in view in {self.n_no_object} of {self.n_seen} windows"
            reason = scene if not self._recent else f"{scene}; {reason}"
        return replace(d, issued=False, angle_deg=None, grasp=None, reason=reason)


@dataclass
class StreamStats:
    """Every event the pipeline received is counted once: ``received = used + dropped_* + pending``."""

    received: int = 0
    used: int = 0  # went into a window and on to the estimators
    dropped_invalid: int = 0  # outside the sensor, bad polarity, or timestamp going backwards
    dropped_noise: int = 0  # removed by the background-activity filter
    pending: int = 0  # waiting for their window to fill
    windows: int = 0

    def to_json(self) -> dict[str, int]:
        return asdict(self)


WindowFn = Callable[[np.ndarray], WindowDecision]


class Pipeline:
    """Streaming decisions from events fed in chunks of any size.

    Parameters
    ----------
    sensor_size : (width, height) of the sensor the events come from.
    config : thresholds (see :class:`PipelineConfig`).
    model : a grasp model with ``predict((n, 64, 64) float32) -> (n, 3)`` probabilities in ``GRASPS`` order;
        ``None`` loads the shipped default (onnxruntime, no torch).
    hand : a :class:`~dvsgrasp.hand.HandController` that receives the command of each approach.

    Examples
    --------
    >>> pipe = Pipeline((128, 128), hand=SimulatedHand())          # doctest: +SKIP
    >>> for chunk in dvsgrasp.iter_chunks("pen.aedat"):             # doctest: +SKIP
    ...     for w in pipe.feed(chunk.events): print(w.window, w.angle_deg, w.grasp)
    >>> pipe.finish().to_json()                                     # doctest: +SKIP
    """

    def __init__(
        self,
        sensor_size: tuple[int, int] = (128, 128),
        config: PipelineConfig | None = None,
        model: Any = None,
        hand: HandController | None = None,
    ) -> None:
        self.sensor_size = (int(sensor_size[0]), int(sensor_size[1]))
        self.config = config or PipelineConfig()
        if model is None:
            from .grasp import load_model

            model = load_model()
        self.model = model
        trained = (getattr(model, "metadata", None) or {}).get("input", {}).get("window")
        if trained is not None and int(trained) != self.config.n_events:
            # a window of other length is a fainter or denser outline than any the heads were trained on
            warnings.warn(f"the grasp model was trained on {int(trained)}-event windows and this pipeline cuts "
                          f"{self.config.n_events}-event windows: its scores and the confidence threshold are not "
                          f"measured for them (train one with `dvsgrasp train --window {self.config.n_events}`)",
                          UserWarning, stacklevel=2)
        # the grasp input must be built as the model's training inputs were (size, scale, ROI fraction)
        self.chain = WindowChain(self.sensor_size, self.config.orientation, self.config.noise_filter,
                                 self.config.max_coverage, getattr(model, "input_kwargs", {}))
        self.hand = hand
        self.fuser = Fuser(self.config)
        self.stats = StreamStats()
        self.commands: list[Decision] = []
        self._buf = np.empty(self.config.n_events, dtype=EVENT_DTYPE)
        self._fill = 0
        self._last_t = np.iinfo(np.int64).min
        self._window_index = 0

    # ---- stages -------------------------------------------------------------------------------------------
    def _decide_window(self, events: np.ndarray) -> WindowDecision:
        cfg = self.config
        r = self.chain(events)
        self.stats.dropped_noise += len(events) - len(r.used)
        self.stats.used += len(r.used)
        t0, t1 = int(events["t"][0]), int(events["t"][-1])
        if r.orientation is None:  # no single object in view
            return WindowDecision(self._window_index, t0, t1, len(events), len(r.used), None, False, None, {}, 0.0,
                                  reason=r.reason, object_in_view=False)
        orient = r.orientation
        scores: dict[str, float] = {}
        grasp = None
        confidence = 0.0
        reason = r.reason
        if r.input is not None:
            probs = np.asarray(self.model.predict(r.input[None]), dtype=float)[0]
            scores = {g: float(p) for g, p in zip(GRASPS, probs)}  # full precision: see to_json
            best, p = decide(probs, cfg.grasp_rule)
            confidence = float(p)
            if confidence >= cfg.min_window_score:
                grasp = GRASPS[int(best)]
            else:
                reason = f"low grasp score ({confidence:.2f} < {cfg.min_window_score:g})"
        return WindowDecision(
            window=self._window_index,
            t_start_us=t0,
            t_end_us=t1,
            n_events=len(events),
            n_used=int(orient.n_used),  # as `dvsgrasp orient`: events inside the ROI after the noise filter
            angle_deg=round(float(orient.angle_deg), 3) if orient.reliable else None,
            reliable=bool(orient.reliable),
            grasp=grasp,
            scores=scores,
            confidence=confidence,
            reason=reason,
        )

    # ---- streaming ----------------------------------------------------------------------------------------
    def _valid(self, events: np.ndarray) -> np.ndarray:
        """Drop (and count) events outside the sensor, with a bad polarity, or going back in time."""
        w, h = self.sensor_size
        fast = _accel.compiled()
        if fast is not None:  # the same test in one compiled pass (dvsgrasp._accel)
            ok = np.empty(len(events), dtype=bool)
            latest = fast.valid_events(*_accel.records(events, "t", "x", "y", "p"), w, h, self._last_t, ok)
        else:
            ok = (events["x"] >= 0) & (events["x"] < w) & (events["y"] >= 0) & (events["y"] < h)
            ok &= (events["p"] == 0) | (events["p"] == 1)
            t = events["t"]
            # an event is on time when it is not older than every event accepted before it
            running = np.maximum.accumulate(np.where(ok, t, np.iinfo(np.int64).min))
            prev = np.concatenate(([self._last_t], np.maximum(running[:-1], self._last_t))) if len(t) else running
            ok &= t >= prev
            latest = max(self._last_t, int(t[ok][-1])) if ok.any() else self._last_t
        if ok.all():
            kept = events
        else:
            kept = compress_events(events, ok)
            self.stats.dropped_invalid += int(len(events) - len(kept))
        self._last_t = latest
        return kept

    def feed(self, events: np.ndarray | Recording) -> list[WindowDecision]:
        """Take the next chunk of events (any size); return the decisions of the windows it completed.

        When a command issues, the hand (if any) receives ``rotate_wrist`` then ``set_grasp`` before this returns.
        """
        events, _ = check_events(events, what="Pipeline.feed")
        self.stats.received += len(events)
        events = self._valid(events)
        n = self.config.n_events
        out: list[WindowDecision] = []
        i = 0
        while i < len(events):
            take = min(n - self._fill, len(events) - i)
            if self._fill == 0 and take == n:  # a whole window inside the chunk: no copy
                window = events[i : i + n]
            else:
                self._buf[self._fill : self._fill + take] = events[i : i + take]
                self._fill += take
                window = self._buf if self._fill == n else None
            i += take
            if window is not None:
                out.append(self._process(window))
                self._fill = 0
        self.stats.pending = self._fill
        return out

    def _process(self, window: np.ndarray) -> WindowDecision:
        decision = self._decide_window(window)
        self._window_index += 1
        self.stats.windows += 1
        done = self.fuser.issued
        if done is not None and self.config.rearm_us is not None and decision.t_end_us - done.t_us >= self.config.rearm_us:
            self.fuser.reset()  # a live stream: the next approach begins with this window
        issued = self.fuser.add(decision)
        if issued is not None:
            self.commands.append(issued)
            if self.hand is not None:
                command_hand(self.hand, issued)
        return decision

    def finish(self) -> Decision:
        """End the approach: the issued command, or why none issued. The fuser resets for the next approach;
        the partial window stays buffered (it is counted in ``stats.pending``)."""
        decision = self.fuser.final()
        self.fuser.reset()
        return decision

    def run(self, chunks: Iterable[np.ndarray | Recording]) -> Iterator[WindowDecision]:
        """Feed every chunk and yield each window's decision as it completes."""
        for chunk in chunks:
            yield from self.feed(chunk)


def paced(
    chunks: Iterable[Recording | np.ndarray],
    speed: float = 1.0,
    slice_us: int = 1000,
    clock: Callable[[], float] = time.perf_counter,
    sleep: Callable[[float], None] = time.sleep,
) -> Iterator[np.ndarray]:
    """Replay recorded chunks at the recording's own pace (``speed`` × real time).

    Each chunk is cut into slices of ``slice_us`` of event time, and a slice is released no earlier than
    its last event's time after the first event (scaled by ``1 / speed``), as a live camera would deliver it.
    """
    start_wall = None
    start_t = 0
    for chunk in chunks:
        ev = chunk.events if isinstance(chunk, Recording) else chunk
        if not len(ev):
            continue
        if start_wall is None:
            start_wall, start_t = clock(), int(ev["t"][0])
        edges = np.searchsorted(ev["t"], np.arange(int(ev["t"][0]) + slice_us, int(ev["t"][-1]) + slice_us, slice_us))
        lo = 0
        for hi in (*edges.tolist(), len(ev)):
            if hi <= lo:
                continue
            part = ev[lo:hi]
            due = start_wall + (int(part["t"][-1]) - start_t) / 1e6 / speed
            wait = due - clock()
            if wait > 0:
                sleep(wait)
            yield part
            lo = hi


#: FILE arguments that name a live source instead of a file (see dvsgrasp.camera.open_source); ``dv:PATH``
#: plays an AEDAT 4 recording through that same live code path.
LIVE_PREFIXES = ("camera:", "tcp://", "dv:")  # and ``camera`` alone; ``camera_bar.aedat`` is a file


def is_live(path: str) -> bool:
    """Whether ``path`` names a live source (``camera``, ``camera:NAME``, ``tcp://HOST:PORT``, ``dv:PATH``)."""
    return path == "camera" or path.startswith(LIVE_PREFIXES)


def source_chunks(path: str, layout: dict[str, Any] | None = None) -> Any:
    """The event chunks of a file, or of a live dv-processing source (``camera``, ``camera:NAME``, ``tcp://HOST:PORT``,
    ``dv:PATH``: :func:`dvsgrasp.camera.open_source`)."""
    if is_live(path):
        from .camera import iter_source, open_source

        return iter_source(open_source(path[3:] if path.startswith("dv:") else path))
    from .io import iter_chunks

    return iter_chunks(path, **(layout or {}))


def command_hand(hand: HandController, decision: Decision) -> None:
    """Send an issued command to a hand: ``rotate_wrist`` first, then ``set_grasp`` (the wrist turns before the
    fingers close)."""
    hand.rotate_wrist(decision.angle_deg, t_us=decision.t_us)  # type: ignore[arg-type]
    hand.set_grasp(decision.grasp, t_us=decision.t_us)  # type: ignore[arg-type]


@dataclass(frozen=True)
class FileRun:
    """What :func:`run_files` made of one file: its windows, its final decision and stats, or the error that
    stopped it (one bad file does not stop the others)."""

    path: str
    windows: list[WindowDecision]
    decision: Decision | None
    stats: StreamStats | None
    error: str | None = None


def _file_task(task: tuple[str, str | None, str, Any, dict[str, Any] | None]) -> FileRun:
    from .errors import DvsGraspError
    from .grasp._onnx import worker_model

    path, model_dir, classifier, config, layout = task
    windows: list[WindowDecision] = []
    try:
        decision, stats = run_file(path, worker_model(model_dir, classifier), config, on_window=windows.append,
                                   layout=layout)
    except DvsGraspError as exc:
        return FileRun(path, windows, None, None, str(exc))
    return FileRun(path, windows, decision, stats)


def run_files(paths: Sequence[str], model_dir: str | None = None, classifier: str = "cnn", config: Any = None,
              layout: dict[str, Any] | None = None, scheduler: str = "processes",
              workers: int = 1) -> Iterator[FileRun]:
    """:func:`run_file` over many recorded files (not live sources), one task per file on
    :func:`dvsgrasp.executor.map_tasks`; the results come in file order, the same for every scheduler. No hand is
    driven in the workers: send each issued command with :func:`command_hand` where the hand is."""
    from .executor import map_tasks

    live = [p for p in paths if is_live(str(p))]
    if live:
        raise ValueError(f"run_files takes recorded files, not live sources: {live[0]}")
    yield from map_tasks(_file_task, [(str(p), model_dir, classifier, config, layout) for p in paths],
                         scheduler, workers)


def run_file(path: str, model: Any, config: Any, hand: Any = None, realtime: bool = False,
             on_window: Any = None, on_command: Any = None, layout: dict[str, Any] | None = None) -> tuple[Any, Any]:
    """Run the pipeline over one file or live source; return (final Decision, stats).

    ``on_window(w)`` sees every window, ``on_command(d)`` every command the moment it issues. ``layout``: the read
    options of a bare ``.npy`` array.
    """
    from .io import read_events

    chunks = source_chunks(path, layout)
    first = next(chunks, None)
    if first is None:  # a valid file without events (a header only): no window, no command
        first = read_events(path, **(layout or {}))
    pipe = Pipeline(first.sensor_size, config=config, model=model, hand=hand)

    def all_chunks():
        yield first
        yield from chunks

    source = paced(all_chunks()) if realtime else all_chunks()
    for w in pipe.run(source):
        if on_window is not None:
            on_window(w)
        if on_command is not None and pipe.commands and pipe.commands[-1].windows[-1] == w.window:
            on_command(pipe.commands[-1])
    return pipe.finish(), pipe.stats
