"""The orientation of every window of a file (``dvsgrasp orient``), the noise filter's memory spanning windows."""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Iterator, Sequence

__all__ = ["orient_file", "orient_windows", "orient_files"]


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
    edges: bool = False,
) -> Iterator[tuple[Any, Any]]:
    """``(window Recording, OrientationResult)`` for every window of a file, the noise filter's memory
    spanning windows (as in the pipeline). Windows of ``n_events`` events, or of ``duration_us`` µs when given
    (empty time windows are skipped; ``meta["window"]`` keeps each window's index). ``layout``: the read options
    of a bare ``.npy`` array. ``edges``: ``combined``'s straight-edge step (:func:`estimate_orientation`)."""
    from ..io import iter_windows
    from ..windows import DEFAULT_BA_SPAN_SHARE, BackgroundActivityFilter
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
            # a time window's span is its duration, not a sign of a slow hand: a fixed support time there
            ba = BackgroundActivityFilter(rec.sensor_size, noise_dt_us, span_share=None if duration_us else DEFAULT_BA_SPAN_SHARE)
        yield rec, estimate_orientation(rec, method=method or DEFAULT_METHOD, noise_filter=ba if ba is not None else None,
                                        refine=refine, edges=edges)


def orient_windows(path: str, **kwargs: Any) -> Iterator[tuple[int, int, int, int, Any]]:
    """:func:`orient_file` without the events: ``(window, t_start_us, t_end_us, n_events, OrientationResult)``
    per window, streamed."""
    for rec, res in orient_file(path, **kwargs):
        ev = rec.events
        yield int(rec.meta.get("window", 0)), int(ev["t"][0]), int(ev["t"][-1]), len(ev), res


def _orient_task(task: tuple[str, dict[str, Any]]) -> list[tuple[int, int, int, int, Any]]:
    """One file's windows: a task of :func:`dvsgrasp.executor.map_tasks` (the windows' events stay in the worker)."""
    path, kwargs = task
    return list(orient_windows(path, **kwargs))


def orient_files(paths: Sequence[str], scheduler: str = "processes", workers: int = 1,
                 **kwargs: Any) -> Iterator[tuple[str, list[tuple[int, int, int, int, Any]]]]:
    """``(path, windows)`` for many files, one task per file (:func:`dvsgrasp.executor.map_tasks`), in file order;
    ``windows`` as :func:`orient_windows` gives them.
    ``kwargs``: :func:`orient_file`'s options. A file that cannot be read raises at its place in the order."""
    from ..executor import map_tasks

    paths = [str(p) for p in paths]
    yield from zip(paths, map_tasks(_orient_task, [(p, kwargs) for p in paths], scheduler, workers))
