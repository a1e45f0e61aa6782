"""The 20 household object classes of the paper's Table I, drawn as parametric 2-D objects.

Each class is a function that paints one *instance* (its proportions, sizes, grey levels and details
drawn from an instance random generator) in one *pose* (``"front"`` or ``"back"``: the two sides of
the object, which differ as the real sides do — a phone's screen against its camera, a pan's inside
against its base, a bat's red rubber against its black one, a comb's teeth on the other side when
turned over) onto a canvas of reflectances, white background = 1.0.

Convention
----------
Object coordinates are sensor pixels at the nominal viewing distance, x right, y up, origin at the
centre of the object's extent. Every object is drawn with its **grasp axis along +y** — the
symmetry axis along which the grasp is smallest (the paper's definition; for an elongated object its
long axis: the hand closes across the small dimension). The per-class definitions are tabulated in
``docs/simulator.md`` and in :data:`AXIS_DEFINITION`. Images are ``img[row, col]`` with row = y
increasing upwards, like event frames.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
from scipy import ndimage

from ..taxonomy import CLASSES as _TABLE_I_CLASSES, TABLE_I, UNSEEN_CLASSES as _UNSEEN

__all__ = [
    "CLASSES",
    "GRASPS_BY_CLASS",
    "UNSEEN_CLASSES",
    "AXIS_DEFINITION",
    "POSES",
    "ObjectTexture",
    "render_object",
    "tilt_texture",
    "solid_texture",
    "SLAB_THICKNESS",
    "REVOLVED",
    "DEFAULT_FOCAL_PX",
]

#: The 20 classes, in Table I order (snake_case names used everywhere: manifest, CLI, docs).
CLASSES: tuple[str, ...] = _TABLE_I_CLASSES
#: Class → sorted tuple of the grasps Table I assigns to it (the taxonomy lives in ``dvsgrasp.grasp``).
GRASPS_BY_CLASS: dict[str, tuple[str, ...]] = {c: tuple(sorted(g)) for c, g in TABLE_I.items()}
#: The classes held out of grasp training (the paper's unseen split).
UNSEEN_CLASSES: frozenset[str] = frozenset(_UNSEEN)
POSES: tuple[str, ...] = ("front", "back")

#: How the ground-truth grasp axis is defined for each class (drawn along +y).
AXIS_DEFINITION: dict[str, str] = {
    "bottle": "bottle's axis of revolution, base to cap (the long axis)",
    "can": "can's axis of revolution (taller than wide: the long axis of its side view)",
    "container_tube": "tube's long axis, crimped end to cap",
    "drinking_glass": "glass's axis of revolution (the mirror axis of its tapered side view; taller than wide)",
    "jar": "jar's axis of revolution, base to lid (taller than wide)",
    "wallet": "long side of the (folded) wallet; the hand closes across its short side",
    "pan": "the pan's mirror axis: through the handle and the centre of the pan",
    "remote_controller": "long axis of the remote",
    "umbrella": "long axis of the folded umbrella, handle to tip",
    "mobile_phone": "long axis of the phone",
    "computer_mouse": "long (front-back) axis of the mouse, its mirror axis",
    "scissors": "long axis of the closed scissors, finger loops to tip, through the pivot",
    "comb": "long axis of the comb (along its spine)",
    "fork": "long axis of the fork, handle to tines",
    "spoon": "long axis of the spoon, handle to bowl",
    "marker": "long axis of the marker",
    "thumb_drive": "long axis of the thumb drive, key ring to connector",
    "pen": "long axis of the pen",
    "toy_car": "long (front-back) axis of the car, its mirror axis",
    "table_tennis_bat": "the bat's mirror axis: through the handle and the centre of the blade",
}

_HALF = 60.0  # canvas half-size (sensor px): objects up to ~115 px long

#: How thick the flat classes are, as a share of their width (the smaller side of their extent): the depth of the
#: slab :func:`solid_texture` extrudes (a phone 8 mm thick and 75 mm wide: 0.11; a remote 25 of 50 mm: 0.45).
#: The revolved classes (:data:`REVOLVED`) are solids of revolution instead; the rounded ones (umbrella, mouse,
#: toy car, pan) get the perspective alone.
SLAB_THICKNESS: dict[str, float] = {
    "mobile_phone": 0.11, "wallet": 0.15, "remote_controller": 0.45, "thumb_drive": 0.45, "container_tube": 0.35,
    "comb": 0.10, "fork": 0.05, "spoon": 0.08, "scissors": 0.08, "table_tennis_bat": 0.06,
}
#: The classes drawn as solids of revolution about their grasp axis by :func:`solid_texture` (their drawing is the
#: side view; the radius at each height is the drawing's half-width there).
REVOLVED: frozenset[str] = frozenset({"bottle", "can", "drinking_glass", "jar", "pen", "marker"})
#: The focal length in pixels of a DVS128 (40 µm pixels) behind a 4.5 mm lens. In object coordinates (sensor px at
#: the viewing distance) the camera stands this far from the object, whatever the distance: the perspective of
#: a tilted object depends on it alone.
DEFAULT_FOCAL_PX = 112.5


class _Canvas:
    """A supersampled reflectance canvas with a few vectorised shape primitives (object coordinates)."""

    def __init__(self, oversample: int, half: float = _HALF) -> None:
        self.os = oversample
        n = int(round(2 * half * oversample))
        c = (np.arange(n) + 0.5) / oversample - half
        self.x = c[None, :]
        self.y = c[:, None]
        self.img = np.ones((n, n), dtype=np.float32)

    def paint(self, mask: np.ndarray, value: float) -> None:
        self.img[np.broadcast_to(mask, self.img.shape)] = value

    # shapes return boolean masks on the canvas grid
    def _local(self, cx: float, cy: float, angle_deg: float) -> tuple[np.ndarray, np.ndarray]:
        dx, dy = self.x - cx, self.y - cy
        if angle_deg == 0:
            return np.broadcast_to(dx, self.img.shape), np.broadcast_to(dy, self.img.shape)
        a = np.deg2rad(angle_deg)
        return dx * np.cos(a) + dy * np.sin(a), -dx * np.sin(a) + dy * np.cos(a)

    def rect(self, cx: float, cy: float, w: float, h: float, r: float = 0.0, angle: float = 0.0) -> np.ndarray:
        """Rounded rectangle of width w (x) and height h (y), corner radius r."""
        u, v = self._local(cx, cy, angle)
        r = min(r, w / 2, h / 2)
        qx = np.abs(u) - (w / 2 - r)
        qy = np.abs(v) - (h / 2 - r)
        outside = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0))
        return outside + np.minimum(np.maximum(qx, qy), 0) <= r

    def ellipse(self, cx: float, cy: float, a: float, b: float, angle: float = 0.0) -> np.ndarray:
        """Ellipse with semi-axes a (x) and b (y)."""
        u, v = self._local(cx, cy, angle)
        return (u / a) ** 2 + (v / b) ** 2 <= 1.0

    def ring(self, cx: float, cy: float, a: float, b: float, width: float) -> np.ndarray:
        return self.ellipse(cx, cy, a, b) & ~self.ellipse(cx, cy, max(a - width, 1e-3), max(b - width, 1e-3))

    def polygon(self, pts: list[tuple[float, float]]) -> np.ndarray:
        """Even-odd fill of a closed polygon."""
        inside = np.zeros(self.img.shape, dtype=bool)
        n = len(pts)
        for i in range(n):
            (x0, y0), (x1, y1) = pts[i], pts[(i + 1) % n]
            if y0 == y1:
                continue
            crosses = (self.y > min(y0, y1)) & (self.y <= max(y0, y1))
            xc = x0 + (self.y - y0) * (x1 - x0) / (y1 - y0)
            inside ^= crosses & (self.x < xc)
        return inside

    def segment(self, p0: tuple[float, float], p1: tuple[float, float], width: float) -> np.ndarray:
        """Capsule (thick line with round ends) from p0 to p1."""
        (x0, y0), (x1, y1) = p0, p1
        dx, dy = x1 - x0, y1 - y0
        ll = dx * dx + dy * dy
        t = np.clip(((self.x - x0) * dx + (self.y - y0) * dy) / ll, 0, 1) if ll > 0 else 0.0
        return np.hypot(self.x - (x0 + t * dx), self.y - (y0 + t * dy)) <= width / 2

    def box(self, x0: float, x1: float, y0: float, y1: float) -> np.ndarray:
        """Axis-aligned box [x0, x1] × [y0, y1]."""
        return (self.x >= x0) & (self.x <= x1) & (self.y >= y0) & (self.y <= y1)

    def text(self, rng: np.random.Generator, x0: float, x1: float, y0: float, y1: float, value: float,
             line: float = 1.6, gap: float = 1.4) -> None:
        """Rows of printed 'words' (dashes of random length) inside a box, as a label's print."""
        y = y1 - line
        while y >= y0:
            x = x0
            while x < x1:
                w = rng.uniform(1.5, 6.0)
                self.paint(self.box(x, min(x + w, x1), y, y + line), value)
                x += w + rng.uniform(1.0, 2.0)
            y -= line + gap

    def stripes(self, x0: float, x1: float, y0: float, y1: float, pitch: float, duty: float, value: float,
                vertical: bool = True) -> None:
        """Periodic stripes (barcode, ridges, teeth) inside a box."""
        coord = self.x - x0 if vertical else self.y - y0
        self.paint(self.box(x0, x1, y0, y1) & (np.mod(coord, pitch) < duty * pitch), value)


def _contrast(rng: np.random.Generator, ref: float, lo: float = 0.05, hi: float = 0.85, min_diff: float = 0.18) -> float:
    """A grey level in [lo, hi] that differs from ``ref`` by at least ``min_diff`` (a visible marking)."""
    for _ in range(50):
        v = rng.uniform(lo, hi)
        if abs(v - ref) >= min_diff:
            return float(v)
    return float(lo if ref > (lo + hi) / 2 else hi)


# --------------------------------------------------------------------------------------------------
# The classes. Each draws its instance parameters from `g` (same for both poses), then paints the pose;
# `m` draws the pose's print (text, barcodes). Returns nothing; mirrors are applied by the caller.
# --------------------------------------------------------------------------------------------------


def _bottle(cv: _Canvas, g: np.random.Generator, m: np.random.Generator, back: bool) -> None:
    L, W = g.uniform(78, 96), g.uniform(24, 32)
    neck_w, cap_h = g.uniform(0.3, 0.42) * W, g.uniform(6, 9)
    neck_len, shoulder = g.uniform(0.12, 0.2) * L, g.uniform(0.08, 0.16) * L
    body, cap = g.uniform(0.4, 0.8), g.uniform(0.05, 0.5)
    label = _contrast(g, body)
    y0, y1 = -L / 2, L / 2
    ys = y1 - cap_h - neck_len - shoulder
    cv.paint(cv.rect(0, (y0 + ys) / 2 + 1, W, ys - y0 + 2, r=g.uniform(2, 5)), body)
    cv.paint(cv.polygon([(-W / 2, ys), (W / 2, ys), (neck_w / 2, ys + shoulder), (-neck_w / 2, ys + shoulder)]), body)
    cv.paint(cv.box(-neck_w / 2, neck_w / 2, ys + shoulder - 0.5, y1 - cap_h), body)
    cv.paint(cv.rect(0, y1 - cap_h / 2, neck_w * 1.2, cap_h, r=1), cap)
    cv.stripes(-neck_w * 0.6, neck_w * 0.6, y1 - cap_h, y1, 1.5, 0.4, _contrast(g, cap, min_diff=0.1), vertical=True)
    lb0, lb1 = y0 + 0.2 * L, y0 + 0.2 * L + g.uniform(0.25, 0.38) * L
    cv.paint(cv.box(-W / 2, W / 2, lb0, lb1), label)
    ink = _contrast(m, label)
    if not back:
        cv.paint(cv.ellipse(0, (lb0 + lb1) / 2, W * 0.3, (lb1 - lb0) * 0.3), ink)
    else:
        cv.stripes(-W * 0.3, W * 0.05, lb0 + 2, lb0 + (lb1 - lb0) * 0.45, 1.3, 0.5, ink)
        cv.text(m, -W * 0.4, W * 0.4, lb0 + (lb1 - lb0) * 0.55, lb1 - 2, ink)
    cv.stripes(-W / 2, W / 2, y0 + 2, y0 + 6, 2.0, 0.35, _contrast(g, body, min_diff=0.1), vertical=False)


def _can(cv: _Canvas, g, m, back) -> None:
    W = g.uniform(32, 42)
    L = W * g.uniform(1.35, 1.95)
    body, rim = g.uniform(0.1, 0.8), g.uniform(0.55, 0.75)
    cv.paint(cv.rect(0, 0, W, L, r=2), body)
    rh = g.uniform(2.5, 4.0)
    cv.paint(cv.rect(0, L / 2 - rh / 2, W * 0.96, rh, r=1), rim)
    cv.paint(cv.rect(0, -L / 2 + rh / 2, W * 0.96, rh, r=1), rim)
    ink = _contrast(m, body)
    if not back:
        cv.paint(cv.rect(0, g.uniform(-0.1, 0.1) * L, W * 0.75, L * 0.32, r=W * 0.15), ink)
        cv.paint(cv.ellipse(0, 0.1 * L, W * 0.15, L * 0.07), body)
    else:
        cv.text(m, -W * 0.4, W * 0.1, -L * 0.3, L * 0.3, ink)
        cv.paint(cv.box(W * 0.15, W * 0.42, -L * 0.3, -L * 0.05), ink)


def _container_tube(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(80, 94)
    squeeze = g.random() < 0.6  # a squeeze tube (toothpaste) or a rigid cylinder with a lid
    body = g.uniform(0.45, 0.85)
    cap = _contrast(g, body, lo=0.05, hi=0.7)
    ink = _contrast(m, body)
    if squeeze:
        Wt = g.uniform(24, 32)
        Wc = Wt * g.uniform(0.38, 0.5)
        cap_h = g.uniform(7, 10)
        yb = -L / 2 + cap_h
        cv.paint(cv.polygon([(-Wt / 2, L / 2), (Wt / 2, L / 2), (Wc * 0.75, yb + 6), (Wc / 2, yb), (-Wc / 2, yb), (-Wc * 0.75, yb + 6)]), body)
        cv.stripes(-Wt / 2, Wt / 2, L / 2 - 5, L / 2, 1.2, 0.4, _contrast(g, body, min_diff=0.12), vertical=False)
        cv.paint(cv.rect(0, -L / 2 + cap_h / 2, Wc * 1.05, cap_h, r=1.5), cap)
        if not back:
            cv.paint(cv.polygon([(-Wt * 0.4, L * 0.2), (Wt * 0.4, L * 0.05), (Wt * 0.35, -L * 0.05), (-Wt * 0.35, L * 0.1)]), ink)
        else:
            cv.text(m, -Wt * 0.3, Wt * 0.3, -L * 0.2, L * 0.25, ink)
    else:
        W = g.uniform(22, 28)
        lid = g.uniform(6, 9)
        cv.paint(cv.rect(0, -lid / 2, W, L - lid, r=1.5), body)
        cv.paint(cv.rect(0, L / 2 - lid / 2, W * 1.06, lid, r=2), cap)
        cv.paint(cv.rect(0, -L / 2 + 1.5, W, 3, r=1), _contrast(g, body, min_diff=0.12))
        if not back:
            cv.paint(cv.ellipse(0, L * 0.05, W * 0.38, L * 0.14), ink)
        else:
            cv.text(m, -W * 0.38, W * 0.38, -L * 0.3, L * 0.2, ink)


def _drinking_glass(cv: _Canvas, g, m, back) -> None:
    H = g.uniform(56, 74)
    Wt = min(g.uniform(36, 46), H / 1.3)
    Wb = Wt * g.uniform(0.68, 0.88)
    inner, wall = g.uniform(0.8, 0.92), g.uniform(0.35, 0.6)
    base_h = g.uniform(4, 8)
    outer = [(-Wb / 2, -H / 2), (Wb / 2, -H / 2), (Wt / 2, H / 2), (-Wt / 2, H / 2)]
    cv.paint(cv.polygon(outer), wall)
    t = g.uniform(1.6, 2.4)
    cv.paint(cv.polygon([(-Wb / 2 + t, -H / 2 + base_h), (Wb / 2 - t, -H / 2 + base_h), (Wt / 2 - t, H / 2 - t * 0.6), (-Wt / 2 + t, H / 2 - t * 0.6)]), inner)
    # a highlight streak down one side, on the other side when seen from the back
    s = -1 if back else 1
    cv.paint(cv.polygon([(s * Wb * 0.2, -H / 2 + base_h + 3), (s * Wb * 0.28, -H / 2 + base_h + 3), (s * Wt * 0.32, H / 2 - 5), (s * Wt * 0.24, H / 2 - 5)]), 0.98)
    if g.random() < 0.5:  # a printed band; seen through the glass from the back it is fainter
        band = g.uniform(0.3, 0.55)
        yb = g.uniform(-0.1, 0.15) * H
        cv.stripes(-Wt / 2, Wt / 2, yb, yb + 4, 3.0, 0.5, band if not back else (band + inner) / 2, vertical=True)
        cv.paint(cv.polygon(outer) & ~cv.polygon([(-Wb / 2 + t, -H / 2), (Wb / 2 - t, -H / 2), (Wt / 2 - t, H / 2), (-Wt / 2 + t, H / 2)]), wall)


def _jar(cv: _Canvas, g, m, back) -> None:
    W = g.uniform(42, 52)
    H = W * g.uniform(1.22, 1.45)
    lid_h = g.uniform(0.14, 0.2) * H
    body, lid = g.uniform(0.25, 0.8), g.uniform(0.05, 0.5)
    cv.paint(cv.rect(0, -lid_h / 2, W, H - lid_h, r=g.uniform(3, 7)), body)
    cv.paint(cv.rect(0, H / 2 - lid_h * 1.1, W * 0.82, lid_h * 0.4, r=1), body)
    cv.paint(cv.rect(0, H / 2 - lid_h / 2, W * g.uniform(0.86, 1.0), lid_h, r=1.5), lid)
    cv.stripes(-W * 0.45, W * 0.45, H / 2 - lid_h, H / 2, 2.0, 0.35, _contrast(g, lid, min_diff=0.12))
    label = _contrast(g, body)
    ly0, ly1 = -H / 2 + 0.15 * H, -H / 2 + 0.15 * H + g.uniform(0.32, 0.45) * H
    cv.paint(cv.box(-W / 2 + 1, W / 2 - 1, ly0, ly1), label)
    ink = _contrast(m, label)
    if not back:
        cv.paint(cv.ellipse(0, (ly0 + ly1) / 2, W * 0.3, (ly1 - ly0) * 0.32), ink)
        cv.paint(cv.ellipse(0, (ly0 + ly1) / 2, W * 0.22, (ly1 - ly0) * 0.22), label)
    else:
        cv.text(m, -W * 0.4, W * 0.4, ly0 + 2, ly1 - 2, ink)


def _wallet(cv: _Canvas, g, m, back) -> None:
    L, W = g.uniform(68, 84), g.uniform(42, 54)
    W = min(W, L / 1.3)
    leather = g.uniform(0.06, 0.5)
    cv.paint(cv.rect(0, 0, W, L, r=g.uniform(2, 6)), leather)
    stitch = _contrast(g, leather, min_diff=0.25)
    inset = g.uniform(2.5, 3.5)
    edge = cv.rect(0, 0, W - 2 * inset, L - 2 * inset, r=3) & ~cv.rect(0, 0, W - 2 * inset - 1.0, L - 2 * inset - 1.0, r=3)
    dashes = (np.mod(cv.x + cv.y, 3.0) < 1.8)
    cv.paint(edge & dashes, stitch)
    if not back:
        cv.paint(cv.box(-W / 2 + inset, W / 2 - inset, L * 0.1, L * 0.1 + 1.0), _contrast(m, leather, min_diff=0.12))
        cv.paint(cv.rect(0, -L * 0.25, W * 0.3, L * 0.08, r=1), _contrast(m, leather, min_diff=0.15))
    else:
        flap = L * g.uniform(0.25, 0.4)
        cv.paint(cv.box(-W / 2 + inset, W / 2 - inset, L / 2 - flap, L / 2 - flap + 1.2), _contrast(m, leather, min_diff=0.15))
        cv.paint(cv.ellipse(0, L / 2 - flap - 5, 3, 3), _contrast(m, leather, lo=0.5, min_diff=0.25))


def _pan(cv: _Canvas, g, m, back) -> None:
    D = g.uniform(54, 66)
    Lh, Wh = g.uniform(32, 44), g.uniform(7, 10)
    total = D + Lh
    cy = total / 2 - D / 2  # the pan at the top, the handle below
    body, handle = g.uniform(0.08, 0.35), g.uniform(0.05, 0.5)
    cv.paint(cv.rect(0, cy - D / 2 - Lh / 2 + 2, Wh, Lh + 4, r=Wh / 2), handle)
    cv.paint(cv.ellipse(0, -total / 2 + 5, Wh * 0.2, Wh * 0.2), 1.0)  # the hanging hole
    cv.paint(cv.ellipse(0, cy, D / 2, D / 2), body)
    rim = _contrast(g, body, lo=0.4, min_diff=0.25)
    cv.paint(cv.ring(0, cy, D / 2, D / 2, g.uniform(1.5, 2.5)), rim)
    if not back:
        inner = _contrast(g, body, min_diff=0.1, hi=0.5)
        cv.paint(cv.ellipse(0, cy, D * 0.38, D * 0.38), inner)
        cv.paint(cv.ellipse(-Wh * 0.25, cy - D / 2 + 3, 1.2, 1.2) | cv.ellipse(Wh * 0.25, cy - D / 2 + 3, 1.2, 1.2), rim)
    else:
        plate = _contrast(m, body, lo=0.4, min_diff=0.25)
        for r in (0.36, 0.28, 0.2):
            cv.paint(cv.ring(0, cy, D * r, D * r, 1.2), plate)
        cv.text(m, -D * 0.1, D * 0.1, cy - 3, cy + 3, plate)


def _remote_controller(cv: _Canvas, g, m, back) -> None:
    L, W = g.uniform(74, 92), g.uniform(17, 24)
    body = g.uniform(0.05, 0.35)
    cv.paint(cv.rect(0, 0, W, L, r=W * g.uniform(0.2, 0.45)), body)
    if not back:
        key = _contrast(g, body, lo=0.35, min_diff=0.25)
        cv.paint(cv.ellipse(-W * 0.25, L / 2 - 6, 2.2, 2.2), _contrast(m, body, lo=0.3, min_diff=0.3))
        cv.paint(cv.ring(0, L * 0.18, W * 0.3, W * 0.3, 2.0), key)
        rows, pitch = int(g.integers(4, 7)), g.uniform(4.5, 6.0)
        ys = -L * 0.05 - pitch * np.arange(rows)
        for yy in ys:
            for xx in (-W * 0.28, 0.0, W * 0.28):
                cv.paint(cv.rect(xx, yy, W * 0.18, 2.6, r=1.0), key)
    else:
        line = _contrast(m, body, lo=0.2, min_diff=0.12)
        cv.paint(cv.rect(0, -L * 0.25, W * 0.7, L * 0.35, r=2) & ~cv.rect(0, -L * 0.25, W * 0.7 - 1.6, L * 0.35 - 1.6, r=2), line)
        cv.stripes(-W * 0.3, W * 0.3, L * 0.25, L * 0.35, 2.0, 0.4, line, vertical=False)


def _umbrella(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(86, 100)
    hook = g.random() < 0.6
    h_len = g.uniform(14, 20)
    Wc = g.uniform(13, 18)
    canopy, handle = g.uniform(0.05, 0.5), g.uniform(0.05, 0.6)
    y0 = -L / 2 + h_len
    tip = L / 2
    cv.paint(cv.polygon([(-Wc / 2, y0 + 4), (-Wc * 0.35, y0), (Wc * 0.35, y0), (Wc / 2, y0 + 4), (2.0, tip - 6), (-2.0, tip - 6)]), canopy)
    cv.paint(cv.box(-0.9, 0.9, tip - 7, tip), 0.55)  # the ferrule
    if hook:
        r = g.uniform(5, 7)
        cv.paint(cv.box(-2, 2, y0 - h_len + r, y0 + 1), handle)
        arc = cv.ring(-r, y0 - h_len + r, r + 2, r + 2, 4) & (cv.y <= y0 - h_len + r)
        cv.paint(arc, handle)
    else:
        cv.paint(cv.rect(0, y0 - h_len / 2, 6, h_len, r=2.5), handle)
    fold = _contrast(g, canopy, min_diff=0.12)
    for f in (-0.2, 0.15):
        cv.paint(cv.segment((f * Wc, y0 + 3), (f * 1.5, tip - 8), 0.8), fold)
    if not back:
        strap = _contrast(m, canopy, min_diff=0.2)
        ys = y0 + g.uniform(0.35, 0.55) * (tip - y0)
        cv.paint(cv.box(-Wc * 0.4, Wc * 0.4, ys, ys + 3), strap)
        cv.paint(cv.ellipse(Wc * 0.2, ys + 1.5, 1.6, 1.6), _contrast(m, strap, min_diff=0.2))


def _mobile_phone(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(62, 76)
    W = L * g.uniform(0.45, 0.53)
    body = g.uniform(0.05, 0.55)
    cv.paint(cv.rect(0, 0, W, L, r=g.uniform(4, 8)), body)
    if not back:
        screen = _contrast(g, body, lo=0.1, hi=0.5, min_diff=0.12)
        bez = g.uniform(1.5, 3.5)
        chin = g.uniform(0, 6)
        cv.paint(cv.rect(0, chin / 2, W - 2 * bez, L - 2 * bez - chin - (chin > 2) * 4, r=3), screen)
        cv.paint(cv.rect(0, L / 2 - bez * 0.8 - 0.5, W * 0.2, 1.0, r=0.5), _contrast(m, body, min_diff=0.15))
        if chin > 2:
            cv.paint(cv.ring(0, -L / 2 + chin / 2 + 2, 2.8, 2.8, 0.9), _contrast(m, body, min_diff=0.2))
    else:
        cam = _contrast(g, body, min_diff=0.2)
        n_lens = int(g.integers(1, 4))
        cv.paint(cv.rect(-W * 0.22, L * 0.33, W * 0.34, 6 + 5 * (n_lens > 1), r=2.5), cam)
        for k in range(n_lens):
            cv.paint(cv.ellipse(-W * 0.27 + (k % 2) * 5, L * 0.33 + 2.5 - (k // 2) * 5 - (n_lens == 1) * 2.5, 1.6, 1.6), body)
        cv.paint(cv.ellipse(0, 0, 4, 4), _contrast(m, body, min_diff=0.15))


def _computer_mouse(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(48, 62)
    W = L * g.uniform(0.54, 0.64)
    body = g.uniform(0.05, 0.6)
    flare = g.uniform(0.05, 0.2)
    yy = np.linspace(-L / 2, L / 2, 40)
    half = (W / 2) * np.sqrt(np.clip(1 - (yy / (L / 2)) ** 2, 0, 1)) ** 0.6 * (1 - flare * yy / (L / 2)) / (1 + flare)
    pts = [(float(h), float(y)) for h, y in zip(half, yy)] + [(float(-h), float(y)) for h, y in zip(half[::-1], yy[::-1])]
    shape = cv.polygon(pts)
    cv.paint(shape, body)
    if not back:
        split = _contrast(g, body, min_diff=0.2)
        cv.paint(shape & cv.box(-0.5, 0.5, L * 0.05, L / 2), split)
        cv.paint(shape & cv.box(-W / 2, W / 2, L * 0.05, L * 0.05 + 0.9), split)
        cv.paint(cv.rect(0, L * 0.25, 2.8, 7, r=1.3), _contrast(m, body, min_diff=0.25))
        if g.random() < 0.5:
            cv.paint(shape & (cv.y < -L * 0.15), _contrast(g, body, min_diff=0.12))
    else:
        feet = _contrast(m, body, min_diff=0.2)
        cv.paint(cv.rect(0, L * 0.38, W * 0.4, 2.5, r=1.2) | cv.rect(0, -L * 0.4, W * 0.35, 2.5, r=1.2), feet)
        cv.paint(cv.ellipse(0, L * 0.05, 2.5, 3.5), _contrast(m, body, lo=0.02, hi=0.9, min_diff=0.3))
        cv.text(m, -W * 0.25, W * 0.25, -L * 0.3, -L * 0.12, feet)


def _scissors(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(72, 90)
    blade = g.uniform(0.45, 0.62) * L
    Wb = g.uniform(8, 12)
    metal, grip = g.uniform(0.5, 0.75), g.uniform(0.05, 0.45)
    piv = L / 2 - blade
    cv.paint(cv.polygon([(-Wb / 2, piv), (Wb / 2, piv), (0.8, L / 2), (-0.8, L / 2)]), metal)
    cv.paint(cv.segment((0, piv), (0, L / 2 - 1), 0.7), _contrast(g, metal, min_diff=0.15))  # the blades' join
    ra_y, rb_y = g.uniform(7, 10), g.uniform(8, 13)  # two unequal finger loops
    ra_x, rb_x = g.uniform(6, 9), g.uniform(7, 11)
    ly = -L / 2 + max(ra_y, rb_y)
    cv.paint(cv.polygon([(-3, piv + 2), (3, piv + 2), (rb_x, ly + rb_y * 0.6), (-ra_x, ly + ra_y * 0.6)]), grip)
    t = g.uniform(2.5, 3.5)
    cv.paint(cv.ring(-ra_x - 0.5, ly, ra_x, ra_y, t), grip)
    cv.paint(cv.ring(rb_x + 0.5, -L / 2 + rb_y, rb_x, rb_y, t), grip)
    screw = _contrast(m, metal, min_diff=0.25)
    if not back:
        cv.paint(cv.ellipse(0, piv + 1.5, 2.0, 2.0), screw)
    else:
        cv.paint(cv.ring(0, piv + 1.5, 2.4, 2.4, 1.0), screw)


def _comb(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(74, 92)
    Wt = g.uniform(16, 22)
    spine = g.uniform(5, 8)
    body = g.uniform(0.05, 0.55)
    x0 = -Wt / 2
    cv.paint(cv.rect(x0 + spine / 2, 0, spine, L, r=1.5), body)
    pitch_fine, pitch_coarse = g.uniform(1.6, 2.2), g.uniform(2.6, 3.4)
    split = g.uniform(-0.1, 0.2) * L
    cv.stripes(x0 + spine, Wt / 2, -L / 2 + 1, split, pitch_fine, 0.55, body, vertical=False)
    cv.stripes(x0 + spine, Wt / 2, split, L / 2 - 1, pitch_coarse, 0.5, body, vertical=False)
    mark = _contrast(m, body, min_diff=0.15)
    if not back:
        cv.text(m, x0 + 1.0, x0 + spine - 1.0, -L * 0.2, L * 0.2, mark, line=1.2, gap=2.5)


def _fork(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(74, 90)
    head = g.uniform(0.24, 0.32) * L
    Wh, Wn, Wl = g.uniform(14, 18), g.uniform(3.5, 4.5), g.uniform(6, 9)
    metal = g.uniform(0.3, 0.62)
    yn = L / 2 - head
    cv.paint(cv.polygon([(-Wl / 2, -L / 2 + 2), (Wl / 2, -L / 2 + 2), (Wn / 2, yn - 8), (Wn / 2, yn), (-Wn / 2, yn), (-Wn / 2, yn - 8)]), metal)
    cv.paint(cv.ellipse(0, -L / 2 + 3, Wl / 2, 3), metal)
    cv.paint(cv.polygon([(-Wn / 2, yn), (Wn / 2, yn), (Wh / 2, yn + head * 0.35), (Wh / 2, L / 2), (-Wh / 2, L / 2), (-Wh / 2, yn + head * 0.35)]), metal)
    tines = 4 if g.random() < 0.7 else 3
    gap = Wh / (tines * 2 - 1)
    for k in range(1, tines):
        xg = -Wh / 2 + (2 * k - 1) * gap
        cv.paint(cv.box(xg, xg + gap, yn + head * 0.42, L / 2 + 0.5), 1.0)
    shade = _contrast(m, metal, min_diff=0.15)
    if not back:
        cv.paint(cv.segment((0, -L / 2 + 6), (0, yn - 10), 1.2), min(1.0, metal + 0.2))  # highlight on the concave side
    else:
        cv.paint(cv.segment((0, -L / 2 + 6), (0, yn - 10), 0.9), shade)  # the back's ridge
        cv.text(m, -Wl * 0.3, Wl * 0.3, -L * 0.3, -L * 0.22, shade, line=1.0, gap=1.0)


def _spoon(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(74, 90)
    bowl_b, bowl_a = g.uniform(13, 18), g.uniform(8.5, 11.5)
    Wn, Wl = g.uniform(3, 4.5), g.uniform(6, 9)
    metal = g.uniform(0.3, 0.62)
    yc = L / 2 - bowl_b
    cv.paint(cv.polygon([(-Wl / 2, -L / 2 + 3), (Wl / 2, -L / 2 + 3), (Wn / 2, yc - bowl_b + 1), (-Wn / 2, yc - bowl_b + 1)]), metal)
    cv.paint(cv.ellipse(0, -L / 2 + 3, Wl / 2, 3), metal)
    cv.paint(cv.ellipse(0, yc, bowl_a, bowl_b), metal)
    if not back:  # the concave bowl: a shadowed hollow with a small specular spot
        cv.paint(cv.ellipse(0, yc - 1, bowl_a * 0.75, bowl_b * 0.78), _contrast(g, metal, min_diff=0.15))
        cv.paint(cv.ellipse(bowl_a * 0.25, yc + bowl_b * 0.3, 1.8, 2.8), 0.95)
    else:  # the convex back: a ridge running into the bowl, a broad highlight
        cv.paint(cv.ellipse(-bowl_a * 0.2, yc, bowl_a * 0.35, bowl_b * 0.55), min(0.95, metal + 0.25))
        cv.paint(cv.segment((0, yc - bowl_b - 4), (0, yc - bowl_b * 0.4), 1.2), _contrast(m, metal, min_diff=0.15))


def _marker(cv: _Canvas, g, m, back) -> None:
    L, W = g.uniform(68, 82), g.uniform(11, 16)
    body, cap = g.uniform(0.5, 0.9), g.uniform(0.05, 0.5)
    cap_len = g.uniform(0.25, 0.35) * L
    cv.paint(cv.rect(0, -cap_len / 2, W * 0.94, L - cap_len + 2, r=W * 0.3), body)
    cv.paint(cv.rect(0, L / 2 - cap_len / 2, W, cap_len, r=W * 0.35), cap)
    cv.paint(cv.rect(0, -L / 2 + 2, W * 0.7, 4, r=1), cap)  # the end plug, the ink's colour
    ink = _contrast(m, body)
    if not back:
        cv.paint(cv.rect(W * 0.15, L / 2 - cap_len * 0.55, 2.4, cap_len * 0.8, r=1), _contrast(g, cap, min_diff=0.2))  # clip
        cv.text(m, -W * 0.35, W * 0.35, -L * 0.3, L * 0.05, ink, line=2.0, gap=2.0)
    else:
        cv.paint(cv.box(-W * 0.47, W * 0.47, -L * 0.12, -L * 0.02), ink)


def _thumb_drive(cv: _Canvas, g, m, back) -> None:
    L, W = g.uniform(36, 48), g.uniform(13, 18)
    con = g.uniform(0.28, 0.36) * L
    body, metal = g.uniform(0.05, 0.5), g.uniform(0.6, 0.8)
    cv.paint(cv.rect(0, -con / 2, W, L - con, r=g.uniform(2, 5)), body)
    cv.paint(cv.box(-W * 0.36, W * 0.36, L / 2 - con, L / 2), metal)
    hole = _contrast(g, metal, min_diff=0.3)
    for xx in (-W * 0.15, W * 0.15):
        cv.paint(cv.rect(xx, L / 2 - con * 0.4, 2.2, 2.2), hole)
    cv.paint(cv.ring(0, -L / 2 + 3.5, 2.5, 2.5, 1.0), 1.0)  # the key-ring hole
    ink = _contrast(m, body, min_diff=0.2)
    if not back:
        cv.paint(cv.rect(0, -L * 0.05, W * 0.5, L * 0.15, r=1), ink)
    else:
        cv.text(m, -W * 0.35, W * 0.35, -L * 0.2, L * 0.05, ink, line=1.2, gap=1.2)


def _pen(cv: _Canvas, g, m, back) -> None:
    L, W = g.uniform(70, 84), g.uniform(6, 8.5)
    body = g.uniform(0.05, 0.7)
    tip = g.uniform(7, 10)
    cv.paint(cv.rect(0, -tip / 2, W, L - tip, r=W * 0.4), body)
    cv.paint(cv.polygon([(-W / 2, L / 2 - tip), (W / 2, L / 2 - tip), (0.6, L / 2), (-0.6, L / 2)]), g.uniform(0.5, 0.75))
    grip = _contrast(g, body, min_diff=0.15)
    cv.stripes(-W / 2, W / 2, L / 2 - tip - 16, L / 2 - tip - 2, 2.0, 0.45, grip, vertical=False)
    if not back:  # the clip lies on this side
        clip = _contrast(m, body, min_diff=0.25)
        cv.paint(cv.rect(0, -L / 2 + 14, 2.2, 22, r=1.0), clip)
    else:
        cv.text(m, -W * 0.3, W * 0.3, -L * 0.3, L * 0.05, _contrast(m, body, min_diff=0.2), line=1.2, gap=1.0)


def _toy_car(cv: _Canvas, g, m, back) -> None:
    L = g.uniform(50, 66)
    W = L * g.uniform(0.42, 0.55)
    body = g.uniform(0.1, 0.7)
    tyre = g.uniform(0.02, 0.15)
    wb = g.uniform(0.28, 0.34) * L
    tw, tl = g.uniform(3, 4.5), g.uniform(8, 11)
    for sx in (-1, 1):
        for sy in (-1, 1):
            cv.paint(cv.rect(sx * (W / 2 - tw / 2 + 1.0), sy * wb, tw, tl, r=1.2), tyre)
    cv.paint(cv.rect(0, 0, W - 2, L, r=g.uniform(4, 9)), body)
    if not back:  # the top: windscreen, roof, rear window
        glass = _contrast(g, body, min_diff=0.2)
        cv.paint(cv.polygon([(-W * 0.38, L * 0.18), (W * 0.38, L * 0.18), (W * 0.3, L * 0.05), (-W * 0.3, L * 0.05)]), glass)
        cv.paint(cv.polygon([(-W * 0.3, -L * 0.18), (W * 0.3, -L * 0.18), (W * 0.36, -L * 0.27), (-W * 0.36, -L * 0.27)]), glass)
        cv.paint(cv.ellipse(-W * 0.3, L / 2 - 2.5, 2.2, 1.4) | cv.ellipse(W * 0.3, L / 2 - 2.5, 2.2, 1.4), _contrast(m, body, min_diff=0.25))
    else:  # the underside: a flat chassis with axles
        chassis = _contrast(g, body, lo=0.05, hi=0.6, min_diff=0.15)
        cv.paint(cv.rect(0, 0, W - 6, L - 6, r=3), chassis)
        axle = _contrast(m, chassis, min_diff=0.2)
        for sy in (-1, 1):
            cv.paint(cv.box(-W / 2 + 1, W / 2 - 1, sy * wb - 0.7, sy * wb + 0.7), axle)
        cv.paint(cv.ellipse(0, 0, 1.5, 1.5), axle)
        cv.text(m, -W * 0.2, W * 0.2, -L * 0.12, L * 0.1, axle, line=1.2, gap=1.5)


def _table_tennis_bat(cv: _Canvas, g, m, back) -> None:
    a = g.uniform(26, 31)
    b = a * g.uniform(1.04, 1.12)
    Lh, Wh = g.uniform(30, 40), g.uniform(9, 12)
    total = 2 * b + Lh
    cy = total / 2 - b
    wood = g.uniform(0.55, 0.8)
    cv.paint(cv.polygon([(-Wh / 2, -total / 2), (Wh / 2, -total / 2), (Wh * 0.45, cy - b + 4), (Wh * 0.9, cy - b + 1), (-Wh * 0.9, cy - b + 1), (-Wh * 0.45, cy - b + 4)]), wood)
    cv.paint(cv.ellipse(0, cy, a, b), wood)
    rubber = g.uniform(0.25, 0.45) if not back else g.uniform(0.04, 0.15)  # red / black rubber
    cv.paint(cv.ellipse(0, cy, a - 1.3, b - 1.3), rubber)
    cv.paint(cv.rect(0, -total / 2 + Lh * 0.55, Wh * 0.9, Lh * 0.3, r=2), _contrast(m, wood, min_diff=0.2))
    if not back:
        cv.paint(cv.rect(0, cy - b * 0.55, a * 0.5, 4, r=1), _contrast(m, rubber, min_diff=0.2))


_BUILDERS: dict[str, Callable[..., None]] = {
    "bottle": _bottle, "can": _can, "container_tube": _container_tube, "drinking_glass": _drinking_glass,
    "jar": _jar, "wallet": _wallet, "pan": _pan, "remote_controller": _remote_controller, "umbrella": _umbrella,
    "mobile_phone": _mobile_phone, "computer_mouse": _computer_mouse, "scissors": _scissors, "comb": _comb,
    "fork": _fork, "spoon": _spoon, "marker": _marker, "thumb_drive": _thumb_drive, "pen": _pen,
    "toy_car": _toy_car, "table_tennis_bat": _table_tennis_bat,
}  # fmt: skip

# Objects whose two sides are mirror images of each other's outline: turning them over about their
# long axis flips them left-right (the others are left-right symmetric, or drawn so per pose).
_MIRROR_WHEN_TURNED = frozenset({"scissors", "comb", "umbrella", "pen", "marker", "mobile_phone", "container_tube"})


@dataclass(frozen=True)
class ObjectTexture:
    """One object instance in one pose, rendered once at high resolution.

    Attributes
    ----------
    image : ndarray, float32, shape (n, n)
        Reflectance (white background = 1), ``image[row, col]`` with row = y up, optically blurred.
    oversample : int
        Texture pixels per sensor pixel.
    extent : (x_min, x_max, y_min, y_max)
        The object's extent in object coordinates (sensor px), used to place it in the view.
    draw_extent : (x_min, x_max, y_min, y_max) or None
        For a scene (:func:`~dvsgrasp.simulate._clutter.compose_scene`): the extent of all that is drawn, which
        bounds the pixels that can change; None: the object's ``extent``.
    """

    image: np.ndarray
    oversample: int
    extent: tuple[float, float, float, float]
    draw_extent: tuple[float, float, float, float] | None = None

    @property
    def drawn(self) -> tuple[float, float, float, float]:
        """The extent of everything drawn (a scene's whole canvas; an object's own extent otherwise): the pixels
        the motion can change lie within it."""
        return self.draw_extent if self.draw_extent is not None else self.extent

    @property
    def center(self) -> tuple[float, float]:
        """Texture (row, col) coordinate of the object-coordinate origin."""
        n = self.image.shape[0]
        return ((n - 1) / 2, (n - 1) / 2)


def _class_index(name: str) -> int:
    try:
        return CLASSES.index(name)
    except ValueError:
        raise ValueError(f"unknown object class {name!r}; the classes are: {', '.join(CLASSES)}") from None


def render_object(
    name: str, instance: int, pose: str = "front", seed: int = 0, oversample: int = 3, blur_px: float = 0.6
) -> ObjectTexture:
    """Draw one instance of a class in one pose, grasp axis along +y.

    Parameters
    ----------
    name : str
        One of :data:`CLASSES`.
    instance : int
        Instance number (≥ 0); instance parameters come from ``(seed, class, instance)`` only, so the
        front and back of an instance are the same object.
    pose : {"front", "back"}
    seed : int
        The benchmark seed.
    oversample : int
        Texture resolution in texture pixels per sensor pixel.
    blur_px : float
        Gaussian σ of the optics' blur, in sensor pixels.

    Raises
    ------
    ValueError
        Unknown class or pose, negative instance.
    """
    k = _class_index(name)
    if pose not in POSES:
        raise ValueError(f"pose must be 'front' or 'back', got {pose!r}")
    if instance < 0:
        raise ValueError(f"instance must be >= 0, got {instance}")
    back = pose == "back"
    g = np.random.default_rng([int(seed), 1, k, int(instance)])
    m = np.random.default_rng([int(seed), 2, k, int(instance), int(back)])
    cv = _Canvas(oversample)
    _BUILDERS[name](cv, g, m, back)
    img = cv.img
    if back and name in _MIRROR_WHEN_TURNED:
        img = img[:, ::-1]
    return _texture(img, oversample, blur_px, f"{name} instance {instance} {pose}: nothing was drawn")


def _texture(img: np.ndarray, oversample: int, blur_px: float, empty: str) -> ObjectTexture:
    """The optics' blur, then the texture and the extent of what is drawn (``empty``: the error when nothing is)."""
    if blur_px > 0:
        img = ndimage.gaussian_filter(img, blur_px * oversample, mode="constant", cval=1.0)
    img = np.clip(img, 0.0, 1.0).astype(np.float32)
    rows, cols = np.nonzero(img < 0.995)
    if len(rows) == 0:
        raise ValueError(empty)
    to_obj = lambda i: (i + 0.5) / oversample - _HALF  # noqa: E731
    extent = (to_obj(cols.min() - 1), to_obj(cols.max() + 1), to_obj(rows.min() - 1), to_obj(rows.max() + 1))
    return ObjectTexture(img, oversample, extent)


def tilt_texture(texture: ObjectTexture, tilt_deg: float, tilt_axis_deg: float,
                 mask: np.ndarray | None = None) -> tuple[ObjectTexture, float, np.ndarray | None]:
    """The texture of a flat object turned out of the image plane: what an orthographic camera sees of it.

    The object's plane turns by ``tilt_deg`` about the in-plane line through its origin at ``tilt_axis_deg``
    (degrees from the object's +y axis, counter-clockwise), so its extent across that line shrinks by
    ``cos(tilt_deg)`` and a rectangle whose sides are not along the line becomes a parallelogram — the
    foreshortened phones and scissors of the real BioLab recordings. Not modelled: perspective (the near side
    larger), shading, and the inner edges of a solid.

    Returns
    -------
    texture : ObjectTexture
        Resampled (bilinear, white outside), same size and oversampling; its extents bound the new drawing.
    axis_offset_deg : float
        Where the object's grasp axis (+y) lies in the new texture, degrees from +y, counter-clockwise: the
        ground-truth axis of a recording turned by ``rotation_deg`` is ``rotation_deg + axis_offset_deg``.
    mask : ndarray of bool or None
        ``mask`` (a scene's target pixels) resampled the same way (nearest).
    """
    c = float(np.cos(np.radians(tilt_deg)))
    if not 0.05 < c <= 1.0:
        raise ValueError(f"tilt_deg must lie within ±87°, got {tilt_deg}")
    psi = np.radians(tilt_axis_deg)
    nu, nv = np.cos(psi), np.sin(psi)  # the in-plane direction across the tilt line, which shrinks
    # forward map p' = (I − (1 − c) n nᵀ) p in object coordinates (u, v); the resampling needs its inverse
    k = 1.0 / c - 1.0
    inv_vu = np.array([[1 + k * nv * nv, k * nv * nu], [k * nu * nv, 1 + k * nu * nu]])  # (row, col) = (v, u)
    centre = np.array(texture.center)
    offset = centre - inv_vu @ centre
    image = ndimage.affine_transform(texture.image, inv_vu, offset=offset, order=1, mode="constant", cval=1.0)
    fwd = _foreshortening(tilt_deg, tilt_axis_deg)

    def extent(e: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
        x0, x1, y0, y1 = e
        p = fwd @ np.array([[x0, x1, x1, x0], [y0, y0, y1, y1]])
        return (float(p[0].min()), float(p[0].max()), float(p[1].min()), float(p[1].max()))

    out = ObjectTexture(image.astype(np.float32), texture.oversample, extent(texture.extent),
                        None if texture.draw_extent is None else extent(texture.draw_extent))
    offset_deg = _axis_offset_deg(fwd)
    warped = None
    if mask is not None:
        warped = ndimage.affine_transform(mask.astype(np.uint8), inv_vu, offset=offset, order=0, mode="constant",
                                          cval=0).astype(bool)
    return out, offset_deg, warped


def _foreshortening(tilt_deg: float, tilt_axis_deg: float) -> np.ndarray:
    """The orthographic image of the object's plane turned by ``tilt_deg`` about the line at ``tilt_axis_deg``:
    ``I − (1 − cos tilt) n nᵀ``, n across the line (object coordinates (x, y))."""
    c = float(np.cos(np.radians(tilt_deg)))
    psi = np.radians(tilt_axis_deg)
    nu, nv = np.cos(psi), np.sin(psi)
    return np.eye(2) - (1.0 - c) * np.outer([nu, nv], [nu, nv])


def _axis_offset_deg(fwd: np.ndarray) -> float:
    """Where the image of the grasp axis (+y) lies, degrees from +y, counter-clockwise."""
    axis = fwd @ np.array([0.0, 1.0])
    return float(np.degrees(np.arctan2(-axis[0], axis[1])))


@lru_cache(maxsize=16)
def _sharp_render(name: str, instance: int, pose: str, seed: int, oversample: int) -> ObjectTexture:
    """render_object without the optical blur, once per worker (every rotation of an instance tilts the same face)."""
    return render_object(name, instance, pose, seed, oversample, blur_px=0.0)


def solid_texture(
    name: str,
    instance: int,
    pose: str = "front",
    seed: int = 0,
    tilt_deg: float = 0.0,
    tilt_axis_deg: float = 0.0,
    *,
    thickness_px: float | None = None,
    focal_px: float = DEFAULT_FOCAL_PX,
    side_shade: float = 0.6,
    shade: float = 0.5,
    oversample: int = 3,
    blur_px: float = 0.6,
) -> tuple[ObjectTexture, float, float]:
    """One instance drawn as a solid turned out of the image plane, seen through a pinhole camera.

    The drawing of :func:`render_object` is the solid's front face. The solid is that face extruded backwards by
    ``thickness_px`` (a slab: :data:`SLAB_THICKNESS` of its width by default, 0 for the rounded classes), or, for
    the :data:`REVOLVED` classes, the solid of revolution about the grasp axis whose radius at each height is the
    drawing's half-width there (its wall coloured as the drawing at the same height and offset, its flat ends as
    the drawing's end rows, lit from the camera: ``shade`` + (1 − ``shade``)·cos of the angle between the surface's
    normal and the line of sight, so a cylinder darkens towards its silhouette), and turned by ``tilt_deg`` about the in-plane line through its origin at ``tilt_axis_deg`` (as
    :func:`tilt_texture`); the camera looks at it from ``focal_px`` away (object coordinates, see
    :data:`DEFAULT_FOCAL_PX`), so the near side is drawn larger than the far one (a phone turned by 30° about its
    short axis: its near end 1.37 times as wide as its far end). The slab's side walls, where the turn shows them,
    are painted ``side_shade`` times the face's median reflectance (lit from the camera, a wall seen at a grazing
    angle is darker); their edge with the face is an inner edge that fires as the hand moves. The optical blur is
    applied after the projection.

    A revolved solid is rendered as a cloud of surface points (twice the texture's resolution) with a depth
    buffer: the nearest point per texture pixel. Not modelled: an open glass's inside (its top is closed), the
    light's own direction, specular reflections.

    Returns
    -------
    texture : ObjectTexture
        Same size and oversampling as :func:`render_object`'s; the extent bounds the new drawing.
    axis_offset_deg : float
        Where the object's grasp axis (+y) lies in the image, degrees from +y, counter-clockwise (the image of a
        straight line through a pinhole is straight): a recording turned by ``rotation_deg`` has its axis at
        ``rotation_deg + axis_offset_deg``.
    thickness_px : float
        The slab's depth used (object coordinates); for a revolved solid its largest diameter.

    Raises
    ------
    ValueError
        As :func:`render_object`; ``|tilt_deg|`` ≥ 80°, ``focal_px`` not positive, or a negative thickness.

    Notes
    -----
    Giving ``thickness_px`` draws any class, a revolved one too, as a slab of that depth.
    """
    if not abs(tilt_deg) < 80.0:
        raise ValueError(f"tilt_deg must lie within ±80°, got {tilt_deg}")
    if not focal_px > 0:
        raise ValueError(f"focal_px must be positive, got {focal_px}")
    sharp = _sharp_render(name, int(instance), pose, int(seed), int(oversample))
    x0, x1, y0, y1 = sharp.extent
    # a pinhole draws a straight line through the origin where an orthographic camera does: the axis's image is the
    # flat tilt's
    offset_deg = _axis_offset_deg(_foreshortening(tilt_deg, tilt_axis_deg))
    empty = f"{name} instance {instance} {pose}: nothing left in view after the tilt"
    if name in REVOLVED and thickness_px is None:
        out, depth = _revolved(sharp.image, np.radians(tilt_deg), np.radians(tilt_axis_deg), float(focal_px), oversample,
                               shade)
        return _texture(out, oversample, blur_px, empty), offset_deg, depth
    depth = SLAB_THICKNESS.get(name, 0.0) * min(x1 - x0, y1 - y0) if thickness_px is None else float(thickness_px)
    if depth < 0:
        raise ValueError(f"thickness_px must be >= 0, got {thickness_px}")
    tau, psi = np.radians(tilt_deg), np.radians(tilt_axis_deg)
    ct, st = float(np.cos(tau)), float(np.sin(tau))
    line = np.array([-np.sin(psi), np.cos(psi)])  # the tilt line's direction (kept)
    across = np.array([np.cos(psi), np.sin(psi)])  # across it (foreshortened, and in depth)
    f = float(focal_px)
    img = sharp.image
    n = img.shape[0]
    centre = (n - 1) / 2.0
    pix = (np.arange(n) - centre) / oversample
    gx, gy = np.meshgrid(pix, pix)  # image coordinates of the output pixels [row, col]
    alpha = gx * line[0] + gy * line[1]
    beta = gx * across[0] + gy * across[1]

    den = f * ct - beta * st
    ok = den > 1e-6 * f  # in front of the vanishing line

    def layer(d: float) -> np.ndarray:
        # a point (a, b) of the face at depth d behind it: in-plane a·line + (b cos τ − d sin τ)·across, depth
        # b sin τ + d cos τ, drawn at f / (f + depth) times its in-plane position; solved for (a, b) per pixel
        b = np.where(ok, (beta * (f + d * ct) + f * d * st) / np.where(ok, den, 1.0), 0.0)
        a = alpha / (f / (f + b * st + d * ct))
        px, py = a * line[0] + b * across[0], a * line[1] + b * across[1]
        return np.stack([py * oversample + centre, px * oversample + centre])

    def sample(image: np.ndarray, coords: np.ndarray, order: int) -> np.ndarray:
        return np.where(ok, ndimage.map_coordinates(image, coords, order=order, mode="constant", cval=1.0), 1.0)

    drawn = img < 0.995
    mask = (~drawn).astype(np.float32)  # 0 on the object, 1 around it
    out = np.ones_like(img)
    if depth > 0 and st != 0.0:
        side = float(np.clip(side_shade * np.median(img[drawn]), 0.0, 1.0))
        # a layer every texture pixel of the walls as drawn: the turn shows depth·sin τ of them, the perspective
        # more (a hole's inner walls), and the near side is magnified
        reach = 0.5 * max(x1 - x0, y1 - y0)
        steps = max(2, int(np.ceil(depth * (abs(st) + reach / f) * oversample * f / max(f - reach, 1e-6))) + 1)
        for d in np.linspace(depth, 0.0, steps)[:-1]:  # back to front: the nearer layers cover the farther ones
            out[sample(mask, layer(float(d)), 0) < 0.5] = side
    front = layer(0.0)
    out = np.where(sample(mask, front, 0) < 0.5, sample(img, front, 1), out)
    return _texture(out, oversample, blur_px, empty), offset_deg, depth


def _revolved(img: np.ndarray, tau: float, psi: float, f: float, oversample: int, shade: float) -> tuple[np.ndarray, float]:
    """The drawing as a solid of revolution about +y, turned by τ about the in-plane line at ψ and seen through a
    pinhole ``f`` away: a cloud of surface points, the nearest per texture pixel (a depth buffer).

    The profile r(y) is the drawing's half-width per texture row (its outermost drawn pixel's far edge), held over
    each row and joined to the next by a straight piece, so that a step in radius (a bottle's shoulder, a lid's
    ledge) is a surface too; the points lie at most half a texture pixel apart along the profile and around it."""
    n = img.shape[0]
    centre = (n - 1) / 2.0
    drawn = img < 0.995
    rows = np.flatnonzero(drawn.any(axis=1))
    xs = (np.arange(n) - centre) / oversample
    step = 0.5 / oversample  # surface points twice as dense as the texture's pixels
    radius = np.zeros(n)
    grey = np.ones(n)
    for r_i in rows:
        c = np.flatnonzero(drawn[r_i])
        radius[r_i] = max(abs(xs[c[0]]), abs(xs[c[-1]])) + 0.5 / oversample
        grey[r_i] = float(img[r_i, c].mean())
    # the profile as a polyline (y, r, texture row for the colours): each row held over its own height, the rows
    # joined where the radius steps; the ends reach the outer edges of the end rows
    ys, rs, src = [], [], []
    for r_i in range(rows[0], rows[-1] + 1):
        y_lo, y_hi = (r_i - 0.5 - centre) / oversample, (r_i + 0.5 - centre) / oversample
        ys += [y_lo, y_hi]
        rs += [radius[r_i], radius[r_i]]
        src += [r_i, r_i]
    ys, rs, src = np.array(ys), np.array(rs), np.array(src)
    pts, cols, normals = [], [], []
    for k in range(len(ys) - 1):
        dy, dr = ys[k + 1] - ys[k], rs[k + 1] - rs[k]
        length = float(np.hypot(dy, dr))
        if length == 0.0:
            continue
        m = max(1, int(np.ceil(length / step)))
        t = (np.arange(m) + 0.5) / m
        r_t, y_t = rs[k] + t * dr, ys[k] + t * dy
        r_i = src[k] if dy > 0 or rs[k] >= rs[k + 1] else src[k + 1]  # a ledge takes the wider row's grey
        # the outward normal of the profile piece, in (radial, y): (dy, −dr) / length
        nr, ny = dy / length, -dr / length
        for r, y in zip(r_t, y_t):
            if r <= 0.0:
                continue
            kk = max(8, int(np.ceil(2 * np.pi * r / step)))
            phi = np.linspace(0.0, 2 * np.pi, kk, endpoint=False)
            x, z = r * np.cos(phi), r * np.sin(phi)
            col = np.clip(np.rint(x * oversample + centre).astype(np.intp), 0, n - 1)
            colour = img[r_i, col]
            pts.append(np.column_stack([x, np.full(kk, y), z]))
            cols.append(np.where(colour < 0.995, colour, grey[r_i]))  # no white on the wall
            normals.append(np.column_stack([nr * np.cos(phi), np.full(kk, ny), nr * np.sin(phi)]))
    for r_i, y, sign in ((rows[0], ys[0], -1.0), (rows[-1], ys[-1], 1.0)):  # the flat ends: discs of the end rows
        rad = radius[r_i]
        g = np.arange(-rad, rad + step, step)
        gx, gz = np.meshgrid(g, g)
        inside = gx * gx + gz * gz <= rad * rad
        m = int(inside.sum())
        pts.append(np.column_stack([gx[inside], np.full(m, y), gz[inside]]))
        cols.append(np.full(m, grey[r_i]))
        normals.append(np.tile([0.0, sign, 0.0], (m, 1)))
    p = np.concatenate(pts)
    colour = np.concatenate(cols)
    nrm = np.concatenate(normals)
    # the turn about the line l = (−sin ψ, cos ψ, 0) (Rodrigues): R(l, τ) brings the +n side (n = (cos ψ, sin ψ, 0))
    # towards the camera; its transpose sends it away, as the slab's turn does (z counts away from the camera)
    axis = np.array([-np.sin(psi), np.cos(psi), 0.0])
    kx = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = (np.eye(3) + np.sin(tau) * kx + (1 - np.cos(tau)) * (kx @ kx)).T
    q = p @ rot.T
    nq = nrm @ rot.T
    ray = q + np.array([0.0, 0.0, f])  # from the pinhole, f in front of the object's plane, to the point
    cos_view = -np.einsum("ij,ij->i", nq, ray) / np.linalg.norm(ray, axis=1)
    facing = cos_view > 0  # a surface element the camera sees faces it
    q, colour, lit = q[facing], colour[facing], cos_view[facing]
    scale = f / (f + q[:, 2])
    u = np.rint(q[:, 0] * scale * oversample + centre).astype(np.intp)
    v = np.rint(q[:, 1] * scale * oversample + centre).astype(np.intp)
    ok = (u >= 0) & (u < n) & (v >= 0) & (v < n) & (scale > 0)
    flat = v[ok] * n + u[ok]
    depth = q[ok, 2]
    order = np.lexsort((depth, flat))  # per pixel, the nearest first
    first = np.ones(len(order), dtype=bool)
    first[1:] = flat[order][1:] != flat[order][:-1]
    pick = order[first]
    out = np.ones(n * n, dtype=np.float64)
    out[flat[pick]] = colour[ok][pick] * (shade + (1 - shade) * lit[ok][pick])
    return out.reshape(n, n), 2.0 * float(radius.max())
