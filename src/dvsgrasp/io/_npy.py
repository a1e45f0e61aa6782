"""NumPy ``.npy``: one array of events, structured or bare.

A structured array with fields x, y, t, p (in any order, with the spellings :mod:`._npz` knows) carries its
own layout. A bare numeric array of shape (4, N) or (N, 4) does not: which row (or column) is which, and
whether y counts from the top, are not in the file, so the reader refuses it until they are given
(``columns="xytp"``, ``y_down=True``; CLI ``--columns xytp --y-down``). Guessing would silently mirror or
scramble a recording. Example: the DAVIS240C recordings of ``Robotics-and-AI/DAVIS-data-capture-system``
are int32 arrays (4, N) with rows x, y, t (µs), p, rows of the image counted from the top.

The sensor size is ``sensor_size`` when given, else ``max + 1`` of x and y (recorded in ``meta``). The file is
memory-mapped, so :func:`iter_chunks` holds one chunk at a time.
"""

from __future__ import annotations

from typing import Any, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording, events_from_columns
from ._common import check_bounds, check_order, one_line
from ._npz import _find

__all__ = ["read", "iter_chunks"]


def _load(path: str) -> np.ndarray:
    try:
        arr = np.load(path, mmap_mode="r", allow_pickle=False)
    except (ValueError, OSError, EOFError) as exc:
        if isinstance(exc, FileNotFoundError):
            raise
        raise CorruptDataError(f"{path}: not a readable .npy array: {one_line(exc)}") from None
    if not isinstance(arr, np.ndarray):
        raise FormatError(f"{path}: expected one .npy array")
    return arr


def _plan(arr: np.ndarray, path: str, columns: str | None, y_down: bool | None):  # noqa: ANN202
    """``(n_events, get(lo, hi) -> dict of columns, y_down)`` for the array's layout."""
    if arr.dtype.names:
        names = list(arr.dtype.names)
        fields = {}
        for key in "txyp":
            name = _find(names, key)
            if name is None:
                raise FormatError(f"{path}: structured .npy without a field for {key!r}; has {names}")
            fields[key] = name
        if columns is not None:
            raise FormatError(f"{path}: a structured array names its own fields; do not pass columns")
        return len(arr), (lambda lo, hi: {k: arr[n][lo:hi] for k, n in fields.items()}), bool(y_down)
    if arr.dtype.kind not in "iuf" or arr.ndim != 2 or 4 not in arr.shape:
        raise FormatError(f"{path}: a .npy array of shape {arr.shape} and dtype {arr.dtype}; expected a structured "
                          "array with fields t, x, y, p, or a numeric (4, N) or (N, 4) array")
    if columns is None or y_down is None:
        raise FormatError(
            f"{path}: a bare {arr.shape} {arr.dtype} array does not say which row is which, nor whether y counts "
            "from the top; give both, e.g. read_events(path, columns='xytp', y_down=True) "
            "(CLI: --columns xytp --y-down, or --y-up)"
        )
    if sorted(columns) != sorted("ptxy"):
        raise FormatError(f"{path}: columns must name t, x, y and p once each, e.g. 'xytp'; got {columns!r}")
    rows = arr.shape[0] == 4 and arr.shape[1] != 4  # (4, 4): four events of four columns, as as_events reads it
    index = {k: columns.index(k) for k in "txyp"}
    if rows:  # (4, N): one row per column
        return arr.shape[1], (lambda lo, hi: {k: arr[i, lo:hi] for k, i in index.items()}), y_down
    return arr.shape[0], (lambda lo, hi: {k: arr[lo:hi, i] for k, i in index.items()}), y_down


def _size(n: int, get: Any, sensor_size: Any, chunk: int, path: str) -> tuple[tuple[int, int], dict[str, Any]]:
    if sensor_size is not None:
        w, h = (int(v) for v in sensor_size)
        if w <= 0 or h <= 0:
            raise FormatError(f"sensor_size must be positive, got {sensor_size}")
        return (w, h), {}
    mx = my = -1
    for lo in range(0, n, chunk):
        c = get(lo, min(lo + chunk, n))
        hi_x, hi_y = np.max(c["x"]), np.max(c["y"])
        if not (np.isfinite(hi_x) and np.isfinite(hi_y)):
            raise CorruptDataError(f"{path}: coordinates that are not numbers (NaN or infinite) near event {lo}")
        mx, my = max(mx, int(hi_x)), max(my, int(hi_y))
    return (mx + 1, my + 1) if n else (0, 0), {"sensor_size_from": "max + 1 of the coordinates"}


def iter_chunks(path: str, chunk_events: int, *, columns: str | None = None, y_down: bool | None = None,
                sensor_size: Any = None) -> Iterator[Recording]:
    arr = _load(path)
    n, get, flip = _plan(arr, path, columns, y_down)
    (w, h), meta = _size(n, get, sensor_size, chunk_events, path)
    meta = {**meta, "y_down_on_disk": bool(flip)}
    if columns is not None:
        meta["columns"] = columns
    last: int | None = None
    for lo in range(0, n, chunk_events):
        c = get(lo, min(lo + chunk_events, n))
        if any(c[k].dtype.kind == "f" and not np.isfinite(c[k]).all() for k in "xyt"):
            raise CorruptDataError(f"{path}: values that are not numbers (NaN or infinite) near event {lo}")
        ev = events_from_columns(c["t"], c["x"], c["y"], c["p"], source=f"{path}: near event {lo}")
        if flip:
            ev["y"] = h - 1 - ev["y"]
        check_bounds(ev, w, h, path, lo)
        check_order(ev["t"], path, lo, last)
        last = int(ev["t"][-1]) if len(ev) else last
        yield Recording(ev, w, h, format="npy", meta=meta, path=path)


def read(path: str, **options: Any) -> Recording:
    chunks = list(iter_chunks(path, 1 << 22, **options))
    if not chunks:
        arr = _load(path)
        _plan(arr, path, options.get("columns"), options.get("y_down"))
        w, h = options.get("sensor_size") or (0, 0)
        return Recording(np.zeros(0, EVENT_DTYPE), int(w), int(h), format="npy", meta={}, path=path)
    ev = chunks[0].events if len(chunks) == 1 else np.concatenate([c.events for c in chunks])
    return chunks[0].with_events(ev)
