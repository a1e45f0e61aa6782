"""Text events: one event per line, ``t x y p`` (comma, tab or space separated).

Convention
----------
- Columns are ``t x y p`` unless a header row names them (``t,x,y,p``, ``timestamp x y polarity``,
  ``x,y,t,p``...); lines starting with ``#`` are comments. The writer puts ``# width: W`` and
  ``# height: H`` comments first, then the header row ``t,x,y,p``.
- Integer times are µs. Times written with a decimal point are **seconds** (the convention of the
  event-camera dataset ``events.txt`` files) and are converted to µs, rounded.
- Polarity 0/1 or −1/+1.
- Without width/height comments the sensor is ``max + 1`` of the coordinates (found in one extra
  streaming pass when reading in chunks).
- ``.dvs`` files are the eDVS128 text matrices of Jörg Conradt's recordings (as loaded by MATLAB's ``load`` in
  jAER-based experiments): columns ``x y p t`` without a header row, t in µs, on a 128 × 128 sensor. Their
  rows are taken as given (y as the file has it); a header row still overrides the column order.
"""

from __future__ import annotations

import io
import os
import re
from typing import Any, Iterator

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording, make_events
from ._common import check_bounds, check_order, one_line

__all__ = ["read", "iter_chunks", "write"]

_NAMES = {
    "t": ("t", "ts", "timestamp", "time", "t_us", "timestamp_us"),
    "x": ("x",),
    "y": ("y",),
    "p": ("p", "pol", "polarity", "on"),
}
_SPLIT = re.compile(r"[,\s;]+")


#: Column order of a headerless file, by extension (default ``t x y p``).
_DEFAULT_ORDER = {".dvs": list("xypt")}
#: Sensor size of a file without width/height comments, by extension (default: max + 1).
_DEFAULT_SENSOR = {".dvs": (128, 128)}


def _suffix(path: str) -> str:
    return os.path.splitext(path)[1].lower()


class _Parser:
    def __init__(self, path: str):
        self.path = path
        self.order: list[str] | None = None
        self.meta: dict[str, Any] = {}
        self.seconds: bool | None = None
        self.line_no = 0

    def header(self, f: Any) -> None:
        """Consume comment lines and an optional column-name row; leave ``f`` at the first data line."""
        while True:
            pos = f.tell()
            raw = f.readline()
            if not raw:
                break
            self.line_no += 1
            line = raw.strip()
            if not line:
                continue
            if line.startswith("#") or line.startswith("%"):
                body = line[1:].strip()
                m = re.fullmatch(r"(width|height)\s*[:=]\s*(\d+)", body, re.I)
                if m:
                    self.meta[m.group(1).lower()] = int(m.group(2))
                continue
            tokens = [tok for tok in _SPLIT.split(line) if tok]
            if tokens and not _numeric(tokens[0]):
                order = []
                for tok in tokens:
                    key = next((k for k, names in _NAMES.items() if tok.lower() in names), None)
                    if key is None:
                        raise FormatError(f"{self.path}: line {self.line_no}: unknown column {tok!r}; expected t, x, y, p")
                    order.append(key)
                if sorted(order) != sorted("txyp"):
                    raise FormatError(f"{self.path}: line {self.line_no}: columns {tokens}; expected t, x, y, p")
                self.order = order
                break
            f.seek(pos)
            self.line_no -= 1
            break
        if self.order is None:
            self.order = list(_DEFAULT_ORDER.get(_suffix(self.path), "txyp"))

    def parse(self, lines: list[str], first_event: int) -> np.ndarray:
        rows = [ln for ln in lines if ln.strip() and not ln.lstrip().startswith("#")]
        if not rows:
            return np.zeros(0, EVENT_DTYPE)
        text = "".join(rows)
        try:
            table = np.loadtxt(io.StringIO(text), delimiter=None if "," not in rows[0] else ",", dtype=str, ndmin=2)
        except ValueError as exc:
            raise CorruptDataError(f"{self.path}: near event {first_event}: {one_line(exc)}") from None
        if table.shape[1] != 4:
            raise CorruptDataError(
                f"{self.path}: event {first_event}: {table.shape[1]} columns; expected 4 ({' '.join(self.order or 'txyp')})"
            )
        cols = {key: table[:, i] for i, key in enumerate(self.order or "txyp")}
        if self.seconds is None:
            self.seconds = any(("." in v or "e" in v.lower()) for v in cols["t"][:100])
        try:
            if self.seconds:
                t = np.rint(cols["t"].astype(np.float64) * 1e6).astype(np.int64)
            else:
                t = cols["t"].astype(np.int64)
            x = cols["x"].astype(np.int64)
            y = cols["y"].astype(np.int64)
            p = cols["p"].astype(np.float64)
        except ValueError as exc:
            raise CorruptDataError(f"{self.path}: near event {first_event}: not a number ({one_line(exc)})") from None
        if not np.isin(p, (-1, 0, 1)).all():
            i = int(np.argmax(~np.isin(p, (-1, 0, 1))))
            raise CorruptDataError(f"{self.path}: event {first_event + i}: polarity {p[i]}; expected 0/1 or -1/+1")
        lim = np.iinfo(np.int16)
        if (x < lim.min).any() or (x > lim.max).any() or (y < lim.min).any() or (y > lim.max).any():
            raise CorruptDataError(f"{self.path}: near event {first_event}: coordinate beyond 16 bits")
        return make_events(t, x, y, p)


def _numeric(tok: str) -> bool:
    try:
        float(tok)
        return True
    except ValueError:
        return False


def _open(path: str) -> Any:
    return open(path, "r", encoding="utf-8", errors="strict", newline="")


def _blocks(path: str, chunk_events: int) -> Iterator[tuple[_Parser, np.ndarray, int]]:
    parser = _Parser(path)
    try:
        with _open(path) as f:
            parser.header(f)
            first = 0
            while True:
                lines = []
                for line in f:
                    lines.append(line)
                    if len(lines) >= chunk_events:
                        break
                if not lines:
                    break
                ev = parser.parse(lines, first)
                yield parser, ev, first
                first += len(ev)
    except UnicodeDecodeError as exc:
        raise CorruptDataError(f"{path}: not UTF-8 text ({one_line(exc)})") from None


def _header(path: str) -> dict[str, Any]:
    """The header's metadata (``width``, ``height`` from its comments, among others)."""
    probe = _Parser(path)
    with _open(path) as f:
        try:
            probe.header(f)
        except UnicodeDecodeError as exc:
            raise CorruptDataError(f"{path}: not UTF-8 text ({one_line(exc)})") from None
    return dict(probe.meta)


def _declared_size(meta: dict[str, Any], path: str) -> tuple[int, int] | None:
    """The sensor size the file states (both comments) or its format implies; None when neither says it (``meta``
    records where a format's size came from)."""
    if "width" in meta and "height" in meta:
        return meta["width"], meta["height"]
    if _suffix(path) in _DEFAULT_SENSOR:
        meta["sensor_size_from"] = f"the {_suffix(path)} format (eDVS128)"
        return _DEFAULT_SENSOR[_suffix(path)]
    return None


def iter_chunks(path: str, chunk_events: int) -> Iterator[Recording]:
    meta = _header(path)
    size = _declared_size(meta, path)
    if size is not None:
        w, h = size
    else:
        mx = my = -1
        for _, ev, _ in _blocks(path, chunk_events):
            if len(ev):
                mx, my = max(mx, int(ev["x"].max())), max(my, int(ev["y"].max()))
        w, h = (mx + 1, my + 1) if mx >= 0 else (0, 0)
        meta["sensor_size_from"] = "max + 1 of the coordinates"
    last = None
    for parser, ev, first in _blocks(path, chunk_events):
        check_bounds(ev, w, h, path, first)
        check_order(ev["t"], path, first, last)
        if len(ev):
            last = int(ev["t"][-1])
            yield Recording(ev, w, h, format="csv", meta={**meta, "time_unit": "s" if parser.seconds else "us"}, path=path)


def read(path: str) -> Recording:
    chunks = list(iter_chunks(path, 1 << 20))
    if not chunks:
        meta = _header(path)
        size = _declared_size(meta, path)
        if size is None:  # nothing to take the size from: an empty recording of unknown size is no recording
            raise FormatError(f"{path}: no events and no '# width' / '# height' comments, so no sensor size")
        return Recording(np.zeros(0, EVENT_DTYPE), *size, format="csv", meta=meta, path=path)
    ev = chunks[0].events if len(chunks) == 1 else np.concatenate([c.events for c in chunks])
    return chunks[0].with_events(ev)


def write(path: str, recording: Recording) -> None:
    """Write ``# width``/``# height`` comments, a ``t,x,y,p`` header row and one integer row per event."""
    ev = recording.events
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write("# dvsgrasp events: t (µs), x, y (pixels, y up), p (1 ON, 0 OFF)\n")
        f.write(f"# width: {int(recording.width)}\n# height: {int(recording.height)}\n")
        f.write("t,x,y,p\n")
        for s in range(0, len(ev), 1 << 18):
            block = ev[s : s + (1 << 18)]
            table = np.column_stack([block["t"], block["x"], block["y"], block["p"]]).astype(np.int64)
            np.savetxt(f, table, fmt="%d", delimiter=",")
