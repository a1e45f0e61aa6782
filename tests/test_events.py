import numpy as np
import pytest

import dvsgrasp
from dvsgrasp import EVENT_DTYPE, as_events
from dvsgrasp.errors import CorruptDataError, EventOrderError, FormatError


def _sample(n=50, seed=0):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.integers(0, 10_000, n))
    return t, rng.integers(0, 128, n), rng.integers(0, 128, n), rng.integers(0, 2, n)


def test_tonic_layout_any_order_and_dtype_round_trips():
    t, x, y, p = _sample()
    tonic = np.zeros(len(t), dtype=[("x", "<u2"), ("y", "<u2"), ("p", "?"), ("t", "<f8")])
    tonic["x"], tonic["y"], tonic["p"], tonic["t"] = x, y, p.astype(bool), t
    rec = as_events(tonic, sensor_size=(128, 128))
    assert rec.events.dtype == EVENT_DTYPE
    np.testing.assert_array_equal(rec.events["t"], t)
    np.testing.assert_array_equal(rec.events["x"], x)
    np.testing.assert_array_equal(rec.events["y"], y)
    np.testing.assert_array_equal(rec.events["p"], p)
    assert rec.sensor_size == (128, 128)


def test_aedat_and_faery_layout_with_on_field():
    t, x, y, p = _sample()
    arr = np.zeros(len(t), dtype=[("t", "<u8"), ("x", "<u2"), ("y", "<u2"), ("on", "?")])
    arr["t"], arr["x"], arr["y"], arr["on"] = t, x, y, p.astype(bool)
    rec = as_events(arr)
    np.testing.assert_array_equal(rec.events["p"], p)
    # inferred sensor size: max + 1
    assert rec.sensor_size == (x.max() + 1, y.max() + 1)


def test_dv_processing_like_store_and_plus_minus_polarity():
    t, x, y, p = _sample()

    class Store:  # what dv_processing.EventStore.numpy() gives
        def numpy(self):
            a = np.zeros(len(t), dtype=[("timestamp", "<i8"), ("x", "<i2"), ("y", "<i2"), ("polarity", "i1")])
            a["timestamp"], a["x"], a["y"], a["polarity"] = t, x, y, 2 * p - 1
            return a

    rec = as_events(Store(), sensor_size=(128, 128))
    np.testing.assert_array_equal(rec.events["p"], p)


def test_real_dv_processing_event_store():
    dv = pytest.importorskip("dv_processing")
    store = dv.EventStore()
    store.push_back(10, 3, 4, True)
    store.push_back(20, 5, 6, False)
    rec = as_events(store, sensor_size=(128, 128))
    assert rec.events.tolist() == [(10, 3, 4, 1), (20, 5, 6, 0)]


def test_n_by_4_needs_columns_and_respects_them():
    t, x, y, p = _sample()
    arr = np.stack([x, y, t, p], axis=1)
    with pytest.raises(FormatError, match="column order"):
        as_events(arr)
    rec = as_events(arr, columns="xytp")
    np.testing.assert_array_equal(rec.events["t"], t)
    back = np.stack([rec.events[k] for k in "xytp"], axis=1)
    np.testing.assert_array_equal(back, arr)


def test_unsorted_raises_or_sorts():
    t, x, y, p = _sample()
    arr = np.stack([t[::-1], x, y, p], axis=1)
    with pytest.raises(EventOrderError, match="backwards at event 1"):
        as_events(arr, columns="txyp")
    assert (np.diff(as_events(arr, columns="txyp", sort=True).events["t"]) >= 0).all()


def test_outside_sensor_is_named():
    with pytest.raises(CorruptDataError, match=r"event 1 at \(x=200"):
        as_events(np.array([[0, 1, 1, 1], [1, 200, 3, 0]]), (128, 128), columns="txyp")


def test_summary_keys_and_empty():
    rec = as_events(np.zeros((0, 4)), (128, 128), columns="txyp")
    s = rec.summary()
    assert set(s) >= {"format", "width", "height", "n_events", "t_first_us", "t_last_us",
                      "x_min", "x_max", "y_min", "y_max", "n_on"}
    assert s["n_events"] == 0 and s["x_min"] is None


def test_lazy_public_api_names_are_declared():
    assert "read_events" in dir(dvsgrasp)
    with pytest.raises(AttributeError):
        dvsgrasp.no_such_name


def test_y_down_inputs_are_turned_upright():
    arr = np.zeros(2, dtype=[("t", "<i8"), ("x", "<u2"), ("y", "<u2"), ("on", "?")])
    arr["t"], arr["x"], arr["y"], arr["on"] = [1, 2], [3, 4], [0, 239], [True, False]
    rec = as_events(arr, (320, 240), y_down=True)
    assert rec.events["y"].tolist() == [239, 0]
    with pytest.raises(FormatError, match="needs sensor_size"):
        as_events(arr, y_down=True)
