"""The figure of docs/scenes.md: six simulated scenes, each as drawn, as a DVS sees it, and what the selection keeps.

    python benchmarks/scene_figures.py [--out docs/figures/scenes_examples.png]

Row 1: the scene's reflectance (the target at the centre, its grasp axis along +y before the wrist's rotation).
Row 2: the second 2000-event window, ON red, OFF blue, on white, y up. Row 3: the same window after the noise filter,
the events the selection keeps black where they lie on the target (the simulator's truth), orange where not, and
those it drops grey; the title gives the share of the target's events kept and the precision.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dvsgrasp.select import select_object  # noqa: E402
from dvsgrasp.simulate import ClutterConfig, MotionConfig, compose_scene, simulate_recording  # noqa: E402
from dvsgrasp.windows import BackgroundActivityFilter  # noqa: E402

CASES = [("pen", 30.0), ("bottle", -50.0), ("mobile_phone", 70.0), ("fork", 0.0), ("can", 15.0), ("scissors", -80.0)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "figures" / "scenes_examples.png"))
    args = ap.parse_args()
    fig, ax = plt.subplots(3, len(CASES), figsize=(3.0 * len(CASES), 9.2))
    for i, (name, rot) in enumerate(CASES):
        rng = np.random.default_rng([0, 9, i])
        tex, target, contents = compose_scene(name, 0, "front", 0, rng, ClutterConfig(p_hand=0.7))
        m = MotionConfig()
        k = contents["scale"]
        m = replace(m, scale_range=(m.scale_range[0] * k, m.scale_range[1] * k))
        rec = simulate_recording(name, 0, "front", rot, 0, min_events=6000, motion=m, texture=tex, target_mask=target)
        what = ", ".join(x for x in (f"{len(contents['others'])} other object(s)", "a hand" if contents["hand"] else "",
                                      "table edge" if contents["table_edge"] else "") if x)
        h = tex.image.shape[0]
        ax[0, i].imshow(tex.image, origin="lower", cmap="gray", vmin=0, vmax=1, extent=(-h / 2, h / 2, -h / 2, h / 2))
        ax[0, i].set_title(f"{name.replace('_', ' ')}, turned {rot:+.0f}°\n{what}", fontsize=9)
        w = rec.events[2000:4000]
        on = rec.meta["target_events"][2000:4000]
        ax[1, i].scatter(w["x"], w["y"], s=1, c=np.where(w["p"] == 1, "tab:red", "tab:blue"))
        ax[1, i].set_title("events (ON red, OFF blue)", fontsize=9)
        ba = BackgroundActivityFilter(rec.sensor_size)
        ba(rec.events[:2000])
        keep = ba.mask(w)
        used, on = w[keep], on[keep]
        sel = select_object(used, rec.sensor_size)
        colour = np.where(~sel.mask, "lightgrey", np.where(on, "black", "tab:orange"))
        ax[2, i].scatter(used["x"], used["y"], s=1, c=colour)
        kept = (sel.mask & on).sum() / max(on.sum(), 1)
        prec = (sel.mask & on).sum() / max(sel.mask.sum(), 1)
        ax[2, i].set_title(f"selection: {kept:.0%} of the target kept,\nprecision {prec:.0%}"
                           + ("" if sel.found else "; no single object"), fontsize=9)
        for a in ax[1:, i]:
            a.set_xlim(0, 128)
            a.set_ylim(0, 128)
            a.set_aspect("equal")
            a.set_xticks([])
            a.set_yticks([])
        ax[0, i].set_xticks([])
        ax[0, i].set_yticks([])
    fig.suptitle("Simulated cluttered scenes (dvsgrasp synth --scene cluttered): drawn; seen; selected (bottom row: kept "
                 "events on the target black, kept events not on it orange, dropped events grey)", fontsize=10)
    fig.tight_layout()
    fig.savefig(args.out, dpi=70)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
