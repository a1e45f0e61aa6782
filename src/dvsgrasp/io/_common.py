"""Helpers every reader shares: error messages, truncation warnings, time-order checks."""

from __future__ import annotations

import warnings
from typing import Iterator, Any

import numpy as np

from ..errors import CorruptDataError, EventOrderError, TruncatedDataWarning
from ..events import Recording, check_within_sensor

__all__ = [
    "FATAL",
    "warn_truncated",
    "check_order",
    "check_bounds",
    "slice_chunks",
    "read_prefix",
    "one_line",
]


#: Exceptions a Python program must never swallow; everything else a third-party decoder raises
#: (including pyo3's PanicException, a BaseException) becomes a CorruptDataError.
FATAL = (KeyboardInterrupt, SystemExit, GeneratorExit, MemoryError)


def one_line(exc: BaseException, limit: int = 160) -> str:
    """A third-party error as one short line (library messages can span lines)."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= limit else text[: limit - 1] + "…"


def read_prefix(path: str, n: int = 4096) -> bytes:
    """The first ``n`` bytes of ``path`` (fewer when the file is shorter)."""
    with open(path, "rb") as f:
        return f.read(n)


def warn_truncated(path: str, n_dropped: int, offset: int, record: str) -> None:
    """Warn that the file ended inside a record and ``n_dropped`` trailing bytes were ignored."""
    warnings.warn(
        f"{path}: file ends inside a record ({record}) at byte {offset}; the last {n_dropped} byte(s) were dropped "
        "(every complete event before them was read)",
        TruncatedDataWarning,
        stacklevel=3,
    )


def decode_header_line(line: bytes, pos: int, path: str, limit: int) -> tuple[str, int]:
    """The text of a header line that starts at byte ``pos``, and the byte after it.

    Raises
    ------
    CorruptDataError
        The line is not UTF-8 text, or the header runs past ``limit`` bytes.
    """
    try:
        text = line.decode("utf-8").rstrip("\r\n")
    except UnicodeDecodeError:
        raise CorruptDataError(f"{path}: header line at byte {pos} is not text") from None
    pos += len(line)
    if pos > limit:
        raise CorruptDataError(f"{path}: header does not end within {limit >> 20} MiB")
    return text, pos


def read_whole_records(
    f: Any, path: str, record_bytes: int, block_records: int, start: int, record: str, warn: bool = True
) -> Iterator[bytes]:
    """Read ``f`` from its position (byte ``start`` of the file) in blocks of at most ``block_records`` whole
    records of ``record_bytes`` each. A file that ends inside a record loses only that record's bytes, with a
    :class:`~dvsgrasp.errors.TruncatedDataWarning` naming them (``record`` describes the record in it)."""
    pos = start
    while True:
        buf = f.read(record_bytes * block_records)
        if not buf:
            return
        tail = len(buf) % record_bytes
        if tail:
            buf += f.read(record_bytes - tail)
            tail = len(buf) % record_bytes
            if tail:
                if warn:
                    warn_truncated(path, tail, pos + len(buf) - tail, record)
                buf = buf[: len(buf) - tail]
        pos += len(buf)
        if buf:
            yield buf


def check_order(t: np.ndarray, path: str, first_index: int = 0, previous: int | None = None) -> None:
    """Raise :class:`EventOrderError` if ``t`` (or ``previous`` → ``t[0]``) steps backwards."""
    if len(t) == 0:
        return
    if previous is not None and t[0] < previous:
        raise EventOrderError(
            f"{path}: timestamps go backwards at event {first_index} ({previous} -> {int(t[0])} µs)"
        )
    back = t[1:] < t[:-1]
    if back.any():
        i = int(np.argmax(back)) + 1
        raise EventOrderError(
            f"{path}: timestamps go backwards at event {first_index + i} ({int(t[i - 1])} -> {int(t[i])} µs)"
        )


def check_bounds(events: np.ndarray, width: int, height: int, path: str, first_index: int = 0) -> None:
    """Raise :class:`CorruptDataError` naming the first event outside ``[0, width) × [0, height)``."""
    check_within_sensor(events, (width, height), path, first_index)


def slice_chunks(recording: Recording, chunk_events: int) -> Iterator[Recording]:
    """Fallback chunking for formats read whole: consecutive slices of ``chunk_events`` events."""
    ev = recording.events
    if len(ev) == 0:
        return
    for start in range(0, len(ev), chunk_events):
        yield recording.with_events(ev[start : start + chunk_events])
