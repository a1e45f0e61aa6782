"""AEDAT 3.1 (cAER / DV, the DVS128 Gesture format): polarity packets read with numpy.

Layout: ``#!AER-DAT3.1`` header lines up to ``#!END-HEADER``, then packets. Each packet has a 28-byte
little-endian header — int16 eventType, int16 eventSource, int32 eventSize, int32 eventTSOffset,
int32 eventTSOverflow, int32 eventCapacity, int32 eventNumber, int32 eventValid — followed by
``eventCapacity × eventSize`` bytes. Polarity packets (type 1, 8-byte events): uint32 data with
bit 0 = valid, bit 1 = polarity (1 ON), bits 2–16 = y, bits 17–31 = x; then int32 timestamp (µs),
extended to 64 bits by ``eventTSOverflow << 31``. Other packet types (special, frame, IMU...) and
invalid events are skipped (``meta["n_skipped_packets"]``, ``meta["n_invalid"]``).

Convention
----------
libcaer puts (0, 0) at the top-left pixel; dvsgrasp's y grows upwards: ``y = height − 1 − y_file``.

Sensor size: from the ``#Source <id>: <camera>`` line (DVS128 128 × 128, DAVIS240 240 × 180,
DAVIS346 346 × 260, DAVIS640 640 × 480, DVXplorer 640 × 480); when the header names no known
camera, 128 × 128 (the DVS128 Gesture data set is the format's main use).
"""

from __future__ import annotations

import re
from typing import Any, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording
from ._aedat2 import parse_header
from ._common import check_order, warn_truncated

__all__ = ["read", "iter_chunks", "PACKET_HEADER"]

PACKET_HEADER = np.dtype(
    [("type", "<i2"), ("source", "<i2"), ("size", "<i4"), ("ts_offset", "<i4"), ("ts_overflow", "<i4"),
     ("capacity", "<i4"), ("number", "<i4"), ("valid", "<i4")]
)
_POLARITY = 1
_EVENT = np.dtype([("d", "<u4"), ("t", "<i4")])
_CAMERAS = (
    ("DVXPLORER", (640, 480)),
    ("DAVIS346", (346, 260)),
    ("DAVIS240", (240, 180)),
    ("DAVIS640", (640, 480)),
    ("DAVIS128", (128, 128)),
    ("DVS128", (128, 128)),
)
DEFAULT_SIZE = (128, 128)
_MAX_PACKET = 1 << 30


def _size(meta: dict[str, Any], lines: list[str]) -> tuple[int, int]:
    for line in lines:
        m = re.match(r"#\s*Source\s+\d+\s*:\s*(.+)$", line)
        if m:
            name = m.group(1).strip()
            meta["source"] = name
            for frag, size in _CAMERAS:
                if frag in name.upper().replace(" ", ""):
                    meta["sensor_size_from"] = f"source {name}"
                    return size
    meta["sensor_size_from"] = "default 128x128 (no known camera in the header)"
    return DEFAULT_SIZE


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    with open(path, "rb") as f:
        header = parse_header(f, path, b"#!AER-DAT3")
        if not header.version.startswith("3"):
            raise FormatError(f"{path}: AEDAT version {header.version}; expected 3.x")
        meta = dict(header.meta)
        meta["header"] = header.lines
        w, h = _size(meta, header.lines)
        pos = header.data_start
        n_events = 0
        n_invalid = 0
        n_skipped = 0
        last: int | None = None
        pending: list[np.ndarray] = []
        n_pending = 0
        while True:
            raw = f.read(PACKET_HEADER.itemsize)
            if not raw:
                break
            if len(raw) < PACKET_HEADER.itemsize:
                warn_truncated(path, len(raw), pos, "28-byte AEDAT 3.1 packet header")
                break
            ph = np.frombuffer(raw, dtype=PACKET_HEADER)[0]
            size, cap, number = int(ph["size"]), int(ph["capacity"]), int(ph["number"])
            if size <= 0 or cap < 0 or number < 0 or number > cap or size * cap > _MAX_PACKET:
                raise CorruptDataError(
                    f"{path}: packet header at byte {pos} has eventSize={size}, eventCapacity={cap}, "
                    f"eventNumber={number}; expected 0 <= number <= capacity and a positive size"
                )
            body_len = size * cap
            body = f.read(body_len)
            start = pos
            pos += PACKET_HEADER.itemsize + len(body)
            truncated = len(body) < body_len
            if int(ph["type"]) != _POLARITY:
                n_skipped += 1
                if truncated:
                    warn_truncated(path, PACKET_HEADER.itemsize + len(body), start, "AEDAT 3.1 packet")
                    break
                continue
            if size != 8:
                raise CorruptDataError(f"{path}: polarity packet at byte {start} has eventSize={size}; expected 8")
            n_complete = min(number, len(body) // 8)
            if truncated:
                kept = 8 * n_complete
                warn_truncated(path, len(body) - kept, start + PACKET_HEADER.itemsize + kept,
                               "AEDAT 3.1 polarity packet")
            rec = np.frombuffer(body[: 8 * n_complete], dtype=_EVENT)
            valid = (rec["d"] & 1) == 1
            n_invalid += int(np.count_nonzero(~valid))
            rec = rec[valid]
            x = (rec["d"] >> 17) & 0x7FFF
            y = (rec["d"] >> 2) & 0x7FFF
            bad = (x >= w) | (y >= h)
            if bad.any():
                i = int(np.argmax(bad))
                raise CorruptDataError(
                    f"{path}: event {n_events + n_pending + i} (packet at byte {start}) at (x={int(x[i])}, y={int(y[i])}) "
                    f"lies outside the {w}x{h} sensor"
                )
            if (rec["t"] < 0).any():
                raise CorruptDataError(f"{path}: packet at byte {start} holds a negative timestamp")
            t = (np.int64(int(ph["ts_overflow"])) << 31) | rec["t"].astype(np.int64)
            check_order(t, path, n_events + n_pending, last)
            if len(t):
                last = int(t[-1])
            ev = np.empty(len(rec), dtype=EVENT_DTYPE)
            ev["t"] = t
            ev["x"] = x
            ev["y"] = (h - 1) - y.astype(np.int32)
            ev["p"] = (rec["d"] >> 1) & 1
            pending.append(ev)
            n_pending += len(ev)
            m = {**meta, "n_invalid": n_invalid, "n_skipped_packets": n_skipped}
            while n_pending >= chunk_events:
                allev = np.concatenate(pending)
                yield Recording(allev[:chunk_events], w, h, format="aedat3", meta=m, path=path)
                n_events += chunk_events
                rest = allev[chunk_events:]
                pending, n_pending = ([rest], len(rest)) if len(rest) else ([], 0)
            if truncated:
                break
        if n_pending:
            yield Recording(np.concatenate(pending), w, h, format="aedat3",
                            meta={**meta, "n_invalid": n_invalid, "n_skipped_packets": n_skipped}, path=path)


def read(path: str) -> Recording:
    parts = list(iter_chunks(path, 1 << 22))
    if not parts:
        with open(path, "rb") as f:
            header = parse_header(f, path, b"#!AER-DAT3")
        meta = dict(header.meta)
        w, h = _size(meta, header.lines)
        return Recording(np.zeros(0, EVENT_DTYPE), w, h, format="aedat3", meta=meta, path=path)
    ev = parts[0].events if len(parts) == 1 else np.concatenate([p.events for p in parts])
    return parts[-1].with_events(ev)
