"""AEDAT 4.0 (iniVation DV) through the ``aedat`` package (neuromorphicsystems, MIT).

The file is a flatbuffer header and LZ4/ZSTD-compressed packets of several streams (events, frames,
IMU, triggers). We read the **first event stream** (``meta["stream_id"]``; the others are listed in
``meta["streams"]``) packet by packet, so :func:`iter_chunks` streams. The ``aedat`` package returns
structured arrays ``t`` (u8 µs), ``x``, ``y`` (u2) and ``on`` (bool), converted here.

Convention
----------
DV puts (0, 0) at the top-left pixel; dvsgrasp's y grows upwards, so ``y = height − 1 − y_file``.

Bad input: the library trusts the file's length fields (an absurd one makes it abort the whole
process), so the packet framing is checked first (:func:`_framing`). A file whose last packet runs
past its end is decoded from a copy of its complete packets, with a
:class:`~dvsgrasp.TruncatedDataWarning` naming the bytes dropped; impossible lengths before the
end, and any failure of the library itself, are a :class:`~dvsgrasp.CorruptDataError`.
"""

from __future__ import annotations

import os
import struct
import tempfile
from xml.etree import ElementTree
from typing import Any, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording
from ._common import FATAL, check_order, one_line, warn_truncated

__all__ = ["read", "iter_chunks"]

MAGIC = b"#!AER-DAT4.0\r\n"


def _decoder(source: str, path: str) -> Any:
    try:
        import aedat
    except ImportError:  # pragma: no cover - aedat is a core dependency
        raise FormatError(f"{path}: reading AEDAT 4 needs the 'aedat' package (pip install aedat)") from None
    try:
        return aedat.Decoder(source)
    except (FileNotFoundError, *FATAL):
        raise
    except BaseException as exc:  # RuntimeError/OSError/ValueError, or a Rust panic (a BaseException)
        raise CorruptDataError(f"{path}: AEDAT 4 header cannot be decoded ({one_line(exc)})") from None


_MAX_HEADER = 16 << 20


def _info_node(header: bytes) -> bytes | None:
    """The ``IOHeader.infoNode`` XML bytes, or ``None`` when the flatbuffer cannot be followed."""
    try:
        root = struct.unpack_from("<I", header, 0)[0]
        vt = root - struct.unpack_from("<i", header, root)[0]
        vlen = struct.unpack_from("<H", header, vt)[0]
        if vlen < 10:
            return None
        off = struct.unpack_from("<H", header, vt + 8)[0]
        if not off:
            return None
        at = root + off
        at += struct.unpack_from("<I", header, at)[0]
        n = struct.unpack_from("<I", header, at)[0]
        if at + 4 + n > len(header):
            return None
        return header[at + 4 : at + 4 + n]
    except struct.error:
        return None


def _data_table_position(header: bytes) -> int:
    """``IOHeader.dataTablePosition`` from the flatbuffer header, or −1 when it cannot be read."""
    try:
        root = struct.unpack_from("<I", header, 0)[0]
        vt = root - struct.unpack_from("<i", header, root)[0]
        vlen = struct.unpack_from("<H", header, vt)[0]
        if vlen < 8:
            return -1
        off = struct.unpack_from("<H", header, vt + 6)[0]
        return struct.unpack_from("<q", header, root + off)[0] if off else -1
    except struct.error:
        return -1


def _framing(path: str) -> tuple[list[int], int, bool]:
    """Check the file's own framing before the library allocates anything from it.

    Returns ``(packet_ends, data_end, truncated)``: ``data_end`` is where the complete packets stop;
    ``truncated`` when the file ends inside a packet (and its data table is gone). The ``aedat`` library trusts the length fields and
    aborts the whole process on an absurd one, so a length that reaches past the end of the file
    is caught here: a truncated file (the packets run into the end) or a corrupt one.

    Raises
    ------
    CorruptDataError
        The header length or a packet header is impossible before the end of the data.
    """
    size = os.path.getsize(path)
    with open(path, "rb") as f:
        f.seek(len(MAGIC))
        raw = f.read(4)
        if len(raw) < 4:
            raise CorruptDataError(f"{path}: AEDAT 4 header length missing at byte {len(MAGIC)}")
        hl = struct.unpack("<I", raw)[0]
        start = len(MAGIC) + 4
        if hl > min(_MAX_HEADER, size - start):
            raise CorruptDataError(
                f"{path}: AEDAT 4 header claims {hl} bytes at byte {len(MAGIC)}, the file has {size - start} after it"
            )
        hbytes = f.read(hl)
        info = _info_node(hbytes)
        if info is None:
            raise CorruptDataError(f"{path}: AEDAT 4 header at byte {start} holds no readable infoNode string")
        try:
            # The library panics (sometimes aborting the process) on a header that is not UTF-8 XML.
            ElementTree.fromstring(info.decode("utf-8"))
        except (UnicodeDecodeError, ElementTree.ParseError) as exc:
            raise CorruptDataError(f"{path}: AEDAT 4 header description (byte {start}) is not UTF-8 XML: {one_line(exc)}") from None
        table = _data_table_position(hbytes)
        pos = start + hl
        intact = pos <= table <= size  # the data table is where the header says: packets end there
        data_end = table if intact else size
        ends = []
        while pos + 8 <= data_end:
            f.seek(pos)
            sid, n = struct.unpack("<iI", f.read(8))
            if sid >= 0 and pos + 8 + n <= data_end:
                pos += 8 + n
                ends.append(pos)
                continue
            if not intact and sid >= 0:  # the last packet runs into the end of a cut file
                return ends, pos, True
            raise CorruptDataError(
                f"{path}: AEDAT 4 packet at byte {pos} claims stream {sid} and {n} bytes; expected a stream id >= 0 "
                f"and at most {data_end - pos - 8} bytes"
            )
        if pos < data_end:
            if intact:
                raise CorruptDataError(f"{path}: {data_end - pos} stray bytes at byte {pos} before the data table")
            return ends, pos, True
    return ends, pos, False


def _streams(dec: Any, path: str) -> dict[int, dict[str, Any]]:
    try:
        streams = dec.id_to_stream()
        return {int(k): dict(v) for k, v in streams.items()}
    except FATAL:
        raise
    except BaseException as exc:
        raise CorruptDataError(f"{path}: AEDAT 4 stream table cannot be decoded ({one_line(exc)})") from None


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    with open(path, "rb") as f:
        if f.read(len(MAGIC)) != MAGIC:
            raise FormatError(f"{path}: expected '#!AER-DAT4.0' at byte 0")
    ends, data_end, truncated = _framing(path)
    if truncated:
        # The last packet runs past the end: decode a copy holding only the complete packets.
        size = os.path.getsize(path)
        fd, tmp = tempfile.mkstemp(suffix=".aedat4")
        try:
            with os.fdopen(fd, "wb") as out, open(path, "rb") as src:
                remaining = data_end
                while remaining:
                    block = src.read(min(remaining, 1 << 22))
                    out.write(block)
                    remaining -= len(block)
            warn_truncated(path, size - data_end, data_end, "AEDAT 4 packet")
            yield from _decode(tmp, path, chunk_events, len(ends))
        finally:
            os.unlink(tmp)
        return
    yield from _decode(path, path, chunk_events)


def _decode(source: str, path: str, chunk_events: int, n_complete: int | None = None) -> Iterator[Recording]:
    dec = _decoder(source, path)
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
    meta = {"stream_id": sid, "streams": streams}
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
        except BaseException as exc:  # the library's errors, or a Rust panic (a BaseException)
            if n_complete is not None and n_packets >= n_complete:
                break  # a copy without its data table: the library trips over the end after the last packet
            raise CorruptDataError(f"{path}: AEDAT 4 packet {n_packets} cannot be decoded ({one_line(exc)})") from None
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
        _framing(path)
        dec = _decoder(path, path)
        streams = _streams(dec, path)
        ev_ids = sorted(k for k, v in streams.items() if v.get("type") == "events")
        sid = ev_ids[0]
        return Recording(np.zeros(0, EVENT_DTYPE), int(streams[sid]["width"]), int(streams[sid]["height"]),
                         format="aedat4", meta={"stream_id": sid}, path=path)
    ev = parts[0].events if len(parts) == 1 else np.concatenate([p.events for p in parts])
    return parts[0].with_events(ev)
