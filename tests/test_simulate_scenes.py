"""Scenes in the simulator (dvsgrasp synth --scene): clutter, the table, a hand, the distance, and their truth."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dvsgrasp.evaluate import merge_selection, selection_results, write_selection_report
from dvsgrasp.simulate import ClutterConfig, build_benchmark, compose_scene, read_manifest, read_target_events


def test_a_scene_is_a_pure_function_of_its_random_stream_and_says_what_it_holds():
    a = compose_scene("pen", 0, "front", 0, np.random.default_rng(5), ClutterConfig(p_hand=1.0, max_others=2))
    b = compose_scene("pen", 0, "front", 0, np.random.default_rng(5), ClutterConfig(p_hand=1.0, max_others=2))
    np.testing.assert_array_equal(a[0].image, b[0].image)
    np.testing.assert_array_equal(a[1], b[1])
    tex, target, contents = a
    assert a[2] == b[2] and contents["hand"] is True and len(contents["others"]) <= 2
    assert target.shape == tex.image.shape and 0 < target.mean() < 0.2
    # the scene covers the whole canvas (the table), the target is where the texture was drawn around the origin
    assert tex.drawn[0] < tex.extent[0] and tex.drawn[3] > tex.extent[3]
    assert tex.image.std() > 0.05 and (tex.image < 0.99).mean() > 0.9


@pytest.fixture(scope="module")
def scene_benchmark(tmp_path_factory):
    out = tmp_path_factory.mktemp("scenes")
    rows = build_benchmark(out, seed=1, classes=["pen", "can"], instances=1, rotation_step=90.0, workers=1,
                           progress=False, scene="mixed")
    return out, rows


def test_mixed_scenes_carry_their_truth_per_window_and_per_event(scene_benchmark):
    out, rows = scene_benchmark
    assert rows == read_manifest(out / "manifest.jsonl") and len(rows) == 2 * 2 * 3
    scenes = [r for r in rows if "scene" in r]
    assert 0 < len(scenes) < len(rows)  # mixed: some of each
    info = json.loads((out / "benchmark.json").read_text())
    assert info["scene"] == "mixed" and info["clutter"]["max_others"] == 3
    for r in rows:
        on = read_target_events(out, r)
        if "scene" not in r:
            assert on is None
            continue
        s = r["scene"]
        assert len(on) == r["n_events"] and len(s["target_share"]) == r["n_events"] // 2000
        for k, share in enumerate(s["target_share"]):
            assert share == pytest.approx(on[k * 2000:(k + 1) * 2000].mean(), abs=1e-4)
        assert 0.0 < np.mean(s["target_share"]) < 1.0 and set(s) >= {"scale", "hand", "others", "table_edge"}


def test_the_same_seed_gives_the_same_scenes(scene_benchmark, tmp_path):
    out, rows = scene_benchmark
    again = build_benchmark(tmp_path, seed=1, classes=["pen"], instances=1, rotation_step=90.0, workers=1,
                            progress=False, scene="mixed")
    for r in again:
        assert r == next(x for x in rows if x["file"] == r["file"])
        assert (tmp_path / r["file"]).read_bytes() == (out / r["file"]).read_bytes()


def test_the_selection_is_measured_against_the_truth_and_shards_merge_exactly(scene_benchmark, tmp_path):
    out, rows = scene_benchmark
    whole = selection_results(out)
    parts = [selection_results(out, rows[:5]), selection_results(out, rows[5:])]
    merged = merge_selection(parts)
    flat = lambda r: [x for g in sorted(r["sums"]) for n in sorted(r["sums"][g]) for x in r["sums"][g][n]]  # noqa: E731
    assert sorted(merged["sums"]) == sorted(whole["sums"]) and flat(merged) == pytest.approx(flat(whole))
    assert selection_results(out, workers=2) == whole  # one task per recording, merged in order: the same sums
    t = whole["table"]["all"]
    assert t["all events"]["target_kept"] == 1.0 and t["selection"]["windows"] == t["all events"]["windows"] > 0
    for m in t.values():
        assert all(0.0 <= m[k] <= 1.0 for k in ("target_kept", "precision", "iou", "box_iou", "flagged"))
    assert t["selection"]["precision"] >= t["all events"]["precision"] - 1e-9
    paths = write_selection_report(whole, tmp_path)
    assert "| all | selection |" in open(paths[0]).read()


def test_an_unknown_scene_is_refused(tmp_path):
    with pytest.raises(ValueError, match="scene must be one of"):
        build_benchmark(tmp_path, classes=["pen"], instances=1, rotation_step=90.0, workers=1, progress=False,
                        scene="messy")


def test_the_table_edges_axis_follows_the_angle_convention():
    from scipy import ndimage

    from dvsgrasp.orientation import angle_error

    cfg = ClutterConfig(max_others=0, p_hand=0.0, p_edge=1.0, texture_contrast=0.0)
    tex, target, contents = compose_scene("pen", 0, "front", 0, np.random.default_rng(3), cfg)
    assert -90.0 <= contents["table_edge_deg"] < 90.0
    # the edge's pixels (the strong step in reflectance, away from the pen) lie along that axis
    g = np.hypot(ndimage.sobel(tex.image, 0), ndimage.sobel(tex.image, 1))
    g[ndimage.binary_dilation(target, iterations=20)] = 0.0
    edge = g > 0.5 * g.max()
    rows, cols = np.nonzero(edge)  # row = y up, col = x
    x, y = cols - cols.mean(), rows - rows.mean()
    w, v = np.linalg.eigh(np.cov(x, y))
    dx, dy = v[:, 1]
    axis = np.degrees(np.arctan2(-dx, dy))  # degrees from +y, counter-clockwise
    assert angle_error(axis, contents["table_edge_deg"]) < 3.0


def test_held_scenes_are_a_hand_and_the_target_alone_as_the_held_clutter_draws_them(tmp_path):
    from dvsgrasp.io import read_events
    from dvsgrasp.simulate import HELD

    kw = dict(seed=1, classes=["pen"], instances=1, rotation_step=90.0, workers=1, progress=False)
    held = build_benchmark(tmp_path / "held", scene="held", **kw)
    same = build_benchmark(tmp_path / "same", scene="cluttered", clutter=HELD, **kw)
    assert len(held) == len(same) == 2 * 3
    for a, b in zip(held, same):
        s = a["scene"]
        assert s["scene"] == "held" and b["scene"]["scene"] == "cluttered"
        assert s["hand"] is True and s["others"] == [] and s["table_edge"] is False and s["scale"] == 1.0
        ea, eb = read_events(tmp_path / "held" / a["file"]).events, read_events(tmp_path / "same" / b["file"]).events
        np.testing.assert_array_equal(ea, eb)
