"""The labelling tool: proposals, corrections, the label file and its SHA-256 check (dvsgrasp.labels)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from dvsgrasp import read_events, write_events
from dvsgrasp.cli import main
from dvsgrasp.events import Recording
from dvsgrasp.labels import (LabelError, apply_corrections, dominant_line_deg, largest_blob, new_labels,
                             parse_corrections, parse_ranges, read_labels, write_labels)
from dvsgrasp.orientation import angle_error
from _shapes import shape_events

ANGLES = [-80.0, -50.0, -20.0, 10.0, 40.0, 70.0]


def turning_recording(path, shape="ellipse", angles=ANGLES):
    """An AEDAT 2.0 file whose window k (2000 events) shows ``shape`` with its grasp axis at ``angles[k]``."""
    parts = []
    for k, a in enumerate(angles):
        ev = shape_events(shape, a, seed=k)
        ev["t"] += 20_000 * k
        parts.append(ev)
    write_events(path, Recording(np.concatenate(parts), 128, 128))
    return path


@pytest.fixture
def rec_path(tmp_path):
    return turning_recording(tmp_path / "bar.aedat")


def test_proposals_follow_an_elongated_object(rec_path):
    labels = new_labels(rec_path, read_events(rec_path), "pen", "a bar")
    assert [w.window for w in labels.windows] == list(range(len(ANGLES)))
    assert labels.grasps == ("pinch",) and labels.class_name == "pen" and labels.object == "a bar"
    for w, a in zip(labels.windows, ANGLES):
        assert w.labelled and w.rule == "blob" and angle_error(w.angle_deg, a) <= 3.0
        assert 20_000 * w.window <= w.t_start_us < 20_000 * (w.window + 1)
        assert set(w.alternatives) == {"blob", "line", "prst", "pca"}


def test_the_straight_edge_estimate_finds_a_rectangles_long_side():
    ev = shape_events("rectangle", 25.0)
    assert angle_error(dominant_line_deg(ev["x"], ev["y"]), 25.0) <= 4.0
    # a vertical line: its normal is along +x, so its direction is 0 deg
    assert dominant_line_deg(np.full(50, 10), np.arange(50)) == pytest.approx(0.0, abs=1.0)


def test_largest_blob_ignores_a_smaller_second_object():
    a = shape_events("ellipse", 0.0, centre=(40.0, 64.0))
    b = shape_events("ellipse", 60.0, n_events=600, centre=(100.0, 64.0), scale=0.4)
    ev = np.concatenate([a, b])
    ev = ev[np.argsort(ev["t"], kind="stable")]
    mask, share = largest_blob(ev, (128, 128))
    assert mask.sum() == 2000 and share == pytest.approx(2000 / 2600)


def test_a_window_of_scattered_noise_is_proposed_rejected(tmp_path):
    rng = np.random.default_rng(1)
    from dvsgrasp.events import make_events

    ev = make_events(np.sort(rng.integers(0, 10**6, 2000)), rng.integers(0, 128, 2000), rng.integers(0, 128, 2000),
                     rng.integers(0, 2, 2000))
    path = tmp_path / "noise.aedat"
    write_events(path, Recording(ev, 128, 128))
    (w,) = new_labels(path, read_events(path), "pen").windows
    assert not w.labelled and w.rule in ("few-events", "no-blob") and w.reason and w.review


def test_parse_ranges_and_corrections():
    assert parse_ranges("3-5,9") == [3, 4, 5, 9]
    ops = parse_corrections("# seen: a bar\nreject 0-1 still, noise only\nset 2 35 by eye\nuse 3 pca\nhand 4-5\n")
    assert ops == [("reject", [0, 1], "still, noise only"), ("set", [2], (35.0, "by eye")), ("use", [3], "pca"),
                   ("hand", [4, 5], None)]
    with pytest.raises(LabelError, match="line 2"):
        parse_corrections("hand 1\nrotate 3 40\n")
    with pytest.raises(LabelError, match="not a window"):
        parse_ranges("3-x")


def test_corrections_are_applied_recorded_and_idempotent(rec_path, tmp_path):
    labels = new_labels(rec_path, read_events(rec_path), "pen")
    text = "reject 0 edge-on\nset 1 -30\nuse 2 pca\nhand 2-3\n"
    fixed = apply_corrections(labels, parse_corrections(text), "fix.txt", text)
    w = {x.window: x for x in fixed.windows}
    assert not w[0].labelled and w[0].reason == "edge-on" and w[0].made_by == "corrected" and w[0].changed_at
    assert w[1].angle_deg == -30.0 and w[1].made_by == "corrected" and w[1].proposed_deg is not None
    assert w[2].angle_deg == pytest.approx(w[2].alternatives["pca"]) and w[2].hand and w[3].hand
    assert w[4].made_by == "proposed" and not w[4].hand and w[4].changed_at is None
    assert [h["action"] for h in fixed.history] == ["proposed", "corrected"]
    assert fixed.history[-1]["rejected"] == 1 and fixed.history[-1]["sha256"]
    # the same corrections again, or other ones, start from the proposals: nothing accumulates
    again = apply_corrections(fixed, parse_corrections(text), "fix.txt", text)
    assert [(x.status, x.angle_deg, x.hand) for x in again.windows] == [(x.status, x.angle_deg, x.hand) for x in fixed.windows]
    undone = apply_corrections(fixed, [], "empty.txt")
    assert [x.angle_deg for x in undone.windows] == [x.proposed_deg for x in labels.windows]
    with pytest.raises(LabelError, match="window 99 does not exist"):
        apply_corrections(labels, parse_corrections("reject 99 gone"))


def test_label_file_round_trips(rec_path, tmp_path):
    labels = new_labels(rec_path, read_events(rec_path), "scissors", "scissors")
    text = "reject 5 out of view\nhand 0\n"
    labels = apply_corrections(labels, parse_corrections(text), "fix.txt", text)
    path = tmp_path / "l.json"
    write_labels(path, labels)
    back = read_labels(path, rec_path)
    assert back.to_json() == json.loads(path.read_text())
    assert [(w.window, w.status, w.angle_deg, w.hand) for w in back.windows] == [
        (w.window, w.status, None if w.angle_deg is None else round(w.angle_deg, 2), w.hand) for w in labels.windows]
    assert back.recording["sha256"] == labels.recording["sha256"] and back.grasps == ("pinch", "tripod")


def test_cli_label_proposes_then_applies_and_refuses_another_recording(rec_path, tmp_path, capsys):
    out = tmp_path / "labels.json"
    sheet = tmp_path / "sheet"
    assert main(["label", str(rec_path), "--class", "pen", "--out", str(out), "--sheet", str(sheet)]) == 0
    assert (sheet / "index.html").is_file() and (sheet / "sheet_00.png").is_file()
    fix = tmp_path / "fix.txt"
    fix.write_text("reject 1-2 still\n")
    assert main(["label", str(rec_path), "--out", str(out), "--corrections", str(fix), "--sheet", str(sheet)]) == 0
    labels = read_labels(out)
    assert [w.window for w in labels.windows if not w.labelled] == [1, 2]
    capsys.readouterr()
    other = turning_recording(tmp_path / "other.aedat", angles=[5.0, 15.0])
    assert main(["label", str(other), "--out", str(out), "--corrections", str(fix)]) == 1
    err = capsys.readouterr().err
    assert "not the recording that was labelled" in err and "SHA-256" in err and err.count("\n") == 1
    # a new label file needs the class it stands for
    assert main(["label", str(rec_path), "--out", str(tmp_path / "new.json")]) == 1
    assert "--class" in capsys.readouterr().err


@pytest.mark.real
def test_the_committed_labels_still_match_their_proposals_and_corrections(real_dir):
    """The corrections files say 'use 12 pca' or 'reject 3-7': they mean what they meant only while the proposals
    are reproduced exactly; and applying them again gives the committed labels."""
    from pathlib import Path

    from dvsgrasp.labels import find_recording, propose_labels

    root = Path(__file__).resolve().parents[1] / "labels" / "real"
    files = sorted(root.glob("*.json"))
    assert len(files) == 7
    for path in files:
        labels = read_labels(path)
        rec = read_events(find_recording(labels, path, real_dir))
        proposed = propose_labels(rec, labels.window_size)
        assert [w.rule for w in proposed] == [w.rule for w in labels.windows], path.name
        for a, b in zip(proposed, labels.windows):
            assert (a.proposed_deg is None) == (b.proposed_deg is None) and (
                a.proposed_deg is None or abs(a.proposed_deg - b.proposed_deg) <= 0.01), (path.name, a.window)
        text = (root / f"{path.stem}.corrections.txt").read_text()
        again = apply_corrections(labels, parse_corrections(text), "again", text)
        assert [(w.status, w.angle_deg, w.hand) for w in again.windows] == [
            (w.status, w.angle_deg, w.hand) for w in labels.windows], path.name


def test_bad_label_and_correction_files_are_one_clear_error(rec_path, tmp_path, capsys):
    not_labels = tmp_path / "list.json"
    not_labels.write_text("[1, 2]")
    assert main(["evaluate", "--real", str(not_labels), "--report", str(tmp_path / "r")]) == 1
    assert "not a dvsgrasp label file" in capsys.readouterr().err
    with pytest.raises(LabelError, match="not an angle"):
        parse_corrections("set 3 nan\n")
    out = tmp_path / "l.json"
    assert main(["label", str(rec_path), "--class", "pen", "--out", str(out), "--sheet", str(tmp_path / "s")]) == 0
    latin = tmp_path / "fix.txt"
    latin.write_bytes("reject 1 caf\xe9\n".encode("latin-1"))
    capsys.readouterr()
    assert main(["label", str(rec_path), "--out", str(out), "--corrections", str(latin)]) == 1
    assert "not a UTF-8 text file" in capsys.readouterr().err
    assert main(["label", str(rec_path), "--out", str(out), "--window", "1000"]) == 1
    assert "windows of 2000 events, not 1000" in capsys.readouterr().err
