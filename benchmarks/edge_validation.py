"""Should the straight-edge step (``estimate_orientation(..., edges=True)``) be ``combined``'s default? The
validation data only.

    python benchmarks/edge_validation.py data/benchmark [--real ../shared/data/real] [--json out.json]

Runs ``combined`` with and without the step on

- every window of the benchmark's **15 seen classes** (Table II's windows: a 10 ms background-activity filter per
  recording; scored within ±10° of the recording's axis with an abstention a miss, stricter than Table II, which
  scores every estimate), per class;
- the **development** real recordings (the long pen, the scissors, the phone; docs/real.md) through
  :func:`dvsgrasp.evaluate.real_results`: accuracy within ±10° of the labels, coverage, rotation equivariance, and
  the grasp heads' applicable share (the pipeline runs ``combined`` as it is, so the grasp column changes only
  when the step is the default; reported for the default only).

The test recordings and the unseen classes are not run: they stay a clean hold-out for the decision
(docs/orientation.md, "Straight edges").
"""

from __future__ import annotations

import argparse
import json
from functools import partial
from pathlib import Path


from dvsgrasp._defaults import default_real_dir
from dvsgrasp.evaluate import orientation_records
from dvsgrasp.evaluate._real import real_results
from dvsgrasp.orientation import METHODS, register_method
from dvsgrasp.taxonomy import SEEN_CLASSES

LABELS = Path(__file__).resolve().parents[1] / "labels" / "real"
DEV = ("DVS128-2017-03-21T16-00-20-0700-0", "Tesoura_scissors", "Celular_phone")
EDGES = "combined+edges"


def seen_classes(folder: Path, workers: int) -> dict[str, dict[str, float]]:
    """Per setting, the share of seen-class windows within ±10°: overall and per class."""
    out = {}
    for name, params in (("combined", {}), (EDGES, {"edges": True})):
        rec = orientation_records(folder, methods=["combined"], classes=sorted(SEEN_CLASSES), workers=workers, **params)
        hit = (rec["error_deg"] <= 10.0) & rec["reliable"]
        per = {c: float(hit[rec["class"] == c].mean()) for c in sorted(set(rec["class"]))}
        out[name] = {"all": float(hit.mean()), "windows": int(len(hit)), "worst_class": min(per, key=per.get),
                     "per_class": per}
    return out


def _with_edges(estimate, events, sensor_size, n_events, **options):
    return estimate(events, sensor_size, n_events, **{**options, "edges": True})


def development_real(real: Path) -> dict[str, dict]:
    """Per setting and development recording: accuracy, coverage, equivariance; and overall."""
    register_method(EDGES, partial(_with_edges, METHODS["combined"].estimate),
                    "combined + straight edges")
    try:
        res = real_results([LABELS / f"{n}.json" for n in DEV], data_dir=real, methods=("combined", EDGES))
    finally:
        del METHODS[EDGES]
    out = {}
    for m in ("combined", EDGES):
        o = res["overall"]["orientation"][m]
        out[m] = {"accuracy": o["accuracy"], "coverage": o["coverage"], "equivariance": o["equivariance"],
                  "files": {f["file"]: {k: f["orientation"][m][k] for k in ("accuracy", "equivariance")}
                            for f in res["files"]}}
    out["grasp_applicable_default"] = res["overall"]["grasp"]["applicable"]
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset_dir")
    ap.add_argument("--real", default=None, help="real-data folder (default: DVSGRASP_REAL_DATA or ../shared/data/real)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    real = Path(args.real) if args.real else default_real_dir()
    res = {"development_real": development_real(real), "seen_classes": seen_classes(Path(args.dataset_dir), args.workers)}
    print("| | seen classes, all windows | worst class | development real: within ±10° | coverage | equivariance |")
    print("|---|---:|---|---:|---:|---:|")
    for m in ("combined", EDGES):
        s, d = res["seen_classes"][m], res["development_real"][m]
        print(f"| {m} | {100 * s['all']:.2f} % | {s['worst_class']} {100 * s['per_class'][s['worst_class']]:.2f} % | "
              f"{100 * d['accuracy']:.2f} % | {100 * d['coverage']:.2f} % | {100 * d['equivariance']:.2f} % |")
    for m in ("combined", EDGES):
        files = res["development_real"][m]["files"]
        print(m + ": " + ", ".join(f"{Path(f).stem} {100 * v['accuracy']:.2f} % (equivariance {100 * v['equivariance']:.2f})"
                                   for f, v in files.items()))
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
