"""``dvsgrasp info`` and ``dvsgrasp show`` through dvsgrasp.cli.main, good files and bad."""

from __future__ import annotations

import json

import numpy as np
import pytest
from PIL import Image

import dvsgrasp
from dvsgrasp.cli import main
from dvsgrasp.events import make_events

KEYS = {"format", "width", "height", "n_events", "t_first_us", "t_last_us", "x_min", "x_max", "y_min", "y_max", "n_on"}


@pytest.fixture()
def small_file(tmp_path):
    rng = np.random.default_rng(0)
    n = 4500
    ev = make_events(1000 + np.cumsum(rng.integers(0, 20, n)), rng.integers(0, 128, n), rng.integers(0, 128, n),
                     rng.integers(0, 2, n))
    path = tmp_path / "small.aedat"
    dvsgrasp.write_events(path, dvsgrasp.Recording(ev, 128, 128))
    return path, ev


def test_info_json(small_file, capsys):
    path, ev = small_file
    assert main(["info", str(path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert KEYS <= set(info)
    want = dvsgrasp.read_events(path).summary()
    assert {k: info[k] for k in KEYS} == want
    assert info["n_events"] == 4500 and info["t_first_us"] == int(ev["t"][0])


def test_info_text(small_file, capsys):
    path, _ = small_file
    assert main(["info", str(path)]) == 0
    out = capsys.readouterr().out
    assert "aedat2" in out and "128 x 128" in out and "4,500" in out


@pytest.mark.real
def test_info_json_real(real_dir, capsys):
    path = real_dir / "expelliarmus/evt3_sample.raw"
    assert main(["info", str(path), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert (info["format"], info["n_events"], info["n_on"]) == ("evt3", 219596, 115532)
    assert (info["width"], info["height"]) == (1280, 720)


def test_show_png_and_gif(small_file, tmp_path, capsys):
    path, _ = small_file
    out = tmp_path / "w.png"
    assert main(["show", str(path), "--out", str(out), "--window", "1000", "--index", "2"]) == 0
    with Image.open(out) as im:
        assert im.format == "PNG"
    gif = tmp_path / "w.gif"
    assert main(["show", str(path), "--out", str(gif), "--gif", "--frames", "3", "--window", "1000"]) == 0
    with Image.open(gif) as im:
        assert im.n_frames == 3
    # the last, partial window can be shown too
    assert main(["show", str(path), "--out", str(out), "--window", "1000", "--index", "4"]) == 0
    assert "500 events" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv_tail, content",
    [
        (["info"], b"not an event file at all"),
        (["info", "--json"], b"#!AER-DAT2.0\r\n# AEChip: some.unknown.Chip\r\n"),
        (["show", "--out", "OUT", "--index", "99"], None),
    ],
)
def test_bad_input_one_line_exit_1(small_file, tmp_path, capsys, argv_tail, content):
    path, _ = small_file
    if content is not None:
        path = tmp_path / "bad.aedat"
        path.write_bytes(content)
    argv = [argv_tail[0], str(path)] + [str(tmp_path / "o.png") if a == "OUT" else a for a in argv_tail[1:]]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.startswith("dvsgrasp: error: ") and err.count("\n") == 1 and "Traceback" not in err


def test_missing_file(tmp_path, capsys):
    assert main(["info", str(tmp_path / "nope.aedat")]) == 1
    assert "no such file" in capsys.readouterr().err


def test_truncated_file_warns_on_stderr_and_succeeds(small_file, tmp_path, capsys):
    path, _ = small_file
    data = path.read_bytes()
    cut = tmp_path / "cut.aedat"
    cut.write_bytes(data[:-3])
    assert main(["info", str(cut), "--json"]) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["n_events"] == 4499
    assert "warning" in captured.err and "5 byte" in captured.err
