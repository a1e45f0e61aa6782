"""Stand-in objects for the grasp tests: outlines of rotated rectangles and ellipses drawn as DVS events.

Each stand-in class is a shape of distinctive proportions (a wide "bottle", a thin "pen", ...), so a
tiny CNN separates them in seconds; nothing here pretends to be the simulator.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from dvsgrasp.events import Recording

from _shapes import shape_events as _outline_events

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


def shape_events(
    cls: str, angle_deg: float, n: int = 2000, seed: int = 0, centre=(64.0, 64.0), jitter: float = 0.6, scale: float = 1.0
) -> np.ndarray:
    """One window of ``n`` events on the outline of ``cls``'s stand-in shape, its axis rotated by ``angle_deg``
    (the shared generator of ``_shapes.py``)."""
    kind, a, b = SHAPES[cls]
    return _outline_events(f"{kind}:{a}:{b}", angle_deg, n, seed=seed, centre=centre, jitter=jitter, scale=scale)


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
