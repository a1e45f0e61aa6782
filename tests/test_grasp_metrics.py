"""Table III metrics: the paper's rule, exact-set, per-head and calibration."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp.grasp import (
    SEEN_CLASSES,
    UNSEEN_CLASSES,
    calibration_curve,
    constant_scores,
    exact_set_accuracy,
    exact_set_ceiling,
    expected_calibration_error,
    grasp_metrics,
    grasp_targets,
    paper_rule_accuracy,
    per_head_balanced_accuracy,
)
from dvsgrasp.grasp._metrics import decision_confusion


def test_constant_tripod_games_the_paper_rule_but_not_the_set_metrics():
    unseen = list(UNSEEN_CLASSES) * 3
    seen = list(SEEN_CLASSES) * 3
    assert paper_rule_accuracy(constant_scores(len(unseen)), unseen) == 1.0
    assert paper_rule_accuracy(constant_scores(len(seen)), seen) == pytest.approx(11 / 15)
    m = grasp_metrics(constant_scores(len(unseen)), unseen)
    assert m["exact_set"] == pytest.approx(1 / 5)  # only table_tennis_bat is {tripod}
    assert m["head_balanced_accuracy"]["power"] == 0.5 and m["head_balanced_accuracy"]["pinch"] == 0.5
    assert grasp_metrics(constant_scores(len(seen)), seen)["exact_set"] == 0.0


def test_exact_set_ceiling_counts_sets_training_never_showed():
    # no seen class is tripod-only, so the bat is out of reach; the other four unseen sets occur in training
    assert exact_set_ceiling(SEEN_CLASSES, UNSEEN_CLASSES) == pytest.approx(4 / 5)
    assert exact_set_ceiling(SEEN_CLASSES, ["table_tennis_bat"] * 3 + ["fork"]) == pytest.approx(1 / 4)
    assert exact_set_ceiling(SEEN_CLASSES, SEEN_CLASSES) == 1.0
    assert exact_set_ceiling(["pen"], ["marker", "can"]) == pytest.approx(1 / 2)


def test_perfect_scores():
    classes = ["can", "pen", "fork", "table_tennis_bat"]
    t = grasp_targets(classes).astype(np.float32)
    m = grasp_metrics(t, classes)
    assert m["paper_rule"] == m["exact_set"] == 1.0 and m["ece"] == 0.0
    assert all(v == 1.0 for v in m["head_accuracy"].values())
    flipped = 1.0 - t
    assert grasp_metrics(flipped, classes)["exact_set"] == 0.0
    assert exact_set_accuracy(t > 0.5, classes) == 1.0
    assert np.isnan(paper_rule_accuracy(np.zeros((0, 3)), []))


def test_balanced_accuracy_counts_both_labels():
    classes = ["can"] * 9 + ["pen"]
    sets = np.zeros((10, 3), bool)
    sets[:, 0] = True  # power head says yes everywhere
    bal = per_head_balanced_accuracy(sets, classes)
    assert bal[0] == pytest.approx(0.5)  # recall 1 on cans, 0 on the pen
    assert bal[1] == pytest.approx(0.5)  # pinch: never says yes


def test_calibration():
    classes = ["can"] * 50 + ["pen"] * 50
    rng = np.random.default_rng(0)
    t = grasp_targets(classes).astype(float)
    # scores of 0.8 for every positive and 0.2 for every negative: ECE = 0.2
    s = np.where(t > 0, 0.8, 0.2)
    assert expected_calibration_error(s, classes) == pytest.approx(0.2)
    c = calibration_curve(s, classes, bins=10)
    assert c["count"].sum() == 300 and c["count"][8] == 150 and c["count"][2] == 150
    assert c["frequency"][8] == 1.0 and np.isnan(c["frequency"][5])
    noisy = np.clip(t + rng.normal(0, 0.01, t.shape), 0, 1)
    assert expected_calibration_error(noisy, classes) < 0.05


def test_confusion():
    s = np.array([[0.9, 0.1, 0.2], [0.1, 0.2, 0.9], [0.1, 0.9, 0.2]])
    conf = decision_confusion(s, ["can", "can", "pen"], ["can", "pen"])
    np.testing.assert_array_equal(conf, [[1, 0, 1], [0, 1, 0]])
    with pytest.raises(ValueError, match="shape"):
        paper_rule_accuracy(np.zeros((2, 2)), ["can", "pen"])
