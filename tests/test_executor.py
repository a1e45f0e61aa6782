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

    args = ["--classes", "pen", "can", "--instances", "1", "--rotation-step", "60", "--no-progress"]
    assert main(["synth", str(tmp_path / "serial"), "--workers", "1", *args]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster):
        address = cluster.scheduler_address
        assert main(["synth", str(tmp_path / "dask"), "--scheduler", address, *args]) == 0
        rec_dask = orientation_records(tmp_path / "dask", methods=("prst", "pca"), scheduler=address)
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
