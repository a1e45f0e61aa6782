"""Object selection (dvsgrasp.select): stray blobs and a second object are dropped, an outline's pieces kept."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import dvsgrasp.orientation
import dvsgrasp.select
from dvsgrasp.events import make_events
from dvsgrasp.select import select_object
from _shapes import shape_events


def _join(*parts):
    ev = np.concatenate(parts)
    return ev[np.argsort(ev["t"], kind="stable")]


def test_the_docstring_examples_run():
    for module in (dvsgrasp.select, dvsgrasp.orientation):
        assert doctest.testmod(module, raise_on_error=False).failed == 0, module.__name__


def test_an_outline_broken_into_pieces_stays_whole():
    ev = shape_events("rectangle", 20.0)
    # a DVS sees only the edges that cross the motion: keep the two long sides (16 px apart), each broken by a
    # 4-px gap, and drop the short ends
    t = np.radians(20.0)
    along = -(ev["x"] - 64.0) * np.sin(t) + (ev["y"] - 64.0) * np.cos(t)
    broken = ev[(np.abs(along) < 22.0) & ~((along > 3.0) & (along < 7.0))]
    sel = select_object(broken, (128, 128))
    assert sel.n_components == 2 and sel.mask.all() and sel.share == 1.0


def test_stray_blobs_are_dropped_and_an_empty_window_is_empty():
    obj = shape_events("ellipse", 0.0)
    stray = make_events(np.arange(6), [120, 120, 121, 5, 5, 6], [120, 121, 120, 8, 9, 8], np.ones(6))
    ev = _join(obj, stray)
    sel = select_object(ev, (128, 128))
    assert sel.mask.sum() == 2000 and sel.n_components == 3 and sel.n_kept == 1
    empty = select_object(ev[:0], (128, 128))
    assert empty.mask.shape == (0,) and empty.share == 0.0


@pytest.mark.parametrize("distance", [64.0, 72.0])
def test_a_second_object_further_away_than_a_third_of_the_objects_size_is_dropped(distance):
    pen = shape_events("ellipse", 0.0, centre=(40.0, 64.0), scale=0.8)
    other = shape_events("ellipse", 60.0, n_events=700, centre=(40.0 + distance, 64.0), scale=0.4, seed=3)
    sel = select_object(_join(pen, other), (128, 128))
    assert sel.mask.sum() == 2000 and sel.n_kept == 1
    # the same second object touching the first is part of it: one window cannot tell them apart
    near = shape_events("ellipse", 60.0, n_events=700, centre=(58.0, 64.0), scale=0.4, seed=3)
    assert select_object(_join(pen, near), (128, 128)).share == 1.0


def test_the_dilation_scales_with_the_sensor():
    # the same scene on a sensor 2.7 times as large: gaps 2.7 times as wide still join
    obj = shape_events("rectangle", 0.0)
    x = (obj["x"].astype(float) * 2.7).astype(np.int64)
    y = (obj["y"].astype(float) * 2.7).astype(np.int64)
    big = make_events(obj["t"], x, y, obj["p"])
    assert select_object(big, (346, 346)).share == 1.0


def test_the_fast_dilation_equals_scipys():
    from scipy import ndimage

    from dvsgrasp.select import _dilate

    rng = np.random.default_rng(0)
    for r in (1, 3, 8):
        m = rng.random((90, 140)) < 0.02
        assert np.array_equal(_dilate(m, r), ndimage.binary_dilation(m, np.ones((3, 3), bool), iterations=r))


def test_a_straight_edge_across_the_view_is_not_the_object():
    # a table's edge: a thin line from border to border holding more events than the object
    pen = shape_events("ellipse", 20.0, n_events=900, centre=(40.0, 70.0), scale=0.6)
    t = np.arange(1500)
    x = np.linspace(0, 127, 1500).astype(np.int64)
    edge = make_events(t + 0.5, x, np.clip(10 + x // 4, 0, 127), np.ones(1500))
    sel = select_object(_join(pen, edge), (128, 128))
    assert sel.mask.sum() == len(pen) and sel.n_kept == 1
    # with the rule off the edge is the core and the pen near it joins it; nothing but the edge: left as it is
    assert select_object(_join(pen, edge), (128, 128), line_std_px=0.0).mask.sum() == len(pen) + len(edge)
    assert select_object(edge, (128, 128)).mask.all()
