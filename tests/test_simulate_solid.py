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


def test_far_from_the_camera_a_flat_solid_is_the_orthographic_tilt():
    tex, offset, _ = solid_texture("mobile_phone", 0, tilt_deg=40.0, tilt_axis_deg=30.0, focal_px=1e7, thickness_px=0.0)
    flat, flat_offset, _ = tilt_texture(render_object("mobile_phone", 0), 40.0, 30.0)
    assert offset == pytest.approx(flat_offset, abs=1e-4)
    # the same drawing, on the object; only the order of blur and resampling differs
    on = (tex.image < 0.995) | (flat.image < 0.995)
    assert np.mean(np.abs(tex.image - flat.image)[on]) < 0.02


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
    for name, tilt, line in [("pen", 30.0, 40.0), ("pen", -25.0, -60.0), ("remote_controller", 55.0, 15.0)]:
        tex, offset, _ = solid_texture(name, 1, tilt_deg=tilt, tilt_axis_deg=line)
        rows, cols = np.nonzero(tex.image < 0.5)
        # within 3°: a perspective drawing is not symmetric about its axis's image, so its PCA leans a little
        assert angle_error(pca_axis(cols.astype(float), rows.astype(float))[0], offset) < 3.0, (name, tilt, line)
        # a pinhole draws a line through the origin where an orthographic camera does: the same offset
        assert offset == pytest.approx(tilt_texture(render_object(name, 1), tilt, line)[1], abs=1e-9)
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


def test_a_can_is_a_solid_of_revolution_lit_from_the_camera_and_turned_it_shows_an_end():
    from dvsgrasp.simulate import REVOLVED

    assert "can" in REVOLVED
    sharp = render_object("can", 0, blur_px=0.0)
    width = sharp.extent[1] - sharp.extent[0]
    height = sharp.extent[3] - sharp.extent[2]
    upright, _, diameter = solid_texture("can", 0)
    assert diameter == pytest.approx(width, rel=0.05)
    # facing the camera: as wide as the drawing (its sides lie in the object's plane), taller by the perspective of
    # its rims' near points, which stand a radius closer to the camera (the rims look like ellipses)
    rows, cols = np.nonzero(upright.image < 0.9)
    assert (cols.max() - cols.min()) / 3 == pytest.approx(width, rel=0.06)
    near = DEFAULT_FOCAL_PX / (DEFAULT_FOCAL_PX - diameter / 2)
    assert (rows.max() - rows.min()) / 3 == pytest.approx(height * near, rel=0.06)
    # lit from the camera: against the drawing, brighter along the middle than near the silhouette
    flat = render_object("can", 0)
    n = flat.image.shape[0]
    band = slice(n // 2 - 20, n // 2 + 20)  # rows near the middle, where the perspective hardly moves them
    ratio = upright.image[band] / np.maximum(flat.image[band], 1e-3)
    x = np.abs(np.arange(n) - (n - 1) / 2) / 3
    on = flat.image[band] < 0.9
    r = width / 2
    centre_ratio = np.median(ratio[on & (x < r / 3)[None, :]])
    edge_ratio = np.median(ratio[on & ((x > 0.75 * r) & (x < 0.9 * r))[None, :]])
    assert centre_ratio > edge_ratio + 0.1
    # turned about the horizontal line by 35° (its top away from the camera, as the slab's): the bottom end is
    # nearer, so drawn wider than the top, and it shows its end, a disc of the end row's grey
    tilted, _, _ = solid_texture("can", 0, tilt_deg=35.0, tilt_axis_deg=90.0, blur_px=0.0)
    rows = np.nonzero((tilted.image < 0.995).any(axis=1))[0]
    lo, hi = rows.min(), rows.max()
    assert _rows_width(tilted.image, slice(lo + 5, lo + 15)) > 1.1 * _rows_width(tilted.image, slice(hi - 15, hi - 5))
    end_grey = sharp.image[np.nonzero((sharp.image < 0.995).any(axis=1))[0][0]]
    end_grey = float(end_grey[end_grey < 0.995].mean())
    bottom = tilted.image[lo:lo + 12]
    lit = bottom[bottom < 0.995]
    assert np.median(np.abs(lit / end_grey - 1.0)) < 0.5  # the cap's grey, lit from the camera at a slant


@pytest.mark.parametrize("name", ["bottle", "can", "drinking_glass", "jar", "pen", "marker"])
def test_a_revolved_solid_has_no_holes_to_see_through(name):
    from scipy import ndimage

    for tilt, line in [(40.0, 90.0), (-40.0, 90.0), (30.0, 20.0)]:
        tex, _, _ = solid_texture(name, 0, tilt_deg=tilt, tilt_axis_deg=line, blur_px=0.0)
        drawn = tex.image < 0.995
        assert not (ndimage.binary_fill_holes(drawn) & ~drawn).any(), (name, tilt, line)
