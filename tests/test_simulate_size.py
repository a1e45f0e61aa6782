"""Viewing distance varied per recording (dvsgrasp synth --size-range): the size factor and what it changes."""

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


def test_a_size_build_records_each_recordings_factor_and_scales_the_object_by_it(tmp_path):
    plain = build_benchmark(tmp_path / "plain", **_KW)
    sized = build_benchmark(tmp_path / "sized", size_range=(0.5, 2.0), **_KW)
    assert sized == read_manifest(tmp_path / "sized" / "manifest.jsonl")
    assert json.loads((tmp_path / "sized" / "benchmark.json").read_text())["size_range"] == [0.5, 2.0]
    assert "size_range" not in json.loads((tmp_path / "plain" / "benchmark.json").read_text())
    sizes = [r["size"] for r in sized]
    assert all(0.5 <= s <= 2.0 for s in sizes) and len(set(sizes)) == len(sizes)  # one draw per recording
    for p, s in zip(plain, sized):
        assert "size" not in p and s["file"] == p["file"] and s["axis_deg"] == p["axis_deg"]
        if s["size"] < 1.3:  # larger ones may reach past the border, which cuts their length
            ratio = _length(tmp_path / "sized" / s["file"]) / _length(tmp_path / "plain" / p["file"])
            assert ratio == pytest.approx(s["size"], rel=0.1)


def test_a_size_factor_of_one_leaves_every_byte_as_the_plain_build(tmp_path):
    build_benchmark(tmp_path / "plain", **_KW)
    rows = build_benchmark(tmp_path / "one", size_range=(1.0, 1.0), **_KW)
    assert all(r["size"] == 1.0 for r in rows)
    for r in rows:  # the size has its own random stream: the motion and the noise are drawn as before
        assert (tmp_path / "one" / r["file"]).read_bytes() == (tmp_path / "plain" / r["file"]).read_bytes()
    with pytest.raises(ValueError):
        build_benchmark(tmp_path / "bad", size_range=(2.0, 0.5), **_KW)


def test_synth_size_range_option(tmp_path, capsys):
    from dvsgrasp.cli import main

    out = tmp_path / "s"
    assert main(["synth", str(out), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1", "--size-range", "0.5", "2"]) == 0
    rows = read_manifest(out)
    assert len(rows) == 4 and all(0.5 <= r["size"] <= 2.0 for r in rows)
    capsys.readouterr()
    assert main(["synth", str(tmp_path / "x"), "--size-range", "0", "2", "--no-progress"]) == 2
    assert "--size-range" in capsys.readouterr().err
