"""Latency of the grasp stage on one core: back-rotated input, the three CNN heads (onnxruntime), the k-NN.

    python benchmarks/bench_grasp.py [--model MODEL_DIR] [--repeat 2000]

Goal (issue 6): the three heads on one window ≤ 0.3 ms median on one core (``model.predict(x[None])``,
the pipeline's call). Windows come from the real DVS128 pen recording when it is present, else from
a synthetic outline. Numbers taken while other jobs share the CPU are noisy: run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

import dvsgrasp
from dvsgrasp._defaults import default_real_dir
from dvsgrasp.grasp import grasp_input, load_model

REAL = default_real_dir() / "colleenpamchen_jAER" / "DVS128-2017-03-21-short.aedat"


def _windows(n: int = 32) -> tuple[list[np.ndarray], str]:
    if REAL.is_file():
        ev = dvsgrasp.read_events(REAL).events
        k = len(ev) // 2000
        idx = np.linspace(0, k - 1, min(n, k)).astype(int)
        return [ev[i * 2000 : (i + 1) * 2000] for i in idx], f"real: {REAL.name}"
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from _grasp_shapes import shape_events

    return [shape_events("pen", a, seed=i) for i, a in enumerate(np.linspace(-80, 80, n))], "synthetic pen outlines"


def _median_ms(fn, repeat: int) -> tuple[float, float]:
    for _ in range(min(50, repeat)):
        fn()
    ts = np.empty(repeat)
    for i in range(repeat):
        t = time.perf_counter()
        fn()
        ts[i] = time.perf_counter() - t
    return float(np.median(ts) * 1e3), float(np.percentile(ts, 99) * 1e3)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=None, help="model directory (default: the shipped one)")
    ap.add_argument("--repeat", type=int, default=2000)
    args = ap.parse_args()
    wins, source = _windows()
    angles = np.linspace(-60, 60, len(wins))
    frames = np.stack([grasp_input(w, a) for w, a in zip(wins, angles)])
    cnn = load_model(args.model)
    knn = load_model(args.model, classifier="knn")
    it = iter(range(10**9))
    print(f"windows: {source}; model: {args.model or 'shipped default'}; onnxruntime threads: 1")
    rows = [
        ("grasp_input (2000 events → 64×64)", lambda: grasp_input(wins[next(it) % len(wins)], 30.0)),
        ("CNN3 predict, 1 window (3 heads)", lambda: cnn.predict(frames[next(it) % len(frames)][None])),
        (f"k-NN predict, 1 window ({len(knn.reference)} references)", lambda: knn.predict(frames[next(it) % len(frames)][None])),
    ]
    for name, fn in rows:
        med, p99 = _median_ms(fn, args.repeat if "k-NN" not in name else max(50, args.repeat // 20))
        print(f"{name:48s} median {med:7.3f} ms   p99 {p99:7.3f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
