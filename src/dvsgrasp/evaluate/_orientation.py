"""Table II: orientation accuracy of every registered method on the benchmark (real recordings: :mod:`._real`).

For every recording of the benchmark (``manifest.jsonl``: ``file``, ``class``, ``axis_deg``...), the events are
cut into windows of N events (window k = events [kN, (k+1)N)), the background-activity filter runs over the
stream with its memory spanning windows (as in the pipeline), and each window's angle is compared with the
recording's ground-truth axis. An estimate is correct when its circular error (mod 180°) is at most the
tolerance (the paper: ±10°). A window without an angle (NaN: empty after the filter, one pixel) counts as wrong.

Written into the report folder by :func:`evaluate_orientation`:

- ``table_ii.md`` / ``table_ii.csv``: per class and overall, every method of
  :data:`dvsgrasp.orientation.METHODS` side by side, with the paper's numbers; ``table_ii.png``: the bar chart;
- ``orientation_tolerance.csv`` / ``.png``: accuracy versus tolerance, 1°..20°;
- ``orientation_window_size.csv`` / ``.png``: accuracy versus events per window (500, 1000, 2000, 4000);
- ``orientation_noise.md`` / ``.csv``: with and without the background-activity filter;
- ``orientation_ablation.md`` / ``.csv`` (when asked): PRST+NDIST from the paper as written to the defaults;
- ``orientation_windows.csv``: every window's estimate and error; ``orientation_results.json``: every number.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..windows import DEFAULT_WINDOW
from ._tables import _md_table, _pct, _write_csv

__all__ = [
    "OrientationConfig",
    "PAPER_TABLE_II",
    "orientation_records",
    "accuracy_by_class",
    "orientation_table",
    "evaluate_orientation",
    "orientation_report_section",
    "RECORD_DTYPE",
    "ABLATION",
]

#: The paper's Table II (percent within ±10°): class -> (PRST+NDIST, PCA).
PAPER_TABLE_II: dict[str, tuple[float, float]] = {
    "bottle": (97.80, 94.57),
    "can": (95.30, 99.79),
    "container_tube": (100.00, 100.00),
    "drinking_glass": (100.00, 81.48),
    "jar": (77.20, 67.93),
    "marker": (100.00, 100.00),
    "mobile_phone": (100.00, 74.01),
    "computer_mouse": (80.60, 35.48),
    "pen": (100.00, 100.00),
    "wallet": (96.60, 47.13),
    "comb": (100.00, 100.00),
    "fork": (100.00, 100.00),
    "table_tennis_bat": (96.00, 94.67),
    "pan": (98.50, 100.00),
    "spoon": (100.00, 100.00),
    "toy_car": (89.50, 86.32),
    "remote_controller": (100.00, 95.85),
    "scissors": (100.00, 100.00),
    "thumb_drive": (93.50, 93.50),
    "umbrella": (100.00, 100.00),
}
#: The paper's overall numbers.
PAPER_OVERALL = (96.25, 88.54)

def method_label(m: str) -> str:
    """The name a table gives method ``m`` (its registry label)."""
    from ..orientation import METHODS

    return METHODS[m].label if m in METHODS else m


def _methods() -> tuple[str, ...]:
    from ..orientation import METHODS

    return tuple(METHODS)


#: The method variants of the ablation: from the paper as written to the shipped defaults (PRST+NDIST only).
ABLATION: dict[str, dict[str, Any]] = {
    "paper: S over the frame, all maxima, edge 0.5, 5° grid": dict(margin=0, min_symmetry=0.0, edge_threshold=0.5, refine=False),
    "+ I_s extended beyond the frame (S over a disc)": dict(min_symmetry=0.0, edge_threshold=0.5, refine=False),
    "+ edge threshold 0.65": dict(min_symmetry=0.0, refine=False),
    "+ only strong symmetry axes compete on W_D": dict(refine=False),
    "+ sub-grid refinement (the default)": dict(),
}

#: One row per (window, method, configuration).
RECORD_DTYPE = np.dtype(
    [
        ("file", "U160"),
        ("class", "U32"),
        ("split", "U16"),
        ("n_events", "i4"),
        ("noise_dt_us", "i8"),
        ("window", "i4"),
        ("method", "U32"),
        ("truth_deg", "f8"),
        ("angle_deg", "f8"),
        ("reliable", "?"),
        ("error_deg", "f8"),
    ]
)


@dataclass(frozen=True)
class OrientationConfig:
    """One evaluation setting: events per window and the background-activity filter's support time (0 = off)."""

    n_events: int = DEFAULT_WINDOW
    noise_dt_us: int = 10_000


def _eval_file(task: tuple) -> list[tuple]:
    """Every window of one recording under every configuration and method (runs in a worker)."""
    from ..io import read_events
    from ..orientation import angle_error, estimate_orientation
    from ..windows import BackgroundActivityFilter, count_windows

    path, row, configs, methods, max_windows, params = task
    rec = read_events(path)
    truth = float(row["axis_deg"])
    out = []
    for cfg in configs:
        ba = BackgroundActivityFilter(rec.sensor_size, cfg.noise_dt_us) if cfg.noise_dt_us > 0 else None
        for k, w in count_windows(rec.events, cfg.n_events):
            if max_windows is not None and k >= max_windows:
                break
            used = ba(w) if ba is not None else w
            for m in methods:
                r = estimate_orientation(used, rec.sensor_size, method=m, noise_filter=None, **params)
                err = float(angle_error(r.angle_deg, truth)) if np.isfinite(r.angle_deg) else 90.0
                out.append((row["file"], row["class"], row.get("split", ""), cfg.n_events, cfg.noise_dt_us, k, m,
                            truth, r.angle_deg, r.reliable, err))
    return out


def orientation_records(
    dataset_dir: str | os.PathLike[str],
    configs: Sequence[OrientationConfig] = (OrientationConfig(),),
    methods: Sequence[str] | None = None,
    *,
    workers: int = 1,
    max_windows: int | None = None,
    classes: Sequence[str] | None = None,
    rows: Sequence[dict[str, Any]] | None = None,
    progress: bool = False,
    scheduler: str = "processes",
    **params: Any,
) -> np.ndarray:
    """Run the estimators over every window of every benchmark recording.

    Parameters
    ----------
    dataset_dir : path
        A benchmark folder with ``manifest.jsonl``.
    configs : sequence of OrientationConfig
        Window sizes and noise filters to run (each recording is read once for all of them).
    methods : sequence of str, optional
        Estimators (names in :data:`dvsgrasp.orientation.METHODS`; default all of them).
    workers : int
        Processes (the machine is shared: 1 by default).
    scheduler : str
        Where the per-recording tasks run (:func:`dvsgrasp.executor.map_tasks`: ``"processes"``, ``"dask"`` or
        ``"tcp://HOST:PORT"``); the records are the same, in the manifest's order.
    max_windows : int, optional
        At most this many windows per recording and configuration (the first ones).
    classes : sequence of str, optional
        Only these classes.
    rows : sequence of dict, optional
        Only these manifest rows (a shard; :func:`dvsgrasp.simulate.read_manifest`). Records of disjoint shards,
        concatenated, are the records of their union: every table is computed from them alone.
    **params
        Passed to :func:`dvsgrasp.estimate_orientation`.

    Returns
    -------
    ndarray of :data:`RECORD_DTYPE`

    Raises
    ------
    FileNotFoundError
        No ``manifest.jsonl`` (the benchmark is missing or not finished).
    """
    from ..simulate import read_manifest

    root = Path(dataset_dir)
    rows = read_manifest(root) if rows is None else list(rows)
    if classes is not None:
        rows = [r for r in rows if r["class"] in set(classes)]
    methods = tuple(methods) if methods is not None else _methods()
    tasks = [(str(root / r["file"]), r, tuple(configs), methods, max_windows, params) for r in rows]
    results: list[tuple] = []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(tasks), desc="orientation", unit="rec")
    from ..executor import map_tasks

    for part in map_tasks(_eval_file, tasks, scheduler, workers):
        results.extend(part)
        if bar is not None:
            bar.update()
    if bar is not None:
        bar.close()
    return np.array(results, dtype=RECORD_DTYPE) if results else np.zeros(0, dtype=RECORD_DTYPE)


def _select(records: np.ndarray, method: str, cfg: OrientationConfig | None = None) -> np.ndarray:
    m = records["method"] == method
    if cfg is not None:
        m &= (records["n_events"] == cfg.n_events) & (records["noise_dt_us"] == cfg.noise_dt_us)
    return records[m]


def accuracy_by_class(records: np.ndarray, tolerance_deg: float = 10.0) -> dict[str, float]:
    """Share of windows within ``tolerance_deg`` per class, plus ``"_overall"`` (pooled over windows) and
    ``"_class_mean"`` (mean of the classes, as a per-class table's average)."""
    out: dict[str, float] = {}
    ok = records["error_deg"] <= tolerance_deg
    for c in sorted(set(records["class"].tolist())):
        sel = records["class"] == c
        out[c] = float(ok[sel].mean())
    out["_overall"] = float(ok.mean()) if len(ok) else float("nan")
    per = [v for k, v in out.items() if not k.startswith("_")]
    out["_class_mean"] = float(np.mean(per)) if per else float("nan")
    return out


def orientation_table(
    records_or_dir: Any,
    tolerance_deg: float = 10.0,
    config: OrientationConfig | None = None,
    **kwargs: Any,
) -> list[dict[str, Any]]:
    """Table II rows: ``class, n_windows``, one fraction per method in the records (keyed by its name), and
    ``paper_prst, paper_pca`` (the paper's percentages).

    ``records_or_dir`` is the output of :func:`orientation_records` or a benchmark folder (then run with
    ``kwargs``). The last two rows are ``overall`` (pooled over windows) and ``class mean``.
    """
    cfg = config or OrientationConfig()
    records = records_or_dir
    if not isinstance(records, np.ndarray):
        records = orientation_records(records_or_dir, (cfg,), **kwargs)
    present = set(records["method"].tolist())
    methods = [m for m in _methods() if m in present] + sorted(present - set(_methods()))
    acc = {m: accuracy_by_class(_select(records, m, cfg), tolerance_deg) for m in methods}
    first = _select(records, methods[0], cfg)
    classes = [c for c in PAPER_TABLE_II if c in acc[methods[0]]] + sorted(
        c for c in acc[methods[0]] if c not in PAPER_TABLE_II and not c.startswith("_")
    )
    rows = []
    for c in classes:
        rows.append({"class": c, "n_windows": int(np.count_nonzero(first["class"] == c)),
                     **{m: acc[m].get(c, float("nan")) for m in methods},
                     "paper_prst": PAPER_TABLE_II.get(c, (float("nan"),) * 2)[0],
                     "paper_pca": PAPER_TABLE_II.get(c, (float("nan"),) * 2)[1]})
    rows.append({"class": "overall", "n_windows": len(first), **{m: acc[m]["_overall"] for m in methods},
                 "paper_prst": PAPER_OVERALL[0], "paper_pca": PAPER_OVERALL[1]})
    rows.append({"class": "class mean", "n_windows": len(first), **{m: acc[m]["_class_mean"] for m in methods},
                 "paper_prst": float(np.mean([v[0] for v in PAPER_TABLE_II.values()])),
                 "paper_pca": float(np.mean([v[1] for v in PAPER_TABLE_II.values()]))})
    return rows


_COLORS = {"combined": "#1e8449", "prst": "#c0392b", "paper": "#e59866", "pca": "#2e6fbf"}


def _bar_chart(path: Path, rows: list[dict[str, Any]], title: str) -> None:
    from matplotlib.figure import Figure

    classes = [r for r in rows if r["class"] not in ("class mean",)]
    methods = [m for m in _methods() if m in classes[0]]
    x = np.arange(len(classes))
    wbar = 0.8 / len(methods)
    fig = Figure(figsize=(14, 4.8))
    ax = fig.subplots()
    for i, m in enumerate(methods):
        off = (i - (len(methods) - 1) / 2) * wbar
        ax.bar(x + off, [100 * r[m] for r in classes], wbar, label=method_label(m), color=_COLORS.get(m))
        if m in ("paper", "pca"):  # the paper's own numbers beside its methods as we run them
            ax.scatter(x + off, [r["paper_prst" if m == "paper" else "paper_pca"] for r in classes], marker="_", s=120,
                       color="black", label="the paper's number" if m == "paper" else None, zorder=3)
    ax.set_xticks(x)
    ax.set_xticklabels([r["class"].replace("_", " ") for r in classes], rotation=45, ha="right")
    ax.set_ylabel("windows within ±10° (%)")
    ax.set_ylim(0, 105)
    ax.set_title(title)
    ax.legend(loc="lower left", ncol=3)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _line_chart(path: Path, xs: Sequence[float], series: dict[str, Sequence[float]], xlabel: str, title: str,
                log_x: bool = False, hline: float | None = None) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(6.4, 4.2))
    ax = fig.subplots()
    for m, ys in series.items():
        ax.plot(xs, [100 * y for y in ys], marker="o", label=method_label(m), color=_COLORS.get(m))
    if hline is not None:
        ax.axvline(hline, color="gray", ls="--", lw=1)
    if log_x:
        ax.set_xscale("log")
        ax.set_xticks(list(xs))
        ax.set_xticklabels([str(int(v)) for v in xs])
    ax.set_xlabel(xlabel)
    ax.set_ylabel("windows within tolerance (%)")
    ax.set_ylim(0, 102)
    ax.grid(alpha=0.3)
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def evaluate_orientation(
    dataset_dir: str | os.PathLike[str],
    report_dir: str | os.PathLike[str],
    *,
    window_sizes: Sequence[int] = (500, 1000, 2000, 4000),
    tolerances: Sequence[float] = tuple(range(1, 21)),
    noise_dt_us: int | None = None,
    noise_ablation: bool = True,
    noise_variants: Sequence[int] = (0, 3_000, 10_000, 30_000),
    ablation: dict[str, dict[str, Any]] | None = None,
    workers: int = 1,
    max_windows: int | None = None,
    progress: bool = True,
    scheduler: str = "processes",
    **params: Any,
) -> dict[str, Any]:
    """Table II, the tolerance and window-size curves and the noise ablation; written into ``report_dir``.

    The main setting is 2000 events per window with the background-activity filter at ``noise_dt_us``
    (default :data:`dvsgrasp.windows.DEFAULT_BA_DT_US`); the noise ablation repeats it with each support time
    of ``noise_variants`` (0 = no filter). Returns every number (also saved as ``orientation_results.json``).
    """
    from ..windows import DEFAULT_BA_DT_US

    dt = DEFAULT_BA_DT_US if noise_dt_us is None else int(noise_dt_us)
    main = OrientationConfig(DEFAULT_WINDOW, dt)
    configs = [main] + [OrientationConfig(n, dt) for n in window_sizes if n != DEFAULT_WINDOW]
    if noise_ablation:
        configs += [OrientationConfig(DEFAULT_WINDOW, int(v)) for v in noise_variants if int(v) != dt]
    records = orientation_records(dataset_dir, configs, workers=workers, max_windows=max_windows,
                                  progress=progress, scheduler=scheduler, **params)
    if len(records) == 0:
        raise FileNotFoundError(f"{dataset_dir}: the manifest lists no recordings")
    ablation_records = {
        name: (variant, orientation_records(dataset_dir, (main,), ("prst",), workers=workers, max_windows=max_windows,
                                            progress=progress, scheduler=scheduler, **{**params, **variant}))
        for name, variant in (ablation or {}).items()}
    return write_orientation_report(records, report_dir, noise_dt_us=dt, window_sizes=window_sizes,
                                    tolerances=tolerances, ablation_records=ablation_records,
                                    dataset=str(dataset_dir), params=params)


def write_orientation_report(
    records: np.ndarray,
    report_dir: str | os.PathLike[str],
    *,
    noise_dt_us: int | None = None,
    window_sizes: Sequence[int] | None = None,
    tolerances: Sequence[float] = tuple(range(1, 21)),
    ablation_records: dict[str, tuple[dict[str, Any], np.ndarray]] | None = None,
    dataset: str = "",
    params: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """Every file of :func:`evaluate_orientation` from records alone (:func:`orientation_records`; shards
    concatenated with ``np.concatenate``): Table II, the tolerance and window-size curves, the noise ablation for
    the support times the records hold, and ``ablation_records`` (name → (options, records)); ``window_sizes``
    by default those the records hold. Returns the
    numbers (also ``orientation_results.json``); the same whatever order the records come in."""
    from ..windows import DEFAULT_BA_DT_US

    dt = DEFAULT_BA_DT_US if noise_dt_us is None else int(noise_dt_us)
    params = dict(params or {})
    out = Path(report_dir)
    out.mkdir(parents=True, exist_ok=True)
    main = OrientationConfig(DEFAULT_WINDOW, dt)
    # one order of the records, whatever order the shards came in
    records = records[np.lexsort((records["method"], records["window"], records["noise_dt_us"], records["n_events"],
                                  records["file"]))]
    configs = sorted({OrientationConfig(int(n), int(d)) for n, d in zip(records["n_events"], records["noise_dt_us"])},
                     key=lambda c: (c.n_events, c.noise_dt_us))
    methods = [m for m in _methods() if m in set(records["method"].tolist())]
    rows = orientation_table(records, 10.0, main)
    header = ["Object class", "windows", *(f"{method_label(m)} (%)" for m in methods), "paper PRST+NDIST (%)",
              "paper PCA (%)"]
    table = [[r["class"].replace("_", " "), r["n_windows"], *(_pct(r[m]) for m in methods),
              f"{r['paper_prst']:.2f}", f"{r['paper_pca']:.2f}"] for r in rows]
    (out / "table_ii.md").write_text(
        f"# Table II: orientation estimates within ±10° ({DEFAULT_WINDOW} events per window)\n\n" + _md_table(header, table)
        + "\nOverall: pooled over all windows; class mean: the mean of the per-class numbers.\n"
    )
    _write_csv(out / "table_ii.csv", ["class", "n_windows", *methods, "paper_prst", "paper_pca"],
               [[r["class"], r["n_windows"], *(f"{r[m]:.6f}" for m in methods), r["paper_prst"], r["paper_pca"]]
                for r in rows])
    _bar_chart(out / "table_ii.png", rows, f"Table II: orientation within ±10°, {DEFAULT_WINDOW} events per window")

    tol = {m: [float(np.mean(_select(records, m, main)["error_deg"] <= t)) for t in tolerances] for m in methods}
    _write_csv(out / "orientation_tolerance.csv", ["tolerance_deg", *methods],
               [[t, *(f"{tol[m][i]:.6f}" for m in methods)] for i, t in enumerate(tolerances)])
    _line_chart(out / "orientation_tolerance.png", list(tolerances), tol, "tolerance (degrees)",
                f"Accuracy versus tolerance ({DEFAULT_WINDOW} events per window)", hline=10)

    sizes = sorted({c.n_events for c in configs if c.noise_dt_us == dt} if window_sizes is None
                   else set(int(n) for n in window_sizes) | {DEFAULT_WINDOW})
    ws = {m: [float(np.mean(_select(records, m, OrientationConfig(n, dt))["error_deg"] <= 10.0)) for n in sizes]
          for m in methods}
    nwin = [int(len(_select(records, methods[0], OrientationConfig(n, dt)))) for n in sizes]
    _write_csv(out / "orientation_window_size.csv", ["n_events", "n_windows", *methods],
               [[n, k, *(f"{ws[m][i]:.6f}" for m in methods)] for i, (n, k) in enumerate(zip(sizes, nwin))])
    _line_chart(out / "orientation_window_size.png", sizes, ws, "events per window",
                "Accuracy within ±10° versus window size", log_x=True)

    noise: dict[str, Any] = {}
    noise_configs = [c for c in configs if c.n_events == DEFAULT_WINDOW]
    if len(noise_configs) > 1:
        for cfg in noise_configs:
            key = f"dt={cfg.noise_dt_us}" if cfg.noise_dt_us else "off"
            noise[key] = {m: accuracy_by_class(_select(records, m, cfg))["_overall"] for m in methods}
        (out / "orientation_noise.md").write_text(
            f"# Background-activity filter: support times and none ({DEFAULT_WINDOW} events per window, ±10°)\n\n"
            "Each support time is the shortest: a window slower than ten times it gets a tenth of its span, at most "
            "100 ms (`dvsgrasp.windows.BackgroundActivityFilter`).\n\n"
            + _md_table(["filter", *(f"{method_label(m)} (%)" for m in methods)],
                        [[k, *(_pct(v[m]) for m in methods)] for k, v in noise.items()])
        )
        _write_csv(out / "orientation_noise.csv", ["filter", *methods],
                   [[k, *(f"{v[m]:.6f}" for m in methods)] for k, v in noise.items()])

    abl: dict[str, Any] = {}
    if ablation_records:
        for name, (variant, r) in ablation_records.items():
            a = accuracy_by_class(r)
            abl[name] = {"params": variant, "overall": a["_overall"], "class_mean": a["_class_mean"],
                         "worst": sorted((v, k) for k, v in a.items() if not k.startswith("_"))[:3]}
        (out / "orientation_ablation.md").write_text(
            f"# PRST+NDIST from the paper as written to the defaults ({DEFAULT_WINDOW} events per window, ±10°)\n\n"
            + _md_table(["variant", "overall (%)", "class mean (%)", "weakest classes (%)"],
                        [[k, _pct(v["overall"]), _pct(v["class_mean"]),
                          ", ".join(f"{c.replace('_', ' ')} {_pct(x)}" for x, c in v["worst"])] for k, v in abl.items()])
        )
        _write_csv(out / "orientation_ablation.csv", ["variant", "params", "overall", "class_mean"],
                   [[k, json.dumps(v["params"]), f"{v['overall']:.6f}", f"{v['class_mean']:.6f}"] for k, v in abl.items()])

    _write_csv(out / "orientation_windows.csv", list(RECORD_DTYPE.names),
               records.tolist())
    results = {
        "dataset": dataset,
        "noise_dt_us": dt,
        "params": {k: v for k, v in params.items()},
        "table_ii": rows,
        "tolerance": {"tolerance_deg": list(tolerances), **tol},
        "window_size": {"n_events": sizes, "n_windows": nwin, **ws},
        "noise": noise,
        "ablation": abl,
        "methods": methods,
        "median_error_deg": {m: float(np.median(_select(records, m, main)["error_deg"])) for m in methods},
        "unreliable": {m: float(np.mean(~_select(records, m, main)["reliable"])) for m in methods},
    }
    (out / "orientation_results.json").write_text(json.dumps(results, indent=1, default=float))
    return results


def orientation_report_section(results: dict[str, Any]) -> Any:
    """The report page's Table II section (:class:`dvsgrasp.evaluate._report.ReportSection`)."""
    from ._report import ReportSection

    overall = next(r for r in results["table_ii"] if r["class"] == "overall")
    paras = [
        "Each benchmark recording is cut into windows of 2000 events; "
        + (f"the background-activity filter runs over the stream (support time {results['noise_dt_us']} µs, or a tenth "
           "of a slower window's span, at most 100 ms). " if results["noise_dt_us"] else "no noise filter. ")
        + "An estimate is correct when its circular error (mod 180°) to the recording's ground-truth axis is at most 10°.",
        "**Overall: " + ", ".join(f"{method_label(m)} {_pct(overall[m])} %" for m in results.get("methods", ("prst", "pca")))
        + f"** (the paper reports {PAPER_OVERALL[0]} % for PRST+NDIST and {PAPER_OVERALL[1]} % for PCA).",
    ]
    figures = [("table_ii.png", "Per-class accuracy within ±10°; black ticks: the paper."),
               ("orientation_tolerance.png", "Accuracy versus tolerance."),
               ("orientation_window_size.png", "Accuracy within ±10° versus events per window.")]
    md = ["table_ii.md"] + (["orientation_noise.md"] if results.get("noise") else []) + (
        ["orientation_ablation.md"] if results.get("ablation") else [])
    return ReportSection(title="Table II: orientation estimation", paragraphs=paras, markdown=md, figures=figures,
                         downloads=["table_ii.csv", "orientation_tolerance.csv", "orientation_window_size.csv",
                                    "orientation_windows.csv", "orientation_results.json"])
