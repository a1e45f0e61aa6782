"""Windows (temporal ROI), the background-activity filter and the hot-pixel mask."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp.events import Recording, make_events
from dvsgrasp.windows import (
    BackgroundActivityFilter,
    background_activity_filter,
    count_windows,
    drop_pixels,
    hot_pixel_mask,
    time_windows,
)


def _random_events(n=5000, w=32, h=24, seed=0, t_max=200_000):
    rng = np.random.default_rng(seed)
    return make_events(np.sort(rng.integers(0, t_max, n)), rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, 2, n))


def _ba_loop(ev, w, h, dt, last=None):
    """The per-event loop of jAER's BackgroundActivityFilter: stamp the 8 neighbours, check your own cell.
    ``last`` (updated in place) carries the memory from one batch to the next."""
    last = np.full((h + 2, w + 2), -(10**15), dtype=np.int64) if last is None else last
    keep = np.zeros(len(ev), dtype=bool)
    for i, (t, x, y) in enumerate(zip(ev["t"].tolist(), ev["x"].tolist(), ev["y"].tolist())):
        keep[i] = t - last[y + 1, x + 1] <= dt
        own = last[y + 1, x + 1]
        last[y : y + 3, x : x + 3] = t
        last[y + 1, x + 1] = own
    return keep


def test_count_windows_are_consecutive_slices():
    ev = _random_events(n=4500)
    ws = list(count_windows(ev, 2000))
    assert [k for k, _ in ws] == [0, 1]
    assert all(np.array_equal(w, ev[k * 2000 : (k + 1) * 2000]) for k, w in ws)
    ws = list(count_windows(Recording(ev, 32, 24), 2000, partial=True))
    assert [len(w) for _, w in ws] == [2000, 2000, 500]
    with pytest.raises(ValueError):
        list(count_windows(ev, 0))


def test_time_windows_cover_fixed_spans_including_empty_ones():
    ev = make_events([0, 5, 9, 30, 31], [0] * 5, [0] * 5, [1] * 5)
    ws = list(time_windows(ev, 10))
    assert [k for k, _ in ws] == [0, 1, 2]
    assert [list(w["t"]) for _, w in ws] == [[0, 5, 9], [], []]
    ws = list(time_windows(ev, 10, partial=True))
    assert [list(w["t"]) for _, w in ws][-1] == [30, 31]
    ws = list(time_windows(ev, 10, start_us=-5, partial=True))
    assert [list(w["t"]) for _, w in ws][:2] == [[0], [5, 9]]


@pytest.mark.parametrize("dt", [0, 500, 5_000, 50_000])
def test_background_activity_filter_matches_the_per_event_loop(dt, accel):
    ev = _random_events(seed=dt)
    assert np.array_equal(background_activity_filter(ev, (32, 24), dt, return_mask=True), _ba_loop(ev, 32, 24, dt))


def test_streaming_filter_equals_filtering_the_whole_stream(accel):
    ev = _random_events(n=7000, seed=3)
    whole = background_activity_filter(ev, (32, 24), 3000, return_mask=True)
    f = BackgroundActivityFilter((32, 24), 3000, span_share=None)  # a fixed support time
    parts = np.concatenate([f.mask(w) for _, w in count_windows(ev, 999, partial=True)])
    assert np.array_equal(parts, whole)
    f.reset()
    assert np.array_equal(f.mask(ev), whole)


def test_a_slow_window_gets_a_longer_support_time_and_the_loops_answer_at_it(accel):
    f = BackgroundActivityFilter((32, 24))  # the defaults: 10 ms, or a tenth of a window's span, at most 100 ms
    span = lambda us: make_events([0, us], [0, 1], [0, 0], [1, 1])  # noqa: E731
    assert [f.support_us(span(us)) for us in (20_000, 100_000, 300_000, 2_000_000)] == [10_000, 10_000, 30_000, 100_000]
    assert BackgroundActivityFilter((32, 24), span_share=None).support_us(span(300_000)) == 10_000
    # a longer fixed support than the cap is kept, not cut back
    assert BackgroundActivityFilter((32, 24), 200_000).support_us(span(20_000)) == 200_000
    # a stream of fast windows (about 50 ms: 10 ms), slow ones (about 500 ms: 50 ms) and one of two seconds (the
    # cap, 100 ms): the memory spans them, each window at its own support time, as the per-event loop gives it
    t = np.concatenate([np.sort(np.random.default_rng(5).integers(0, 100_000, 4000)),
                        100_000 + np.sort(np.random.default_rng(6).integers(0, 1_000_000, 4000)),
                        1_200_000 + np.sort(np.random.default_rng(7).integers(0, 2_000_000, 2000))])
    rng = np.random.default_rng(8)
    ev = make_events(t, rng.integers(0, 32, len(t)), rng.integers(0, 24, len(t)), rng.integers(0, 2, len(t)))
    f.reset()
    last = np.full((26, 34), -(10**15), dtype=np.int64)
    dts = []
    for _, w in count_windows(ev, 2000):
        dts.append(f.support_us(w))
        assert np.array_equal(f.mask(w), _ba_loop(w, 32, 24, dts[-1], last))
    assert dts[:2] == [10_000, 10_000] and all(40_000 < d < 60_000 for d in dts[2:4]) and dts[4] == 100_000
    with pytest.raises(ValueError):
        BackgroundActivityFilter((32, 24), span_share=-0.1)


def test_filter_drops_isolated_events_keeps_supported_ones_and_never_wraps_rows(accel):
    # an edge pixel (x = 31) and the next row's first pixel (x = 0) are not neighbours
    ev = make_events([0, 10, 20, 30, 40], [31, 0, 5, 6, 20], [3, 4, 10, 10, 10], [1, 1, 1, 0, 1])
    keep = background_activity_filter(ev, (32, 24), 1000, return_mask=True)
    assert keep.tolist() == [False, False, False, True, False]
    # a pixel does not support itself (a hot pixel alone is removed)
    hot = make_events(np.arange(0, 100, 10), [7] * 10, [7] * 10, [1] * 10)
    assert len(background_activity_filter(hot, (32, 24), 1000)) == 0
    assert len(background_activity_filter(hot[:0], (32, 24), 1000)) == 0


def test_filter_rejects_events_outside_the_sensor(accel):
    with pytest.raises(ValueError):
        BackgroundActivityFilter((4, 4), 100).mask(make_events([0], [4], [0], [1]))


def test_hot_pixel_mask_finds_a_lone_busy_pixel_but_not_a_moving_edge():
    rng = np.random.default_rng(1)
    n = 3000
    # a vertical edge sweeping right: every pixel it crosses fires a few times, with its neighbours
    t = np.sort(rng.integers(0, 1_000_000, n))
    x = (t // 40_000).astype(int)
    y = rng.integers(0, 24, n)
    hot_t = np.sort(rng.integers(0, 1_000_000, 400))
    ev = make_events(np.concatenate([t, hot_t]), np.concatenate([x, np.full(400, 30)]),
                     np.concatenate([y, np.full(400, 2)]), np.ones(n + 400))
    ev = ev[np.argsort(ev["t"], kind="stable")]
    mask = hot_pixel_mask(ev, (32, 24))
    assert mask.shape == (24, 32)
    assert np.argwhere(mask).tolist() == [[2, 30]]
    kept = drop_pixels(ev, mask)
    assert len(kept) == n and not ((kept["x"] == 30) & (kept["y"] == 2)).any()


def test_the_compiled_filter_gives_numpys_answer_on_a_real_stream_window_by_window(pen_recording_path):
    from dvsgrasp import _accel
    from dvsgrasp.io import read_events

    if not _accel.BUILT:
        pytest.skip("the optional compiled loops were not built (no C compiler at install time)")
    rec = read_events(pen_recording_path)
    out = {}
    for on in (True, False):
        before = _accel.use(on)
        try:
            f = BackgroundActivityFilter(rec.sensor_size)  # the pipeline's: memory across windows, slow windows longer
            out[on] = (np.concatenate([f.mask(w) for _, w in count_windows(rec.events, 2000, partial=True)]),
                       f._support.copy())
        finally:
            _accel.use(before)
    assert np.array_equal(out[True][0], out[False][0]) and np.array_equal(out[True][1], out[False][1])
    assert 0.3 < out[True][0].mean() < 1.0  # it drops noise, not everything


def test_the_compiled_filter_refuses_a_bad_layout():
    from dvsgrasp import _accel

    if not _accel.BUILT:
        pytest.skip("the optional compiled loops were not built (no C compiler at install time)")
    ev = make_events([0, 1], [1, 2], [1, 1], [1, 1])
    support = np.zeros(6 * 6, dtype=np.int64)
    with pytest.raises(ValueError):  # records shorter than their fields
        _accel._compiled.ba_filter(ev, 4, 0, 8, 10, support, 6, 10, np.empty(2, dtype=bool))
    with pytest.raises(ValueError):  # an offset whose sum with the field's size would overflow
        _accel._compiled.ba_filter(ev, 13, 2**63 - 4, 8, 10, support, 6, 10, np.empty(2, dtype=bool))
    with pytest.raises(ValueError):  # an event beyond the memory's canvas
        _accel._compiled.ba_filter(make_events([0], [9], [9], [1]), ev.dtype.itemsize, 0, 8, 10, support, 6, 10,
                                   np.empty(1, dtype=bool))
