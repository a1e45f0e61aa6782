"""AEDAT 4.0 (iniVation DV) through the ``aedat`` package (neuromorphicsystems, MIT).

The file is a flatbuffer header and LZ4/ZSTD-compressed packets of several streams (events, frames,
IMU, triggers). We read the **first event stream** (``meta["stream_id"]``; the others are listed in
``meta["streams"]``) packet by packet, so :func:`iter_chunks` streams. The ``aedat`` package returns
structured arrays ``t`` (u8 µs), ``x``, ``y`` (u2) and ``on`` (bool), converted here.

Convention
----------
DV puts (0, 0) at the top-left pixel; dvsgrasp's y grows upwards, so ``y = height − 1 − y_file``.

Truncation: where the library stops inside a packet, the events of every complete packet are
returned and a :class:`~dvsgrasp.TruncatedDataWarning` names the bytes after the last complete
packet. A failure in the middle of an intact file is a :class:`~dvsgrasp.CorruptDataError`.
"""

from __future__ import annotations

import os
import struct
from typing import Any, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording
from ._common import FATAL, check_order, warn_truncated

__all__ = ["read", "iter_chunks"]

MAGIC = b"#!AER-DAT4.0\r\n"


def _decoder(path: str) -> Any:
    try:
        import aedat
    except ImportError:  # pragma: no cover - aedat is a core dependency
        raise FormatError(f"{path}: reading AEDAT 4 needs the 'aedat' package (pip install aedat)") from None
    with open(path, "rb") as f:
        head = f.read(len(MAGIC))
    if head != MAGIC:
        raise FormatError(f"{path}: expected '#!AER-DAT4.0' at byte 0")
    try:
        return aedat.Decoder(path)
    except (FileNotFoundError, *FATAL):
        raise
    except BaseException as exc:  # RuntimeError/OSError/ValueError, or a Rust panic (a BaseException)
        raise CorruptDataError(f"{path}: AEDAT 4 header cannot be decoded ({exc})") from None


def _packet_ends(path: str) -> list[int]:
    """Byte offsets where each framed packet ends (the file's own framing: int32 id, uint32 size)."""
    ends = []
    size = os.path.getsize(path)
    with open(path, "rb") as f:
        f.seek(len(MAGIC))
        raw = f.read(4)
        if len(raw) < 4:
            return ends
        pos = len(MAGIC) + 4 + struct.unpack("<I", raw)[0]
        while pos + 8 <= size:
            f.seek(pos)
            _, n = struct.unpack("<iI", f.read(8))
            if pos + 8 + n > size:
                break
            pos += 8 + n
            ends.append(pos)
    return ends


def _streams(dec: Any, path: str) -> dict[int, dict[str, Any]]:
    try:
        streams = dec.id_to_stream()
        return {int(k): dict(v) for k, v in streams.items()}
    except FATAL:
        raise
    except BaseException as exc:
        raise CorruptDataError(f"{path}: AEDAT 4 stream table cannot be decoded ({exc})") from None


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    dec = _decoder(path)
    streams = _streams(dec, path)
    ev_ids = sorted(k for k, v in streams.items() if v.get("type") == "events")
    if not ev_ids:
        raise FormatError(f"{path}: AEDAT 4 file without an event stream (streams: {streams})")
    sid = ev_ids[0]
    try:
        w, h = int(streams[sid]["width"]), int(streams[sid]["height"])
    except (KeyError, TypeError, ValueError):
        raise CorruptDataError(f"{path}: event stream {sid} has no valid width/height") from None
    if not (0 < w <= 1 << 15 and 0 < h <= 1 << 15):
        raise CorruptDataError(f"{path}: event stream size {w}x{h} is not plausible")
    meta = {"stream_id": sid, "streams": {int(k): dict(v) for k, v in streams.items()}}
    pending: list[np.ndarray] = []
    n_pending = 0
    n_packets = 0
    first = 0
    last: int | None = None
    it = iter(dec)
    while True:
        try:
            packet = next(it)
        except StopIteration:
            break
        except FATAL:
            raise
        except BaseException as exc:
            ends = _packet_ends(path)
            size = os.path.getsize(path)
            if len(ends) <= n_packets + 1 and (not ends or ends[-1] < size):
                at = ends[n_packets - 1] if 0 < n_packets <= len(ends) else (ends[-1] if ends else 0)
                warn_truncated(path, size - at, at, "AEDAT 4 packet")
                break
            raise CorruptDataError(f"{path}: AEDAT 4 packet {n_packets} cannot be decoded ({exc})") from None
        n_packets += 1
        if packet.get("stream_id") != sid or "events" not in packet:
            continue
        arr = packet["events"]
        ev = np.empty(len(arr), dtype=EVENT_DTYPE)
        t = arr["t"].astype(np.int64)
        if len(arr) and (arr["x"].max() >= w or arr["y"].max() >= h):
            bad = (arr["x"] >= w) | (arr["y"] >= h)
            i = int(np.argmax(bad))
            raise CorruptDataError(
                f"{path}: event {first + n_pending + i} at (x={int(arr['x'][i])}, y={int(arr['y'][i])}) lies outside "
                f"the {w}x{h} sensor"
            )
        ev["t"] = t
        ev["x"] = arr["x"]
        ev["y"] = (h - 1) - arr["y"].astype(np.int32)
        ev["p"] = arr["on"]
        check_order(t, path, first + n_pending, last)
        if len(t):
            last = int(t[-1])
        pending.append(ev)
        n_pending += len(ev)
        while n_pending >= chunk_events:
            allev = np.concatenate(pending)
            yield Recording(allev[:chunk_events], w, h, format="aedat4", meta=meta, path=path)
            first += chunk_events
            rest = allev[chunk_events:]
            pending, n_pending = ([rest], len(rest)) if len(rest) else ([], 0)
    if n_pending:
        yield Recording(np.concatenate(pending), w, h, format="aedat4", meta=meta, path=path)


def read(path: str) -> Recording:
    parts = list(iter_chunks(path, 1 << 22))
    if not parts:
        dec = _decoder(path)
        streams = _streams(dec, path)
        ev_ids = sorted(k for k, v in streams.items() if v.get("type") == "events")
        sid = ev_ids[0]
        return Recording(np.zeros(0, EVENT_DTYPE), int(streams[sid]["width"]), int(streams[sid]["height"]),
                         format="aedat4", meta={"stream_id": sid}, path=path)
    ev = parts[0].events if len(parts) == 1 else np.concatenate([p.events for p in parts])
    return parts[0].with_events(ev)
