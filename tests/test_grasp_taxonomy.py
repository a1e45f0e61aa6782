"""Table I as data and the paper's correctness rule."""

from __future__ import annotations

import numpy as np
import pytest

import dvsgrasp
from dvsgrasp.grasp import (
    CLASSES,
    GRASPS,
    SEEN_CLASSES,
    TABLE_I,
    UNSEEN_CLASSES,
    assigned_grasps,
    grasp_targets,
    is_correct,
    paper_rule_correct,
)


def test_table_i_matches_the_paper():
    assert GRASPS == ("power", "pinch", "tripod")
    assert len(CLASSES) == 20 and len(set(CLASSES)) == 20
    groups: dict[frozenset, set] = {}
    for c, s in TABLE_I.items():
        groups.setdefault(s, set()).add(c)
    assert groups[frozenset({"power", "tripod"})] == {
        "bottle", "can", "container_tube", "drinking_glass", "jar", "wallet", "pan", "remote_controller", "umbrella",
    }
    assert groups[frozenset({"pinch", "tripod"})] == {"mobile_phone", "computer_mouse", "scissors", "comb", "fork", "spoon"}
    assert groups[frozenset({"pinch"})] == {"marker", "thumb_drive", "pen", "toy_car"}
    assert groups[frozenset({"tripod"})] == {"table_tennis_bat"}
    assert len(groups) == 4


def test_splits_and_public_names():
    assert set(UNSEEN_CLASSES) == {"fork", "pan", "comb", "table_tennis_bat", "spoon"}
    assert len(SEEN_CLASSES) == 15 and not set(SEEN_CLASSES) & set(UNSEEN_CLASSES)
    assert dvsgrasp.GRASPS is GRASPS and dvsgrasp.TABLE_I is TABLE_I
    with pytest.raises(TypeError):
        TABLE_I["pen"] = frozenset()  # read-only


def test_every_unseen_class_admits_tripod():
    # the reason the constant "always tripod" baseline must be reported next to the CNNs
    assert all("tripod" in TABLE_I[c] for c in UNSEEN_CLASSES)
    seen_tripod = sum("tripod" in TABLE_I[c] for c in SEEN_CLASSES)
    assert seen_tripod == 11  # 4 pinch-only classes of 15


def test_correctness_rule():
    assert is_correct("power", "bottle") and is_correct("tripod", "bottle") and not is_correct("pinch", "bottle")
    assert is_correct("pinch", "pen") and not is_correct("tripod", "pen")
    assert is_correct("tripod", "table_tennis_bat") and not is_correct("power", "table_tennis_bat")
    with pytest.raises(KeyError, match="unknown grasp"):
        is_correct("hook", "pen")
    with pytest.raises(KeyError, match="unknown object class"):
        assigned_grasps("teapot")
    d = np.array([0, 1, 2, 2])
    np.testing.assert_array_equal(paper_rule_correct(d, ["can", "can", "pen", "fork"]), [True, False, False, True])
    with pytest.raises(ValueError):
        paper_rule_correct([3], ["can"])


def test_grasp_targets():
    t = grasp_targets(["can", "pen", "fork", "table_tennis_bat"])
    np.testing.assert_array_equal(t, [[1, 0, 1], [0, 1, 0], [0, 1, 1], [0, 0, 1]])
    assert grasp_targets([]).shape == (0, 3)


def _fake_data():
    from dvsgrasp.grasp._dataset import GraspData

    rows = [(c, i, pose) for c in CLASSES for i in range(3) for pose in ("front", "back")]
    n = len(rows)
    return GraspData(
        np.zeros((n, 4, 4), np.float32), np.array([r[0] for r in rows]), np.array([r[1] for r in rows]),
        np.array([r[2] for r in rows]), np.arange(n), np.zeros(n, int), np.zeros(n), np.zeros(n), np.ones(n, bool),
    )


def test_class_folds_partition_the_seen_classes_and_mix_grasp_sets():
    from dvsgrasp.grasp._train import class_folds

    folds = class_folds(5)
    assert len(folds) == 5 and all(len(f) == 3 for f in folds)
    assert sorted(c for f in folds for c in f) == sorted(SEEN_CLASSES)
    assert all(len({TABLE_I[c] for c in f}) >= 2 for f in folds)
    assert class_folds(1) == [tuple(SEEN_CLASSES)]
    with pytest.raises(ValueError):
        class_folds(0)


def test_split_windows_with_held_out_classes():
    from dvsgrasp.grasp._train import split_windows

    d = _fake_data()
    m = split_windows(d)
    assert set(d.classes[m["test_unseen"]]) == set(UNSEEN_CLASSES)
    assert set(d.instances[m["test_seen"]]) == {2} and set(d.instances[m["train"]]) == {0, 1}
    held = ("bottle", "wallet", "scissors")
    h = split_windows(d, hold_out=held)
    assert set(d.classes[h["test_unseen"]]) == set(held)
    assert set(d.instances[h["test_unseen"]]) == {0, 1, 2}  # every instance of a held-out class
    assert not set(d.classes[h["train"] | h["test_seen"]]) & (set(held) | set(UNSEEN_CLASSES))
    assert not (h["train"] & h["test_seen"]).any()
    with pytest.raises(ValueError):
        split_windows(d, hold_out=("fork",))
