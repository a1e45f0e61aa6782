"""The hand's grasp from the three heads' probabilities: the paper's arg-max, the grasp most likely applicable, or
pinch first (the pipeline's default).

Convention
----------
``scores`` are ``(n, 3)`` (or ``(3,)``) probabilities in :data:`GRASPS` order, each head's probability that its
grasp is applicable to the object. A rule returns the chosen column and the probability it stands on.

Rules (:data:`DECISION_RULES`):

- ``"argmax"`` — the paper: the head with the highest probability.
- ``"applicable"`` — ours: the grasp with the highest probability of being *applicable*, using Table I's
  structure. Every class that allows power also allows tripod (Table I has no power-only class), so for any
  object P(tripod applicable) ≥ P(power applicable): a head that ranks power above tripod contradicts Table I,
  and tripod is applicable wherever power is. The rule therefore scores tripod with ``max(p_tripod, p_power)`` and
  decides between pinch and that; power is never the answer (where both fit, Table I's tripod fits too).
  Parameter-free: nothing was tuned. Under the paper's rule it can only gain on the argmax (a power decision is
  replaced by tripod, applicable wherever power was); it never changes a pinch decision.
- ``"pinch_first"`` — ours: pinch wherever the pinch head says pinch applies (``p_pinch`` ≥ ``PINCH_FIRST_AT`` =
  0.5, the heads' own decision threshold), otherwise ``"applicable"``. Why: Table I's four pinch-only classes are
  exactly where tripod is wrong, and the tripod head says yes by base rate (11 of the 15 training classes allow
  tripod; on classes it never saw it says yes to nearly anything), while the pinch head says yes on specific
  evidence (a small or thin object). The pipeline's default since 2026-12-18, chosen by leave-classes-out
  validation (docs/grasp.md): on classes held out of training 71.47 → 75.97 % applicable, on held-out instances
  97.97 → 98.76 %.
"""

from __future__ import annotations

import math

from typing import Any

import numpy as np

from ..taxonomy import GRASPS

__all__ = ["DECISION_RULES", "DEFAULT_RULE", "decide", "rule_scores"]

#: The decision rules :func:`decide` knows.
DECISION_RULES = ("argmax", "applicable", "pinch_first")
#: ``"pinch_first"``: the pinch head's probability from which pinch is decided (the heads' decision threshold).
PINCH_FIRST_AT = 0.5
#: The rule the pipeline uses unless told otherwise (chosen by leave-classes-out validation: docs/grasp.md; until
#: 2026-12-18 ``"applicable"``). :func:`decide` itself and the paper's-rule metrics default to the paper's
#: ``"argmax"``.
DEFAULT_RULE = "pinch_first"

_POWER, _PINCH, _TRIPOD = (GRASPS.index(g) for g in ("power", "pinch", "tripod"))


def decide(scores: Any, rule: str = "argmax") -> tuple[np.ndarray, np.ndarray]:
    """The chosen grasp (column index into :data:`GRASPS`) and its probability, per row of ``scores``.

    Parameters
    ----------
    scores : array, shape (n, 3) or (3,)
    rule : {"argmax", "applicable", "pinch_first"}
        See the module notes.

    Returns
    -------
    (index, probability) : ndarrays of shape (n,) (int, float64); 0-d for a single row of scores.

    Raises
    ------
    ValueError
        Unknown rule, or scores not of width 3.

    Examples
    --------
    >>> decide([0.9, 0.2, 0.7], "argmax")            # power wins the arg-max
    (array(0), array(0.9))
    >>> decide([0.9, 0.2, 0.7], "applicable")        # tripod is applicable wherever power is
    (array(2), array(0.9))
    >>> decide([0.1, 0.8, 0.3], "applicable")        # pinch stays pinch
    (array(1), array(0.8))
    >>> decide([0.1, 0.8, 0.99], "pinch_first")      # the pinch head says yes: pinch, although tripod is likelier
    (array(1), array(0.8))
    """
    one = _one_row(scores) if rule in DECISION_RULES else None
    if one is not None:  # one window's three scores (the pipeline's case): the same decision on Python floats
        return _decide_one(one, rule)
    s2, single = _rows(scores)
    r = rule_scores(s2, rule)
    if rule == "argmax":
        idx = np.argmax(r, axis=1)
    else:  # power is never the answer: where it is applicable, so is tripod
        idx = np.where(r[:, _PINCH] > r[:, _TRIPOD], _PINCH, _TRIPOD)
        if rule == "pinch_first":
            idx = np.where(r[:, _PINCH] >= PINCH_FIRST_AT, _PINCH, idx)
    p = r[np.arange(len(r)), idx]
    if single:
        return np.asarray(idx[0]), np.asarray(p[0])
    return idx, p


def _one_row(scores: Any) -> list[float] | None:
    """The three scores of a single row as Python floats, or None (several rows, another width, a NaN)."""
    if isinstance(scores, np.ndarray):
        if scores.shape != (len(GRASPS),):
            return None
    elif not (isinstance(scores, (list, tuple)) and len(scores) == len(GRASPS)):
        return None
    try:
        row = [float(v) for v in scores]
    except (TypeError, ValueError):
        return None
    return row if all(math.isfinite(v) for v in row) else None


def _decide_one(row: list[float], rule: str) -> tuple[np.ndarray, np.ndarray]:
    """:func:`decide` for one finite row, step by step as the array code does it."""
    r = list(row)
    if rule == "argmax":
        idx = max(range(len(r)), key=lambda i: (r[i], -i))  # the first of equal maxima, as numpy.argmax
    else:
        r[_TRIPOD] = max(r[_TRIPOD], r[_POWER])  # rule_scores: tripod is applicable wherever power is
        idx = _PINCH if r[_PINCH] > r[_TRIPOD] else _TRIPOD
        if rule == "pinch_first" and r[_PINCH] >= PINCH_FIRST_AT:
            idx = _PINCH
    return np.asarray(idx), np.asarray(r[idx])


def _rows(scores: Any) -> tuple[np.ndarray, bool]:
    s = np.asarray(scores, dtype=np.float64)
    single = s.ndim == 1
    s2 = s[None] if single else s
    if s2.ndim != 2 or s2.shape[1] != len(GRASPS):
        raise ValueError(f"scores must have shape (n, {len(GRASPS)}), got {s.shape}")
    return s2, single


def rule_scores(scores: Any, rule: str = "argmax") -> np.ndarray:
    """Each grasp's probability as ``rule`` reads it, shape (n, 3): ``"argmax"`` the heads' own; ``"applicable"``
    tripod's as ``max(p_tripod, p_power)`` (tripod is applicable wherever power is), the others unchanged.

    The probability :func:`decide` returns is this array's entry at the decided grasp; the fuser's evidence
    (:class:`dvsgrasp.pipeline.Fuser`) reads the fused grasp's entry in every window.

    >>> rule_scores([[0.9, 0.2, 0.7]], "applicable")
    array([[0.9, 0.2, 0.9]])
    """
    s2, _ = _rows(scores)
    if rule == "argmax":
        return s2
    if rule in ("applicable", "pinch_first"):  # the same probabilities; they differ in the decision
        out = s2.copy()
        out[:, _TRIPOD] = np.maximum(s2[:, _TRIPOD], s2[:, _POWER])
        return out
    raise ValueError(f"rule must be one of {DECISION_RULES}, got {rule!r}")
