"""Prophesee files: RAW EVT 2.0, RAW EVT 3.0 and DAT v2 — our own vectorised numpy decoders.

All three start with ``%`` text lines (date, plugin, ``evt 2.0``/``evt 3.0``, geometry...).

EVT 2.0 (32-bit little-endian words, type in bits 31–28)
    0x0 CD_OFF / 0x1 CD_ON: t low 6 bits in 27–22, x in 21–11, y in 10–0;
    0x8 EV_TIME_HIGH: t >> 6 in 27–0. t = (time_high << 6) | t_low (34 bits, unwrapped).
EVT 3.0 (16-bit little-endian words, type in bits 15–12)
    0x0 ADDR_Y (y in 10–0), 0x2 ADDR_X (one event: polarity bit 11, x in 10–0), 0x3 VECT_BASE_X
    (polarity bit 11, base x), 0x4 VECT_12 / 0x5 VECT_8 (a bit mask of events at base x + i, then the
    base advances by 12 / 8), 0x6 TIME_LOW (t bits 11–0), 0x8 TIME_HIGH (t bits 23–12); EXT_TRIGGER,
    OTHERS and CONTINUED words carry no CD events. The 24-bit time is unwrapped to int64.
DAT v2 (``% Version 2``; after the header one byte event type, one byte event size = 8)
    little-endian uint32 t (µs, unwrapped), uint32 data: x bits 0–13, y bits 14–27, polarity 28–31.

Convention
----------
Prophesee sensors put y = 0 on the **top** row; dvsgrasp's y grows upwards, so y is flipped:
``y = height − 1 − y_sensor``. x is unchanged.

Timestamp policy (EVT 2.0 and EVT 3.0)
--------------------------------------
Each event takes the time of the **last TIME_HIGH and TIME_LOW words before it, literally**; then,
as a safety net, an event never gets a time earlier than one already given (``t = max(t, running
max)``, counted in ``meta["n_time_held"]``) so that the Recording stays sorted without reordering
or dropping events. Counter wraps (TIME_HIGH falling by more than half its range) are unwrapped.

Why: in evt3_sample.raw the camera re-sends TIME_HIGH about every 1 ms and follows it with one
out-of-sequence TIME_LOW that the very next word corrects (word 28,315: TIME_HIGH 0xb2d, TIME_LOW
0x32b, TIME_LOW 0x320, then 0x321, 0x322...; 11 such places). No event lies between the stray word
and its correction, and the corrected sequence continues without a gap, so the stray word is the
error and the literal times are the sensor's clock: they rise monotonically and agree exactly with
evlib. Holding the *stream* time at the stray value (faery) delays the next 1,455 events by 1–11 µs;
treating the step back as a 2^12 µs wrap (expelliarmus) shifts 199,475 events by multiples of
4096 µs. Neither is what the sensor measured; raising would reject a normal recording.
"""

from __future__ import annotations

import re
from typing import Any, BinaryIO, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording
from ._common import decode_header_line, check_order, read_whole_records, warn_truncated

__all__ = [
    "read_evt2",
    "read_evt3",
    "read_dat",
    "iter_chunks_evt2",
    "iter_chunks_evt3",
    "iter_chunks_dat",
    "parse_header",
]

_MAX_HEADER = 1 << 20

# plugin-name fragments → sensor size, for RAW headers that carry no geometry
_PLUGIN_SIZES = (
    ("genx320", (320, 320)),
    ("imx636", (1280, 720)),
    ("imx8", (1280, 720)),
    ("gen41", (1280, 720)),
    ("gen4", (1280, 720)),
    ("gen31", (640, 480)),
    ("gen3", (640, 480)),
)
#: Default sensor when a RAW header names neither geometry nor a known plugin (Gen4 / IMX636 HD).
RAW_DEFAULT_SIZE = (1280, 720)
#: Default sensor of DAT files without ``% Width``/``% Height`` (the ATIS behind N-CARS & co.).
DAT_DEFAULT_SIZE = (304, 240)

_POP8 = np.array([bin(i).count("1") for i in range(256)], dtype=np.int64)


def parse_header(f: BinaryIO, path: str) -> tuple[int, list[str], dict[str, Any]]:
    """Read the ``%`` lines; return (data_start, lines, meta) with ``f`` at the first data byte."""
    lines: list[str] = []
    pos = 0
    while True:
        f.seek(pos)
        peek = f.read(1)
        if peek != b"%":
            break
        line = peek + f.readline(4096)
        if not line.endswith(b"\n"):
            raise CorruptDataError(f"{path}: header line at byte {pos} does not end with a newline within 4 KiB")
        text, pos = decode_header_line(line, pos, path, _MAX_HEADER)
        lines.append(text)
        if text.strip().lower() == "% end":
            break
    f.seek(pos)
    if not lines:
        raise FormatError(f"{path}: expected a Prophesee header ('%' lines) at byte 0")
    meta: dict[str, Any] = {"header": lines, "data_start": pos}
    for text in lines:
        body = text[1:].strip()
        key, _, value = body.partition(" ")
        key, value = key.strip().lower(), value.strip()
        if key in ("date", "plugin_name", "serial_number", "integrator_name", "firmware_version", "system_id",
                   "version", "camera_integrator_name", "sensor_generation", "evt"):
            meta[key] = value
        elif key == "format":
            meta["format_line"] = value
            for part in value.split(";"):
                k, _, v = part.partition("=")
                if k.strip().lower() in ("width", "height") and v.strip().isdigit():
                    meta[k.strip().lower()] = int(v)
        elif key == "geometry":
            m = re.fullmatch(r"(\d+)\s*x\s*(\d+)", value)
            if m:
                meta["width"], meta["height"] = int(m.group(1)), int(m.group(2))
        elif key in ("width", "height") and value.isdigit():
            meta[key] = int(value)
    return pos, lines, meta


def _raw_size(meta: dict[str, Any], path: str) -> tuple[int, int]:
    if "width" in meta and "height" in meta:
        w, h = int(meta["width"]), int(meta["height"])
        if not (0 < w <= 4096 and 0 < h <= 4096):
            raise CorruptDataError(f"{path}: header geometry {w}x{h} is not plausible (expected 1..4096)")
        meta["sensor_size_from"] = "header"
        return w, h
    plugin = str(meta.get("plugin_name", "")).lower()
    for frag, size in _PLUGIN_SIZES:
        if frag in plugin:
            meta["sensor_size_from"] = f"plugin_name {meta.get('plugin_name')}"
            return size
    meta["sensor_size_from"] = "default (no geometry or known plugin in the header)"
    return RAW_DEFAULT_SIZE


def _check_xy(x: np.ndarray, y: np.ndarray, w: int, h: int, path: str, first: int) -> None:
    bad = (x >= w) | (y >= h)
    if bad.any():
        i = int(np.argmax(bad))
        raise CorruptDataError(
            f"{path}: event {first + i} at sensor (x={int(x[i])}, y={int(y[i])}) lies outside the {w}x{h} sensor"
        )


def _ffill_index(mask: np.ndarray) -> np.ndarray:
    """For each position, the index of the last True at or before it (−1 when none)."""
    idx = np.where(mask, np.arange(len(mask)), -1)
    np.maximum.accumulate(idx, out=idx)
    return idx


class _Clock:
    """Holds time monotonic across chunks (see the module's timestamp policy)."""

    def __init__(self) -> None:
        self.last = np.iinfo(np.int64).min
        self.n_held = 0

    def hold(self, t: np.ndarray) -> np.ndarray:
        if len(t) == 0:
            return t
        m = np.maximum.accumulate(t)
        np.maximum(m, self.last, out=m)
        held = np.count_nonzero(m != t)
        self.n_held += int(held)
        self.last = int(m[-1])
        return m


# --------------------------------------------------------------------------------------------- EVT 2.0

class _Evt2:
    def __init__(self, path: str, w: int, h: int):
        self.path, self.w, self.h = path, w, h
        self.th = 0  # last TIME_HIGH (unwrapped, units of 64 µs)
        self.th_raw = -1
        self.th_off = 0  # multiple of 2^28 added by TIME_HIGH wraps so far
        self.clock = _Clock()
        self.n_events = 0
        self.n_words = 0

    def decode(self, words: np.ndarray) -> np.ndarray:
        typ = words >> 28
        is_th = typ == 8
        if is_th.any():
            thv = (words[is_th] & 0x0FFFFFFF).astype(np.int64)
            prev = np.empty_like(thv)
            prev[0] = self.th_raw if self.th_raw >= 0 else thv[0]
            prev[1:] = thv[:-1]
            wraps = np.cumsum((thv - prev) < -(1 << 27))
            # unwrapped TIME_HIGH values of this chunk, continuing the previous chunk's wraps
            thu = self.th_off + thv + (wraps << 28)
            self.th_off += int(wraps[-1]) << 28
            self.th_raw = int(thv[-1])
            base = np.concatenate(([self.th], thu))
            self.th = int(thu[-1])
            th_at = base[np.cumsum(is_th)]
        else:
            th_at = np.full(len(words), self.th, dtype=np.int64)
        is_ev = typ <= 1
        w = words[is_ev]
        ev = np.empty(len(w), dtype=EVENT_DTYPE)
        x = (w >> 11) & 0x7FF
        y = w & 0x7FF
        _check_xy(x, y, self.w, self.h, self.path, self.n_events)
        ev["x"] = x
        ev["y"] = (self.h - 1) - y.astype(np.int32)
        ev["p"] = typ[is_ev]
        t = (th_at[is_ev] << 6) | ((w >> 22) & 0x3F).astype(np.int64)
        ev["t"] = self.clock.hold(t)
        self.n_events += len(ev)
        self.n_words += len(words)
        return ev


# --------------------------------------------------------------------------------------------- EVT 3.0

class _Evt3:
    def __init__(self, path: str, w: int, h: int):
        self.path, self.w, self.h = path, w, h
        self.y = 0
        self.base = 0
        self.pol = 0
        self.high = 0  # unwrapped TIME_HIGH (units of 4096 µs)
        self.high_raw = -1
        self.high_off = 0  # multiple of 2^12 added by TIME_HIGH wraps so far
        self.low = 0
        self.clock = _Clock()
        self.n_events = 0
        self.n_triggers = 0

    def decode(self, words: np.ndarray) -> np.ndarray:
        n = len(words)
        wd = words.astype(np.int64)
        typ = wd >> 12
        is_y, is_x, is_b = typ == 0x0, typ == 0x2, typ == 0x3
        is12, is8 = typ == 0x4, typ == 0x5
        is_lo, is_hi = typ == 0x6, typ == 0x8
        self.n_triggers += int(np.count_nonzero(typ == 0xA))

        # time: TIME_HIGH (unwrapped) and TIME_LOW forward-filled; a TIME_HIGH keeps the last TIME_LOW
        # until the next TIME_LOW arrives (it is always sent right after).
        if is_hi.any():
            hv = wd[is_hi] & 0xFFF
            prev = np.empty_like(hv)
            prev[0] = self.high_raw if self.high_raw >= 0 else hv[0]
            prev[1:] = hv[:-1]
            wraps = np.cumsum((hv - prev) < -(1 << 11))
            hu = self.high_off + hv + (wraps << 12)
            self.high_off += int(wraps[-1]) << 12
            self.high_raw = int(hv[-1])
            high_at = np.concatenate(([self.high], hu))[np.cumsum(is_hi)]
            self.high = int(hu[-1])
        else:
            high_at = np.full(n, self.high, dtype=np.int64)
        low_at = np.concatenate(([self.low], wd[is_lo] & 0xFFF))[np.cumsum(is_lo)] if is_lo.any() else np.full(n, self.low)
        if is_lo.any():
            self.low = int(wd[is_lo][-1] & 0xFFF)
        t_word = (high_at << 12) | low_at

        y_at = np.concatenate(([self.y], wd[is_y] & 0x7FF))[np.cumsum(is_y)]
        if is_y.any():
            self.y = int(wd[is_y][-1] & 0x7FF)

        # vector base: last VECT_BASE_X value plus the 12/8 steps of the vector words since
        inc = np.where(is12, 12, 0) + np.where(is8, 8, 0)
        cx = np.concatenate(([0], np.cumsum(inc)))  # cx[i] = sum of inc[:i]
        jb = _ffill_index(is_b)
        bval = wd & 0x7FF
        base_at = np.where(jb >= 0, bval[np.maximum(jb, 0)] - cx[np.maximum(jb, 0)], self.base) + cx[:-1]
        pol_b = np.where(jb >= 0, (wd[np.maximum(jb, 0)] >> 11) & 1, self.pol)
        if n:
            self.base = int(base_at[-1] + inc[-1]) if not is_b[-1] else int(bval[-1])
            self.pol = int(pol_b[-1])

        cnt = np.zeros(n, dtype=np.int64)
        cnt[is_x] = 1
        m12 = wd & 0xFFF
        cnt[is12] = _POP8[m12[is12] & 0xFF] + _POP8[m12[is12] >> 8]
        cnt[is8] = _POP8[wd[is8] & 0xFF]
        total = int(cnt.sum())
        offs = np.cumsum(cnt) - cnt
        ox = np.empty(total, dtype=np.int64)
        oy = np.empty(total, dtype=np.int64)
        op = np.empty(total, dtype=np.int8)
        ot = np.empty(total, dtype=np.int64)

        i = np.nonzero(is_x)[0]
        pos = offs[i]
        ox[pos] = wd[i] & 0x7FF
        oy[pos] = y_at[i]
        op[pos] = (wd[i] >> 11) & 1
        ot[pos] = t_word[i]
        for mask_words, width in ((is12, 12), (is8, 8)):
            i = np.nonzero(mask_words)[0]
            if len(i) == 0:
                continue
            bits = ((wd[i, None] >> np.arange(width)) & 1).astype(bool)
            rank = np.cumsum(bits, axis=1) - 1
            pos = (offs[i, None] + rank)[bits]
            ox[pos] = (base_at[i, None] + np.arange(width))[bits]
            rows = np.broadcast_to(i[:, None], bits.shape)[bits]
            oy[pos] = y_at[rows]
            op[pos] = pol_b[rows]
            ot[pos] = t_word[rows]

        _check_xy(ox, oy, self.w, self.h, self.path, self.n_events)
        ev = np.empty(total, dtype=EVENT_DTYPE)
        ev["x"] = ox
        ev["y"] = (self.h - 1) - oy
        ev["p"] = op
        ev["t"] = self.clock.hold(ot)
        self.n_events += total
        return ev


# ------------------------------------------------------------------------------------------------ RAW

def _raw_chunks(path: str, fmt: str, chunk_events: int) -> Iterator[Recording]:
    f = open(path, "rb")
    with f:
        start, lines, meta = parse_header(f, path)
        declared = _declared_evt(meta)
        if declared and declared != fmt:
            raise FormatError(f"{path}: header declares {declared.upper()}, not {fmt.upper()}")
        w, h = _raw_size(meta, path)
        word = 4 if fmt == "evt2" else 2
        dec: Any = _Evt2(path, w, h) if fmt == "evt2" else _Evt3(path, w, h)
        dtype = np.dtype("<u4") if fmt == "evt2" else np.dtype("<u2")
        nwords = max(1, chunk_events if fmt == "evt2" else chunk_events // 2 + 1)
        for buf in read_whole_records(f, path, word, nwords, start, f"{word}-byte {fmt.upper()} word"):
            ev = dec.decode(np.frombuffer(buf, dtype=dtype))
            m = {**meta, "n_time_held": dec.clock.n_held}
            if fmt == "evt3":
                m["n_triggers"] = dec.n_triggers
            for s in range(0, len(ev), chunk_events):
                yield Recording(ev[s : s + chunk_events], w, h, format=fmt, meta=m, path=path)


def _declared_evt(meta: dict[str, Any]) -> str | None:
    evt = str(meta.get("evt", "")).strip()
    if evt.startswith("2"):
        return "evt2"
    if evt.startswith("3"):
        return "evt3"
    fl = str(meta.get("format_line", "")).upper()
    if fl.startswith("EVT3"):
        return "evt3"
    if fl.startswith("EVT2"):
        return "evt2"
    return None


def _whole(chunks: Iterator[Recording], path: str, fmt: str, size_fn) -> Recording:  # noqa: ANN001
    parts = list(chunks)
    if not parts:
        with open(path, "rb") as f:
            _, _, meta = parse_header(f, path)
        w, h = size_fn(meta, path)
        return Recording(np.zeros(0, EVENT_DTYPE), w, h, format=fmt, meta=meta, path=path)
    ev = parts[0].events if len(parts) == 1 else np.concatenate([p.events for p in parts])
    return parts[-1].with_events(ev)


def iter_chunks_evt2(path: str, chunk_events: int) -> Iterator[Recording]:
    return _raw_chunks(path, "evt2", chunk_events)


def iter_chunks_evt3(path: str, chunk_events: int) -> Iterator[Recording]:
    return _raw_chunks(path, "evt3", chunk_events)


def read_evt2(path: str) -> Recording:
    return _whole(_raw_chunks(path, "evt2", 1 << 22), path, "evt2", _raw_size)


def read_evt3(path: str) -> Recording:
    return _whole(_raw_chunks(path, "evt3", 1 << 22), path, "evt3", _raw_size)


# ------------------------------------------------------------------------------------------------ DAT

_DAT_RECORD = np.dtype([("t", "<u4"), ("d", "<u4")])


def _dat_size(meta: dict[str, Any], path: str) -> tuple[int, int]:
    if "width" in meta and "height" in meta:
        w, h = int(meta["width"]), int(meta["height"])
        if not (0 < w <= 16384 and 0 < h <= 16384):
            raise CorruptDataError(f"{path}: header geometry {w}x{h} is not plausible")
        meta["sensor_size_from"] = "header"
        return w, h
    meta["sensor_size_from"] = "default: ATIS 304x240 (no Width/Height lines in the header)"
    return DAT_DEFAULT_SIZE


def iter_chunks_dat(path: str, chunk_events: int) -> Iterator[Recording]:
    with open(path, "rb") as f:
        start, lines, meta = parse_header(f, path)
        w, h = _dat_size(meta, path)
        version = str(meta.get("version", "2")).strip()
        if version not in ("1", "2"):
            raise FormatError(f"{path}: DAT version {version!r}; expected 1 or 2")
        pos = start
        if version == "2":
            typ_size = f.read(2)
            if len(typ_size) < 2:
                if typ_size:
                    warn_truncated(path, len(typ_size), start, "DAT event-type/size pair")
                return
            ev_type, ev_size = typ_size[0], typ_size[1]
            if ev_type not in (0x00, 0x0C) or ev_size != 8:
                raise FormatError(
                    f"{path}: byte {start}: DAT event type 0x{ev_type:02x} of size {ev_size}; expected a CD/Event2D "
                    "type (0x00 or 0x0c) of 8 bytes"
                )
            meta["event_type"] = ev_type
            pos += 2
        last_raw = -1
        offset = 0
        clock_prev: int | None = None
        n_done = 0
        for buf in read_whole_records(f, path, 8, chunk_events, pos, "8-byte DAT record"):
            rec = np.frombuffer(buf, dtype=_DAT_RECORD)
            if len(rec) == 0:
                continue
            d = rec["d"]
            x = d & 0x3FFF
            y = (d >> 14) & 0x3FFF
            p = d >> 28
            _check_xy(x, y, w, h, path, n_done)
            if (p > 1).any():
                i = int(np.argmax(p > 1))
                raise CorruptDataError(f"{path}: event {n_done + i} has polarity {int(p[i])}; expected 0 or 1")
            t = rec["t"].astype(np.int64)
            prev = np.concatenate(([last_raw if last_raw >= 0 else t[0]], t[:-1]))
            wraps = (t - prev) < -(1 << 31)
            if wraps.any() or offset:
                t = t + offset + (np.cumsum(wraps) << 32)
                offset += int(np.count_nonzero(wraps)) << 32
            last_raw = int(rec["t"][-1])
            check_order(t, path, n_done, clock_prev)
            clock_prev = int(t[-1])
            ev = np.empty(len(rec), dtype=EVENT_DTYPE)
            ev["t"] = t
            ev["x"] = x
            ev["y"] = (h - 1) - y.astype(np.int32)
            ev["p"] = p
            n_done += len(ev)
            yield Recording(ev, w, h, format="dat", meta=meta, path=path)


def read_dat(path: str) -> Recording:
    return _whole(iter_chunks_dat(path, 1 << 22), path, "dat", _dat_size)
