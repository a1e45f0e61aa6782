import numpy as np

from dvsgrasp.bench import ba_filter_loop
from dvsgrasp.events import make_events
from dvsgrasp.windows import BackgroundActivityFilter


def test_reference_loop_filter_agrees_with_the_vectorised_one_across_batches(accel):
    rng = np.random.default_rng(3)
    n = 3000
    t = np.cumsum(rng.integers(0, 40, n))
    x = np.clip(np.rint(64 + 20 * np.sin(t / 3e3) + rng.normal(0, 2, n)), 0, 127)
    y = np.clip(np.rint(64 + rng.normal(0, 3, n)), 0, 127)
    noise = rng.random(n) < 0.2
    x[noise] = rng.integers(0, 128, noise.sum())
    y[noise] = rng.integers(0, 128, noise.sum())
    ev = make_events(t, x, y, rng.integers(0, 2, n))
    fast = BackgroundActivityFilter((128, 128), dt_us=2000)
    last = np.full((130, 130), np.iinfo(np.int64).min // 2, dtype=np.int64)
    for lo, hi in ((0, 1000), (1000, 1001), (1001, 3000)):
        # at the batch's support time (2 ms, or a tenth of a longer batch's span)
        np.testing.assert_array_equal(fast.mask(ev[lo:hi]), ba_filter_loop(ev[lo:hi], last, fast.support_us(ev[lo:hi])))


def test_bench_reports_startup_and_keeps_a_history_line_per_run(tmp_path):
    import json

    from dvsgrasp.bench import run_bench

    for _ in range(2):
        res = run_bench(tmp_path, repeat=1, reference=False, echo=lambda s: None)
    assert 0 < res["startup_s"] < 30 and 0 < res["first_window_s"] < 60
    lines = [json.loads(x) for x in (tmp_path / "bench_history.jsonl").read_text().splitlines()]
    assert lines[-1]["first_window_s"] == res["first_window_s"]
    assert len(lines) == 2 and all(set(x["total_median_ms"]) == set(res["sets"]) for x in lines)
    assert "Start-up" in (tmp_path / "bench.md").read_text()
    # time to command: event time from each recording's first event to its command, kept in the history too
    t = res["sets"]["synthetic (6 classes)"]["time_to_command_ms"]
    assert len(t["per_recording"]) == 6 and t["median"] is not None and t["median"] > 0
    assert lines[-1]["time_to_command_ms"]["synthetic (6 classes)"] == t["median"]
    assert "time to command" in (tmp_path / "bench.md").read_text()
    # which implementation of the hot loops ran is part of every result
    from dvsgrasp import _accel

    assert res["loops"] == lines[-1]["loops"] == _accel.name() and f"hot loops: {_accel.name()}" in (
        tmp_path / "bench.md").read_text()
