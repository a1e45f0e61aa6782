"""Which implementation of a hot loop runs: the optional compiled one (``dvsgrasp._caccel``) or numpy's.

The loops of the window chain (docs/pipeline.md, "Speed"): the background-activity filter, the pipeline's check of
a chunk, the object selection's dilation and connected components, the turned ROI frame, the PCA's moments, PRST's
distance transform, frame centroid, reflection canvas, S(θ) sums and candidate checks, ``combined``'s extent
ratios, and the grasp input. The
compiled loops are built by ``pip install`` where a C compiler is found (setup.py; nothing else is needed for them)
and give the answers of the numpy and scipy code they stand in for, which stays the reference and the fallback:
exactly, but for PRST's float64 sums, which add the same exact products in another order (they agree to about
1e-14); with them the run time imports no scipy. Set the environment variable ``DVSGRASP_ACCEL=0`` before importing dvsgrasp to run
numpy's, or call :func:`use` (the tests compare both). ``dvsgrasp bench`` says which ran.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType
from typing import Any

import numpy as np

try:
    from . import _caccel as _compiled
except ImportError:  # no compiler at install time: numpy's loops
    _compiled = None
if sys.byteorder != "little":  # the loops read EVENT_DTYPE's little-endian fields as native integers
    _compiled = None
#: The compiled functions this version of the package calls, and the version of their arguments (``VERSION`` in
#: the C source): an older in-place build that lacks one, or whose arguments differ, is not used.
FUNCTIONS = ("ba_filter", "valid_events", "fired_dilated", "label8", "turned_roi", "moments", "sqdist",
             "occupancy_sums", "reflector_canvas", "symmetry_sums", "mirror_checks", "extent_ratios", "grasp_frame")
VERSION = 2
if _compiled is not None and (getattr(_compiled, "VERSION", 1) != VERSION
                              or not all(hasattr(_compiled, f) for f in FUNCTIONS)):
    _compiled = None

#: The largest frame side (pixels) the compiled frame loops take; a larger frame runs numpy's loops.
MAX_FRAME = 4096

#: True when the compiled loops were built and import.
BUILT: bool = _compiled is not None

_on = BUILT and os.environ.get("DVSGRASP_ACCEL", "1").strip().lower() not in ("0", "false", "no", "off")


def use(on: bool) -> bool:
    """Turn the compiled loops on or off (on only takes where they were built); returns the previous setting."""
    global _on
    before, _on = _on, bool(on) and BUILT
    return before


def compiled() -> ModuleType | None:
    """The compiled module when it is in use, else None (the caller runs its numpy loop)."""
    return _compiled if _on else None


def name() -> str:
    """``"compiled"`` or ``"numpy"``: what the hot loops run on now (for reports)."""
    return "compiled" if _on else "numpy"


def records(events: np.ndarray, *fields: str) -> tuple[Any, ...]:
    """How the compiled loops read events: ``(the array, C-contiguous; its record size; the byte offset of each of
    ``fields`` in a record)``, the first arguments of every compiled function that takes events."""
    ev = np.ascontiguousarray(events)
    f = ev.dtype.fields
    return (ev, ev.dtype.itemsize, *(f[name][1] for name in fields))


class naming_off_sensor:
    """Around a compiled call that checks the coordinates as it reads them: where it refuses an event off the
    sensor (ValueError), the error says which (:func:`dvsgrasp.events.check_within_sensor`'s CorruptDataError).

    A class, not a ``contextlib.contextmanager``: it runs once per window on the hot path, and a generator costs
    microseconds to make."""

    __slots__ = ("events", "sensor_size", "what")

    def __init__(self, events: np.ndarray, sensor_size: tuple[int, int], what: str) -> None:
        self.events, self.sensor_size, self.what = events, sensor_size, what

    def __enter__(self) -> None:
        return None

    def __exit__(self, kind: Any, error: Any, tb: Any) -> bool:
        if kind is not None and issubclass(kind, ValueError):
            from .events import check_within_sensor

            check_within_sensor(self.events, self.sensor_size, self.what)  # raises the named error where it applies
        return False  # the compiled call's own error otherwise
