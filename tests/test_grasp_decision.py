"""The decision rules (dvsgrasp.grasp.decide): the paper's arg-max and the grasp most likely applicable."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import dvsgrasp.grasp._decision as decision_module
from dvsgrasp.grasp import CLASSES, GRASPS, TABLE_I, decide, paper_rule_correct
from dvsgrasp.pipeline import Fuser, PipelineConfig, WindowDecision


def test_the_docstring_examples_run():
    assert doctest.testmod(decision_module).failed == 0


def test_table_i_has_no_power_only_class():
    """The rule rests on this: wherever power is applicable, tripod is too."""
    assert all("tripod" in TABLE_I[c] for c in CLASSES if "power" in TABLE_I[c])


def test_the_applicable_rule_is_never_worse_than_argmax_under_the_papers_rule():
    rng = np.random.default_rng(0)
    s = rng.random((5000, 3))
    s[::7, 0] = 1.0  # saturated power heads, the ties of docs/grasp.md
    a, _ = decide(s, "argmax")
    b, pb = decide(s, "applicable")
    assert not (b == GRASPS.index("power")).any()
    assert (b[a == GRASPS.index("pinch")] == GRASPS.index("pinch")).all()  # a pinch decision stays pinch
    for c in CLASSES:
        ok_a = paper_rule_correct(a, [c] * len(s))
        ok_b = paper_rule_correct(b, [c] * len(s))
        assert (ok_b >= ok_a).all(), c
    assert np.allclose(pb, np.where(b == 1, s[:, 1], np.maximum(s[:, 0], s[:, 2])))


def test_unknown_rule_and_bad_shapes_are_refused():
    with pytest.raises(ValueError, match="rule must be one of"):
        decide([0.1, 0.2, 0.3], "vote")
    with pytest.raises(ValueError, match="shape"):
        decide(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="grasp_rule"):
        PipelineConfig(grasp_rule="vote")


def _window(k, scores):
    return WindowDecision(window=k, t_start_us=k, t_end_us=k + 1, n_events=2000, n_used=2000, angle_deg=10.0,
                          reliable=True, grasp=None, scores=dict(zip(GRASPS, scores)), confidence=0.0)


def test_the_fuser_decides_and_agrees_by_its_configured_rule():
    power_heavy = [0.99, 0.01, 0.97]  # a bottle-like window: power and tripod both confident
    for rule, expected in (("argmax", "power"), ("applicable", "tripod")):
        fuser = Fuser(PipelineConfig(grasp_rule=rule, min_evidence=None))  # the three-window rule: a command at the third
        issued = [fuser.add(_window(k, power_heavy)) for k in range(3)]
        d = issued[-1]
        assert d is not None and d.issued and d.grasp == expected and d.agreement == 1.0
        assert d.confidence == pytest.approx(0.99)


def test_pinch_first_decides_pinch_where_its_head_says_yes_and_else_as_applicable():
    rng = np.random.default_rng(1)
    s = rng.random((5000, 3))
    b, pb = decide(s, "pinch_first")
    a, pa = decide(s, "applicable")
    pinch = GRASPS.index("pinch")
    says_pinch = s[:, pinch] >= decision_module.PINCH_FIRST_AT
    assert (b[says_pinch] == pinch).all() and np.array_equal(pb[says_pinch], s[says_pinch, pinch])
    assert np.array_equal(b[~says_pinch], a[~says_pinch]) and np.array_equal(pb[~says_pinch], pa[~says_pinch])
    assert not (b == GRASPS.index("power")).any()  # as applicable: power is never the answer
    # the fuser's evidence reads the same probabilities as the applicable rule's
    assert np.array_equal(decision_module.rule_scores(s, "pinch_first"), decision_module.rule_scores(s, "applicable"))


def test_one_rows_decision_is_the_arrays_decision():
    # the pipeline's single-row path (Python floats) gives what the array path gives, ties and every rule included
    import numpy as np

    from dvsgrasp.grasp import DECISION_RULES, decide

    rng = np.random.default_rng(0)
    rows = np.concatenate([rng.random((300, 3)), np.round(rng.random((300, 3)) * 4) / 4,  # many exact ties
                           [[0.5, 0.5, 0.5], [0.0, 0.0, 0.0], [1.0, 0.5, 1.0], [0.2, 0.5, 0.1]]])
    for rule in DECISION_RULES:
        many_idx, many_p = decide(rows, rule)
        for k, row in enumerate(rows):
            idx, p = decide(row, rule)
            assert idx.shape == p.shape == () and idx.dtype == many_idx.dtype and p.dtype == np.float64
            assert (int(idx), float(p)) == (int(many_idx[k]), float(many_p[k]))
            assert (int(decide(list(row), rule)[0]), float(decide(tuple(row), rule)[1])) == (int(idx), float(p))
