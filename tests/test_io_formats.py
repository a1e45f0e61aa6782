"""Every reader against the real recordings (reference_decodes.jsonl) and synthetic files of known content."""

from __future__ import annotations

import numpy as np
import pytest

import dvsgrasp
from dvsgrasp import CorruptDataError, EventOrderError, FormatError, TruncatedDataWarning
from dvsgrasp.events import make_events

# file -> (format, sensor size, y flipped against the reference decoders' top-left rows)
REAL = {
    "colleenpamchen_jAER/DVS128-2017-03-21-short.aedat": ("aedat2", (128, 128), False),
    "colleenpamchen_jAER/DVS128-2017-03-21T16-00-20-0700-0.aedat": ("aedat2", (128, 128), False),
    "tonic/sample_aedat_header.aedat": ("aedat2", (346, 260), False),
    "tonic/sample.aedat4": ("aedat4", (320, 240), True),
    "aestream/davis.aedat4": ("aedat4", (346, 260), True),
    "event-vision-library/sample.aedat4": ("aedat4", (346, 260), True),
    "expelliarmus/evt2_sample.raw": ("evt2", (640, 480), True),
    "faery/evt2.raw": ("evt2", (640, 480), True),
    "expelliarmus/evt3_sample.raw": ("evt3", (1280, 720), True),
    "expelliarmus/evt3_test_pedestrians.raw": ("evt3", (1280, 720), True),
    "expelliarmus/NCARS_obj_004397_td.dat": ("dat", (304, 240), True),
    "tonic/sample_ncars.dat": ("dat", (304, 240), True),
    "tonic/sample_nmnist.bin": ("bin", (34, 34), True),
    "event-vision-library/faces_easy_0001.bin": ("bin", (240, 180), True),
    "faery/dvs.es": ("es", (320, 240), True),
}

# EVT3 timestamps: the decoders disagree (see docs/io.md); ours follows the literal TIME_LOW words.
T_LAST_DECODER = {
    "expelliarmus/evt3_sample.raw": "evlib",
    "expelliarmus/evt3_test_pedestrians.raw": "faery",
}


def _refs(reference_decodes, name):
    refs = [r for r in reference_decodes if r["file"] == name]
    assert refs, name
    return refs


@pytest.mark.real
@pytest.mark.parametrize("name", sorted(REAL))
def test_real_file_matches_independent_decoders(real_dir, reference_decodes, name):
    fmt, size, flipped = REAL[name]
    path = real_dir / name
    assert dvsgrasp.detect_format(path) == fmt
    rec = dvsgrasp.read_events(path)
    assert rec.format == fmt and rec.sensor_size == size and rec.path == str(path)
    dvsgrasp.validate_events(rec.events, rec.sensor_size)
    s = rec.summary()
    h = size[1]
    for ref in _refs(reference_decodes, name):
        assert s["n_events"] == ref["n"], ref["decoder"]
        assert s["n_on"] == ref["n_on"], ref["decoder"]
        if ref["n"] == 0:
            continue
        assert [s["x_min"], s["x_max"]] == ref["x"], ref["decoder"]
        y = [h - 1 - ref["y"][1], h - 1 - ref["y"][0]] if flipped else ref["y"]
        assert [s["y_min"], s["y_max"]] == y, ref["decoder"]
        assert s["t_first_us"] == ref["t_first"], ref["decoder"]
        if name in T_LAST_DECODER and not ref["decoder"].startswith(T_LAST_DECODER[name]):
            continue
        assert s["t_last_us"] == ref["t_last"], ref["decoder"]


@pytest.mark.real
@pytest.mark.parametrize("name", sorted(n for n in REAL if REAL[n][0] != "es"))
def test_real_file_chunks_equal_whole(real_dir, name):
    path = real_dir / name
    whole = dvsgrasp.read_events(path).events
    chunks = list(dvsgrasp.iter_chunks(path, chunk_events=3001))
    assert all(0 < len(c) <= 3001 for c in chunks)
    got = np.concatenate([c.events for c in chunks]) if chunks else whole[:0]
    np.testing.assert_array_equal(got, whole)


@pytest.mark.real
@pytest.mark.parametrize("name", ["expelliarmus/evt3_sample.raw", "expelliarmus/evt2_sample.raw", "aestream/davis.aedat4"])
def test_real_file_equals_faery_event_by_event(real_dir, name):
    faery = pytest.importorskip("faery")
    path = real_dir / name
    rec = dvsgrasp.read_events(path)
    ref = faery.events_stream_from_file(path).to_array()
    np.testing.assert_array_equal(rec.events["x"], ref["x"])
    np.testing.assert_array_equal(rec.events["y"], rec.height - 1 - ref["y"].astype(np.int64))
    np.testing.assert_array_equal(rec.events["p"], ref["on"])
    dt = ref["t"].astype(np.int64) - rec.events["t"]
    if name == "expelliarmus/evt3_sample.raw":
        # faery holds the stream time after each stray TIME_LOW; the literal times are ≤ 11 µs earlier
        assert np.count_nonzero(dt) == 1455 and dt.min() == 0 and dt.max() == 11
    else:
        assert not dt.any()


# ------------------------------------------------------------------------------------- synthetic EVT 3.0

def _evt3_file(tmp_path, words, header=b"% evt 3.0\n% geometry 32x16\n"):
    path = tmp_path / "s.raw"
    path.write_bytes(header + np.asarray(words, dtype="<u2").tobytes())
    return path


def test_evt3_vectors_and_addresses(tmp_path):
    words = [
        0x8000 | 0x001,  # TIME_HIGH 1  → t = 4096 + low
        0x6000 | 0x005,  # TIME_LOW 5
        0x0000 | 3,      # ADDR_Y 3
        0x2000 | 0x800 | 7,  # ADDR_X x=7 ON
        0x3000 | 10,     # VECT_BASE_X 10, OFF
        0x4000 | 0b100000000101,  # VECT_12: x = 10, 12, 21
        0x5000 | 0b10000001,      # VECT_8:  x = 22, 29
        0x6000 | 0x009,  # TIME_LOW 9
        0x2000 | 1,      # ADDR_X x=1 OFF
        0xA000,          # EXT_TRIGGER: no CD event
    ]
    rec = dvsgrasp.read_events(_evt3_file(tmp_path, words))
    assert rec.sensor_size == (32, 16) and rec.format == "evt3"
    assert list(rec.events["x"]) == [7, 10, 12, 21, 22, 29, 1]
    assert list(rec.events["y"]) == [15 - 3] * 7
    assert list(rec.events["p"]) == [1, 0, 0, 0, 0, 0, 0]
    assert list(rec.events["t"]) == [4101] * 6 + [4105]
    for n in (1, 2, 3):  # the same through chunks of every size (state carried across)
        got = np.concatenate([c.events for c in dvsgrasp.iter_chunks(rec.path, chunk_events=n)])
        np.testing.assert_array_equal(got, rec.events)


def test_evt3_time_policy_literal_then_held(tmp_path):
    words = [0x8001, 0x6010, 0x0002, 0x2003,  # t = 4096+16
             0x6008, 0x2004,                  # literal step back to 4096+8: held at 4112
             0x6020, 0x2005,                  # 4096+32
             0x8000, 0x6001, 0x2006]          # TIME_HIGH 1 → 0 (not a wrap: small): held at 4128
    rec = dvsgrasp.read_events(_evt3_file(tmp_path, words))
    assert list(rec.events["t"]) == [4112, 4112, 4128, 4128]
    assert rec.meta["n_time_held"] == 2


def test_evt3_time_high_wrap(tmp_path):
    words = [0x8FFF, 0x6FFF, 0x2001, 0x8000, 0x6001, 0x2002]
    rec = dvsgrasp.read_events(_evt3_file(tmp_path, words))
    assert list(rec.events["t"]) == [(1 << 24) - 1, (1 << 24) + 1]


def test_evt3_bad_input(tmp_path):
    with pytest.raises(CorruptDataError, match="outside the 32x16"):
        dvsgrasp.read_events(_evt3_file(tmp_path, [0x8001, 0x0020, 0x2001]))  # y = 32
    with pytest.raises(FormatError, match="declares EVT3"):
        dvsgrasp.read_events(_evt3_file(tmp_path, [0x8001]), format="evt2")
    path = _evt3_file(tmp_path, [0x8001, 0x6001, 0x0001, 0x2001])
    path.write_bytes(path.read_bytes() + b"\x01")
    with pytest.warns(TruncatedDataWarning, match="last 1 byte"):
        assert len(dvsgrasp.read_events(path)) == 1


def test_evt2_synthetic(tmp_path):
    def cd(on, tl, x, y):
        return (on << 28) | (tl << 22) | (x << 11) | y
    words = [0x8 << 28 | 2, cd(1, 5, 3, 4), cd(0, 63, 639, 479), 0x8 << 28 | 3, cd(1, 0, 0, 0), 0xA << 28]
    path = tmp_path / "e2.raw"
    path.write_bytes(b"% evt 2.0\n% plugin_name hal_plugin_gen3_fx3\n" + np.array(words, "<u4").tobytes())
    rec = dvsgrasp.read_events(path)
    assert rec.format == "evt2" and rec.sensor_size == (640, 480)
    assert list(rec.events["t"]) == [2 * 64 + 5, 2 * 64 + 63, 3 * 64]
    assert list(rec.events["x"]) == [3, 639, 0] and list(rec.events["y"]) == [475, 0, 479]
    assert list(rec.events["p"]) == [1, 0, 1]


def test_dat_synthetic_and_bad(tmp_path):
    rec = np.zeros(3, dtype=[("t", "<u4"), ("d", "<u4")])
    rec["t"] = [1, 5, 9]
    rec["d"] = [(1 << 28) | (2 << 14) | 3, (0 << 28) | (0 << 14) | 303, (1 << 28) | (239 << 14)]
    head = b"% Data file containing Event2D events.\n% Version 2\n"
    path = tmp_path / "e.dat"
    path.write_bytes(head + bytes([0, 8]) + rec.tobytes())
    r = dvsgrasp.read_events(path)
    assert list(r.events["x"]) == [3, 303, 0] and list(r.events["y"]) == [237, 239, 0]
    assert list(r.events["p"]) == [1, 0, 1] and list(r.events["t"]) == [1, 5, 9]
    bad = rec.copy()
    bad["t"] = [1, 9, 5]
    path.write_bytes(head + bytes([0, 8]) + bad.tobytes())
    with pytest.raises(EventOrderError, match="event 2"):
        dvsgrasp.read_events(path)
    path.write_bytes(head + bytes([0x0E, 8]) + rec.tobytes())
    with pytest.raises(FormatError, match="event type 0x0e"):
        dvsgrasp.read_events(path)
    path.write_bytes(b"% Height 10\n% Width 10\n% Version 2\n" + bytes([0, 8]) + rec.tobytes())
    with pytest.raises(CorruptDataError, match="outside the 10x10"):
        dvsgrasp.read_events(path)


def test_bin_overflow_and_truncation(tmp_path):
    def rec(x, y, p, t):
        return bytes([x, y, (p << 7) | ((t >> 16) & 0x7F), (t >> 8) & 0xFF, t & 0xFF])
    data = rec(1, 2, 1, 100) + rec(0, 240, 0, 0) + rec(3, 4, 0, 50) + rec(33, 33, 1, 60)
    path = tmp_path / "n.bin"
    path.write_bytes(data + b"\x01\x02")
    with pytest.warns(TruncatedDataWarning, match="last 2 byte"):
        r = dvsgrasp.read_events(path)
    assert r.sensor_size == (34, 34)
    assert list(r.events["t"]) == [100, 50 + 8192, 60 + 8192]
    assert list(r.events["x"]) == [1, 3, 33] and list(r.events["y"]) == [31, 29, 0]
    assert list(r.events["p"]) == [1, 0, 1]
    path.write_bytes(rec(1, 2, 1, 100) + rec(1, 2, 1, 99))
    with pytest.raises(EventOrderError):
        dvsgrasp.read_events(path)


# ----------------------------------------------------------------------------------- AEDAT 3.1 (synthetic)

def encode_aedat3(events, height=128, source="DVS128", per_packet=1000, extra_packets=True):
    """A test-only AEDAT 3.1 encoder: polarity packets (and a special packet) as cAER writes them."""
    from dvsgrasp.io._aedat3 import PACKET_HEADER

    out = [b"#!AER-DAT3.1\r\n#Format: RAW\r\n", f"#Source 1: {source}\r\n".encode(),
           b"#Start-Time: 2017-01-01 00:00:00 (TZ+0000)\r\n#!END-HEADER\r\n"]
    for s in range(0, len(events), per_packet):
        ev = events[s : s + per_packet]
        overflow = int(ev["t"][0]) >> 31
        assert (ev["t"] >> 31 == overflow).all()
        body = np.empty(len(ev), dtype=[("d", "<u4"), ("t", "<i4")])
        body["d"] = (ev["x"].astype(np.uint32) << 17) | ((height - 1 - ev["y"].astype(np.uint32)) << 2) \
            | (ev["p"].astype(np.uint32) << 1) | 1
        body["t"] = ev["t"] & 0x7FFFFFFF
        ph = np.zeros(1, PACKET_HEADER)
        ph[0] = (1, 1, 8, 4, overflow, len(ev), len(ev), len(ev))
        out.append(ph.tobytes() + body.tobytes())
        if extra_packets:
            sp = np.zeros(1, PACKET_HEADER)
            sp[0] = (0, 1, 8, 4, overflow, 1, 1, 1)  # a SPECIAL packet: skipped
            out.append(sp.tobytes() + b"\x00" * 8)
    return b"".join(out)


def _events(n, w=128, h=128, t0=0, seed=0):
    rng = np.random.default_rng(seed)
    return make_events(t0 + np.cumsum(rng.integers(0, 30, n)), rng.integers(0, w, n), rng.integers(0, h, n),
                       rng.integers(0, 2, n))


def test_aedat3_round_trip(tmp_path):
    ev = _events(3500)
    path = tmp_path / "g.aedat"
    path.write_bytes(encode_aedat3(ev))
    assert dvsgrasp.detect_format(path) == "aedat3"
    rec = dvsgrasp.read_events(path)
    assert rec.format == "aedat3" and rec.sensor_size == (128, 128)
    np.testing.assert_array_equal(rec.events, ev)
    assert rec.meta["n_skipped_packets"] == 4
    got = np.concatenate([c.events for c in dvsgrasp.iter_chunks(path, chunk_events=777)])
    np.testing.assert_array_equal(got, ev)


def test_aedat3_overflow_davis_and_invalid(tmp_path):
    ev = _events(10, w=346, h=260, t0=(1 << 31) + 5)
    data = bytearray(encode_aedat3(ev, height=260, source="DAVIS346B", extra_packets=False))
    path = tmp_path / "d.aedat"
    path.write_bytes(bytes(data))
    rec = dvsgrasp.read_events(path)
    assert rec.sensor_size == (346, 260)
    np.testing.assert_array_equal(rec.events, ev)
    start = data.index(b"#!END-HEADER\r\n") + 14 + 28
    data[start] &= 0xFE  # first event invalid
    path.write_bytes(bytes(data))
    rec = dvsgrasp.read_events(path)
    np.testing.assert_array_equal(rec.events, ev[1:])
    assert rec.meta["n_invalid"] == 1


def test_aedat3_truncated_and_corrupt(tmp_path):
    ev = _events(100)
    data = encode_aedat3(ev, per_packet=50, extra_packets=False)
    path = tmp_path / "t.aedat"
    path.write_bytes(data[:-13])
    with pytest.warns(TruncatedDataWarning, match="last 3 byte"):
        rec = dvsgrasp.read_events(path)
    np.testing.assert_array_equal(rec.events, ev[:98])
    path.write_bytes(data[: data.index(b"#!END-HEADER\r\n") + 14 + 10])
    with pytest.warns(TruncatedDataWarning, match="last 10 byte"):
        assert len(dvsgrasp.read_events(path)) == 0
    bad = bytearray(data)
    start = data.index(b"#!END-HEADER\r\n") + 14
    bad[start + 20 : start + 24] = (10**6).to_bytes(4, "little")  # eventNumber > capacity
    path.write_bytes(bytes(bad))
    with pytest.raises(CorruptDataError, match="eventNumber"):
        dvsgrasp.read_events(path)


# ---------------------------------------------------------------------------------------- detection

def test_detection_by_magic_beats_extension(tmp_path):
    ev = _events(10)
    p = tmp_path / "looks_like.csv"
    dvsgrasp.write_events(p, dvsgrasp.Recording(ev, 128, 128), format="aedat2")
    assert dvsgrasp.detect_format(p) == "aedat2"
    np.testing.assert_array_equal(dvsgrasp.read_events(p).events, ev)
    with pytest.raises((FormatError, CorruptDataError)):
        dvsgrasp.read_events(p, format="npz")
    q = tmp_path / "x.raw"
    q.write_bytes(b"\x00\x01")
    with pytest.raises(FormatError, match="Prophesee"):
        dvsgrasp.detect_format(q)


@pytest.mark.real
def test_aedat4_truncated_and_bad_header(real_dir, tmp_path):
    data = (real_dir / "aestream/davis.aedat4").read_bytes()
    path = tmp_path / "cut.aedat4"
    path.write_bytes(data[: len(data) // 2])
    with pytest.warns(TruncatedDataWarning, match=r"at byte 543465; the last 52270 byte"):
        rec = dvsgrasp.read_events(path)
    whole = dvsgrasp.read_events(real_dir / "aestream/davis.aedat4")
    np.testing.assert_array_equal(rec.events, whole.events[: len(rec)])
    assert 0 < len(rec) < len(whole)
    bad = bytearray(data)
    bad[285] = 0xE1  # not UTF-8 inside the XML description: the library would abort the process
    path.write_bytes(bytes(bad))
    with pytest.raises(CorruptDataError, match="not UTF-8 XML"):
        dvsgrasp.read_events(path)
    path.write_bytes(data[:20])
    with pytest.raises(CorruptDataError, match="header claims"):
        dvsgrasp.read_events(path)


def test_every_format_is_one_registry_entry_and_the_lists_come_from_it():
    from dvsgrasp.io import FORMATS, REGISTRY, WRITABLE_FORMATS, FileFormat
    from dvsgrasp.io._formats import register_format
    from dvsgrasp.io._detect import EXTENSIONS, sniff

    assert FORMATS == tuple(REGISTRY) and set(WRITABLE_FORMATS) == {n for n, f in REGISTRY.items() if f.writable}
    for name, f in REGISTRY.items():
        for m in f.magic:
            assert sniff(m + b"\0" * 16) == name
        for ext in f.extensions:
            assert EXTENSIONS[ext] == name
    with pytest.raises(ValueError, match="registered already"):
        register_format(FileFormat("npy", "_npy", "again"))
