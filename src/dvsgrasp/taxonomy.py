"""Table I of the paper as data: which grasp types suit which household object class.

Convention
----------
Grasp types are always listed, scored and indexed in the order of :data:`GRASPS`
(``power``, ``pinch``, ``tripod``): a score array of shape ``(n, 3)`` has column 0 = power,
1 = pinch, 2 = tripod. Class names are snake_case (``container_tube``, ``table_tennis_bat``).

The paper's correctness rule: a decision (one grasp type, the arg-max of the three heads) is
correct when it is *one of* the object's assigned types. Because every unseen class has ``tripod``
among its types, a constant "always tripod" answer is 100 % correct on the unseen column under
that rule; the set metrics in :mod:`dvsgrasp.grasp._metrics` are the ones it cannot game.

This module sits at the bottom of the package (it imports numpy only): the simulator, which draws the classes,
the benchmark's manifest reader, which derives each recording's grasps and split from it, the grasp package and the
evaluation all import it. :mod:`dvsgrasp.grasp` re-exports its names.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Iterable, Mapping, Sequence

import numpy as np

__all__ = [
    "GRASPS",
    "TABLE_I",
    "CLASSES",
    "SEEN_CLASSES",
    "UNSEEN_CLASSES",
    "assigned_grasps",
    "grasp_targets",
    "grasp_index",
    "is_correct",
    "paper_rule_correct",
]

#: The three grasp types of the i-Limb used by the paper, in score-column order.
GRASPS: tuple[str, str, str] = ("power", "pinch", "tripod")

_POWER_TRIPOD = frozenset({"power", "tripod"})
_PINCH_TRIPOD = frozenset({"pinch", "tripod"})
_PINCH = frozenset({"pinch"})
_TRIPOD = frozenset({"tripod"})

#: Table I: object class -> the frozenset of its assigned grasp types (read-only mapping).
TABLE_I: Mapping[str, frozenset[str]] = MappingProxyType(
    {
        "bottle": _POWER_TRIPOD,
        "can": _POWER_TRIPOD,
        "container_tube": _POWER_TRIPOD,
        "drinking_glass": _POWER_TRIPOD,
        "jar": _POWER_TRIPOD,
        "wallet": _POWER_TRIPOD,
        "pan": _POWER_TRIPOD,
        "remote_controller": _POWER_TRIPOD,
        "umbrella": _POWER_TRIPOD,
        "mobile_phone": _PINCH_TRIPOD,
        "computer_mouse": _PINCH_TRIPOD,
        "scissors": _PINCH_TRIPOD,
        "comb": _PINCH_TRIPOD,
        "fork": _PINCH_TRIPOD,
        "spoon": _PINCH_TRIPOD,
        "marker": _PINCH,
        "thumb_drive": _PINCH,
        "pen": _PINCH,
        "toy_car": _PINCH,
        "table_tennis_bat": _TRIPOD,
    }
)

#: All 20 classes, in Table I's order.
CLASSES: tuple[str, ...] = tuple(TABLE_I)

#: The five classes the paper holds out of training to test generalisation.
UNSEEN_CLASSES: tuple[str, ...] = ("fork", "pan", "comb", "table_tennis_bat", "spoon")

#: The fifteen classes the CNNs are trained on.
SEEN_CLASSES: tuple[str, ...] = tuple(c for c in CLASSES if c not in UNSEEN_CLASSES)


def _check_class(name: str) -> str:
    if name not in TABLE_I:
        raise KeyError(f"unknown object class {name!r}; Table I has: {', '.join(CLASSES)}")
    return name


def assigned_grasps(name: str) -> frozenset[str]:
    """The grasp types Table I assigns to object class ``name``.

    Raises
    ------
    KeyError
        ``name`` is not one of the 20 classes (the message lists them).
    """
    return TABLE_I[_check_class(name)]


def grasp_index(grasp: str) -> int:
    """Column of ``grasp`` in a score array (0 power, 1 pinch, 2 tripod).

    Raises
    ------
    KeyError
        ``grasp`` is not one of :data:`GRASPS`.
    """
    try:
        return GRASPS.index(grasp)
    except ValueError:
        raise KeyError(f"unknown grasp type {grasp!r}; expected one of {GRASPS}") from None


def grasp_targets(classes: Iterable[str]) -> np.ndarray:
    """The one-vs-all targets of each head: ``(n, 3)`` bool, ``[i, j]`` = grasp ``GRASPS[j]`` suits ``classes[i]``.

    Raises
    ------
    KeyError
        A class name is not in Table I.
    """
    rows = {c: [g in s for g in GRASPS] for c, s in TABLE_I.items()}
    names = list(classes)
    for c in set(names):
        _check_class(c)
    return np.array([rows[c] for c in names], dtype=bool).reshape(len(names), len(GRASPS))


def is_correct(grasp: str, name: str) -> bool:
    """The paper's rule for one decision: ``grasp`` is one of the types assigned to class ``name``."""
    return grasp_index(grasp) >= 0 and grasp in assigned_grasps(name)


def paper_rule_correct(decisions: Sequence[int] | np.ndarray, classes: Sequence[str]) -> np.ndarray:
    """The paper's rule, vectorised: ``decisions[i]`` (a column index into :data:`GRASPS`) is assigned to ``classes[i]``.

    Returns
    -------
    ndarray of bool, shape (n,)

    Raises
    ------
    ValueError
        ``decisions`` and ``classes`` differ in length, or a decision is not 0, 1 or 2.
    """
    d = np.asarray(decisions)
    if d.ndim != 1 or len(d) != len(classes):
        raise ValueError(f"decisions must be 1-D and as long as classes ({len(classes)}), got shape {d.shape}")
    if len(d) and (d.min() < 0 or d.max() >= len(GRASPS)):
        raise ValueError(f"decisions must be column indices 0..{len(GRASPS) - 1}")
    targets = grasp_targets(classes)
    return targets[np.arange(len(d)), d.astype(np.intp)]
