"""The object selection against the truth of a scene benchmark (``dvsgrasp evaluate DIR --tables selection``).

A scene benchmark (``dvsgrasp synth --scene cluttered|mixed``) records, per event, whether it lies on the target
(``read_target_events``). For every full 2000-event window of every scene recording, after the pipeline's noise
filter, this compares the events the window chain keeps (:class:`dvsgrasp.chain.WindowChain`: the selection of
:func:`dvsgrasp.select.select_object`, as the pipeline uses it) with the target's:

- **target kept**: share of the target's events that the selection keeps (1 without a selection);
- **precision**: share of the kept events that are the target's;
- **IoU**: events kept and on the target over events kept or on the target;
- **box IoU**: the 2–98 % boxes of the kept events and of the target's events;
- **flagged**: share of windows the selection calls "no single object in view".

Each is given for the selection and for no selection (every event kept), overall and by what the scene holds
(a hand, other objects, the table's edge). :func:`selection_results` computes; :func:`write_selection_report`
writes ``selection.md`` and ``selection.json``; results of several shards merge by :func:`merge_selection`.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

__all__ = ["selection_results", "merge_selection", "write_selection_report", "selection_report_section"]

_KEYS = ("windows", "target_kept", "precision", "iou", "box_iou", "flagged")


def _box(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    return (float(np.percentile(x, 2)), float(np.percentile(y, 2)), float(np.percentile(x, 98)) + 1,
            float(np.percentile(y, 98)) + 1)


def _box_iou(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def _window_scores(used: np.ndarray, on: np.ndarray, keep: np.ndarray, flagged: bool) -> list[float]:
    """Sums for one window: [1, target kept, precision, IoU, box IoU, flagged]."""
    inter = float(np.sum(keep & on))
    kept_target = inter / max(float(on.sum()), 1.0)
    precision = inter / max(float(keep.sum()), 1.0)
    iou = inter / max(float(np.sum(keep | on)), 1.0)
    box = _box_iou(_box(used["x"][keep], used["y"][keep]), _box(used["x"][on], used["y"][on])) if keep.any() else 0.0
    return [1.0, kept_target, precision, iou, box, float(flagged)]


def _groups(scene: dict[str, Any]) -> list[str]:
    out = ["all"]
    out.append("hand" if scene.get("hand") else "no hand")
    out.append("other objects" if scene.get("others") else "no other object")
    if scene.get("table_edge"):
        out.append("table edge")
    return out


def selection_results(dataset_dir: str | os.PathLike[str], rows: Sequence[dict[str, Any]] | None = None,
                      scheduler: str = "processes", workers: int = 1) -> dict[str, Any]:
    """Sums over every window of the scene recordings in ``dataset_dir`` (or of ``rows``, a shard of its manifest).

    Returns ``{"sums": {group: {"selection": [...], "all events": [...]}}}`` with the sums of :data:`_KEYS` per
    group (shards add up, :func:`merge_selection`), and ``"table"``: the means, in the same layout. One task per
    recording (:func:`dvsgrasp.executor.map_tasks`), merged in manifest order: the same sums for every scheduler.
    """
    from ..executor import map_tasks
    from ..simulate import read_manifest

    dataset_dir = Path(dataset_dir)
    rows = read_manifest(dataset_dir / "manifest.jsonl") if rows is None else rows
    return merge_selection(list(map_tasks(_recording_sums, [(str(dataset_dir), row) for row in rows], scheduler,
                                          workers)))


def _recording_sums(task: tuple[str, dict[str, Any]]) -> dict[str, Any]:
    """One recording's sums (empty for a clean recording: every event is the object's)."""
    from ..chain import WindowChain
    from ..io import read_events
    from ..simulate import WINDOW_EVENTS, read_target_events

    dataset_dir, row = Path(task[0]), task[1]
    sums: dict[str, dict[str, list[float]]] = {}
    on_target = read_target_events(dataset_dir, row)
    if on_target is not None:
        rec = read_events(dataset_dir / row["file"])
        chain = WindowChain(rec.sensor_size)  # the pipeline's own filter and selection
        for k in range(len(rec.events) // WINDOW_EVENTS):
            sl = slice(k * WINDOW_EVENTS, (k + 1) * WINDOW_EVENTS)
            m = chain.filter_mask(rec.events[sl])
            used, on = rec.events[sl][m], on_target[sl][m]
            if on.sum() < 20 or len(used) < 20:
                continue  # the target is (nearly) out of view: nothing to select
            r = chain.after_filter(used)
            scores = {"selection": _window_scores(used, on, r.kept, not r.selection.found),
                      "all events": _window_scores(used, on, np.ones(len(used), dtype=bool), False)}
            for g in _groups(row["scene"]):
                for name, v in scores.items():
                    acc = sums.setdefault(g, {}).setdefault(name, [0.0] * len(_KEYS))
                    for i, x in enumerate(v):
                        acc[i] += x
    return {"sums": sums}


def _with_table(res: dict[str, Any]) -> dict[str, Any]:
    table = {g: {name: {"windows": int(v[0]), **{k: v[i] / v[0] for i, k in enumerate(_KEYS) if i}}
                 for name, v in d.items()} for g, d in res["sums"].items()}
    return {"sums": res["sums"], "table": table}


def merge_selection(parts: Sequence[dict[str, Any]]) -> dict[str, Any]:
    """Results of shards of one benchmark as if computed at once (the sums add)."""
    sums: dict[str, dict[str, list[float]]] = {}
    for p in parts:
        for g, d in p["sums"].items():
            for name, v in d.items():
                acc = sums.setdefault(g, {}).setdefault(name, [0.0] * len(_KEYS))
                for i, x in enumerate(v):
                    acc[i] += x
    return _with_table({"sums": sums})


def write_selection_report(res: dict[str, Any], out_dir: str | os.PathLike[str]) -> list[str]:
    """``selection.md`` and ``selection.json``; returns their paths."""
    from ._tables import _md_table

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    order = [g for g in ("all", "hand", "no hand", "other objects", "no other object", "table edge") if g in res["table"]]
    body = []
    for g in order:
        for name, m in res["table"][g].items():
            body.append([g, name, m["windows"], f"{100 * m['target_kept']:.2f}", f"{100 * m['precision']:.2f}",
                         f"{100 * m['iou']:.2f}", f"{100 * m['box_iou']:.2f}", f"{100 * m['flagged']:.2f}"])
    md = ["# Object selection against the scene's truth", "",
          "Every full window of every scene recording, after the noise filter; % of the target's events kept by the "
          "selection, % of the kept events that are the target's (precision), event IoU, box IoU (2–98 % boxes), and "
          "% of windows flagged 'no single object in view'. *all events*: no selection.", "",
          _md_table(["scenes", "events", "windows", "target kept", "precision", "IoU", "box IoU", "flagged"], body), ""]
    paths = [out / "selection.md", out / "selection.json"]
    paths[0].write_text("\n".join(md))
    paths[1].write_text(json.dumps(res, indent=1))
    return [str(p) for p in paths]


def selection_report_section(res: dict[str, Any]) -> Any:
    from ._report import ReportSection

    return ReportSection(
        title="Object selection in scenes",
        paragraphs=["Which events of a window the selection keeps, against the simulator's truth of which events "
                    "the target made (scene benchmarks only)."],
        markdown=["selection.md"],
        downloads=["selection.json"],
    )
