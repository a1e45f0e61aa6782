from dvsgrasp.evaluate._decisions import choose_default, held_out_rows, sweep_fusion
from dvsgrasp.pipeline import PipelineConfig, WindowDecision


def _w(k, angle, grasp, p):
    scores = {"power": 0.05, "pinch": 0.05, "tripod": 0.05, grasp: p}
    return WindowDecision(k, k, k + 1, 2000, 2000, angle, True, grasp, scores, p)


def _row(cls, inst, split, axis, grasps):
    return {"class": cls, "instance": inst, "split": split, "axis_deg": axis, "grasps": grasps}


def test_held_out_rows_are_the_last_seen_instance_and_all_unseen():
    rows = [_row("pen", i, "seen", 0, ["pinch"]) for i in range(3)] + [_row("fork", i, "unseen", 0, ["pinch", "tripod"]) for i in range(2)]
    got = held_out_rows(rows)
    assert [(r["class"], r["instance"]) for r in got] == [("pen", 2), ("fork", 0), ("fork", 1)]


def test_sweep_counts_wrong_grasp_and_wrong_angle_and_the_choice_is_cautious():
    rows = [_row("pen", 0, "seen", 30.0, ["pinch"]), _row("can", 0, "seen", 0.0, ["power", "tripod"]),
            _row("fork", 0, "unseen", -60.0, ["pinch", "tripod"])]
    windows = [
        [_w(k, 30.0 + k, "pinch", 0.97) for k in range(4)],  # right
        [_w(0, 0.0, "pinch", 0.75)] + [_w(k, 0.0, "power", 0.96) for k in range(1, 5)],  # one bad window first
        [_w(k, -20.0, "tripod", 0.9) for k in range(4)],  # wrong angle
    ]
    grid = {"min_confidence": (0.7, 0.95), "max_spread_deg": (10.0,), "min_windows": (1, 3), "min_agreement": (0.8,)}
    res = sweep_fusion(windows, rows, PipelineConfig(), grid)
    by = {(r["min_confidence"], r["min_windows"], r["split"]): r for r in res}
    loose = by[(0.7, 1, "seen")]
    assert loose["issued"] == 2 and loose["wrong_grasp"] == 1  # the can got "pinch" from its first window
    strict = by[(0.7, 3, "seen")]
    assert strict["issued"] == 2 and strict["wrong"] == 0
    # time to command: from the approach's first event (window 0 starts at 0 µs) to the window that completed it
    assert loose["time_to_command_ms"] == 0.001 < strict["time_to_command_ms"]  # 3 windows take longer than 1
    assert by[(0.7, 3, "unseen")]["wrong_angle"] == 1
    assert by[(0.95, 3, "seen")]["issued"] == 1  # the can's mean power score stays below 0.95
    chosen = choose_default(res, "seen", max_wrong=0.0)
    assert (chosen["min_confidence"], chosen["min_windows"]) == (0.7, 3)


def test_the_trade_off_is_also_chosen_on_a_validation_split_and_reported_on_the_rest(tmp_path):
    import json

    from dvsgrasp.evaluate import evaluate_decisions
    from dvsgrasp.evaluate._decisions import GRID, SEEN_TEST, VALIDATION
    from dvsgrasp.simulate import build_benchmark

    data = tmp_path / "bench"
    build_benchmark(data, seed=2, classes=["pen", "bottle", "fork"], instances=2, rotation_step=90.0, workers=1,
                    progress=False)
    res = evaluate_decisions(data, tmp_path, progress=False)
    v = res["validation"]
    assert set(v["at_chosen"]) == {VALIDATION, SEEN_TEST, "unseen"} and set(v["chosen"]) == set(GRID)
    # front and back of the held-out seen instance add up to the seen split
    assert v["at_defaults"][VALIDATION]["approaches"] + v["at_defaults"][SEEN_TEST]["approaches"] == \
        res["at_defaults"]["seen"]["approaches"]
    assert json.loads((tmp_path / "decisions.json").read_text())["validation"]["chosen"] == v["chosen"]
    assert f"chosen on the validation split ({VALIDATION})" in (tmp_path / "decisions.md").read_text()
    # the sequential rule's sweep: the rule off (three windows) is its reference on every split (ratio 1), and its figure is written
    seq = res["sequential"]
    assert {r["min_evidence"] for r in seq} == {None, 6.9, 9.2, 13.8, 18.4}
    assert {r["split"] for r in seq} == {"seen", "unseen", VALIDATION, SEEN_TEST}
    assert "## Time to command: the sequential rule" in (tmp_path / "decisions.md").read_text()
    assert (tmp_path / "time_to_command.png").stat().st_size > 10_000
    # compute, then render: the pipeline run on two shards of the recordings, merged in either order, gives the
    # same report as the whole
    from dvsgrasp.evaluate import decision_windows, merge_decision_windows, write_decisions_report

    from dvsgrasp.simulate import read_manifest

    whole = decision_windows(data, progress=False)
    manifest = read_manifest(data)  # plain shards of the manifest: which recordings are held out is the whole's call
    a = decision_windows(data, rows=manifest[::2], progress=False)
    b = decision_windows(data, rows=manifest[1::2], progress=False)
    assert len(a.rows) + len(b.rows) == len(whole.rows) < len(manifest)
    for parts in ((a, b), (b, a)):
        out = tmp_path / f"merged_{parts[0] is b}"
        assert write_decisions_report(merge_decision_windows(parts), out) == res
        assert (out / "decisions.md").read_text() == (tmp_path / "decisions.md").read_text()
    # the replays on two processes give the same report
    assert write_decisions_report(whole, tmp_path / "two", workers=2) == res
    import pytest

    with pytest.raises(ValueError, match="share recordings"):
        merge_decision_windows([a, a])
