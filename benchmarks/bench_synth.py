"""Timing of the simulator: one recording per class, and (with --build) the whole default benchmark.

    python benchmarks/bench_synth.py            # per-recording cost, by class (single process)
    python benchmarks/bench_synth.py --build OUT_DIR [--workers 2]   # time `dvsgrasp synth OUT_DIR`

The machine's other load changes these numbers: report the load average with them.
"""

from __future__ import annotations

import argparse
import os
import shutil
import time

import numpy as np

from dvsgrasp.simulate import CLASSES, build_benchmark, render_object, simulate_recording


def per_recording(seed: int = 0) -> None:
    t_render, t_sim, n_ev, dur = [], [], [], []
    print("CPU time of one process (time.process_time)")
    print(f"{'class':18s} {'render ms':>9s} {'sim ms/rec':>10s} {'events':>7s} {'sim. dur ms':>11s}")
    for c in CLASSES:
        t0 = time.process_time()
        tex = render_object(c, 0, "front", seed)
        tr = time.process_time() - t0
        ts, ns, ds = [], [], []
        for rot in (-90.0, -45.0, 0.0, 45.0):
            t0 = time.process_time()  # CPU time: what the recording costs, whatever else runs
            rec = simulate_recording(c, 0, "front", rot, seed, texture=tex)
            ts.append(time.process_time() - t0)
            ns.append(len(rec))
            ds.append(rec.meta["duration_us"] / 1e3)
        t_render.append(tr)
        t_sim += ts
        n_ev += ns
        dur += ds
        print(f"{c:18s} {tr * 1e3:9.1f} {np.mean(ts) * 1e3:10.1f} {np.mean(ns):7.0f} {np.mean(ds):11.0f}")
    print(f"mean: render {np.mean(t_render) * 1e3:.1f} ms per texture, simulate {np.mean(t_sim) * 1e3:.1f} ms per "
          f"recording (median {np.median(t_sim) * 1e3:.1f}), {np.mean(n_ev):.0f} events, {np.mean(dur):.0f} ms simulated")
    print(f"load average: {os.getloadavg()}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", metavar="OUT_DIR", help="time a full default build into OUT_DIR (deleted first)")
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    if not args.build:
        per_recording()
        return
    if os.path.exists(args.build):
        shutil.rmtree(args.build)
    t0 = time.perf_counter()
    rows = build_benchmark(args.build, workers=args.workers)
    dt = time.perf_counter() - t0
    size = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(args.build) for f in fs)
    print(f"{len(rows)} recordings, {sum(r['n_events'] for r in rows)} events, {size / 1e6:.0f} MB in {dt:.1f} s "
          f"with {args.workers} workers; load average {os.getloadavg()}")


if __name__ == "__main__":
    main()
