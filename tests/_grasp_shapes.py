"""Stand-in objects for the grasp tests: outlines of rotated rectangles and ellipses drawn as DVS events.

Each stand-in class is a shape of distinctive proportions (a wide "bottle", a thin "pen", ...), so a
tiny CNN separates them in seconds; nothing here pretends to be the simulator.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dvsgrasp.events import Recording, make_events

# class -> (kind, half-width, half-height) of the upright shape, in sensor pixels
SHAPES = {
    "bottle": ("rect", 14.0, 30.0),
    "mobile_phone": ("rect", 10.0, 20.0),
    "pen": ("rect", 2.0, 34.0),
    "toy_car": ("ellipse", 7.0, 12.0),
    "can": ("ellipse", 16.0, 22.0),
    "spoon": ("ellipse", 5.0, 26.0),
    "table_tennis_bat": ("ellipse", 18.0, 18.0),
    "pan": ("rect", 20.0, 24.0),
}


def outline_points(kind: str, a: float, b: float, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` points (x, y) on the outline of an upright shape centred at the origin."""
    if kind == "ellipse":
        t = rng.uniform(0, 2 * np.pi, n)
        return np.stack([a * np.cos(t), b * np.sin(t)], axis=1)
    per = 4 * (a + b)
    s = rng.uniform(0, per, n)
    x = np.empty(n)
    y = np.empty(n)
    e1, e2, e3 = 2 * a, 2 * a + 2 * b, 4 * a + 2 * b
    m = s < e1
    x[m], y[m] = -a + s[m], -b
    m = (s >= e1) & (s < e2)
    x[m], y[m] = a, -b + (s[m] - e1)
    m = (s >= e2) & (s < e3)
    x[m], y[m] = a - (s[m] - e2), b
    m = s >= e3
    x[m], y[m] = -a, b - (s[m] - e3)
    return np.stack([x, y], axis=1)


def shape_events(
    cls: str, angle_deg: float, n: int = 2000, seed: int = 0, centre=(64.0, 64.0), jitter: float = 0.6, scale: float = 1.0
) -> np.ndarray:
    """One window of ``n`` events on the outline of ``cls``'s shape, its axis rotated by ``angle_deg``."""
    rng = np.random.default_rng(seed)
    kind, a, b = SHAPES[cls]
    pts = outline_points(kind, a * scale, b * scale, n, rng) + rng.normal(0, jitter, (n, 2))
    th = np.deg2rad(angle_deg)
    c, s = np.cos(th), np.sin(th)
    # counter-clockwise by θ: the upright axis (0, 1) goes to (−sin θ, cos θ), as the convention says
    x = pts[:, 0] * c - pts[:, 1] * s + centre[0]
    y = pts[:, 0] * s + pts[:, 1] * c + centre[1]
    x = np.clip(np.rint(x), 0, 127).astype(np.int16)
    y = np.clip(np.rint(y), 0, 127).astype(np.int16)
    t = np.cumsum(rng.integers(1, 20, n)).astype(np.int64)
    return make_events(t, x, y, rng.integers(0, 2, n))


def write_tiny_benchmark(root: Path, classes=("bottle", "pen", "mobile_phone", "spoon"), instances=2, windows=6) -> Path:
    """A benchmark directory in the simulator's layout (AEDAT 2.0 files + manifest.jsonl, written last)."""
    from dvsgrasp.grasp import TABLE_I, UNSEEN_CLASSES
    from dvsgrasp.io import write_events

    root.mkdir(parents=True, exist_ok=True)
    lines = []
    k = 0
    for cls in classes:
        for inst in range(instances):
            for pose in ("front", "back"):
                k += 1
                angle = float(((k * 37) % 160) - 80)
                evs = [shape_events(cls, angle, 2000, seed=1000 * k + w, scale=1.0 + 0.08 * inst) for w in range(windows)]
                t0 = 0
                for e in evs:
                    e["t"] += t0
                    t0 = int(e["t"][-1]) + 1
                ev = np.concatenate(evs)
                name = f"{cls}_{inst}_{pose}.aedat"
                write_events(root / name, Recording(ev, 128, 128))
                lines.append(
                    {
                        "file": name,
                        "class": cls,
                        "instance": inst,
                        "pose": pose,
                        "rotation_deg": angle,
                        "axis_deg": angle,
                        "grasps": sorted(TABLE_I[cls]),
                        "split": "unseen" if cls in UNSEEN_CLASSES else "seen",
                    }
                )
    (root / "manifest.jsonl").write_text("".join(json.dumps(l) + "\n" for l in lines))
    return root
