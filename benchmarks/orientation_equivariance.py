"""Rotation equivariance and accuracy of every orientation method on the tests' analytic outlines.

Usage::

    python benchmarks/orientation_equivariance.py

Nine shapes (ellipse, rectangle, can, triangle, spoon, two squat boxes, a bat, a cup with a handle) at nine angles
each; every window is turned in software by −60, −30, +30, +60 and +90° about its centroid
(:func:`dvsgrasp.evaluate._real.rotate_events`), and a pair counts when the turned estimate is committed and moved
by the turn within ±10°. Also the share of the 81 windows within ±10° of the truth. docs/orientation.md quotes it.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

from _shapes import shape_events  # noqa: E402

from dvsgrasp.evaluate._real import EQUIVARIANCE_ANGLES, TOLERANCE_DEG, rotate_events  # noqa: E402
from dvsgrasp.orientation import METHODS, angle_error, estimate_orientation  # noqa: E402

SHAPES = ("ellipse", "rectangle", "can", "triangle", "spoon", "box1.2", "box1.5", "bat", "cup")


def main() -> int:
    print(f"{'method':10s} {'equivariance %':>15s} {'within ±10° %':>14s}")
    for m in METHODS:
        moved, right = [], []
        for s in SHAPES:
            for i, a in enumerate(np.arange(-80, 90, 20.0)):
                ev = shape_events(s, a, seed=i)
                r = estimate_orientation(ev, method=m)
                right.append(angle_error(r.angle_deg, a) <= TOLERANCE_DEG)
                for phi in EQUIVARIANCE_ANGLES:
                    rr = estimate_orientation(rotate_events(ev, phi, (128, 128)), method=m)
                    moved.append(bool(rr.reliable and angle_error(rr.angle_deg, r.angle_deg + phi) <= TOLERANCE_DEG))
        print(f"{m:10s} {100 * np.mean(moved):15.1f} {100 * np.mean(right):14.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
