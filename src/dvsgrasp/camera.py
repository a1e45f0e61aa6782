"""Live event sources through iniVation's dv-processing (the optional ``[camera]`` extra).

A live DVS128 / DAVIS / DVXplorer (``dv.io.camera.open``), a DV network stream (``dv.io.NetworkReader``)
and a recorded AEDAT 4 file (``dv.io.MonoCameraRecording``) all offer the same three calls —
``isRunning()``, ``getNextEventBatch()``, ``getEventResolution()`` — so :func:`iter_source` reads them
all with one code path, and the tests exercise that path by playing a recorded file through it.
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Iterator

from .errors import DvsGraspError
from .events import Recording, as_events

__all__ = ["open_source", "iter_source", "list_cameras"]


def _dv() -> Any:
    try:
        import dv_processing as dv
    except ImportError:  # pragma: no cover - depends on the install
        raise DvsGraspError("live cameras need dv-processing: pip install 'dvsgrasp[camera]'") from None
    return dv


def list_cameras() -> list[str]:
    """Names of the cameras dv-processing can see (empty when none is plugged in)."""
    return [str(d) for d in _dv().io.camera.discover()]


def open_source(spec: str = "camera") -> Any:
    """Open a dv-processing event source.

    Parameters
    ----------
    spec : str
        ``"camera"`` (the first camera found), ``"camera:NAME"`` (a camera by name),
        ``"tcp://HOST:PORT"`` (a DV network stream), or the path of an AEDAT 4 recording.

    Raises
    ------
    DvsGraspError
        dv-processing is missing, no camera is found, or the source cannot be opened.
    """
    dv = _dv()
    try:
        if spec == "camera" or spec.startswith("camera:"):
            name = spec.partition(":")[2]
            if not dv.io.camera.discover():
                raise DvsGraspError("no event camera found (dv-processing sees none; is it plugged in and permitted?)")
            return dv.io.camera.open(name) if name else dv.io.camera.open()
        if spec.startswith("tcp://"):
            host, _, port = spec[len("tcp://"):].rpartition(":")
            return dv.io.NetworkReader(host, int(port))
        if not Path(spec).is_file():
            raise FileNotFoundError(spec)
        return dv.io.MonoCameraRecording(spec)
    except (DvsGraspError, FileNotFoundError):
        raise
    except Exception as exc:  # dv-processing raises RuntimeError, ValueError, IndexError... for a bad source
        detail = str(exc).split(" [")[0].splitlines()[0] if str(exc) else ""  # boost appends a source location
        raise DvsGraspError(f"cannot open event source {spec!r}: {type(exc).__name__}: {detail}") from None


def iter_source(
    source: Any,
    *,
    poll_s: float = 0.0005,
    stop: Callable[[], bool] | None = None,
) -> Iterator[Recording]:
    """Yield the source's event batches as :class:`Recording` chunks until it stops (or ``stop()`` is true).

    A live camera returns ``None`` while no batch is ready; the loop then sleeps ``poll_s`` seconds.
    A recording returns ``None`` once at its end, and ``isRunning()`` turns false.
    """
    resolution = source.getEventResolution()
    if resolution is None:
        raise DvsGraspError("the event source has no event stream")
    size = (int(resolution[0]), int(resolution[1]))
    while source.isRunning() and not (stop and stop()):
        batch = source.getNextEventBatch()
        if batch is None:
            if isinstance(source, _dv().io.MonoCameraRecording):
                break
            time.sleep(poll_s)
            continue
        if len(batch):
            # dv-processing counts rows from the top; our convention is y up, jAER's
            yield replace(as_events(batch, size, y_down=True), format="dv-processing")
