"""Table III end to end on a tiny benchmark: tables, figures, the HTML report."""

from __future__ import annotations

import csv
import json

import pytest
from _grasp_shapes import write_tiny_benchmark

pytest.importorskip("torch")


@pytest.fixture(scope="module")
def evaluated(tmp_path_factory):
    from dvsgrasp.evaluate._grasp import evaluate_grasp
    from dvsgrasp.grasp._train import train_model

    root = write_tiny_benchmark(tmp_path_factory.mktemp("bench"), classes=("bottle", "pen", "mobile_phone", "spoon", "pan"), windows=4)
    model = tmp_path_factory.mktemp("model")
    train_model(root, model, seed=1, orientation="truth", params={"sample_budget": 1500, "batch_size": 32}, progress=False)
    report = tmp_path_factory.mktemp("report")
    return root, model, report, evaluate_grasp(root, report, model_dir=model, ks=(1, 2, 3), progress=False)


def test_tables_and_figures(evaluated):
    _, _, report, res = evaluated
    for name in res["files"]:
        assert (report / name).is_file() and (report / name).stat().st_size > 0
    with open(report / "table_iii.csv") as f:
        rows = list(csv.DictReader(f))
    assert [r["test column"] for r in rows] == ["seen classes", "unseen classes"]
    # the constant baseline is in the table, and the paper's rule cannot tell it from a perfect classifier on unseen
    assert float(rows[1]["always tripod"]) == 100.0
    assert float(rows[0]["always tripod"]) == pytest.approx(100 * 2 / 3, abs=0.01)  # bottle, phone yes; pen no
    sets = json.loads((report / "grasp_results.json").read_text())
    assert sets["metrics"]["unseen"]["always tripod"]["exact_set"] == 0.0  # spoon, pan: never {tripod}
    assert set(sets["knn_k"]["seen"]) == {"1", "2", "3"}
    assert sets["n_train_windows"] == 3 * 2 * 4  # instance 0 of three seen classes, two poses, four windows
    assert not res["warnings"]
    # tiny benchmark: seen bottle, pen, phone; unseen spoon (pinch+tripod, a seen set) and pan (power+tripod)
    assert sets["exact_set_ceiling"] == {"seen": 1.0, "unseen": 1.0}
    assert "Ceiling of the exact set" in (report / "grasp_sets.md").read_text()


def test_shards_of_the_test_windows_merge_into_the_report_of_the_whole(evaluated, tmp_path):
    # compute, then render: the test windows scored in two shards (by recording), merged in either order, give
    # the numbers and files of the whole
    import numpy as np

    from dvsgrasp.evaluate import grasp_scores, merge_grasp_scores, write_grasp_report
    from dvsgrasp.grasp import load_grasp_data

    root, model, report, res = evaluated
    data = load_grasp_data(root, orientation="truth", progress=False)
    whole = write_grasp_report(grasp_scores(data, model, ks=(1, 2, 3)), tmp_path / "whole")
    recs = np.unique(data.recordings)
    a = grasp_scores(data, model, ks=(1, 2, 3), test_recordings=recs[::2])
    b = grasp_scores(data, model, ks=(1, 2, 3), test_recordings=recs[1::2])
    assert len(a.classes) and len(b.classes)
    merged = write_grasp_report(merge_grasp_scores([b, a]), tmp_path / "merged")
    assert json.dumps(merged, sort_keys=True, default=float) == json.dumps(whole, sort_keys=True, default=float)
    for name in ("table_iii.md", "grasp_sets.md", "grasp_per_class.csv", "grasp_results.json"):
        assert (tmp_path / "merged" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name
    assert (tmp_path / "whole" / "table_iii.md").read_text() == (report / "table_iii.md").read_text()
    with pytest.raises(ValueError, match="share windows"):
        merge_grasp_scores([a, a])


def test_html_report(evaluated):
    from dvsgrasp.evaluate._grasp import grasp_report_section
    from dvsgrasp.evaluate._report import write_index

    _, _, report, res = evaluated
    index = write_index(report, [grasp_report_section(res)])
    page = index.read_text()
    assert "<table>" in page and "Table III" in page and "always tripod" in page
    assert 'src="grasp_confusion.png"' in page and 'href="table_iii.csv"' in page
    assert "each the mean of 3 separately trained members" in page and "ceiling" in page


def test_other_benchmark_is_flagged(evaluated, tmp_path):
    from dvsgrasp.evaluate._grasp import evaluate_grasp

    _, model, _, _ = evaluated
    other = write_tiny_benchmark(tmp_path / "b", classes=("bottle", "pen", "mobile_phone", "spoon", "pan"), instances=3, windows=3)
    res = evaluate_grasp(other, tmp_path / "r", model_dir=model, ks=(2,), progress=False)
    assert res["warnings"] and "another benchmark" in res["warnings"][0]


def test_evaluate_command_table_iii(evaluated, tmp_path, capsys):
    from dvsgrasp.cli import main

    root, model, _, _ = evaluated
    report = tmp_path / "rep"
    assert main(["evaluate", str(root), "--tables", "iii", "--model", str(model), "--report", str(report), "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "Table III (paper's rule): CNN3 seen" in out
    assert (report / "index.html").is_file() and (report / "table_iii.csv").is_file()
    assert "Table III" in (report / "index.html").read_text()
