"""Does the ensemble know when it is wrong? Member disagreement against wrong decisions, seen and unseen.

    python benchmarks/grasp_member_disagreement.py data/benchmark [--model MODEL_DIR]

For every test window of Table III: the decision (arg-max of the members' mean probability), whether
it is right under the paper's rule, and two uncertainty signals: 1 − the decided head's probability
and the standard deviation of that head over the ensemble's members. AUROC = how well each signal
ranks the wrong windows above the right ones (0.5 = no better than chance). A signal with a high
AUROC on the unseen column would let the pipeline abstain on objects the model does not know.
Needs torch (the members' separate outputs come from the torch network).
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.stats import rankdata


def roc_auc_score(positive: np.ndarray, score: np.ndarray) -> float:
    """Area under the ROC curve of ``score`` for the boolean labels ``positive`` (ties count one half): the
    Mann-Whitney U over the product of the two class sizes."""
    positive = np.asarray(positive, dtype=bool)
    ranks = rankdata(score)
    n1, n0 = int(positive.sum()), int((~positive).sum())
    return float((ranks[positive].sum() - n1 * (n1 + 1) / 2) / (n1 * n0))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dataset_dir")
    ap.add_argument("--model", default=None, help="model directory (default: the shipped one)")
    args = ap.parse_args()

    import torch

    from dvsgrasp.grasp import GRASPS, default_model_dir, load_grasp_data, paper_rule_correct, read_metadata
    from dvsgrasp.grasp._train import load_network, split_windows

    model_dir = args.model or default_model_dir()
    members = int(read_metadata(model_dir)["arch"].get("members", 1))
    if members < 2:
        raise SystemExit("the model has one member: there is no disagreement to measure")
    net = load_network(model_dir)
    data = load_grasp_data(args.dataset_dir, progress=False)
    masks = split_windows(data)
    print("| column | windows | paper rule (%) | AUROC of 1 − probability | AUROC of member std |")
    print("|---|---|---|---|---|")
    for col in ("test_seen", "test_unseen"):
        sub = data.subset(masks[col])
        with torch.no_grad():
            parts = [torch.sigmoid(net(torch.from_numpy(np.ascontiguousarray(sub.inputs[s : s + 512], np.float32)[:, None])).double())
                     for s in range(0, len(sub), 512)]
        pm = torch.cat(parts).view(len(sub), members, len(GRASPS)).numpy()
        p = pm.mean(1)
        dec = p.argmax(1)
        right = paper_rule_correct(dec, list(sub.classes))
        rows = np.arange(len(p))
        auc = [roc_auc_score(~right, s) if 0 < right.sum() < len(right) else float("nan")
               for s in (1 - p[rows, dec], pm[rows, :, dec].std(1))]
        print(f"| {col.removeprefix('test_')} | {len(sub)} | {100 * right.mean():.2f} | {auc[0]:.3f} | {auc[1]:.3f} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
