"""Table III: grasp-type detection of the CNNs against k-NN and the constant baseline, seen and unseen.

The model directory says how it was trained (its ``split.protocol`` and the dataset manifest hash);
the evaluation rebuilds the same split on the benchmark's cached inputs, so the seen test column
holds only recordings training never saw. Written into the report folder:

- ``table_iii.md`` / ``table_iii.csv``: the paper's rule (arg-max grasp ∈ assigned set) — CNN3,
  k-NN (k = 2), always-tripod, and the paper's own numbers;
- ``grasp_sets.md`` / ``grasp_sets.csv``: exact-set accuracy, per-head accuracy and balanced
  accuracy, ECE, for every classifier on both columns;
- ``grasp_knn_k.csv`` (and a section of ``grasp_sets.md``): k = 1..7;
- ``grasp_per_class.csv``: per class, both metrics, CNN3 and k-NN;
- ``grasp_confusion.png``: class × decided grasp, assigned grasps outlined;
- ``grasp_calibration.png``: reliability diagrams and ECE;
- ``grasp_results.json``: every number above.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..windows import DEFAULT_WINDOW
from ..grasp._dataset import GraspData, load_grasp_data
from ..grasp._knn import KnnGraspModel
from ..grasp._metrics import calibration_curve, constant_scores, decision_confusion, exact_set_ceiling, grasp_metrics
from ..grasp._onnx import default_model_dir, load_model
from ..taxonomy import CLASSES, GRASPS, TABLE_I, UNSEEN_CLASSES
from ._tables import _md_table, _pct, _write_csv

__all__ = ["evaluate_grasp", "GraspScores", "grasp_scores", "merge_grasp_scores", "write_grasp_report",
           "grasp_report_section", "PAPER_TABLE_III"]

#: The paper's Table III (percent): paper's rule, CNN3 and k-NN (k = 2).
PAPER_TABLE_III = {"seen": {"CNN3": 98.36, "k-NN (k=2)": 95.11}, "unseen": {"CNN3": 99.47, "k-NN (k=2)": 90.93}}

_COLUMNS = ("seen", "unseen")
#: Table III's name for the CNN heads decided by the ``"applicable"`` rule.
APPLICABLE = "CNN3, Table I rule"


def _split_of(data: GraspData, meta: dict[str, Any]) -> dict[str, np.ndarray]:
    from ..grasp._train import split_windows

    return split_windows(data, meta.get("split", {}).get("protocol", "instance"))


def _confusion_figure(path: Path, panels: list[tuple[str, np.ndarray, list[str]]]) -> None:
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    heights = [max(len(c), 3) for _, _, c in panels]
    fig = Figure(figsize=(10, 0.32 * (heights[0] + heights[1]) + 3.2))
    axes = fig.subplots(2, 2, gridspec_kw={"height_ratios": [heights[0], heights[1]]}, squeeze=False)
    for ax, (title, counts, classes) in zip(axes.T.ravel(), panels):
        frac = counts / np.maximum(counts.sum(1, keepdims=True), 1)
        ax.imshow(frac, cmap="Greys", vmin=0, vmax=1, aspect="auto")
        for i, c in enumerate(classes):
            for j, g in enumerate(GRASPS):
                if g in TABLE_I[c]:
                    ax.add_patch(Rectangle((j - 0.48, i - 0.48), 0.96, 0.96, fill=False, ec="tab:green", lw=2))
                ax.text(j, i, f"{100 * frac[i, j]:.0f}", ha="center", va="center", fontsize=7,
                        color="white" if frac[i, j] > 0.5 else "black")
        ax.set_xticks(range(len(GRASPS)), GRASPS)
        ax.set_yticks(range(len(classes)), [c.replace("_", " ") for c in classes], fontsize=8)
        ax.set_title(title, fontsize=10)
        ax.set_xlabel("decided grasp (arg-max head)")
    fig.suptitle("Grasp decisions per class, % of windows (green box = a grasp Table I assigns)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def _calibration_figure(path: Path, curves: list[tuple[str, str, dict[str, np.ndarray], float]]) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 4.6))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, column in zip(axes, _COLUMNS):
        ax.plot([0, 1], [0, 1], ls=":", c="grey", label="perfectly calibrated")
        for name, col, c, ece in curves:
            if col != column:
                continue
            ok = c["count"] > 0
            label = f"{name} (ECE {ece:.3f})"
            ax.plot(c["confidence"][ok], c["frequency"][ok], marker="o", label=label)
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1)
        ax.set_xlabel("head's probability (bin mean)")
        ax.set_title(f"{column} classes: the three heads pooled")
        ax.legend(fontsize=8, loc="upper left")
    axes[0].set_ylabel("fraction of windows where the grasp is assigned")
    fig.suptitle("Reliability diagrams (10 equal-width bins)", fontsize=11)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


@dataclass(frozen=True, eq=False)
class GraspScores:
    """What Table III is computed from: every test window's scores, one row per window.

    ``columns`` ("seen" / "unseen"), ``classes``, ``recordings`` and ``windows`` (manifest line and window index:
    a window's identity); ``scores`` maps each classifier of the table to its ``(n, 3)`` probabilities;
    ``knn_k`` maps k to the k-NN's; ``thresholds`` each classifier's per-head thresholds; ``meta`` what does not
    vary by window (the model, the data set, the training classes). Shards of the test windows scored against
    the same training windows merge exactly (:func:`merge_grasp_scores`).
    """

    columns: np.ndarray
    classes: np.ndarray
    recordings: np.ndarray
    windows: np.ndarray
    scores: dict[str, np.ndarray]
    knn_k: dict[int, np.ndarray]
    thresholds: dict[str, np.ndarray]
    meta: dict[str, Any]

    def column(self, col: str) -> "GraspScores":
        m = self.columns == col
        return GraspScores(self.columns[m], self.classes[m], self.recordings[m], self.windows[m],
                           {k: v[m] for k, v in self.scores.items()}, {k: v[m] for k, v in self.knn_k.items()},
                           self.thresholds, self.meta)


_NAMES = ("CNN3", APPLICABLE, "k-NN (k=2)", "always tripod")


def grasp_scores(data: GraspData, model_dir: str | Path | None = None, ks: Sequence[int] = tuple(range(1, 8)),
                 test_recordings: Sequence[int] | None = None) -> GraspScores:
    """Score the test windows of ``data`` (the model's split of it; only those of ``test_recordings``, manifest
    line indices, when given: a shard) with the CNN heads, the k-NN on the training windows and the constant."""
    model_dir = default_model_dir() if model_dir is None else Path(model_dir)
    cnn = load_model(model_dir)
    meta = cnn.metadata
    warnings: list[str] = []
    trained = meta.get("dataset", {})
    trained_on = {trained.get("manifest_sha256")} | {d.get("manifest_sha256") for d in trained.get("also", [])}
    if trained.get("manifest_sha256") and data.meta.get("manifest_sha256") not in trained_on:
        warnings.append(
            "the model was trained on another benchmark (manifest hash differs): the seen column may contain "
            "windows like its training windows"
        )
    masks = _split_of(data, meta)
    train = data.subset(masks["train"])
    knn = KnnGraspModel(train.inputs, train.targets, k=2)
    columns = np.where(masks["test_seen"], "seen", np.where(masks["test_unseen"], "unseen", ""))
    test = columns != ""
    if test_recordings is not None:
        test &= np.isin(data.recordings, np.asarray(list(test_recordings)))
    d = data.subset(test)
    kk = sorted(set(ks) | {2})
    knn_k = knn.predict_many_k(d.inputs, kk) if len(d) else {k: np.zeros((0, 3), np.float32) for k in kk}
    cnn_scores = cnn.predict(d.inputs) if len(d) else np.zeros((0, 3), np.float32)
    scores = {"CNN3": cnn_scores, APPLICABLE: cnn_scores,  # the same heads, decided by the Table I rule
              "k-NN (k=2)": knn_k[2], "always tripod": constant_scores(len(d))}
    thresholds = {"CNN3": cnn.thresholds, APPLICABLE: cnn.thresholds, "k-NN (k=2)": knn.thresholds,
                  "always tripod": np.full(3, 0.5)}
    return GraspScores(columns[test], d.classes, d.recordings, d.windows, scores, knn_k, thresholds, {
        "model_dir": str(model_dir),
        "model": {k: meta.get(k) for k in ("package_version", "thresholds", "input", "arch", "dataset", "split")},
        "dataset": data.meta, "n_train_windows": len(train), "train_classes": sorted(set(train.classes.tolist())),
        "ks": [int(k) for k in ks], "warnings": warnings})


def merge_grasp_scores(parts: Sequence[GraspScores]) -> GraspScores:
    """Shards of the test windows (scored against the same training windows) as one, in (recording, window)
    order: every number of :func:`write_grasp_report` is then that of the whole, whatever order the shards
    came in."""
    if not parts:
        raise ValueError("merge_grasp_scores: no shards")
    meta = parts[0].meta
    if any(json.dumps(p.meta, sort_keys=True, default=str) != json.dumps(meta, sort_keys=True, default=str)
           for p in parts):
        raise ValueError("merge_grasp_scores: the shards were scored with different models or training windows")
    cat = {f: np.concatenate([getattr(p, f) for p in parts]) for f in ("columns", "classes", "recordings", "windows")}
    order = np.lexsort((cat["windows"], cat["recordings"]))
    if len(order) > 1 and np.any((np.diff(cat["recordings"][order]) == 0) & (np.diff(cat["windows"][order]) == 0)):
        raise ValueError("merge_grasp_scores: the shards share windows")
    return GraspScores(*(cat[f][order] for f in ("columns", "classes", "recordings", "windows")),
                       {k: np.concatenate([p.scores[k] for p in parts])[order] for k in parts[0].scores},
                       {k: np.concatenate([p.knn_k[k] for p in parts])[order] for k in parts[0].knn_k},
                       parts[0].thresholds, meta)


def evaluate_grasp(
    dataset_dir: str | Path,
    report_dir: str | Path,
    model_dir: str | Path | None = None,
    ks: Sequence[int] = tuple(range(1, 8)),
    cache_dir: str | Path | None = None,
    progress: bool = True,
    data: GraspData | None = None,
    scheduler: str = "processes",
    workers: int = 1,
) -> dict[str, Any]:
    """Compute Table III and the set metrics for a model on a benchmark; write them into ``report_dir``
    (:func:`grasp_scores`, then :func:`write_grasp_report`).

    Parameters
    ----------
    dataset_dir : str or Path
        The benchmark (manifest.jsonl + recordings).
    report_dir : str or Path
        Folder for the tables and figures (created).
    model_dir : str, Path or None
        A model directory (``None``: the shipped default). Its metadata gives the orientation method
        of the inputs and the seen-class split.
    ks : sequence of int
        The k-NN neighbour counts to report (k = 2 is the one in Table III).
    scheduler, workers
        Where the grasp inputs are built when they are not cached (:func:`dvsgrasp.executor.map_tasks`).

    Returns
    -------
    dict
        All numbers (as in ``grasp_results.json``), ``files`` (written paths, relative to report_dir)
        and ``warnings`` (e.g. the model was trained on another benchmark).
    """
    model_dir = default_model_dir() if model_dir is None else Path(model_dir)
    cnn = load_model(model_dir)
    meta = cnn.metadata
    if data is None:
        data = load_grasp_data(
            dataset_dir, orientation=meta.get("input", {}).get("orientation", "prst"),
            size=cnn.input_size, cache_dir=cache_dir, progress=progress,
            scale=meta.get("input", {}).get("scale", "sensor"), noise_filter=meta.get("input", {}).get("noise_filter", True),
            window=int(meta.get("input", {}).get("window", DEFAULT_WINDOW)), scheduler=scheduler, workers=workers,
        )
    return write_grasp_report(grasp_scores(data, model_dir, ks), report_dir)


def write_grasp_report(gs: GraspScores, report_dir: str | Path) -> dict[str, Any]:
    """Table III, the set metrics, the k-NN curve, the per-class table and the figures from scores alone;
    written into ``report_dir``. Returns the numbers (also ``grasp_results.json``)."""
    report_dir = Path(report_dir)
    report_dir.mkdir(parents=True, exist_ok=True)
    gs = merge_grasp_scores([gs])  # one order of the windows, whatever order they came in
    names, ks, warnings = _NAMES, gs.meta["ks"], gs.meta["warnings"]
    rules = {APPLICABLE: "applicable"}
    cols = {col: gs.column(col) for col in _COLUMNS}
    metrics = {col: {n: grasp_metrics(cols[col].scores[n], cols[col].classes, gs.thresholds[n], rules.get(n, "argmax"))
                     for n in names} for col in _COLUMNS}
    k_metrics = {col: {int(k): grasp_metrics(cols[col].knn_k[k], cols[col].classes, 0.5) for k in ks} for col in _COLUMNS}
    ceiling = {col: exact_set_ceiling(gs.meta["train_classes"], cols[col].classes) for col in _COLUMNS}
    cnn_thresholds = gs.thresholds["CNN3"]
    scores = {col: cols[col].scores for col in _COLUMNS}
    tests = cols

    files: list[str] = []
    # Table III — the paper's rule
    header = ["test column", "windows", "CNN3", APPLICABLE, "k-NN (k=2)", "always tripod", "paper CNN3",
              "paper k-NN (k=2)"]
    rows = [
        [f"{col} classes", metrics[col]["CNN3"]["n"], *(_pct(metrics[col][n]["paper_rule"]) for n in names),
         f"{PAPER_TABLE_III[col]['CNN3']:.2f}", f"{PAPER_TABLE_III[col]['k-NN (k=2)']:.2f}"]
        for col in _COLUMNS
    ]
    md = [
        "# Table III — grasp-type detection (the paper's rule)\n",
        "Accuracy (%) of the decision = the head with the highest probability; correct when it is one of the "
        "grasps Table I assigns to the object's class. *Always tripod* answers tripod for every window: it is "
        "correct for every unseen class, which is why the set metrics below are the ones to judge by. "
        f"*{APPLICABLE}*: the same heads, deciding the grasp most likely applicable under Table I (tripod "
        "wherever power wins: every power class allows tripod; `dvsgrasp.grasp.decide`).\n",
        _md_table(header, rows),
    ]
    if warnings:
        md.append("\n**Warning:** " + "; ".join(warnings) + "\n")
    (report_dir / "table_iii.md").write_text("\n".join(md))
    _write_csv(report_dir / "table_iii.csv", header, rows)
    files += ["table_iii.md", "table_iii.csv"]

    # set metrics
    set_header = ["test column", "classifier", "paper rule", "exact set",
                  *(f"{g} acc" for g in GRASPS), *(f"{g} bal. acc" for g in GRASPS), "ECE"]
    set_rows = []
    for col in _COLUMNS:
        for n in names:
            m = metrics[col][n]
            set_rows.append([col, n, _pct(m["paper_rule"]), _pct(m["exact_set"]),
                             *(_pct(m["head_accuracy"][g]) for g in GRASPS),
                             *(_pct(m["head_balanced_accuracy"][g]) for g in GRASPS),
                             "—" if n == "always tripod" else f"{m['ece']:.3f}"])
    k_header = ["k", "seen paper rule", "seen exact set", "unseen paper rule", "unseen exact set"]
    k_rows = [[k, _pct(k_metrics["seen"][k]["paper_rule"]), _pct(k_metrics["seen"][k]["exact_set"]),
               _pct(k_metrics["unseen"][k]["paper_rule"]), _pct(k_metrics["unseen"][k]["exact_set"])] for k in ks]
    md = [
        "# Grasp sets — metrics the constant answer cannot game\n",
        "Each head says *applicable* when its probability reaches its threshold (CNN3: the model's per-head "
        "thresholds; k-NN: half the neighbours); the predicted set is correct when it equals Table I's set "
        "exactly. Balanced accuracy = mean of the recalls of *applicable* and *not applicable* (on the unseen "
        "classes every window is tripod-applicable, so the tripod head's is its recall). ECE: expected "
        "calibration error of the heads' probabilities. All in %, ECE as a fraction.\n",
        _md_table(set_header, set_rows),
        "\n**Ceiling of the exact set.** A model that answers only grasp sets that occur among its training "
        "classes can be exactly right on at most "
        + ", ".join(f"{_pct(ceiling[col])} % of the {col} windows" for col in _COLUMNS)
        + ": a class whose set no training class has (the table-tennis bat's tripod-only) is out of reach unless "
        "the heads combine as training never showed them.\n",
        "\n## k-NN, k = 1..7 (the paper reports k = 2, its best)\n",
        _md_table(k_header, k_rows),
    ]
    (report_dir / "grasp_sets.md").write_text("\n".join(md))
    _write_csv(report_dir / "grasp_sets.csv", set_header, set_rows)
    _write_csv(report_dir / "grasp_knn_k.csv", k_header, k_rows)
    files += ["grasp_sets.md", "grasp_sets.csv", "grasp_knn_k.csv"]

    # per class
    pc_header = ["class", "column", "windows", "assigned", "CNN3 paper rule", "CNN3 exact set", "CNN3 Table I rule",
                 "k-NN paper rule", "k-NN exact set"]
    pc_rows = []
    per_class: dict[str, Any] = {}
    for col in _COLUMNS:
        d = tests[col]
        for c in [c for c in CLASSES if c in set(d.classes)]:
            m = d.classes == c
            mc = grasp_metrics(scores[col]["CNN3"][m], d.classes[m], cnn_thresholds)
            ma = grasp_metrics(scores[col]["CNN3"][m], d.classes[m], cnn_thresholds, "applicable")
            mk = grasp_metrics(scores[col]["k-NN (k=2)"][m], d.classes[m], 0.5)
            per_class[c] = {"column": col, "n": int(m.sum()), "CNN3": mc, APPLICABLE: ma, "k-NN (k=2)": mk}
            pc_rows.append([c, col, int(m.sum()), "+".join(g for g in GRASPS if g in TABLE_I[c]),
                            _pct(mc["paper_rule"]), _pct(mc["exact_set"]), _pct(ma["paper_rule"]),
                            _pct(mk["paper_rule"]), _pct(mk["exact_set"])])
    _write_csv(report_dir / "grasp_per_class.csv", pc_header, pc_rows)
    files.append("grasp_per_class.csv")

    # figures
    panels = []
    for n in ("CNN3", "k-NN (k=2)"):
        for col in _COLUMNS:
            d = tests[col]
            cls = [c for c in CLASSES if c in set(d.classes)]
            panels.append((f"{n}, {col} classes", decision_confusion(scores[col][n], d.classes, cls), cls))
    _confusion_figure(report_dir / "grasp_confusion.png", panels)
    curves = [(n, col, calibration_curve(scores[col][n], tests[col].classes), metrics[col][n]["ece"])
              for col in _COLUMNS for n in ("CNN3", "k-NN (k=2)")]
    _calibration_figure(report_dir / "grasp_calibration.png", curves)
    files += ["grasp_confusion.png", "grasp_calibration.png"]

    results = {
        "model_dir": gs.meta["model_dir"],
        "model": gs.meta["model"],
        "dataset": gs.meta["dataset"],
        "n_train_windows": gs.meta["n_train_windows"],
        "metrics": metrics,
        "exact_set_ceiling": ceiling,
        "knn_k": {col: {str(k): v for k, v in k_metrics[col].items()} for col in _COLUMNS},
        "per_class": per_class,
        "paper": PAPER_TABLE_III,
        "warnings": warnings,
        "unseen_classes": list(UNSEEN_CLASSES),
    }
    (report_dir / "grasp_results.json").write_text(json.dumps(results, indent=2, default=float) + "\n")
    files.append("grasp_results.json")
    results["files"] = files
    return results


def grasp_report_section(results: dict[str, Any]):
    """The Table III section of ``index.html`` for the results of :func:`evaluate_grasp`."""
    from ._report import ReportSection

    m = results["metrics"]

    def num(col: str, name: str, key: str) -> str:
        return _pct(m[col][name][key])

    split = results["model"].get("split") or {}
    members = int((results["model"].get("arch") or {}).get("members", 1))
    paragraphs = [
        "Grasp-type detection (paper Sec. II-C): each window's ROI is rotated back by the estimated orientation "
        f"(*{results['model'].get('input', {}).get('orientation', 'prst')}*), binned to 64 × 64 and scored by three "
        "independent binary CNNs — power, pinch and tripod, each trained one-versus-all on the 15 seen classes"
        + (f" and each the mean of {members} separately trained members" if members > 1 else "")
        + ". "
        "The baseline is a k-nearest-neighbour classifier on the same inputs (k = 2, the paper's best; k = 1..7 "
        "below), and a constant answer, *always tripod*.",
        f"Test columns: *seen* = {split.get('n_test_seen', '?')} windows of recordings training never used "
        f"(protocol *{split.get('protocol', 'instance')}*: "
        + {"instance": "one held-out instance of every seen class", "pose": "the back pose of every seen class",
           "few": "every instance but the one trained on"}.get(split.get("protocol", "instance"), "?")
        + f"); *unseen* = {split.get('n_test_unseen', '?')} windows of fork, pan, comb, table-tennis bat and spoon, "
        f"never trained on. {results['n_train_windows']} training windows.",
        f"Under the paper's rule CNN3 scores {num('seen', 'CNN3', 'paper_rule')} % seen and "
        f"{num('unseen', 'CNN3', 'paper_rule')} % unseen (k-NN {num('seen', 'k-NN (k=2)', 'paper_rule')} / "
        f"{num('unseen', 'k-NN (k=2)', 'paper_rule')} %; paper 98.36 / 99.47 % and 95.11 / 90.93 %). But *always "
        f"tripod* scores {num('unseen', 'always tripod', 'paper_rule')} % on the unseen column under that rule, so "
        f"the exact-set accuracy is the fairer measure: CNN3 {num('seen', 'CNN3', 'exact_set')} % seen, "
        f"{num('unseen', 'CNN3', 'exact_set')} % unseen; k-NN {num('seen', 'k-NN (k=2)', 'exact_set')} / "
        f"{num('unseen', 'k-NN (k=2)', 'exact_set')} %; always tripod {num('seen', 'always tripod', 'exact_set')} / "
        f"{num('unseen', 'always tripod', 'exact_set')} %.",
    ]
    if "exact_set_ceiling" in results:
        paragraphs.append(
            f"The exact set has a ceiling: {_pct(results['exact_set_ceiling']['unseen'])} % of the unseen windows "
            "belong to classes whose grasp set some seen class shares; the table-tennis bat (tripod only) has a set "
            "no training class has, so a model that reproduces what training showed cannot get it exactly right."
        )
    if results.get("warnings"):
        paragraphs.append("**Warning:** " + "; ".join(results["warnings"]))
    return ReportSection(
        title="Table III — grasp-type detection",
        paragraphs=paragraphs,
        markdown=["table_iii.md", "grasp_sets.md"],
        figures=[
            ("grasp_confusion.png", "Decided grasp per class (% of windows); green boxes mark the grasps Table I assigns."),
            ("grasp_calibration.png", "Reliability of the heads' probabilities (pooled over the three heads), with ECE."),
        ],
        downloads=["table_iii.csv", "grasp_sets.csv", "grasp_knn_k.csv", "grasp_per_class.csv", "grasp_results.json"],
    )
