"""Realism measures, and the simulator's defaults against the real DVS128 pen recording."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp import Recording, make_events
from dvsgrasp.simulate import simulate_recording
from dvsgrasp.simulate._realism import supported_mask, window_stats


def test_support_needs_a_neighbour_within_the_time():
    # (t, x, y): a lone event, a pair of neighbours 5 ms apart, a pair 20 ms apart, a same-pixel repeat
    ev = make_events(
        [0, 1000, 6000, 30000, 50000, 60000, 60500],
        [10, 50, 51, 90, 91, 120, 120],
        [10, 50, 51, 90, 90, 5, 5],
        [1, 1, 0, 1, 1, 0, 0],
    )
    sup = supported_mask(ev, 128, 128, support_us=10_000)
    # the neighbour at (51, 51) supports nothing before it, is supported by (50, 50);
    # 20 ms is too long; the same pixel is not a neighbour
    assert sup.tolist() == [False, False, True, False, False, False, False]


def test_window_stats_on_a_known_window():
    pytest.importorskip("skimage", reason="the realism measures need scikit-image ([realism] extra)")
    # 2000 events on a 3-px-wide vertical band, 20 ms long, 60 % ON
    rng = np.random.default_rng(0)
    n = 2000
    t = np.sort(rng.integers(0, 20_000, n))
    x = 40 + rng.integers(0, 3, n)
    y = rng.integers(10, 110, n)
    p = (np.arange(n) % 5) < 3
    rec = Recording(make_events(t, x, y, p), 128, 128)
    st = window_stats(rec)
    assert len(st["duration_ms"]) == 1
    assert st["duration_ms"][0] == pytest.approx((t[-1] - t[0]) / 1e3)
    assert st["rate_hz"][0] == pytest.approx(n / ((t[-1] - t[0]) * 1e-6))
    assert st["on_fraction"][0] == pytest.approx(0.6)
    assert st["noise_fraction"][0] < 0.05  # only the first events lack a history
    assert 2.0 <= st["edge_thickness_px"][0] <= 3.5


@pytest.mark.real
def test_simulated_pen_falls_in_the_real_pen_range(pen_recording_path):
    pytest.importorskip("skimage", reason="the realism measures need scikit-image ([realism] extra)")
    from dvsgrasp import read_events

    real = window_stats(read_events(pen_recording_path))
    moving = real["duration_ms"] <= 100.0
    sims = [window_stats(simulate_recording("pen", i, pose, rot, seed=0))
            for i in (0, 1) for pose in ("front", "back") for rot in (-60.0, 30.0)]
    for key in ("noise_fraction", "on_fraction", "edge_thickness_px", "events_per_pixel"):
        lo, hi = np.nanpercentile(real[key][moving], [5, 95])
        sim_median = np.nanmedian(np.concatenate([s[key] for s in sims]))
        assert lo <= sim_median <= hi, (key, lo, sim_median, hi)
    # the simulated pen is slower than this (fast-swung) real one, but within the real window durations
    lo, hi = np.percentile(real["duration_ms"], [5, 95])
    assert lo <= np.median(np.concatenate([s["duration_ms"] for s in sims])) <= hi
