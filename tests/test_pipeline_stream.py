"""The streaming pipeline: chunk-size invariance, event accounting, bad streams, the hand."""

import numpy as np
import pytest

from dvsgrasp.events import EVENT_DTYPE, make_events
from dvsgrasp.hand import SimulatedHand
from dvsgrasp.pipeline import Pipeline, PipelineConfig


class FixedModel:
    """A stand-in classifier: its scores depend on the input frame, deterministically."""

    def predict(self, x):
        x = np.asarray(x, dtype=np.float64).reshape(len(x), -1)
        m = x.mean(axis=1)
        return np.stack([0.1 + 0 * m, 0.98 - 0 * m, 0.2 + m], axis=1).astype(np.float32)


def _bar_stream(n_windows=6, angle_deg=30.0, seed=0, n=2000):
    """Events on the outline of a bar leaning at angle_deg, plus a little background noise."""
    rng = np.random.default_rng(seed)
    total = n * n_windows
    u = rng.uniform(-30, 30, total)  # along the axis
    v = rng.choice([-6.0, 6.0], total) + rng.normal(0, 0.5, total)  # the two long edges
    th = np.radians(angle_deg)
    x = 64 + u * -np.sin(th) + v * np.cos(th)
    y = 64 + u * np.cos(th) + v * np.sin(th)
    noise = rng.random(total) < 0.03
    x[noise] = rng.uniform(0, 127, noise.sum())
    y[noise] = rng.uniform(0, 127, noise.sum())
    t = np.cumsum(rng.integers(5, 50, total))
    return make_events(t, np.clip(np.rint(x), 0, 127), np.clip(np.rint(y), 0, 127), rng.integers(0, 2, total))


def _run(events, chunk_sizes, seed=0, **cfg):
    pipe = Pipeline((128, 128), PipelineConfig(**cfg), model=FixedModel(), hand=SimulatedHand())
    rng = np.random.default_rng(seed)
    out, i = [], 0
    while i < len(events):
        k = int(rng.choice(chunk_sizes))
        out += pipe.feed(events[i : i + k])
        i += k
    return pipe, out, pipe.finish()


def test_same_events_in_any_chunk_sizes_give_identical_decisions():
    ev = _bar_stream()
    ref_pipe, ref, ref_final = _run(ev, [len(ev)])
    for sizes, seed in (([1, 7, 333], 1), ([1999, 2000, 2001], 2), ([50_000], 3)):
        pipe, got, final = _run(ev, sizes, seed)
        assert [w.to_json() for w in got] == [w.to_json() for w in ref]
        assert final.to_json() == ref_final.to_json()
        assert pipe.stats.to_json() == ref_pipe.stats.to_json()
    assert len(ref) == 6 and all(w.reliable for w in ref)


def test_a_clear_bar_issues_one_command_with_its_angle():
    pipe, windows, final = _run(_bar_stream(angle_deg=30.0), [4096])
    assert final.issued and final.grasp == "pinch"
    assert abs(final.angle_deg - 30.0) < 5.0
    hand = pipe.hand
    assert [c.type for c in hand.commands] == ["rotate_wrist", "set_grasp"]
    assert hand.state == {"angle_deg": final.angle_deg, "grasp": "pinch"}
    # window k holds events [kN, (k+1)N): its times are its first and last event's
    ev = _bar_stream(angle_deg=30.0)
    n = pipe.config.n_events
    assert [(w.t_start_us, w.t_end_us) for w in windows] == [
        (int(ev["t"][k * n]), int(ev["t"][(k + 1) * n - 1])) for k in range(len(windows))]


def test_every_event_is_counted():
    ev = _bar_stream(n_windows=3)
    ev = np.concatenate([ev, ev[:500]])  # 500 more events whose timestamps go back in time
    bad = make_events([ev["t"][-1] + 10], [500], [3], [1])  # outside the sensor
    pipe = Pipeline((128, 128), model=FixedModel())
    pipe.feed(ev)
    pipe.feed(bad)
    s = pipe.stats
    assert s.received == len(ev) + 1
    assert s.dropped_invalid == 501
    assert s.received == s.used + s.dropped_invalid + s.dropped_noise + s.pending
    assert s.windows == 3 and s.pending == 0


def test_degenerate_windows_abstain_and_never_raise():
    one_pixel = make_events(np.arange(4000), np.full(4000, 5), np.full(4000, 9), np.ones(4000))
    pipe = Pipeline((128, 128), PipelineConfig(noise_filter=False), model=FixedModel())
    windows = pipe.feed(one_pixel)
    assert len(windows) == 2 and not any(w.reliable for w in windows)
    assert all(w.grasp is None and w.angle_deg is None for w in windows)
    final = pipe.finish()
    assert not final.issued and "reliable" in final.reason
    assert pipe.feed(np.zeros(0, dtype=EVENT_DTYPE)) == []


def test_memory_stays_bounded_over_a_long_stream():
    ev = _bar_stream(n_windows=2)
    pipe = Pipeline((128, 128), model=FixedModel())
    for k in range(30):
        chunk = ev.copy()
        chunk["t"] += k * int(ev["t"][-1] + 1)
        pipe.feed(chunk[:3001])
    assert pipe._buf.nbytes == 2000 * EVENT_DTYPE.itemsize
    assert len(pipe.fuser._recent) <= pipe.config.fuse_windows
    assert pipe.stats.windows == 30 * 3001 // 2000


def test_feed_rejects_foreign_dtypes():
    from dvsgrasp.errors import FormatError

    with pytest.raises(FormatError, match="Pipeline.feed: expected an event array"):
        Pipeline((128, 128), model=FixedModel()).feed(np.zeros((10, 4)))


def test_rearm_gives_one_command_per_approach_in_a_long_stream():
    first = _bar_stream(n_windows=5, angle_deg=30.0, seed=1)
    second = _bar_stream(n_windows=5, angle_deg=-45.0, seed=2)
    second["t"] += int(first["t"][-1]) + 2_000_000  # the next approach, two seconds later
    stream = np.concatenate([first, second])
    once = Pipeline((128, 128), PipelineConfig(), model=FixedModel())
    once.feed(stream)
    assert len(once.commands) == 1  # files: one command until finish()
    live = Pipeline((128, 128), PipelineConfig(rearm_us=1_000_000), model=FixedModel(), hand=SimulatedHand())
    live.feed(stream)
    angles = [c.angle_deg for c in live.commands]
    assert len(angles) == 2 and abs(angles[0] - 30) < 5 and abs(angles[1] + 45) < 5
    assert [c.type for c in live.hand.commands] == ["rotate_wrist", "set_grasp"] * 2
