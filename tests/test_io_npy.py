"""Bare and structured .npy event arrays: the layout is given, never guessed."""

from __future__ import annotations

import numpy as np
import pytest

from dvsgrasp import FormatError, iter_windows, read_events
from dvsgrasp.cli import main
from dvsgrasp.io import detect_format


def _rows(n=500, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.integers(0, 240, n)
    y = rng.integers(0, 180, n)
    t = np.sort(rng.integers(0, 10**6, n))
    p = rng.integers(0, 2, n)
    return np.stack([x, y, t, p]).astype(np.int32)


def test_a_bare_array_is_refused_without_its_layout(tmp_path):
    path = tmp_path / "ev.npy"
    np.save(path, _rows())
    assert detect_format(path) == "npy"
    with pytest.raises(FormatError, match="does not say which row is which"):
        read_events(path)
    with pytest.raises(FormatError, match="y counts"):
        read_events(path, columns="xytp")  # the y direction is needed too
    with pytest.raises(FormatError, match="name t, x, y and p"):
        read_events(path, columns="xyzp", y_down=False)


def test_rows_columns_and_y_direction(tmp_path):
    a = _rows()
    np.save(tmp_path / "rows.npy", a)
    np.save(tmp_path / "cols.npy", np.ascontiguousarray(a[[2, 0, 1, 3]].T))  # (N, 4), t x y p
    up = read_events(tmp_path / "rows.npy", columns="xytp", y_down=False, sensor_size=(240, 180))
    assert up.sensor_size == (240, 180) and len(up.events) == 500
    assert (up.events["x"] == a[0]).all() and (up.events["y"] == a[1]).all() and (up.events["t"] == a[2]).all()
    down = read_events(tmp_path / "rows.npy", columns="xytp", y_down=True, sensor_size=(240, 180))
    assert (down.events["y"] == 179 - a[1]).all()
    cols = read_events(tmp_path / "cols.npy", columns="txyp", y_down=False, sensor_size=(240, 180))
    assert (cols.events == up.events).all()
    # windows stream across chunk borders like every other format
    w = list(iter_windows(tmp_path / "rows.npy", 200, columns="xytp", y_down=False))
    assert [len(r.events) for r in w] == [200, 200] and (w[1].events == up.events[200:400]).all()


def test_a_structured_array_carries_its_layout(tmp_path):
    a = _rows()
    s = np.zeros(500, dtype=[("t", "<i8"), ("x", "<i2"), ("y", "<i2"), ("p", "i1")])
    s["t"], s["x"], s["y"], s["p"] = a[2], a[0], a[1], a[3]
    np.save(tmp_path / "s.npy", s)
    rec = read_events(tmp_path / "s.npy")
    assert (rec.events["x"] == a[0]).all() and rec.meta["sensor_size_from"].startswith("max + 1")


def test_layout_options_are_refused_for_formats_that_carry_their_own(tmp_path):
    from dvsgrasp import Recording, make_events, write_events

    path = tmp_path / "a.aedat"
    write_events(path, Recording(make_events([1, 2], [3, 4], [5, 6], [0, 1]), 128, 128))
    with pytest.raises(FormatError, match="apply to bare .npy arrays only"):
        read_events(path, columns="xytp")


def test_cli_reads_a_bare_array_with_its_layout(tmp_path, capsys):
    path = tmp_path / "ev.npy"
    np.save(path, _rows())
    assert main(["info", str(path)]) == 1
    assert "--columns xytp --y-down" in capsys.readouterr().err
    assert main(["info", str(path), "--columns", "xytp", "--y-down", "--sensor", "240x180", "--json"]) == 0
    assert '"n_events": 500' in capsys.readouterr().out


@pytest.mark.real
@pytest.mark.parametrize("name", ["screw_example_events.npy", "pick_example_events.npy"])
def test_davis240c_hand_recordings_decode_to_the_reference(real_dir, reference_decodes, name):
    ref = next(r for r in reference_decodes if r["file"] == f"davis240c_hands/{name}")
    rec = read_events(real_dir / "davis240c_hands" / name, columns="xytp", y_down=True, sensor_size=(240, 180))
    ev = rec.events
    assert len(ev) == ref["n"] and int(ev["p"].sum()) == ref["n_on"]
    assert [int(ev["t"][0]), int(ev["t"][-1])] == [ref["t_first"], ref["t_last"]]
    assert [int(ev["x"].min()), int(ev["x"].max())] == ref["x"]
    # the file counts rows from the top; read upright, its y range is mirrored into the same 0..179
    assert [179 - int(ev["y"].max()), 179 - int(ev["y"].min())] == ref["y"]


@pytest.mark.real
def test_biolab_dvs128_recordings_decode_to_the_reference(real_dir, reference_decodes):
    refs = [r for r in reference_decodes if r["file"].startswith("biolab_DVS128/")]
    assert len(refs) == 5
    for ref in refs:
        ev = read_events(real_dir / ref["file"]).events
        assert len(ev) == ref["n"] and int(ev["p"].sum()) == ref["n_on"], ref["file"]
        assert [int(ev["t"][0]), int(ev["t"][-1])] == [ref["t_first"], ref["t_last"]], ref["file"]
        assert [int(ev["x"].min()), int(ev["x"].max()), int(ev["y"].min()), int(ev["y"].max())] == ref["x"] + ref["y"]


def test_a_float_array_with_nan_is_one_clear_error(tmp_path, capsys):
    a = _rows().astype(np.float64)
    a[0, 7] = np.nan
    np.save(tmp_path / "nan.npy", a)
    assert main(["info", str(tmp_path / "nan.npy"), "--columns", "xytp", "--y-up"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("dvsgrasp: error:") and "not numbers" in err and err.count("\n") == 1
