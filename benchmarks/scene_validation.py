"""Nothing to grasp: the view-coverage check of :func:`dvsgrasp.select.select_object`, chosen on development data
and reported once on the rest.

    python benchmarks/scene_validation.py data/benchmark [--real ../shared/data/real] [--json out.json]

*Coverage* is the share of the sensor's area within the selection's dilation (3 px on a 128-pixel sensor, scaled
with the sensor) of an event of the window, after the background-activity filter. The threshold
(``DEFAULT_MAX_COVERAGE``) must keep every window that shows one object, so it is chosen on object windows only:

- **development** (choose): every window of the benchmark's 15 seen classes, and the labelled windows of the
  development real recordings (the long pen, the scissors, the phone; docs/real.md);
- **test** (report once): the benchmark's 5 unseen classes, the labelled windows of the test real recordings
  (the short pen, the pencil, the mug, the mouse), and the real recordings that show no object to grasp (a room,
  a person, a street, a face, two hands, sparklers). For those the pipeline's command is reported too.

Coverage depends on nothing the threshold was tuned on: the scenes never entered the choice.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from dvsgrasp._defaults import default_real_dir
from dvsgrasp.io import read_events
from dvsgrasp.labels import labelled_angles, read_labels
from dvsgrasp.pipeline import Pipeline
from dvsgrasp.select import DEFAULT_MAX_COVERAGE, select_object
from dvsgrasp.simulate import read_manifest
from dvsgrasp.windows import BackgroundActivityFilter, count_windows

LABELS = Path(__file__).resolve().parents[1] / "labels" / "real"
DEV = ("DVS128-2017-03-21T16-00-20-0700-0", "Tesoura_scissors", "Celular_phone")
TEST = ("DVS128-2017-03-21-short", "Lapiseira_mechanical_pencil", "Caneca_mug", "Mouse_computer_mouse")
#: Real recordings with no single object to grasp: (path in the real-data folder, what it shows, read options)
HAND_NPY = {"columns": "xytp", "y_down": True, "sensor_size": (240, 180)}
NO_OBJECT = (
    ("aestream/davis.aedat4", "a room (DAVIS346)", {}),
    ("tonic/sample.aedat4", "a person (DVXplorer)", {}),
    ("expelliarmus/evt3_sample.raw", "a street (Prophesee Gen4)", {}),
    ("event-vision-library/faces_easy_0001.bin", "a face (N-Caltech101, ATIS)", {}),
    ("davis240c_hands/screw_example_events.npy", "a hand turning a screwdriver (DAVIS240C)", HAND_NPY),
    ("davis240c_hands/pick_example_events.npy", "a hand picking up a part (DAVIS240C)", HAND_NPY),
    ("faery/evt2.raw", "sparklers (Prophesee Gen3)", {}),
)


def coverages(rec, keep: set[int] | None = None) -> np.ndarray:
    """Per window (only those in ``keep`` when given), the coverage after the pipeline's noise filter."""
    ba = BackgroundActivityFilter(rec.sensor_size)
    out = []
    for k, w in count_windows(rec.events, 2000):
        used = ba(w)
        if keep is None or k in keep:
            out.append(select_object(used, rec.sensor_size, max_coverage=1.0).coverage)
    return np.array(out)


def _row(name: str, c: np.ndarray) -> dict:
    return {"data": name, "windows": int(len(c)), "median": float(np.median(c)), "p99": float(np.percentile(c, 99)),
            "max": float(c.max()), "flagged": float(np.mean(c > DEFAULT_MAX_COVERAGE))}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset_dir")
    ap.add_argument("--real", default=None, help="real-data folder (default: DVSGRASP_REAL_DATA or ../shared/data/real)")
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    real = Path(args.real) if args.real else default_real_dir()

    by_split: dict[str, list[float]] = {"seen": [], "unseen": []}
    for r in read_manifest(Path(args.dataset_dir) / "manifest.jsonl"):
        by_split[r["split"]].extend(coverages(read_events(Path(args.dataset_dir) / r["file"])))
    rows = {"development": [_row("benchmark, 15 seen classes (every window)", np.array(by_split["seen"]))],
            "test": [_row("benchmark, 5 unseen classes (every window)", np.array(by_split["unseen"]))]}
    for part, names in (("development", DEV), ("test", TEST)):
        for n in names:
            labels = read_labels(LABELS / f"{n}.json")
            rec = read_events(real / labels.recording["path"])
            rows[part].append(_row(f"{labels.recording['path']} (labelled windows)",
                                   coverages(rec, set(labelled_angles(labels)))))
    rows["no object"] = []
    for path, what, opts in NO_OBJECT:
        rec = read_events(real / path, **opts)
        row = _row(f"{path}: {what}", coverages(rec))
        pipe = Pipeline(rec.sensor_size)
        pipe.feed(rec.events)
        d = pipe.finish()
        row["command"] = f"{d.grasp} {d.angle_deg:+.1f}°" if d.issued else f"none: {d.reason}"
        rows["no object"].append(row)

    print(f"threshold DEFAULT_MAX_COVERAGE = {DEFAULT_MAX_COVERAGE:.2f}\n")
    for part, rs in rows.items():
        print(f"## {part}\n")
        extra = " command |" if part == "no object" else ""
        print(f"| data | windows | median | 99th pct | max | flagged as no object |{extra}")
        print("|---|---|---|---|---|---|" + ("---|" if extra else ""))
        for r in rs:
            cmd = f" {r['command']} |" if extra else ""
            print(f"| {r['data']} | {r['windows']} | {r['median']:.3f} | {r['p99']:.3f} | {r['max']:.3f} | "
                  f"{100 * r['flagged']:.2f} % |{cmd}")
        print()
    if args.json:
        Path(args.json).write_text(json.dumps({"threshold": DEFAULT_MAX_COVERAGE, **rows}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
