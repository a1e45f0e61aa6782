"""``evaluate --real``: scores against label files, the pipeline's command, and the label-free checks."""

from __future__ import annotations

import json

import pytest

from dvsgrasp import read_events
from dvsgrasp.cli import main
from dvsgrasp.evaluate._real import real_results, rotate_events, write_real_report
from dvsgrasp.labels import apply_corrections, new_labels, parse_corrections, write_labels
from dvsgrasp.orientation import angle_error, estimate_orientation
from test_labels import ANGLES, turning_recording
from _shapes import shape_events


def test_rotate_events_turns_the_axis_counter_clockwise():
    ev = shape_events("ellipse", 10.0)
    for phi in (-60.0, 30.0, 90.0):
        r = rotate_events(ev, phi, (128, 128))
        assert len(r) >= 0.95 * len(ev)
        got = estimate_orientation(r, method="pca").angle_deg
        assert angle_error(got, 10.0 + phi) <= 2.0, (phi, got)
    # events turned off the sensor are dropped, never wrapped
    corner = shape_events("ellipse", 0.0, centre=(10.0, 64.0))
    out = rotate_events(corner, 90.0, (128, 128))
    assert out["x"].min() >= 0 and out["y"].min() >= 0 and out["x"].max() < 128 and out["y"].max() < 128


@pytest.fixture
def labelled(tmp_path):
    rec_path = turning_recording(tmp_path / "bar.aedat")
    labels = new_labels(rec_path, read_events(rec_path), "pen", data_dir=tmp_path)
    # a person sets window 1 to a wrong angle (so one window is a miss for every method) and rejects window 5
    text = f"set 1 {ANGLES[1] + 40}\nreject 5 out of view\nhand 0\n"
    labels = apply_corrections(labels, parse_corrections(text), "fix.txt", text)
    path = tmp_path / "bar.json"
    write_labels(path, labels)
    return path, rec_path


def test_real_results_score_labelled_windows_only(labelled, tmp_path):
    label_path, _ = labelled
    res = real_results([label_path], data_dir=tmp_path)
    (f,) = res["files"]
    assert f["n_windows"] == 6 and f["n_labelled"] == 5 and f["n_hand"] == 1 and f["class"] == "pen"
    for m in ("prst", "pca"):
        o = f["orientation"][m]
        assert o["coverage"] == 1.0
        assert o["accuracy"] == pytest.approx(4 / 5)  # window 1's label is 40° off; window 5 is not scored
        assert o["accuracy_committed"] == pytest.approx(4 / 5)
        assert o["hand_accuracy"] == 1.0
        assert o["equivariance_pairs"] == 6 * 5 and o["equivariance"] >= 0.9
        # the pairs whose turned window kept every event are among them
        assert 0 <= o["equivariance_whole_pairs"] <= o["equivariance_pairs"]
        assert o["equivariance_whole"] is None or 0.0 <= o["equivariance_whole"] <= 1.0
    assert res["overall"]["orientation"]["pca"]["n_labelled"] == 5
    assert f["labels"][5] is None and f["labels"][1] == pytest.approx(ANGLES[1] + 40)
    c = f["command"]
    assert c["verdict"].startswith(("right", "wrong", "none")) and (c["issued"] == (c["grasp"] is not None))
    figures = write_real_report(res, tmp_path / "rep")
    assert figures == ["real_bar.png"] and (tmp_path / "rep" / "real_bar.png").is_file()
    md = (tmp_path / "rep" / "real.md").read_text()
    assert "bar.aedat" in md and "80.00" in md and "equivariance" in md and "kept every event" in md


def test_real_results_are_the_same_on_two_processes(labelled, tmp_path):
    label_path, rec_path = labelled
    serial = real_results([label_path, rec_path], data_dir=tmp_path, methods=("pca",), angles=(30.0,))
    pooled = real_results([label_path, rec_path], data_dir=tmp_path, methods=("pca",), angles=(30.0,), workers=2)
    assert pooled == serial and len(serial["files"]) == 2


def test_a_changed_recording_is_refused(labelled, tmp_path, capsys):
    label_path, rec_path = labelled
    rec_path.write_bytes(rec_path.read_bytes()[:-8])  # one event fewer: another file
    assert main(["evaluate", "--real", str(label_path), "--data", str(tmp_path), "--report", str(tmp_path / "r")]) == 1
    assert "not the recording that was labelled" in capsys.readouterr().err


def test_cli_evaluate_real_takes_labels_and_plain_recordings(labelled, tmp_path, capsys):
    label_path, rec_path = labelled
    other = turning_recording(tmp_path / "plain.aedat", angles=[0.0, 20.0, 40.0])
    rep = tmp_path / "rep"
    assert main(["evaluate", "--real", str(label_path), str(other), "--data", str(tmp_path), "--report", str(rep)]) == 0
    out = capsys.readouterr().out
    assert "5 labelled windows" in out and "plain.aedat: 3 windows, no labels" in out
    data = json.loads((rep / "real.json").read_text())
    assert [f["file"] for f in data["files"]] == ["bar.aedat", "plain.aedat"]
    assert data["files"][1]["command"]["verdict"].startswith(("no labels", "none"))
    assert "Real recordings" in (rep / "index.html").read_text()


@pytest.mark.real
def test_the_committed_labels_reproduce_the_readmes_real_rows(real_dir):
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    res = real_results([root / "labels" / "real"], data_dir=real_dir)
    assert len(res["files"]) == 7 and sum(f["n_labelled"] for f in res["files"]) == 735
    o = res["overall"]["orientation"]
    readme = (root / "README.md").read_text()
    num = r"([\d.]+)"
    row = re.search(r"735 labelled windows of 7 DVS128 recordings.*?\| \*\*" + num + r"\*\* / " + num + " / " + num
                    + r" % \(coverage " + num + " / " + num + " / " + num + r" %\)", readme)
    assert row, "the README's real orientation row is missing"
    ms = ("combined", "prst", "pca")
    assert [float(v) for v in row.groups()] == [round(100 * o[m]["accuracy"], 2) for m in ms] + [
        round(100 * o[m]["coverage"], 2) for m in ms]
    g = res["overall"]["grasp"]
    assert f"{100 * g['applicable']:.2f} / {100 * g['exact_set']:.2f} %" in readme
    c = res["overall"]["commands"]
    assert f"{c['right']} right, {c['wrong']} wrong" in readme
