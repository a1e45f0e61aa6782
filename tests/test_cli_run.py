"""`dvsgrasp run` / `demo`: the JSON schema, the shipped model end to end, and bad input without tracebacks."""

import json
import socket
from pathlib import Path

import numpy as np
import pytest

from dvsgrasp.cli import main
from dvsgrasp.io import write_events
from dvsgrasp.simulate import simulate_recording

WINDOW_KEYS = {"file", "window", "t_start_us", "t_end_us", "n_events", "angle_deg", "grasp", "scores", "reliable"}


@pytest.fixture(scope="module")
def pen_file(tmp_path_factory):
    rec = simulate_recording("pen", 1, "front", 30.0, seed=5, min_events=12_000)
    path = tmp_path_factory.mktemp("run") / "pen_30.aedat"
    write_events(path, rec)
    return path, float(rec.meta["axis_deg"])


def test_run_json_follows_the_schema_and_finds_the_pen(pen_file, capsys):
    path, truth = pen_file
    assert main(["run", str(path), "--json"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    windows, final = lines[:-1], lines[-1]
    assert len(windows) >= 5
    for k, w in enumerate(windows):
        assert WINDOW_KEYS <= set(w) and w["window"] == k and w["n_events"] == 2000
        assert w["t_start_us"] <= w["t_end_us"]
        if w["reliable"]:
            assert set(w["scores"]) == {"power", "pinch", "tripod"}
            assert all(0.0 <= p <= 1.0 for p in w["scores"].values())
            assert -90 <= w["angle_deg"] < 90
        if w["grasp"] is not None:
            assert w["grasp"] == max(w["scores"], key=w["scores"].get)
    d = final["decision"]
    assert final["file"] == str(path)
    assert d["issued"], d["reason"]
    assert d["grasp"] == "pinch"  # a pen: Table I assigns pinch only
    assert abs((d["angle_deg"] - truth + 90) % 180 - 90) <= 10
    s = final["stats"]
    assert s["received"] == s["used"] + s["dropped_noise"] + s["dropped_invalid"] + s["pending"]


def test_chunking_and_classifier_options(pen_file, capsys):
    path, _ = pen_file
    assert main(["run", str(path), "--json", "--classifier", "knn", "--orientation", "pca", "--window", "1000"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    assert all(w["n_events"] == 1000 for w in lines[:-1])


def test_the_sequential_rule_from_the_command_line_commands_no_later(pen_file, capsys):
    path, _ = pen_file
    finals = []
    for extra in (["--min-evidence", "off"], [], ["--min-evidence", "30"]):
        assert main(["run", str(path), "--json", *extra]) == 0
        finals.append(json.loads(capsys.readouterr().out.splitlines()[-1])["decision"])
    off, default, strict = finals
    assert off["issued"] and default["issued"] and default["grasp"] == off["grasp"]
    # the default is the sequential rule at one window's evidence at p = 0.999: never later than three windows
    assert default["windows"][-1] <= off["windows"][-1] and default["evidence"] >= 6.9
    assert len(default["windows"]) == 2 and "sequential" in default["reason"]  # it fired: two confident windows
    # 30 is more than three saturated windows carry (27.6): the rule never fires before the ordinary one
    assert strict["windows"] == off["windows"]
    with pytest.raises(SystemExit):
        main(["run", str(path), "--min-evidence", "0"])


def test_run_over_files_on_two_processes_prints_what_a_serial_run_prints(pen_file, tmp_path, capsys):
    path, _ = pen_file
    missing = tmp_path / "missing.aedat"
    files = [str(path), str(missing), str(path)]
    outs = []
    for extra in ([], ["--workers", "2"]):
        code = main(["run", *files, "--json", *extra])
        out, err = capsys.readouterr()
        outs.append((code, out, err.count("dvsgrasp: error:")))
    assert outs[0] == outs[1] and outs[0][0] == 1 and outs[0][2] == 1  # the missing file fails alone, in its place
    assert main(["run", str(path), "--workers", "2", "--realtime"]) == 1
    assert "not with --realtime" in capsys.readouterr().err
    # the library call beneath: the workers drive no hand, the caller sends the command
    from dvsgrasp.hand import SimulatedHand
    from dvsgrasp.pipeline import command_hand, run_files

    (r,) = run_files([str(path)], workers=2)
    hand = SimulatedHand()
    command_hand(hand, r.decision)
    assert r.decision.issued and hand.state["grasp"] == r.decision.grasp == "pinch"
    with pytest.raises(ValueError, match="not live sources"):
        list(run_files(["camera"]))


def test_run_sends_the_command_over_udp(pen_file, capsys):
    path, _ = pen_file
    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.bind(("127.0.0.1", 0))
    rx.settimeout(5)
    assert main(["run", str(path), "--udp", f"127.0.0.1:{rx.getsockname()[1]}"]) == 0
    msgs = [json.loads(rx.recv(4096)) for _ in range(2)]
    rx.close()
    assert [m["type"] for m in msgs] == ["rotate_wrist", "set_grasp"]
    assert msgs[1]["grasp"] == "pinch"
    assert "rotate wrist" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["run", "{bad}"], "unknown event format"),
    (["run", "{missing}"], "no such file"),
    (["run", "{pen}", "--udp", "nohost:notaport"], "UDP address"),
    (["run", "{pen}", "--model", "{empty_dir}"], ""),
])
def test_bad_input_is_one_line_and_a_nonzero_exit(args, message, pen_file, tmp_path, capsys):
    bad = tmp_path / "bad.xyz"
    bad.write_bytes(b"\x00\x01garbage" * 10)
    empty = tmp_path / "model"
    empty.mkdir()
    subst = {"{bad}": str(bad), "{missing}": str(tmp_path / "nope.aedat"), "{pen}": str(pen_file[0]),
             "{empty_dir}": str(empty)}
    assert main([subst.get(a, a) for a in args]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dvsgrasp: error:") and message in err[0]


def test_a_file_going_back_in_time_is_refused_with_the_event_named(pen_file, tmp_path, capsys):
    """Files promise sorted events, so a reader refuses one that breaks it; a live stream is different: the
    pipeline drops (and counts) stale events there (tests/test_pipeline_stream.py)."""
    from dvsgrasp.io import read_events

    ev = read_events(pen_file[0]).events.copy()
    ev["t"][3000:3100] -= 50_000
    path = tmp_path / "back.npz"
    np.savez(path, t=ev["t"], x=ev["x"], y=ev["y"], p=ev["p"], width=128, height=128)
    assert main(["run", str(path), "--json"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("dvsgrasp: error:") and "backwards at event 3000" in err and err.count("\n") == 1


@pytest.mark.slow
def test_demo_runs_and_writes_its_report(tmp_path, capsys):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--real", str(tmp_path / "none")]) == 0
    text = capsys.readouterr().out
    assert "report:" in text and (out / "index.html").is_file()
    assert len(list(out.glob("*.png"))) == 5
    assert "hand <- rotate_wrist" in text
    # the README's abridged demo output, up to its real recordings (absent here), is what the demo prints
    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = readme.split("On a fresh install it prints", 1)[1].split("```", 2)[1]
    for line in block.splitlines():
        if line.startswith("real DVS128"):
            break
        if line.strip() and line != "...":
            assert line in text.splitlines(), line


def test_a_file_with_no_events_abstains_cleanly(tmp_path, capsys):
    from dvsgrasp.events import Recording, empty_events

    path = tmp_path / "empty.aedat"
    write_events(path, Recording(empty_events(), 128, 128))
    assert main(["run", str(path), "--json"]) == 0
    final = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert final["decision"]["issued"] is False and final["decision"]["reason"] == "no complete window"
    assert final["stats"]["received"] == 0


def test_live_code_path_and_rearm_from_the_command_line(real_dir, capsys):
    """`dv:FILE` plays an AEDAT 4 recording through dv-processing, the code path of a live camera."""
    pytest.importorskip("dv_processing")
    path = real_dir / "aestream" / "davis.aedat4"
    assert main(["run", f"dv:{path}", "--json", "--rearm", "0.01"]) == 0
    lines = [json.loads(s) for s in capsys.readouterr().out.splitlines()]
    windows = [x for x in lines if "window" in x]
    commands = [x for x in lines if "command" in x]
    assert len(windows) == 117_667 // 2000
    assert lines[-1]["stats"]["received"] == 117_667
    for c in commands:
        assert c["command"]["issued"] and c["command"]["grasp"] in ("power", "pinch", "tripod")


def test_no_camera_is_one_clear_line(capsys):
    pytest.importorskip("dv_processing")
    assert main(["run", "camera:nonexistent-camera"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("dvsgrasp: error:")


def test_an_abstained_window_has_null_scores_in_json(tmp_path, capsys):
    from dvsgrasp.events import Recording, make_events

    # 2000 events in one pixel: no orientation, so no scores
    ev = make_events(np.arange(2000), np.full(2000, 5), np.full(2000, 5), np.ones(2000))
    path = tmp_path / "dot.aedat"
    write_events(path, Recording(ev, 128, 128))
    assert main(["run", str(path), "--json"]) == 0
    window = json.loads(capsys.readouterr().out.splitlines()[0])
    assert window["reliable"] is False and window["grasp"] is None and window["scores"] is None


def test_a_file_whose_name_starts_with_camera_is_read_as_a_file(tmp_path, capsys, monkeypatch):
    from dvsgrasp.events import Recording, make_events

    ev = make_events(np.arange(100), np.arange(100) % 128, np.arange(100) % 128, np.ones(100))
    write_events(tmp_path / "camera_bar.aedat", Recording(ev, 128, 128))
    monkeypatch.chdir(tmp_path)
    assert main(["run", "camera_bar.aedat", "--json"]) == 0
    assert json.loads(capsys.readouterr().out.splitlines()[-1])["stats"]["received"] == 100
