"""How much of the orientation's failure in clutter is the selection's? The chain against an oracle selection.

On a scene benchmark (``dvsgrasp synth DIR --scene cluttered``) every event says whether it lies on the target
(``*.target.npy``). For every window this script runs the pipeline's chain (noise filter, ``select_object``,
``combined``) and, on the same filtered events, ``combined`` given only the target's events (the oracle
selection: what a perfect object-finding stage would hand the estimator) and given every event (no selection).
It prints the share of windows within ±10° (an abstention is a miss) for each, overall and by what the scene
holds (a hand, the table's edge, the number of other objects, the target's share of the window's events).

    python benchmarks/clutter_selection.py data/cluttered [--classes seen|unseen|all] [--max-recordings N]

Writes ``clutter_selection.json`` into the folder.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from dvsgrasp.chain import WindowChain
from dvsgrasp.io import read_events
from dvsgrasp.orientation import angle_error, estimate_orientation
from dvsgrasp.simulate import read_manifest, read_target_events
from dvsgrasp.taxonomy import SEEN_CLASSES, UNSEEN_CLASSES
from dvsgrasp.windows import DEFAULT_WINDOW as WINDOW_EVENTS

#: Fewer target events than this after the filter: the oracle has nothing to estimate from.
MIN_TARGET_EVENTS = 50


def _right(r, truth: float) -> bool:
    return bool(r is not None and r.reliable and angle_error(r.angle_deg, truth) <= 10.0)


def windows(folder: Path, rows: list[dict]) -> list[dict]:
    """One record per window: the chain's, the oracle's and the unselected answer, and what the scene holds."""
    out = []
    for row in rows:
        rec = read_events(folder / row["file"])
        on = read_target_events(folder, row)
        chain = WindowChain(rec.sensor_size)
        scene = row["scene"]
        for k in range(len(rec.events) // WINDOW_EVENTS):
            sl = slice(k * WINDOW_EVENTS, (k + 1) * WINDOW_EVENTS)
            passed = chain.filter_mask(rec.events[sl])
            used = rec.events[sl][passed]
            res = chain.after_filter(used)
            target = used[on[sl][passed]]
            oracle = (estimate_orientation(target, rec.sensor_size, noise_filter=None, select=False)
                      if len(target) >= MIN_TARGET_EVENTS else None)
            every = estimate_orientation(used, rec.sensor_size, noise_filter=None, select=False)
            out.append({
                "chain": _right(res.orientation, row["axis_deg"]),
                "oracle": _right(oracle, row["axis_deg"]),
                "all_events": _right(every, row["axis_deg"]),
                "hand": bool(scene["hand"]), "table_edge": bool(scene["table_edge"]), "others": len(scene["others"]),
                "target_share": float(scene["target_share"][k]) if k < len(scene["target_share"]) else float("nan"),
            })
    return out


def summarise(ws: list[dict]) -> dict[str, dict[str, float]]:
    groups = {
        "all": lambda w: True,
        "a hand": lambda w: w["hand"], "no hand": lambda w: not w["hand"],
        "the table's edge": lambda w: w["table_edge"], "no edge": lambda w: not w["table_edge"],
        **{f"{n} other objects": (lambda w, n=n: w["others"] == n) for n in range(4)},
        "nothing but the target": lambda w: not w["hand"] and not w["table_edge"] and w["others"] == 0,
        **{f"target share {lo:g}-{hi:g}": (lambda w, lo=lo, hi=hi: lo <= w["target_share"] < hi)
           for lo, hi in ((0, 0.3), (0.3, 0.5), (0.5, 0.7), (0.7, 0.9), (0.9, 1.01))},
    }
    out = {}
    for name, keep in groups.items():
        sub = [w for w in ws if keep(w)]
        if sub:
            out[name] = {"windows": len(sub), **{k: 100.0 * float(np.mean([w[k] for w in sub]))
                                                 for k in ("chain", "oracle", "all_events")}}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path, help="a scene benchmark (synth --scene cluttered)")
    ap.add_argument("--classes", choices=("seen", "unseen", "all"), default="all")
    ap.add_argument("--max-recordings", type=int, default=None, help="a random sample of this many (seed 0)")
    args = ap.parse_args()
    classes = {"seen": SEEN_CLASSES, "unseen": UNSEEN_CLASSES, "all": SEEN_CLASSES + UNSEEN_CLASSES}[args.classes]
    rows = [r for r in read_manifest(args.folder) if r["class"] in classes and r.get("scene")]
    if args.max_recordings and args.max_recordings < len(rows):
        pick = np.random.default_rng(0).choice(len(rows), args.max_recordings, replace=False)
        rows = [rows[i] for i in sorted(pick)]
    table = summarise(windows(args.folder, rows))
    print("| windows | n | the chain (select_object, combined) | oracle selection (the target's events) | no selection |")
    print("|---|---:|---:|---:|---:|")
    for name, r in table.items():
        print(f"| {name} | {r['windows']} | {r['chain']:.2f} | {r['oracle']:.2f} | {r['all_events']:.2f} |")
    (args.folder / "clutter_selection.json").write_text(json.dumps({"classes": args.classes, "table": table}, indent=1))


if __name__ == "__main__":
    main()
