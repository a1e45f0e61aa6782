import math

import numpy as np
import pytest

from dvsgrasp.pipeline import Fuser, PipelineConfig, WindowDecision, axis_mean


def _w(k, angle, grasp="pinch", p=0.98, reliable=True):
    scores = {"power": 0.05, "pinch": 0.05, "tripod": 0.05}
    if grasp:
        scores[grasp] = p
    return WindowDecision(k, 1000 * k, 1000 * k + 999, 2000, 1900, angle if reliable else None, reliable,
                          grasp if p >= 0.5 else None, scores if reliable else {}, p)


def test_axis_mean_wraps_across_plus_minus_90():
    mean, spread = axis_mean([89.0, -89.0])
    assert abs(abs(mean) - 90.0) < 1e-6 or abs(mean + 90.0) < 1e-6
    assert spread < 2.0
    mean, spread = axis_mean([10.0, 20.0])
    assert mean == pytest.approx(15.0)
    assert -90 <= axis_mean([90.0])[0] < 90
    assert math.isnan(axis_mean([])[0])


def test_fuser_issues_once_when_recent_windows_agree():
    f = Fuser(PipelineConfig(min_windows=3, fuse_windows=5, min_evidence=None))  # the three-window rule alone
    assert f.add(_w(0, 30.0)) is None
    assert f.add(_w(1, 31.0)) is None
    d = f.add(_w(2, 29.0))
    assert d is not None and d.issued and d.grasp == "pinch"
    assert d.angle_deg == pytest.approx(30.0, abs=0.1)
    assert d.windows == (0, 1, 2)
    assert f.add(_w(3, 30.0)) is None  # one command per approach
    assert f.final() is d


def test_fuser_abstains_on_disagreeing_angles_and_says_why():
    f = Fuser(PipelineConfig())
    for k, a in enumerate([0.0, 40.0, -40.0, 10.0, 70.0]):
        assert f.add(_w(k, a)) is None
    d = f.final()
    assert not d.issued and d.grasp is None and "angles disagree" in d.reason


def test_fuser_abstains_on_low_confidence_and_unreliable_windows():
    f = Fuser(PipelineConfig())
    for k in range(5):  # decided (>= 0.5) but below the default min_confidence (0.6)
        f.add(_w(k, 5.0, p=0.55))
    assert "low confidence" in f.final().reason
    f.reset()
    for k in range(5):
        f.add(_w(k, 5.0, reliable=False))
    assert f.final().reason == "no window with a reliable orientation"
    f.reset()
    assert f.final().reason == "no complete window"


def test_fuser_abstains_when_grasps_disagree():
    # min_confidence 0.95 keeps the first three windows (2 of 3 agree) from commanding, so the final abstention
    # shows the disagreement
    f = Fuser(PipelineConfig(grasp_rule="argmax", min_confidence=0.95))
    for k, g in enumerate(["pinch", "power", "pinch", "power", "tripod"]):
        f.add(_w(k, 0.0, grasp=g))
    d = f.final()
    assert not d.issued and "disagree on the grasp" in d.reason
    # under the Table I rule power votes count for tripod (it fits wherever power does): power against tripod is
    # agreement there, disagreement under the arg-max
    votes = ["power", "tripod", "power", "tripod"]
    f = Fuser(PipelineConfig(grasp_rule="applicable", min_confidence=0.5, min_agreement=1.0))
    for k, g in enumerate(votes):
        f.add(_w(k, 0.0, grasp=g))
    d = f.final()
    assert d.issued and d.grasp == "tripod" and d.agreement == 1.0
    f = Fuser(PipelineConfig(grasp_rule="argmax", min_confidence=0.5, min_agreement=1.0))
    for k, g in enumerate(votes):
        f.add(_w(k, 0.0, grasp=g))
    d = f.final()
    assert not d.issued and "disagree on the grasp" in d.reason


def test_config_is_checked():
    with pytest.raises(ValueError):
        PipelineConfig(orientation="cnn")
    with pytest.raises(ValueError):
        PipelineConfig(min_windows=6, fuse_windows=5)


def test_paced_replay_keeps_every_event_and_waits_for_event_time():
    from dvsgrasp.events import make_events
    from dvsgrasp.pipeline import paced

    t = np.arange(0, 10_000, 10)  # 10 ms of events
    ev = make_events(t, t % 128, 0, 1)
    now = [0.0]
    slept = []

    def sleep(s):
        slept.append(s)
        now[0] += s

    parts = list(paced([ev[:400], ev[400:]], speed=2.0, clock=lambda: now[0], sleep=sleep))
    np.testing.assert_array_equal(np.concatenate(parts), ev)
    assert now[0] == pytest.approx((t[-1] - t[0]) / 1e6 / 2.0)  # half the event time at speed 2


def test_the_sequential_rule_commands_after_two_saturated_windows_not_one():
    cfg = PipelineConfig(min_windows=3, min_evidence=18.4)
    f = Fuser(cfg)
    assert f.add(_w(0, 30.0, p=1.0)) is None  # one window never commands: its angle cannot be checked
    d = f.add(_w(1, 31.0, p=1.0))
    assert d is not None and d.issued and d.n_windows == 2 and "sequential" in d.reason
    assert d.evidence == pytest.approx(2 * math.log((1 - 1e-4) / 1e-4), abs=1e-3)  # each window clipped
    assert PipelineConfig().min_evidence == pytest.approx(math.log(0.999 / 0.001), abs=0.01)  # the default: p = 0.999
    # without the sequential rule (min_evidence None) the fuser waits for the third window on the same windows
    f0 = Fuser(PipelineConfig(min_windows=3, min_evidence=None))
    assert f0.add(_w(0, 30.0, p=1.0)) is None and f0.add(_w(1, 31.0, p=1.0)) is None
    d0 = f0.add(_w(2, 30.0, p=1.0))
    assert d0.issued and d0.reason == "recent windows agree" and d0.evidence > d.evidence


def test_the_sequential_rule_keeps_the_confidence_and_angle_checks_and_weak_windows_wait():
    # 2 windows at 0.96: log-odds 3.18 each, 6.36 < 9.2: wait for the third window
    f = Fuser(PipelineConfig(min_evidence=9.2, min_confidence=0.95))
    assert f.add(_w(0, 30.0, p=0.96)) is None and f.add(_w(1, 30.0, p=0.96)) is None
    assert f.add(_w(2, 30.0, p=0.96)).reason == "recent windows agree"
    # enough evidence but below min_confidence: no command
    f = Fuser(PipelineConfig(min_evidence=4.0, min_confidence=0.95))
    for k in range(2):
        assert f.add(_w(k, 30.0, p=0.9)) is None
    assert "low confidence" in f.final().reason
    # saturated windows whose angles disagree: no command
    f = Fuser(PipelineConfig(min_evidence=9.2))
    assert f.add(_w(0, 30.0, p=1.0)) is None and f.add(_w(1, 60.0, p=1.0)) is None
    assert "angles disagree" in f.final().reason
    with pytest.raises(ValueError, match="min_evidence"):
        PipelineConfig(min_evidence=0.0)


def test_a_window_against_the_fused_grasp_subtracts_evidence():
    f = Fuser(PipelineConfig(min_evidence=9.0, min_agreement=0.5, min_confidence=0.5))
    f.add(_w(0, 30.0, grasp="pinch", p=1.0))
    f.add(_w(1, 30.0, grasp="power", p=0.6))  # its pinch score is 0.05: log-odds -2.94
    d = f.final()
    assert d.evidence == pytest.approx(math.log((1 - 1e-4) / 1e-4) + math.log(0.05 / 0.95), abs=1e-3)
