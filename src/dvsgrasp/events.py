"""The one event type every stage of dvsgrasp reads and writes.

Convention
----------
Events are a numpy structured array of :data:`EVENT_DTYPE` — ``t`` int64 microseconds, ``x`` int16,
``y`` int16, ``p`` int8 (1 = ON, 0 = OFF) — sorted by ``t``. Field names follow tonic's.
x grows to the right and **y grows upwards**, the origin is the bottom-left pixel (jAER's convention
for the DVS128). When events are accumulated into an image, ``image[y, x]``: row = y, so plot with
``origin="lower"``. The sensor size travels with the events in a :class:`Recording`.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence

import numpy as np

from .errors import CorruptDataError, EventOrderError, FormatError

__all__ = [
    "EVENT_DTYPE",
    "Recording",
    "as_events",
    "empty_events",
    "compress_events",
    "make_events",
    "events_from_columns",
    "validate_events",
    "check_events",
    "summarize",
]

#: The event dtype: t (µs), x, y (pixels, y up), p (1 ON, 0 OFF).
EVENT_DTYPE = np.dtype([("t", "<i8"), ("x", "<i2"), ("y", "<i2"), ("p", "i1")])

# Field spellings found in other libraries, mapped to ours.
_ALIASES = {
    "t": ("t", "timestamp", "timestamps", "ts", "time"),
    "x": ("x",),
    "y": ("y",),
    "p": ("p", "polarity", "pol", "on", "polarities"),
}


@dataclass(frozen=True, eq=False)
class Recording:
    """Events together with the sensor they came from.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE
        Sorted by ``t`` (µs); coordinates inside ``[0, width) × [0, height)``, y up.
    width, height : int
        Sensor size in pixels.
    format : str
        The format the events were read from (``"aedat2"``, ``"evt3"``, ...), empty when built in memory.
    meta : mapping
        What the file says about itself (header lines, camera name, creation time...).
    path : str or None
        The file the events came from.
    """

    events: np.ndarray
    width: int
    height: int
    format: str = ""
    meta: Mapping[str, Any] = field(default_factory=dict)
    path: str | None = None

    @property
    def sensor_size(self) -> tuple[int, int]:
        """``(width, height)`` in pixels."""
        return (self.width, self.height)

    def __len__(self) -> int:
        return len(self.events)

    def with_events(self, events: np.ndarray) -> "Recording":
        """The same recording (sensor, format, metadata) holding other events."""
        return replace(self, events=events)

    def summary(self) -> dict[str, Any]:
        """See :func:`summarize`."""
        return summarize(self)


def check_events(
    events: Any, sensor_size: tuple[int, int] | None = None, *, what: str = "events", within_sensor: bool = False
) -> tuple[np.ndarray, tuple[int, int] | None]:
    """The one type check of every public function that takes events: the array and its sensor size.

    Parameters
    ----------
    events : ndarray of EVENT_DTYPE or Recording
    sensor_size : (width, height), optional
        Wins over a Recording's own.
    what : str
        Names the caller in the message (``"grasp_input"``, a file name).
    within_sensor : bool
        Also check that every event lies inside the sensor (a sensor size is then needed).

    Returns
    -------
    (events, sensor_size)
        The bare array, and ``sensor_size`` or the Recording's (None for a bare array without one).

    Raises
    ------
    FormatError
        Not a 1-D :data:`EVENT_DTYPE` array nor a Recording.
    CorruptDataError
        ``within_sensor`` and an event lies outside the sensor (the message names the first).

    >>> check_events(np.zeros(3), what="roi_frame")
    Traceback (most recent call last):
    dvsgrasp.errors.FormatError: roi_frame: expected an event array (EVENT_DTYPE) or a Recording, got float64
    """
    if isinstance(events, Recording):
        sensor_size = sensor_size if sensor_size is not None else events.sensor_size
        events = events.events
    if not isinstance(events, np.ndarray) or events.dtype != EVENT_DTYPE or events.ndim != 1:
        got = getattr(events, "dtype", type(events).__name__)
        raise FormatError(f"{what}: expected an event array (EVENT_DTYPE) or a Recording, got {got}")
    if within_sensor:
        if sensor_size is None:
            raise ValueError(f"{what}: a sensor size is needed to check the coordinates")
        check_within_sensor(events, sensor_size, what)
    return events, sensor_size


def check_within_sensor(events: np.ndarray, sensor_size: tuple[int, int], what: str = "events",
                        first_index: int = 0) -> None:
    """Raise :class:`CorruptDataError` naming the first event outside ``[0, width) × [0, height)`` (its index
    counted from ``first_index``: the position of ``events[0]`` in its file)."""
    if len(events) == 0:
        return
    w, h = (int(v) for v in sensor_size)
    x, y = events["x"], events["y"]
    if x.min() < 0 or y.min() < 0 or x.max() >= w or y.max() >= h:  # the cheap test first: it passes per window
        i = int(np.argmax((x < 0) | (x >= w) | (y < 0) | (y >= h)))
        raise CorruptDataError(f"{what}: event {first_index + i} at (x={int(x[i])}, y={int(y[i])}) lies outside "
                               f"the {w}x{h} sensor")


def compress_events(events: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """``events[mask]`` (a new array) copied by whole records: numpy copies a structured array's selection field
    by field, 5-10× slower on a 2000-event window (about 33 against 4 µs), and this is on every window's path.

    >>> ev = make_events([0, 1, 2], [5, 6, 7], [1, 1, 1], [1, 0, 1])
    >>> compress_events(ev, np.array([True, False, True]))["x"].tolist()
    [5, 7]
    """
    raw = events.view(np.dtype((np.void, events.dtype.itemsize)))
    return raw[mask].view(events.dtype)


def empty_events(n: int = 0) -> np.ndarray:
    """A zeroed event array of length ``n``."""
    return np.zeros(n, dtype=EVENT_DTYPE)


def make_events(t: Any, x: Any, y: Any, p: Any) -> np.ndarray:
    """Pack four equally long columns into an :data:`EVENT_DTYPE` array (no sorting, no checks).

    ``p`` may be boolean, 0/1 or −1/+1; anything > 0 is ON.
    """
    t = np.asarray(t)
    ev = np.empty(len(t), dtype=EVENT_DTYPE)
    ev["t"] = t
    ev["x"] = x
    ev["y"] = y
    ev["p"] = np.asarray(p) > 0
    return ev


def validate_events(
    events: np.ndarray, sensor_size: tuple[int, int] | None = None, source: str = "events"
) -> np.ndarray:
    """Check the dtype, coordinates and time order; return ``events`` unchanged.

    Raises
    ------
    FormatError
        ``events`` is not an :data:`EVENT_DTYPE` array.
    CorruptDataError
        A coordinate lies outside the sensor or a polarity is not 0/1 (the message names the first bad event).
    EventOrderError
        A timestamp is smaller than the one before it (the message names the event).
    """
    ev, _ = check_events(events, sensor_size, what=source, within_sensor=sensor_size is not None)
    if len(ev) == 0:
        return events
    badp = (ev["p"] != 0) & (ev["p"] != 1)
    if badp.any():
        i = int(np.argmax(badp))
        raise CorruptDataError(f"{source}: event {i} has polarity {ev['p'][i]}, expected 0 (OFF) or 1 (ON)")
    back = np.diff(ev["t"]) < 0
    if back.any():
        i = int(np.argmax(back)) + 1
        raise EventOrderError(f"{source}: timestamps go backwards at event {i} ({ev['t'][i - 1]} -> {ev['t'][i]} µs)")
    return events


def _field(names: Sequence[str], key: str) -> str | None:
    for alias in _ALIASES[key]:
        if alias in names:
            return alias
    return None


def _columns_from_mapping(obj: Any, names: Sequence[str]) -> dict[str, np.ndarray]:
    cols = {}
    for key in "txyp":
        name = _field(names, key)
        if name is None:
            raise FormatError(f"cannot convert to events: no field for {key!r} among {list(names)}")
        cols[key] = np.asarray(obj[name])
    return cols


def events_from_columns(t: Any, x: Any, y: Any, p: Any, source: str = "events") -> np.ndarray:
    """Pack columns from another library or file into :data:`EVENT_DTYPE` (no sorting, no bounds check).

    Floating timestamps are taken as microseconds (tonic's convention) and rounded, not truncated. Polarity may be
    boolean, 0/1 or −1/+1; anything > 0 becomes ON.

    Raises
    ------
    CorruptDataError
        A polarity value is none of those (``source`` starts the message).
    """
    t = np.asarray(t)
    if np.issubdtype(t.dtype, np.floating):
        t = np.rint(t)
    p = np.asarray(p)
    if p.dtype != bool and p.size:
        u = np.unique(p)
        if not np.isin(u, (-1, 0, 1)).all():
            raise CorruptDataError(f"{source}: polarity values {u[:5]}; expected 0/1, -1/+1 or bool")
    return make_events(t.astype(np.int64, copy=False), x, y, p)


def as_events(
    obj: Any,
    sensor_size: tuple[int, int] | None = None,
    *,
    columns: str | None = None,
    sort: bool = False,
    y_down: bool = False,
) -> Recording:
    """Convert events from another library or a plain array into a :class:`Recording`.

    Accepted inputs
    ---------------
    - a :class:`Recording` (returned as is, or with ``sensor_size`` replaced);
    - a structured array or a mapping of columns with fields x, y, t, p in any order and dtype
      (tonic), ``on`` as the polarity (aedat, faery), ``timestamp``/``polarity`` (dv-processing);
    - a dv-processing ``EventStore`` (anything with a ``.numpy()`` method returning such an array);
    - an (N, 4) array, with ``columns`` naming its column order, e.g. ``"txyp"`` or ``"xytp"``.

    Polarity: boolean, 0/1 or −1/+1; anything > 0 becomes ON (1). Floating timestamps are taken
    as microseconds and rounded.

    Parameters
    ----------
    sensor_size : (width, height), optional
        When omitted, taken from the input's own resolution if it has one, else ``max + 1`` of x and y.
    columns : str, optional
        Column order of an (N, 4) array.
    sort : bool
        Sort by ``t`` (stable) instead of raising :class:`EventOrderError` on unsorted input.
    y_down : bool
        The input counts rows from the top, as the aedat, faery and dv-processing libraries and Prophesee's
        tools do: turn it upright (``y = height − 1 − row``, the package convention). Needs ``sensor_size``.
        (``read_events`` and :mod:`dvsgrasp.camera` already do this for the formats they read.)

    Raises
    ------
    FormatError
        The input's layout cannot be understood (an (N, 4) array without ``columns``, a missing field...).
    CorruptDataError, EventOrderError
        As :func:`validate_events`.
    """
    if isinstance(obj, Recording):
        if sensor_size is None or tuple(sensor_size) == obj.sensor_size:
            return obj
        w, h = (int(v) for v in sensor_size)
        return replace(obj, events=validate_events(obj.events, (w, h)), width=w, height=h)

    fmt = ""
    if hasattr(obj, "numpy") and callable(obj.numpy) and not isinstance(obj, np.ndarray):
        fmt = type(obj).__name__
        obj = obj.numpy()

    if isinstance(obj, Mapping):
        cols = _columns_from_mapping(obj, list(obj.keys()))
    else:
        arr = np.asarray(obj)
        if arr.dtype.names:
            cols = _columns_from_mapping(arr, arr.dtype.names)
        elif arr.ndim == 2 and arr.shape[1] == 4:
            if columns is None or sorted(columns) != sorted("ptxy"):
                raise FormatError(
                    "an (N, 4) array needs its column order, e.g. as_events(a, columns='txyp'); got "
                    f"columns={columns!r}"
                )
            cols = {key: arr[:, columns.index(key)] for key in "txyp"}
        elif arr.size == 0:
            cols = {key: np.zeros(0) for key in "txyp"}
        else:
            raise FormatError(f"cannot convert an array of shape {arr.shape} and dtype {arr.dtype} to events")

    events = events_from_columns(cols["t"], cols["x"], cols["y"], cols["p"], source=fmt or "events")
    if sort and len(events) and (np.diff(events["t"]) < 0).any():
        events = events[np.argsort(events["t"], kind="stable")]

    if y_down and sensor_size is None:
        raise FormatError("as_events(..., y_down=True) needs sensor_size to know which row is the top")
    if sensor_size is None:
        if len(events):
            sensor_size = (int(events["x"].max()) + 1, int(events["y"].max()) + 1)
        else:
            sensor_size = (0, 0)
    w, h = (int(v) for v in sensor_size)
    if y_down:
        events["y"] = h - 1 - events["y"]
    validate_events(events, (w, h))
    return Recording(events, w, h, format=fmt)


def summarize(recording: Recording) -> dict[str, Any]:
    """The facts ``dvsgrasp info --json`` prints.

    Keys: ``format, width, height, n_events, t_first_us, t_last_us, x_min, x_max, y_min, y_max, n_on``
    (ranges inclusive; ``None`` for an empty recording).
    """
    ev = recording.events
    n = len(ev)

    def rng(a: np.ndarray) -> tuple[int | None, int | None]:
        return (int(a.min()), int(a.max())) if n else (None, None)

    x_min, x_max = rng(ev["x"])
    y_min, y_max = rng(ev["y"])
    return {
        "format": recording.format,
        "width": int(recording.width),
        "height": int(recording.height),
        "n_events": int(n),
        "t_first_us": int(ev["t"][0]) if n else None,
        "t_last_us": int(ev["t"][-1]) if n else None,
        "x_min": x_min,
        "x_max": x_max,
        "y_min": y_min,
        "y_max": y_max,
        "n_on": int(np.count_nonzero(ev["p"] == 1)),
    }
