"""``dvsgrasp evaluate``: the paper's tables on the benchmark (one function per table), and the real recordings."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Callable

from ..errors import DvsGraspError
from ._types import add_layout_args, add_scheduler_arg, layout_kwargs, nonnegative_int, positive_int, window_size


def register(sub: Any) -> None:
    p = sub.add_parser(
        "evaluate",
        help="reproduce the paper's tables on the simulated benchmark (and the real-data figures)",
        description=(
            "Evaluate on a benchmark folder (manifest.jsonl) and write tables (Markdown + CSV), figures (PNG) "
            "and index.html into --report. Table II: orientation within ±10°, every orientation method. With --real, "
            "judge on real recordings: label files (dvsgrasp label) give every orientation method's accuracy, "
            "the grasp heads' applicable and exact-set shares and the pipeline's command per file; every recording "
            "(labelled or not) gets the label-free checks (rotation equivariance, jumps between windows)."
        ),
    )
    p.add_argument("dataset", nargs="?", metavar="DATASET_DIR", help="benchmark folder (with manifest.jsonl)")
    p.add_argument("--report", required=True, metavar="DIR", help="folder for the report (created if needed)")
    p.add_argument("--tables", nargs="+", choices=sorted(TABLES), default=["ii", "iii", "decisions"],
                   help="tables to compute (default: ii iii decisions)")
    p.add_argument("--model", metavar="MODEL_DIR", help="grasp model directory for Table III (default: the shipped model)")
    p.add_argument("--workers", type=positive_int, default=1, help="processes (default 1: the machine is shared)")
    p.add_argument("--window-sizes", nargs="+", type=window_size, default=[500, 1000, 2000, 4000], metavar="N",
                   help="events per window for the window-size curve (default 500 1000 2000 4000)")
    p.add_argument("--max-windows", type=positive_int, metavar="K", help="at most K windows per recording (default all)")
    p.add_argument("--noise-filter", type=nonnegative_int, metavar="DT_US",
                   help="background-activity filter support time in µs, the shortest: a slow window gets a tenth of its "
                        "span, at most 100 ms (default: the library's 10 ms; 0 = off)")
    p.add_argument("--no-noise-ablation", action="store_true", help="skip the with/without-filter comparison")
    p.add_argument("--ablation", action="store_true",
                   help="Table II: also run PRST+NDIST from the paper as written to the defaults, step by step")
    p.add_argument("--real", nargs="+", metavar="FILE",
                   help="label files (.json, or folders of them) and/or real recordings")
    p.add_argument("--data", metavar="DIR",
                   help="where label files find their recordings (default $DVSGRASP_REAL_DATA or ../shared/data/real)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_scheduler_arg(p)
    add_layout_args(p)
    p.set_defaults(func=cmd_evaluate)


def _table_ii(args: argparse.Namespace, report: Path) -> Any:
    """Table II, the tolerance and window-size curves, the noise ablation; returns the report section."""
    from ..evaluate import evaluate_orientation, orientation_report_section
    from ..evaluate._orientation import ABLATION

    results = evaluate_orientation(
        args.dataset,
        report,
        window_sizes=args.window_sizes,
        noise_dt_us=args.noise_filter,
        noise_ablation=not args.no_noise_ablation,
        ablation=ABLATION if getattr(args, "ablation", False) else None,
        workers=args.workers,
        scheduler=args.scheduler,
        max_windows=args.max_windows,
        progress=not args.no_progress,
    )
    from ..evaluate._orientation import method_label

    overall = next(r for r in results["table_ii"] if r["class"] == "overall")
    accs = ", ".join(f"{method_label(m)} {100 * overall[m]:.2f} %" for m in results["methods"])
    print(f"Table II: {accs} within ±10° ({overall['n_windows']} windows) -> {report / 'table_ii.md'}")
    return orientation_report_section(results)


def _real(args: argparse.Namespace, report: Path) -> Any:
    """Every orientation method, the grasp heads and the pipeline on real recordings; returns the report section."""
    from ..evaluate._real import real_report_section, real_results, write_real_report

    res = real_results(args.real, model_dir=args.model, data_dir=args.data, layout=layout_kwargs(args),
                       scheduler=args.scheduler, workers=args.workers)
    figures = write_real_report(res, report)
    for f in res["files"]:
        o = f["orientation"]
        if f.get("n_labelled"):
            acc = ", ".join(f"{m} {100 * o[m]['accuracy']:.1f} % (committed {100 * (o[m]['accuracy_committed'] or 0):.1f}, "
                            f"coverage {100 * o[m]['coverage']:.1f})" for m in o)
            print(f"{f['file']}: {f['n_labelled']} labelled windows; within ±10°: {acc}; grasp applicable "
                  f"{100 * f['grasp'].get('applicable', float('nan')):.1f} %; command: {f['command']['verdict']}")
        else:
            eq = ", ".join(f"{m} {100 * o[m]['equivariance']:.1f} %" for m in o if o[m]["equivariance"] is not None)
            print(f"{f['file']}: {f['n_windows']} windows, no labels; equivariance {eq or '--'}; "
                  f"command: {f['command']['verdict']}")
    for m, o in res["overall"]["orientation"].items():
        if "accuracy" in o:
            print(f"overall {m}: {100 * o['accuracy']:.2f} % of {o['n_labelled']} labelled windows within ±10° "
                  f"(coverage {100 * o['coverage']:.1f} %); equivariance {100 * (o['equivariance'] or 0):.1f} %")
    return real_report_section(res, figures)


def _table_iii(args: argparse.Namespace, report: Path) -> Any:
    """Table III (CNN3 vs k-NN vs always-tripod, seen / unseen), set metrics, calibration; returns the section."""
    from ..evaluate import evaluate_grasp, grasp_report_section

    res = evaluate_grasp(args.dataset, report, model_dir=args.model, progress=not args.no_progress,
                         scheduler=args.scheduler, workers=args.workers)
    m = res["metrics"]
    print(f"Table III (paper's rule): CNN3 seen {100 * m['seen']['CNN3']['paper_rule']:.2f} %, unseen "
          f"{100 * m['unseen']['CNN3']['paper_rule']:.2f} %; k-NN (k=2) {100 * m['seen']['k-NN (k=2)']['paper_rule']:.2f} / "
          f"{100 * m['unseen']['k-NN (k=2)']['paper_rule']:.2f} %; exact set CNN3 {100 * m['seen']['CNN3']['exact_set']:.2f} / "
          f"{100 * m['unseen']['CNN3']['exact_set']:.2f} %; CNN3 with the Table I rule "
          f"{100 * m['seen']['CNN3, Table I rule']['paper_rule']:.2f} / {100 * m['unseen']['CNN3, Table I rule']['paper_rule']:.2f} % "
          f"-> {report / 'table_iii.md'}")
    for w in res["warnings"]:
        print(f"dvsgrasp: warning: {w}")
    return grasp_report_section(res)


def _decisions(args: argparse.Namespace, report: Path) -> Any:
    """The pipeline's abstention trade-off (commands issued vs wrong commands); returns the section."""
    from ..evaluate import decisions_report_section, evaluate_decisions

    res = evaluate_decisions(args.dataset, report, model_dir=args.model, progress=not args.no_progress,
                             scheduler=args.scheduler, workers=args.workers)
    for split, r in res["at_defaults"].items():
        print(f"decisions ({split}, defaults): {100 * r['issued_rate']:.1f} % of {r['approaches']} approaches got a "
              f"command, {100 * r['wrong_rate']:.2f} % of those wrong -> {report / 'decisions.md'}")
    return decisions_report_section(res)


def _selection(args: argparse.Namespace, report: Path) -> Any:
    """The object selection against the truth of a scene benchmark; returns the section."""
    from ..evaluate import selection_report_section, selection_results, write_selection_report

    res = selection_results(args.dataset, scheduler=args.scheduler, workers=args.workers)
    if "all" not in res["table"]:
        raise DvsGraspError(f"{args.dataset}: no scene recordings (build one with dvsgrasp synth --scene cluttered)")
    write_selection_report(res, report)
    a, b = res["table"]["all"]["selection"], res["table"]["all"]["all events"]
    print(f"selection ({a['windows']} scene windows): target events kept {100 * a['target_kept']:.2f} %, precision "
          f"{100 * a['precision']:.2f} % (all events: {100 * b['precision']:.2f} %), box IoU {100 * a['box_iou']:.2f} % "
          f"({100 * b['box_iou']:.2f} %) -> {report / 'selection.md'}")
    return selection_report_section(res)


#: One function per table: name -> function(args, report_dir) returning a ReportSection.
TABLES: dict[str, Callable[[argparse.Namespace, Path], Any]] = {
    "ii": _table_ii,
    "iii": _table_iii,
    "decisions": _decisions,
    "selection": _selection,
}


def cmd_evaluate(args: argparse.Namespace) -> int:
    from ..evaluate import write_index

    if args.dataset is None and not args.real:
        raise DvsGraspError("give a benchmark folder (DATASET_DIR), --real FILE..., or both")
    report = Path(args.report)
    report.mkdir(parents=True, exist_ok=True)
    sections = []
    if args.model is not None and {"iii", "decisions"} & set(args.tables):
        from ..grasp import load_model

        load_model(args.model)  # a bad model directory fails now, not after Table II
    if args.dataset is not None:
        if not (Path(args.dataset) / "manifest.jsonl").is_file():
            raise DvsGraspError(f"{args.dataset}: no manifest.jsonl (the benchmark is missing or not finished)")
        for name in args.tables:
            sections.append(TABLES[name](args, report))
    if args.real:
        sections.append(_real(args, report))
    index = write_index(report, sections)
    print(f"report: {index}")
    return 0
