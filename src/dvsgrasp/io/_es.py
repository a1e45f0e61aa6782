"""Event Stream ``.es`` (neuromorphic-paris / neuromorphicsystems) through ``faery`` (optional extra).

``pip install "dvsgrasp[prophesee]"`` installs faery (LGPL-3.0, hence optional). DVS and ATIS
streams are read (ATIS: the change-detection events only, as faery gives them); the sensor size
comes from the file's header. faery's decoder cannot stream a partial read to us, so this format
is read whole and :func:`dvsgrasp.iter_chunks` slices it.

Convention
----------
faery treats coordinates as top-left-origin for every format it reads and writes (it keeps the
Prophesee rows as they are, and its own ``.es`` files, like ``dvs.es``, are written that way), so
y is flipped to dvsgrasp's y-up: ``y = height − 1 − y_file``.

Truncation: faery returns the complete events of a truncated file without saying so, and the ES
byte stream (variable-length events) gives no cheap way to tell; such a file reads without a warning.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import CorruptDataError, FormatError
from ..events import EVENT_DTYPE, Recording
from ._common import FATAL, check_order, one_line

__all__ = ["read"]

MAGIC = b"Event Stream"


def read(path: str) -> Recording:
    with open(path, "rb") as f:
        head = f.read(16)
    if not head.startswith(MAGIC):
        raise FormatError(f"{path}: expected 'Event Stream' at byte 0")
    if len(head) < 16:
        raise CorruptDataError(f"{path}: Event Stream header ends at byte {len(head)}; expected 16 bytes or more")
    major = head[12]
    if major != 2:
        raise FormatError(f"{path}: Event Stream version {major}.{head[13]}.{head[14]}; expected 2.x")
    kind = head[15]
    if kind not in (1, 2):
        names = {0: "generic", 3: "display", 4: "color", 5: "liquid"}
        raise FormatError(f"{path}: Event Stream of {names.get(kind, f'unknown type {kind}')} events; expected DVS or ATIS")
    try:
        import faery
    except ImportError:
        raise FormatError(f"{path}: reading .es needs faery: pip install 'dvsgrasp[prophesee]'") from None
    try:
        stream: Any = faery.events_stream_from_file(path)
        w, h = (int(v) for v in stream.dimensions())
        arr = stream.to_array()
    except (FileNotFoundError, *FATAL):
        raise
    except BaseException as exc:  # a Rust panic is a BaseException
        raise CorruptDataError(f"{path}: Event Stream cannot be decoded ({one_line(exc)})") from None
    if len(arr) and (int(arr["x"].max()) >= w or int(arr["y"].max()) >= h):
        bad = (arr["x"] >= w) | (arr["y"] >= h)
        i = int(np.argmax(bad))
        raise CorruptDataError(f"{path}: event {i} at (x={int(arr['x'][i])}, y={int(arr['y'][i])}) outside the {w}x{h} sensor")
    ev = np.empty(len(arr), dtype=EVENT_DTYPE)
    ev["t"] = arr["t"].astype(np.int64)
    ev["x"] = arr["x"]
    ev["y"] = (h - 1) - arr["y"].astype(np.int32)
    ev["p"] = arr["on"]
    check_order(ev["t"], path)
    return Recording(ev, w, h, format="es", meta={"es_version": f"{head[12]}.{head[13]}.{head[14]}",
                                                 "es_type": "dvs" if kind == 1 else "atis"}, path=path)
