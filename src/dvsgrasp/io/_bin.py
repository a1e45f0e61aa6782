"""N-MNIST / N-Caltech101 ``.bin``: 40-bit records, no header (Orchard et al., 2015).

Each 5-byte record: byte 0 = x, byte 1 = y, byte 2 bit 7 = polarity (1 = ON), bits 6–0 with bytes
3–4 = a 23-bit µs timestamp (big-endian). A record with y = 240 is a timestamp-overflow marker,
not an event: every later timestamp gains 2^13 µs (tonic ``io.read_mnist_file`` semantics, the
reference decoder of these files).

Convention
----------
The ATIS puts y = 0 on the top row; dvsgrasp's y grows upwards, so ``y = height − 1 − y_file``.

Sensor size (no header): 34 × 34 when every event fits (N-MNIST's saccade crop); else 240 × 180
when they fit (the largest N-Caltech101 recording); else the ATIS's full 304 × 240; else the
8-bit address range 256 × 256. The size is found in a first streaming pass over the x/y bytes.
"""

from __future__ import annotations

from typing import Iterator

import numpy as np

from ..events import EVENT_DTYPE, Recording
from ._common import check_order, read_whole_records

__all__ = ["read", "iter_chunks", "SIZES"]

_REC = np.dtype([("x", "u1"), ("y", "u1"), ("pt", "u1"), ("tl", ">u2")])
_OVERFLOW_Y = 240
_STEP = 1 << 13
#: Candidate sensor sizes, smallest first.
SIZES = ((34, 34), (240, 180), (304, 240), (256, 256))


def _records(path: str, chunk_events: int, warn: bool) -> Iterator[np.ndarray]:
    with open(path, "rb") as f:
        for buf in read_whole_records(f, path, 5, chunk_events, 0, "5-byte .bin record", warn):
            yield np.frombuffer(buf, dtype=_REC)


def _size(path: str, chunk_events: int) -> tuple[int, int]:
    mx = my = -1
    for r in _records(path, chunk_events, warn=False):
        ev = r[r["y"] != _OVERFLOW_Y]
        if len(ev):
            mx, my = max(mx, int(ev["x"].max())), max(my, int(ev["y"].max()))
    for w, h in SIZES:
        if mx < w and my < h:
            return w, h
    return SIZES[-1]


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    w, h = _size(path, max(chunk_events, 1 << 16))
    meta = {"sensor_size_from": "smallest of 34x34, 240x180, 304x240, 256x256 that holds every event"}
    n_over = 0
    first = 0
    last: int | None = None
    for r in _records(path, chunk_events, warn=True):
        over = r["y"] == _OVERFLOW_Y
        t = (((r["pt"] & 0x7F).astype(np.int64)) << 16) | r["tl"]
        t += (n_over + np.cumsum(over)) * _STEP
        n_over += int(np.count_nonzero(over))
        keep = ~over
        r, t = r[keep], t[keep]
        check_order(t, path, first, last)
        ev = np.empty(len(r), dtype=EVENT_DTYPE)
        ev["t"] = t
        ev["x"] = r["x"]
        ev["y"] = (h - 1) - r["y"].astype(np.int16)
        ev["p"] = r["pt"] >> 7
        if len(ev):
            last = int(t[-1])
            first += len(ev)
            yield Recording(ev, w, h, format="bin", meta={**meta, "n_overflow": n_over}, path=path)


def read(path: str) -> Recording:
    parts = list(iter_chunks(path, 1 << 22))
    if not parts:
        return Recording(np.zeros(0, EVENT_DTYPE), *SIZES[0], format="bin", meta={}, path=path)
    ev = parts[0].events if len(parts) == 1 else np.concatenate([p.events for p in parts])
    return parts[-1].with_events(ev)
