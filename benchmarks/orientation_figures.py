"""The figures of docs/orientation.md.

Usage::

    python benchmarks/orientation_figures.py [--report REPORT_DIR] [--out docs/figures]

- ``orientation_prst_steps_pen.png``: PRST+NDIST step by step (ROI frame, I_s with the candidate axes, S(θ),
  the chosen mirror matrix) on a window of the real DVS128 pen;
- ``orientation_prst_steps_shape.png``: the same on an analytic can outline (two symmetry axes) at 25°;
- ``orientation_real_<recording>_frames.png`` / ``_angles.png``: both estimators on the real recordings
  (from :func:`dvsgrasp.evaluate.real_orientation`);
- with ``--report`` (a folder written by ``dvsgrasp evaluate``): copies of its Table II bar chart and the
  tolerance and window-size curves, as ``orientation_table_ii.png``, ``orientation_tolerance.png``,
  ``orientation_window_size.png``.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

from dvsgrasp.evaluate import real_orientation  # noqa: E402
from dvsgrasp.io import read_events  # noqa: E402
from dvsgrasp.orientation import estimate_orientation  # noqa: E402
from dvsgrasp.viz import prst_diagnostics_figure  # noqa: E402
from dvsgrasp.windows import BackgroundActivityFilter, count_windows  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / ".." / "shared" / "data" / "real" / "colleenpamchen_jAER"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--report", help="a dvsgrasp evaluate report folder to copy the Table II figures from")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"), help="output folder (default docs/figures)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    pen = REAL / "DVS128-2017-03-21-short.aedat"
    if pen.is_file():
        rec = read_events(pen)
        ba = BackgroundActivityFilter(rec.sensor_size)
        for k, w in count_windows(rec, 2000):
            used = ba(w)
            if k == 40:
                res = estimate_orientation(used, rec.sensor_size, noise_filter=None)
                fig = prst_diagnostics_figure(res, f"real DVS128 pen, window {k}: PRST+NDIST {res.angle_deg:+.1f}°")
                fig.savefig(out / "orientation_prst_steps_pen.png", dpi=80)
                break
        with tempfile.TemporaryDirectory() as tmp:
            real_orientation(sorted(REAL.glob("*.aedat")), tmp)
            for png in Path(tmp).glob("*.png"):
                shutil.copy(png, out / f"orientation_real_{png.name}")
            shutil.copy(Path(tmp) / "real_orientation.md", out / "orientation_real.md")

    sys.path.insert(0, str(ROOT / "tests"))
    from test_orientation_shapes import shape_events

    res = estimate_orientation(shape_events("can", 25.0))
    fig = prst_diagnostics_figure(res, f"analytic can outline at +25°: PRST+NDIST {res.angle_deg:+.1f}°")
    fig.savefig(out / "orientation_prst_steps_shape.png", dpi=80)

    if args.report:
        rep = Path(args.report)
        for src, dst in (("table_ii.png", "orientation_table_ii.png"), ("orientation_tolerance.png", "orientation_tolerance.png"),
                         ("orientation_window_size.png", "orientation_window_size.png")):
            if (rep / src).is_file():
                shutil.copy(rep / src, out / dst)
    print(f"figures in {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
