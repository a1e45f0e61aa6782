"""jAER AEDAT 2.0: the real DVS128 files, the header-only DAVIS file, the writer and the unwrap."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import dvsgrasp
from dvsgrasp import CorruptDataError, EventOrderError, FormatError, Recording, TruncatedDataWarning
from dvsgrasp.events import make_events
from dvsgrasp.io import _aedat2

DVS128_FILES = [
    "colleenpamchen_jAER/DVS128-2017-03-21-short.aedat",
    "colleenpamchen_jAER/DVS128-2017-03-21T16-00-20-0700-0.aedat",
]


def _ref(reference_decodes, name):
    return next(r for r in reference_decodes if r["file"] == name)


def _random_events(n, seed=0, w=128, h=128, t0=0, max_dt=50):
    rng = np.random.default_rng(seed)
    t = t0 + np.cumsum(rng.integers(0, max_dt, n))
    return make_events(t, rng.integers(0, w, n), rng.integers(0, h, n), rng.integers(0, 2, n))


@pytest.mark.real
@pytest.mark.parametrize("name", DVS128_FILES)
def test_real_dvs128_matches_reference(real_dir, reference_decodes, name):
    ref = _ref(reference_decodes, name)
    rec = dvsgrasp.read_events(real_dir / name)
    s = rec.summary()
    assert rec.format == "aedat2" and (rec.width, rec.height) == (128, 128)
    assert s["n_events"] == ref["n"]
    assert (s["t_first_us"], s["t_last_us"]) == (ref["t_first"], ref["t_last"])
    assert s["n_on"] == ref["n_on"]
    assert len(rec) - s["n_on"] == ref["n_bit0_set"]
    assert [s["x_min"], s["x_max"]] == ref["x"] and [s["y_min"], s["y_max"]] == ref["y"]
    assert rec.meta["chip"] == "ch.unizh.ini.jaer.chip.retina.DVS128"
    assert rec.meta["data_start"] == int(ref["header"][1])
    assert rec.meta["creation_time_ms"] == int(ref["header"][2])
    dvsgrasp.validate_events(rec.events, rec.sensor_size)


@pytest.mark.real
def test_real_dvs128_bit_mapping_against_raw_words(real_dir, pen_recording_path):
    """Decode the raw words a second, independent way (plain big-endian ints) and compare."""
    data = pen_recording_path.read_bytes()[3383:]
    words = np.frombuffer(data, dtype=">u4").reshape(-1, 2).astype(np.int64)
    a, ts = words[:, 0], words[:, 1]
    rec = dvsgrasp.read_events(pen_recording_path)
    np.testing.assert_array_equal(rec.events["x"], 127 - ((a & 0xFE) >> 1))
    np.testing.assert_array_equal(rec.events["y"], (a & 0x7F00) >> 8)
    np.testing.assert_array_equal(rec.events["p"], 1 - (a & 1))  # jAER: ON when bit 0 is clear
    np.testing.assert_array_equal(rec.events["t"], ts)


@pytest.mark.real
def test_real_davis_header_only(real_dir, reference_decodes):
    rec = dvsgrasp.read_events(real_dir / "tonic/sample_aedat_header.aedat")
    assert len(rec) == 0
    assert (rec.width, rec.height) == (346, 260)
    assert rec.meta["chip"] == "eu.seebetter.ini.chips.davis.Davis346red"
    assert rec.meta["layout"] == "davis"
    assert rec.meta["creation_time_ms"] == 1695355587880
    assert rec.meta["version"] == "2.0"
    assert list(dvsgrasp.iter_windows(real_dir / "tonic/sample_aedat_header.aedat", partial=True)) == []


@pytest.mark.real
def test_real_chunks_and_windows_equal_whole(real_dir):
    path = real_dir / DVS128_FILES[1]
    whole = dvsgrasp.read_events(path).events
    chunks = list(dvsgrasp.iter_chunks(path, chunk_events=10_007))
    assert max(len(c) for c in chunks) <= 10_007
    np.testing.assert_array_equal(np.concatenate([c.events for c in chunks]), whole)
    wins = list(dvsgrasp.iter_windows(path, n_events=2000, partial=True))
    for w in wins[:3] + wins[-2:]:
        k = w.meta["window"]
        np.testing.assert_array_equal(w.events, whole[k * 2000 : (k + 1) * 2000])
    assert [w.meta["window"] for w in wins] == list(range(len(wins)))
    assert len(wins) == -(-len(whole) // 2000)
    assert len(list(dvsgrasp.iter_windows(path, n_events=2000))) == len(whole) // 2000


def test_round_trip_exact(tmp_path):
    ev = _random_events(5000)
    path = tmp_path / "r.aedat"
    dvsgrasp.write_events(path, Recording(ev, 128, 128))
    back = dvsgrasp.read_events(path)
    np.testing.assert_array_equal(back.events, ev)
    assert back.sensor_size == (128, 128) and back.format == "aedat2"
    head = path.read_bytes()[:400].decode("latin-1")
    assert head.startswith("#!AER-DAT2.0\r\n")
    assert "# AEChip: ch.unizh.ini.jaer.chip.retina.DVS128\r\n" in head
    assert dvsgrasp.detect_format(path) == "aedat2"


def test_writer_is_exact_inverse_of_jaer_mapping(tmp_path):
    ev = make_events([0, 1, 2, 3], [0, 127, 5, 100], [0, 127, 90, 3], [1, 0, 1, 0])
    path = tmp_path / "m.aedat"
    dvsgrasp.write_events(path, Recording(ev, 128, 128))
    data = path.read_bytes()
    words = np.frombuffer(data[len(data) - 32 :], dtype=">u4").reshape(-1, 2)
    a = words[:, 0].astype(int)
    assert list(127 - ((a & 0xFE) >> 1)) == [0, 127, 5, 100]
    assert list((a & 0x7F00) >> 8) == [0, 127, 90, 3]
    assert list(a & 1) == [0, 1, 0, 1]  # ON written with bit 0 clear


def test_smaller_sensor_round_trips_its_size(tmp_path):
    ev = _random_events(300, w=34, h=34)
    path = tmp_path / "s.aedat"
    dvsgrasp.write_events(path, Recording(ev, 34, 34))
    back = dvsgrasp.read_events(path)
    assert back.sensor_size == (34, 34)
    np.testing.assert_array_equal(back.events, ev)


def test_timestamp_wrap_is_unwrapped(tmp_path):
    # 32-bit counter wraps at 2^32 µs (≈ 71.6 min); write raw words that cross it twice.
    t_true = np.array(
        [2**32 - 30, 2**32 - 1, 2**32, 2**32 + 7, 2**32 + 2**31 + 5, 2 * 2**32 + 1, 2 * 2**32 + 5], dtype=np.int64
    )
    n = len(t_true)
    ev = make_events(t_true, np.arange(n), np.arange(n), np.ones(n))
    path = tmp_path / "w.aedat"
    path.write_bytes(_aedat2._header_bytes() + _aedat2.encode_dvs128(ev))
    back = dvsgrasp.read_events(path)
    np.testing.assert_array_equal(back.events["t"], t_true)
    # and the same across chunk borders
    got = np.concatenate([c.events["t"] for c in dvsgrasp.iter_chunks(path, chunk_events=1)])
    np.testing.assert_array_equal(got, t_true)


def test_backwards_timestamp_raises(tmp_path):
    ev = make_events([10, 20, 15, 30], [1, 2, 3, 4], [1, 2, 3, 4], [1, 1, 0, 0])
    path = tmp_path / "b.aedat"
    path.write_bytes(_aedat2._header_bytes() + _aedat2.encode_dvs128(ev))
    with pytest.raises(EventOrderError, match=r"b\.aedat.*event 2"):
        dvsgrasp.read_events(path)
    with pytest.raises(EventOrderError, match="event 2"):
        list(dvsgrasp.iter_chunks(path, chunk_events=2))


def test_truncated_file_keeps_complete_events(tmp_path):
    ev = _random_events(100)
    path = tmp_path / "t.aedat"
    dvsgrasp.write_events(path, Recording(ev, 128, 128))
    data = path.read_bytes()
    path.write_bytes(data[:-5])
    with pytest.warns(TruncatedDataWarning, match="last 3 byte"):
        back = dvsgrasp.read_events(path)
    np.testing.assert_array_equal(back.events, ev[:99])
    with pytest.warns(TruncatedDataWarning, match="last 3 byte"):
        chunks = list(dvsgrasp.iter_chunks(path, chunk_events=10))
    np.testing.assert_array_equal(np.concatenate([c.events for c in chunks]), ev[:99])


def test_special_events_are_dropped_and_counted(tmp_path):
    ev = make_events([1, 2, 3], [1, 2, 3], [4, 5, 6], [1, 0, 1])
    raw = bytearray(_aedat2.encode_dvs128(ev))
    raw[8 + 2] |= 0x80  # set bit 15 (sync) of the second address
    path = tmp_path / "sp.aedat"
    path.write_bytes(_aedat2._header_bytes() + bytes(raw))
    back = dvsgrasp.read_events(path)
    np.testing.assert_array_equal(back.events, ev[[0, 2]])
    assert back.meta["n_special"] == 1


def test_davis_layout_decodes_and_checks_bounds(tmp_path):
    # DAVIS240: y bits 22-30, x bits 12-21 (mirrored), polarity bit 11, bit 31 = APS, bit 10 = ext input.
    hdr = _aedat2._header_bytes(chip="eu.seebetter.ini.chips.davis.DAVIS240C")
    def addr(xr, y, p):
        return (y << 22) | (xr << 12) | (p << 11)
    words = np.array(
        [[addr(0, 0, 1), 5], [addr(239, 179, 0), 6], [0x80000000 | addr(3, 3, 0), 7], [addr(1, 1, 0) | 0x400, 8]],
        dtype=">u4",
    )
    path = tmp_path / "d.aedat"
    path.write_bytes(hdr + words.tobytes())
    rec = dvsgrasp.read_events(path)
    assert rec.sensor_size == (240, 180)
    assert list(rec.events["x"]) == [239, 0] and list(rec.events["y"]) == [0, 179]
    assert list(rec.events["p"]) == [1, 0] and list(rec.events["t"]) == [5, 6]
    assert rec.meta["n_special"] == 2
    bad = np.array([[addr(240, 0, 1), 5]], dtype=">u4")
    path.write_bytes(hdr + bad.tobytes())
    with pytest.raises(CorruptDataError, match="outside the 240x180 sensor"):
        dvsgrasp.read_events(path)


def test_unknown_chip_and_bad_magic(tmp_path):
    path = tmp_path / "u.aedat"
    path.write_bytes(_aedat2._header_bytes(chip="ch.unizh.ini.jaer.chip.cochlea.CochleaAMS1c"))
    with pytest.raises(FormatError, match="unsupported AEChip"):
        dvsgrasp.read_events(path)
    path.write_bytes(b"#!AER-DAT9.9\r\n")
    with pytest.raises(FormatError):
        dvsgrasp.read_events(path)
    path.write_bytes(b"\x00" * 64)
    with pytest.raises(FormatError, match="AEDAT 1.0"):
        dvsgrasp.read_events(path)
    with pytest.raises(FormatError):
        dvsgrasp.read_events(path, format="aedat2")


def test_writer_rejects_what_does_not_fit(tmp_path):
    with pytest.raises(FormatError, match="128x128"):
        dvsgrasp.write_events(tmp_path / "a.aedat", Recording(_random_events(5, w=200, h=10), 200, 10))
    with pytest.raises(CorruptDataError, match="outside"):
        dvsgrasp.write_events(tmp_path / "a.aedat", Recording(_random_events(5, w=200, h=10), 128, 128))
    with pytest.raises(CorruptDataError, match="32-bit"):
        dvsgrasp.write_events(tmp_path / "a.aedat", Recording(_random_events(5, t0=2**33), 128, 128))


def test_writer_wraps_long_recordings(tmp_path):
    t = np.cumsum([0, 2**31 - 1, 2**31 - 1, 2**31 - 1, 2**31 - 1, 10]).astype(np.int64)
    ev = make_events(t, [1, 2, 3, 4, 5, 6], [1, 2, 3, 4, 5, 6], [1, 0, 1, 0, 1, 0])
    path = tmp_path / "long.aedat"
    dvsgrasp.write_events(path, Recording(ev, 128, 128))
    np.testing.assert_array_equal(dvsgrasp.read_events(path).events["t"], t)


def test_header_edge_cases(tmp_path):
    # a first record whose address starts with the byte '#' after an explicit end-of-header line
    ev = make_events([7], [127 - 0x11], [0x23 & 0x7F], [0])
    raw = bytearray(_aedat2.encode_dvs128(ev))
    raw[0] = ord("#")  # bit 29 set: ignored by the DVS128 masks (jAER ignores it too)
    path = tmp_path / "h.aedat"
    path.write_bytes(_aedat2._header_bytes() + bytes(raw))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        rec = dvsgrasp.read_events(path)
    assert len(rec) == 1 and rec.events["t"][0] == 7


def test_aedat_1_0_six_byte_records_read_like_2_0(tmp_path):
    """jAER's older AEDAT 1.0: int16 address + int32 timestamp (6 bytes), same DVS128 address bits."""
    import warnings

    from dvsgrasp import iter_chunks, read_events, write_events
    from dvsgrasp.events import Recording, make_events

    rng = np.random.default_rng(4)
    n = 5000
    ev = make_events(np.sort(rng.integers(0, 10**6, n)), rng.integers(0, 128, n), rng.integers(0, 128, n), rng.integers(0, 2, n))
    v2 = tmp_path / "v2.aedat"
    write_events(v2, Recording(ev, 128, 128))
    raw = v2.read_bytes()
    start = raw.index(b"\n", raw.index(b"#End Of ASCII Header")) + 1 if b"#End Of ASCII Header" in raw else len(raw) - 8 * n
    r8 = np.frombuffer(raw[start:], dtype=[("a", ">u4"), ("t", ">u4")])
    r6 = np.empty(len(r8), dtype=[("a", ">u2"), ("t", ">u4")])
    r6["a"], r6["t"] = r8["a"], r8["t"]
    v1 = tmp_path / "v1.aedat"
    v1.write_bytes(raw[:start].replace(b"#!AER-DAT2.0", b"#!AER-DAT1.0", 1) + r6.tobytes())
    got = read_events(v1)
    assert got.meta["version"] == "1.0" and got.sensor_size == (128, 128)
    np.testing.assert_array_equal(got.events, ev)
    np.testing.assert_array_equal(np.concatenate([c.events for c in iter_chunks(v1, chunk_events=999)]), ev)
    v1.write_bytes(v1.read_bytes()[:-4])
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        assert len(read_events(v1)) == n - 1
    assert any("6-byte AEDAT 1.0 record" in str(x.message) for x in w)
