"""Writers and readers of the simple containers: csv/txt, npz, hdf5 — exact round trips, chunking, bad input."""

from __future__ import annotations

import numpy as np
import pytest

import dvsgrasp
from dvsgrasp import CorruptDataError, EventOrderError, FormatError, Recording
from dvsgrasp.events import make_events


def _rec(n=3000, w=346, h=260, seed=3):
    rng = np.random.default_rng(seed)
    t = 10**12 + np.cumsum(rng.integers(0, 100, n))
    return Recording(make_events(t, rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, 2, n)), w, h)


@pytest.mark.parametrize("ext,fmt", [("csv", "csv"), ("txt", "csv"), ("npz", "npz"), ("h5", "hdf5"), ("hdf5", "hdf5")])
def test_round_trip(tmp_path, ext, fmt):
    rec = _rec()
    path = tmp_path / f"e.{ext}"
    dvsgrasp.write_events(path, rec)
    assert dvsgrasp.detect_format(path) == fmt
    back = dvsgrasp.read_events(path)
    assert back.format == fmt and back.sensor_size == (346, 260) and back.path == str(path)
    np.testing.assert_array_equal(back.events, rec.events)
    chunks = list(dvsgrasp.iter_chunks(path, chunk_events=701))
    assert all(len(c) <= 701 for c in chunks)
    np.testing.assert_array_equal(np.concatenate([c.events for c in chunks]), rec.events)
    wins = list(dvsgrasp.iter_windows(path, n_events=1000))
    assert [w.meta["window"] for w in wins] == [0, 1, 2]
    np.testing.assert_array_equal(wins[1].events, rec.events[1000:2000])


@pytest.mark.parametrize("ext", ["csv", "npz", "h5"])
def test_empty_round_trip(tmp_path, ext):
    rec = Recording(np.zeros(0, dvsgrasp.EVENT_DTYPE), 128, 128)
    path = tmp_path / f"e.{ext}"
    dvsgrasp.write_events(path, rec)
    back = dvsgrasp.read_events(path)
    assert len(back) == 0 and back.sensor_size == (128, 128)


def test_text_variants(tmp_path):
    path = tmp_path / "events.txt"
    # seconds with a decimal point, space separated, polarity -1/+1, no geometry
    path.write_text("0.000001 3 4 1\n0.5 5 6 -1\n1.25 7 2 1\n")
    rec = dvsgrasp.read_events(path)
    assert list(rec.events["t"]) == [1, 500000, 1250000]
    assert list(rec.events["p"]) == [1, 0, 1]
    assert rec.sensor_size == (8, 7)
    path.write_text("x,y,t,p\n3,4,10,0\n5,6,20,1\n")
    rec = dvsgrasp.read_events(path)
    assert list(rec.events["t"]) == [10, 20] and list(rec.events["x"]) == [3, 5]
    path.write_text("t,x,y,p\n10,3,4,0\n5,6,2,1\n")
    with pytest.raises(EventOrderError, match="event 1"):
        dvsgrasp.read_events(path)
    path.write_text("t,x,y,p\n10,3,4,0\n11,6,2,7\n")
    with pytest.raises(CorruptDataError, match="polarity"):
        dvsgrasp.read_events(path)
    path.write_text("# width: 4\n# height: 4\n10 3 4 0\n")
    with pytest.raises(CorruptDataError, match="outside the 4x4"):
        dvsgrasp.read_events(path)
    path.write_text("t,x,y,q\n1,2,3,4\n")
    with pytest.raises(FormatError, match="unknown column"):
        dvsgrasp.read_events(path)
    path.write_text("1,2,3\n")
    with pytest.raises(CorruptDataError, match="columns"):
        dvsgrasp.read_events(path)
    # no events: the size must come from the comments (or the format), else the file is refused, not read as 0 x 0
    path.write_text("# width: 128\n# height: 96\nt,x,y,p\n")
    rec = dvsgrasp.read_events(path)
    assert len(rec.events) == 0 and rec.sensor_size == (128, 96)
    for empty in ("", "t,x,y,p\n", "# width: 64\nt,x,y,p\n"):
        path.write_text(empty)
        with pytest.raises(FormatError, match="no sensor size"):
            dvsgrasp.read_events(path)
    edvs = tmp_path / "e.dvs"
    edvs.write_text("")
    assert dvsgrasp.read_events(edvs).sensor_size == (128, 128)


def test_npz_foreign_layouts(tmp_path):
    path = tmp_path / "f.npz"
    np.savez(path, timestamp=np.array([1.0, 2.0]), x=np.array([1, 2]), y=np.array([3, 4]), polarity=np.array([True, False]))
    rec = dvsgrasp.read_events(path)
    assert list(rec.events["t"]) == [1, 2] and list(rec.events["p"]) == [1, 0] and rec.sensor_size == (3, 5)
    ev = _rec(50).events
    np.savez(path, events=ev, width=np.int64(346), height=np.int64(260))
    np.testing.assert_array_equal(dvsgrasp.read_events(path).events, ev)
    np.savez(path, a=np.arange(3))
    with pytest.raises(FormatError, match="without column"):
        dvsgrasp.read_events(path)
    path.write_bytes(b"PK\x03\x04garbage")
    with pytest.raises(CorruptDataError):
        dvsgrasp.read_events(path)


def test_hdf5_foreign_layout_and_garbage(tmp_path):
    import h5py

    path = tmp_path / "f.h5"
    with h5py.File(path, "w") as f:
        f["t"] = np.array([5, 6, 7])
        f["x"] = np.array([0, 1, 2])
        f["y"] = np.array([0, 0, 9])
        f["polarity"] = np.array([-1, 1, 1])
    rec = dvsgrasp.read_events(path)
    assert rec.sensor_size == (3, 10) and list(rec.events["p"]) == [0, 1, 1]
    with h5py.File(path, "w") as f:
        f["nothing"] = np.arange(3)
    with pytest.raises(FormatError, match="no datasets"):
        dvsgrasp.read_events(path)
    path.write_bytes(b"\x89HDF\r\n\x1a\n" + b"\x00" * 50)
    with pytest.raises(CorruptDataError):
        dvsgrasp.read_events(path)


def test_write_events_format_checks(tmp_path):
    rec = _rec(10)
    with pytest.raises(FormatError, match="extension"):
        dvsgrasp.write_events(tmp_path / "a.xyz", rec)
    with pytest.raises(FormatError, match="cannot write"):
        dvsgrasp.write_events(tmp_path / "a.raw", rec, format="evt3")
    dvsgrasp.write_events(tmp_path / "a.bin2", rec, format="npz")
    assert dvsgrasp.read_events(tmp_path / "a.bin2", format="npz").sensor_size == (346, 260)
    # anything as_events accepts
    dvsgrasp.write_events(tmp_path / "b.npz", rec.events)
    assert len(dvsgrasp.read_events(tmp_path / "b.npz")) == 10


def test_unknown_format_and_missing_file(tmp_path):
    path = tmp_path / "x.unknown"
    path.write_bytes(b"hello world")
    with pytest.raises(FormatError, match="unknown event format"):
        dvsgrasp.read_events(path)
    with pytest.raises(FormatError, match="unknown format"):
        dvsgrasp.read_events(path, format="mp4")
    with pytest.raises(FileNotFoundError):
        dvsgrasp.read_events(tmp_path / "missing.aedat")
    with pytest.raises(ValueError):
        list(dvsgrasp.iter_windows(path, n_events=0))


@pytest.mark.parametrize("chunk", [1, 777, 1999, 2001, 4000])
def test_windows_exact_across_chunk_borders(tmp_path, monkeypatch, chunk):
    import dvsgrasp.io as io

    rec = _rec(9_500, w=128, h=128)
    rec = rec.with_events(rec.events.copy())
    rec.events["t"] -= rec.events["t"][0]  # AEDAT 2.0 times are 32-bit
    path = tmp_path / "w.aedat"
    dvsgrasp.write_events(path, rec)
    real_iter_chunks = io.iter_chunks
    monkeypatch.setattr(io, "iter_chunks", lambda p, n, f=None: real_iter_chunks(p, chunk, f))
    wins = list(dvsgrasp.iter_windows(path, n_events=2000, partial=True))
    assert [w.meta["window"] for w in wins] == [0, 1, 2, 3, 4]
    assert [len(w) for w in wins] == [2000] * 4 + [1500]
    np.testing.assert_array_equal(np.concatenate([w.events for w in wins]), rec.events)
    for w in wins:
        k = w.meta["window"]
        np.testing.assert_array_equal(w.events, rec.events[2000 * k : 2000 * (k + 1)])


def test_edvs_text_matrix_reads_x_y_p_t_on_a_dvs128(tmp_path):
    """eDVS128 `.dvs` recordings (MATLAB `load`-able): columns x y p t, no header, 128 x 128."""
    from dvsgrasp import read_events

    path = tmp_path / "pen_vertical.dvs"
    path.write_text("10 20 1 100\n11 21 0 150\n127 0 1 200\n")
    rec = read_events(path)
    assert rec.sensor_size == (128, 128)
    assert rec.events.tolist() == [(100, 10, 20, 1), (150, 11, 21, 0), (200, 127, 0, 1)]
