"""Event pictures: colours, orientation (row = y, y up), PNG and GIF files."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from dvsgrasp import Recording
from dvsgrasp.errors import FormatError
from dvsgrasp.events import make_events
from dvsgrasp.viz import event_counts, event_frame_rgb, save_gif, save_png


def test_colours_and_rows_are_y():
    ev = make_events([0, 1, 2, 3, 4], [1, 3, 5, 5, 5], [0, 2, 4, 4, 4], [1, 0, 1, 1, 0])
    img = event_frame_rgb(ev, (8, 6))
    assert img.shape == (6, 8, 3) and img.dtype == np.uint8
    assert tuple(img[0, 1]) == (255, 0, 0)  # ON at (x=1, y=0) → row 0 (bottom, with origin="lower")
    assert tuple(img[2, 3]) == (0, 0, 255)  # OFF
    assert tuple(img[4, 5]) == (170, 0, 85)  # 2 ON + 1 OFF: two thirds red
    assert tuple(img[5, 7]) == (255, 255, 255)  # untouched pixel stays white
    assert (img == 255).all(axis=2).sum() == 8 * 6 - 3


def test_counts_ignore_outside_and_need_size():
    ev = make_events([0, 1], [0, 50], [0, 0], [1, 0])
    on, off = event_counts(ev, (4, 4))
    assert on.sum() == 1 and off.sum() == 0
    with pytest.raises(FormatError):
        event_frame_rgb(ev)
    rec = Recording(ev[:1], 4, 4)
    assert event_frame_rgb(rec).shape == (4, 4, 3)


def test_png_and_gif(tmp_path):
    rng = np.random.default_rng(1)
    ev = make_events(np.arange(500), rng.integers(0, 40, 500), rng.integers(0, 30, 500), rng.integers(0, 2, 500))
    rec = Recording(ev, 40, 30)
    png = tmp_path / "f.png"
    save_png(png, rec, title="a test frame")
    with Image.open(png) as im:
        assert im.format == "PNG" and im.size[0] > 100
    gif = tmp_path / "a.gif"
    save_gif(gif, [event_frame_rgb(rec.with_events(ev[i : i + 100])) for i in range(0, 500, 100)],
             titles=[f"window {i}" for i in range(5)])
    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames == 5
    with pytest.raises(FormatError):
        save_gif(tmp_path / "b.gif", [])


def test_figures_leave_the_callers_matplotlib_alone(tmp_path):
    # library functions build Figure objects: they neither switch the backend nor import pyplot (whose global
    # registry keeps every figure alive until it is closed)
    import subprocess
    import sys

    code = f"""
import sys, matplotlib
matplotlib.use("svg")
import numpy as np
from dvsgrasp.viz import event_frame_rgb, render_figure, prst_diagnostics_figure, save_png
from dvsgrasp.evaluate._orientation import _line_chart
from dvsgrasp.orientation import estimate_orientation
from dvsgrasp.events import make_events
rng = np.random.default_rng(0)
ev = make_events(np.arange(500), rng.integers(40, 80, 500), rng.integers(30, 90, 500), rng.integers(0, 2, 500))
save_png(r"{tmp_path / 'a.png'}", ev, sensor_size=(128, 128))
render_figure(event_frame_rgb(ev, (128, 128))).savefig(r"{tmp_path / 'b.png'}")
prst_diagnostics_figure(estimate_orientation(ev)).savefig(r"{tmp_path / 'c.png'}")
from pathlib import Path
_line_chart(Path(r"{tmp_path / 'd.png'}"), [1, 2], {{"combined": [0.5, 0.6]}}, "x", "t")
assert matplotlib.get_backend() == "svg", matplotlib.get_backend()
assert "matplotlib.pyplot" not in sys.modules
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert all((tmp_path / f"{c}.png").stat().st_size > 1000 for c in "abcd")
