"""The DVS simulator: the pixel model's physics, the objects' ground truth, the benchmark's files."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from dvsgrasp import EVENT_DTYPE, validate_events
from dvsgrasp.simulate import (
    AXIS_DEFINITION,
    CLASSES,
    GRASPS_BY_CLASS,
    UNSEEN_CLASSES,
    DvsSensor,
    SensorConfig,
    build_benchmark,
    read_manifest,
    render_object,
    rotations,
    simulate_events,
    simulate_recording,
    wrap_angle,
)

H = W = 128


def _ideal(**kw) -> SensorConfig:
    """A noiseless sensor without mismatch, fast enough that the low-pass does not matter."""
    base = dict(threshold_mismatch=0.0, cutoff_hz=1e6, refractory_us=0)
    base.update(kw)
    return SensorConfig(**base).noiseless()


def _edge_frames(v_px_s: float, dark: float, duration_s: float, rate_hz: float = 1000.0, into_dark: bool = True):
    """A vertical edge between white and ``dark`` moving right at ``v_px_s`` (area-sampled, so sub-pixel)."""
    times = np.arange(0, int(duration_s * 1e6) + 1, int(1e6 / rate_hz))
    xs = np.arange(W)

    def frame(t_us: int) -> np.ndarray:
        x0 = 20.0 + v_px_s * t_us * 1e-6
        cover = np.clip(x0 - xs, 0.0, 1.0)  # fraction of each pixel left of the edge
        left, right = (dark, 1.0) if into_dark else (1.0, dark)
        row = cover * left + (1 - cover) * right
        return np.broadcast_to(row, (H, W)).copy()

    return [frame(t) for t in times], times


@pytest.mark.parametrize("into_dark, polarity", [(True, 0), (False, 1)])
def test_moving_edge_gives_the_expected_rate_and_polarity(into_dark, polarity):
    v, dark, dur = 200.0, 0.2, 0.25
    cfg = _ideal(threshold_on=0.2, threshold_off=0.2)
    frames, times = _edge_frames(v, dark, dur, into_dark=into_dark)
    ev = simulate_events(frames, times, cfg, seed=3).events
    assert len(ev) > 0 and np.all(ev["p"] == polarity)
    # Each pixel the edge sweeps changes by |ln(dark)|, i.e. |ln dark| / C crossings on average.
    expected_rate = v * H * abs(np.log(dark + cfg.dark_intensity)) / 0.2
    measured_rate = len(ev) / dur
    assert measured_rate == pytest.approx(expected_rate, rel=0.08)
    # and the events follow the edge: mean x grows at v
    t = ev["t"] * 1e-6
    slope = np.polyfit(t, ev["x"].astype(float), 1)[0]
    assert slope == pytest.approx(v, rel=0.1)


def test_static_scene_gives_only_noise_at_its_configured_rate():
    cfg = SensorConfig(leak_rate_hz=0.5, shot_noise_rate_hz=0.5, hot_pixels=0)
    frame = np.full((H, W), 1.0)
    frame[40:80, 50:60] = 0.3  # a still object: no events from it
    times = np.arange(0, 2_000_001, 10_000)
    ev = simulate_events([frame] * len(times), times, cfg, seed=1).events
    expected = H * W * (0.5 + 0.5) * 2.0
    assert abs(len(ev) - expected) < 4 * np.sqrt(expected)
    on_fraction = ev["p"].mean()  # leak is ON only, shot noise half ON
    assert on_fraction == pytest.approx(0.75, abs=0.02)
    quiet = simulate_events([frame] * len(times), times, cfg.noiseless(), seed=1).events
    assert len(quiet) == 0


def test_hot_pixels_fire_at_their_rate_and_stay_put():
    cfg = SensorConfig(leak_rate_hz=0.0, shot_noise_rate_hz=0.0, hot_pixels=2, hot_pixel_rate_hz=50.0)
    frame = np.ones((H, W))
    times = np.arange(0, 4_000_001, 100_000)
    ev = simulate_events([frame] * len(times), times, cfg, seed=5).events
    pixels = set(zip(ev["x"].tolist(), ev["y"].tolist()))
    assert len(pixels) == 2
    assert 0.5 * 50 * 4 * 2 < len(ev) < 1.5 * 50 * 4 * 2
    other = simulate_events([frame] * len(times), times, cfg, seed=5).events
    assert set(zip(other["x"].tolist(), other["y"].tolist())) == pixels  # a chip's fixed pattern


def test_refractory_period_is_respected_everywhere():
    cfg = SensorConfig(refractory_us=800, leak_rate_hz=2.0, shot_noise_rate_hz=2.0, hot_pixels=5, hot_pixel_rate_hz=400.0)
    frames, times = _edge_frames(300.0, 0.05, 0.2)
    ev = simulate_events(frames, times, cfg, seed=2).events
    pix = ev["y"].astype(np.int64) * W + ev["x"]
    order = np.lexsort((ev["t"], pix))
    same = pix[order][1:] == pix[order][:-1]
    gaps = np.diff(ev["t"][order])[same]
    assert len(gaps) > 1000  # many pixels fire several times
    assert gaps.min() >= 800
    # and the period costs events: without it there are more
    free = simulate_events(frames, times, replace(cfg, refractory_us=0), seed=2).events
    assert len(free) > len(ev)


def test_several_events_per_pixel_per_frame_are_spread_between_frames():
    cfg = _ideal(threshold_on=0.25, threshold_off=0.25)
    a = np.ones((H, W))
    b = a.copy()
    b[10, 20] = np.exp(-1.1)  # one pixel darkens by 1.1 log units within one 1 ms frame
    ev = simulate_events([a, b], [0, 1000], cfg, seed=0).events
    # 1.1 / 0.25 = 4.4 thresholds: 4 or 5 crossings depending on where the pixel's memory started
    assert len(ev) in (4, 5) and np.all(ev["p"] == 0)
    assert np.all((ev["x"] == 20) & (ev["y"] == 10))
    assert np.all((ev["t"] > 0) & (ev["t"] <= 1000))
    # evenly spaced by one threshold's share of the frame interval (linear interpolation)
    assert np.allclose(np.diff(ev["t"]), 0.25 / 1.1 * 1000, atol=1.5)


def test_same_seed_same_bytes_and_conventions():
    rec_a = simulate_recording("scissors", 1, "back", 35.0, seed=7)
    rec_b = simulate_recording("scissors", 1, "back", 35.0, seed=7)
    assert rec_a.events.tobytes() == rec_b.events.tobytes()
    rec_c = simulate_recording("scissors", 1, "back", 35.0, seed=8)
    assert rec_c.events.tobytes() != rec_a.events.tobytes()
    ev = rec_a.events
    assert ev.dtype == EVENT_DTYPE
    validate_events(ev, (W, H))  # sorted t, coordinates inside the sensor, p in {0, 1}
    assert len(ev) >= 8000 and rec_a.meta["axis_deg"] == 35.0


def _principal_axis_deg(x: np.ndarray, y: np.ndarray, weights: np.ndarray | None = None) -> float:
    """Angle of the principal axis, degrees from +y, counter-clockwise positive, in [−90, 90)."""
    w = np.ones_like(x, dtype=float) if weights is None else weights
    mx, my = np.average(x, weights=w), np.average(y, weights=w)
    cov = np.cov(np.stack([x - mx, y - my]), aweights=w)
    vals, vecs = np.linalg.eigh(cov)
    dx, dy = vecs[:, np.argmax(vals)]
    return wrap_angle(np.degrees(np.arctan2(-dx, dy)))


def test_y_is_up_and_the_axis_follows_the_convention():
    # a pen leaning with its top to the left is positive: its events' principal axis says so
    for rot in (-40.0, 0.0, 30.0):
        ev = simulate_recording("pen", 0, "front", rot, seed=0).events
        est = _principal_axis_deg(ev["x"].astype(float), ev["y"].astype(float))
        err = (est - rot + 90) % 180 - 90
        assert abs(err) < 8, (rot, est)
    # y up: an object drawn in the upper rows gives events with large y
    frames = [np.ones((H, W)), np.ones((H, W))]
    frames[1][100:110, 10:20] = 0.2
    ev = simulate_events(frames, [0, 1000], _ideal(), seed=0).events
    assert ev["y"].min() >= 100 and ev["x"].max() < 20


@pytest.mark.parametrize("name", CLASSES)
def test_every_class_renders_with_its_grasp_axis_along_y(name):
    images = []
    for instance in range(3):
        for pose in ("front", "back"):
            tex = render_object(name, instance, pose, seed=0)
            img = tex.image
            assert img.dtype == np.float32 and img.min() < 0.7 and img.max() == pytest.approx(1.0)
            mass = 1.0 - img
            rows, cols = np.nonzero(mass > 0.05)
            # the silhouette's principal axis is the drawn grasp axis (+y), and it is longer than wide
            sil = (mass > 0.05).astype(float)[rows, cols]
            assert abs(_principal_axis_deg(cols.astype(float), rows.astype(float), sil)) < 6
            assert np.ptp(rows) > 1.15 * np.ptp(cols)
            images.append(img)
    # instances differ, and the two sides of an instance differ
    assert not np.allclose(images[0], images[2]) and not np.allclose(images[0], images[4])
    assert not np.allclose(images[0], images[1])
    assert name in AXIS_DEFINITION


def test_taxonomy_copy():
    assert len(CLASSES) == 20
    assert UNSEEN_CLASSES == {"fork", "pan", "comb", "table_tennis_bat", "spoon"}
    assert GRASPS_BY_CLASS["bottle"] == ("power", "tripod")
    assert GRASPS_BY_CLASS["spoon"] == ("pinch", "tripod")
    assert GRASPS_BY_CLASS["pen"] == ("pinch",)
    assert GRASPS_BY_CLASS["table_tennis_bat"] == ("tripod",)


def test_rotations():
    assert len(rotations(5.0)) == 37 and rotations(5.0)[0] == -90.0 and rotations(5.0)[-1] == 90.0
    assert rotations(90.0) == [-90.0, 0.0, 90.0]
    with pytest.raises(ValueError):
        rotations(0.0)


def test_build_benchmark_writes_files_and_manifest_last(tmp_path):
    from dvsgrasp.io import read_events

    out = tmp_path / "bench"
    sheet = tmp_path / "sheet.png"
    rows = build_benchmark(out, seed=3, classes=["fork", "wallet"], instances=1, rotation_step=90.0, workers=1,
                           contact_sheet=sheet, progress=False)
    assert len(rows) == 2 * 1 * 2 * 3
    assert rows == read_manifest(out)
    assert not (out / "manifest.jsonl.tmp").exists()
    keys = {"file", "class", "instance", "pose", "rotation_deg", "axis_deg", "grasps", "split", "seed", "n_events",
            "duration_us"}
    for row in rows:
        assert set(row) == keys
        assert -90 <= row["axis_deg"] < 90 and row["axis_deg"] == wrap_angle(row["rotation_deg"])
        assert row["grasps"] == sorted(GRASPS_BY_CLASS[row["class"]])
        assert row["split"] == ("unseen" if row["class"] == "fork" else "seen")
        rec = read_events(out / row["file"])
        assert (rec.width, rec.height) == (128, 128)
        assert len(rec) == row["n_events"] >= 4 * 2000
        assert rec.events["t"][-1] <= row["duration_us"]
        with open(out / row["file"], "rb") as f:
            head = f.read(2000)
        assert head.startswith(b"#!AER-DAT2.0") and b"DVS128" in head
    info = json.loads((out / "benchmark.json").read_text())
    assert info["n_recordings"] == len(rows) and info["seed"] == 3
    assert sheet.stat().st_size > 1000
    # same seed → the same events (the files' headers carry the creation time, the events do not)
    again = build_benchmark(tmp_path / "again", seed=3, classes=["wallet"], instances=1, rotation_step=90.0,
                            workers=1, progress=False)
    a = read_events(out / again[0]["file"]).events
    b = read_events(tmp_path / "again" / again[0]["file"]).events
    assert a.tobytes() == b.tobytes()


def test_synth_command(tmp_path, capsys):
    from dvsgrasp.cli import main

    out = tmp_path / "b"
    assert main(["synth", str(out), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1"]) == 0
    rows = read_manifest(out)
    assert len(rows) == 2 * 2 and {r["pose"] for r in rows} == {"front", "back"}
    assert "wrote 4 recordings" in capsys.readouterr().out
    assert main(["synth", str(tmp_path / "x"), "--classes", "teapot", "--no-progress"]) == 2
    assert "teapot" in capsys.readouterr().err


def test_bad_inputs_raise():
    with pytest.raises(ValueError):
        render_object("teapot", 0)
    with pytest.raises(ValueError):
        render_object("pen", 0, "side")
    sensor = DvsSensor(SensorConfig())
    with pytest.raises(ValueError):
        sensor.step(np.ones((H, W)), 1000)
    sensor.reset(np.ones((H, W)), 0)
    with pytest.raises(ValueError):
        sensor.step(np.ones((H, W)), 0)
    with pytest.raises(ValueError):
        sensor.step(np.ones((10, 10)), 1000)
    with pytest.raises(ValueError):
        SensorConfig(threshold_on=0.0)


def test_simulating_only_the_pixels_that_can_change_loses_nothing():
    from dvsgrasp.viz import event_counts

    kw = dict(min_events=10**9, max_duration_s=0.08)  # the same frames for both
    fast = simulate_recording("pan", 1, "back", 20.0, seed=0, **kw)
    full = simulate_recording("pan", 1, "back", 20.0, seed=0, track_pixels=False, **kw)
    assert len(fast) == pytest.approx(len(full), rel=0.005) and len(full) > 5000
    a = sum(event_counts(fast.events, (W, H))).astype(float).ravel()
    b = sum(event_counts(full.events, (W, H))).astype(float).ravel()
    assert np.corrcoef(a, b)[0, 1] > 0.999


def test_read_manifest_derives_grasps_and_split_from_table_i_and_refuses_what_disagrees(tmp_path):
    import json

    from dvsgrasp.errors import CorruptDataError

    base = {"file": "a.aedat", "class": "fork", "instance": 0, "pose": "front", "axis_deg": 10.0}

    def write(*rows, raw=None):
        (tmp_path / "manifest.jsonl").write_text(raw if raw is not None else "".join(json.dumps(r) + "\n" for r in rows))
        return read_manifest(tmp_path)

    (row,) = write(base)
    assert row["grasps"] == ["pinch", "tripod"] and row["split"] == "unseen"  # Table I, the paper's unseen five
    assert write({**base, "class": "can"})[0] == {**base, "class": "can", "grasps": ["power", "tripod"], "split": "seen"}
    for bad, message in (({**base, "grasps": ["power"]}, "disagree with Table I"),
                         ({**base, "split": "seen"}, "split 'seen' disagrees"),
                         ({**base, "class": "teapot"}, "not in Table I"),
                         ({**base, "pose": "side"}, "pose 'side'"),
                         ({k: v for k, v in base.items() if k != "axis_deg"}, "lacks axis_deg")):
        with pytest.raises(CorruptDataError, match=message):
            write(bad)
    with pytest.raises(CorruptDataError, match="line 1 is not JSON"):
        write(raw="{not json\n")
    with pytest.raises(CorruptDataError, match="no recordings"):
        write(raw="\n")
