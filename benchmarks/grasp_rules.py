"""Table III's columns under every decision rule: the paper's rule (the decided grasp applicable) per rule.

    python benchmarks/grasp_rules.py data/benchmark [--model MODEL_DIR] [--json out.json]

The same heads and windows as ``dvsgrasp evaluate DIR --tables iii`` (the model's own input parameters and
orientation method; the seen classes' held-out instance, every window of the unseen classes), decided by each rule
of :data:`dvsgrasp.grasp.DECISION_RULES`; per class too, since the rules differ on a few classes only. The exact
set does not depend on the rule.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def measure(folder: Path, model_dir: Path | None = None) -> dict:
    from dvsgrasp.grasp import DECISION_RULES, GRASPS, TABLE_I, decide, load_grasp_data, load_model
    from dvsgrasp.grasp._train import split_windows

    model = load_model(model_dir)
    inp = model.metadata.get("input", {})
    data = load_grasp_data(folder, orientation=inp.get("orientation", "combined"), size=model.input_size,
                           scale=inp.get("scale", "sensor"), noise_filter=inp.get("noise_filter", True), progress=False)
    split = split_windows(data, model.metadata.get("split", {}).get("protocol", "instance"))
    out: dict = {"folder": str(folder), "rules": list(DECISION_RULES), "columns": {}}
    for col, mask in (("seen", split["test_seen"]), ("unseen", split["test_unseen"])):
        d = data.subset(mask)
        p = model.predict(d.inputs.astype(np.float32))
        allowed = np.array([[g in TABLE_I[c] for g in GRASPS] for c in d.classes])
        res = {"windows": len(d)}
        for rule in DECISION_RULES:
            best, _ = decide(p, rule)
            ok = allowed[np.arange(len(best)), best]
            res[rule] = {"paper_rule": float(ok.mean()),
                         "per_class": {str(c): float(ok[d.classes == c].mean()) for c in np.unique(d.classes)}}
        out["columns"][col] = res
    return out


def table(res: dict) -> str:
    rules = res["rules"]
    lines = [f"{res['folder']}: the paper's rule (the decided grasp applicable), %", "",
             "| column | windows | " + " | ".join(rules) + " |", "|---|---:|" + "---:|" * len(rules)]
    for col, r in res["columns"].items():
        lines.append(f"| {col} | {r['windows']} | " + " | ".join(f"{100 * r[k]['paper_rule']:.2f}" for k in rules) + " |")
    lines += ["", "Per class, where the rules differ by at least half a point:", "",
              "| column | class | " + " | ".join(rules) + " |", "|---|---|" + "---:|" * len(rules)]
    for col, r in res["columns"].items():
        for c in r[rules[0]]["per_class"]:
            v = [r[k]["per_class"][c] for k in rules]
            if max(v) - min(v) >= 0.005:
                lines.append(f"| {col} | {c} | " + " | ".join(f"{100 * x:.2f}" for x in v) + " |")
    return "\n".join(lines)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset_dir", type=Path)
    ap.add_argument("--model", type=Path, default=None, help="model directory (default: the shipped model)")
    ap.add_argument("--json", type=Path, default=None)
    args = ap.parse_args()
    res = measure(args.dataset_dir, args.model)
    print(table(res))
    if args.json:
        args.json.write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
