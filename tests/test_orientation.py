"""estimate_orientation: equivariance, polarity, degenerate windows, PCA, the S curve against scipy."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dvsgrasp import estimate_orientation
from dvsgrasp.events import Recording, make_events
from dvsgrasp.orientation import OrientationResult, angle_error, wrap_angle
from dvsgrasp.orientation._prst import symmetry_curve_reference
from dvsgrasp.windows import BackgroundActivityFilter
from _shapes import shape_events
from test_orientation_shapes import SHAPES


def test_angle_helpers():
    assert wrap_angle(90.0) == -90.0 and wrap_angle(-91.0) == 89.0
    assert np.allclose(angle_error([89.0, 10.0], [-89.0, -10.0]), [2.0, 20.0])


@pytest.mark.parametrize("shape", ["rectangle", "triangle", "spoon"])
@pytest.mark.parametrize("alpha", [23.0, 61.0, 118.0])
def test_estimate_is_equivariant_under_rotation(shape, alpha):
    base = 7.0
    a = estimate_orientation(shape_events(shape, base, seed=4)).angle_deg
    b = estimate_orientation(shape_events(shape, base + alpha, seed=4)).angle_deg
    assert angle_error(b - a, alpha) <= 3.0


@pytest.mark.parametrize("method", ["prst", "pca"])
def test_polarity_does_not_change_the_estimate(method):
    ev = shape_events("can", -38.0)
    flipped = ev.copy()
    flipped["p"] = 1 - flipped["p"]
    assert estimate_orientation(ev, method=method).angle_deg == estimate_orientation(flipped, method=method).angle_deg


def _ev(x, y):
    x = np.atleast_1d(x)
    return make_events(np.arange(len(x)), x, np.broadcast_to(y, x.shape), np.ones(len(x)))


@pytest.mark.parametrize("method", ["prst", "pca"])
@pytest.mark.parametrize(
    "events, nan",
    [
        (_ev(np.array([], dtype=int), 0), True),  # empty window
        (_ev(np.full(500, 40), 70), True),  # every event in one pixel
        (_ev(np.arange(5) + 50, 60), False),  # fewer than 10 events
        (_ev(np.arange(20, 100).repeat(25), 64), False),  # a single straight (horizontal) line
        (make_events(np.arange(2000), np.arange(2000) % 90 + 10, np.arange(2000) % 90 + 20, np.ones(2000)), False),  # diagonal line
    ],
)
def test_degenerate_windows_are_unreliable_and_never_raise(method, events, nan):
    res = estimate_orientation(events, method=method)
    assert isinstance(res, OrientationResult)
    assert res.reliable is False and res.reason
    assert np.isnan(res.angle_deg) == nan
    json.dumps(res.to_dict(diagnostics=True))


def test_a_straight_line_still_reports_its_direction():
    res = estimate_orientation(_ev(np.arange(20, 100).repeat(25), 64), method="pca")
    assert angle_error(res.angle_deg, 90.0) < 1.0


@pytest.mark.parametrize("angle", [-70.0, 12.0, 40.0])
def test_pca_gives_the_first_principal_axis(angle):
    res = estimate_orientation(shape_events("ellipse", angle), method="pca")
    assert res.reliable and angle_error(res.angle_deg, angle) < 2.0
    assert res.eigenvalues[0] > res.eigenvalues[1] > 0


def test_pca_fails_on_a_bat_where_prst_does_not():
    # a blade wider than tall on a short handle: the principal axis lies across the blade, while the only mirror
    # axis runs along the handle (Table II's table-tennis bat: PCA 35.59 %, PRST 100 %)
    rng = np.random.default_rng(0)
    hits = {"prst": [], "combined": [], "pca": []}
    for a in rng.uniform(-90, 90, 12):
        ev = shape_events("bat", a, seed=int(a * 10) % 1000)
        for m in hits:
            hits[m].append(angle_error(estimate_orientation(ev, method=m).angle_deg, a) <= 10)
    assert np.mean(hits["prst"]) == 1.0 and np.mean(hits["combined"]) == 1.0
    assert np.mean(hits["pca"]) <= 1 / 12


def test_diagnostics_are_exposed_and_consistent():
    res = estimate_orientation(shape_events("can", 25.0))
    assert res.axes_deg.shape == res.symmetry.shape == (36,)
    # the default works in the object's principal frame: its 36 axes are 5° apart from the frame's v axis, and
    # are reported as sensor angles in circular order from the lowest
    assert np.allclose(np.diff(res.axes_deg), 5.0) and -90.0 <= res.axes_deg[0] < -85.0
    assert res.roi.frame_deg == pytest.approx(res.pca_deg, abs=5.0)
    assert np.all(np.abs((res.axes_deg - res.roi.frame_deg + 2.5) % 5.0 - 2.5) < 1e-6)
    assert np.allclose(estimate_orientation(shape_events("can", 25.0), method="prst").axes_deg, np.arange(-90, 90, 5.0))
    assert len(res.candidates_deg) == len(res.wd) == len(res.edge_ok) == len(res.edge_score) >= 1
    assert res.smoothed.shape == (60, 60) and res.mirror.shape == (60, 60)
    assert res.smoothed.max() == pytest.approx(1.0) and res.smoothed.min() > 0
    ok = res.edge_ok if res.edge_ok.any() else np.ones_like(res.edge_ok)
    assert res.wd[res.chosen] == np.min(res.wd[ok])
    assert abs(res.angle_deg - res.grid_angle_deg) <= 2.5 and np.isnan(res.edges_deg).all()
    assert np.all(res.symmetry <= 1.0 + 1e-3)
    unrefined = estimate_orientation(shape_events("can", 25.0), refine=False)
    assert unrefined.angle_deg == unrefined.grid_angle_deg
    # with edges=True the can's straight sides set the axis last: their mean, near the symmetry axis
    edged = estimate_orientation(shape_events("can", 25.0), edges=True)
    assert edged.angle_deg == pytest.approx(np.mean(edged.edges_deg)) and abs(edged.angle_deg - res.angle_deg) <= 10


def test_symmetry_curve_matches_the_straightforward_scipy_reflection():
    res = estimate_orientation(shape_events("spoon", 17.0), stride=1)
    ref = symmetry_curve_reference(res.smoothed, res.centroid, wrap_angle(res.axes_deg - res.roi.frame_deg))  # frame angles
    assert np.max(np.abs(ref - res.symmetry)) < 0.01
    assert np.argmax(ref) == np.argmax(res.symmetry)


def test_accepts_a_recording_and_rejects_unknown_methods():
    ev = shape_events("ellipse", 10.0)
    a = estimate_orientation(Recording(ev, 128, 128))
    assert a.reliable and angle_error(a.angle_deg, 10.0) < 3
    with pytest.raises(ValueError):
        estimate_orientation(ev, method="hough")


def test_noise_filter_options_and_robustness_to_background_activity():
    rng = np.random.default_rng(5)
    obj = shape_events("rectangle", 33.0, n_events=1800)
    noise = make_events(rng.integers(0, 20_000, 200), rng.integers(0, 128, 200), rng.integers(0, 128, 200), rng.integers(0, 2, 200))
    ev = np.concatenate([obj, noise])
    ev = ev[np.argsort(ev["t"], kind="stable")]
    # 10 % uniform background activity: each isolated noise pixel is a peak of I_s and stretches the box;
    # without a filter the estimate is pulled away (by 9° to 80° over the seeds tried), with it it is not
    # (PRST alone: the default method's object selection also drops most isolated noise, see test_select.py)
    err_none = angle_error(estimate_orientation(ev, method="prst", noise_filter=None).angle_deg, 33.0)
    for nf in (5_000, BackgroundActivityFilter((128, 128), 5_000)):
        res = estimate_orientation(ev, method="prst", noise_filter=nf)
        assert res.reliable and angle_error(res.angle_deg, 33.0) <= 5.0 < err_none
    assert estimate_orientation(ev, noise_filter=5_000).n_used < estimate_orientation(ev, noise_filter=None).n_used


@pytest.mark.parametrize("shape", SHAPES)
def test_small_and_large_objects(shape):
    for scale in (0.45, 1.8):
        ev = shape_events(shape, -52.0, scale=scale)
        res = estimate_orientation(ev)
        assert angle_error(res.angle_deg, -52.0) <= 5.0, (scale, res.angle_deg)


@pytest.mark.parametrize("rule", ["strong", "all", "perpendicular"])
def test_candidate_rules_agree_on_a_clean_elongated_shape(rule):
    res = estimate_orientation(shape_events("rectangle", -20.0), candidates=rule)
    assert angle_error(res.angle_deg, -20.0) <= 3.0


def test_unknown_candidate_rule_raises():
    with pytest.raises(ValueError):
        estimate_orientation(shape_events("rectangle", 0.0), candidates="best")
