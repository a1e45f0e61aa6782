"""The figures of docs/orientation.md.

Usage::

    python benchmarks/orientation_figures.py [--report REPORT_DIR] [--out docs/figures]

- ``orientation_prst_steps_pen.png``: PRST+NDIST step by step (ROI frame, I_s with the candidate axes, S(θ),
  the chosen mirror matrix) on a window of the real DVS128 pen;
- ``orientation_prst_steps_shape.png``: the same on an analytic can outline (two symmetry axes) at 25°;
- ``real_<recording>.png``: every estimator against the labels of the real recordings (``labels/real``, from
  :func:`dvsgrasp.evaluate.real_results`), and ``real.md``, their table;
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

from dvsgrasp.evaluate import real_results, write_real_report  # noqa: E402
from dvsgrasp.labels import default_real_dir  # noqa: E402
from dvsgrasp.io import read_events  # noqa: E402
from dvsgrasp.orientation import estimate_orientation  # noqa: E402
from dvsgrasp.viz import prst_diagnostics_figure  # noqa: E402
from dvsgrasp.windows import BackgroundActivityFilter, count_windows  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REAL = default_real_dir()


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--report", help="a dvsgrasp evaluate report folder to copy the Table II figures from")
    ap.add_argument("--out", default=str(ROOT / "docs" / "figures"), help="output folder (default docs/figures)")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    pen = REAL / "colleenpamchen_jAER" / "DVS128-2017-03-21-short.aedat"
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
            figures = write_real_report(real_results([ROOT / "labels" / "real"], data_dir=REAL), tmp)
            for name in figures + ["real.md"]:
                shutil.copy(Path(tmp) / name, out / name)

    sys.path.insert(0, str(ROOT / "tests"))
    from _shapes import shape_events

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
