"""Real recordings as the judge: labelled windows, the pipeline's command, and label-free checks.

Inputs are label files (``dvsgrasp label``; JSON naming their recording by SHA-256) or bare recordings. For
every recording, its windows of N events (window k = events [kN, (k+1)N)) go through the streaming
background-activity filter once, then through every orientation method of
:data:`dvsgrasp.orientation.METHODS`:

- **against the labels** (labelled windows only; a rejected window is not scored): accuracy within ±10° over
  all labelled windows (an abstained window counts as a miss), accuracy over the windows the method commits
  to (``reliable``), coverage (the share it commits to), the median error of the committed windows;
- **the grasp heads**, as the pipeline runs them (its default orientation method and decision rule, the
  back-rotated input): of the labelled windows with scores, the share whose decided grasp is in the file's Table I
  set (*applicable*; also per decision rule) and whose thresholded set equals it (*exact set*);
- **the pipeline's command** for the whole file (``Pipeline`` with its defaults): right (grasp applicable and
  angle within ±10° of the labels of the windows it fused), wrong, or none with the fuser's reason;
- **label-free** (every recording, labelled or not): *rotation equivariance* — each window's filtered events
  turned in software by known angles about their centroid (events leaving the sensor dropped), and the share of
  (window, angle) pairs whose estimate moves by that angle within ±10° (pairs whose unturned estimate is
  committed; an abstained turned estimate counts as a miss); *temporal consistency* — the share of consecutive
  committed windows (both labelled, where there are labels) whose estimates differ by more than 15°.

:func:`real_results` computes; :func:`write_real_report` writes ``real.json``, ``real.md`` and a figure per
file (angle over time: label and every method); :func:`real_report_section` is the HTML part.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..events import compress_events
from ..grasp._onnx import worker_model
from ._tables import _md_table, _pct

__all__ = ["EQUIVARIANCE_ANGLES", "real_results", "write_real_report", "real_report_section", "rotate_events",
           "real_inputs"]

#: The software rotations of the equivariance check, degrees (counter-clockwise, y up).
EQUIVARIANCE_ANGLES = (-60.0, -30.0, 30.0, 60.0, 90.0)
TOLERANCE_DEG = 10.0
JUMP_DEG = 15.0


def rotate_events(events: np.ndarray, angle_deg: float, sensor_size: tuple[int, int]) -> np.ndarray:
    """The events turned by ``angle_deg`` (counter-clockwise, y up) about their centroid, rounded to pixels;
    events that leave the sensor are dropped. Times and polarities are kept."""
    if len(events) == 0:
        return events
    w, h = sensor_size
    x = events["x"].astype(float)
    y = events["y"].astype(float)
    cx, cy = x.mean(), y.mean()
    a = math.radians(angle_deg)
    c, s = math.cos(a), math.sin(a)
    xr = np.rint(cx + c * (x - cx) - s * (y - cy))
    yr = np.rint(cy + s * (x - cx) + c * (y - cy))
    keep = (xr >= 0) & (xr < w) & (yr >= 0) & (yr < h)
    out = compress_events(events, keep)
    out["x"] = xr[keep]
    out["y"] = yr[keep]
    return out


def real_inputs(paths: Sequence[str | os.PathLike[str]], data_dir: str | os.PathLike[str] | None = None) -> list[dict[str, Any]]:
    """``[{"labels": Labels | None, "label_file": str | None, "path": Path, "name": str}]`` for label files
    (``*.json``, or folders of them) and recordings. A label file's recording is found under ``data_dir`` and
    checked by SHA-256. ``name`` is the recording's path inside the real-data folder where it lies there (two
    files may share a base name), else its file name.
    """
    from .._defaults import name_in_real_dir
    from ..labels import find_recording, iter_label_files, read_labels

    out = []
    for p in iter_label_files(paths):
        if p.suffix.lower() == ".json":
            labels = read_labels(p)
            path = find_recording(labels, p, data_dir)
            out.append({"labels": labels, "label_file": str(p), "path": path,
                        "name": labels.recording.get("path") or path.name})
        else:
            out.append({"labels": None, "label_file": None, "path": p, "name": name_in_real_dir(p, data_dir)})
    return out


def _file_results(item: dict[str, Any], model: Any, methods: Sequence[str], n_events: int,
                  layout: dict[str, Any], angles: Sequence[float]) -> dict[str, Any]:
    from ..grasp import DECISION_RULES, GRASPS, decide
    from ..io import read_events
    from ..labels import labelled_angles
    from ..orientation import angle_error, estimate_orientation
    from ..pipeline import Pipeline, axis_mean
    from ..windows import BackgroundActivityFilter, count_windows

    labels = item["labels"]
    path = item["path"]
    opts = dict(labels.recording.get("layout", {})) if labels is not None else (layout if Path(path).suffix.lower() == ".npy" else {})
    if "sensor_size" in opts:
        opts["sensor_size"] = tuple(opts["sensor_size"])
    rec = read_events(path, **opts)
    n = labels.window_size if labels is not None else n_events
    truth = labelled_angles(labels) if labels is not None else {}
    hands = {w.window: w.hand for w in labels.windows} if labels is not None else {}
    ba = BackgroundActivityFilter(rec.sensor_size)
    per: dict[str, list[tuple[float, bool]]] = {m: [] for m in methods}
    equi = {m: [0, 0, 0, 0] for m in methods}  # [pairs, moved right, pairs turned whole, of those moved right]
    t_mid = []
    for k, w in count_windows(rec.events, n):
        used = ba(w)
        t_mid.append(0.5 * (int(w["t"][0]) + int(w["t"][-1])))
        for m in methods:
            r = estimate_orientation(used, rec.sensor_size, method=m, noise_filter=False)
            per[m].append((float(r.angle_deg), bool(r.reliable)))
            if not r.reliable:
                continue
            for phi in angles:
                turned = rotate_events(used, phi, rec.sensor_size)
                rr = estimate_orientation(turned, rec.sensor_size, method=m, noise_filter=False)
                moved = bool(rr.reliable and angle_error(rr.angle_deg, r.angle_deg + phi) <= TOLERANCE_DEG)
                equi[m][0] += 1
                equi[m][1] += moved
                if len(turned) == len(used):  # no event turned off the sensor: the same object, turned
                    equi[m][2] += 1
                    equi[m][3] += moved
    n_windows = len(t_mid)
    res: dict[str, Any] = {
        "file": item["name"], "path": str(path), "label_file": item["label_file"], "format": rec.format,
        "sensor_size": list(rec.sensor_size), "n_windows": n_windows, "window_size": n,
        "t_first_us": int(rec.events["t"][0]) if len(rec.events) else None,
    }
    if labels is not None:
        res.update({"object": labels.object, "class": labels.class_name, "grasps": list(labels.grasps),
                    "n_labelled": len(truth), "n_rejected": n_windows - len(truth),
                    "n_hand": sum(w.hand for w in labels.windows if w.labelled),
                    "n_corrected": sum(w.made_by == "corrected" and w.labelled for w in labels.windows)})
    res["orientation"] = {}
    for m in methods:
        est = per[m]
        d: dict[str, Any] = {"equivariance": equi[m][1] / equi[m][0] if equi[m][0] else None,
                             "equivariance_pairs": equi[m][0],
                             # the pairs whose turned window kept every event (none left the sensor)
                             "equivariance_whole": equi[m][3] / equi[m][2] if equi[m][2] else None,
                             "equivariance_whole_pairs": equi[m][2]}
        # temporal consistency: consecutive committed windows (labelled ones where there are labels)
        keep = [k for k in range(n_windows) if est[k][1] and (not truth or k in truth)]
        pairs = [(a, b) for a, b in zip(keep, keep[1:]) if b == a + 1]
        jumps = [angle_error(est[a][0], est[b][0]) > JUMP_DEG for a, b in pairs]
        d["jumps"] = float(np.mean(jumps)) if jumps else None
        d["jump_pairs"] = len(jumps)
        if truth:
            ks = sorted(truth)
            err = np.array([angle_error(est[k][0], truth[k]) if np.isfinite(est[k][0]) else np.inf for k in ks])
            rel = np.array([est[k][1] for k in ks])
            hit = (err <= TOLERANCE_DEG) & rel
            hand = np.array([hands.get(k, False) for k in ks], dtype=bool)
            d.update({"accuracy": float(hit.mean()), "coverage": float(rel.mean()),
                      "accuracy_committed": float(hit[rel].mean()) if rel.any() else None,
                      "median_error_committed_deg": float(np.median(err[rel])) if rel.any() else None,
                      "hand_accuracy": float(hit[hand].mean()) if hand.any() else None,
                      "no_hand_accuracy": float(hit[~hand].mean()) if (~hand).any() else None})
        res["orientation"][m] = d
    res["angles"] = {m: [None if not np.isfinite(a) else round(a, 2) for a, _ in per[m]] for m in methods}
    res["reliable"] = {m: [r for _, r in per[m]] for m in methods}
    res["t_mid_s"] = [round((t - t_mid[0]) / 1e6, 4) for t in t_mid] if t_mid else []
    res["labels"] = [truth.get(k) for k in range(n_windows)]

    # the pipeline, as `dvsgrasp run` runs it: its windows' scores and its command
    pipe = Pipeline(rec.sensor_size, model=model)
    windows = pipe.feed(rec.events)
    decision = pipe.finish()
    scored = [w for w in windows if w.scores and (not truth or w.window in truth)]
    g: dict[str, Any] = {"n_scored": len(scored), "decided": {}}
    if scored:
        s = np.array([[w.scores[x] for x in GRASPS] for w in scored])
        best, _ = decide(s, pipe.config.grasp_rule)
        g["rule"] = pipe.config.grasp_rule
        g["decided"] = {x: float(np.mean(best == i)) for i, x in enumerate(GRASPS)}
        if labels is not None:
            target = np.array([x in labels.grasps for x in GRASPS])
            g["applicable"] = float(np.mean(target[best]))
            g["applicable_by_rule"] = {rule: float(np.mean(target[decide(s, rule)[0]])) for rule in DECISION_RULES}
            g["exact_set"] = float(np.mean(((s >= model.thresholds) == target).all(axis=1)))
    res["grasp"] = g
    cmd: dict[str, Any] = {"issued": decision.issued, "grasp": decision.grasp, "angle_deg": decision.angle_deg,
                           "windows": list(decision.windows), "t_us": decision.t_us, "reason": decision.reason,
                           "time_to_command_ms": (decision.t_us - int(rec.events["t"][0])) / 1e3
                           if decision.issued and len(rec.events) else None}
    if decision.issued:
        judged = [truth[k] for k in decision.windows if k in truth]
        cmd["label_deg"] = round(axis_mean(judged)[0], 2) if judged else None
        if labels is None:
            cmd["verdict"] = "no labels"
        else:
            problems = []
            if decision.grasp not in labels.grasps:
                problems.append(f"grasp {decision.grasp} is not in {'/'.join(labels.grasps)}")
            if judged and angle_error(decision.angle_deg, cmd["label_deg"]) > TOLERANCE_DEG:
                problems.append(f"angle {decision.angle_deg:+.1f}° vs label {cmd['label_deg']:+.1f}°")
            cmd["verdict"] = "wrong: " + "; ".join(problems) if problems else (
                "right" if judged else "right grasp (its windows are not labelled)")
    else:
        cmd["verdict"] = f"none: {decision.reason}"
    res["command"] = cmd
    return res


def _file_task(task: tuple[Any, ...]) -> dict[str, Any]:
    item, model_dir, methods, n_events, layout, angles = task
    return _file_results(item, worker_model(model_dir), methods, n_events, layout, angles)


def real_results(
    paths: Sequence[str | os.PathLike[str]],
    model_dir: str | os.PathLike[str] | None = None,
    *,
    data_dir: str | os.PathLike[str] | None = None,
    n_events: int = 2000,
    layout: dict[str, Any] | None = None,
    methods: Sequence[str] | None = None,
    angles: Sequence[float] = EQUIVARIANCE_ANGLES,
    scheduler: str = "processes",
    workers: int = 1,
) -> dict[str, Any]:
    """Every real-data number for label files and recordings (module notes). ``layout``: read options for bare
    ``.npy`` recordings given directly (label files carry their own). ``scheduler``, ``workers``: where the
    per-file work runs (:func:`dvsgrasp.executor.map_tasks`; the same numbers for every scheduler). Returns
    ``{"files": [...], "overall": {...}}``.
    """
    from ..executor import map_tasks
    from ..orientation import METHODS

    methods = tuple(methods or METHODS)
    md = None if model_dir is None else str(model_dir)
    tasks = [(item, md, methods, n_events, dict(layout or {}), tuple(angles)) for item in real_inputs(paths, data_dir)]
    files = list(map_tasks(_file_task, tasks, scheduler, workers))
    overall: dict[str, Any] = {"methods": list(methods), "orientation": {}}
    lab = [f for f in files if f.get("n_labelled")]
    for m in methods:
        o: dict[str, Any] = {}
        if lab:
            nl = np.array([f["n_labelled"] for f in lab], dtype=float)
            acc = np.array([f["orientation"][m]["accuracy"] for f in lab])
            cov = np.array([f["orientation"][m]["coverage"] for f in lab])
            o["accuracy"] = float(np.sum(acc * nl) / nl.sum())  # window-weighted
            o["coverage"] = float(np.sum(cov * nl) / nl.sum())
            o["accuracy_committed"] = o["accuracy"] / o["coverage"] if o["coverage"] else None
            o["n_labelled"] = int(nl.sum())
        pairs = sum(f["orientation"][m]["equivariance_pairs"] for f in files)
        good = sum((f["orientation"][m]["equivariance"] or 0) * f["orientation"][m]["equivariance_pairs"] for f in files)
        o["equivariance"] = good / pairs if pairs else None
        whole = sum(f["orientation"][m]["equivariance_whole_pairs"] for f in files)
        good_whole = sum((f["orientation"][m]["equivariance_whole"] or 0) * f["orientation"][m]["equivariance_whole_pairs"]
                         for f in files)
        o["equivariance_whole"] = good_whole / whole if whole else None
        o["equivariance_whole_share"] = whole / pairs if pairs else None
        o["equivariance_min_file"] = min((f["orientation"][m]["equivariance"] for f in files
                                          if f["orientation"][m]["equivariance"] is not None), default=None)
        overall["orientation"][m] = o
    scored = [f for f in lab if f["grasp"]["n_scored"]]
    if scored:
        ns = np.array([f["grasp"]["n_scored"] for f in scored], dtype=float)
        overall["grasp"] = {k: float(np.sum(np.array([f["grasp"][k] for f in scored]) * ns) / ns.sum())
                            for k in ("applicable", "exact_set")}
    overall["commands"] = {v: sum(f["command"]["verdict"].startswith(v) for f in lab) for v in ("right", "wrong", "none")}
    return {"files": files, "overall": overall, "n_events": n_events}


def _name(m: str) -> str:
    from ._orientation import method_label

    return method_label(m)


def write_real_report(results: dict[str, Any], out_dir: str | os.PathLike[str]) -> list[str]:
    """``real.json``, ``real.md`` and ``real_<file stem>.png`` (angle over time) in ``out_dir``; returns the
    figure names."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    (out / "real.json").write_text(json.dumps(results, indent=1) + "\n")
    methods = results["overall"]["methods"]
    files = results["files"]
    lab = [f for f in files if f.get("n_labelled")]
    md = ["# Real recordings: labelled windows\n",
          f"Accuracy within ±{TOLERANCE_DEG:g}° over all labelled windows (an abstained window is a miss) / over the "
          "windows the method commits to; coverage = share committed. Grasp: of the labelled windows with "
          "scores, the share whose decided grasp is applicable (Table I) and whose set of heads ≥ threshold "
          "equals Table I's set.\n"]
    head = ["recording", "object → class", "windows", "labelled (hand)"]
    for m in methods:
        head += [f"{_name(m)} all", f"{_name(m)} committed", f"{_name(m)} coverage"]
    head += ["grasp applicable", "exact set", "command"]
    rows = []
    for f in lab:
        row = [f["file"], f"{f['object']} → {f['class']}", f["n_windows"], f"{f['n_labelled']} ({f['n_hand']})"]
        for m in methods:
            o = f["orientation"][m]
            row += [_pct(o["accuracy"]), _pct(o["accuracy_committed"]), _pct(o["coverage"])]
        c = f["command"]
        what = (f"{c['grasp']} {c['angle_deg']:+.1f}°: " if c["issued"] else "") + c["verdict"]
        row += [_pct(f["grasp"].get("applicable")), _pct(f["grasp"].get("exact_set")), what]
        rows.append(row)
    if lab:
        ov = results["overall"]
        row = ["**overall** (window-weighted)", "", sum(f["n_windows"] for f in lab),
               f"{sum(f['n_labelled'] for f in lab)} ({sum(f['n_hand'] for f in lab)})"]
        for m in methods:
            o = ov["orientation"][m]
            row += [_pct(o.get("accuracy")), _pct(o.get("accuracy_committed")), _pct(o.get("coverage"))]
        g = ov.get("grasp", {})
        cm = ov["commands"]
        row += [_pct(g.get("applicable")), _pct(g.get("exact_set")),
                f"{cm['right']} right, {cm['wrong']} wrong, {cm['none']} none"]
        rows.append(row)
        md.append(_md_table(head, rows))
    md.append("\n# Label-free checks, every recording\n")
    md.append(f"Equivariance: share of (window, software rotation by {', '.join(f'{a:+g}' for a in EQUIVARIANCE_ANGLES)}°) "
              f"pairs whose estimate moves by the rotation within ±{TOLERANCE_DEG:g}°. Jumps: share of consecutive "
              f"committed windows (labelled ones, where labelled) whose estimates differ by more than {JUMP_DEG:g}°.\n")
    whole = [(m, results["overall"]["orientation"][m]) for m in methods]
    md.append("Equivariance over the pairs whose turned window kept every event (none turned off the sensor, so the "
              "same object turned): " + ", ".join(
                  f"{_name(m)} {_pct(o.get('equivariance_whole'))} of {_pct(o.get('equivariance_whole_share'))} of the "
                  "pairs" for m, o in whole) + " (every pair: " + ", ".join(
                  f"{_name(m)} {_pct(o.get('equivariance'))}" for m, o in whole) + ").\n")
    head = ["recording", "format", "windows"] + [f"{_name(m)} {k}" for m in methods for k in ("equivariance", "jumps")] + [
        "command"]
    rows = []
    for f in files:
        c = f["command"]
        rows.append([f["file"], f["format"], f["n_windows"]]
                    + [_pct(f["orientation"][m][k]) for m in methods for k in ("equivariance", "jumps")]
                    + [(f"{c['grasp']} {c['angle_deg']:+.1f}°" if c["issued"] else c["verdict"])])
    md.append(_md_table(head, rows))
    (out / "real.md").write_text("\n".join(md) + "\n")
    figures = []
    stems = [Path(f["file"]).stem for f in lab]
    for f, stem in zip(lab, stems):
        if stems.count(stem) > 1:  # two folders hold a file of this name: say which
            stem = f["file"].rsplit(".", 1)[0].replace("/", "_")
        name = f"real_{stem}.png"
        _angles_figure(out / name, f, methods)
        figures.append(name)
    return figures


def _angles_figure(path: Path, f: dict[str, Any], methods: Sequence[str]) -> None:
    from matplotlib.figure import Figure

    t = np.array(f["t_mid_s"])
    fig = Figure(figsize=(10, 3.6))
    ax = fig.subplots()
    lab = np.array([np.nan if v is None else v for v in f["labels"]], dtype=float)
    for k in np.flatnonzero(~np.isfinite(lab)):
        lo = t[k - 1] if k else t[k]
        hi = t[k + 1] if k + 1 < len(t) else t[k]
        ax.axvspan(0.5 * (lo + t[k]), 0.5 * (t[k] + hi), color="#eeeeee", lw=0)
    # an axis wraps at ±90°: no line segment across a wrap
    seg = lab.copy()
    seg[1:][np.abs(np.diff(lab)) > 45] = np.nan
    ax.plot(t, seg, "-", color="black", lw=1.2)
    ax.plot(t, lab, "o", mfc="none", mec="black", ms=5, label="label (checked by eye)")
    colors = ["#c0392b", "#2e6fbf", "#27ae60", "#8e44ad", "#e67e22"]
    shown = np.isfinite(lab)
    for m, col in zip(methods, colors):
        a = np.array([np.nan if v is None else v for v in f["angles"][m]], dtype=float)
        rel = np.array(f["reliable"][m], dtype=bool)
        ax.plot(t[rel & shown], a[rel & shown], ".", ms=4, color=col,
                label=f"{_name(m)} ({_pct(f['orientation'][m]['accuracy'])} % within ±10°)")
        ax.plot(t[~rel & shown], a[~rel & shown], "x", ms=4, color=col, alpha=0.6)
    ax.set_ylim(-92, 92)
    ax.set_yticks([-90, -45, 0, 45, 90])
    ax.set_xlabel("time in the recording (s); grey: rejected windows (no defined axis, not scored); x: the method abstains")
    ax.set_ylabel("axis (deg from +y, CCW)")
    ax.set_title(f"{f['file']}: {f['object']} ({f['class']}), windows of {f['window_size']} events", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right", ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def real_report_section(results: dict[str, Any], figures: Sequence[str]) -> Any:
    from ._report import ReportSection

    return ReportSection(
        title="Real recordings",
        paragraphs=[
            "Labelled windows of real recordings (labels proposed by a stated rule and checked by eye, window by "
            "window: `dvsgrasp label`): each orientation method against the labels, the grasp heads against the "
            "recording's Table I set, and the pipeline's command per file. Then two checks that need no labels, "
            "on every recording: rotation equivariance and jumps between consecutive windows.",
        ],
        markdown=["real.md"],
        figures=[(n, f"{n[5:-4]}: the axis of each window over time, label and estimates") for n in figures],
        downloads=["real.json"],
    )
