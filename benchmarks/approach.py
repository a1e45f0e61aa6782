"""A real reach in every recording: orientation, grasp and command as the object looms.

    dvsgrasp synth data/approach --approach 0.2 1 --min-windows 12 --rotation-step 30
    python benchmarks/approach.py data/approach [--model MODEL_DIR] [--json out.json] [--figure PATH]

Each recording of such a build approaches its object at a constant speed with a time to contact τ (drawn per
recording, ``time_to_contact_s`` in the manifest), so the image scale grows as ``1 / (1 − t/τ)`` from the default
distance, up to four times (docs/simulator.md). Every window goes through the pipeline's chain (filter, object
selection, ``combined`` orientation, grasp input, the model's heads) and is scored by its growth at its middle event:
the orientation within ±10° of the truth (every class; an abstention is a miss), the grasp decided by the pipeline's
grasp rule applicable (Table III's columns: the seen classes' held-out instance, the unseen classes). The pipeline is
also run on each of those recordings as a hand would run it: its command (right: an applicable grasp within 10° of
the axis; a wrong one counted by what is wrong, the angle or the grasp or both), the time to command and the growth
at the command. A build with ``--scene`` (a reach in clutter) is measured the same way.

Nothing here is tuned; it measures the shipped defaults on a motion the default benchmark does not show.
"""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np

#: Growth bins (the image's scale over its scale at the recording's start).
BINS = (1.0, 1.25, 1.6, 2.2, 4.0)


def _bin_label(i: int) -> str:
    return f"×{BINS[i]:g}–{BINS[i + 1]:.3g}"


def measure(folder: Path, model_dir: Path | None = None, grasp_rule: str | None = None,
            min_windows: int | None = None) -> dict:
    from dvsgrasp.chain import WindowChain
    from dvsgrasp.evaluate._decisions import held_out_rows
    from dvsgrasp.grasp import GRASPS, TABLE_I, UNSEEN_CLASSES, load_model
    from dvsgrasp.grasp._decision import decide
    from dvsgrasp.io import read_events
    from dvsgrasp.orientation import angle_error
    from dvsgrasp.pipeline import Pipeline, PipelineConfig
    from dvsgrasp.simulate import read_manifest
    from dvsgrasp.windows import DEFAULT_WINDOW

    model = load_model(model_dir)
    config = PipelineConfig() if grasp_rule is None else PipelineConfig(grasp_rule=grasp_rule)
    if min_windows is not None:  # the fuser waits for this many windows (the sequential rule off: it would not wait)
        config = replace(config, min_windows=min_windows, min_evidence=None,
                         fuse_windows=max(config.fuse_windows, min_windows))
    rows = read_manifest(folder / "manifest.jsonl")
    if not rows or "time_to_contact_s" not in rows[0]:
        raise SystemExit(f"{folder}: not an approach build (dvsgrasp synth DIR --approach LO HI)")
    # Table III's columns: the seen classes' held-out instance (the highest: the `instance` protocol's), the unseen
    held = {r["file"] for r in held_out_rows(rows)}
    n = int((getattr(model, "metadata", None) or {}).get("input", {}).get("window", DEFAULT_WINDOW))  # its windows
    per_window = []  # (growth, orientation right, column or None, grasp applicable)
    commands = []
    for r in rows:
        rec = read_events(folder / r["file"])
        if len(rec.events) == 0:
            continue
        tau = float(r["time_to_contact_s"])
        column = None if r["file"] not in held else ("unseen" if r["class"] in UNSEEN_CLASSES else "seen")
        chain = WindowChain(rec.sensor_size, input_kwargs=model.input_kwargs)
        t0 = 0  # the simulator's clock starts with the reach
        allowed = np.array([g in TABLE_I[r["class"]] for g in GRASPS])
        for _, w, res in chain.windows(rec, n):
            t_mid = int(w["t"][len(w) // 2])  # the window's middle event
            growth = 1.0 / max(1.0 - (t_mid - t0) * 1e-6 / tau, 0.25)
            o = res.orientation
            right = bool(o is not None and o.reliable and angle_error(o.angle_deg, r["axis_deg"]) <= 10.0)
            applicable = None
            if column is not None and res.input is not None:
                best, _ = decide(np.asarray(model.predict(res.input[None]))[0], config.grasp_rule)
                applicable = bool(allowed[int(best)])
            per_window.append((growth, right, column, applicable))
        if column is not None:
            pipe = Pipeline(rec.sensor_size, model=model, config=replace(config, n_events=n))
            pipe.feed(rec.events)
            d = pipe.finish()
            c = {"file": r["file"], "class": r["class"], "axis_deg": r["axis_deg"], "column": column, "issued": d.issued}
            if d.issued:
                c.update(angle_deg=d.angle_deg, grasp=d.grasp)
                c["grasp_ok"] = d.grasp in TABLE_I[r["class"]]
                c["angle_ok"] = bool(angle_error(d.angle_deg, r["axis_deg"]) <= 10.0)
                c["right"] = c["grasp_ok"] and c["angle_ok"]
                c["time_ms"] = (d.t_us - t0) / 1e3
                c["growth"] = 1.0 / max(1.0 - (d.t_us - t0) * 1e-6 / tau, 0.25)
            commands.append(c)
    g = np.array([p[0] for p in per_window])
    which = np.clip(np.searchsorted(BINS, g, side="right") - 1, 0, len(BINS) - 2)
    built = json.loads((folder / "benchmark.json").read_text()) if (folder / "benchmark.json").is_file() else {}
    out: dict = {"folder": str(folder), "scene": built.get("scene", "clean"), "grasp_rule": config.grasp_rule,
                 "commands": commands, "recordings": len(rows),
                 "windows": len(per_window), "bins": []}
    for i in range(len(BINS) - 1):
        sel = [p for p, k in zip(per_window, which) if k == i]
        b = {"growth": _bin_label(i), "windows": len(sel),
             "orientation": float(np.mean([p[1] for p in sel])) if sel else None}
        for col in ("seen", "unseen"):
            a = [p[3] for p in sel if p[2] == col and p[3] is not None]
            b[f"grasp_{col}"] = float(np.mean(a)) if a else None
            b[f"grasp_{col}_windows"] = len(a)
        out["bins"].append(b)
    for col in ("seen", "unseen"):
        cs = [c for c in commands if c["column"] == col]
        iss = [c for c in cs if c["issued"]]
        out[f"commands_{col}"] = {
            "approaches": len(cs), "issued": len(iss) / len(cs) if cs else None,
            "wrong": float(np.mean([not c["right"] for c in iss])) if iss else None,
            "wrong_angle": float(np.mean([not c["angle_ok"] for c in iss])) if iss else None,
            "wrong_grasp": float(np.mean([not c["grasp_ok"] for c in iss])) if iss else None,
            "time_to_command_ms": float(np.median([c["time_ms"] for c in iss])) if iss else None,
            "growth_at_command": float(np.median([c["growth"] for c in iss])) if iss else None}
    return out


def _pct(v) -> str:
    return "—" if v is None else f"{100 * v:.2f} %"


def table(res: dict) -> str:
    lines = [f"{res['folder']} ({res['scene']}): {res['recordings']} recordings, {res['windows']} windows; grasp rule "
             f"{res['grasp_rule']}", "",
             "| growth | windows | orientation within ±10° | grasp applicable, seen held-out instance | grasp applicable, "
             "unseen |", "|---|---:|---:|---:|---:|"]
    for b in res["bins"]:
        lines.append(f"| {b['growth']} | {b['windows']} | {_pct(b['orientation'])} | {_pct(b['grasp_seen'])} "
                     f"({b['grasp_seen_windows']}) | {_pct(b['grasp_unseen'])} ({b['grasp_unseen_windows']}) |")
    lines += ["", "| approaches | commands issued | wrong commands | … the angle / the grasp wrong | time to command "
              "(median) | growth at the command (median) |", "|---|---:|---:|---:|---:|---:|"]
    for col in ("seen", "unseen"):
        c = res[f"commands_{col}"]
        t, g = c["time_to_command_ms"], c["growth_at_command"]
        lines.append(f"| {col} ({c['approaches']}) | {_pct(c['issued'])} | {_pct(c['wrong'])} | "
                     f"{_pct(c['wrong_angle'])} / {_pct(c['wrong_grasp'])} | "
                     + ("— | — |" if t is None else f"{t:.1f} ms | ×{g:.2f} |"))
    return "\n".join(lines)


def figure(res: dict, path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.5, 4.2))
    ax = fig.subplots()
    x = np.arange(len(res["bins"]))
    for key, label, style in (("orientation", "orientation within ±10° (all classes)", "o-"),
                              ("grasp_seen", f"grasp applicable, seen held-out instance ({res['grasp_rule']} rule)", "s-"),
                              ("grasp_unseen", "grasp applicable, unseen classes", "^-")):
        ax.plot(x, [np.nan if b[key] is None else 100 * b[key] for b in res["bins"]], style, label=label)
    ax.set_xticks(x, [b["growth"] for b in res["bins"]])
    ax.set_xlabel("the image's growth since the reach began (scale over the first scale)")
    ax.set_ylabel("% of windows")
    ax.set_ylim(0, 101)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    where = "" if res.get("scene", "clean") == "clean" else f" in a {res['scene']} scene"
    ax.set_title(f"A looming object{where}: the shipped defaults as the reach closes in", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset_dir", type=Path)
    ap.add_argument("--model", type=Path, default=None, help="model directory (default: the shipped model)")
    ap.add_argument("--grasp-rule", default=None, help="the windows' and the pipeline's grasp rule (default: the "
                    "pipeline's, PipelineConfig().grasp_rule)")
    ap.add_argument("--min-windows", type=int, default=None, help="the fuser waits for this many windows, the "
                    "sequential rule off (default: the pipeline's defaults)")
    ap.add_argument("--json", type=Path, default=None)
    ap.add_argument("--figure", type=Path, default=None, help="write the figure here (PNG)")
    args = ap.parse_args()
    if args.min_windows is not None and args.min_windows < 1:
        ap.error("--min-windows must be >= 1")
    res = measure(args.dataset_dir, args.model, args.grasp_rule, args.min_windows)
    print(table(res))
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    if args.figure:
        figure(res, args.figure)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
