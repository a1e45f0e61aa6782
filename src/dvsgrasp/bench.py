"""``dvsgrasp bench``: latency per window, per stage and end to end, against a straightforward reference.

Each 2000-event window goes through the pipeline's stages, timed one by one on one core:

============== ============================================================================================
``ba_filter``   the streaming background-activity filter (its compiled loop where it was built, else vectorised)
``select``      :func:`dvsgrasp.select.select_object`: is one object in view, and which events are it
``orientation`` :func:`dvsgrasp.estimate_orientation` of the object's events with the default method (``combined``:
                object selection, PRST+NDIST: ROI → I_s → S(θ) → candidates → W_D, the candidates' extents);
                beside it ``orientation_<method>`` for every other registered method (``prst``, ``paper``, ``pca``)
``grasp_input`` the back-rotated 64 × 64 input of the object's events
``grasp_model`` the three heads through onnxruntime (one thread)
``total``       :meth:`dvsgrasp.Pipeline.feed` of the window: all of the above plus fusion
============== ============================================================================================

the time to command per set (the event time from a recording's first event to the pipeline's command: what a
command waits for, as opposed to what it computes), the start-up time (a new process's ``import dvsgrasp`` and
loading the shipped model, and until its first window's decision), and, in the same run, the
straightforward reference: a per-event loop for the filter (as jAER's Java
does, here in Python) and the orientation written the plain way (scipy reflecting the image once per axis,
:func:`dvsgrasp.orientation._reference.straightforward_prst`), followed by the same grasp stages.

Windows come from simulated recordings (a few classes of the benchmark's simulator) and from the real DVS128
pen recordings when they are found.
"""

from __future__ import annotations

import json
import os
import platform
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from . import _accel
from .events import Recording

__all__ = ["bench_windows", "run_bench", "ba_filter_loop", "time_per_item", "time_to_command_ms", "startup_seconds",
           "STAGES"]

STAGES = ("ba_filter", "select", "orientation", "grasp_input", "grasp_model", "total")
REFERENCE_STAGES = ("ba_filter_loop", "orientation_straightforward", "total_reference")

_BENCH_CLASSES = ("pen", "can", "scissors", "wallet", "fork", "computer_mouse")


def ba_filter_loop(events: np.ndarray, last: np.ndarray, dt_us: int) -> np.ndarray:
    """The background-activity filter as one writes it first: a Python loop over events.

    ``last`` is the (height + 2, width + 2) map of each pixel's latest neighbour time (updated in place).
    """
    keep = np.zeros(len(events), dtype=bool)
    for i, (t, x, y, _) in enumerate(events.tolist()):
        keep[i] = t - last[y + 1, x + 1] <= dt_us
        cell = last[y : y + 3, x : x + 3]
        centre = last[y + 1, x + 1]
        cell[...] = t
        last[y + 1, x + 1] = centre  # a pixel does not support itself
    return keep


@dataclass(frozen=True)
class BenchWindows:
    label: str
    sensor_size: tuple[int, int]
    raw: list[np.ndarray]
    recordings: tuple[np.ndarray, ...] = ()  # the whole recordings the windows come from (time to command)


def bench_windows(real: Sequence[Path] = (), n_events: int = 2000, seed: int = 0, per_file: int = 40) -> list[BenchWindows]:
    """Windows to time: simulated ones, then those of each real recording (at most ``per_file`` each)."""
    from .io import read_events
    from .simulate import simulate_recording
    from .windows import count_windows

    sets = []
    raw = []
    recs = []
    for k, name in enumerate(_BENCH_CLASSES):
        rec = simulate_recording(name, 0, "front", -60.0 + 25.0 * k, seed=seed, min_events=4 * n_events)
        raw += [w for _, w in count_windows(rec.events, n_events)]
        recs.append(rec.events)
    sets.append(BenchWindows(f"synthetic ({len(_BENCH_CLASSES)} classes)", (128, 128), raw, tuple(recs)))
    for path in real:
        rec: Recording = read_events(path)
        ws = [w for _, w in count_windows(rec.events, n_events)]
        step = max(1, len(ws) // per_file)
        sets.append(BenchWindows(f"real {Path(path).name}", rec.sensor_size, ws[::step][:per_file], (rec.events,)))
    return sets


def time_to_command_ms(ws: BenchWindows, model: Any, config: Any = None) -> list[float | None]:
    """Per recording of ``ws``: the event time (ms) from its first event to the pipeline's command (None: none)."""
    from .pipeline import Pipeline

    out: list[float | None] = []
    for ev in ws.recordings:
        pipe = Pipeline(ws.sensor_size, config, model=model)
        pipe.feed(ev)
        d = pipe.finish()
        out.append((int(d.t_us) - int(ev["t"][0])) / 1e3 if d.issued and len(ev) else None)
    return out


def time_per_item(fn: Callable[[Any], Any], items: Sequence[Any], repeat: int) -> np.ndarray:
    """Milliseconds of ``fn(item)`` for every item, ``repeat`` passes, after two warm-up calls."""
    for it in items[:2]:
        fn(it)  # warm caches and lazy imports
    out = []
    for _ in range(repeat):
        for it in items:
            t0 = time.perf_counter()
            fn(it)
            out.append(time.perf_counter() - t0)
    return np.asarray(out) * 1e3


def _stage_times(ws: BenchWindows, model: Any, repeat: int, reference: bool) -> dict[str, np.ndarray]:
    from .chain import WindowChain
    from .orientation import DEFAULT_METHOD, METHODS, estimate_orientation
    from .orientation._reference import straightforward_prst
    from .pipeline import Pipeline, PipelineConfig
    from .select import select_object
    from .windows import BackgroundActivityFilter

    size = ws.sensor_size
    chain = WindowChain(size, input_kwargs=getattr(model, "input_kwargs", {}))
    results = [chain(w) for w in ws.raw]  # the pipeline's stages, once, for the inputs of the later ones
    used = [r.used for r in results]
    objects = [r.events for r in results]
    angles = [r.orientation.angle_deg if r.orientation is not None else 0.0 for r in results]
    angles = [a if np.isfinite(a) else 0.0 for a in angles]
    inputs = [chain.grasp_input(w, a)[None] for w, a in zip(objects, angles)]
    ba = BackgroundActivityFilter(size)
    ba_t = BackgroundActivityFilter(size)
    pipe = Pipeline(size, PipelineConfig(), model=model)
    # the pipeline drops events older than those it has seen: shift each window after the last
    shift = {"t": 0}

    def feed(w: np.ndarray) -> None:
        w = w.copy()
        w["t"] += shift["t"] - int(w["t"][0])
        shift["t"] = int(w["t"][-1]) + 1
        pipe.feed(w)

    times = {
        "ba_filter": time_per_item(ba_t.mask, ws.raw, repeat),
        "select": time_per_item(lambda w: select_object(w, size), used, repeat),
        # the object's events, selected once as the chain does (select=False: combined would select them again)
        "orientation": time_per_item(lambda w: estimate_orientation(w, size, noise_filter=None, select=False), objects,
                                     repeat),
        "grasp_input": time_per_item(lambda i: chain.grasp_input(objects[i], angles[i]), range(len(used)), repeat),
        "grasp_model": time_per_item(model.predict, inputs, repeat),
        "total": time_per_item(feed, ws.raw, repeat),
    }
    for m in METHODS:  # the other estimators, for comparison (not in the pipeline)
        if m != DEFAULT_METHOD:
            times[f"orientation_{m}"] = time_per_item(
                lambda w, m=m: estimate_orientation(w, size, method=m, noise_filter=None, select=False), objects, repeat)
    if reference:
        last = np.full((size[1] + 2, size[0] + 2), np.iinfo(np.int64).min // 2, dtype=np.int64)
        sub = ws.raw[: max(3, len(ws.raw) // 4)]
        times["ba_filter_loop"] = time_per_item(lambda w: ba_filter_loop(w, last, ba.support_us(w)), sub, 1)
        sub_used = used[: len(sub)]
        times["orientation_straightforward"] = time_per_item(straightforward_prst, sub_used, 1)
        # the reference chain: loop filter, plain orientation, then the same grasp stages
        times["total_reference"] = (times["ba_filter_loop"] + times["orientation_straightforward"]
                                    + np.median(times["grasp_input"]) + np.median(times["grasp_model"]))
    return times


def run_bench(
    out_dir: str | os.PathLike[str],
    real: Sequence[Path] = (),
    model: Any = None,
    repeat: int = 3,
    reference: bool = True,
    echo: Callable[[str], None] = print,
) -> dict[str, Any]:
    """Time every stage on one core; write ``bench.md``, ``bench.json`` and ``bench.png`` into ``out_dir`` and append
    a line to ``bench_history.jsonl``. The process's CPU affinity is restored afterwards."""
    from .grasp import load_model

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cores = os.sched_getaffinity(0) if hasattr(os, "sched_setaffinity") else None
    if cores is not None:
        os.sched_setaffinity(0, {sorted(cores)[-1]})  # one core, for the timing; given back at the end
    try:
        return _run_bench(out, real, model or load_model(), repeat, reference, echo)
    finally:
        if cores is not None:
            os.sched_setaffinity(0, cores)


def _run_bench(out: Path, real: Sequence[Path], model: Any, repeat: int, reference: bool,
               echo: Callable[[str], None]) -> dict[str, Any]:
    from threadpoolctl import threadpool_limits

    result: dict[str, Any] = {
        "machine": f"{platform.machine()} {platform.processor() or ''} ({os.cpu_count()} cores), "
                   f"{platform.python_implementation()} {platform.python_version()}, one core used".replace("  ", " "),
        "load_average_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        # the hot loops' implementation: the optional compiled ones, or numpy's (dvsgrasp._accel)
        "loops": _accel.name(),
        "sets": {},
    }
    result["startup_s"] = startup_seconds()
    result["first_window_s"] = startup_seconds(first_window=True)
    with threadpool_limits(1):
        for ws in bench_windows(real):
            echo(f"timing {len(ws.raw)} windows: {ws.label} ...")
            times = _stage_times(ws, model, repeat, reference)
            med_total = float(np.median(times["total"]))
            ttc = time_to_command_ms(ws, model)
            got = [t for t in ttc if t is not None]
            result["sets"][ws.label] = {
                "windows": len(ws.raw),
                "stages": {k: {"median_ms": float(np.median(v)), "p99_ms": float(np.percentile(v, 99)), "n": int(len(v))}
                           for k, v in times.items()},
                "windows_per_s": 1e3 / med_total,
                "events_per_s": 1e3 / med_total * float(np.mean([len(w) for w in ws.raw])),
                # event time, not compute: the events a command waits for (docs/pipeline.md)
                "time_to_command_ms": {"median": float(np.median(got)) if got else None, "per_recording": ttc},
            }
    lines = [f"Machine: {result['machine']}; 1-min load average {result['load_average_1min']:.2f} "
             f"(a busy machine inflates the numbers); hot loops: {result['loops']}.", "",
             "| windows | stage | median ms | p99 ms |", "|---|---|---:|---:|"]
    for label, r in result["sets"].items():
        for k, v in r["stages"].items():
            lines.append(f"| {label} | {k} | {v['median_ms']:.3f} | {v['p99_ms']:.3f} |")
        lines.append(f"| {label} | **throughput** | {r['windows_per_s']:.0f} windows/s | "
                     f"{r['events_per_s'] / 1e6:.2f} M events/s |")
        t = r["time_to_command_ms"]
        lines.append(f"| {label} | **time to command** (event time, median of {len(t['per_recording'])}) | "
                     + (f"{t['median']:.1f} ms | |" if t["median"] is not None else "no command | |"))
        if "total_reference" in r["stages"]:
            ratio = r["stages"]["total_reference"]["median_ms"] / r["stages"]["total"]["median_ms"]
            r["speedup_vs_reference"] = ratio
            lines.append(f"| {label} | **speed-up over the reference** | {ratio:.1f}x | |")
    lines.append(f"\nStart-up (a new process: `import dvsgrasp` and loading the shipped model), median of 3: "
                 f"{result['startup_s']:.3f} s; to the first window's decision of a new pipeline: "
                 f"{result['first_window_s']:.3f} s")
    table = "\n".join(lines) + "\n"
    (out / "bench.md").write_text(table)
    (out / "bench.json").write_text(json.dumps(result, indent=1))
    # one line per run, kept across runs, so that a regression shows
    history = {"time": time.strftime("%Y-%m-%dT%H:%M:%S%z"), "version": _version(), "machine": result["machine"],
               "load_average_1min": result["load_average_1min"], "loops": result["loops"],
               "startup_s": result["startup_s"], "first_window_s": result["first_window_s"],
               "total_median_ms": {k: v["stages"]["total"]["median_ms"] for k, v in result["sets"].items()},
               "total_p99_ms": {k: v["stages"]["total"]["p99_ms"] for k, v in result["sets"].items()},
               "time_to_command_ms": {k: v["time_to_command_ms"]["median"] for k, v in result["sets"].items()}}
    with open(out / "bench_history.jsonl", "a") as f:
        f.write(json.dumps(history) + "\n")
    _plot(result, out / "bench.png")
    echo(table)
    echo(f"wrote {out / 'bench.md'}, {out / 'bench.json'}, {out / 'bench.png'}; appended {out / 'bench_history.jsonl'}")
    return result


def _version() -> str:
    from ._version import __version__

    return __version__


def startup_seconds(runs: int = 3, first_window: bool = False) -> float:
    """Median wall time of a new Python process's ``import dvsgrasp`` plus loading the shipped model (the
    interpreter's own start not counted); with ``first_window``, until the first 2000-event window's decision of
    a new :class:`~dvsgrasp.Pipeline` (a synthetic bar): what a hand waits for after switching on."""
    import subprocess
    import sys

    code = "import time; t = time.perf_counter(); import dvsgrasp; m = dvsgrasp.load_model(); "
    if first_window:
        code += ("import numpy as np; r = np.random.default_rng(0); s = r.uniform(-30, 30, 2000); "
                 "ev = dvsgrasp.make_events(np.arange(2000) * 10, 64 + 0.3 * s + r.normal(0, 1, 2000), 64 + s, "
                 "r.integers(0, 2, 2000)); assert len(dvsgrasp.Pipeline((128, 128), model=m).feed(ev)) == 1; ")
    code += "print(time.perf_counter() - t)"
    times = [float(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                                  timeout=120).stdout) for _ in range(runs)]
    return float(np.median(times))


def _plot(result: dict[str, Any], path: Path) -> None:
    from matplotlib.figure import Figure

    sets = result["sets"]
    names = [s for s in (*STAGES, *REFERENCE_STAGES) if any(s in r["stages"] for r in sets.values())]
    names += sorted({s for r in sets.values() for s in r["stages"] if s.startswith("orientation_") and s not in names})
    fig = Figure(figsize=(10, 4.5))
    ax = fig.subplots()
    width = 0.8 / max(len(sets), 1)
    for j, (label, r) in enumerate(sets.items()):
        med = [r["stages"].get(n, {}).get("median_ms", np.nan) for n in names]
        p99 = [r["stages"].get(n, {}).get("p99_ms", np.nan) for n in names]
        xs = np.arange(len(names)) + j * width
        ax.bar(xs, med, width, label=f"{label} (median)")
        ax.errorbar(xs, med, yerr=[np.zeros(len(med)), np.subtract(p99, med)], fmt="none", ecolor="black",
                    capsize=3, lw=0.8)
    ax.axhline(0.5, color="red", ls="--", lw=1, label="goal: 0.5 ms per window end to end (median)")
    ax.set_yscale("log")
    ax.set_xticks(np.arange(len(names)) + 0.4 - width / 2, names, rotation=20)
    ax.set_ylabel("ms per 2000-event window (log; whisker = p99)")
    ax.set_title("dvsgrasp latency per window, one core — the pipeline's stages, the reference, the other estimators")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
