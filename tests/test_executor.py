"""Scale-out (dvsgrasp.executor): the same benchmark and the same Table II records on a Dask cluster as serially."""

from __future__ import annotations

import hashlib
import json

import pytest

from dvsgrasp.cli import main
from dvsgrasp.errors import DvsGraspError
from dvsgrasp.executor import map_tasks

pytestmark = pytest.mark.slow


def _digests(root):
    return {p.relative_to(root).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(root.rglob("*.aedat"))}


def test_the_processes_pool_keeps_the_task_order():
    assert list(map_tasks(abs, [-3, 1, -2, 5], workers=2)) == [3, 1, 2, 5]
    with pytest.raises(DvsGraspError, match="unknown scheduler"):
        list(map_tasks(abs, [1], "mpi"))


def test_a_dask_cluster_gives_the_serial_benchmark_and_records(tmp_path):
    pytest.importorskip("distributed")
    from distributed import Client, LocalCluster

    from dvsgrasp.evaluate import orientation_records
    from dvsgrasp.evaluate._decisions import approach_windows, held_out_rows
    from dvsgrasp.pipeline import PipelineConfig
    from dvsgrasp.simulate import read_manifest

    args = ["--classes", "pen", "can", "--instances", "1", "--rotation-step", "60", "--no-progress"]
    assert main(["synth", str(tmp_path / "serial"), "--workers", "1", *args]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster):
        address = cluster.scheduler_address
        assert main(["synth", str(tmp_path / "dask"), "--scheduler", address, *args]) == 0
        rec_dask = orientation_records(tmp_path / "dask", methods=("prst", "pca"), scheduler=address)
        # the decisions table's pipeline runs, one task per recording, give the serial window decisions
        rows = held_out_rows(read_manifest(tmp_path / "dask"))
        win_dask = approach_windows(tmp_path / "dask", rows, None, PipelineConfig(), False, address)
    assert approach_windows(tmp_path / "serial", rows, None, PipelineConfig(), False) == win_dask
    assert sum(len(w) for w in win_dask) > 0
    # the same recordings, byte for byte, and the same manifest rows
    assert _digests(tmp_path / "serial") == _digests(tmp_path / "dask") != {}
    rows = [(tmp_path / d / "manifest.jsonl").read_text().splitlines() for d in ("serial", "dask")]
    assert [json.loads(r) for r in rows[0]] == [json.loads(r) for r in rows[1]]
    rec_serial = orientation_records(tmp_path / "serial", methods=("prst", "pca"))
    assert rec_serial.tolist() == rec_dask.tolist() and len(rec_serial) > 0


def test_an_unreachable_scheduler_is_one_clear_error(tmp_path, capsys):
    pytest.importorskip("distributed")
    code = main(["synth", str(tmp_path / "x"), "--classes", "pen", "--instances", "1", "--rotation-step", "90",
                 "--no-progress", "--scheduler", "tcp://127.0.0.1:9"])
    assert code == 1
    err = capsys.readouterr().err
    assert "cannot reach the Dask scheduler" in err and err.count("\n") == 1


def _die_once(task):
    """A task whose first run kills its worker process (as a crashed or pre-empted machine would)."""
    import os
    from pathlib import Path

    marker, i = task
    if i == 2 and not Path(marker).exists():
        Path(marker).write_text("died")
        os._exit(1)
    return i * i


def test_a_worker_killed_mid_run_neither_loses_nor_duplicates_a_task(tmp_path):
    pytest.importorskip("distributed")
    import sys

    import cloudpickle
    from distributed import Client, LocalCluster

    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this test module
    marker = str(tmp_path / "died")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster):
        out = list(map_tasks(_die_once, [(marker, i) for i in range(6)], cluster.scheduler_address))
    assert (tmp_path / "died").read_text() == "died"  # a worker did die, mid-run
    assert out == [i * i for i in range(6)]  # every task once, in order
