"""Fuzzing every binary reader: random bytes, truncations, bit flips and header edits.

Only the project's exception types (and TruncatedDataWarning) may come out, and whatever is
returned must be a valid recording (sorted, inside the sensor) — never a traceback, never garbage.
"""

from __future__ import annotations

import os
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import dvsgrasp
from dvsgrasp import DvsGraspError, TruncatedDataWarning
from dvsgrasp.events import make_events

from conftest import REAL_DIR  # tests/ is on sys.path (rootdir conftest): the seeds are built at collection
from test_io_formats import REAL, encode_aedat3

SETTINGS = settings(max_examples=int(os.environ.get("DVSGRASP_FUZZ_EXAMPLES", 60)), deadline=None, suppress_health_check=[HealthCheck.too_slow])
_SEED_BYTES = 24_000  # a prefix of each real file: enough for headers and thousands of events, fast to fuzz


def _synthetic_seeds() -> dict[str, bytes]:
    rng = np.random.default_rng(5)
    n = 300
    ev = make_events(np.cumsum(rng.integers(0, 40, n)), rng.integers(0, 128, n), rng.integers(0, 128, n),
                     rng.integers(0, 2, n))
    seeds = {}
    with tempfile.TemporaryDirectory() as d:
        for fmt, ext in (("aedat2", "aedat"), ("npz", "npz"), ("hdf5", "h5")):
            p = Path(d) / f"s.{ext}"
            dvsgrasp.write_events(p, dvsgrasp.Recording(ev, 128, 128), format=fmt)
            seeds[fmt] = p.read_bytes()
        p = Path(d) / "c.npz"
        np.savez_compressed(p, t=ev["t"], x=ev["x"], y=ev["y"], p=ev["p"], width=128, height=128)
        seeds["npz_compressed"] = p.read_bytes()
    seeds["aedat3"] = encode_aedat3(ev, per_packet=64)
    evt3 = [0x8001, 0x6001, 0x0005, 0x2001, 0x3004, 0x4FFF, 0x5055, 0x6002, 0x0007, 0x2803, 0xA001] * 20
    seeds["evt3"] = b"% evt 3.0\n% geometry 64x32\n" + np.array(evt3, "<u2").tobytes()
    evt2 = [0x80000002, 0x10401805, 0x00FFF00A, 0x80000003, 0x10000000] * 20
    seeds["evt2"] = b"% evt 2.0\n% plugin_name hal_plugin_gen3_fx3\n" + np.array(evt2, "<u4").tobytes()
    dat = np.zeros(50, dtype=[("t", "<u4"), ("d", "<u4")])
    dat["t"] = np.arange(50) * 3
    dat["d"] = (np.arange(50) % 2 << 28) | (np.arange(50) << 14) | np.arange(50)
    seeds["dat"] = b"% Data file containing Event2D events.\n% Version 2\n" + bytes([0, 8]) + dat.tobytes()
    seeds["bin"] = b"".join(
        bytes([i % 34, (i * 7) % 34, (i % 2) << 7, 0, i]) for i in range(200))
    return seeds


SEEDS = _synthetic_seeds()
REAL_SEEDS: dict[str, tuple[str, bytes]] = {}
if REAL_DIR.is_dir():
    for _name, (_fmt, _, _) in REAL.items():
        _p = REAL_DIR / _name
        if _p.exists():
            with open(_p, "rb") as _f:
                REAL_SEEDS[_name] = (_fmt, _f.read(_SEED_BYTES if _fmt not in ("aedat4", "es", "npz", "hdf5") else 1 << 30))

BINARY_FORMATS = ("aedat2", "aedat3", "aedat4", "evt2", "evt3", "dat", "bin", "es", "npz", "hdf5")
EXT = {"npz_compressed": ".npz", "aedat2": ".aedat", "aedat3": ".aedat", "aedat4": ".aedat4", "evt2": ".raw", "evt3": ".raw", "dat": ".dat",
       "bin": ".bin", "es": ".es", "npz": ".npz", "hdf5": ".h5"}


def _check(data: bytes, fmt: str | None, ext: str) -> None:
    """Decode ``data`` (forced ``fmt`` or detected); only project errors may escape, results must be valid."""
    fd, name = tempfile.mkstemp(suffix=ext)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", TruncatedDataWarning)
            try:
                rec = dvsgrasp.read_events(name, format=fmt)
            except DvsGraspError as exc:
                assert "\n" not in str(exc), f"a multi-line message: {exc!r}"
                return
            dvsgrasp.validate_events(rec.events, rec.sensor_size)
            try:
                n = 0
                for chunk in dvsgrasp.iter_chunks(name, chunk_events=997, format=fmt):
                    dvsgrasp.validate_events(chunk.events, chunk.sensor_size)
                    n += len(chunk)
            except DvsGraspError:
                return
            assert n == len(rec)
    finally:
        os.unlink(name)


@pytest.mark.parametrize("fmt", BINARY_FORMATS)
@SETTINGS
@given(data=st.binary(max_size=600))
def test_random_bytes(fmt, data):
    _check(data, fmt, EXT[fmt])


@SETTINGS
@given(data=st.binary(max_size=600), ext=st.sampled_from(sorted(set(EXT.values()) | {".csv", ".txt", ""})))
def test_random_bytes_detected(data, ext):
    _check(data, None, ext)


def _mutations(seed: bytes):
    return st.one_of(
        st.integers(0, len(seed)).map(lambda k: seed[:k]),  # truncation
        st.lists(st.tuples(st.integers(0, max(0, len(seed) - 1)), st.integers(0, 7)), min_size=1, max_size=8).map(
            lambda flips: _flip(seed, flips)),  # bit flips
        st.tuples(st.integers(0, min(len(seed), 400)), st.binary(min_size=1, max_size=12)).map(
            lambda e: seed[: e[0]] + e[1] + seed[e[0] + len(e[1]) :]),  # header edits: overwrite early bytes
    )


def _flip(seed: bytes, flips) -> bytes:  # noqa: ANN001
    b = bytearray(seed)
    for pos, bit in flips:
        if b:
            b[pos % len(b)] ^= 1 << bit
    return bytes(b)


@pytest.mark.parametrize("fmt", sorted(SEEDS))
@SETTINGS
@given(data=st.data())
def test_mutated_synthetic_files(fmt, data):
    seed = SEEDS[fmt]
    _check(data.draw(_mutations(seed)), fmt.split("_")[0], EXT[fmt])


@pytest.mark.real
@pytest.mark.parametrize("name", sorted(REAL_SEEDS) or ["(real data absent)"])
@settings(max_examples=int(os.environ.get("DVSGRASP_FUZZ_EXAMPLES", 40)), deadline=None,
          suppress_health_check=[HealthCheck.too_slow])
@given(data=st.data())
def test_mutated_real_files(name, data):
    if name not in REAL_SEEDS:
        pytest.skip(f"real recordings not found at {REAL_DIR}")
    fmt, seed = REAL_SEEDS[name]
    _check(data.draw(_mutations(seed)), fmt, EXT[fmt])


def test_an_npz_member_flagged_encrypted_is_corrupt_data(tmp_path):
    """Found by the fuzzer: a flipped flag bit makes zipfile ask for a password (RuntimeError), which must not escape."""
    from dvsgrasp.errors import CorruptDataError
    from dvsgrasp.events import Recording, make_events
    from dvsgrasp.io import read_events, write_events

    path = tmp_path / "enc.npz"
    write_events(path, Recording(make_events([0, 1, 2], [1, 2, 3], [1, 2, 3], [1, 0, 1]), 128, 128), format="npz")
    b = bytearray(path.read_bytes())
    for sig, flag in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):  # local and central headers: bit 0 = encrypted
        i = b.find(sig)
        while i >= 0:
            b[i + flag] |= 1
            i = b.find(sig, i + 4)
    path.write_bytes(bytes(b))
    with pytest.raises(CorruptDataError, match="encrypted"):
        read_events(path)
