"""``dvsgrasp demo``: the whole job on a small sample, for a newcomer right after install.

It simulates a handful of household objects at known wrist rotations (seconds), adds the real DVS128 pen
recordings when they are found, runs the pipeline on every file with a simulated hand, prints each file's
decision and the hand's commands, and writes a report (``index.html`` + one PNG per file: an event frame
with the estimated axis, the PRST symmetry curve S(θ) with its candidates, and the grasp scores of every
window).
"""

from __future__ import annotations

import html
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from .events import Recording

__all__ = ["DEMO_OBJECTS", "DemoFile", "run_demo", "find_real_recordings"]

#: (class, instance, pose, wrist rotation in degrees) of the simulated sample: a pinch, a power, a
#: pinch-and-tripod object, and two unseen classes (fork, table-tennis bat) the model never trained on.
DEMO_OBJECTS: tuple[tuple[str, int, str, float], ...] = (
    ("pen", 0, "front", 35.0),
    ("can", 1, "front", -20.0),
    ("scissors", 0, "back", 60.0),
    ("fork", 1, "front", -75.0),
    ("table_tennis_bat", 0, "front", 10.0),
)

_REAL_SUBDIR = Path("colleenpamchen_jAER")


def find_real_recordings(real_dir: str | os.PathLike[str] | None = None) -> list[Path]:
    """The real DVS128 pen recordings: in ``real_dir`` (a folder or a file), else in the real-data folder
    (``$DVSGRASP_REAL_DATA`` or ``../shared/data/real`` next to the working directory), if present."""
    from ._defaults import default_real_dir

    candidates = [Path(real_dir)] if real_dir else [default_real_dir()]
    for c in candidates:
        if c.is_file():
            return [c]
        for d in (c / _REAL_SUBDIR, c):
            if d.is_dir():
                found = sorted(d.glob("*.aedat"))
                if found:
                    return found
    return []


@dataclass
class DemoFile:
    """One file of the demo and what the pipeline made of it."""

    path: Path
    label: str
    truth_deg: float | None = None
    truth_grasps: tuple[str, ...] = ()
    windows: list[Any] = field(default_factory=list)
    decision: Any = None
    commands: list[Any] = field(default_factory=list)
    figure: Path | None = None


def _simulate_sample(out: Path, seed: int) -> list[DemoFile]:
    from .grasp import TABLE_I
    from .io import write_events
    from .simulate import simulate_recording

    out.mkdir(parents=True, exist_ok=True)
    files = []
    for name, inst, pose, rot in DEMO_OBJECTS:
        rec = simulate_recording(name, inst, pose, rot, seed=seed, min_events=10_000)
        path = out / f"{name}_{inst}_{pose}_{rot:+.0f}.aedat"
        write_events(path, rec)
        files.append(DemoFile(path, f"{name} (simulated, instance {inst}, {pose})",
                              float(rec.meta["axis_deg"]), tuple(sorted(TABLE_I[name]))))
    return files


def _figure(f: DemoFile, window_events: np.ndarray, sensor_size: tuple[int, int], out: Path) -> Path:
    from matplotlib.figure import Figure

    from .grasp import GRASPS
    from .orientation import estimate_orientation
    from .viz import event_frame_rgb

    res = estimate_orientation(window_events, sensor_size)
    fig = Figure(figsize=(13, 4.2))
    axes = fig.subplots(1, 3)
    ax = axes[0]
    ax.imshow(event_frame_rgb(window_events, sensor_size), origin="lower", interpolation="nearest")
    if res.roi is not None and np.isfinite(res.angle_deg):
        cx, cy = res.roi.centroid
        corners = res.roi.corners() - 0.5  # sensor coordinates to this plot's pixel-centred ones
        half = 0.5 * float(np.max(np.ptp(corners, axis=0))) + 8
        for angle, style, label in ((res.angle_deg, "-", f"estimate {res.angle_deg:+.1f}°"),
                                    (f.truth_deg, "--", None if f.truth_deg is None else f"truth {f.truth_deg:+.1f}°")):
            if angle is None:
                continue
            th = np.radians(angle)
            dx, dy = -np.sin(th) * half, np.cos(th) * half
            ax.plot([cx - dx, cx + dx], [cy - dy, cy + dy], style, color="black" if style == "-" else "green",
                    lw=1.6, label=label)
        ax.plot(corners[:, 0], corners[:, 1], color="0.5", lw=0.8)
        ax.legend(loc="lower left", fontsize=8, framealpha=0.85)
    ax.set_xlim(-0.5, sensor_size[0] - 0.5)
    ax.set_ylim(-0.5, sensor_size[1] - 0.5)
    ax.set_title("one 2000-event window (ON red, OFF blue)\nestimated grasp axis, 98 % ROI box", fontsize=9)
    ax.set_xlabel("x (pixels)")
    ax.set_ylabel("y (pixels, up)")

    ax = axes[1]
    if len(res.symmetry):
        ax.plot(res.axes_deg, res.symmetry, "o-", ms=3, color="0.3", label="S(θ)")
        for k, c in enumerate(res.candidates_deg):
            i = int(np.argmin(np.abs(((res.axes_deg - c) + 90) % 180 - 90)))
            ok = bool(res.edge_ok[k]) if len(res.edge_ok) > k else True
            ax.plot(c, res.symmetry[i], "s", ms=8, mfc="none", mec="tab:orange" if ok else "0.6")
            ax.annotate(f"W_D={res.wd[k]:.1f}", (c, res.symmetry[i]), textcoords="offset points", xytext=(4, 6),
                        fontsize=7)
        ax.axvline(res.angle_deg, color="black", lw=1, label=f"chosen {res.angle_deg:+.1f}°")
        ax.legend(fontsize=8)
    ax.set_xlabel("axis angle θ (degrees from +y, CCW)")
    ax.set_ylabel("symmetry S(θ)")
    ax.set_title("PRST symmetry; squares = candidates (min W_D wins)", fontsize=9)

    ax = axes[2]
    ks = [w.window for w in f.windows if w.scores]
    colors = {"power": "tab:purple", "pinch": "tab:cyan", "tripod": "tab:olive"}
    for g in GRASPS:
        ax.plot(ks, [w.scores[g] for w in f.windows if w.scores], "o-", ms=3, color=colors[g], label=g)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("window")
    ax.set_ylabel("probability the grasp applies")
    d = f.decision
    verdict = (f"command: {d.grasp} at {d.angle_deg:+.1f}°" if d.issued else f"no command: {d.reason}")
    ax.set_title(f"grasp heads per window\n{verdict}", fontsize=9)
    ax.legend(fontsize=8)
    fig.suptitle(f"{f.label} — {f.path.name}", fontsize=11)
    fig.tight_layout()
    path = out / f"{f.path.stem}.png"
    fig.savefig(path, dpi=90)
    return path


def _html(files: Sequence[DemoFile], out: Path) -> Path:
    rows = []
    for f in files:
        d = f.decision
        truth = "" if f.truth_deg is None else f"{f.truth_deg:+.1f}° / {', '.join(f.truth_grasps)}"
        got = f"{d.angle_deg:+.1f}° / {d.grasp}" if d.issued else f"abstained: {html.escape(d.reason)}"
        rows.append(f"<tr><td>{html.escape(f.label)}</td><td>{truth or 'unknown (real recording)'}</td>"
                    f"<td>{got}</td><td>{len(f.windows)}</td></tr>")
    figs = "\n".join(f'<h3>{html.escape(f.label)}</h3><img src="{f.figure.name}" style="max-width:100%">'
                     for f in files if f.figure)
    page = f"""<!doctype html><html><head><meta charset="utf-8"><title>dvsgrasp demo</title>
<style>body{{font-family:sans-serif;max-width:1200px;margin:2em auto}}td,th{{padding:4px 10px;border-bottom:1px solid #ddd}}</style>
</head><body><h1>dvsgrasp demo</h1>
<p>Each file was cut into windows of 2000 events. For every window the pipeline estimated the grasp axis
(the pipeline's default method, degrees from the sensor's +y axis, counter-clockwise positive) and the probability that each grasp
(power, pinch, tripod) applies; the windows of a file were then fused into one hand command, or the pipeline
abstained and says why. Simulated objects come with their ground truth; the real DVS128 pen recordings have none.</p>
<table><tr><th>file</th><th>truth (axis / assigned grasps)</th><th>command</th><th>windows</th></tr>
{''.join(rows)}</table>
{figs}
</body></html>"""
    path = out / "index.html"
    path.write_text(page)
    return path


def run_demo(
    out_dir: str | os.PathLike[str] = "dvsgrasp-demo",
    real: str | os.PathLike[str] | None = None,
    seed: int = 0,
    model: Any = None,
    echo: Callable[[str], None] = print,
) -> tuple[list[DemoFile], Path]:
    """Run the demo; return the files with their decisions and the report's path."""
    from .pipeline import run_file
    from .grasp import load_model
    from .hand import SimulatedHand
    from .io import read_events
    from .pipeline import PipelineConfig
    from .windows import background_activity_filter

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    model = model or load_model()
    echo(f"simulating {len(DEMO_OBJECTS)} objects into {out / 'sample'} ...")
    files = _simulate_sample(out / "sample", seed)
    real_files = find_real_recordings(real)
    files += [DemoFile(p, f"real DVS128 recording {p.name}") for p in real_files]
    if not real_files:
        echo(f"(no real DVS128 recording found at {real}: give a recording or a folder of .aedat files)" if real
             else "(no real DVS128 recording found: pass --real PATH to include one)")
    config = PipelineConfig()
    for f in files:
        hand = SimulatedHand()
        f.decision, _ = run_file(str(f.path), model, config, hand, on_window=f.windows.append)
        f.commands = hand.commands
        truth = "" if f.truth_deg is None else f"  truth: axis {f.truth_deg:+.1f} deg, grasps {'/'.join(f.truth_grasps)}"
        echo(f"{f.label}: {len(f.windows)} windows{truth}")
        d = f.decision
        if d.issued:
            echo(f"  decision after windows {d.windows[0]}-{d.windows[-1]}: angle {d.angle_deg:+.1f} deg, "
                 f"grasp {d.grasp} (confidence {d.confidence:.2f})")
        else:
            echo(f"  no command: {d.reason}")
        for c in f.commands:
            echo(f"  hand <- {c.type}({c.value})  at t={c.t_us / 1e6:.3f} s")
        # the window that completed the decision, as the pipeline saw it (after the noise filter)
        rec: Recording = read_events(f.path)
        keep = background_activity_filter(rec, return_mask=True)
        k = d.windows[-1] if d.windows else min(1, max(len(f.windows) - 1, 0))
        span = slice(k * config.n_events, (k + 1) * config.n_events)
        f.figure = _figure(f, rec.events[span][keep[span]], rec.sensor_size, out)
    report = _html(files, out)
    echo(f"report: {report}")
    return files, report
