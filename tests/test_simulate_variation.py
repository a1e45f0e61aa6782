"""Viewing distance, hand speed and a reach varied per recording (dvsgrasp synth --size-range, --speed-range,
--approach): the factors and what they change."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dvsgrasp.io import read_events
from dvsgrasp.simulate import build_benchmark, read_manifest

_KW = dict(seed=3, classes=["pen"], instances=1, rotation_step=90.0, workers=1, progress=False)


def _length(path) -> float:
    """The object's length in the image (sensor pixels): the 2–98 % extent along the principal axis of the pixels
    that fire at least twice in a window (not the noise's), the median over the recording's windows."""
    ev = read_events(path).events
    lengths = []
    for k in range(len(ev) // 2000):
        w = ev[2000 * k : 2000 * (k + 1)]
        img = np.zeros((128, 128), int)
        np.add.at(img, (w["y"], w["x"]), 1)
        ys, xs = np.nonzero(img >= 2)
        xy = np.stack([xs, ys], 1).astype(np.float64)
        xy -= xy.mean(0)
        along = xy @ np.linalg.eigh(np.cov(xy.T))[1][:, -1]
        lengths.append(np.percentile(along, 98) - np.percentile(along, 2))
    return float(np.median(lengths))


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    """The plain build (no size range) the sized ones are compared with: (folder, manifest rows)."""
    out = tmp_path_factory.mktemp("plain")
    return out, build_benchmark(out, **_KW)


def _factor_build(out, plain_dir, plain, option: str, key: str, bounds: tuple[float, float]) -> list[dict]:
    """Build with ``option=bounds``; check what every factor option promises: the manifest and benchmark.json say it,
    one draw per recording within the bounds, the plain build's files and axes (returns the rows)."""
    rows = build_benchmark(out, **{option: bounds}, **_KW)
    assert rows == read_manifest(out / "manifest.jsonl")
    assert json.loads((out / "benchmark.json").read_text())[option] == list(bounds)
    assert option not in json.loads((plain_dir / "benchmark.json").read_text())
    factors = [r[key] for r in rows]
    assert all(bounds[0] <= f <= bounds[1] for f in factors) and len(set(factors)) == len(factors)
    for p, r in zip(plain, rows):
        assert key not in p and r["file"] == p["file"] and r["axis_deg"] == p["axis_deg"]
    return rows


def test_a_size_build_records_each_recordings_factor_and_scales_the_object_by_it(tmp_path, plain):
    plain_dir, plain = plain
    sized = _factor_build(tmp_path / "sized", plain_dir, plain, "size_range", "size", (0.5, 2.0))
    for p, s in zip(plain, sized):
        if s["size"] < 1.3:  # larger ones may reach past the border, which cuts their length
            ratio = _length(tmp_path / "sized" / s["file"]) / _length(plain_dir / p["file"])
            assert ratio == pytest.approx(s["size"], rel=0.1)


@pytest.mark.parametrize("option, key", [("size_range", "size"), ("speed_range", "speed")])
def test_a_factor_of_one_leaves_every_recording_file_as_the_plain_build(tmp_path, plain, option, key):
    plain_dir, _ = plain
    rows = build_benchmark(tmp_path / "one", **{option: (1.0, 1.0)}, **_KW)
    assert all(r[key] == 1.0 for r in rows)
    for r in rows:  # each factor has its own random stream: the motion and the noise are drawn as before
        assert (tmp_path / "one" / r["file"]).read_bytes() == (plain_dir / r["file"]).read_bytes()


def test_a_size_range_is_refused_when_it_is_not_a_range_or_the_view_is_a_scene(tmp_path):
    for bad in [(2.0, 0.5), (0.0, 2.0), (0.5, 20.0), (0.5, 1.0, 2.0)]:
        with pytest.raises(ValueError, match="size_range"):
            build_benchmark(tmp_path / "bad", size_range=bad, **_KW)
    with pytest.raises(ValueError, match="clean scene"):  # a scene draws its own distance
        build_benchmark(tmp_path / "bad", size_range=(0.5, 2.0), scene="mixed", **_KW)


def test_synth_size_range_option(tmp_path, capsys):
    from dvsgrasp.cli import main

    out = tmp_path / "s"
    assert main(["synth", str(out), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1", "--size-range", "0.5", "2"]) == 0
    rows = read_manifest(out)
    assert len(rows) == 4 and all(0.5 <= r["size"] <= 2.0 for r in rows)
    capsys.readouterr()
    for bad in (["--size-range", "0", "2"], ["--size-range", "0.5", "2", "--scene", "cluttered"]):
        assert main(["synth", str(tmp_path / "x"), *bad, "--no-progress"]) == 2
        assert "--size-range" in capsys.readouterr().err


def _window_ms(path) -> float:
    """The median time span (ms) of a recording's 2000-event windows."""
    t = read_events(path).events["t"]
    n = len(t) // 2000
    return float(np.median([(t[2000 * k + 1999] - t[2000 * k]) / 1e3 for k in range(n)]))


def test_a_speed_build_records_each_recordings_factor_and_slower_hands_make_longer_windows(tmp_path, plain):
    plain_dir, plain = plain
    slow = _factor_build(tmp_path / "slow", plain_dir, plain, "speed_range", "speed", (0.05, 0.3))
    for p, s in zip(plain, slow):
        # a hand 3-20 times slower sweeps the edges 3-20 times more slowly: windows last at least twice as long
        assert _window_ms(tmp_path / "slow" / s["file"]) > 2.0 * _window_ms(plain_dir / p["file"])


def test_a_speed_range_is_refused_when_it_is_not_a_range_and_the_cli_takes_it(tmp_path, capsys):
    for bad in [(0.3, 0.05), (0.0, 1.0), (0.5, 6.0), (0.5,)]:
        with pytest.raises(ValueError, match="speed_range"):
            build_benchmark(tmp_path / "bad", speed_range=bad, **_KW)
    from dvsgrasp.cli import main

    out = tmp_path / "s"
    assert main(["synth", str(out), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1", "--speed-range", "0.5", "2", "--scene", "mixed"]) == 0
    rows = read_manifest(out)
    assert len(rows) == 4 and all(0.5 <= r["speed"] <= 2.0 for r in rows)
    capsys.readouterr()
    for bad in (["0", "2"], ["2", "0.5"], ["0.5", "6"]):  # the library's limits: 0.01 <= LO <= HI <= 5
        assert main(["synth", str(tmp_path / "x"), "--speed-range", *bad, "--no-progress"]) == 2
        assert "--speed-range" in capsys.readouterr().err


def test_a_reach_looms_the_object_as_its_time_to_contact_says_and_ends_at_four_times(tmp_path):
    from dvsgrasp.simulate import MAX_APPROACH_GROWTH, MotionConfig, simulate_recording

    tau = 0.3
    rec = simulate_recording("can", 0, "front", 20.0, 3, min_events=24000, motion=MotionConfig(time_to_contact_s=tau))
    ev = rec.events
    spans, growth = [], []
    for k in range(len(ev) // 2000):
        w = ev[2000 * k : 2000 * (k + 1)]
        spans.append(np.percentile(w["y"], 98) - np.percentile(w["y"], 2))  # the can stands upright: its height
        growth.append(1.0 / (1.0 - float(w["t"].mean()) * 1e-6 / tau))
    assert growth[-1] > 1.3 and spans[-1] / spans[0] == pytest.approx(growth[-1] / growth[0], rel=0.15)
    # a short time to contact: the recording stops once the image has grown four times, events or not
    short = simulate_recording("can", 0, "front", 20.0, 3, min_events=10**6, motion=MotionConfig(time_to_contact_s=0.1))
    assert short.meta["duration_us"] <= 0.1 * (1 - 1 / MAX_APPROACH_GROWTH) * 1e6
    for bad in (0.0, -1.0, 0.001):  # 1 ms: the reach would end before its first frame
        with pytest.raises(ValueError, match="time_to_contact_s"):
            MotionConfig(time_to_contact_s=bad)


def test_an_approach_build_records_each_recordings_time_to_contact_and_the_cli_takes_it(tmp_path, plain, capsys):
    plain_dir, plain = plain
    rows = _factor_build(tmp_path / "reach", plain_dir, plain, "approach_range", "time_to_contact_s", (0.2, 1.0))
    assert all((tmp_path / "reach" / r["file"]).read_bytes() != (plain_dir / r["file"]).read_bytes() for r in rows)
    for bad in [(1.0, 0.2), (0.0, 1.0), (0.2, 100.0), (0.5,)]:
        with pytest.raises(ValueError, match="approach_range"):
            build_benchmark(tmp_path / "bad", approach_range=bad, **_KW)
    from dvsgrasp.cli import main

    out = tmp_path / "s"
    assert main(["synth", str(out), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1", "--approach", "0.3", "2"]) == 0
    assert all(0.3 <= r["time_to_contact_s"] <= 2.0 for r in read_manifest(out))
    capsys.readouterr()
    for bad in (["0", "2"], ["0.5", "100", "--scene", "held"]):
        assert main(["synth", str(tmp_path / "x"), "--approach", *bad, "--no-progress"]) == 2
        assert "--approach" in capsys.readouterr().err


@pytest.mark.filterwarnings("ignore:.*fewer than 8 full windows")  # a short reach may end at the fourfold growth
def test_a_reach_in_a_scene_brings_the_target_and_its_surroundings_nearer(tmp_path):
    kw = {**_KW, "classes": ["thumb_drive"], "rotation_step": 180.0, "min_windows": 8}
    rows = build_benchmark(tmp_path / "r", scene="cluttered", approach_range=(0.2, 0.2), **kw)
    still = build_benchmark(tmp_path / "s", scene="cluttered", **kw)
    per_window = ("target_share", "target_box")
    checked = 0
    for r, s in zip(rows, still):
        assert r["time_to_contact_s"] == 0.2
        # the same scene (its objects, the hand, the table, the distance), only nearer over time
        assert {k: v for k, v in r["scene"].items() if k not in per_window} == {
            k: v for k, v in s["scene"].items() if k not in per_window}
        # the target's box grows as the reach says: by 1 / (1 - t/τ) at each window's middle event
        t = read_events(tmp_path / "r" / r["file"]).events["t"]
        boxes = r["scene"]["target_box"]
        ks = [k for k, b in enumerate(boxes) if b is not None and min(b[:2]) > 1 and max(b[2:]) < 126]  # clear of the border
        diag = {k: np.hypot(boxes[k][2] - boxes[k][0], boxes[k][3] - boxes[k][1]) for k in ks}
        growth = {k: 1.0 / (1.0 - t[2000 * k + 1000] * 1e-6 / 0.2) for k in ks}
        if len(ks) >= 3 and growth[ks[-1]] / growth[ks[0]] > 1.15:
            checked += 1
            slope = np.polyfit(np.log([growth[k] for k in ks]), np.log([diag[k] for k in ks]), 1)[0]
            # size ∝ growth; a little faster, since a window's box also spans the edges' sweep, which speeds up
            assert 0.8 <= slope <= 1.7, (slope, diag, growth)
    assert checked >= 1
    again = build_benchmark(tmp_path / "again", scene="cluttered", approach_range=(0.2, 0.2), **kw)
    assert [(tmp_path / "r" / r["file"]).read_bytes() for r in rows] == [
        (tmp_path / "again" / r["file"]).read_bytes() for r in again]
    from dvsgrasp.cli import main

    assert main(["synth", str(tmp_path / "cli"), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--scene", "held", "--approach", "0.3", "2", "--no-progress", "--workers", "1"]) == 0
    assert all("scene" in r and 0.3 <= r["time_to_contact_s"] <= 2.0 for r in read_manifest(tmp_path / "cli"))
