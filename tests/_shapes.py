"""Test helpers shared by every test that needs synthetic events: analytic outlines at known angles.

``outline(shape)`` gives points on a shape whose grasp axis is its +y axis; ``shape_events`` samples events on it,
turned counter-clockwise by ``angle_deg`` (the axis goes to (−sin θ, cos θ), as the convention says).
"""

from __future__ import annotations

import numpy as np

from dvsgrasp.events import make_events


def _segment(p0, p1, n):
    t = np.linspace(0.0, 1.0, n, endpoint=False)
    return np.outer(1 - t, p0) + np.outer(t, p1)


def _polygon(vertices, n):
    vertices = np.asarray(vertices, dtype=np.float64)
    closed = np.vstack([vertices, vertices[:1]])
    lengths = np.hypot(*np.diff(closed, axis=0).T)
    counts = np.maximum(2, np.round(n * lengths / lengths.sum()).astype(int))
    return np.vstack([_segment(closed[i], closed[i + 1], counts[i]) for i in range(len(vertices))])


def _arc(cx, cy, rx, ry, a0, a1, n):
    a = np.linspace(a0, a1, n, endpoint=False)
    return np.column_stack([cx + rx * np.cos(a), cy + ry * np.sin(a)])


def outline(shape: str, n: int = 4000) -> np.ndarray:
    """Outline points of a shape whose grasp axis is the object's +y axis, centred near the origin (pixels)."""
    if shape == "ellipse":
        return _arc(0, 0, 9, 28, 0, 2 * np.pi, n)
    if shape == "rectangle":
        return _polygon([(-8, -26), (8, -26), (8, 26), (-8, 26)], n)
    if shape == "can":  # side view: straight sides, elliptic rims; symmetric about both axes, taller than wide
        sides = np.vstack([_segment((-14, -22), (-14, 22), n // 4), _segment((14, -22), (14, 22), n // 4)])
        rims = np.vstack([_arc(0, 22, 14, 5, 0, 2 * np.pi, n // 4), _arc(0, -22, 14, 5, np.pi, 2 * np.pi, n // 4)])
        return np.vstack([sides, rims])
    if shape == "triangle":  # isosceles, apex up: one symmetry axis
        return _polygon([(-13, -22), (13, -22), (0, 30)], n)
    if shape == "spoon":  # a bowl on a thin handle
        bowl = _arc(0, 18, 9, 12, 0, 2 * np.pi, n // 2)
        handle = np.vstack([_segment((-2, -32), (-2, 6), n // 4), _segment((2, -32), (2, 6), n // 4)])
        return np.vstack([bowl, handle])
    if shape == "bat":  # a table-tennis bat: a wide blade on a short handle; the grasp axis runs along the handle
        blade = _arc(0, 6, 24, 17, 0, 2 * np.pi, int(n * 0.9))  # wider than tall, as a bat seen from its edge
        handle = np.vstack([_segment((-3, -24), (-3, -11), n // 20), _segment((3, -24), (3, -11), n // 20)])
        return np.vstack([blade, handle])
    if shape == "tilted_phone":  # a phone turned in depth: a parallelogram, long edges along +y, short ones slanted
        return _polygon([(-13, -30), (13, -22), (13, 30), (-13, 22)], n)
    if shape.startswith("box"):  # "box1.3": a rectangle 1.3 times as long as wide (squat), long axis along +y
        aspect = float(shape[3:])
        return _polygon([(-16, -16 * aspect), (16, -16 * aspect), (16, 16 * aspect), (-16, 16 * aspect)], n)
    if shape.startswith(("rect:", "ellipse:")):  # "rect:A:B", "ellipse:A:B": half-width A, half-height B
        kind, a, b = shape.split(":")
        a, b = float(a), float(b)
        if kind == "ellipse":
            return _arc(0, 0, a, b, 0, 2 * np.pi, n)
        return _polygon([(-a, -b), (a, -b), (a, b), (-a, b)], n)
    if shape == "cup":  # side view of a cup, 1.4 times as tall as wide, its handle on the right: the body's axis is +y
        sides = np.vstack([_segment((-13, -18), (-13, 18), n // 5), _segment((13, -18), (13, 18), n // 5)])
        rims = np.vstack([_arc(0, 18, 13, 4, 0, 2 * np.pi, n // 5), _arc(0, -18, 13, 4, np.pi, 2 * np.pi, n // 10)])
        handle = np.vstack([_arc(13, 2, 9, 11, -np.pi / 2, np.pi / 2, n // 5), _arc(13, 2, 5, 7, -np.pi / 2, np.pi / 2, n // 10)])
        return np.vstack([sides, rims, handle])
    raise ValueError(shape)


def shape_events(shape: str, angle_deg: float, n_events: int = 2000, seed: int = 0, centre=(64.0, 64.0),
                 jitter: float = 0.7, scale: float = 1.0) -> np.ndarray:
    """``n_events`` events on the outline of ``shape`` turned so that its grasp axis lies at ``angle_deg``."""
    rng = np.random.default_rng(seed)
    pts = outline(shape) * scale
    pts = pts[rng.integers(0, len(pts), n_events)] + rng.normal(0.0, jitter, (n_events, 2))
    a = np.radians(angle_deg)
    x = pts[:, 0] * np.cos(a) - pts[:, 1] * np.sin(a) + centre[0]
    y = pts[:, 0] * np.sin(a) + pts[:, 1] * np.cos(a) + centre[1]
    x = np.clip(np.floor(x), 0, 127)
    y = np.clip(np.floor(y), 0, 127)
    t = np.sort(rng.integers(0, 20_000, n_events))
    return make_events(t, x, y, rng.integers(0, 2, n_events))
