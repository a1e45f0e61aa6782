"""Where work over many recordings runs: this process, a local pool of processes, or a Dask cluster.

Work that spans many recordings (``synth``, ``evaluate``) is cut into one task per recording (or per small
group) and handed to :func:`map_tasks`, which returns the results in task order whatever ran them, so the
output is the same for every scheduler, bit for bit where it is a file.

========================  ==============================================================================
``scheduler``             runs the tasks on
========================  ==============================================================================
``"processes"``           a local pool of ``workers`` processes (the default; ``workers=1``: this process)
``"dask"``                a local Dask cluster of ``workers`` single-threaded worker processes
``"tcp://HOST:PORT"``     an existing Dask distributed scheduler (its workers need dvsgrasp installed and
                          the data folder at the same path: a shared file system or object store)
========================  ==============================================================================

Dask (``pip install dvsgrasp[cluster]``) re-runs the tasks of a worker that dies, and the results are
gathered once per task in order, so a lost worker neither loses nor duplicates a recording.
"""

from __future__ import annotations

import os
from concurrent.futures import ProcessPoolExecutor
from typing import Any, Callable, Iterator, Sequence

from .errors import DvsGraspError

__all__ = ["SCHEDULERS", "map_tasks", "check_scheduler"]

#: The scheduler names besides a ``tcp://`` address.
SCHEDULERS = ("processes", "dask")


def check_scheduler(scheduler: str) -> str:
    """``scheduler`` if it is one :func:`map_tasks` knows; else :class:`DvsGraspError` naming the choices."""
    if scheduler in SCHEDULERS or scheduler.startswith("tcp://"):
        return scheduler
    raise DvsGraspError(f"unknown scheduler {scheduler!r}: use processes, dask or tcp://HOST:PORT")


def _dask_client(scheduler: str, workers: int) -> tuple[Any, Any]:
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise DvsGraspError("--scheduler dask needs Dask: pip install 'dvsgrasp[cluster]'") from None
    if scheduler == "dask":
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        return Client(cluster), cluster
    try:
        return Client(scheduler, timeout="10s"), None
    except (OSError, TimeoutError) as exc:
        raise DvsGraspError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None


def map_tasks(
    fn: Callable[[Any], Any],
    tasks: Sequence[Any],
    scheduler: str = "processes",
    workers: int | None = None,
) -> Iterator[Any]:
    """``fn(task)`` for every task, yielded in task order as they complete in order.

    Parameters
    ----------
    fn : callable
        A module-level function (it is pickled to the workers).
    tasks : sequence
        Picklable arguments, one per call.
    scheduler : str
        ``"processes"``, ``"dask"`` or ``"tcp://HOST:PORT"`` (module notes).
    workers : int, optional
        Processes (default: the CPU count, at most one per task); ignored for an existing Dask scheduler.

    Examples
    --------
    >>> list(map_tasks(abs, [-2, 3, -5], workers=1))
    [2, 3, 5]
    """
    check_scheduler(scheduler)
    tasks = list(tasks)
    if not tasks:
        return
    n = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    if scheduler == "processes":
        if n == 1:
            yield from map(fn, tasks)
            return
        with ProcessPoolExecutor(max_workers=n) as pool:
            yield from pool.map(fn, tasks, chunksize=1)
        return
    client, cluster = _dask_client(scheduler, n)
    try:
        futures = client.map(fn, tasks, pure=False)
        for fut in futures:
            yield fut.result()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

