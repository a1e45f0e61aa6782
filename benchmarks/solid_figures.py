"""The figure of docs/simulator.md: objects turned out of the image plane, as flat drawings and as solids.

    python benchmarks/solid_figures.py [--out docs/figures/simulator_solids.png]

For each case (class, tilt, tilt line): row 1 the flat drawing turned orthographically (``tilt_texture``), row 2 the
same tilt drawn as a solid through a pinhole (``solid_texture``: perspective, a slab's side walls, a solid of
revolution's ends and shading), row 3 the second 2000-event window the simulated DVS128 makes of the solid, ON red,
OFF blue, on white, y up. The red line is the image of the grasp axis, the manifest's ``axis_deg``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from dvsgrasp.simulate import render_object, simulate_recording, solid_texture, tilt_texture  # noqa: E402
from dvsgrasp.viz import axis_segment, event_frame_rgb  # noqa: E402

CASES = [("mobile_phone", 40.0, 70.0), ("mobile_phone", 35.0, 90.0), ("remote_controller", 35.0, 0.0),
         ("can", 35.0, 90.0), ("bottle", -30.0, 30.0), ("drinking_glass", 40.0, 80.0)]


def _axis(ax, offset_deg: float, centre: float, half: float) -> None:
    ax.plot(*axis_segment((centre, centre), offset_deg, half), color="red", lw=0.8)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="docs/figures/simulator_solids.png")
    args = ap.parse_args()
    fig, axes = plt.subplots(3, len(CASES), figsize=(2.2 * len(CASES), 6.9))
    for j, (name, tilt, line) in enumerate(CASES):
        flat, flat_off, _ = tilt_texture(render_object(name, 0), tilt, line)
        solid, off, _ = solid_texture(name, 0, "front", 0, tilt, line)
        rec = simulate_recording(name, 0, "front", 0.0, texture=solid)
        n = solid.image.shape[0]
        for i, (tex, o) in enumerate(((flat, flat_off), (solid, off))):
            axes[i, j].imshow(tex.image, origin="lower", cmap="gray", vmin=0.0, vmax=1.0)
            _axis(axes[i, j], o, (n - 1) / 2, n / 2)
        axes[2, j].imshow(event_frame_rgb(rec.events[2000:4000], rec.sensor_size), origin="lower")
        _axis(axes[2, j], off, 63.5, 64)
        axes[0, j].set_title(f"{name.replace('_', ' ')}\ntilt {tilt:+.0f}° about {line:+.0f}°", fontsize=8)
    for i, label in enumerate(("flat, orthographic", "solid, pinhole", "DVS128 events (solid)")):
        axes[i, 0].set_ylabel(label, fontsize=8)
    for a in axes.flat:
        a.set_xticks([])
        a.set_yticks([])
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=80)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
