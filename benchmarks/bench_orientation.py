"""Latency of one 2000-event window -> angle, on one core: ours against a straightforward implementation.

Usage::

    python benchmarks/bench_orientation.py [--windows-from FILE_OR_BENCHMARK_DIR] [--repeat 5] [--out result.json]

Windows: every full 2000-event window of the real DVS128 pen recording (after the background-activity filter)
when it is found, else of a benchmark folder, else analytic shapes. Timed, per window, in the same run:

- every registered method (``combined``, the default; ``prst``: ROI → I_s → S(θ) of 36 axes → candidates →
  edge check → W_D → refined angle; ``paper``; ``pca``) through :func:`dvsgrasp.estimate_orientation`;
- ``select_object``: the object selection alone (part of ``combined``);
- ``prst_straightforward``: the same ROI and candidates/W_D logic, but I_s from ``distance_transform_edt``'s
  distances and ``np.exp``, S(θ) by reflecting the image with ``scipy.ndimage.affine_transform`` once per axis,
  the mirror matrices' gradients with ``scipy.ndimage.sobel``;
- ``ba_filter``: the streaming background-activity filter on the raw window.

The process is pinned to one core and BLAS to one thread. On a shared machine the numbers are noisy: the
script reports the machine's load average beside them.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

from dvsgrasp._defaults import default_real_dir  # noqa: E402
from dvsgrasp.bench import time_per_item  # noqa: E402
from dvsgrasp.orientation import METHODS, angle_error, estimate_orientation  # noqa: E402
from dvsgrasp.orientation._reference import straightforward_prst  # noqa: E402
from dvsgrasp.select import select_object  # noqa: E402
from dvsgrasp.windows import BackgroundActivityFilter, count_windows  # noqa: E402

PEN = default_real_dir() / "colleenpamchen_jAER" / "DVS128-2017-03-21-short.aedat"


def load_windows(source: str | None) -> tuple[str, list[np.ndarray], list[np.ndarray]]:
    """(description, raw windows, filtered windows)."""
    from dvsgrasp.io import read_events

    path = Path(source) if source else PEN
    files: list[Path] = []
    if path.is_dir():
        from dvsgrasp.simulate import read_manifest

        files = [path / r["file"] for r in read_manifest(path)[::37][:40]]
    elif path.is_file():
        files = [path]
    raw, used = [], []
    for f in files:
        rec = read_events(f)
        ba = BackgroundActivityFilter(rec.sensor_size)
        for _, w in count_windows(rec.events, 2000):
            raw.append(w)
            used.append(ba(w))
    if raw:
        return f"{len(raw)} windows of {path}", raw, used
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from _shapes import shape_events
    from test_orientation_shapes import SHAPES

    raw = [shape_events(s, a, seed=i) for i, (s, a) in enumerate((s, a) for s in SHAPES for a in range(-90, 90, 15))]
    return f"{len(raw)} analytic-shape windows", raw, raw


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--windows-from", help="event file or benchmark folder (default: the real pen recording)")
    ap.add_argument("--repeat", type=int, default=5, help="passes over the windows (default 5)")
    ap.add_argument("--out", help="write the numbers as JSON here")
    args = ap.parse_args(argv)
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[-1]})
    desc, raw, used = load_windows(args.windows_from)
    ba = BackgroundActivityFilter((128, 128))
    runs = {m: time_per_item(lambda w, m=m: estimate_orientation(w, method=m, noise_filter=None), used, args.repeat)
            for m in METHODS}  # every registered method: combined (the default), prst, paper, pca
    # what the default's turned ROI frame costs: the same method with the box along the sensor's rows
    runs["combined_sensor_frame"] = time_per_item(
        lambda w: estimate_orientation(w, method="combined", noise_filter=None, frame="sensor"), used, args.repeat)
    runs["prst_straightforward"] = time_per_item(straightforward_prst, used, max(1, args.repeat // 5))
    runs["select_object"] = time_per_item(lambda w: select_object(w, (128, 128)), used, args.repeat)
    runs["ba_filter"] = time_per_item(ba.mask, raw, args.repeat)
    agree = [angle_error(estimate_orientation(w, method="prst", noise_filter=None).angle_deg, straightforward_prst(w))
             for w in used]
    agree = np.array([a for a in agree if np.isfinite(a)])
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"windows: {desc}; one core; load average {load[0]:.2f}")
    print(f"{'stage':24s} {'median ms':>10s} {'p99 ms':>8s}")
    result = {"windows": desc, "load_average_1min": load[0], "stages": {}}
    for name, ms in runs.items():
        print(f"{name:24s} {np.median(ms):10.3f} {np.percentile(ms, 99):8.3f}")
        result["stages"][name] = {"median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)), "n": len(ms)}
    ratio = np.median(runs["prst_straightforward"]) / np.median(runs["prst"])
    print(f"speed-up of prst over the straightforward implementation: {ratio:.1f}x")
    print(f"angles within 1° of the straightforward implementation: {100 * np.mean(agree <= 1.0):.1f} % "
          f"(within 5°: {100 * np.mean(agree <= 5.0):.1f} %)")
    result["speedup"] = float(ratio)
    result["agree_1deg"] = float(np.mean(agree <= 1.0))
    if args.out:
        Path(args.out).write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
