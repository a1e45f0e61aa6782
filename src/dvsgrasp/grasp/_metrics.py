"""Metrics of Table III: the paper's rule, and set metrics a constant answer cannot game.

Convention
----------
``scores`` are ``(n, 3)`` probabilities in :data:`GRASPS` order; ``classes`` the ``n`` object classes;
``targets`` = :func:`grasp_targets` ``(classes)``, the assigned sets as ``(n, 3)`` bool. Accuracies are
fractions in [0, 1] (NaN for an empty set of windows).

- *Paper's rule*: the decision is the arg-max head; correct when it is one of the assigned grasps.
- *Exact set*: each head's yes/no at its threshold forms the predicted set; correct when it equals the
  assigned set.
- *Per-head balanced accuracy*: mean of the recalls of "applicable" and "not applicable" over the
  labels present (on the unseen classes every window is tripod-applicable, so the tripod head's
  balanced accuracy there is its recall alone).
- *Calibration*: reliability of the three heads' probabilities pooled (each head's score against its
  own 0/1 target); ECE = Σ_b (n_b / N) |mean score_b − fraction positive_b| over equal-width bins.
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ._decision import decide
from ..taxonomy import GRASPS, grasp_index, grasp_targets, paper_rule_correct

__all__ = [
    "paper_rule_accuracy",
    "exact_set_accuracy",
    "per_head_accuracy",
    "per_head_balanced_accuracy",
    "expected_calibration_error",
    "calibration_curve",
    "constant_scores",
    "decision_confusion",
    "grasp_metrics",
    "exact_set_ceiling",
]


def _scores(scores: Any) -> np.ndarray:
    s = np.asarray(scores, dtype=np.float64)
    if s.ndim != 2 or s.shape[1] != len(GRASPS):
        raise ValueError(f"scores must have shape (n, {len(GRASPS)}), got {s.shape}")
    return s


def _mean(b: np.ndarray) -> float:
    return float(np.mean(b)) if b.size else float("nan")


def paper_rule_accuracy(scores: Any, classes: Sequence[str], rule: str = "argmax") -> float:
    """Fraction of windows whose decided grasp is one of the class's assigned grasps (the paper's Table III, whose
    decision is the arg-max; ``rule`` as :func:`dvsgrasp.grasp.decide`)."""
    s = _scores(scores)
    return _mean(paper_rule_correct(decide(s, rule)[0], list(classes)))


def exact_set_accuracy(sets: Any, classes: Sequence[str]) -> float:
    """Fraction of windows whose predicted set (``(n, 3)`` bool) equals the assigned set exactly."""
    p = np.asarray(sets, dtype=bool)
    return _mean(np.all(p == grasp_targets(classes), axis=1))


def per_head_accuracy(sets: Any, classes: Sequence[str]) -> np.ndarray:
    """Each head's accuracy (yes/no against its target): ``(3,)``."""
    p = np.asarray(sets, dtype=bool)
    t = grasp_targets(classes)
    if not len(t):
        return np.full(len(GRASPS), np.nan)
    return np.mean(p == t, axis=0)


def per_head_balanced_accuracy(sets: Any, classes: Sequence[str]) -> np.ndarray:
    """Each head's balanced accuracy (mean recall over the labels present): ``(3,)``."""
    p = np.asarray(sets, dtype=bool)
    t = grasp_targets(classes)
    out = np.full(len(GRASPS), np.nan)
    for j in range(len(GRASPS)):
        recalls = [np.mean(p[t[:, j] == lab, j] == lab) for lab in (True, False) if np.any(t[:, j] == lab)]
        if recalls:
            out[j] = float(np.mean(recalls))
    return out


def calibration_curve(scores: Any, classes: Sequence[str], bins: int = 10) -> dict[str, np.ndarray]:
    """Reliability-diagram data of the pooled heads.

    Returns
    -------
    dict
        ``edges`` (bins + 1,), ``confidence`` (mean score per bin), ``frequency`` (fraction of positive
        targets per bin), ``count`` (scores per bin); empty bins hold NaN.
    """
    s = _scores(scores).ravel()
    t = grasp_targets(classes).astype(np.float64).ravel()
    edges = np.linspace(0.0, 1.0, bins + 1)
    idx = np.clip(np.digitize(s, edges[1:-1]), 0, bins - 1)
    count = np.bincount(idx, minlength=bins).astype(np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        conf = np.bincount(idx, weights=s, minlength=bins) / count
        freq = np.bincount(idx, weights=t, minlength=bins) / count
    return {"edges": edges, "confidence": conf, "frequency": freq, "count": count}


def expected_calibration_error(scores: Any, classes: Sequence[str], bins: int = 10) -> float:
    """ECE of the pooled heads' probabilities (equal-width bins)."""
    c = calibration_curve(scores, classes, bins)
    n = c["count"].sum()
    if n == 0:
        return float("nan")
    ok = c["count"] > 0
    return float(np.sum(c["count"][ok] / n * np.abs(c["confidence"][ok] - c["frequency"][ok])))


def constant_scores(n: int, grasp: str = "tripod") -> np.ndarray:
    """The constant baseline: score 1 for ``grasp`` and 0 for the others, ``(n, 3)`` float32."""
    s = np.zeros((n, len(GRASPS)), dtype=np.float32)
    s[:, grasp_index(grasp)] = 1.0
    return s


def exact_set_ceiling(train_classes: Sequence[str], classes: Sequence[str]) -> float:
    """Best exact-set accuracy on ``classes`` of any model that answers only sets its training classes have.

    A classifier trained on ``train_classes`` learns the grasp sets that occur among them; a test
    window whose assigned set occurs in none of them (the table-tennis bat's {tripod}: no seen class
    is tripod-only) cannot be answered exactly unless the heads combine in a way training never
    showed. The ceiling is the fraction of windows whose set does occur.
    """
    known = {tuple(row) for row in grasp_targets(sorted(set(train_classes)))}
    t = grasp_targets(list(classes))
    return _mean(np.array([tuple(row) in known for row in t], dtype=bool))


def decision_confusion(scores: Any, classes: Sequence[str], class_order: Sequence[str]) -> np.ndarray:
    """Counts ``(len(class_order), 3)``: windows of each class (row) decided as each grasp (column)."""
    d = np.argmax(_scores(scores), axis=1)
    row = {c: i for i, c in enumerate(class_order)}
    out = np.zeros((len(class_order), len(GRASPS)), dtype=np.int64)
    np.add.at(out, (np.array([row[c] for c in classes], dtype=np.intp), d), 1)
    return out


def grasp_metrics(scores: Any, classes: Sequence[str], thresholds: Any = 0.5, rule: str = "argmax") -> dict[str, Any]:
    """Every Table III metric for one classifier on one set of windows (``rule``: the decision of the paper's rule;
    the set metrics and calibration do not depend on it).

    Returns
    -------
    dict
        ``n``, ``paper_rule``, ``exact_set``, ``head_accuracy`` {grasp: acc}, ``head_balanced_accuracy``
        {grasp: acc}, ``ece``.
    """
    s = _scores(scores)
    classes = list(classes)
    sets = s >= np.broadcast_to(np.asarray(thresholds, dtype=np.float64), (len(GRASPS),))
    acc = per_head_accuracy(sets, classes)
    bal = per_head_balanced_accuracy(sets, classes)
    return {
        "n": len(classes),
        "paper_rule": paper_rule_accuracy(s, classes, rule),
        "exact_set": exact_set_accuracy(sets, classes),
        "head_accuracy": {g: float(a) for g, a in zip(GRASPS, acc)},
        "head_balanced_accuracy": {g: float(b) for g, b in zip(GRASPS, bal)},
        "ece": expected_calibration_error(s, classes),
    }
