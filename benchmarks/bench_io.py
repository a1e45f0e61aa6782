"""AEDAT 2.0 speed and memory: ``python benchmarks/bench_io.py [--events 20000000] [--big-gb 1.0]``.

1. Decode speed of our vectorised DVS128 decoder (``dvsgrasp.io._aedat2``), from bytes in memory and
   through ``read_events`` from a file in the page cache, side by side with a straightforward
   per-event Python loop (``struct.unpack_from`` and the same bit operations) timed on a subset
   and extrapolated, in the same run.
2. Memory: a ~1 GB synthetic AEDAT 2.0 file is written to a temporary folder (``--dir``, default
   /tmp), then a fresh subprocess iterates ``iter_windows(path, 2000)`` over all of it and reports
   its peak resident memory (VmHWM); the file is deleted afterwards.

Prints a Markdown table. Timings on a shared machine are noisy: run it when the machine is quiet.
"""

from __future__ import annotations

import argparse
import os
import platform
import struct
import subprocess
import sys
import tempfile
import time

import numpy as np

from dvsgrasp import Recording, read_events
from dvsgrasp.events import make_events
from dvsgrasp.io import _aedat2


def synthetic(n: int, seed: int = 0, t0: int = 0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = t0 + np.cumsum(rng.integers(0, 3, n, dtype=np.int64))
    return make_events(t, rng.integers(0, 128, n, dtype=np.int16), rng.integers(0, 128, n, dtype=np.int16),
                       rng.integers(0, 2, n, dtype=np.int8))


def per_event_loop(buf: bytes) -> list[tuple[int, int, int, int]]:
    """The straightforward decoder: one record at a time."""
    out = []
    for off in range(0, len(buf) - len(buf) % 8, 8):
        a, t = struct.unpack_from(">II", buf, off)
        if a & 0x80008000:
            continue
        out.append((t, 127 - ((a & 0xFE) >> 1), (a & 0x7F00) >> 8, 1 - (a & 1)))
    return out


def best_of(fn, repeat: int = 3) -> float:  # noqa: ANN001
    best = float("inf")
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


_CHILD = r"""
import sys, time
from dvsgrasp import iter_windows
t0 = time.perf_counter()
n = w = 0
for win in iter_windows(sys.argv[1], 2000, partial=True):
    n += len(win); w += 1
dt = time.perf_counter() - t0
hwm = next(int(l.split()[1]) for l in open('/proc/self/status') if l.startswith('VmHWM'))
print(n, w, dt, hwm)
"""


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--events", type=int, default=20_000_000, help="events for the speed test (default 20 M)")
    ap.add_argument("--loop-events", type=int, default=200_000, help="events for the per-event loop (default 200 k)")
    ap.add_argument("--big-gb", type=float, default=1.0, help="size of the memory-test file in GB (0 to skip)")
    ap.add_argument("--dir", default=tempfile.gettempdir(), help="where the big file goes (default /tmp)")
    args = ap.parse_args()

    rows = []
    ev = synthetic(args.events)
    buf = _aedat2.encode_dvs128(ev)
    n = len(ev)

    def vec() -> np.ndarray:
        return _aedat2._Decoder("<mem>", "dvs128", 128, 128, 0).decode(buf)

    got = vec()
    assert np.array_equal(got, ev), "vectorised decode differs from the written events"
    out = np.empty_like(got)

    def vec_into() -> int:
        return _aedat2._Decoder("<mem>", "dvs128", 128, 128, 0).decode_into(buf, out)

    t_into = best_of(vec_into)
    rows.append(("vectorised numpy, into a reused array (steady state, as in streaming)", n, t_into))
    t_vec = best_of(vec)
    rows.append(("vectorised numpy, into a fresh array (includes its page faults)", n, t_vec))

    with tempfile.NamedTemporaryFile(suffix=".aedat", dir=args.dir, delete=False) as f:
        path = f.name
    try:
        _aedat2.write(path, Recording(ev, 128, 128))
        read_events(path)  # warm the page cache
        t_file = best_of(lambda: read_events(path))
        rows.append(("read_events(file), page cache warm", n, t_file))
    finally:
        os.unlink(path)

    sub = buf[: 8 * args.loop_events]
    loop = per_event_loop(sub)
    assert len(loop) == args.loop_events and loop[0] == (int(ev["t"][0]), int(ev["x"][0]), int(ev["y"][0]), int(ev["p"][0]))
    t_loop = best_of(lambda: per_event_loop(sub), repeat=1)
    rows.append((f"per-event Python loop ({args.loop_events:,} events, extrapolated)", n, t_loop * n / args.loop_events))

    print(f"\nAEDAT 2.0 DVS128 decode — {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, numpy {np.__version__}, Python {platform.python_version()}\n")
    print("| decoder | events | time (s) | M events/s |")
    print("|---|---:|---:|---:|")
    for name, m, t in rows:
        print(f"| {name} | {m:,} | {t:.3f} | {m / t / 1e6:.1f} |")
    print(f"\nspeed-up of the vectorised decoder over the loop: {t_loop * n / args.loop_events / t_into:.0f}x "
          f"(steady state), {t_loop * n / args.loop_events / t_vec:.0f}x (fresh array)")

    if args.big_gb > 0:
        del ev, buf, got
        n_big = int(args.big_gb * 1e9 / 8)
        fd, big = tempfile.mkstemp(suffix=".aedat", dir=args.dir)
        os.close(fd)
        try:
            t0 = time.perf_counter()
            with _aedat2.Aedat2Writer(big) as w:
                block = 4_000_000
                t_next = 0
                for s in range(0, n_big, block):
                    part = synthetic(min(block, n_big - s), seed=s, t0=t_next)
                    t_next = int(part["t"][-1])
                    w.write(part)
            t_write = time.perf_counter() - t0
            size = os.path.getsize(big)
            out = subprocess.run([sys.executable, "-c", _CHILD, big], capture_output=True, text=True, check=True)
            m, windows, dt, hwm_kb = out.stdout.split()
            print(f"\nMemory: iter_windows(…, 2000) over a {size / 1e9:.2f} GB AEDAT 2.0 file ({int(m):,} events, "
                  f"written in {t_write:.1f} s)\n")
            print("| file size | events | windows | time (s) | M events/s | peak RSS (VmHWM) |")
            print("|---:|---:|---:|---:|---:|---:|")
            print(f"| {size / 1e9:.2f} GB | {int(m):,} | {int(windows):,} | {float(dt):.1f} | "
                  f"{int(m) / float(dt) / 1e6:.1f} | {int(hwm_kb) / 1024:.0f} MB |")
            if int(m) != n_big:
                print(f"ERROR: read {m} events, wrote {n_big}")
                return 1
        finally:
            os.unlink(big)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
