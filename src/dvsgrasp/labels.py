"""Labelled real windows: a proposed grasp axis per window, checked by a person, stored with its history.

Real recordings come without angles. :func:`propose_labels` suggests one per window by a stated rule, a
contact sheet (:func:`write_sheets`) shows every window with its proposed axis, and a person's corrections
(:func:`parse_corrections`, :func:`apply_corrections`) reject windows or set their angles in a second step.
The result is a small JSON label file that names its recording by SHA-256, so that a label can never be
scored against another file.

Convention
----------
Window ``k`` of size N is events ``[kN, (k+1)N)`` counted from the recording's first event; angles are degrees
from the sensor's +y axis, counter-clockwise positive, in [−90, 90) (y up). ``center_xy`` is in sensor pixels.

The proposal rule (``PROPOSAL_RULE``), per window after the streaming background-activity filter:

1. the *largest blob*: connected components (8-neighbour) of the pixels that fired, after one dilation that
   joins an edge's broken pixels; the blob holding the most events is the object candidate;
2. if the blob holds fewer than ``MIN_BLOB_SHARE`` of the window's events, or the window has fewer than
   ``MIN_EVENTS`` events after the filter, it is proposed *rejected* ("no single clean object");
3. if the blob is clearly elongated (``sqrt(λ1/λ2) ≥ PROPOSAL_ELONGATED``), the proposal is the blob's long axis
   (rule ``blob``);
4. otherwise PRST+NDIST on the window: if reliable and within 10° of the blob's axis, PRST's angle (rule
   ``prst+blob``); if it disagrees, PRST's angle flagged for review (``prst?``); if PRST abstains, the blob
   axis flagged for review (``blob?``).

A person then looks at every window and corrects what is wrong; what a proposal rule got right stays as
proposed, and the file says which labels were changed by hand. The thresholds only decide what is proposed
and what is flagged; the person decides the label.

Corrections (one per line, ``#`` starts a comment; ``RANGES`` is e.g. ``3-7,12``)::

    reject RANGES REASON...     the window has no defined grasp axis (still, out of view, edge-on)
    set RANGES ANGLE [NOTE...]  the axis is ANGLE degrees
    use RANGES blob|line|prst|pca   take that estimate (stored with the proposal) as the label
    hand RANGES                 the holding hand is in view (nohand RANGES: it is not)
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import math
import os
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable, Sequence

import numpy as np

from ._defaults import default_real_dir, name_in_real_dir
from .errors import DvsGraspError
from .events import Recording

__all__ = [
    "LABEL_FORMAT",
    "PROPOSAL_RULE",
    "WindowLabel",
    "Labels",
    "LabelError",
    "sha256_file",
    "largest_blob",
    "propose_labels",
    "new_labels",
    "parse_corrections",
    "apply_corrections",
    "read_labels",
    "write_labels",
    "write_sheets",
    "parse_ranges",
    "default_real_dir",
    "find_recording",
]

#: The label file's format tag (a reader refuses others).
LABEL_FORMAT = "dvsgrasp-labels/1"
#: The proposal rule's name and parameters, stored in each file.
MIN_EVENTS = 200
MIN_BLOB_SHARE = 0.5
PROPOSAL_ELONGATED = 2.5
AGREE_DEG = 10.0
PROPOSAL_RULE = {
    "name": "largest-blob long axis, else PRST+NDIST (see dvsgrasp.labels)",
    "min_events": MIN_EVENTS,
    "min_blob_share": MIN_BLOB_SHARE,
    "elongated": PROPOSAL_ELONGATED,
    "agree_deg": AGREE_DEG,
}
_ALTERNATIVES = ("blob", "line", "prst", "pca")
_LETTERS = {"blob": "B", "line": "L", "prst": "P", "pca": "C"}  # as the contact sheets abbreviate them


class LabelError(DvsGraspError):
    """A label file that does not fit its recording, or a correction that cannot be applied."""


def _now() -> str:
    return _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def sha256_file(path: str | os.PathLike[str]) -> str:
    """Hex SHA-256 of a file's bytes."""
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# ----------------------------------------------------------------------------------------------------------------
# the label file


@dataclass(frozen=True)
class WindowLabel:
    """One window's label.

    ``status`` is ``"labelled"`` (``angle_deg`` is the grasp axis) or ``"rejected"`` (no defined axis; ``reason``
    says why). ``made_by`` is ``"proposed"`` (the rule's proposal, checked by eye and kept) or ``"corrected"``
    (changed by a person's correction). The proposal stays recorded beside the label: ``rule`` names the proposal
    rule's branch, ``proposed_deg`` its angle (None: proposed rejected, ``proposed_reason`` why), ``alternatives``
    the estimates a correction may ``use``. ``review``: the proposal asks for a person's attention (cleared once
    corrections were applied, i.e. once a person looked). ``hand``: the holding hand is in view.
    """

    window: int
    t_start_us: int
    t_end_us: int
    status: str
    angle_deg: float | None
    made_by: str = "proposed"
    rule: str = ""
    proposed_deg: float | None = None
    proposed_reason: str = ""
    review: bool = False
    reason: str = ""
    hand: bool = False
    center_xy: tuple[float, float] | None = None
    alternatives: dict[str, float | None] = field(default_factory=dict)
    changed_at: str | None = None

    @property
    def labelled(self) -> bool:
        return self.status == "labelled"


@dataclass
class Labels:
    """The labels of one recording: what it is, which file (SHA-256), and one :class:`WindowLabel` per window."""

    recording: dict[str, Any]
    window_size: int
    object: str
    class_name: str
    grasps: tuple[str, ...]
    windows: list[WindowLabel]
    created: str = ""
    history: list[dict[str, Any]] = field(default_factory=list)
    proposal: dict[str, Any] = field(default_factory=lambda: dict(PROPOSAL_RULE))

    @property
    def labelled(self) -> list[WindowLabel]:
        return [w for w in self.windows if w.labelled]

    def to_json(self) -> dict[str, Any]:
        return {
            "format": LABEL_FORMAT,
            "recording": self.recording,
            "window_size": self.window_size,
            "object": self.object,
            "class": self.class_name,
            "grasps": list(self.grasps),
            "created": self.created,
            "proposal": self.proposal,
            "history": self.history,
            "windows": [_window_json(w) for w in self.windows],
        }

    @classmethod
    def from_json(cls, d: dict[str, Any], source: str = "labels") -> "Labels":
        if d.get("format") != LABEL_FORMAT:
            raise LabelError(f"{source}: not a dvsgrasp label file (format {d.get('format')!r}, expected {LABEL_FORMAT!r})")
        try:
            windows = [WindowLabel(**{**w, "center_xy": tuple(w["center_xy"]) if w.get("center_xy") else None})
                       for w in d["windows"]]
            return cls(recording=dict(d["recording"]), window_size=int(d["window_size"]), object=str(d["object"]),
                       class_name=str(d["class"]), grasps=tuple(d["grasps"]), windows=windows,
                       created=str(d.get("created", "")), history=list(d.get("history", [])),
                       proposal=dict(d.get("proposal", {})))
        except (KeyError, TypeError, ValueError) as exc:
            raise LabelError(f"{source}: malformed label file: {exc}") from None


def _round(v: float | None, nd: int = 2) -> float | None:
    return None if v is None or not math.isfinite(v) else round(float(v), nd)


def _window_json(w: WindowLabel) -> dict[str, Any]:
    d = asdict(w)
    d["angle_deg"] = _round(w.angle_deg)
    d["proposed_deg"] = _round(w.proposed_deg)
    d["center_xy"] = None if w.center_xy is None else [round(float(v), 2) for v in w.center_xy]
    d["alternatives"] = {k: _round(v) for k, v in w.alternatives.items()}
    return d


def write_labels(path: str | os.PathLike[str], labels: Labels) -> None:
    """Write the label file (JSON, one window per line so that a diff shows what changed)."""
    d = labels.to_json()
    windows = d.pop("windows")
    head = json.dumps(d, indent=1)[:-2]
    body = ",\n".join("  " + json.dumps(w) for w in windows)
    Path(path).write_text(f'{head},\n "windows": [\n{body}\n ]\n}}\n')


def read_labels(path: str | os.PathLike[str], recording_path: str | os.PathLike[str] | None = None) -> Labels:
    """Read a label file; with ``recording_path``, check that the file is the one labelled.

    Raises
    ------
    LabelError
        The file is not a label file, or ``recording_path``'s SHA-256 differs from the one the labels name.
    """
    try:
        d = json.loads(Path(path).read_text())
    except (OSError, ValueError) as exc:
        raise LabelError(f"{path}: cannot read the label file: {exc}") from None
    if not isinstance(d, dict):
        raise LabelError(f"{path}: not a dvsgrasp label file (a JSON {type(d).__name__}, expected an object)")
    labels = Labels.from_json(d, str(path))
    if recording_path is not None:
        check_recording(labels, recording_path, str(path))
    return labels


def check_recording(labels: Labels, recording_path: str | os.PathLike[str], source: str = "labels") -> None:
    """Raise :class:`LabelError` unless ``recording_path`` has the SHA-256 the labels name."""
    digest = sha256_file(recording_path)
    if digest != labels.recording.get("sha256"):
        raise LabelError(
            f"{source}: labels are for {labels.recording.get('file')} (SHA-256 {labels.recording.get('sha256', '')[:12]}…), "
            f"but {recording_path} has SHA-256 {digest[:12]}…: not the recording that was labelled"
        )


def find_recording(labels: Labels, label_path: str | os.PathLike[str], data_dir: str | os.PathLike[str] | None = None) -> Path:
    """The recording a label file names: its ``path`` under ``data_dir`` (default :func:`default_real_dir`),
    else next to the label file; checked by SHA-256.

    Raises
    ------
    LabelError
        Not found, or found with another SHA-256.
    """
    rel = labels.recording.get("path") or labels.recording.get("file", "")
    roots = [Path(data_dir)] if data_dir is not None else [default_real_dir()]
    roots.append(Path(label_path).parent)
    for root in roots:
        for cand in (root / rel, root / Path(rel).name):
            if cand.is_file():
                check_recording(labels, cand, str(label_path))
                return cand
    raise LabelError(f"{label_path}: recording {rel} not found under {', '.join(str(r) for r in roots)} "
                     "(set DVSGRASP_REAL_DATA or pass the data folder)")


# ----------------------------------------------------------------------------------------------------------------
# proposals


def largest_blob(events: np.ndarray, sensor_size: tuple[int, int]) -> tuple[np.ndarray, float]:
    """The events of the largest connected blob (by events) and its share of the window's events.

    Pixels that fired, dilated once (8-neighbour) so that an edge's broken pixels join, then labelled into
    8-connected components (:func:`dvsgrasp.select.components`). Returns ``(bool mask over events, share)``; an
    empty window gives an empty mask, 0.
    """
    from .select import components

    if len(events) == 0:
        return np.zeros(0, dtype=bool), 0.0
    per_event, counts, _ = components(events, sensor_size, 1)
    best = int(np.argmax(counts))
    return per_event == best, float(counts[best] / len(events))


def dominant_line_deg(x: np.ndarray, y: np.ndarray, bins_deg: float = 1.0) -> float:
    """The direction of the longest straight edge among the points ``(x, y)`` (sensor pixels, y up), by a Hough
    transform: for each normal angle θ the points are binned by ρ = x cos θ + y sin θ (1-pixel bins, smoothed
    over 3), and the θ whose fullest bin holds most points wins. The line's direction, from +y counter-clockwise,
    equals θ (a vertical line has its normal along +x, θ = 0). NaN for fewer than two points.

    Neither PRST nor PCA: an estimate that looks at straight edges (a pen's sides, a phone's long edges, a mug's
    walls), so that a label proposal does not only echo the methods it will judge.
    """
    from .orientation._edges import fired_pixels, offset_counts

    if len(x) < 2:
        return float("nan")
    px = fired_pixels(x, y)
    theta = np.radians(np.arange(-90.0, 90.0, bins_deg))
    rho = np.cos(theta)[:, None] * px[0] + np.sin(theta)[:, None] * px[1]  # (angles, points)
    acc = np.pad(offset_counts(np.rint(rho - rho.min()).astype(np.int64))[0], ((0, 0), (1, 1)))
    best = (acc[:, :-2] + acc[:, 1:-1] + acc[:, 2:]).max(axis=1)
    best = best + 0.5 * (np.roll(best, 1) + np.roll(best, -1))  # neighbouring angles: a steadier peak
    return float(np.degrees(theta[int(np.argmax(best))]))


def _propose_window(k: int, raw: np.ndarray, used: np.ndarray, sensor_size: tuple[int, int]) -> WindowLabel:
    from .orientation import estimate_orientation
    from .orientation._pca import pca_axis
    from .orientation._result import angle_error

    t0, t1 = int(raw["t"][0]), int(raw["t"][-1])
    base = dict(window=k, t_start_us=t0, t_end_us=t1)
    if len(used) < MIN_EVENTS:
        why = f"only {len(used)} events after the noise filter (< {MIN_EVENTS})"
        return WindowLabel(**base, status="rejected", angle_deg=None, rule="few-events", review=True, reason=why,
                           proposed_reason=why)
    mask, share = largest_blob(used, sensor_size)
    bx, by = used["x"][mask].astype(float), used["y"][mask].astype(float)
    blob_deg, eig, mean = pca_axis(bx, by)
    prst = estimate_orientation(used, sensor_size, method="prst", noise_filter=False)
    pca = estimate_orientation(used, sensor_size, method="pca", noise_filter=False)
    alts = {"blob": blob_deg, "line": dominant_line_deg(used["x"], used["y"]),
            "prst": prst.angle_deg if prst.reliable else None,
            "pca": pca.angle_deg if np.isfinite(pca.angle_deg) else None}
    center = (mean[0] + 0.5, mean[1] + 0.5)
    base.update(center_xy=center, alternatives=alts)
    if share < MIN_BLOB_SHARE:
        why = f"no single clean object (the largest blob holds {share:.0%} of the events)"
        return WindowLabel(**base, status="rejected", angle_deg=None, rule="no-blob", review=True, reason=why,
                           proposed_reason=why)
    elong = math.sqrt(eig[0] / eig[1]) if eig[1] > 0 else math.inf
    if elong >= PROPOSAL_ELONGATED:
        rule, angle, review = "blob", blob_deg, False
    elif prst.reliable and angle_error(prst.angle_deg, blob_deg) <= AGREE_DEG:
        rule, angle, review = "prst+blob", prst.angle_deg, False
    elif prst.reliable:
        rule, angle, review = "prst?", prst.angle_deg, True
    else:
        rule, angle, review = "blob?", blob_deg, True
    return WindowLabel(**base, status="labelled", angle_deg=float(angle), rule=rule, proposed_deg=float(angle),
                       review=review)


def propose_labels(recording: Recording, n_events: int = 2000) -> list[WindowLabel]:
    """One proposed :class:`WindowLabel` per complete window of ``recording`` (the rule in the module notes).

    The background-activity filter runs over the stream with its memory spanning windows, as in the pipeline.
    """
    from .windows import BackgroundActivityFilter, count_windows

    # the fixed 10 ms support the committed proposals were made with: a correction file ("use 12 pca") means what it
    # meant only while the proposals are reproduced exactly
    ba = BackgroundActivityFilter(recording.sensor_size, span_share=None)
    return [_propose_window(k, w, ba(w), recording.sensor_size) for k, w in count_windows(recording.events, n_events)]


def new_labels(path: str | os.PathLike[str], recording: Recording, class_name: str, object_name: str | None = None,
               n_events: int = 2000, data_dir: str | os.PathLike[str] | None = None,
               layout: dict[str, Any] | None = None) -> Labels:
    """Proposed labels for the recording read from ``path`` (a Table I ``class_name``; ``object_name`` what it
    really is, e.g. "mechanical pencil" for the class pen). ``layout``: the read options a bare array needed."""
    from .grasp import TABLE_I, GRASPS

    if class_name not in TABLE_I:
        raise LabelError(f"unknown class {class_name!r}; Table I has {', '.join(sorted(TABLE_I))}")
    p = Path(path)
    rel = name_in_real_dir(p, data_dir)
    rec_info = {"file": p.name, "path": rel, "sha256": sha256_file(p), "format": recording.format,
                "sensor_size": list(recording.sensor_size), "n_events": int(len(recording.events))}
    if layout:
        rec_info["layout"] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in layout.items()}
    created = _now()
    windows = propose_labels(recording, n_events)
    return Labels(recording=rec_info, window_size=int(n_events), object=object_name or class_name,
                  class_name=class_name, grasps=tuple(g for g in GRASPS if g in TABLE_I[class_name]),
                  windows=windows, created=created,
                  history=[{"at": created, "action": "proposed", "windows": len(windows),
                            "proposed_rejected": sum(not w.labelled for w in windows),
                            "flagged_for_review": sum(w.review for w in windows)}])


# ----------------------------------------------------------------------------------------------------------------
# corrections


def parse_ranges(text: str) -> list[int]:
    """``"3-7,12"`` → ``[3, 4, 5, 6, 7, 12]``."""
    out: list[int] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        try:
            if "-" in part[1:]:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(part))
        except ValueError:
            raise LabelError(f"{part!r} is not a window or a range of windows (e.g. 3-7)") from None
    return out


def parse_corrections(text: str, source: str = "corrections") -> list[tuple[str, list[int], Any]]:
    """Parse the corrections text (module notes) into ``(action, windows, argument)`` tuples.

    Raises
    ------
    LabelError
        A line that is not one of the commands, naming the line.
    """
    ops: list[tuple[str, list[int], Any]] = []
    for n, line in enumerate(text.splitlines(), 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        words = line.split()
        cmd, rest = words[0].lower(), words[1:]
        try:
            if cmd == "reject" and len(rest) >= 2:
                ops.append(("reject", parse_ranges(rest[0]), " ".join(rest[1:])))
            elif cmd == "set" and len(rest) >= 2:
                angle = float(rest[1])
                if not math.isfinite(angle):
                    raise LabelError(f"{rest[1]!r} is not an angle in degrees")
                ops.append(("set", parse_ranges(rest[0]), (angle, " ".join(rest[2:]))))
            elif cmd == "use" and len(rest) == 2 and rest[1] in _ALTERNATIVES:
                ops.append(("use", parse_ranges(rest[0]), rest[1]))
            elif cmd in ("hand", "nohand") and len(rest) == 1:
                ops.append((cmd, parse_ranges(rest[0]), None))
            else:
                raise LabelError("expected 'reject RANGES REASON', 'set RANGES ANGLE', 'use RANGES blob|line|prst|pca', "
                                 "'hand RANGES' or 'nohand RANGES'")
        except (LabelError, ValueError) as exc:
            raise LabelError(f"{source}, line {n}: {line!r}: {exc}") from None
    return ops


def apply_corrections(labels: Labels, ops: Sequence[tuple[str, list[int], Any]], source: str = "corrections",
                      text: str | None = None) -> Labels:
    """The labels with a person's corrections applied on top of the *proposals* (so that applying the same
    corrections twice gives the same labels). Windows a correction touches get ``made_by="corrected"``; a history
    entry records when, from which source (and its SHA-256) and how many windows changed.

    Raises
    ------
    LabelError
        A correction names a window the recording does not have, or ``use``s an estimate the window lacks.
    """
    from .orientation import wrap_angle

    now = _now()
    by_k = {w.window: _proposal_of(w) for w in labels.windows}
    touched: set[int] = set()
    for action, ks, arg in ops:
        for k in ks:
            if k not in by_k:
                raise LabelError(f"{source}: window {k} does not exist (the recording has windows 0-{len(by_k) - 1})")
            w = by_k[k]
            if action == "reject":
                w = replace(w, status="rejected", angle_deg=None, reason=arg, made_by="corrected")
            elif action == "set":
                angle, note = arg
                w = replace(w, status="labelled", angle_deg=float(wrap_angle(angle)), reason=note, made_by="corrected")
            elif action == "use":
                v = w.alternatives.get(arg)
                if v is None:
                    raise LabelError(f"{source}: window {k} has no {arg} estimate to use")
                w = replace(w, status="labelled", angle_deg=float(v), reason=f"{arg} estimate, chosen by eye",
                            made_by="corrected")
            elif action in ("hand", "nohand"):
                w = replace(w, hand=action == "hand")
            by_k[k] = replace(w, review=False, changed_at=now)
            touched.add(k)
    # a person looked at every window: the proposals not corrected are accepted as they are
    windows = [replace(by_k[w.window], review=False) for w in labels.windows]
    entry: dict[str, Any] = {"at": now, "action": "corrected", "source": source, "windows_changed": len(touched),
                             "rejected": sum(not w.labelled for w in windows),
                             "angle_corrected": sum(w.made_by == "corrected" and w.labelled for w in windows),
                             "hand_in_view": sum(w.hand for w in windows)}
    if text is not None:
        entry["sha256"] = hashlib.sha256(text.encode()).hexdigest()
    history = [h for h in labels.history if h.get("action") == "proposed"] + [entry]
    return replace(labels, windows=windows, history=history)


def _proposal_of(w: WindowLabel) -> WindowLabel:
    """The window as its proposal made it (undoing earlier corrections)."""
    proposed = w.proposed_deg is not None
    return replace(w, status="labelled" if proposed else "rejected", angle_deg=w.proposed_deg, made_by="proposed",
                   reason=w.proposed_reason, hand=False, changed_at=None, review=w.rule.endswith("?") or not proposed)


# ----------------------------------------------------------------------------------------------------------------
# contact sheets


def write_sheets(recording: Recording, labels: Labels, out_dir: str | os.PathLike[str], per_page: int = 30,
                 cols: int = 6) -> Path:
    """Contact sheets of every window with its label drawn, and an ``index.html`` listing every window.

    Each tile: the window (ON red, OFF blue, y up) with the label's axis through the blob's centre (green; orange
    when the proposal is flagged for review), the PRST (dotted) and PCA (dashed) estimates thin behind it, and a
    title ``k  angle  rule``. Rejected windows are titled with the reason. Returns the HTML page's path.
    """
    from matplotlib.figure import Figure

    from .viz import axis_segment, event_frame_rgb

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    w_px, h_px = recording.sensor_size
    n = labels.window_size
    ev = recording.events
    pages = []
    wins = labels.windows
    rows = -(-per_page // cols)
    for p0 in range(0, len(wins), per_page):
        page = wins[p0 : p0 + per_page]
        fig = Figure(figsize=(2.3 * cols, 2.7 * rows))
        axes = fig.subplots(rows, cols, squeeze=False)
        for ax in axes.ravel():
            ax.axis("off")
        for ax, lab in zip(axes.ravel(), page):
            win = ev[lab.window * n : (lab.window + 1) * n]
            ax.imshow(event_frame_rgb(win, recording.sensor_size), origin="lower", extent=(0, w_px, 0, h_px),
                      interpolation="nearest")
            c = lab.center_xy or (w_px / 2, h_px / 2)
            half = 0.45 * max(w_px, h_px)
            for key, style in (("prst", dict(color="#e67e22", lw=1.0, ls=":")),
                               ("line", dict(color="#8e44ad", lw=1.0, ls="-.")),
                               ("pca", dict(color="black", lw=0.8, ls="--"))):
                a = lab.alternatives.get(key)
                if a is not None:
                    xs, ys = axis_segment(c, a, half)
                    ax.plot(xs, ys, **style)
            if lab.labelled and lab.angle_deg is not None:
                xs, ys = axis_segment(c, lab.angle_deg, half)
                ax.plot(xs, ys, color="#e67e22" if lab.review else "#1e8449", lw=2.0)
                title = f"{lab.window}  {lab.angle_deg:+.0f}°  {lab.rule if lab.made_by == 'proposed' else 'set'}"
            else:
                title = f"{lab.window}  rejected"
            if lab.hand:
                title += "  hand"
            alt = " ".join(f"{letter}{lab.alternatives[key]:+.0f}" for key, letter in _LETTERS.items()
                           if lab.alternatives.get(key) is not None)
            title += f"\n{alt}"
            ax.set_xlim(0, w_px)
            ax.set_ylim(0, h_px)
            ax.set_title(title, fontsize=8, color="#b03a2e" if not lab.labelled else "black")
            ax.axis("on")
            ax.set_xticks([])
            ax.set_yticks([])
            for s in ax.spines.values():
                s.set_color("#e67e22" if lab.review else "#999999")
                s.set_linewidth(2.0 if lab.review else 0.6)
        fig.suptitle(f"{labels.recording['file']} ({labels.object} → {labels.class_name}): windows "
                     f"{page[0].window}–{page[-1].window} of {n} events. Green: label; orange: flagged for review; "
                     "dotted: PRST (P); dash-dot purple: longest straight edge (L); dashed: PCA (C); B: largest blob", fontsize=9)
        fig.tight_layout(rect=(0, 0, 1, 0.97))
        name = f"sheet_{p0 // per_page:02d}.png"
        fig.savefig(out / name, dpi=80)
        pages.append(name)
    rows_html = "\n".join(
        f"<tr><td>{w.window}</td><td>{w.t_start_us}</td><td>{w.status}</td><td>"
        f"{'' if w.angle_deg is None else f'{w.angle_deg:+.1f}'}</td><td>{w.rule}</td><td>{w.made_by}</td>"
        f"<td>{'yes' if w.review else ''}</td><td>{'yes' if w.hand else ''}</td><td>{_html(w.reason)}</td></tr>"
        for w in wins)
    html = (f"<!doctype html><meta charset='utf-8'><title>labels: {_html(labels.recording['file'])}</title>"
            f"<h1>{_html(labels.recording['file'])}: {_html(labels.object)} (Table I class {labels.class_name}, "
            f"grasps {', '.join(labels.grasps)})</h1><p>SHA-256 {labels.recording['sha256']}; windows of {n} events; "
            f"{len(labels.labelled)} of {len(wins)} labelled. Check every tile; write corrections as "
            "<code>reject RANGES REASON</code>, <code>set RANGES ANGLE</code>, <code>use RANGES blob|line|prst|pca</code>, "
            "<code>hand RANGES</code>, then run <code>dvsgrasp label FILE --out LABELS.json --corrections FILE</code>."
            "</p>" + "".join(f"<p><img src='{p}' style='max-width:100%'></p>" for p in pages)
            + "<table border=1 cellpadding=3><tr><th>window</th><th>t_start_us</th><th>status</th><th>angle_deg</th>"
            f"<th>rule</th><th>made by</th><th>review</th><th>hand</th><th>reason</th></tr>{rows_html}</table>")
    (out / "index.html").write_text(html)
    return out / "index.html"


def _html(s: str) -> str:
    return s.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def labelled_angles(labels: Labels) -> dict[int, float]:
    """``window -> angle_deg`` of the labelled windows."""
    return {w.window: float(w.angle_deg) for w in labels.windows if w.labelled and w.angle_deg is not None}


def iter_label_files(paths: Iterable[str | os.PathLike[str]]) -> list[Path]:
    """Expand folders into the ``*.json`` label files they hold."""
    out: list[Path] = []
    for p in map(Path, paths):
        out.extend(sorted(p.glob("*.json")) if p.is_dir() else [p])
    return out
