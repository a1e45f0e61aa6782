"""Compare simulated DVS128 recordings with the real recordings (docs/realism.md).

    python benchmarks/realism.py [--real DIR] [--figure docs/figures/realism_frames.png] [--seed 0] [--scenes] [--solids]
        [--slow]

Prints a Markdown table of per-window measures (10th percentile / median / 90th percentile over
2000-event windows; see dvsgrasp.simulate._realism) for every real DVS128 recording (the two pens and the five
BioLab objects), the two DAVIS240C hand recordings, and a sample of simulated recordings (clean; with
``--scenes`` also cluttered scenes; with ``--solids`` solids tilted by up to ±30°; with ``--slow`` recordings of a
slow hand, ``synth --speed-range 0.05 0.3``), and saves a side-by-side figure of real and simulated windows. ``--real``
defaults to ``DVSGRASP_REAL_DATA`` or ``../shared/data/real``.
"""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path

import numpy as np

from dvsgrasp import read_events
from dvsgrasp._defaults import default_real_dir
from dvsgrasp.simulate import (CLASSES, ClutterConfig, MotionConfig, compose_scene, render_object, simulate_recording,
                               solid_texture)
from dvsgrasp.simulate._realism import window_stats

MEASURES = [
    ("rate_hz", "event rate (kev/s)", 1e-3),
    ("duration_ms", "window duration for 2000 events (ms)", 1.0),
    ("noise_fraction", "noise fraction (no neighbour within 10 ms)", 1.0),
    ("on_fraction", "ON fraction", 1.0),
    ("edge_thickness_px", "edge thickness (px, active px / skeleton px)", 1.0),
    ("events_per_pixel", "events per active pixel", 1.0),
]
_HAND = {"columns": "xytp", "y_down": True, "sensor_size": (240, 180)}
#: (path in the real-data folder, short name, read options). The pens' windows longer than MOTION_MS are left out
#: (the pen lay still); the BioLab objects are turned slowly by hand, so every window of theirs counts.
REAL_FILES = [
    ("colleenpamchen_jAER/DVS128-2017-03-21-short.aedat", "pen, short", {"moving_only": True}),
    ("colleenpamchen_jAER/DVS128-2017-03-21T16-00-20-0700-0.aedat", "pen, long", {"moving_only": True}),
    ("biolab_DVS128/Lapiseira_mechanical_pencil.aedat", "pencil", {}),
    ("biolab_DVS128/Tesoura_scissors.aedat", "scissors", {}),
    ("biolab_DVS128/Caneca_mug.aedat", "mug", {}),
    ("biolab_DVS128/Celular_phone.aedat", "phone", {}),
    ("biolab_DVS128/Mouse_computer_mouse.aedat", "mouse", {}),
    ("davis240c_hands/screw_example_events.npy", "DAVIS240C hand, screwdriver", _HAND),
    ("davis240c_hands/pick_example_events.npy", "DAVIS240C hand, pick", _HAND),
]
# windows of DVS128-2017-03-21-short.aedat shown in the figure: the pen in view, at different angles
REAL_WINDOWS = (11, 19, 25, 36, 50, 58)
MOTION_MS = 100.0  # real windows longer than this hold (almost) no motion: the pen was still


def _cat(stats: list[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    return {k: np.concatenate([s[k] for s in stats]) for k in stats[0]}


def _pcts(a: np.ndarray, scale: float) -> str:
    a = a[np.isfinite(a)] * scale
    p10, p50, p90 = np.percentile(a, [10, 50, 90])
    fmt = (lambda v: f"{v:.0f}") if abs(p50) >= 10 else (lambda v: f"{v:.2f}")
    return f"{fmt(p10)} / **{fmt(p50)}** / {fmt(p90)}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--real", default=str(default_real_dir()))
    ap.add_argument("--figure", default=None)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--scenes", action="store_true", help="also a sample of cluttered scenes")
    ap.add_argument("--solids", action="store_true", help="also a sample of solids tilted by up to ±30° (synth --solid)")
    ap.add_argument("--slow", action="store_true", help="also a sample of slow hands (synth --speed-range 0.05 0.3)")
    args = ap.parse_args()

    columns: dict[str, dict[str, np.ndarray]] = {}
    real_recs = []
    for path, short, opts in REAL_FILES:
        opts = dict(opts)
        moving_only = opts.pop("moving_only", False)
        rec = read_events(Path(args.real) / path, **opts)
        real_recs.append(rec)
        st = window_stats(rec)
        if moving_only:
            moving = st["duration_ms"] <= MOTION_MS
            columns[f"real {short} ({moving.sum()}/{len(moving)} moving windows)"] = {k: v[moving] for k, v in st.items()}
        else:
            columns[f"real {short} ({len(st['duration_ms'])} windows)"] = st

    sims, pen_stats, all_stats = [], [], []
    rots = (-60.0, -15.0, 30.0, 75.0)
    for c in CLASSES:
        for inst in range(2):
            for pose in ("front", "back"):
                tex = render_object(c, inst, pose, args.seed)
                for r in rots:
                    rec = simulate_recording(c, inst, pose, r, args.seed, texture=tex)
                    st = window_stats(rec)
                    all_stats.append(st)
                    if c == "pen":
                        pen_stats.append(st)
                    if inst == 0 and pose == "front" and r == 30.0:
                        sims.append((c, rec))
    columns[f"simulated pen ({len(pen_stats)} recordings)"] = _cat(pen_stats)
    columns[f"simulated, all 20 classes ({len(all_stats)} recordings)"] = _cat(all_stats)
    if args.scenes:
        scene_stats = []
        for k, c in enumerate(CLASSES):
            for r in rots:
                rng = np.random.default_rng([args.seed, 11, k, int(r) + 90])
                tex, target, contents = compose_scene(c, 0, "front", args.seed, rng, ClutterConfig())
                m = MotionConfig()
                m = replace(m, scale_range=(m.scale_range[0] * contents["scale"], m.scale_range[1] * contents["scale"]))
                scene_stats.append(window_stats(simulate_recording(c, 0, "front", r, args.seed, motion=m, texture=tex)))
        columns[f"simulated scenes, cluttered ({len(scene_stats)} recordings)"] = _cat(scene_stats)

    if args.solids:
        solid_stats = []
        for k, c in enumerate(CLASSES):
            for r in rots:
                rng = np.random.default_rng([args.seed, 12, k, int(r) + 90])
                tex, _, _ = solid_texture(c, 0, "front", args.seed, float(rng.uniform(-30, 30)), float(rng.uniform(-90, 90)))
                solid_stats.append(window_stats(simulate_recording(c, 0, "front", r, args.seed, texture=tex)))
        columns[f"simulated solids, tilted ±30° ({len(solid_stats)} recordings)"] = _cat(solid_stats)
    if args.slow:
        slow_stats = []
        for k, c in enumerate(CLASSES):
            for r in rots:
                rng = np.random.default_rng([args.seed, 13, k, int(r) + 90])
                m = MotionConfig()
                m = replace(m, speed_px_s=m.speed_px_s * float(np.exp(rng.uniform(np.log(0.05), np.log(0.3)))))
                slow_stats.append(window_stats(simulate_recording(c, 0, "front", r, args.seed, motion=m)))
        # speeds drawn as synth --speed-range 0.05 0.3 draws them (log-uniform), here from a stream of this script's
        columns[f"simulated, slow hand ×0.05–×0.3, log-uniform ({len(slow_stats)} recordings)"] = _cat(slow_stats)
    names = list(columns)
    print("| measure (p10 / **median** / p90 over windows) | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for key, label, scale in MEASURES:
        print(f"| {label} | " + " | ".join(_pcts(columns[n][key], scale) for n in names) + " |")

    if args.figure:
        _figure(args.figure, real_recs, sims)
        print(f"\nwrote {args.figure}")


def _figure(path: str, real_recs, sims) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    from dvsgrasp.viz import event_frame_rgb

    N = 2000
    real_tiles = []
    rec = real_recs[0]  # the short recording: the pen in view at changing angles
    st = window_stats(rec)
    for k in REAL_WINDOWS:
        real_tiles.append((f"real pen, window {k}\n{st['duration_ms'][k]:.0f} ms", rec.events[k * N:(k + 1) * N]))
    pick = {c: r for c, r in sims}
    sim_tiles = []
    for c in ("pen", "marker", "fork", "bottle", "scissors", "mobile_phone"):
        rec = pick[c]
        st = window_stats(rec)
        sim_tiles.append((f"simulated {c.replace('_', ' ')}, window 1\n{st['duration_ms'][1]:.0f} ms", rec.events[N:2 * N]))
    fig, axes = plt.subplots(2, 6, figsize=(13, 5.2))
    for row, tiles in enumerate((real_tiles[:6], sim_tiles)):
        for ax, (title, ev) in zip(axes[row], tiles):
            ax.imshow(event_frame_rgb(ev, (128, 128)), origin="lower", interpolation="nearest")
            ax.set_title(title, fontsize=8)
            ax.set_xticks([0, 64, 127])
            ax.set_yticks([0, 64, 127])
            ax.tick_params(labelsize=6)
    axes[0][0].set_ylabel("real DVS128\n(y px)", fontsize=8)
    axes[1][0].set_ylabel("simulated DVS128\n(y px)", fontsize=8)
    fig.suptitle("2000-event windows: real DVS128 (DVS128-2017-03-21-short.aedat, a pen; top) and the simulator "
                 "(wrist at 30°; bottom). x px right, y px up",
                 fontsize=9)
    fig.legend(handles=[Patch(color="red", label="ON"), Patch(color="blue", label="OFF")], loc="lower center", ncol=2,
               fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.04, 1, 0.95))
    fig.savefig(path, dpi=80)
    plt.close(fig)


if __name__ == "__main__":
    main()
