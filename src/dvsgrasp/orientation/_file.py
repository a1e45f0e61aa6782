"""The orientation of every window of a file (``dvsgrasp orient``), the noise filter's memory spanning windows."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Iterator

__all__ = ["orient_file"]


def orient_file(
    path: str,
    n_events: int = 2000,
    method: str | None = None,
    noise_dt_us: int = 0,
    refine: bool = True,
    partial: bool = False,
    format: str | None = None,
    duration_us: int | None = None,
    layout: dict[str, Any] | None = None,
) -> Iterator[tuple[Any, Any]]:
    """``(window Recording, OrientationResult)`` for every window of a file, the noise filter's memory
    spanning windows (as in the pipeline). Windows of ``n_events`` events, or of ``duration_us`` µs when given
    (empty time windows are skipped; ``meta["window"]`` keeps each window's index). ``layout``: the read options
    of a bare ``.npy`` array."""
    from ..io import iter_windows
    from ..windows import BackgroundActivityFilter
    from . import DEFAULT_METHOD, estimate_orientation

    ba = None
    if duration_us is not None:
        from ..io import read_events
        from ..windows import time_windows

        whole = read_events(path, format, **(layout or {}))
        source = (
            replace(whole, events=w, meta={**whole.meta, "window": k})
            for k, w in time_windows(whole, duration_us, partial=partial)
            if len(w)
        )
    else:
        source = iter_windows(path, n_events, format, partial=partial, **(layout or {}))
    for rec in source:
        if ba is None and noise_dt_us > 0:
            ba = BackgroundActivityFilter(rec.sensor_size, noise_dt_us)
        yield rec, estimate_orientation(rec, method=method or DEFAULT_METHOD, noise_filter=ba if ba is not None else None,
                                        refine=refine)
