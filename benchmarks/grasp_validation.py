"""Leave-classes-out validation of grasp-training choices, without touching the five unseen classes.

    python benchmarks/grasp_validation.py data/benchmark --candidate base '{"arch": {"members": 1}}' \
        --candidate strong_aug '{"arch": {"members": 1}, "params": {"scale_jitter": 0.2, "aspect_jitter": 0.25}}' \
        --seeds 0,1,2 [--folds 5] [--json out.json]
    python benchmarks/grasp_validation.py data/benchmark --train-dir data/mixed --also-test data/cluttered \
        --candidate mixed '{"arch": {"members": 1}}'      # another training set, scored on the same tests

The unseen column of Table III is the test of generalisation to new objects, so it must not choose
the training parameters. This script mimics it inside the 15 seen classes: the seen classes are dealt
into folds (``dvsgrasp.grasp._train.class_folds``: three classes per fold, mixed grasp sets); for each
fold a model is trained on the other classes' training instances (the ``instance`` protocol) and
tested on every window of the fold's classes (*pseudo-unseen*) and on the held-out instance of the
others (*seen*). Each candidate is a JSON object with optional ``params`` (training parameters, see
``DEFAULT_TRAINING``), ``arch`` (``DEFAULT_ARCH``) and ``input`` (:func:`dvsgrasp.grasp.load_grasp_data`'s input
options: ``{"scale": "roi"}`` trains and tests on inputs whose ROI box fills the frame). With several seeds it also reports the mean
of the seeds' probabilities (a deep ensemble of separately trained models: with one-member candidates
and seeds s, s+1, ..., exactly what ``dvsgrasp train --seed s --members N`` ships).

``--train-dir DIR`` takes the training windows from another benchmark of the same classes and instances (e.g. one
built with ``--scene mixed``), so that two training sets are compared on the same test windows (given twice or more:
all of them together); ``--also-test DIR``
scores every fold's model on a second benchmark too (its columns are suffixed ``@DIR``).

Numbers are window-weighted over the folds, in %. Cost: one training per candidate, fold and seed
(about 70 s each for a one-member model on this 2-core machine).
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from dvsgrasp.grasp import exact_set_ceiling, grasp_metrics, load_grasp_data, paper_rule_accuracy
from dvsgrasp.grasp._dataset import GraspData
from dvsgrasp.grasp._model import DEFAULT_ARCH
from dvsgrasp.grasp._train import (DEFAULT_TRAINING, class_folds, matching_windows, split_windows, torch_probabilities,
                                   train_network)

KEYS = ("paper_rule", "paper_rule_applicable", "exact_set", "ece")


def _metrics(p: np.ndarray, classes: np.ndarray) -> dict[str, float]:
    """grasp_metrics, plus the paper's rule with the Table I decision rule (dvsgrasp.grasp.decide)."""
    return {**grasp_metrics(p, classes), "paper_rule_applicable": paper_rule_accuracy(p, classes, "applicable")}


def _pooled(parts: list[tuple[int, dict]]) -> dict[str, float]:
    n = sum(k for k, _ in parts)
    return {key: sum(k * m[key] for k, m in parts) / n for key in KEYS}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset_dir")
    ap.add_argument("--candidate", nargs=2, action="append", metavar=("NAME", "JSON"), required=True)
    ap.add_argument("--seeds", default="0", help="comma-separated training seeds (default 0)")
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--json", default=None, help="write every number here")
    ap.add_argument("--train-dir", action="append", default=[], metavar="DIR",
                    help="take the training windows from this benchmark (default: dataset_dir); given twice or more, "
                    "from all of them together (e.g. the clean benchmark and a scene copy of it)")
    ap.add_argument("--also-test", action="append", default=[], metavar="DIR",
                    help="also score each fold's model on this benchmark's windows (columns suffixed @DIR)")
    ap.add_argument("--save-probs", default=None, metavar="NPZ",
                    help="write the pseudo-unseen windows' probabilities (the mean over seeds), classes and folds, one "
                    "file per candidate (NPZ_<candidate>.npz; the held-out instances' as seen_probs, seen_classes), "
                    "for benchmarks/grasp_calibration.py and offline comparisons of decision rules")
    args = ap.parse_args()

    import torch

    torch.set_num_threads(2)
    seeds = [int(s) for s in args.seeds.split(",")]
    folds = class_folds(args.folds)
    results: dict[str, dict] = {}
    for name, spec in args.candidate:
        spec = json.loads(spec)
        inp = spec.get("input", {})  # the same windows, built with these input options (cached per option set)
        data = load_grasp_data(args.dataset_dir, progress=False, **inp)
        train_data = (GraspData.concat([load_grasp_data(d, progress=False, **inp) for d in args.train_dir])
                      if args.train_dir else data)
        extra = {d: load_grasp_data(d, progress=False, **inp) for d in args.also_test}
        params = {**DEFAULT_TRAINING, **spec.get("params", {})}
        arch = {**DEFAULT_ARCH, **spec.get("arch", {})}
        names = ["pseudo_unseen", "seen"] + [f"{c}@{d}" for d in extra for c in ("pseudo_unseen", "seen")]
        cols: dict[str, dict[str, list]] = {c: {"single": [], "ensemble": []} for c in names}
        saved: dict[str, list] = {"probs": [], "classes": [], "fold": [], "seen_probs": [], "seen_classes": []}
        ceiling = []
        for held in folds:
            m = split_windows(data, "instance", hold_out=held)
            tests = {"pseudo_unseen": data.subset(m["test_unseen"]), "seen": data.subset(m["test_seen"])}
            # the other benchmark's windows of the same held-out classes and of the same held-out (class, instance)
            # pairs (not its own split: a build at another distance may have lost an instance's recordings)
            pairs = set(zip(data.classes[m["test_seen"]], data.instances[m["test_seen"]]))
            for d, other in extra.items():
                seen_o = np.array([(c, i) in pairs for c, i in zip(other.classes, other.instances)], dtype=bool)
                tests.update({f"pseudo_unseen@{d}": other.subset(np.isin(other.classes, list(held))),
                              f"seen@{d}": other.subset(seen_o)})
            # another build's windows in the roles of this split's training windows (not its own split: its
            # instances may differ, and then a held-out instance here would be trained on there)
            train = matching_windows(data, m["train"], train_data) if args.train_dir else m["train"]
            ceiling.append((len(tests["pseudo_unseen"]), exact_set_ceiling(train_data.classes[train], tests["pseudo_unseen"].classes)))
            probs: dict[str, list[np.ndarray]] = {c: [] for c in tests}
            for seed in seeds:
                t0 = time.perf_counter()
                net, _ = train_network(train_data.inputs[train], train_data.targets[train], seed=seed, arch=arch, params=params, progress=False)
                for col, d in tests.items():
                    p = torch_probabilities(net, d.inputs)
                    probs[col].append(p)
                    cols[col]["single"].append((len(d), _metrics(p, d.classes)))
                single = grasp_metrics(probs["pseudo_unseen"][-1], tests["pseudo_unseen"].classes)
                print(f"{name}: held out {', '.join(held)}, seed {seed}: pseudo-unseen paper rule "
                      f"{100 * single['paper_rule']:.2f}, exact set {100 * single['exact_set']:.2f} ({time.perf_counter() - t0:.0f} s)", flush=True)
            for col, d in tests.items():
                cols[col]["ensemble"].append((len(d), _metrics(np.mean(probs[col], axis=0), d.classes)))
            saved["probs"].append(np.mean(probs["pseudo_unseen"], axis=0))
            saved["classes"].append(tests["pseudo_unseen"].classes)
            saved["fold"].append(np.full(len(tests["pseudo_unseen"]), folds.index(held)))
            saved["seen_probs"].append(np.mean(probs["seen"], axis=0))
            saved["seen_classes"].append(tests["seen"].classes)
        if args.save_probs:
            np.savez_compressed(f"{args.save_probs.removesuffix('.npz')}_{name}.npz",
                                **{k: np.concatenate(v) for k, v in saved.items()})
        results[name] = {
            "spec": spec,
            "seeds": seeds,
            **{col: {kind: _pooled(parts) for kind, parts in v.items() if parts} for col, v in cols.items()},
            "pseudo_unseen_exact_set_ceiling": sum(k * c for k, c in ceiling) / sum(k for k, _ in ceiling),
        }

    for suffix in [""] + [f"@{d}" for d in extra]:
        print(f"\n{'tests: ' + (suffix[1:] or args.dataset_dir)}")
        print("| candidate | scoring | pseudo-unseen paper rule (argmax) | (Table I rule) | pseudo-unseen exact set | "
              "pseudo-unseen ECE | seen paper rule (argmax) | (Table I rule) | seen exact set |")
        print("|---|---|---|---|---|---|---|---|---|")
        for name, r in results.items():
            kinds = ["single"] + (["ensemble"] if len(seeds) > 1 else [])
            for kind in kinds:
                label = "one seed (mean over seeds)" if kind == "single" else f"mean of {len(seeds)} seeds' probabilities"
                u, s = r["pseudo_unseen" + suffix][kind], r["seen" + suffix][kind]
                print(f"| {name} | {label} | {100 * u['paper_rule']:.2f} | {100 * u['paper_rule_applicable']:.2f} | "
                      f"{100 * u['exact_set']:.2f} | {u['ece']:.3f} | {100 * s['paper_rule']:.2f} | "
                      f"{100 * s['paper_rule_applicable']:.2f} | {100 * s['exact_set']:.2f} |")
    print(f"\nexact-set ceiling of the pseudo-unseen column: {100 * next(iter(results.values()))['pseudo_unseen_exact_set_ceiling']:.2f} %")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"folds": folds, "results": results}, f, indent=2)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
