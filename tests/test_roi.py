"""The spatial ROI: the 98 % box on every side of the centroid, padded to a square, as a 60 × 60 frame."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp.events import make_events
from dvsgrasp.orientation._pca import pca_axis
from dvsgrasp.roi import roi_box, roi_frame


def _events(x, y):
    x = np.asarray(x)
    return make_events(np.arange(len(x)), x, y, np.ones(len(x)))


def test_box_encloses_98_percent_on_every_side_and_drops_far_outliers():
    rng = np.random.default_rng(0)
    x = np.clip(rng.normal(64, 6, 2000), 0, 127).astype(int)
    y = np.clip(rng.normal(60, 12, 2000), 0, 127).astype(int)
    x[:10] = 125  # a few far outliers to the right (noise)
    (x0, y0, x1, y1), (cx, cy) = roi_box(x, y)
    assert x1 < 125
    for coord, lo, hi, c in ((x, x0, x1, cx), (y, y0, y1, cy)):
        left = coord[coord + 0.5 <= c]
        right = coord[coord + 0.5 >= c]
        assert np.mean(left >= lo) >= 0.98 and np.mean(right <= hi) >= 0.98
        # the box is tight: moving an edge one pixel in loses the 98 %
        assert np.mean(left >= lo + 1) < 0.98 and np.mean(right <= hi - 1) < 0.98


def test_frame_is_square_padded_so_angles_survive():
    # a thin line at 30° from +y (top leaning left), 80 px long: a wide, short box
    a = np.radians(30.0)
    s = np.linspace(-40, 40, 2000)
    x = np.floor(64 - s * np.sin(a)).astype(int)
    y = np.floor(64 + s * np.cos(a)).astype(int)
    roi = roi_frame(_events(x, y))
    assert roi.image.shape == (60, 60) and roi.image.dtype == np.float32
    assert roi.scale == roi.scale_y
    v, u = np.nonzero(roi.image)
    angle, _, _ = pca_axis(u, v)
    assert abs(angle - 30.0) < 2.0
    # without the padding, the stretch changes the angle
    stretched = roi_frame(_events(x, y), pad_square=False)
    v, u = np.nonzero(stretched.image)
    assert abs(pca_axis(u, v)[0] - 30.0) > 5.0


@pytest.mark.parametrize("half", [8, 50])  # up-sampling (16 px box) and down-sampling (100 px box)
def test_every_event_inside_the_box_lands_on_an_occupied_frame_pixel(half):
    rng = np.random.default_rng(half)
    x = rng.integers(64 - half, 64 + half, 1500)
    y = rng.integers(64 - half // 2, 64 + half // 2, 1500)
    roi = roi_frame(_events(x, y), fraction=1.0)
    assert roi.inside.all()
    u, v = roi.to_frame(x + 0.5, y + 0.5)
    assert (roi.image[v.astype(int), u.astype(int)] == 1).all()
    # the padding is empty: rows far above and below the short box stay 0
    assert roi.image[:5].sum() == 0 and roi.image[-5:].sum() == 0
    xs, ys = roi.to_sensor(*roi.to_frame(10.0, 20.0))
    assert np.isclose(xs, 10.0) and np.isclose(ys, 20.0)


def test_single_pixel_and_bad_input():
    roi = roi_frame(_events([5, 5, 5], [7, 7, 7]))
    assert roi.box == (5, 7, 5, 7) and roi.image.sum() == 60 * 60
    with pytest.raises(ValueError):
        roi_frame(_events([], []))
    with pytest.raises(ValueError):
        roi_frame(_events([1], [1]), fraction=0.0)


def _line(angle_deg: float, n: int = 2000, half: float = 40.0, width: float = 0.0):
    rng = np.random.default_rng(1)
    a = np.radians(angle_deg)
    s = np.linspace(-half, half, n)
    w = rng.uniform(-width, width, n)
    x = np.floor(64 - s * np.sin(a) + w * np.cos(a)).astype(int)
    y = np.floor(64 + s * np.cos(a) + w * np.sin(a)).astype(int)
    return x, y


@pytest.mark.parametrize("angle", [0.0, 30.0, -65.0])
def test_a_turned_frame_follows_its_axis_and_maps_both_ways(angle):
    # a bar 80 px long and 8 px wide: along its own axis the box is tall and narrow, whatever the bar's angle
    x, y = _line(angle, width=4.0)
    roi = roi_frame(_events(x, y), frame_deg=angle)
    assert roi.frame_deg == angle and roi.image.shape == (60, 60)
    v, u = np.nonzero(roi.image)
    assert np.ptp(v) > 50 and np.ptp(u) < 12  # the bar stands upright in the frame
    assert abs(pca_axis(u, v)[0]) < 2.0
    # every kept event lies in the turned box (its corners), and the maps invert each other
    uu, vv = roi.to_frame(x[roi.inside] + 0.5, y[roi.inside] + 0.5)
    assert uu.min() >= 0 and vv.min() >= 0 and uu.max() <= 60 and vv.max() <= 60
    assert roi.image[np.minimum(vv, 59).astype(int), np.minimum(uu, 59).astype(int)].all()
    xs, ys = roi.to_sensor(*roi.to_frame(10.0, 20.0))
    assert np.isclose(xs, 10.0) and np.isclose(ys, 20.0)
    c = roi.corners()  # the 98 % box's outline; ``box`` is the sensor pixels it overlaps
    assert c.shape == (5, 2) and np.allclose(c[0], c[-1])
    x0, y0, x1, y1 = roi.box
    assert np.isclose(c[:, 0].min(), x0, atol=1.0) and np.isclose(c[:, 0].max(), x1 + 1, atol=1.0)
    assert np.isclose(c[:, 1].min(), y0, atol=1.0) and np.isclose(c[:, 1].max(), y1 + 1, atol=1.0)


def test_a_turned_frame_keeps_98_percent_on_every_side():
    x, y = _line(40.0, width=6.0)
    x[:10], y[:10] = 120, 10  # far outliers (1 %): beyond the bar's end and off its side
    roi = roi_frame(_events(x, y), frame_deg=40.0)
    assert not roi.inside[:10].any() and roi.inside.mean() >= 0.95


@pytest.mark.parametrize("shape, angle", [("ellipse", 45.0), ("can", 45.0), ("rect:3:25", 20.0), ("box1.3", -30.0)])
def test_a_turned_frame_loses_no_event_when_it_up_samples(shape, angle):
    # 40-60 px objects are up-sampled by 1-1.5x; on a turned grid the frame pixels' centres can step over a sensor
    # pixel, so every kept event must still light the frame pixel that holds its centre
    from _shapes import shape_events

    ev = shape_events(shape, angle)
    roi = roi_frame(ev, frame_deg=angle)
    assert roi.scale >= 1.0
    u, v = roi.to_frame(ev["x"][roi.inside] + 0.5, ev["y"][roi.inside] + 0.5)
    assert (roi.image[np.minimum(v, 59).astype(int), np.minimum(u, 59).astype(int)] == 1).all()
