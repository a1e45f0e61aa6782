"""Objects turned out of the image plane (dvsgrasp synth --tilt): foreshortening and the truth that follows it."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dvsgrasp.orientation import angle_error, estimate_orientation
from dvsgrasp.orientation._pca import pca_axis
from dvsgrasp.simulate import build_benchmark, read_manifest, render_object, simulate_recording, tilt_texture


def _dark_pca_deg(image: np.ndarray) -> float:
    """The principal axis of a texture's dark pixels, degrees from +y (row = y up), counter-clockwise."""
    rows, cols = np.nonzero(image < 0.5)
    return pca_axis(cols.astype(np.float64), rows.astype(np.float64))[0]


@pytest.mark.parametrize("tilt, line", [(0.0, 10.0), (50.0, 0.0), (50.0, 90.0), (50.0, 40.0), (60.0, -35.0)])
def test_a_tilted_pen_is_foreshortened_across_the_tilt_line_and_its_axis_is_where_the_truth_says(tilt, line):
    tex = render_object("pen", 0)
    out, offset, _ = tilt_texture(tex, tilt, line)
    c = np.cos(np.radians(tilt))
    # the extent across the tilt line shrinks by cos(tilt); along it nothing changes
    if line == 0.0:
        assert out.extent[1] - out.extent[0] == pytest.approx(c * (tex.extent[1] - tex.extent[0]), rel=1e-6)
        assert out.extent[3] - out.extent[2] == pytest.approx(tex.extent[3] - tex.extent[2], rel=1e-6)
    if line == 90.0:
        assert out.extent[3] - out.extent[2] == pytest.approx(c * (tex.extent[3] - tex.extent[2]), rel=1e-6)
    # a line along or across the axis keeps the axis; in between the axis leans towards the tilt line
    assert (offset == pytest.approx(0.0, abs=1e-9)) == (line in (0.0, 90.0) or tilt == 0.0)
    assert angle_error(_dark_pca_deg(out.image), offset) < 1.5  # the drawn pen lies along the reported axis
    assert (np.sign(offset) == np.sign(line)) or offset == 0.0  # the axis turns towards the line it tilts about


def test_a_tilt_keeps_the_ink_and_a_scene_mask_moves_with_the_texture():
    tex = render_object("mobile_phone", 1)
    mask = tex.image < 0.9
    out, _, warped = tilt_texture(tex, 40.0, 25.0, mask)
    # the phone's dark area shrinks by about cos(40°); the warped mask covers the same pixels as the warped ink
    ratio = (out.image < 0.9).sum() / mask.sum()
    assert ratio == pytest.approx(np.cos(np.radians(40.0)), abs=0.03)
    assert ((out.image < 0.9) == warped).mean() > 0.995
    with pytest.raises(ValueError):
        tilt_texture(tex, 89.0, 0.0)


def test_a_simulated_tilted_phone_is_estimated_near_its_foreshortened_axis():
    tex, offset, _ = tilt_texture(render_object("mobile_phone", 0), 30.0, 45.0)
    rec = simulate_recording("mobile_phone", 0, "front", 20.0, texture=tex)
    r = estimate_orientation(rec.events[2000:4000])
    assert offset != 0.0 and angle_error(r.angle_deg, 20.0 + offset) <= 10.0


def test_a_tilted_build_records_its_tilt_and_a_build_without_one_is_unchanged(tmp_path):
    plain = build_benchmark(tmp_path / "plain", seed=2, classes=["wallet"], instances=1, rotation_step=90.0,
                            workers=1, progress=False)
    tilted = build_benchmark(tmp_path / "tilted", seed=2, classes=["wallet"], instances=1, rotation_step=90.0,
                             workers=1, progress=False, tilt_deg=30.0)
    assert tilted == read_manifest(tmp_path / "tilted" / "manifest.jsonl")
    assert json.loads((tmp_path / "tilted" / "benchmark.json").read_text())["tilt_deg"] == 30.0
    assert "tilt_deg" not in json.loads((tmp_path / "plain" / "benchmark.json").read_text())
    for p, t in zip(plain, tilted):
        assert "tilt" not in p and abs(t["tilt"]["tilt_deg"]) <= 30.0
        assert t["file"] == p["file"] and t["rotation_deg"] == p["rotation_deg"]
        _, off, _ = tilt_texture(render_object("wallet", 0, p["pose"], 2), t["tilt"]["tilt_deg"],
                                 t["tilt"]["tilt_axis_deg"])
        assert angle_error(t["axis_deg"], p["axis_deg"] + off) < 1e-3  # the row keeps the tilt to 3 decimals
    with pytest.raises(ValueError):
        build_benchmark(tmp_path / "bad", classes=["wallet"], instances=1, workers=1, progress=False, tilt_deg=85.0)


def test_synth_tilt_option(tmp_path, capsys):
    from dvsgrasp.cli import main

    out = tmp_path / "t"
    assert main(["synth", str(out), "--classes", "pen", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1", "--tilt", "20"]) == 0
    rows = read_manifest(out)
    assert len(rows) == 4 and all(abs(r["tilt"]["tilt_deg"]) <= 20.0 for r in rows)
    capsys.readouterr()
    assert main(["synth", str(tmp_path / "x"), "--tilt", "90", "--no-progress"]) == 2
    assert "--tilt" in capsys.readouterr().err
