"""HDF5 through h5py: datasets ``t``, ``x``, ``y``, ``p`` in a group ``events`` (or at the root).

Written files: group ``/events`` with t (int64 µs), x, y (int16), p (int8), and attributes
``width``, ``height`` on the root. Read files may also use the spellings ``ts``/``timestamp``/
``polarity`` (e.g. DSEC-style ``events/{t,x,y,p}``), with the sensor from root attributes
``width``/``height`` or ``sensor_size``, else ``max + 1`` of the coordinates. Reading streams
by dataset slices. (Prophesee's compressed ``.hdf5`` uses a proprietary filter and is not read.)
"""

from __future__ import annotations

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


def _h5py() -> Any:
    import h5py

    return h5py


def _open(path: str) -> Any:
    h5py = _h5py()
    try:
        return h5py.File(path, "r")
    except FileNotFoundError:
        raise
    except (OSError, ValueError, KeyError, RuntimeError) as exc:
        raise CorruptDataError(f"{path}: not a readable HDF5 file: {one_line(exc)}") from None


def _columns(f: Any, path: str) -> dict[str, Any]:
    h5py = _h5py()
    for group in ("events", ""):
        if group and group not in f:
            continue
        g = f[group] if group else f
        if not isinstance(g, h5py.Group):
            continue
        names = [k for k in g.keys() if isinstance(g.get(k), h5py.Dataset)]
        cols = {}
        for key, aliases in _ALIASES.items():
            name = next((a for a in aliases if a in names), None)
            if name is not None:
                cols[key] = g[name]
        if len(cols) == 4:
            n = {c.shape for c in cols.values()}
            if len(n) != 1 or len(n.pop()) != 1:
                raise CorruptDataError(f"{path}: datasets t, x, y, p in /{group} must be 1-D and equally long")
            return cols
    raise FormatError(f"{path}: no datasets t, x, y, p in /events or at the root")


def _sensor(f: Any, path: str) -> tuple[int, int] | None:
    attrs = f.attrs
    try:
        if "width" in attrs and "height" in attrs:
            w, h = int(attrs["width"]), int(attrs["height"])
        elif "sensor_size" in attrs:
            w, h = (int(v) for v in np.asarray(attrs["sensor_size"]).ravel()[:2])
        else:
            return None
    except (TypeError, ValueError):
        raise CorruptDataError(f"{path}: sensor size attributes are not two integers") from None
    if not (0 < w <= 1 << 15 and 0 < h <= 1 << 15):
        raise CorruptDataError(f"{path}: sensor size {w}x{h} is not plausible (expected 1..32768)")
    return w, h


def _slice(cols: dict[str, Any], s: int, e: int, path: str) -> np.ndarray:
    try:
        data = {k: np.asarray(v[s:e]) for k, v in cols.items()}
    except (OSError, ValueError, RuntimeError, KeyError) as exc:
        raise CorruptDataError(f"{path}: events {s}..{e} cannot be read: {one_line(exc)}") from None
    return events_from_columns(data["t"], data["x"], data["y"], data["p"], source=f"{path}: events {s}..{e}")


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    try:
        yield from _iter_chunks(path, chunk_events)
    except (DvsGraspError, FileNotFoundError):
        raise
    except (OSError, RuntimeError, KeyError, ValueError, TypeError, AttributeError, IndexError) as exc:
        # h5py reports a damaged file from wherever it first trips over it
        raise CorruptDataError(f"{path}: damaged HDF5 file: {one_line(exc)}") from None


def _iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    with _open(path) as f:
        cols = _columns(f, path)
        n = cols["t"].shape[0]
        size = _sensor(f, path)
        meta: dict[str, Any] = {k: (v.item() if hasattr(v, "item") else v) for k, v in f.attrs.items()
                                if np.ndim(v) == 0}
        if size is None:
            mx = my = -1
            for s in range(0, n, chunk_events):
                x = np.asarray(cols["x"][s : s + chunk_events])
                y = np.asarray(cols["y"][s : s + chunk_events])
                mx, my = max(mx, int(x.max())), max(my, int(y.max()))
            size = (mx + 1, my + 1) if mx >= 0 else (0, 0)
            meta["sensor_size_from"] = "max + 1 of the coordinates"
        w, h = size
        last = None
        for s in range(0, n, chunk_events):
            ev = _slice(cols, s, min(n, s + chunk_events), path)
            check_bounds(ev, w, h, path, s)
            check_order(ev["t"], path, s, last)
            last = int(ev["t"][-1])
            yield Recording(ev, w, h, format="hdf5", meta=meta, path=path)


def read(path: str) -> Recording:
    chunks = list(iter_chunks(path, 1 << 22))
    if not chunks:
        try:
            with _open(path) as f:
                _columns(f, path)
                w, h = _sensor(f, path) or (0, 0)
        except (DvsGraspError, FileNotFoundError):
            raise
        except (OSError, RuntimeError, KeyError, ValueError, TypeError, AttributeError, IndexError) as exc:
            raise CorruptDataError(f"{path}: damaged HDF5 file: {one_line(exc)}") from None
        return Recording(np.zeros(0, EVENT_DTYPE), w, h, format="hdf5", path=path)
    ev = chunks[0].events if len(chunks) == 1 else np.concatenate([c.events for c in chunks])
    return chunks[0].with_events(ev)


def write(path: str, recording: Recording) -> None:
    """Write ``/events/{t,x,y,p}`` (gzip-compressed, chunked) and root attributes width, height."""
    h5py = _h5py()
    ev = recording.events
    with h5py.File(path, "w") as f:
        f.attrs["width"] = int(recording.width)
        f.attrs["height"] = int(recording.height)
        f.attrs["written_by"] = "dvsgrasp"
        g = f.create_group("events")
        chunks = (min(max(len(ev), 1), 1 << 16),)
        for name, dtype in (("t", "<i8"), ("x", "<i2"), ("y", "<i2"), ("p", "i1")):
            if len(ev) == 0:
                g.create_dataset(name, shape=(0,), dtype=dtype)
                continue
            g.create_dataset(name, data=np.ascontiguousarray(ev[name]).astype(dtype), chunks=chunks,
                             compression="gzip", compression_opts=4, shuffle=True)
