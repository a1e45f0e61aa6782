"""The pipeline's abstention trade-off: commands issued versus wrong commands, per threshold setting.

Every held-out recording of the benchmark is one approach: its windows go through the pipeline once
(orientation, grasp heads), then the :class:`~dvsgrasp.pipeline.Fuser` is replayed under each threshold
setting. A command is **wrong** when its grasp is not one of the object's assigned grasps (Table I) or its
angle is more than 10° (mod 180°) from the ground-truth axis. The defaults of
:class:`~dvsgrasp.pipeline.PipelineConfig` are chosen on the held-out *seen* instances (the rule: the most
commands issued among the settings whose wrong-command rate is at most ``max_wrong``, the most
cautious of those within 2 points of it); the *unseen* classes
then show how that choice carries over to objects the model never saw. Because that choice is reported on the
approaches it was made on, the same rule is also applied on a validation split — the seen held-out instance's
front pose chooses, its back pose and the unseen classes report (``validation`` in ``decisions.json``).

Compute, then render: :func:`decision_windows` runs the pipeline (the slow part, one task per recording) and
returns :class:`DecisionWindows`; shards of the manifest merge exactly (:func:`merge_decision_windows`), and
:func:`write_decisions_report` replays the fuser and writes every table and figure from them.
:func:`evaluate_decisions` is the two in a row.
"""

from __future__ import annotations

import csv
import itertools
import json
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..grasp._onnx import worker_model


__all__ = ["held_out_rows", "approach_windows", "sweep_fusion", "DecisionWindows", "decision_windows",
           "merge_decision_windows", "write_decisions_report", "evaluate_decisions", "decisions_report_section"]

TOLERANCE_DEG = 10.0
#: The seen held-out approaches split in two, so that a threshold choice is reported on approaches it was not made on.
VALIDATION = "seen, front pose (validation)"
SEEN_TEST = "seen, back pose (test)"

#: The threshold grid swept (every combination).
GRID = {
    "min_confidence": (0.5, 0.6, 0.7, 0.8, 0.9, 0.95),
    "max_spread_deg": (5.0, 10.0, 20.0, 45.0),
    "min_windows": (1, 2, 3),
    "min_agreement": (0.6, 0.8, 1.0),
}


#: The sequential rule (:attr:`~dvsgrasp.pipeline.PipelineConfig.min_evidence`) swept at the other defaults: None is
#: the rule off (three windows); 6.9 is one window's evidence at p = 0.999 (the default), 9.2 the most evidence one
#: window carries (its probability clipped at 1 − 1e-4), 18.4 two such windows. The rule always needs two windows (a
#: single angle cannot show that it holds). Beside it, the rule off (three windows) with two windows instead of three.
SEQUENTIAL = ({"min_windows": (3,), "min_evidence": (None, 6.9, 9.2, 13.8, 18.4)},
              {"min_windows": (2,), "min_evidence": (None,)})


def held_out_rows(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """The recordings no model trained on: the highest instance of each seen class (the grasp training's
    ``instance`` protocol holds that one out) and every recording of the unseen classes."""
    top: dict[str, int] = {}
    for r in rows:
        if r["split"] == "seen":
            top[r["class"]] = max(top.get(r["class"], -1), int(r["instance"]))
    return [r for r in rows if r["split"] == "unseen" or int(r["instance"]) == top.get(r["class"])]


def _approach(task: tuple[str, str | None, Any]) -> list[Any]:
    """One recording's window decisions: the pipeline run over it once (no hand). A task of :func:`map_tasks`."""
    from ..io import iter_chunks
    from ..pipeline import Pipeline

    path, model_dir, config = task
    chunks = iter_chunks(path)
    first = next(chunks)
    pipe = Pipeline(first.sensor_size, config, model=worker_model(model_dir))
    return list(pipe.feed(first)) + [w for c in chunks for w in pipe.feed(c)]


def approach_windows(dataset_dir: str | Path, rows: Sequence[dict[str, Any]], model_dir: str | Path | None,
                     config: Any, progress: bool = True, scheduler: str = "processes",
                     workers: int = 1) -> list[list[Any]]:
    """Each recording's window decisions, one task per recording (:func:`dvsgrasp.executor.map_tasks`: the same
    decisions whatever runs them)."""
    from tqdm import tqdm

    from ..executor import map_tasks

    md = None if model_dir is None else str(model_dir)
    tasks = [(str(Path(dataset_dir) / r["file"]), md, config) for r in rows]
    return list(tqdm(map_tasks(_approach, tasks, scheduler, workers), total=len(tasks),
                     desc="pipeline over held-out recordings", disable=not progress, unit="rec"))


def _wrong(decision: Any, row: dict[str, Any]) -> tuple[bool, bool]:
    """(grasp wrong, angle wrong) of an issued command."""
    grasp_wrong = decision.grasp not in row["grasps"]
    err = abs((decision.angle_deg - float(row["axis_deg"]) + 90.0) % 180.0 - 90.0)
    return grasp_wrong, err > TOLERANCE_DEG


def _replay(windows: Sequence[Sequence[Any]], rows: Sequence[dict[str, Any]], cfg: Any) -> list[tuple[Any, ...]]:
    """Per approach: (issued, wrong grasp, wrong angle, time to command in µs or None) under one setting."""
    from ..pipeline import Fuser

    fuser = Fuser(cfg)
    out = []
    for ws, row in zip(windows, rows):
        fuser.reset()
        for w in ws:
            fuser.add(w)
        d = fuser.final()
        if d.issued:
            g, a = _wrong(d, row)
            out.append((True, g, a, int(d.t_us) - int(ws[0].t_start_us)))  # event time from the first event
        else:
            out.append((False, False, False, None))
    return out


def _summary(setting: dict[str, Any], outcomes: Sequence[tuple[Any, ...]], splits: Sequence[str]) -> list[dict[str, Any]]:
    results = []
    for s in sorted(set(splits)):
        mine = [o for o, sp in zip(outcomes, splits) if sp == s]
        issued = [o for o in mine if o[0]]
        c = {"approaches": len(mine), "issued": len(issued), "wrong": sum(o[1] or o[2] for o in issued),
             "wrong_grasp": sum(o[1] for o in issued), "wrong_angle": sum(o[2] for o in issued)}
        results.append({**setting, "split": s, **c, "issued_rate": c["issued"] / max(c["approaches"], 1),
                        "wrong_rate": c["wrong"] / c["issued"] if c["issued"] else 0.0,
                        "time_to_command_ms": float(np.median([o[3] for o in issued])) / 1e3 if issued
                        else float("nan")})
    return results


def _replay_many(task: tuple[Any, ...]) -> list[list[tuple[Any, ...]]]:
    """:func:`_replay` under several settings (a task of :func:`map_tasks`: one chunk of a sweep)."""
    windows, rows, configs = task
    return [_replay(windows, rows, cfg) for cfg in configs]


def sweep_fusion(windows: Sequence[Sequence[Any]], rows: Sequence[dict[str, Any]], base: Any,
                 grid: dict[str, Sequence[Any]] = GRID, views: Sequence[Sequence[str]] | None = None,
                 scheduler: str = "processes", workers: int = 1) -> Any:
    """Replay the fuser under every threshold combination; one result row per (setting, split).

    ``views``: other ways to split the same approaches (one split name per row each); then one list of result rows
    per view is returned, from a single replay per setting. ``scheduler``, ``workers``: where the replays run, in
    ``workers`` chunks of settings (:func:`dvsgrasp.executor.map_tasks`; the same rows for every scheduler).
    """
    from ..executor import map_tasks

    labels = [[r["split"] for r in rows]] if views is None else list(views)
    results: list[list[dict[str, Any]]] = [[] for _ in labels]
    keys = list(grid)
    settings = [dict(zip(keys, values)) for values in itertools.product(*(grid[k] for k in keys))]
    configs = [replace(base, **st, fuse_windows=max(base.fuse_windows, st.get("min_windows", base.min_windows)))
               for st in settings]
    n = max(1, min(int(workers), len(configs)))
    chunks = [configs[i::n] for i in range(n)]  # interleaved: the chunks cost about the same
    done = list(map_tasks(_replay_many, [(windows, rows, c) for c in chunks], scheduler, n))
    outcomes = [done[i % n][i // n] for i in range(len(configs))]
    for setting, out_setting in zip(settings, outcomes):
        for out, splits in zip(results, labels):
            out += _summary(setting, out_setting, splits)
    return results[0] if views is None else results


def choose_default(results: Sequence[dict[str, Any]], split: str = "seen", max_wrong: float = 0.01,
                   slack: float = 0.02) -> dict[str, Any]:
    """The setting to ship, chosen on ``split``.

    Among the settings whose wrong-command rate is at most ``max_wrong``, those that issue within ``slack`` of the
    most commands are equally useful; of those, the most cautious wins (more windows, more agreement, more
    confidence, less angle spread), since a cautious setting carries over better to objects never seen. When no
    setting qualifies, the one with the lowest wrong rate.
    """
    rows = [r for r in results if r["split"] == split and r["issued"]]
    ok = [r for r in rows if r["wrong_rate"] <= max_wrong]
    if not ok:
        return min(rows, key=lambda r: (r["wrong_rate"], -r["issued_rate"]))
    best = max(r["issued_rate"] for r in ok)
    near = [r for r in ok if r["issued_rate"] >= best - slack]
    return max(near, key=lambda r: (r["min_windows"], r["min_agreement"], r["min_confidence"], -r["max_spread_deg"]))


@dataclass(frozen=True)
class DecisionWindows:
    """What the decisions table is computed from: the held-out recordings (manifest rows) and, for each, the
    pipeline's window decisions at the :class:`~dvsgrasp.pipeline.PipelineConfig` defaults."""

    rows: tuple[dict[str, Any], ...]
    windows: tuple[tuple[Any, ...], ...]


def decision_windows(dataset_dir: str | Path, model_dir: str | Path | None = None, *,
                     rows: Sequence[dict[str, Any]] | None = None, progress: bool = True,
                     scheduler: str = "processes", workers: int = 1) -> DecisionWindows:
    """Run the pipeline once over every held-out recording of a benchmark (or over those of ``rows``, a shard of
    its manifest: which recordings are held out is decided on the whole manifest, :func:`held_out_rows`).
    ``scheduler`` and ``workers``: where (:func:`dvsgrasp.executor.map_tasks`; the same result for every one)."""
    from ..pipeline import PipelineConfig
    from ..simulate import read_manifest

    held = held_out_rows(read_manifest(Path(dataset_dir) / "manifest.jsonl"))
    if rows is not None:
        mine = {r["file"] for r in rows}
        held = [r for r in held if r["file"] in mine]
    rows = held
    # windows as long as the model's training windows (the paper's 2000 for the shipped model)
    window = worker_model(None if model_dir is None else str(model_dir)).metadata.get("input", {}).get("window")
    cfg = PipelineConfig() if window is None else PipelineConfig(n_events=int(window))
    windows = approach_windows(dataset_dir, rows, model_dir, cfg, progress, scheduler, workers)
    return DecisionWindows(tuple(rows), tuple(tuple(w) for w in windows))


def merge_decision_windows(parts: Sequence[DecisionWindows]) -> DecisionWindows:
    """Shards (disjoint sets of recordings) as one: their recordings in the order given. Every number of
    :func:`write_decisions_report` is a sum or a median over recordings, so the merged report is the report of the
    whole, exactly, whatever order the shards come in (tested)."""
    rows = tuple(r for p in parts for r in p.rows)
    files = [r["file"] for r in rows]
    if len(set(files)) != len(files):
        raise ValueError("merge_decision_windows: the shards share recordings")
    return DecisionWindows(rows, tuple(w for p in parts for w in p.windows))


def evaluate_decisions(dataset_dir: str | Path, report_dir: str | Path, model_dir: str | Path | None = None,
                       max_wrong: float = 0.01, progress: bool = True, scheduler: str = "processes",
                       workers: int = 1) -> dict[str, Any]:
    """Run the trade-off on a benchmark (:func:`decision_windows`, then :func:`write_decisions_report`); return
    the numbers. ``scheduler`` and ``workers``: where the pipeline runs over the recordings and the fuser's replays."""
    dw = decision_windows(dataset_dir, model_dir, progress=progress, scheduler=scheduler, workers=workers)
    return write_decisions_report(dw, report_dir, max_wrong, scheduler=scheduler, workers=workers)


def write_decisions_report(dw: DecisionWindows, report_dir: str | Path, max_wrong: float = 0.01, *,
                           scheduler: str = "processes", workers: int = 1) -> dict[str, Any]:
    """Replay the fuser over ``dw`` under every setting; write ``decisions.csv``, ``decisions.md``,
    ``decisions.json``, ``decisions.png`` and ``time_to_command.png`` into ``report_dir``; return the numbers.
    ``scheduler``, ``workers``: where the replays run (:func:`sweep_fusion`)."""
    from ..pipeline import PipelineConfig

    report = Path(report_dir)
    report.mkdir(parents=True, exist_ok=True)
    # a fixed order of the recordings, so that shards merged in any order give the same report
    order = sorted(range(len(dw.rows)), key=lambda i: dw.rows[i]["file"])
    rows = [dw.rows[i] for i in order]
    windows = [list(dw.windows[i]) for i in order]
    base = PipelineConfig()
    # A choice that is not reported on the approaches it was made on: the seen held-out instance's front pose
    # chooses, its back pose and the unseen classes report.
    vsplits = [(VALIDATION if r["pose"] == "front" else SEEN_TEST) if r["split"] == "seen" else r["split"]
               for r in rows]
    par = dict(scheduler=scheduler, workers=workers)
    results, vresults = sweep_fusion(windows, rows, base, views=[[r["split"] for r in rows], vsplits], **par)
    chosen = choose_default(results, "seen", max_wrong)
    setting = {k: chosen[k] for k in GRID}
    current = {k: getattr(base, k) for k in GRID}
    at = {s: next(r for r in results if r["split"] == s and all(r[k] == v for k, v in current.items()))
          for s in sorted({r["split"] for r in rows})}
    chosen_all = {s: next(r for r in results if r["split"] == s and all(r[k] == v for k, v in setting.items()))
                  for s in at}
    v_setting = {k: choose_default(vresults, VALIDATION, max_wrong)[k] for k in GRID}
    at_v = {s: next(r for r in vresults if r["split"] == s and all(r[k] == v for k, v in v_setting.items()))
            for s in sorted(set(vsplits))}
    at_v_defaults = {s: next(r for r in vresults if r["split"] == s and all(r[k] == v for k, v in current.items()))
                     for s in at_v}
    # the same windows and thresholds with each other decision rule (the fuser re-decides from the scores)
    from ..grasp import DECISION_RULES

    other = {rule: {r["split"]: r for r in sweep_fusion(windows, rows, replace(base, grasp_rule=rule),
                                                         {k: [current[k]] for k in GRID}, **par)}
             for rule in DECISION_RULES if rule != base.grasp_rule}
    sequential = []
    for grid in SEQUENTIAL:
        seq, vseq = sweep_fusion(windows, rows, base, grid, views=[[r["split"] for r in rows], vsplits], **par)
        sequential += seq + [r for r in vseq if r["split"] != "unseen"]  # unseen is in seq already
    with open(report / "decisions.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(results[0]))
        w.writeheader()
        w.writerows(results)
    lines = ["# The abstention trade-off (held-out recordings, one approach each)", "",
             f"A command is wrong when its grasp is not assigned to the object or its angle is off by more than "
             f"{TOLERANCE_DEG:g}°. Chosen on the seen split: the most commands with at most {100 * max_wrong:g} % wrong.",
             "Time to command: the median event time from an approach's first event to its command.",
             "", "| setting | split | approaches | commands issued | wrong commands | wrong grasp | wrong angle | "
                 "time to command (ms) |",
             "|---|---|---:|---:|---:|---:|---:|---:|"]
    tables = [(f"defaults (PipelineConfig, grasp_rule={base.grasp_rule}, min_evidence={base.min_evidence})", at),
              ("chosen on seen", chosen_all)]
    tables += [(f"defaults with grasp_rule={rule}", t) for rule, t in other.items()]
    tables += [("defaults, split for validation", at_v_defaults),
               (f"chosen on the validation split ({VALIDATION})", at_v)]
    for label, table in tables:
        for s, r in table.items():
            lines.append(f"| {label}: " + ", ".join(f"{k}={r[k]:g}" for k in GRID) + f" | {s} | {r['approaches']} | "
                         f"{100 * r['issued_rate']:.1f} % | {100 * r['wrong_rate']:.2f} % | {r['wrong_grasp']} | "
                         f"{r['wrong_angle']} | {r['time_to_command_ms']:.1f} |")
    lines += ["", "## Time to command: the sequential rule", "",
              "A command may issue before `min_windows` windows once the fused windows' summed log-odds for the "
              "grasp reach `min_evidence` (two windows at least; the other thresholds at their defaults; "
              f"the default is {base.min_evidence if base.min_evidence is None else f'{base.min_evidence:g}'}). "
              f"The ratio is the time to command over that of `min_windows` {base.min_windows} with the rule off "
              "on the same split.", "",
              "| min_windows | min_evidence | split | commands issued | wrong commands | time to command (ms) | ratio |",
              "|---:|---:|---|---:|---:|---:|---:|"]
    ref = {r["split"]: r["time_to_command_ms"] for r in sequential
           if r["min_evidence"] is None and r["min_windows"] == base.min_windows}
    for r in sequential:
        ev = "off" if r["min_evidence"] is None else f"{r['min_evidence']:g}"
        lines.append(f"| {r['min_windows']} | {ev} | {r['split']} | {100 * r['issued_rate']:.1f} % | "
                     f"{100 * r['wrong_rate']:.2f} % | {r['time_to_command_ms']:.1f} | "
                     f"{r['time_to_command_ms'] / ref[r['split']]:.2f} |")
    (report / "decisions.md").write_text("\n".join(lines) + "\n")
    out = {"defaults": {k: v for k, v in asdict(base).items()}, "at_defaults": at, "chosen": setting,
           "at_chosen": chosen_all, "at_defaults_other_rules": other, "max_wrong": max_wrong, "n_recordings": len(rows),
           "validation": {"chosen": v_setting, "at_chosen": at_v, "at_defaults": at_v_defaults,
                          "rule": f"chosen on {VALIDATION}, reported on {SEEN_TEST} and unseen"},
           "sequential": sequential}
    (report / "decisions.json").write_text(json.dumps(out, indent=1))
    _plot(results, current, setting, report / "decisions.png")
    _plot_time(sequential, report / "time_to_command.png")
    return out


def _plot(results: Sequence[dict[str, Any]], current: dict[str, Any], chosen: dict[str, Any], path: Path) -> None:
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.3))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, split in zip(axes, ("seen", "unseen")):
        rs = [r for r in results if r["split"] == split]
        if not rs:
            continue
        ax.scatter([100 * r["issued_rate"] for r in rs], [100 * r["wrong_rate"] for r in rs], s=10,
                   c=[r["min_confidence"] for r in rs], cmap="viridis")
        for setting, marker, label in ((current, "s", "PipelineConfig defaults"), (chosen, "*", "chosen on seen")):
            r = next((r for r in rs if all(r[k] == v for k, v in setting.items())), None)
            if r:
                ax.plot(100 * r["issued_rate"], 100 * r["wrong_rate"], marker, ms=12, mfc="none", mec="red", label=label)
        ax.set_xlabel("approaches that got a command (%)")
        ax.set_title(f"{split} held-out recordings")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("wrong commands (% of commands issued)")
    sm = ScalarMappable(cmap="viridis", norm=Normalize(0.5, 0.95))
    fig.colorbar(sm, ax=axes, label="min_confidence")
    fig.suptitle("Commands issued vs wrong commands, one point per threshold setting")
    fig.savefig(path, dpi=90, bbox_inches="tight")


def _plot_time(results: Sequence[dict[str, Any]], path: Path) -> None:
    """Time to command against wrong commands, one line per min_windows through the min_evidence values."""
    from matplotlib.figure import Figure

    splits = [s for s in ("seen", VALIDATION, SEEN_TEST, "unseen") if any(r["split"] == s for r in results)]
    fig = Figure(figsize=(4.2 * len(splits), 4.0))
    axes = fig.subplots(1, len(splits), sharey=True, squeeze=False)[0]
    for ax, split in zip(axes, splits):
        for mw, colour in zip(sorted({r["min_windows"] for r in results}, reverse=True), ("tab:blue", "tab:orange")):
            rs = [r for r in results if r["split"] == split and r["min_windows"] == mw]
            ax.plot([r["time_to_command_ms"] for r in rs], [100 * r["wrong_rate"] for r in rs], "o-", color=colour,
                    label=f"min_windows={mw}")
            for r in rs:
                ax.annotate("off" if r["min_evidence"] is None else f"{r['min_evidence']:g}",
                            (r["time_to_command_ms"], 100 * r["wrong_rate"]), fontsize=7, xytext=(3, 3),
                            textcoords="offset points")
        ax.set_xlabel("median time to command (ms of event time)")
        ax.set_title(split, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[0].set_ylabel("wrong commands (% of commands issued)")
    from ..pipeline import DEFAULT_MIN_EVIDENCE

    fig.suptitle(f"Time to command vs wrong commands; labels: min_evidence (off: three windows; "
                 f"{DEFAULT_MIN_EVIDENCE:g}: the default)")
    fig.savefig(path, dpi=90, bbox_inches="tight")


def decisions_report_section(res: dict[str, Any]) -> Any:
    from ._report import ReportSection

    return ReportSection(
        title="Abstaining safely: commands issued versus wrong commands",
        paragraphs=[
            "Each held-out recording is one approach of the hand. The pipeline fuses its windows and issues one "
            "command (wrist angle, grasp) only when the recent windows agree and are confident; otherwise it abstains. "
            "Each point is one threshold setting; a command is wrong when its grasp is not assigned to the object or "
            f"its angle is more than {TOLERANCE_DEG:g}° off.",
        ],
        markdown=["decisions.md"],
        figures=[("decisions.png", "commands issued vs wrong commands, per threshold setting"),
                 ("time_to_command.png", "time to command vs wrong commands, the sequential rule")],
        downloads=["decisions.csv", "decisions.json"],
    )
