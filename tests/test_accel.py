"""The optional compiled loops (dvsgrasp._accel) give the answers of the numpy/scipy code they stand in for: exactly,
but for PRST's float64 sums (the same exact products added in another order), which agree to rounding."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from dvsgrasp import _accel

pytestmark = pytest.mark.skipif(not _accel.BUILT, reason="the optional compiled loops were not built (no C compiler "
                                "at install time)")


def _on_both(fn):
    """``[fn() with the compiled loops, fn() with numpy's]``."""
    out = []
    for on in (True, False):
        before = _accel.use(on)
        try:
            out.append(fn())
        finally:
            _accel.use(before)
    return out


def _masks():
    rng = np.random.default_rng(0)
    from scipy import ndimage

    yield np.zeros((5, 7), dtype=bool)
    yield np.ones((4, 9), dtype=bool)
    yield np.ones((1, 12), dtype=bool)
    yield np.ones((12, 1), dtype=bool)
    yield (np.indices((9, 11)).sum(axis=0) % 2 == 0)  # a checkerboard: one component by its corners
    yield np.eye(10, dtype=bool)[::-1]  # an anti-diagonal: joined only by 8-connectivity
    for _ in range(300):
        h, w = (int(v) for v in rng.integers(1, 70, 2))
        if rng.random() < 0.5:
            yield rng.random((h, w)) < rng.uniform(0.02, 0.7)
        else:
            yield ndimage.binary_dilation(rng.random((h, w)) < 0.01, iterations=int(rng.integers(1, 4)))


def _assert_labels_as_scipys(m: np.ndarray) -> None:
    """The compiled labelling of ``m`` gives scipy.ndimage.label's labels (3 × 3) and find_objects' boxes."""
    from scipy import ndimage

    from dvsgrasp.select import _label

    before = _accel.use(True)
    try:
        lab, boxes = _label(m)
    finally:
        _accel.use(before)
    ref = ndimage.label(m, structure=np.ones((3, 3), dtype=bool))[0]
    assert np.array_equal(lab, ref)
    assert boxes.tolist() == [[b[0].start, b[0].stop, b[1].start, b[1].stop] for b in ndimage.find_objects(ref)]


def _assert_distances_as_scipys(m: np.ndarray) -> None:
    """The compiled squared distance transform of ``m`` is scipy's distance_transform_edt squared."""
    from scipy import ndimage

    h, w = m.shape
    d2 = np.empty((h, w), dtype=np.int32)
    _accel._compiled.sqdist(m.astype(np.uint8), h, w, d2)
    assert np.array_equal(d2, np.rint(ndimage.distance_transform_edt(~m) ** 2).astype(np.int64))


def test_the_compiled_labelling_numbers_components_and_boxes_as_scipy():
    for m in _masks():
        _assert_labels_as_scipys(m)


def test_the_compiled_distance_transform_is_scipys_squared():
    for m in _masks():
        if m.any():
            _assert_distances_as_scipys(m)
    with pytest.raises(ValueError):  # no pixel to measure from
        _accel._compiled.sqdist(np.zeros(4, dtype=np.uint8), 2, 2, np.empty(4, dtype=np.int32))
    with pytest.raises(ValueError):  # buffers that do not fit the shape
        _accel._compiled.label8(np.zeros(4, dtype=np.uint8), 3, 2, np.empty(6, dtype=np.int32))
    with pytest.raises(ValueError):  # a shape whose product would overflow
        _accel._compiled.label8(np.ones(12, dtype=np.uint8), 2**62 + 3, 4, np.empty(12, dtype=np.int32))
    with pytest.raises(ValueError):
        _accel._compiled.sqdist(np.ones(12, dtype=np.uint8), 2**62 + 3, 4, np.empty(12, dtype=np.int32))
    ev = np.zeros(3, dtype=[("t", "<i8"), ("x", "<i2"), ("y", "<i2"), ("p", "i1")])
    with pytest.raises(ValueError):  # a field beyond the record
        _accel._compiled.grasp_frame(ev, 13, 12, 10, 4, 4, 1.0, 0.0, 0.98, False, 128.0, 4, np.empty(16, np.float32))
    with pytest.raises(ValueError):  # a frame buffer that does not fit the size
        _accel._compiled.grasp_frame(ev, 13, 8, 10, 4, 4, 1.0, 0.0, 0.98, False, 128.0, 4, np.empty(15, np.float32))
    with pytest.raises(ValueError):  # an inside mask that does not fit the events
        _accel._compiled.turned_roi(ev, 13, 8, 10, 1.0, 0.0, 0.98, 4, True, np.empty(16, np.float32),
                                    np.empty(2, dtype=bool))


def test_the_window_chain_gives_the_same_results_on_both(pen_recording_path):
    from dvsgrasp.chain import WindowChain
    from dvsgrasp.io import read_events
    from dvsgrasp.orientation import angle_error

    rec = read_events(pen_recording_path)
    def run():
        chain = WindowChain(rec.sensor_size, input_kwargs={"size": 64})
        return [(r.kept, r.orientation.angle_deg if r.orientation is not None else None,
                 r.orientation.reliable if r.orientation is not None else None, r.input)
                for _, _, r in chain.windows(rec, 2000)]

    compiled, numpy = _on_both(run)
    assert len(compiled) == len(numpy) > 50
    for a, b in zip(compiled, numpy):
        # the PRST sums add the same float64 products in another order: the angles agree to rounding
        assert np.array_equal(a[0], b[0]) and a[2] == b[2]
        assert (a[1] is None) == (b[1] is None) and (a[1] is None or angle_error(a[1], b[1]) < 1e-9)
        assert (a[3] is None) == (b[3] is None) and (a[3] is None or np.allclose(a[3], b[3], atol=1e-6))


def test_the_run_time_imports_no_scipy_where_the_loops_are_compiled():
    import os
    import subprocess
    import sys

    code = ("import sys, numpy as np, dvsgrasp; p = dvsgrasp.Pipeline((128, 128)); rng = np.random.default_rng(0); "
            "s = rng.uniform(-30, 30, 4000); p.feed(dvsgrasp.make_events(np.arange(4000) * 10, 64 + 0.3 * s, "
            "64 + s, rng.integers(0, 2, 4000))); print(p.stats.windows, any(m.startswith('scipy') for m in sys.modules))")
    env = {**os.environ, "DVSGRASP_ACCEL": "1"}  # the compiled loops on, whatever the calling shell asked for
    got = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120,
                         env=env).stdout
    assert got.split() == ["2", "False"]


def test_the_version_line_says_which_loops_run(capsys):
    from dvsgrasp.cli import main

    before = _accel.use(False)
    try:
        with pytest.raises(SystemExit):
            main(["--version"])
    finally:
        _accel.use(before)
    assert "hot loops: numpy" in capsys.readouterr().out


# Property tests: any stream, any mask the package can make, compiled and numpy give the same answers.
_PROPERTY = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_PROPERTY
@given(st.integers(1, 40), st.integers(1, 40), st.integers(0, 400), st.integers(0, 2**32 - 1),
       st.sampled_from([None, 0.1]), st.lists(st.integers(1, 150), min_size=1, max_size=4))
def test_the_compiled_filter_equals_numpys_on_any_stream(w, h, n, seed, share, cuts):
    from dvsgrasp.events import make_events
    from dvsgrasp.windows import BackgroundActivityFilter

    rng = np.random.default_rng(seed)
    t = np.sort(rng.integers(0, int(rng.choice([50, 5_000, 500_000])), n))  # dense, equal and sparse timestamps
    ev = make_events(t, rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, 2, n))
    edges = np.unique(np.clip(np.cumsum(cuts), 0, n))
    def run():
        f = BackgroundActivityFilter((w, h), dt_us=2_000, span_share=share)
        return np.concatenate([f.mask(p) for p in np.split(ev, edges)]), f._support.copy()

    out = _on_both(run)
    assert np.array_equal(out[0][0], out[1][0]) and np.array_equal(out[0][1], out[1][1])


@_PROPERTY
@given(st.integers(1, 60), st.integers(1, 60), st.floats(0.0, 1.0), st.integers(0, 3), st.integers(0, 2**32 - 1))
def test_the_compiled_components_and_distances_equal_scipys_on_any_mask(h, w, density, grow, seed):
    from dvsgrasp.select import _dilate

    m = np.random.default_rng(seed).random((h, w)) < density
    if grow:
        m = _dilate(m, grow)
    _assert_labels_as_scipys(m)
    if m.any():
        _assert_distances_as_scipys(m)


def _windows_to_compare(seed: int, n: int, kind: int):
    """Event windows of every shape the grasp input and the turned ROI meet: spread, a line, a dot, a column."""
    from dvsgrasp.events import make_events

    rng = np.random.default_rng(seed)
    if kind == 0:
        x, y = rng.integers(0, 128, n), rng.integers(0, 128, n)
    elif kind == 1:
        s, a = rng.uniform(-60, 60, n), rng.uniform(0, np.pi)
        x = np.clip(np.rint(64 + s * np.cos(a) + rng.normal(0, 2, n)), 0, 127)
        y = np.clip(np.rint(64 + s * np.sin(a) + rng.normal(0, 2, n)), 0, 127)
    elif kind == 2:
        x, y = rng.integers(60, 63, n), rng.integers(10, 12, n)
    else:
        x, y = np.full(n, 5), rng.integers(0, 128, n)
    return make_events(np.arange(n), x.astype(int), y.astype(int), rng.integers(0, 2, n))


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(1, 3000), st.integers(0, 3), st.floats(-90.0, 90.0),
       st.sampled_from([64, 17, 2]), st.sampled_from(["sensor", "roi"]), st.sampled_from([0.98, 0.5, 1.0]))
def test_the_compiled_grasp_input_equals_numpys(seed, n, kind, angle, size, scale, fraction):
    from dvsgrasp.grasp import grasp_input

    w = _windows_to_compare(seed, n, kind)
    out = _on_both(lambda: grasp_input(w, angle, size=size, scale=scale, roi_fraction=fraction))
    assert np.array_equal(out[0], out[1])


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(1, 3000), st.integers(0, 3), st.floats(-90.0, 90.0),
       st.sampled_from([60, 12, 2]), st.booleans(), st.sampled_from([0.98, 0.5, 1.0]))
def test_the_compiled_turned_roi_equals_numpys(seed, n, kind, angle, size, pad, fraction):
    from dvsgrasp.roi import roi_frame

    w = _windows_to_compare(seed, n, kind)
    out = _on_both(lambda: roi_frame(w, size, fraction, pad_square=pad, frame_deg=angle if angle else 1.0))
    a, b = out
    assert np.array_equal(a.image, b.image) and np.array_equal(a.inside, b.inside)
    if a.image.any():  # PRST's centroid of the frame's event pixels: exact sums either way
        from dvsgrasp.orientation._prst import frame_centroid

        centres = _on_both(lambda: frame_centroid(a.image))
        assert centres[0] == centres[1]
    assert (a.box, a.box_uv, a.origin, a.scale, a.scale_y, a.centroid) == (b.box, b.box_uv, b.origin, b.scale,
                                                                           b.scale_y, b.centroid)


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(0, 3000), st.integers(0, 3), st.booleans())
def test_the_compiled_event_pca_equals_numpys(seed, n, kind, masked):
    from dvsgrasp.orientation._pca import event_pca, pca_axis

    w = _windows_to_compare(seed, max(n, 1), kind)[:n]
    mask = np.random.default_rng(seed).random(len(w)) < 0.7 if masked else None
    out = _on_both(lambda: event_pca(w, mask))
    (a, ea, ma), (b, eb, mb) = out
    assert np.array_equal([a, *ea, *ma], [b, *eb, *mb], equal_nan=True)
    sel = w if mask is None else w[mask]
    if len(sel) >= 2:  # the exact moments agree with the floating-point PCA to rounding
        ref = pca_axis(sel["x"].astype(float), sel["y"].astype(float))
        assert np.allclose([*eb, *mb], [*ref[1], *ref[2]], rtol=1e-9, atol=1e-9)
        if eb[0] > eb[1] * (1 + 1e-6):  # a defined axis
            assert abs((b - ref[0] + 90.0) % 180.0 - 90.0) < 1e-6


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(0, 4), st.floats(0.2, 3.0))
def test_the_compiled_selection_tells_edges_across_the_view_as_numpys(seed, n_lines, spread):
    # a blob and straight edges reaching the border on two sides, as thin or as wide as `spread`: the check of
    # each edge (its spread across its axis) runs on the candidates' exact moments in both implementations
    from dvsgrasp.events import make_events
    from dvsgrasp.select import select_object

    rng = np.random.default_rng(seed)
    xs = [rng.normal(64, 6, 600)]
    ys = [rng.normal(64, 6, 600)]
    for _ in range(n_lines):
        a = rng.uniform(0, np.pi)
        s = rng.uniform(-100, 100, 300)
        off = rng.uniform(-50, 50)
        xs.append(64 + s * np.cos(a) - off * np.sin(a) + rng.normal(0, spread, 300))
        ys.append(64 + s * np.sin(a) + off * np.cos(a) + rng.normal(0, spread, 300))
    x, y = np.concatenate(xs), np.concatenate(ys)
    keep = (x >= 0) & (x < 128) & (y >= 0) & (y < 128)
    ev = make_events(np.arange(keep.sum()), np.floor(x[keep]).astype(int), np.floor(y[keep]).astype(int),
                     np.ones(keep.sum(), dtype=int))
    a, b = _on_both(lambda: select_object(ev, (128, 128)))
    assert np.array_equal(a.mask, b.mask) and (a.n_components, a.n_kept, a.coverage) == (b.n_components, b.n_kept,
                                                                                       b.coverage)


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(1, 3000), st.integers(0, 3), st.lists(st.floats(-90, 90), min_size=1,
                                                                                  max_size=6))
def test_the_compiled_extent_ratios_equal_numpys(seed, n, kind, angles):
    from dvsgrasp.orientation import _extent_ratios

    w = _windows_to_compare(seed, n, kind)
    x, y = w["x"].astype(np.float64), w["y"].astype(np.float64)
    if kind == 3 and seed % 2:  # few distinct values on a line: ties at the order statistics
        x = np.floor(y / 16.0)
        y = x * 2.0
    a, b = _on_both(lambda: _extent_ratios(x, y, np.array(angles)))
    assert np.array_equal(a, b)


def test_the_compiled_extent_ratios_equal_numpys_beyond_the_heaps_reach_and_refuse_bad_buffers():
    # past about 12 750 points the 2 % order statistics no longer fit the bounded heap and quickselect finds them
    from dvsgrasp.orientation import _extent_ratios

    rng = np.random.default_rng(4)
    angles = np.array([-90.0, -33.0, 0.0, 45.0, 89.9])
    for n in (1, 2, 12_700, 12_750, 12_800, 30_000):
        x, y = np.floor(rng.normal(64, 20, (2, n)))
        a, b = _on_both(lambda: _extent_ratios(x, y, angles))
        assert np.array_equal(a, b), n
    fast = _accel._compiled
    c, s, out = np.ones(2), np.zeros(2), np.empty(2)
    with pytest.raises(ValueError):  # no point
        fast.extent_ratios(np.empty(0), np.empty(0), c, s, out)
    with pytest.raises(ValueError):  # x and y of different lengths
        fast.extent_ratios(np.zeros(3), np.zeros(2), c, s, out)
    with pytest.raises(ValueError):  # an output that does not fit the axes
        fast.extent_ratios(np.zeros(3), np.zeros(3), c, s, np.empty(3))


def test_the_compiled_symmetry_sums_refuse_an_index_off_the_canvas_wherever_it_lies():
    fast = _accel._compiled
    canvas = np.ones(16, dtype=np.float32)
    disc = np.arange(8, dtype=np.intp)
    for bad in (-1, 16, 2**62):
        for at in (0, 5, 7):  # in the first block of four, the second, the tail
            maps = np.tile(disc, (2, 1))
            maps[1, at] = bad
            with pytest.raises(ValueError, match="off the canvas"):
                fast.symmetry_sums(canvas, disc, np.ascontiguousarray(maps), b"", np.empty(2))
    sym = np.empty(2)
    fast.symmetry_sums(canvas, disc, np.ascontiguousarray(np.tile(disc, (2, 1))), b"", sym)
    assert sym.tolist() == [1.0, 1.0]


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(0, 400), st.lists(st.integers(1, 150), min_size=1, max_size=4))
def test_the_compiled_check_of_a_chunk_equals_numpys(seed, n, cuts):
    from types import SimpleNamespace

    from dvsgrasp.events import EVENT_DTYPE
    from dvsgrasp.pipeline import Pipeline, StreamStats

    rng = np.random.default_rng(seed)
    ev = np.zeros(n, dtype=EVENT_DTYPE)
    ev["t"] = np.sort(rng.integers(0, 1000, n)) + rng.integers(-30, 30, n) * (rng.random(n) < 0.1)
    ev["x"], ev["y"] = rng.integers(-3, 40, n), rng.integers(-3, 34, n)
    ev["p"] = rng.integers(-1, 3, n)
    edges = np.unique(np.clip(np.cumsum(cuts), 0, n))
    def run():  # the check alone: a pipeline's state without its model
        pipe = SimpleNamespace(sensor_size=(36, 30), _last_t=np.iinfo(np.int64).min, stats=StreamStats())
        kept = [Pipeline._valid(pipe, c) for c in np.split(ev, edges)]
        return np.concatenate(kept), pipe._last_t, pipe.stats.dropped_invalid

    out = _on_both(run)
    assert np.array_equal(out[0][0], out[1][0]) and out[0][1:] == out[1][1:]


@_PROPERTY
@given(st.integers(1, 60), st.integers(1, 60), st.integers(0, 500), st.integers(0, 5), st.integers(0, 2**32 - 1))
def test_the_compiled_dilated_fired_pixels_equal_numpys(w, h, n, grow, seed):
    from dvsgrasp.events import make_events
    from dvsgrasp.select import components

    rng = np.random.default_rng(seed)
    ev = make_events(np.arange(n), rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, 2, n))
    out = _on_both(lambda: components(ev, (w, h), grow))
    assert all(np.array_equal(a, b) for a, b in zip(*out))


@pytest.mark.parametrize("on", [True, False])
def test_an_event_off_the_sensor_is_named_and_leaves_the_filter_as_it_was(on):
    from dvsgrasp.errors import CorruptDataError
    from dvsgrasp.events import make_events
    from dvsgrasp.grasp import grasp_input
    from dvsgrasp.windows import BackgroundActivityFilter

    ev = make_events(np.arange(5), [1, 2, 3, 10, 4], [1, 1, 1, 2, 1], np.ones(5))  # x = 10 on a 10-wide sensor
    before = _accel.use(on)
    try:
        f = BackgroundActivityFilter((10, 8))
        f.mask(ev[:3])
        memory = f._support.copy()
        with pytest.raises(CorruptDataError, match="event 3 at .x=10, y=2. lies outside the 10x8 sensor"):
            f.mask(ev)
        assert np.array_equal(f._support, memory)
        with pytest.raises(CorruptDataError, match="event 3 at .x=10, y=2."):
            grasp_input(ev, 0.0, sensor_size=(10, 8))
    finally:
        _accel.use(before)


@_PROPERTY
@given(st.integers(0, 2**32 - 1), st.integers(3, 3000), st.integers(0, 3), st.sampled_from(["combined", "prst", "paper"]),
       st.sampled_from([60, 20, 8]))
def test_the_compiled_symmetry_sums_and_mirror_checks_equal_numpys_to_rounding(seed, n, kind, method, size):
    from dvsgrasp.orientation import angle_error, estimate_orientation

    w = _windows_to_compare(seed, n, kind)
    out = _on_both(lambda: estimate_orientation(w, (128, 128), method=method, size=size, noise_filter=False))
    a, b = out
    assert a.reliable == b.reliable and a.reason == b.reason
    if b.symmetry.size:  # PRST ran (a window of one pixel, say, stops before it: no S, a NaN angle on both)
        assert np.allclose(a.symmetry, b.symmetry, rtol=1e-12, atol=1e-14)
        assert np.array_equal(a.candidates_deg, b.candidates_deg) and a.chosen == b.chosen
        assert np.allclose(a.edge_score, b.edge_score, rtol=1e-12, atol=1e-14)
        assert np.allclose(a.wd, b.wd, rtol=1e-12)
        assert (a.mirror is None) == (b.mirror is None) and (a.mirror is None or np.array_equal(a.mirror, b.mirror))
        assert np.array_equal(a.smoothed, b.smoothed)
        assert angle_error(a.angle_deg, b.angle_deg) < 1e-9  # circular: -90 and +90 are one axis


def _symmetric_shapes():
    """Outlines with several exactly equivalent mirror axes: a star, a box, a ring (their S and W_D tie)."""
    from dvsgrasp.events import make_events

    for a, b in ((28, 29), (22, 25), (25, 22), (12, 12), (30, 9)):
        for kind in range(3):
            pts = {(u, v) for u in range(-a, a + 1) for v in range(-b, b + 1)
                   if (kind == 0 and (u == 0 or v == 0 or abs(u) == abs(v)))
                   or (kind == 1 and (abs(u) == a or abs(v) == b))
                   or (kind == 2 and abs((u / a) ** 2 + (v / b) ** 2 - 1) < 0.08)}
            p = np.array(sorted(pts))
            yield make_events(np.arange(len(p)), 64 + p[:, 0], 64 + p[:, 1], np.ones(len(p)))


@pytest.mark.parametrize("method", ["combined", "prst", "paper"])
def test_exactly_symmetric_shapes_get_the_same_axis_from_both(method):
    # tied axes go to the first (local_maxima's and W_D's tie rules), whatever the last bits of the sums
    from dvsgrasp.orientation import angle_error, estimate_orientation

    for ev in _symmetric_shapes():
        a, b = _on_both(lambda: estimate_orientation(ev, (128, 128), method, noise_filter=None))
        assert a.reliable == b.reliable and angle_error(a.angle_deg, b.angle_deg) < 1e-9


@pytest.mark.parametrize("on", [True, False])
def test_the_selection_names_an_event_off_the_sensor(on):
    from dvsgrasp.errors import CorruptDataError
    from dvsgrasp.events import make_events
    from dvsgrasp.select import select_object

    ev = make_events(np.arange(4), [1, 2, -1, 3], [1, 1, 2, 1], np.ones(4))
    before = _accel.use(on)
    try:
        with pytest.raises(CorruptDataError, match="event 2 at .x=-1, y=2. lies outside the 10x8 sensor"):
            select_object(ev, (10, 8))
    finally:
        _accel.use(before)


def test_a_turned_box_that_holds_no_event_gives_an_empty_frame_on_both():
    from dvsgrasp.events import make_events
    from dvsgrasp.roi import roi_frame

    ev = make_events(np.arange(4), [1, 3, 2, 0], [3, 2, 3, 0], np.ones(4))  # each side's edge from another event
    a, b = _on_both(lambda: roi_frame(ev, 8, 0.01, frame_deg=30.0))
    assert not a.inside.any() and not a.image.any()
    assert np.array_equal(a.image, b.image) and np.array_equal(a.inside, b.inside) and a.box == b.box


@pytest.mark.parametrize("size", [2, 3, 5, 7])
@pytest.mark.parametrize("margin", [0, 1])
def test_a_small_frame_with_a_small_margin_stays_on_the_canvas(size, margin):
    # the canvas once had room for the extended frame only, and the S disc of a small frame reached off it
    from dvsgrasp.events import make_events
    from dvsgrasp.orientation import angle_error, estimate_orientation

    rng = np.random.default_rng(size + 10 * margin)
    s = rng.uniform(-20, 20, 300)
    ev = make_events(np.arange(300), np.rint(64 + 0.5 * s + rng.normal(0, 1, 300)), np.rint(64 + s), np.ones(300))
    for method in ("paper", "prst", "combined"):
        a, b = _on_both(lambda: estimate_orientation(ev, (128, 128), method, size=size, margin=margin,
                                                     noise_filter=None))
        assert a.reliable == b.reliable and angle_error(a.angle_deg, b.angle_deg) < 1e-9
