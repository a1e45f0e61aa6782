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
