"""The grasp decision against apparent size: is the object's size in the image read as its class?

The clean benchmark keeps the viewing distance within about ±7 % (``MotionConfig.scale_range`` 0.92–1.05), while a
real approach changes it several-fold. This script simulates the benchmark's classes again at apparent sizes
×0.5 … ×2 (the same seed, objects and instances: only ``scale_range`` is multiplied; the image speed is left as it
is), runs every window through the pipeline's chain (filter, object selection, ``combined`` orientation, grasp
input) and scores the shipped model's heads (CNN3: the paper's arg-max and the Table I rule, the exact set) and the
shipped k-NN on the held-out instance of each seen class and on the unseen classes, as Table III does.

    python benchmarks/grasp_scale.py data/scales [--scales 0.5 0.7 1 1.4 2] [--rotation-step 30] [--workers 2] \
        [--model NAME=MODEL_DIR ...]

``--model`` adds models to compare (the shipped one is always scored, as ``shipped``); each model's k-NN is the
one in its directory.

Writes ``grasp_scale.csv`` / ``.json`` into the folder and ``docs/figures/grasp_scale.png`` (``--figure``).
The simulated recordings stay in the folder (gitignored ``data/``); a scale already built is reused.
"""

from __future__ import annotations

import argparse
import csv
import json
from pathlib import Path

import numpy as np

DEFAULT_SCALES = (0.5, 0.6, 0.7, 0.85, 1.0, 1.2, 1.4, 1.7, 2.0)
#: The seen classes' held-out instance of the default benchmark (3 instances; the `instance` protocol).
HELD_OUT_INSTANCE = 2


def build(root: Path, scale: float, rotation_step: float, workers: int) -> Path:
    from dvsgrasp.simulate import MotionConfig, build_benchmark

    out = root / f"scale_{scale:g}"
    if not (out / "manifest.jsonl").exists():
        lo, hi = MotionConfig().scale_range
        build_benchmark(out, seed=0, rotation_step=rotation_step, workers=workers, progress=False,
                        motion=MotionConfig(scale_range=(lo * scale, hi * scale)))
    return out


def score(folder: Path, model_dir: Path | None = None) -> dict[str, dict[str, float]]:
    from dvsgrasp.grasp import UNSEEN_CLASSES, grasp_metrics, load_grasp_data, load_model

    cnn = load_model(model_dir)
    knn = load_model(model_dir, classifier="knn")
    inp = cnn.metadata.get("input", {})
    data = load_grasp_data(folder, orientation=inp.get("orientation", "combined"), size=cnn.input_size,
                           scale=inp.get("scale", "sensor"), noise_filter=inp.get("noise_filter", True), progress=False)
    # Table III's columns: the held-out instance of each seen class (the training benchmark's last, as the
    # `instance` protocol holds out), every window of the unseen classes. (Where a large scale leaves a
    # recording too few windows the builder drops it, so a scale may hold fewer recordings.)
    unseen = np.isin(data.classes, list(UNSEEN_CLASSES))
    masks = {"seen": ~unseen & (data.instances == HELD_OUT_INSTANCE), "unseen": unseen}
    out: dict[str, dict[str, float]] = {}
    for col in ("seen", "unseen"):
        d = data.subset(masks[col])
        s_cnn = cnn.predict(d.inputs.astype(np.float32))
        s_knn = knn.predict(d.inputs.astype(np.float32))
        m_arg = grasp_metrics(s_cnn, d.classes, cnn.thresholds, "argmax")
        m_app = grasp_metrics(s_cnn, d.classes, cnn.thresholds, "applicable")
        m_knn = grasp_metrics(s_knn, d.classes, knn.thresholds, "argmax")
        out[col] = {"windows": len(d), "cnn_paper_rule": m_arg["paper_rule"], "cnn_table_i_rule": m_app["paper_rule"],
                    "cnn_exact_set": m_arg["exact_set"], "knn_paper_rule": m_knn["paper_rule"],
                    "knn_exact_set": m_knn["exact_set"]}
    return out


def figure(rows: list[dict[str, float]], path: Path) -> None:
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.6))
    axes = fig.subplots(1, 2, sharey=True)
    models = list(dict.fromkeys(r["model"] for r in rows))
    lines = [("cnn_table_i_rule", "CNN3, Table I rule (the pipeline's)", "-"), ("cnn_exact_set", "CNN3, exact set", ":")]
    for ax, col in zip(axes, ("seen", "unseen")):
        for m, colour in zip(models, ("tab:blue", "tab:green", "tab:purple", "tab:brown")):
            rs = [r for r in rows if r["split"] == col and r["model"] == m]
            xs = [r["scale"] for r in rs]
            for key, label, ls in lines:
                ax.plot(xs, [100 * r[key] for r in rs], marker="o", color=colour, ls=ls, label=f"{m}: {label}")
        rs = [r for r in rows if r["split"] == col and r["model"] == models[0]]
        xs = [r["scale"] for r in rs]
        ax.plot(xs, [100 * r["cnn_paper_rule"] for r in rs], marker=".", color="tab:blue", ls="--", lw=0.8,
                label=f"{models[0]}: CNN3, paper's rule (arg-max)")
        ax.plot(xs, [100 * r["knn_paper_rule"] for r in rs], marker=".", color="tab:orange", ls="--", lw=0.8,
                label=f"{models[0]}: k-NN (k=2), paper's rule")
        ax.axvspan(0.92, 1.05, color="grey", alpha=0.15, label="the clean benchmark's sizes")
        ax.set_xscale("log")
        ax.set_xticks(xs, [f"×{x:g}" for x in xs])
        ax.minorticks_off()
        ax.set_xlabel("apparent size (viewing distance ÷ scale)")
        ax.set_title(f"{col} classes (held-out {'instance' if col == 'seen' else 'classes'})")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("windows correct (%)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="upper center", ncol=3, bbox_to_anchor=(0.5, -0.01))
    fig.suptitle("Grasp decision against the object's apparent size (held-out windows, the pipeline's chain)")
    fig.savefig(path, dpi=90, bbox_inches="tight")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("root", type=Path, help="folder for the simulated scales and the results")
    ap.add_argument("--scales", type=float, nargs="+", default=DEFAULT_SCALES)
    ap.add_argument("--rotation-step", type=float, default=30.0)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--figure", type=Path, default=Path("docs/figures/grasp_scale.png"))
    ap.add_argument("--model", action="append", default=[], metavar="NAME=MODEL_DIR", help="another model to score")
    args = ap.parse_args()
    models: dict[str, Path | None] = {"shipped": None, **{m.split("=", 1)[0]: Path(m.split("=", 1)[1]) for m in args.model}}
    rows = []
    for s in args.scales:
        folder = build(args.root, s, args.rotation_step, args.workers)
        for name, model_dir in models.items():
            for col, r in score(folder, model_dir).items():
                rows.append({"model": name, "scale": s, "split": col, **r})
                print(f"{name:8s} ×{s:<5g} {col:7s} " + "  ".join(
                    f"{k} {100 * v:.2f}" if isinstance(v, float) else f"{k} {v}" for k, v in r.items()), flush=True)
    with open(args.root / "grasp_scale.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    (args.root / "grasp_scale.json").write_text(json.dumps(rows, indent=1))
    figure(rows, args.figure)
    print(f"wrote {args.root / 'grasp_scale.csv'}, {args.figure}")


if __name__ == "__main__":
    main()
