"""jAER AEDAT 2.0: ``#`` header lines, then big-endian (int32 address, int32 timestamp) records.

Also AEDAT 1.0 (``#!AER-DAT1.0``): the same header, then (int16 address, int32 timestamp) records of 6 bytes.

Address layouts (from jAER's own extractors, ``ch.unizh.ini.jaer.chip.retina.DVS128.Extractor`` and
``eu.seebetter.ini.chips.davis.DavisBaseCamera``; the DVS128 one also in jAER's MATLAB
``extractRetinaEventsFromAddr.m``):

DVS128 (128 × 128)
    x = 127 − ((a & 0xFE) >> 1), y = (a & 0x7F00) >> 8, ON when bit 0 is **clear**
    (jAER: ``type = (1 − a) & 1``, type 1 = ON). Bit 15 (sync / external input) or bit 31 set:
    a special event, not a pixel.
DAVIS240/346/640/208 (``AEChip`` names ``...davis.Davis240C``, ``Davis346red``...)
    bit 31 = 0 and bit 10 = 0: a DVS event with x = (W − 1) − ((a & 0x3FF000) >> 12),
    y = (a & 0x7FC00000) >> 22, ON when bit 11 (0x800) is set. Bit 31 set: an APS sample or IMU
    word; bit 10 set: an external-input event. Neither is an event here; they are counted in
    ``meta["n_special"]``.

Both mirror x so that the picture is upright with y up (origin bottom-left), the dvsgrasp convention.

Timestamps are a 32-bit µs counter that wraps every 2^32 µs ≈ 71.6 min. They are read unsigned and
unwrapped to int64: a step back by more than 2^31 µs is a wrap (+2^32), any other step back is an
:class:`~dvsgrasp.EventOrderError`.
"""

from __future__ import annotations

import datetime as _dt
import os
import re
from dataclasses import dataclass, field
from typing import Any, BinaryIO, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording, check_events
from ._common import decode_header_line, check_bounds, read_whole_records, warn_truncated

__all__ = ["MAGIC", "read", "iter_chunks", "write", "parse_header", "Aedat2Writer"]

MAGIC = b"#!AER-DAT2.0"
_RECORD = np.dtype([("a0", "u1"), ("a1", "u1"), ("a2", "u1"), ("a3", "u1"), ("t", ">u4")])
_RECORD_WORDS = np.dtype([("a", ">u4"), ("t", ">u4")])
_RECORD_V1 = np.dtype([("a", ">u2"), ("t", ">u4")])
_WRAP = np.int64(1) << 32
_HALF = np.int64(1) << 31
_BLOCK = 1 << 14  # events decoded per pass: keeps the temporaries in cache (measured best of 2^13..2^17)
# EVENT_DTYPE seen as t, x+y in one 32-bit word, p: one strided write for both coordinates
_OUT_WORDS = np.dtype([("t", "<i8"), ("xy", "<u4"), ("p", "u1")])
_MAX_HEADER = 16 << 20  # a header longer than 16 MiB is not a header

DVS128_CHIP = "ch.unizh.ini.jaer.chip.retina.DVS128"

# AEChip class-name patterns → (layout, width, height). Matched on the last dotted component.
_CHIPS = (
    (re.compile(r"^(DVS128|Tmpdiff128|eDVS|DVS128Bare|DVS128andCochlea)", re.I), "dvs128", 128, 128),
    (re.compile(r"^DAVIS240", re.I), "davis", 240, 180),
    (re.compile(r"^DAVIS346", re.I), "davis", 346, 260),
    (re.compile(r"^DAVIS640", re.I), "davis", 640, 480),
    (re.compile(r"^DAVIS208", re.I), "davis", 208, 192),
    (re.compile(r"^DAVIS128", re.I), "davis", 128, 128),
)


@dataclass
class Header:
    """What an AEDAT 2.0/3.x header says."""

    version: str
    data_start: int
    lines: list[str] = field(default_factory=list)
    meta: dict[str, Any] = field(default_factory=dict)


def parse_header(f: BinaryIO, path: str, magic_prefix: bytes = b"#!AER-DAT") -> Header:
    """Read the ``#`` lines at the start of ``f``; leave ``f`` at the first data byte.

    The header ends at the first line that does not start with ``#``, or right after a line
    ``#End Of ASCII Header`` (jAER) / ``#!END-HEADER`` (AEDAT 3.x), so a first record that
    happens to begin with the byte ``#`` is not mistaken for a header line.

    Raises
    ------
    FormatError
        The first line is not ``#!AER-DAT<version>``.
    CorruptDataError
        A header line is not text, or the header never ends within 16 MiB.
    """
    first = f.readline(256)
    if not first.startswith(magic_prefix):
        raise FormatError(f"{path}: expected an AEDAT header starting with {magic_prefix.decode()!r} at byte 0")
    version = first[len(b"#!AER-DAT") :].strip().decode("ascii", "replace")
    lines: list[str] = []
    pos = len(first)
    while True:
        peek = f.read(1)
        if peek != b"#":
            if peek:
                f.seek(pos)
            break
        line = peek + f.readline(_MAX_HEADER)
        if not line.endswith(b"\n"):
            if len(line) >= _MAX_HEADER:
                raise CorruptDataError(f"{path}: header line at byte {pos} does not end within 16 MiB")
            # The file ends inside a header line: no event follows, and the header itself was cut short.
            warn_truncated(path, len(line), pos, "an unfinished header line")
        text, pos = decode_header_line(line, pos, path, _MAX_HEADER)
        lines.append(text)
        if text.startswith("#End Of ASCII Header") or text.startswith("#!END-HEADER"):
            break
    meta: dict[str, Any] = {"version": version, "data_start": pos}
    for text in lines:
        body = text.lstrip("#").strip()
        key, sep, value = body.partition(":")
        if not sep:
            continue
        key = key.strip()
        value = value.strip()
        if key == "AEChip":
            meta["chip"] = value
        elif key == "Creation time":
            m = re.search(r"(-?\d+)\s*$", value)
            if m:
                meta["creation_time_ms"] = int(m.group(1))
        elif key == "Creation date":
            meta["creation_date"] = value
        elif key == "HardwareInterface":
            meta["hardware_interface"] = value
        elif key == "Timestamps tick":
            meta["timestamp_tick"] = value
        elif key == "DataStartTime":
            m = re.search(r"(-?\d+)\s*$", value)
            if m:
                meta["data_start_time_ms"] = int(m.group(1))
        elif key == "dvsgrasp sensor size":
            m = re.fullmatch(r"(\d+)x(\d+)", value)
            if m:
                meta["sensor_size"] = (int(m.group(1)), int(m.group(2)))
        elif key in ("Format", "Source", "Start-Time"):
            meta[key.lower().replace("-", "_")] = value
    return Header(version=version, data_start=pos, lines=lines, meta=meta)


def chip_layout(chip: str | None, path: str) -> tuple[str, int, int]:
    """``(layout, width, height)`` for an ``AEChip`` class name; DVS128 when the header names none.

    Raises
    ------
    FormatError
        The header names a chip whose address layout dvsgrasp does not know.
    """
    if not chip:
        # Header-less chip: jAER's early recordings (and eDVS tools) are DVS128 files.
        return "dvs128", 128, 128
    name = chip.rsplit(".", 1)[-1]
    for pattern, layout, w, h in _CHIPS:
        if pattern.match(name):
            return layout, w, h
    raise FormatError(
        f"{path}: unsupported AEChip {chip!r}; known: DVS128, DAVIS240, DAVIS346, DAVIS640, DAVIS208, DAVIS128"
    )


class _Decoder:
    """Decodes consecutive record blocks of one file, carrying the timestamp unwrap state."""

    def __init__(self, path: str, layout: str, width: int, height: int, data_start: int):
        self.path = path
        self.layout = layout
        self.width = width
        self.height = height
        self.data_start = data_start
        self.n_records = 0  # records decoded so far (events + special)
        self.n_events = 0
        self.n_special = 0
        self.last_raw = -1  # last raw (unsigned 32-bit) timestamp seen, -1 before the first
        self.offset = np.int64(0)  # multiple of 2^32 added by the wraps so far
        self._tmp: tuple[np.ndarray, np.ndarray] | None = None  # reused uint32 work buffers (one block)

    def decode(self, buf: "bytes | bytearray | memoryview | np.ndarray") -> np.ndarray:
        """Decode whole records ``buf`` into a new event array."""
        out = np.empty(len(buf) // 8, dtype=EVENT_DTYPE)
        m = self.decode_into(buf, out)
        return out[:m] if m < len(out) else out

    def decode_into(self, buf: "bytes | bytearray | memoryview | np.ndarray", out: np.ndarray) -> int:
        """Decode whole records ``buf`` into the start of ``out``; return the number of events written."""
        if self.layout == "dvs128":
            rec = np.frombuffer(buf, dtype="<u8")
        else:
            rec = np.frombuffer(buf, dtype=_RECORD)
        n = len(rec)
        m = 0
        for s in range(0, n, _BLOCK):
            if self.layout == "dvs128":
                m += self._decode_dvs128(rec[s : s + _BLOCK], out[m:])
            else:
                m += self._decode_davis(rec[s : s + _BLOCK], out[m:])
        self.n_records += n
        return m

    def _decode_dvs128(self, r: np.ndarray, out: np.ndarray) -> int:
        """DVS128 records as little-endian uint64 words (memory order a0 a1 a2 a3 t0 t1 t2 t3).

        Why this shape: every operation runs on contiguous 32-bit temporaries that stay in cache,
        and the packed output is written in three strided passes (t, x+y as one 32-bit word, p).
        """
        lo = r.astype(np.uint32)  # the address bytes; in this word a0 is bits 0-7 ... a3 bits 24-31
        special = lo & np.uint32(0x00800080)  # address bit 31 (a0 bit 7) or bit 15 (a2 bit 7)
        if special.any():
            keep = special == 0
            self.n_special += int(len(keep) - np.count_nonzero(keep))
            r, lo = r[keep], lo[keep]
        n = len(r)
        o = out[:n].view(_OUT_WORDS)
        # x = 127 - ((a & 0xFE) >> 1) = 127 - (a3 >> 1); y = (a & 0x7F00) >> 8 = a2 & 0x7F; ON = bit 0 clear
        if self._tmp is None:
            self._tmp = (np.empty(_BLOCK, np.uint32), np.empty(_BLOCK, np.uint32))
        a, b = self._tmp[0][:n], self._tmp[1][:n]
        # x + (y << 16) = (127 - (a3 >> 1)) | ((a2 & 0x7F) << 16), in place on reused buffers
        np.right_shift(lo, np.uint32(25), out=a)
        np.subtract(np.uint32(127), a, out=a)
        np.bitwise_and(lo, np.uint32(0x007F0000), out=b)
        np.bitwise_or(a, b, out=a)
        o["xy"] = a
        np.right_shift(lo, np.uint32(24), out=b)
        np.bitwise_and(b, np.uint32(1), out=b)
        np.bitwise_xor(b, np.uint32(1), out=b)
        o["p"] = b
        if self.width < 128 or self.height < 128:
            check_bounds(out[:n], self.width, self.height, self.path, self.n_events)
        if n:
            ts = (r >> np.uint64(32)).astype(np.uint32).byteswap()  # the big-endian timestamp
            if self.offset == 0 and int(ts[0]) >= self.last_raw and not (ts[1:] < ts[:-1]).any():
                o["t"] = ts
                self.last_raw = int(ts[-1])
            else:
                self._times(ts, out[:n])
        self.n_events += n
        return n

    def _decode_davis(self, r: np.ndarray, out: np.ndarray) -> int:
        """Decode DAVIS records ``r`` into the start of ``out``; return the number of events written."""
        special = (r["a0"] >= 0x80) | ((r["a2"] & 0x04) != 0)  # bit 31 (APS/IMU) or bit 10 (ext. input)
        if special.any():
            self.n_special += int(np.count_nonzero(special))
            r = r[~special]
        n = len(r)
        o = out[:n]
        a = np.ascontiguousarray(r).view(_RECORD_WORDS)["a"].astype(np.uint32)
        xr = (a >> 12) & 0x3FF
        y = (a >> 22) & 0x1FF
        p = (a >> 11) & 1
        bad = (xr >= self.width) | (y >= self.height)
        if bad.any():
            i = int(np.argmax(bad))
            raise CorruptDataError(
                f"{self.path}: event {self.n_events + i} (address 0x{int(a[i]):08x}) has x={int(xr[i])}, "
                f"y={int(y[i])}, outside the {self.width}x{self.height} sensor"
            )
        o["x"] = (self.width - 1) - xr.astype(np.int16)
        o["y"] = y
        o["p"] = p
        if n:
            self._times(r["t"], o)
        self.n_events += n
        return n

    def _times(self, ts_raw: np.ndarray, o: np.ndarray) -> None:
        o["t"] = ts_raw
        t = o["t"]
        first = int(t[0])
        step0 = self.last_raw >= 0 and first < self.last_raw
        back = t[1:] < t[:-1]
        if step0 or back.any():
            t_raw = t.copy()
            prev = np.empty_like(t_raw)
            prev[0] = self.last_raw if self.last_raw >= 0 else t_raw[0]
            prev[1:] = t_raw[:-1]
            d = t_raw - prev
            wraps = d < -_HALF
            wrong = (d < 0) & ~wraps
            if wrong.any():
                i = int(np.argmax(wrong))
                before = int(prev[i] + self.offset + _WRAP * np.count_nonzero(wraps[:i]))
                raise_order(self.path, self.data_start, self.n_records, self.n_events + i, before, int(t_raw[i]))
            t += self.offset + _WRAP * np.cumsum(wraps, dtype=np.int64)
            self.offset = self.offset + _WRAP * int(np.count_nonzero(wraps))
            self.last_raw = int(t_raw[-1])
        else:
            self.last_raw = int(t[-1])
            if self.offset:
                t += self.offset


def raise_order(path: str, data_start: int, n_records: int, event: int, before: int, raw: int) -> None:
    from ..errors import EventOrderError

    raise EventOrderError(
        f"{path}: timestamps go backwards at event {event} (record at or after byte {data_start + 8 * n_records}): "
        f"{before} -> raw {raw} µs; expected non-decreasing 32-bit µs timestamps (wraps are steps back by > 2^31)"
    )


def _open(path: str) -> tuple[BinaryIO, Header, str, int, int]:
    f = open(path, "rb")
    try:
        header = parse_header(f, path, b"#!AER-DAT")
        if header.version not in ("1.0", "2.0"):
            raise FormatError(f"{path}: AEDAT version {header.version!r} at byte 0; this reader takes 1.0 and 2.0")
        layout, w, h = chip_layout(header.meta.get("chip"), path)
        if layout == "dvs128" and "sensor_size" in header.meta:
            sw, sh = header.meta["sensor_size"]
            if 0 < sw <= 128 and 0 < sh <= 128:
                w, h = sw, sh
    except BaseException:
        f.close()
        raise
    return f, header, layout, w, h


def _record_size(header: Header) -> int:
    """AEDAT 1.0 records are 6 bytes (int16 address, int32 timestamp); AEDAT 2.0 records 8."""
    return 6 if header.version == "1.0" else 8


def _widen(buf: Any, rsize: int) -> Any:
    """AEDAT 1.0 records as AEDAT 2.0 ones (the address zero-extended to 32 bits), so one decoder reads both."""
    if rsize == 8:
        return buf
    r6 = np.frombuffer(buf, dtype=_RECORD_V1)
    r8 = np.empty(len(r6), dtype=_RECORD_WORDS)
    r8["a"] = r6["a"]
    r8["t"] = r6["t"]
    return r8.view(np.uint8)


def _meta(header: Header, layout: str, dec: _Decoder) -> dict[str, Any]:
    meta = dict(header.meta)
    meta["layout"] = layout
    meta["header"] = header.lines
    meta["n_special"] = dec.n_special
    return meta


def read(path: str) -> Recording:
    """Read a whole AEDAT 2.0 (or 1.0) file. See the module docstring for the layouts."""
    f, header, layout, w, h = _open(path)
    dec = _Decoder(path, layout, w, h, header.data_start)
    rs = _record_size(header)
    with f:
        size = os.fstat(f.fileno()).st_size - header.data_start
        n = max(size, 0) // rs
        events = np.empty(n, dtype=EVENT_DTYPE)
        # Read in blocks into one reused buffer: no copy of the whole file is ever held.
        block = bytearray(rs << 20)
        view = memoryview(block)
        m = done = 0
        while done < n:
            k = min(len(block) // rs, n - done)
            got = f.readinto(view[: rs * k])
            if got < rs * k:  # the file shrank while we read it
                k = got // rs
                if k == 0:
                    break
            m += dec.decode_into(_widen(view[: rs * k], rs), events[m:])
            done += k
        if size % rs:
            warn_truncated(path, size % rs, header.data_start + rs * n, f"{rs}-byte AEDAT {header.version} record")
        if m < n:
            events = events[:m].copy()
    return Recording(events, w, h, format="aedat2", meta=_meta(header, layout, dec), path=path)


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    """Yield consecutive chunks of at most ``chunk_events`` events, reading one chunk's records at a time."""
    f, header, layout, w, h = _open(path)
    dec = _Decoder(path, layout, w, h, header.data_start)
    rs = _record_size(header)
    with f:
        for buf in read_whole_records(f, path, rs, chunk_events, header.data_start,
                                      f"{rs}-byte AEDAT {header.version} record"):
            events = dec.decode(_widen(buf, rs))
            if len(events):
                yield Recording(events, w, h, format="aedat2", meta=_meta(header, layout, dec), path=path)


# ----------------------------------------------------------------------------------------------- writer

def _header_bytes(chip: str = DVS128_CHIP, created: _dt.datetime | None = None, extra: list[str] | None = None) -> bytes:
    created = created or _dt.datetime.now(_dt.timezone.utc)
    ms = int(created.timestamp() * 1000)
    lines = [
        "#!AER-DAT2.0",
        "# This is a raw AE data file - do not edit",
        "# Data format is int32 address, int32 timestamp (8 bytes total), repeated for each event",
        "# Timestamps tick: 1 us",
        f"# Creation date: {created.strftime('%a %b %d %H:%M:%S %Z %Y')}",
        f"# Creation time: System.currentTimeMillis() {ms}",
        "# Written by: dvsgrasp",
        f"# AEChip: {chip}",
    ]
    for line in extra or []:
        lines.append("# " + line.replace("\r", " ").replace("\n", " "))
    lines.append("#End Of ASCII Header")
    # jAER writes CRLF line ends.
    return ("\r\n".join(lines) + "\r\n").encode("utf-8")


def encode_dvs128(events: np.ndarray, t_offset: int = 0) -> bytes:
    """Big-endian records for DVS128 events (the exact inverse of the reader's mapping)."""
    rec = np.empty(len(events), dtype=_RECORD_WORDS)
    x = events["x"].astype(np.uint32)
    y = events["y"].astype(np.uint32)
    p = events["p"].astype(np.uint32)
    rec["a"] = (y << 8) | ((127 - x) << 1) | (p ^ 1)
    rec["t"] = ((events["t"] - t_offset) & 0xFFFFFFFF).astype(np.uint32)
    return rec.tobytes()


class Aedat2Writer:
    """Streams a DVS128 AEDAT 2.0 file: header first, then any number of event blocks.

    Timestamps are written modulo 2^32 µs, as the DVS128's counter does; consecutive events must
    lie less than 2^31 µs apart for the reader to unwrap them, and the first must be < 2^32 µs.
    """

    def __init__(self, path: "str | os.PathLike[str]", *, extra_header: list[str] | None = None,
                 created: _dt.datetime | None = None):
        self.path = os.fspath(path)
        self._f = open(self.path, "wb")
        self._f.write(_header_bytes(created=created, extra=extra_header))
        self._last: int | None = None
        self.n_events = 0

    def write(self, events: np.ndarray) -> None:
        check_events(events, what=self.path)
        if len(events) == 0:
            return
        check_bounds(events, 128, 128, self.path + " (AEDAT 2.0 DVS128 writer)", self.n_events)
        t = events["t"]
        if self._last is None and (t[0] < 0 or t[0] >= _WRAP):
            raise CorruptDataError(
                f"{self.path}: first timestamp {int(t[0])} µs does not fit AEDAT 2.0's 32-bit counter "
                "(expected 0 <= t < 2^32 µs; shift the times first)"
            )
        prev = np.concatenate(([self._last if self._last is not None else t[0]], t[:-1]))
        d = t - prev
        if (d < 0).any() or (d >= _HALF).any():
            i = int(np.argmax((d < 0) | (d >= _HALF)))
            raise CorruptDataError(
                f"{self.path}: event {self.n_events + i} steps {int(d[i])} µs from the one before; the AEDAT 2.0 "
                "writer needs non-decreasing times less than 2^31 µs apart"
            )
        badp = (events["p"] != 0) & (events["p"] != 1)
        if badp.any():
            i = int(np.argmax(badp))
            raise CorruptDataError(f"{self.path}: event {self.n_events + i} has polarity {events['p'][i]}, expected 0/1")
        self._f.write(encode_dvs128(events))
        self._last = int(t[-1])
        self.n_events += len(events)

    def close(self) -> None:
        self._f.close()

    def __enter__(self) -> "Aedat2Writer":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def write(path: str, recording: Recording) -> None:
    """Write ``recording`` as a jAER-readable DVS128 AEDAT 2.0 file.

    Raises
    ------
    FormatError
        The sensor is larger than 128 × 128 (the DVS128 address has 7 bits per axis).
    CorruptDataError
        An event lies outside 128 × 128, or the times do not fit the 32-bit counter (see :class:`Aedat2Writer`).
    """
    if recording.width > 128 or recording.height > 128:
        raise FormatError(
            f"{path}: AEDAT 2.0 DVS128 holds a 128x128 sensor, the recording is {recording.width}x{recording.height}"
        )
    extra = []
    if (recording.width, recording.height) != (128, 128):
        extra.append(f"dvsgrasp sensor size: {recording.width}x{recording.height}")
    # the header's creation time: the recording's own when it carries one (the simulator's fixed one, so that the
    # same seed gives the same bytes), else now
    ms = recording.meta.get("creation_time_ms")
    created = _dt.datetime.fromtimestamp(int(ms) / 1000, _dt.timezone.utc) if isinstance(ms, int) else None
    with Aedat2Writer(path, extra_header=extra, created=created) as w:
        for s in range(0, len(recording.events), 1 << 20):
            w.write(recording.events[s : s + (1 << 20)])
