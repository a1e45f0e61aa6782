"""Table II on a tiny benchmark built from analytic shapes; the orient and evaluate commands."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from dvsgrasp.cli import main
from dvsgrasp.events import Recording
from dvsgrasp.evaluate import OrientationConfig, accuracy_by_class, evaluate_orientation, orientation_records, orientation_table
from dvsgrasp.io import write_events
from _shapes import shape_events


@pytest.fixture(scope="module")
def tiny_benchmark(tmp_path_factory):
    root = tmp_path_factory.mktemp("bench")
    rows = []
    for cls, shape in (("pen", "ellipse"), ("wallet", "rectangle")):
        (root / cls).mkdir()
        for i, angle in enumerate((-60.0, 0.0, 35.0)):
            ev = np.concatenate([shape_events(shape, angle, n_events=2000, seed=10 * i + s) for s in range(3)])
            ev["t"] = np.arange(len(ev)) * 10  # one stream, 10 µs apart
            name = f"{cls}/{cls}_r{int(angle):+03d}.aedat"
            write_events(root / name, Recording(ev, 128, 128))
            rows.append({"file": name, "class": cls, "instance": 0, "pose": "front", "rotation_deg": angle,
                         "axis_deg": angle})  # grasps and split: read_manifest derives them from Table I
    with open(root / "manifest.jsonl", "w") as f:
        f.writelines(json.dumps(r) + "\n" for r in rows)
    return root


def test_records_and_table(tiny_benchmark):
    cfgs = (OrientationConfig(2000, 0), OrientationConfig(1000, 0))
    rec = orientation_records(tiny_benchmark, cfgs)
    assert len(rec) == 6 * (3 + 6) * 4  # 6 recordings x (3 + 6 windows) x 4 methods
    assert set(rec["method"]) == {"combined", "prst", "paper", "pca"} and np.all(rec["error_deg"] >= 0)
    acc = accuracy_by_class(rec[(rec["method"] == "prst") & (rec["n_events"] == 2000)])
    assert acc["pen"] == 1.0 and acc["wallet"] == 1.0 and acc["_overall"] == 1.0
    rows = orientation_table(rec, config=OrientationConfig(2000, 0))
    assert [r["class"] for r in rows] == ["pen", "wallet", "overall", "class mean"]
    assert rows[0]["paper_prst"] == 100.0 and rows[2]["n_windows"] == 18
    # the same windows with two workers give the same records (order aside)
    rec2 = orientation_records(tiny_benchmark, cfgs, workers=2)
    assert sorted(rec2.tolist()) == sorted(rec.tolist())


def test_shards_merge_into_the_report_of_the_whole(tiny_benchmark, tmp_path):
    # compute, then render: the records of two shards of the manifest, concatenated in either order, give the
    # same files and numbers as the records of the whole
    from dvsgrasp.evaluate import write_orientation_report
    from dvsgrasp.simulate import read_manifest

    rows = read_manifest(tiny_benchmark)
    cfgs = (OrientationConfig(2000, 10_000), OrientationConfig(2000, 0), OrientationConfig(1000, 10_000))
    kw = dict(window_sizes=(1000, 2000), tolerances=(1, 5, 10))
    whole = write_orientation_report(orientation_records(tiny_benchmark, cfgs), tmp_path / "whole", **kw)
    a = orientation_records(tiny_benchmark, cfgs, rows=rows[::2])
    b = orientation_records(tiny_benchmark, cfgs, rows=rows[1::2])
    assert len(a) and len(b)
    merged = write_orientation_report(np.concatenate([b, a]), tmp_path / "merged", **kw)
    assert merged == whole and set(whole["noise"]) == {"off", "dt=10000"}
    for name in ("table_ii.md", "orientation_tolerance.csv", "orientation_window_size.csv", "orientation_windows.csv",
                 "orientation_results.json"):
        assert (tmp_path / "merged" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def test_evaluate_writes_the_tables_and_curves(tiny_benchmark, tmp_path):
    res = evaluate_orientation(tiny_benchmark, tmp_path, window_sizes=(1000, 2000), tolerances=(1, 5, 10),
                               noise_dt_us=0, progress=False, ablation={"grid only": {"refine": False}})
    for name in ("table_ii.md", "table_ii.csv", "table_ii.png", "orientation_tolerance.csv", "orientation_tolerance.png",
                 "orientation_window_size.csv", "orientation_window_size.png", "orientation_noise.md",
                 "orientation_windows.csv", "orientation_results.json", "orientation_ablation.md"):
        assert (tmp_path / name).stat().st_size > 0, name
    with open(tmp_path / "table_ii.csv") as f:
        table = list(csv.DictReader(f))
    assert table[-2]["class"] == "overall" and float(table[-2]["prst"]) == 1.0
    assert res["tolerance"]["prst"][-1] == 1.0 and res["tolerance"]["prst"] == sorted(res["tolerance"]["prst"])
    assert set(res["noise"]) == {"off", "dt=3000", "dt=10000", "dt=30000"}
    assert res["ablation"]["grid only"]["overall"] == 1.0
    assert json.loads((tmp_path / "orientation_results.json").read_text())["window_size"]["n_events"] == [1000, 2000]


def test_evaluate_command_and_report(tiny_benchmark, tmp_path, capsys):
    assert main(["evaluate", str(tiny_benchmark), "--report", str(tmp_path), "--tables", "ii", "--window-sizes", "2000",
                 "--no-progress", "--no-noise-ablation"]) == 0
    assert "PRST+NDIST (ours) 100.00 %" in capsys.readouterr().out
    assert (tmp_path / "index.html").is_file() and (tmp_path / "table_ii.md").is_file()
    assert main(["evaluate", str(tmp_path / "nothing"), "--report", str(tmp_path)]) == 1
    assert "no manifest.jsonl" in capsys.readouterr().err


def test_orient_command_prints_one_json_line_per_window(tiny_benchmark, capsys):
    path = str(tiny_benchmark / "pen" / "pen_r+35.aedat")
    assert main(["orient", path, "--json", "--noise-filter", "0", "--diagnostics"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    assert [d["window"] for d in lines] == [0, 1, 2]
    for d in lines:
        assert {"file", "window", "t_start_us", "t_end_us", "n_events", "angle_deg", "reliable"} <= set(d)
        assert d["n_events"] == 2000 and abs(d["angle_deg"] - 35.0) < 5.0 and len(d["symmetry"]) == 36
    assert main(["orient", path, "--method", "pca", "--window", "3000"]) == 0
    out = capsys.readouterr().out
    assert out.count("window") == 2 and "angle" in out


def test_orient_over_files_on_two_processes_prints_what_a_serial_run_prints(tiny_benchmark, capsys):
    files = sorted(str(p) for p in tiny_benchmark.rglob("*.aedat"))[:4]
    outs = []
    for extra in ([], ["--workers", "2"]):
        for fmt in (["--json", "--diagnostics"], []):
            assert main(["orient", *files, *fmt, *extra]) == 0
            outs.append(capsys.readouterr().out)
    assert outs[:2] == outs[2:] and outs[0].count("\n") == 4 * 3


def test_orient_command_with_time_windows(tiny_benchmark, capsys):
    path = str(tiny_benchmark / "wallet" / "wallet_r-60.aedat")  # 6000 events, 10 µs apart: 60 ms
    assert main(["orient", path, "--json", "--duration", "20000", "--noise-filter", "0"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    assert [d["window"] for d in lines] == [0, 1]  # the last window ends after the last event: partial
    assert main(["orient", path, "--json", "--duration", "20000", "--noise-filter", "0", "--partial"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    assert [d["window"] for d in lines] == [0, 1, 2] and all(d["n_events"] == 2000 for d in lines)
    assert all(abs(d["angle_deg"] + 60.0) < 5.0 for d in lines)
    assert main(["orient", path, "--duration", "0"]) == 1
