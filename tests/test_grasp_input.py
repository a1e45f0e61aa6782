"""The back-rotated 64 × 64 grasp input."""

from __future__ import annotations

import numpy as np
import pytest
from _grasp_shapes import shape_events

from dvsgrasp.events import empty_events
from dvsgrasp.grasp import grasp_input, grasp_inputs


def _corr(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.corrcoef(a.ravel(), b.ravel())[0, 1])


def test_shape_dtype_range():
    x = grasp_input(shape_events("bottle", 20.0), 20.0)
    assert x.shape == (64, 64) and x.dtype == np.float32
    assert x.min() >= 0 and x.max() == pytest.approx(1.0)
    assert grasp_input(shape_events("pen", 0.0), 0.0, size=32).shape == (32, 32)
    assert not grasp_input(empty_events(), 10.0).any()


@pytest.mark.parametrize("alpha", [-85.0, -40.0, 15.0, 60.0, 89.0])
def test_rotated_then_back_rotated_is_upright(alpha):
    upright = grasp_input(shape_events("bottle", 0.0, seed=1), 0.0)
    rotated = shape_events("bottle", alpha, seed=2)
    back = grasp_input(rotated, alpha)
    assert _corr(back, upright) > 0.8
    # without the back-rotation the frames do not match: the test can fail
    assert _corr(grasp_input(rotated, 0.0), upright) < 0.5


@pytest.mark.parametrize("alpha", [-60.0, 30.0, 75.0])
def test_axis_is_vertical_and_aspect_kept(alpha):
    # a thin pen (4 × 68 px) back-rotated is a thin vertical bar through the middle of the frame
    img = grasp_input(shape_events("pen", alpha, seed=3), alpha, scale="roi")
    cols = img.sum(axis=0)
    rows = img.sum(axis=1)
    on_cols = np.flatnonzero(cols > 0.05 * cols.max())
    on_rows = np.flatnonzero(rows > 0.05 * rows.max())
    assert on_cols.max() - on_cols.min() < 12  # narrow
    assert on_rows.max() - on_rows.min() > 50  # tall
    assert abs(0.5 * (on_cols.max() + on_cols.min()) - 31.5) < 3  # centred
    # a round shape stays round: padding to a square keeps the aspect ratio
    disk = grasp_input(shape_events("table_tennis_bat", alpha, seed=4), alpha, scale="roi")
    c, r = np.flatnonzero(disk.sum(0) > 0.05 * disk.sum(0).max()), np.flatnonzero(disk.sum(1) > 0.05 * disk.sum(1).max())
    assert abs((c.max() - c.min()) - (r.max() - r.min())) <= 4


def test_outliers_do_not_set_the_box():
    ev = shape_events("pen", 0.0, seed=5)
    clean = grasp_input(ev, 0.0)
    noisy = ev.copy()
    noisy["x"][:10] = 2
    noisy["y"][:10] = 125  # ten stray events far away: beyond the 98 % box
    assert _corr(grasp_input(noisy, 0.0), clean) > 0.9


def test_checks_and_batch():
    ev = shape_events("can", 10.0)
    with pytest.raises(ValueError, match="EVENT_DTYPE"):
        grasp_input(np.zeros(5), 0.0)
    with pytest.raises(ValueError, match="outside"):
        grasp_input(ev, 0.0, sensor_size=(32, 32))
    with pytest.raises(ValueError, match="roi_fraction"):
        grasp_input(ev, 0.0, roi_fraction=0.0)
    b = grasp_inputs([ev, ev], [10.0, 10.0])
    assert b.shape == (2, 64, 64)
    np.testing.assert_array_equal(b[0], grasp_input(ev, 10.0))


def test_sensor_scale_keeps_the_apparent_size():
    # scale="sensor": 128 sensor pixels onto 64 cells, whatever the ROI; a pen 68 px long spans ~34 cells
    small = grasp_input(shape_events("pen", 40.0, scale=0.6, seed=6), 40.0, scale="sensor")
    big = grasp_input(shape_events("pen", 40.0, scale=1.0, seed=6), 40.0, scale="sensor")

    def height(img):
        rows = np.flatnonzero(img.sum(1) > 0.05 * img.sum(1).max())
        return rows.max() - rows.min()

    assert abs(height(big) - 34) <= 3
    assert abs(height(small) - 0.6 * 34) <= 3
    # scale="roi" normalises the size away
    h_roi = [height(grasp_input(shape_events("pen", 40.0, scale=s, seed=6), 40.0, scale="roi")) for s in (0.6, 1.0)]
    assert abs(h_roi[0] - h_roi[1]) <= 2
    with pytest.raises(ValueError, match="scale"):
        grasp_input(shape_events("pen", 0.0), 0.0, scale="fit")
