"""Event I/O: every common event-camera file format in, one :class:`~dvsgrasp.Recording` out.

=========  ==========================================================  ==========================
format     files                                                       read by
=========  ==========================================================  ==========================
aedat2     jAER AEDAT 2.0 (``#!AER-DAT2.0``): DVS128, DAVIS240/346...  ours (also written)
aedat3     AEDAT 3.1 polarity packets (DVS128 Gesture)                 ours
aedat4     AEDAT 4.0 (DV software)                                     the ``aedat`` package
evt2       Prophesee RAW EVT 2.0                                       ours
evt3       Prophesee RAW EVT 3.0                                       ours
dat        Prophesee DAT v2 (``Event2D``/``EventCD``, N-CARS)          ours
bin        N-MNIST / N-Caltech101 40-bit ``.bin``                      ours
es         Event Stream ``.es`` (DVS / ATIS / generic)                 ``faery`` (optional extra)
csv        text ``t x y p`` (``.csv``, ``.txt``)                        ours (also written)
npz        numpy ``.npz`` with columns t, x, y, p                      ours (also written)
npy        numpy ``.npy``: structured, or bare (4, N) / (N, 4) + layout  ours
hdf5       HDF5 with datasets t, x, y, p                               ``h5py`` (also written)
=========  ==========================================================  ==========================

Files are recognised by their magic bytes first, then their extension (:func:`detect_format`). Each format is one
entry of :data:`REGISTRY` (:class:`FileFormat`: name, reading module, magic bytes, extensions, whether writable),
made in ``io/_formats.py`` when the package is imported; detection, reading, writing and the CLI's ``--format``
choices all come from it.
Large files stream: :func:`iter_chunks` and :func:`iter_windows` never hold more than one chunk.
See ``docs/io.md`` for what each reader was checked against.
"""

from __future__ import annotations

import importlib
import os
from dataclasses import replace
from typing import Any, Iterator

import numpy as np

from ..errors import FormatError
from ..events import Recording, as_events
from ._common import slice_chunks
from ._detect import FORMATS, detect_format
from ._formats import REGISTRY, FileFormat

__all__ = [
    "FORMATS",
    "REGISTRY",
    "FileFormat",
    "WRITABLE_FORMATS",
    "detect_format",
    "read_events",
    "iter_chunks",
    "iter_windows",
    "write_events",
    "summarize_file",
]

# format name -> private module holding read(path) [, iter_chunks(path, n)] [, write(path, rec)]
_MODULES = {f.name: f.module for f in REGISTRY.values()}

#: Formats :func:`write_events` can write.
WRITABLE_FORMATS = tuple(f.name for f in REGISTRY.values() if f.writable)

_WRITE_EXTENSIONS = {ext: f.name for f in REGISTRY.values() for ext in f.write_extensions}


def _module(fmt: str) -> Any:
    return importlib.import_module(f".{_MODULES[fmt]}", __name__)


def _resolve(path: str, format: str | None) -> str:
    if format is None:
        return detect_format(path)
    fmt = format.lower()
    if fmt not in _MODULES:
        raise FormatError(f"{path}: unknown format {format!r}; expected one of {', '.join(FORMATS)}")
    if not os.path.exists(path):
        raise FileNotFoundError(2, "No such file or directory", path)
    return fmt


def _reader(mod: Any, fmt: str, name: str) -> Any:
    # _prophesee serves three formats: read_evt2, read_evt3, read_dat...
    return getattr(mod, f"{name}_{fmt}", None) or getattr(mod, name, None)


def _layout(path: str, fmt: str, columns: str | None, y_down: bool | None, sensor_size: Any) -> dict[str, Any]:
    """The layout options for a format that needs them (a bare ``.npy`` array); refused for the others."""
    given = {k: v for k, v in (("columns", columns), ("y_down", y_down), ("sensor_size", sensor_size)) if v is not None}
    if given and fmt != "npy":
        raise FormatError(f"{path}: {fmt} files carry their own layout; {', '.join(given)} apply to bare .npy arrays only")
    return given


def read_events(
    path: "str | os.PathLike[str]",
    format: str | None = None,
    *,
    columns: str | None = None,
    y_down: bool | None = None,
    sensor_size: tuple[int, int] | None = None,
) -> Recording:
    """Read a whole event file.

    Parameters
    ----------
    path : str or PathLike
        The file.
    format : str, optional
        Force a format (one of :data:`FORMATS`) instead of detecting it from the magic bytes and
        the extension.
    columns, y_down, sensor_size : optional
        The layout of a bare ``.npy`` array of shape (4, N) or (N, 4), which the file does not state:
        ``columns`` names its rows (or columns) in order, e.g. ``"xytp"``; ``y_down`` says whether y
        counts rows from the top (then it is turned upright, ``y = height − 1 − row``); ``sensor_size``
        is (width, height), by default ``max + 1`` of x and y. Such an array is refused without
        ``columns`` and ``y_down``. Every other format carries its layout, and refuses these options.

    Returns
    -------
    Recording
        Events sorted by ``t`` (µs), x right / y up, with the sensor size; ``format`` is the format
        name, ``path`` the file, ``meta`` what the header says.

    Raises
    ------
    FormatError
        The format is unknown, or not the one forced.
    CorruptDataError
        The header is broken, or an event lies outside the sensor.
    EventOrderError
        Timestamps go backwards where the format promises they do not.
    FileNotFoundError
        No such file.

    Warns
    -----
    TruncatedDataWarning
        The file ends inside a record: every complete event is returned, the tail is named.
    """
    path = os.fspath(path)
    fmt = _resolve(path, format)
    rec = _reader(_module(fmt), fmt, "read")(path, **_layout(path, fmt, columns, y_down, sensor_size))
    return replace(rec, format=fmt, path=path)


def iter_chunks(
    path: "str | os.PathLike[str]",
    chunk_events: int = 1_000_000,
    format: str | None = None,
    *,
    columns: str | None = None,
    y_down: bool | None = None,
    sensor_size: tuple[int, int] | None = None,
) -> Iterator[Recording]:
    """Read a file in consecutive chunks of at most ``chunk_events`` events.

    aedat2, aedat3, evt2, evt3, dat, bin, csv, npz, npy and hdf5 stream from disk (memory stays at about
    one chunk); aedat4 and es are read whole by their libraries and then sliced. ``columns``, ``y_down``
    and ``sensor_size``: as :func:`read_events`.

    Raises
    ------
    ValueError
        ``chunk_events < 1``.
    FormatError, CorruptDataError, EventOrderError
        As :func:`read_events`, raised when the offending chunk is reached.
    """
    if int(chunk_events) < 1:
        raise ValueError(f"chunk_events must be >= 1, got {chunk_events}")
    path = os.fspath(path)
    fmt = _resolve(path, format)
    layout = _layout(path, fmt, columns, y_down, sensor_size)
    mod = _module(fmt)
    chunks = _reader(mod, fmt, "iter_chunks")
    if chunks is None:
        source = slice_chunks(_reader(mod, fmt, "read")(path, **layout), int(chunk_events))
    else:
        source = chunks(path, int(chunk_events), **layout)
    for rec in source:
        yield replace(rec, format=fmt, path=path)


def iter_windows(
    path: "str | os.PathLike[str]",
    n_events: int = 2000,
    format: str | None = None,
    partial: bool = False,
    **layout: Any,
) -> Iterator[Recording]:
    """Constant-count windows straight from a file, without loading it whole.

    Convention
    ----------
    Window ``k`` holds events ``[k·N, (k+1)·N)`` counted from the file's first event (N =
    ``n_events``), exactly, also where a window spans two read chunks. ``meta["window"] = k``.

    Parameters
    ----------
    partial : bool
        Also yield the last, incomplete window (fewer than N events) when there is one.
    **layout
        ``columns``, ``y_down``, ``sensor_size`` for a bare ``.npy`` array (see :func:`read_events`).

    Raises
    ------
    ValueError
        ``n_events < 1``.
    """
    n = int(n_events)
    if n < 1:
        raise ValueError(f"n_events must be >= 1, got {n_events}")
    chunk = max(n, (1 << 20) // n * n)
    k = 0
    pending: np.ndarray | None = None
    last: Recording | None = None
    for rec in iter_chunks(path, chunk, format, **layout):
        ev = rec.events
        if pending is not None and len(pending):
            ev = np.concatenate((pending, ev))
        full = len(ev) // n
        for i in range(full):
            yield replace(rec, events=ev[i * n : (i + 1) * n], meta={**rec.meta, "window": k})
            k += 1
        pending = ev[full * n :]
        last = rec
    if partial and last is not None and pending is not None and len(pending):
        yield replace(last, events=pending, meta={**last.meta, "window": k})


def write_events(path: "str | os.PathLike[str]", recording: Any, format: str | None = None) -> None:
    """Write events to a file.

    Parameters
    ----------
    recording : Recording or anything :func:`~dvsgrasp.as_events` accepts
        The events and their sensor size.
    format : str, optional
        ``"aedat2"`` (jAER DVS128, readable by jAER), ``"csv"``, ``"npz"`` or ``"hdf5"``; by default
        from the extension (``.aedat``, ``.csv``/``.txt``, ``.npz``, ``.h5``/``.hdf5``).

    Raises
    ------
    FormatError
        The format cannot be written, or the recording does not fit it (AEDAT 2.0 DVS128 holds
        at most 128 × 128 pixels).
    CorruptDataError
        An event lies outside the sensor, or times do not fit the format.
    """
    path = os.fspath(path)
    rec = recording if isinstance(recording, Recording) else as_events(recording)
    if format is None:
        ext = os.path.splitext(path)[1].lower()
        fmt = _WRITE_EXTENSIONS.get(ext)
        if fmt is None:
            raise FormatError(
                f"{path}: cannot tell the format from extension {ext or 'none'!r}; pass format= one of "
                f"{', '.join(WRITABLE_FORMATS)}"
            )
    else:
        fmt = format.lower()
        if fmt not in WRITABLE_FORMATS:
            raise FormatError(f"{path}: cannot write format {format!r}; writable: {', '.join(WRITABLE_FORMATS)}")
    _module(fmt).write(path, rec)


#: The keys of :func:`summarize_file` (those of :meth:`Recording.summary` a whole file can give).
SUMMARY_KEYS = ("format", "width", "height", "n_events", "t_first_us", "t_last_us",
                "x_min", "x_max", "y_min", "y_max", "n_on")


def summarize_file(path: str, format: str | None = None, **layout: Any) -> dict[str, Any]:
    """The :func:`dvsgrasp.summarize` keys for a whole file, computed chunk by chunk (``layout``: the read options
    of a bare ``.npy`` array)."""
    out: dict[str, Any] = {k: None for k in SUMMARY_KEYS}
    n = n_on = 0
    first = None
    for rec in iter_chunks(path, 1 << 20, format, **layout):
        s = rec.summary()
        if first is None:
            first = rec
            out.update({"format": rec.format, "width": rec.width, "height": rec.height,
                        "t_first_us": s["t_first_us"]})
            for k in ("x_min", "x_max", "y_min", "y_max"):
                out[k] = s[k]
        else:
            out["x_min"], out["y_min"] = min(out["x_min"], s["x_min"]), min(out["y_min"], s["y_min"])
            out["x_max"], out["y_max"] = max(out["x_max"], s["x_max"]), max(out["y_max"], s["y_max"])
        out["t_last_us"] = s["t_last_us"]
        n += s["n_events"]
        n_on += s["n_on"]
    if first is None:  # no events: the header still says what the file is
        rec = read_events(path, format, **layout)
        out.update({"format": rec.format, "width": rec.width, "height": rec.height})
        meta = rec.meta
    else:
        meta = first.meta
    out["n_events"] = n
    out["n_on"] = n_on
    out["path"] = path
    out["duration_us"] = (out["t_last_us"] - out["t_first_us"]) if n else None
    for key in ("chip", "plugin_name", "source", "sensor_size_from", "camera"):
        if key in meta:
            out[key] = meta[key]
    return out
