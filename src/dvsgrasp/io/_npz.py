"""NumPy ``.npz``: one array per column (``t``, ``x``, ``y``, ``p``) plus ``width`` and ``height``.

Also read: an ``events`` structured array instead of the columns, and the column spellings of
other libraries (``timestamp``, ``polarity``, ``on``...). Without ``width``/``height`` the sensor is
``max + 1`` of the coordinates. Uncompressed and compressed archives both stream in chunks: each
column's ``.npy`` member is read a slice at a time (``allow_pickle`` is never used).
"""

from __future__ import annotations

import json
import struct
import zipfile
import zlib
from typing import Any, Iterator

import numpy as np

from ..errors import CorruptDataError, DvsGraspError, FormatError
from ..events import EVENT_DTYPE, Recording, events_from_columns
from ._common import check_bounds, check_order, one_line

__all__ = ["read", "iter_chunks", "write"]

_ALIASES = {
    "t": ("t", "ts", "timestamp", "timestamps", "time"),
    "x": ("x",),
    "y": ("y",),
    "p": ("p", "polarity", "pol", "on", "polarities"),
}


# What a damaged archive trips in zipfile, zlib or numpy, wherever it is first touched. RuntimeError: zipfile's
# answer to a member whose (flipped) flag bit says it is encrypted.
_DAMAGE = (zipfile.BadZipFile, zlib.error, OSError, EOFError, ValueError, KeyError, TypeError, NotImplementedError,
           struct.error, IndexError, SyntaxError, UnicodeDecodeError, RuntimeError)


def _open(path: str) -> zipfile.ZipFile:
    try:
        return zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, EOFError, ValueError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        raise CorruptDataError(f"{path}: not a readable .npz (zip) archive: {one_line(exc)}") from None


class _Column:
    """One ``.npy`` member read sequentially."""

    def __init__(self, zf: zipfile.ZipFile, member: str, path: str):
        self.path = path
        self.member = member
        try:
            self.f = zf.open(member)
            version = np.lib.format.read_magic(self.f)
            if version == (1, 0):
                shape, fortran, dtype = np.lib.format.read_array_header_1_0(self.f)
            else:
                shape, fortran, dtype = np.lib.format.read_array_header_2_0(self.f)
        except _DAMAGE as exc:
            raise CorruptDataError(f"{path}: member {member!r} is not a valid .npy array: {one_line(exc)}") from None
        if dtype.hasobject:
            raise FormatError(f"{path}: member {member!r} holds Python objects; expected numbers")
        if len(shape) > 1 and not (len(shape) == 2 and 1 in shape) and dtype.names is None:
            raise FormatError(f"{path}: member {member!r} has shape {shape}; expected a 1-D column")
        self.dtype = dtype
        self.n = int(np.prod(shape)) if shape else 1
        self.shape = shape

    def read(self, count: int) -> np.ndarray:
        nbytes = count * self.dtype.itemsize
        try:
            buf = self.f.read(nbytes)
        except _DAMAGE as exc:
            raise CorruptDataError(f"{self.path}: member {self.member!r} cannot be read: {one_line(exc)}") from None
        if len(buf) < nbytes:
            raise CorruptDataError(
                f"{self.path}: member {self.member!r} ends after {len(buf)} of {nbytes} bytes; expected "
                f"{self.n} values"
            )
        return np.frombuffer(buf, dtype=self.dtype)


def _find(names: list[str], key: str) -> str | None:
    for alias in _ALIASES[key]:
        if alias in names:
            return alias
    return None


def _scalar(zf: zipfile.ZipFile, name: str, path: str) -> Any:
    col = _Column(zf, name + ".npy", path)
    if col.n != 1:
        raise CorruptDataError(f"{path}: {name!r} should be a single number, has {col.n} values")
    return col.read(1)[0]


def _layout(zf: zipfile.ZipFile, path: str) -> tuple[dict[str, str] | None, str | None, dict[str, Any]]:
    names = [n[:-4] for n in zf.namelist() if n.endswith(".npy")]
    meta: dict[str, Any] = {}
    if "meta" in names:
        col = _Column(zf, "meta.npy", path)
        if col.dtype.kind in "US":
            try:
                meta = dict(json.loads(str(col.read(col.n)[0])))
            except (ValueError, TypeError):
                meta = {}
    if "events" in names:
        return None, "events", meta
    cols = {k: _find(names, k) for k in "txyp"}
    missing = [k for k, v in cols.items() if v is None]
    if missing:
        raise FormatError(f"{path}: .npz without column(s) {missing}; has {sorted(names)}; expected t, x, y, p")
    return {k: v for k, v in cols.items() if v is not None}, None, meta


def _to_events(cols: dict[str, np.ndarray], path: str, first: int) -> np.ndarray:
    return events_from_columns(cols["t"], cols["x"], cols["y"], cols["p"], source=f"{path}: near event {first}")


def _sensor(zf: zipfile.ZipFile, names: list[str], path: str) -> tuple[int, int] | None:
    if "width" in names and "height" in names:
        w, h = int(_scalar(zf, "width", path)), int(_scalar(zf, "height", path))
        if w <= 0 or h <= 0 or w > 1 << 15 or h > 1 << 15:
            raise CorruptDataError(f"{path}: sensor size {w}x{h} is not plausible (expected 1..32768)")
        return w, h
    return None




def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    try:
        yield from _iter_chunks(path, chunk_events)
    except (DvsGraspError, FileNotFoundError):
        raise
    except _DAMAGE as exc:
        raise CorruptDataError(f"{path}: damaged .npz archive: {one_line(exc)}") from None


def _iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    with _open(path) as zf:
        names = [n[:-4] for n in zf.namelist() if n.endswith(".npy")]
        cols, packed, meta = _layout(zf, path)
        size = _sensor(zf, names, path)
        if size is None:
            # No geometry stored: one pass over x and y for max + 1, so every chunk agrees.
            mx = my = -1
            for ev in _stream(zf, cols, packed, path, chunk_events):
                if len(ev):
                    mx, my = max(mx, int(ev["x"].max())), max(my, int(ev["y"].max()))
            size = (mx + 1, my + 1) if mx >= 0 else (0, 0)
            meta = {**meta, "sensor_size_from": "max + 1 of the coordinates"}
        w, h = size
        first = 0
        last: int | None = None
        for ev in _stream(zf, cols, packed, path, chunk_events):
            check_bounds(ev, w, h, path, first)
            check_order(ev["t"], path, first, last)
            if len(ev):
                last = int(ev["t"][-1])
            first += len(ev)
            yield Recording(ev, w, h, format="npz", meta=meta, path=path)


def _stream(zf, cols, packed, path, chunk_events) -> Iterator[np.ndarray]:  # noqa: ANN001
    if packed:
        col = _Column(zf, packed + ".npy", path)
        if col.dtype.names is None:
            raise FormatError(f"{path}: 'events' is not a structured array")
        done = 0
        while done < col.n:
            k = min(chunk_events, col.n - done)
            arr = col.read(k)
            yield _to_events(_fields(arr, path), path, done)
            done += k
        return
    readers = {k: _Column(zf, v + ".npy", path) for k, v in cols.items()}
    n = {r.n for r in readers.values()}
    if len(n) != 1:
        raise CorruptDataError(f"{path}: columns have different lengths {sorted(n)}")
    total = n.pop()
    done = 0
    while done < total:
        k = min(chunk_events, total - done)
        yield _to_events({key: r.read(k) for key, r in readers.items()}, path, done)
        done += k


def _fields(arr: np.ndarray, path: str) -> dict[str, np.ndarray]:
    names = list(arr.dtype.names or ())
    out = {}
    for key in "txyp":
        name = _find(names, key)
        if name is None:
            raise FormatError(f"{path}: 'events' has no field for {key!r} among {names}")
        out[key] = arr[name]
    return out


def read(path: str) -> Recording:
    chunks = list(iter_chunks(path, 1 << 22))
    if not chunks:
        try:
            with _open(path) as zf:
                names = [n[:-4] for n in zf.namelist() if n.endswith(".npy")]
                _, _, meta = _layout(zf, path)
                w, h = _sensor(zf, names, path) or (0, 0)
        except (DvsGraspError, FileNotFoundError):
            raise
        except _DAMAGE as exc:
            raise CorruptDataError(f"{path}: damaged .npz archive: {one_line(exc)}") from None
        return Recording(np.zeros(0, EVENT_DTYPE), w, h, format="npz", meta=meta, path=path)
    ev = chunks[0].events if len(chunks) == 1 else np.concatenate([c.events for c in chunks])
    return chunks[0].with_events(ev)


def write(path: str, recording: Recording) -> None:
    """Write columns t (int64 µs), x, y (int16), p (int8), width, height and a JSON ``meta`` string."""
    ev = recording.events
    meta = {k: v for k, v in dict(recording.meta).items() if isinstance(v, (str, int, float, bool))}
    # A file object, so that numpy does not append ".npz" to a path with another extension.
    with open(path, "wb") as f:
        _savez(f, ev, recording, meta)


def _savez(f, ev, recording, meta) -> None:  # noqa: ANN001
    np.savez(
        f,
        t=np.ascontiguousarray(ev["t"]),
        x=np.ascontiguousarray(ev["x"]),
        y=np.ascontiguousarray(ev["y"]),
        p=np.ascontiguousarray(ev["p"]),
        width=np.int64(recording.width),
        height=np.int64(recording.height),
        meta=np.array(json.dumps(meta)),
    )
