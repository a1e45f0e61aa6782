"""Objects as solids seen through a pinhole (dvsgrasp synth --tilt DEG --solid): perspective, side walls, truth."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp.orientation import angle_error
from dvsgrasp.orientation._pca import pca_axis
from dvsgrasp.simulate import (DEFAULT_FOCAL_PX, SLAB_THICKNESS, build_benchmark, read_manifest, render_object,
                               solid_texture, tilt_texture)


def _rows_width(image: np.ndarray, rows: slice) -> float:
    """Mean drawn width (texture pixels) of the given rows."""
    return float((image[rows] < 0.9).sum(axis=1).mean())


def test_facing_the_camera_a_solid_is_its_drawing():
    flat = render_object("mobile_phone", 0)
    sharp = render_object("mobile_phone", 0, blur_px=0.0)  # the thickness is a share of the drawn (unblurred) width
    tex, offset, depth = solid_texture("mobile_phone", 0)
    assert offset == 0.0 and depth == pytest.approx(SLAB_THICKNESS["mobile_phone"] * (sharp.extent[1] - sharp.extent[0]))
    assert np.abs(tex.image - flat.image).max() < 1e-5  # untilted, no wall is in view and the blur is the same


def test_far_from_the_camera_a_thin_solid_is_the_orthographic_tilt():
    tex, offset, _ = solid_texture("pen", 0, tilt_deg=40.0, tilt_axis_deg=30.0, focal_px=1e7)
    flat, flat_offset, _ = tilt_texture(render_object("pen", 0), 40.0, 30.0)
    assert offset == pytest.approx(flat_offset, abs=1e-4)
    # the same drawing; only the order of blur and resampling differs
    assert np.mean(np.abs(tex.image - flat.image)) < 0.01


def test_perspective_draws_the_near_end_larger():
    # turned about the horizontal line: the top goes away from the camera (depth b·sin τ > 0 for b > 0)
    tex, _, _ = solid_texture("mobile_phone", 0, tilt_deg=30.0, tilt_axis_deg=90.0, thickness_px=0.0)
    rows, _ = np.nonzero(tex.image < 0.9)
    lo, hi = rows.min(), rows.max()
    span = hi - lo
    bottom = _rows_width(tex.image, slice(lo + span // 10, lo + span // 5))
    top = _rows_width(tex.image, slice(hi - span // 5, hi - span // 10))
    # a phone 62-76 px long at 112.5 px from the camera: its ends about 1.3 times apart
    assert 1.2 < bottom / top < 1.5


def test_a_slab_turned_out_of_the_plane_shows_a_darker_side_wall_on_the_side_that_comes_nearer():
    flat, _, _ = solid_texture("remote_controller", 0, tilt_deg=35.0, tilt_axis_deg=0.0, thickness_px=0.0)
    slab, _, depth = solid_texture("remote_controller", 0, tilt_deg=35.0, tilt_axis_deg=0.0)
    assert depth > 5.0
    extra = (slab.image < 0.9) & ~(flat.image < 0.9)  # drawn only because of the thickness
    cols = np.nonzero(extra)[1]
    centre = (slab.image.shape[1] - 1) / 2
    # about depth·sin τ wide (texture pixels: ×3), on the −x side: the side whose wall turns towards the camera
    assert extra.sum() > 0 and np.all(cols < centre)
    width = extra.sum(axis=1)[extra.any(axis=1)]
    assert np.median(width) == pytest.approx(depth * np.sin(np.radians(35.0)) * 3, rel=0.35)
    assert np.median(slab.image[extra]) < np.median(flat.image[flat.image < 0.9])  # the wall is darker


def test_the_reported_axis_is_the_drawn_axis():
    for tilt, line in [(30.0, 40.0), (-25.0, -60.0), (55.0, 15.0)]:
        tex, offset, _ = solid_texture("pen", 1, tilt_deg=tilt, tilt_axis_deg=line)
        rows, cols = np.nonzero(tex.image < 0.5)
        assert angle_error(pca_axis(cols.astype(float), rows.astype(float))[0], offset) < 2.0, (tilt, line)
    with pytest.raises(ValueError):
        solid_texture("pen", 0, tilt_deg=85.0)
    with pytest.raises(ValueError):
        solid_texture("pen", 0, tilt_deg=10.0, focal_px=0.0)


def test_a_solid_build_records_its_geometry_and_keeps_the_flat_builds_draws(tmp_path):
    kw = dict(seed=3, classes=["wallet"], instances=1, rotation_step=90.0, workers=1, progress=False, tilt_deg=30.0)
    flat = build_benchmark(tmp_path / "flat", **kw)
    solid = build_benchmark(tmp_path / "solid", solid=True, **kw)
    assert solid == read_manifest(tmp_path / "solid")
    for f, s in zip(flat, solid):
        assert (s["tilt"]["tilt_deg"], s["tilt"]["tilt_axis_deg"]) == (f["tilt"]["tilt_deg"], f["tilt"]["tilt_axis_deg"])
        assert s["tilt"]["solid"] and s["tilt"]["focal_px"] == DEFAULT_FOCAL_PX and s["tilt"]["thickness_px"] > 0
        _, off, _ = solid_texture("wallet", 0, s["pose"], 3, s["tilt"]["tilt_deg"], s["tilt"]["tilt_axis_deg"])
        assert angle_error(s["axis_deg"], s["rotation_deg"] + off) < 1e-3  # the row keeps the tilt to 3 decimals
    with pytest.raises(ValueError):
        build_benchmark(tmp_path / "bad", classes=["wallet"], instances=1, workers=1, progress=False, solid=True)


def test_synth_solid_option(tmp_path, capsys):
    from dvsgrasp.cli import main

    assert main(["synth", str(tmp_path / "s"), "--classes", "comb", "--instances", "1", "--rotation-step", "180",
                 "--no-progress", "--workers", "1", "--tilt", "20", "--solid"]) == 0
    assert all(r["tilt"]["solid"] for r in read_manifest(tmp_path / "s"))
    capsys.readouterr()
    assert main(["synth", str(tmp_path / "x"), "--solid", "--no-progress"]) == 2
    assert "--solid" in capsys.readouterr().err
