"""Every orientation method on silhouettes drawn independently of the simulator and of the tests' outlines.

Usage::

    python benchmarks/independent_shapes.py [--per-shape 60] [--seed 7] [--json out.json]

Nine families of filled silhouettes, each drawn with random proportions (below), at a random angle, size (40–80
pixels tall on a 128 × 128 sensor) and position; a window is 2000 events on the silhouette's outline (the pixels
of the filled shape that border an empty one) plus 3 % of events anywhere on the sensor, random times over 20 ms.
The grasp axis is the shape's own +y axis: a pen's, a bottle's, a jar's or a glass's axis of revolution, a
phone's or a remote's long edges, an egg's (a mouse seen from above) long axis, a spoon's handle, a cup's
**body** (not its handle, which sits on the right or left at random). Four conditions:

- *flat*: the silhouette as drawn;
- *tilted*: foreshortened by cos(τ) along a random direction, τ up to 30° (orthographic: a shape turned out of
  the image plane; the truth is the image of the +y axis);
- *cut by the border*: its centre 40–55 pixels from the sensor's centre towards one side, so that up to about
  half of it lies off the sensor (the truth stays the whole shape's axis, which the visible part may not show);
- *equivariance*: each flat window drawn again turned by −60, −30, +30, +60 or +90° (a new draw of its events,
  not the same events turned) and counted when the turned estimate moved by the turn within ±10°, over the
  windows whose first estimate is committed.

Every window goes through a 10 ms background-activity filter first, as the pipeline's windows do
(``noise_filter=10_000``). A window counts as right when the method commits to it (``reliable``) within ±10° of
the truth: an abstention is a miss. Nothing here was used to choose a default; docs/orientation.md quotes the table.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Callable

import numpy as np
from scipy import ndimage as ndi
from skimage.draw import polygon as fill_polygon

from dvsgrasp.events import make_events
from dvsgrasp.evaluate._real import EQUIVARIANCE_ANGLES, TOLERANCE_DEG
from dvsgrasp.orientation import METHODS, angle_error, estimate_orientation

SENSOR = 128
N_EVENTS = 2000
NOISE_SHARE = 0.03

Shape = list[np.ndarray]  # filled polygons of unit width, the grasp axis along +y


def _ellipse(rx: float, ry: float, cy: float = 0.0, n: int = 64) -> np.ndarray:
    a = np.linspace(0.0, 2 * np.pi, n, endpoint=False)
    return np.column_stack([rx * np.cos(a), cy + ry * np.sin(a)])


def pen(rng: np.random.Generator) -> Shape:
    return [_ellipse(0.5, rng.uniform(2.0, 4.5))]


def bottle(rng: np.random.Generator) -> Shape:
    h, nw = rng.uniform(2.0, 3.2), rng.uniform(0.3, 0.45)
    shoulder = h / 2 - h * rng.uniform(0.2, 0.35)
    return [np.array([(-0.5, -h / 2), (0.5, -h / 2), (0.5, shoulder - 0.3), (nw / 2, shoulder), (nw / 2, h / 2),
                      (-nw / 2, h / 2), (-nw / 2, shoulder), (-0.5, shoulder - 0.3)])]


def jar(rng: np.random.Generator) -> Shape:  # squat: 1.1–1.5 times as tall as wide, a narrower lid
    h, base, k = rng.uniform(1.1, 1.5), rng.uniform(0.8, 1.0), rng.uniform(0.05, 0.2)
    return [np.array([(-base / 2, -h / 2), (base / 2, -h / 2), (0.5, h / 2 - k), (0.45, h / 2), (-0.45, h / 2),
                      (-0.5, h / 2 - k)])]


def glass(rng: np.random.Generator) -> Shape:  # a drinking glass: wider at the top
    h, base = rng.uniform(1.2, 1.8), rng.uniform(0.6, 0.85)
    return [np.array([(-base / 2, -h / 2), (base / 2, -h / 2), (0.5, h / 2), (-0.5, h / 2)])]


def _rounded_rectangle(h: float, r: float = 0.12) -> np.ndarray:
    t = np.linspace(0.0, np.pi / 2, 8)
    corners = [(0.5 - r, h / 2 - r, 0.0), (-0.5 + r, h / 2 - r, np.pi / 2), (-0.5 + r, -h / 2 + r, np.pi),
               (0.5 - r, -h / 2 + r, 1.5 * np.pi)]
    return np.vstack([np.column_stack([cx + r * np.cos(t + a0), cy + r * np.sin(t + a0)]) for cx, cy, a0 in corners])


def phone(rng: np.random.Generator) -> Shape:
    return [_rounded_rectangle(rng.uniform(1.8, 2.3))]


def remote(rng: np.random.Generator) -> Shape:
    return [_rounded_rectangle(rng.uniform(2.8, 4.0))]


def egg(rng: np.random.Generator) -> Shape:  # a computer mouse from above: wider towards one end
    a = np.linspace(0.0, 2 * np.pi, 80, endpoint=False)
    h = rng.uniform(1.4, 1.9)
    return [np.column_stack([0.5 * np.cos(a) * (1 + 0.25 * np.sin(a)), h / 2 * np.sin(a)])]


def spoon(rng: np.random.Generator) -> Shape:
    length = rng.uniform(2.5, 3.5)
    handle = np.array([(-0.1, -length / 2), (0.1, -length / 2), (0.1, length / 2 - 0.9), (-0.1, length / 2 - 0.9)])
    return [_ellipse(0.5, 0.6, length / 2 - 0.6), handle]


def cup(rng: np.random.Generator) -> Shape:  # side view: a tapered body 1.0–1.6 times as tall as wide, a loop handle
    base, h = rng.uniform(0.75, 1.0), rng.uniform(1.0, 1.6)
    body = np.array([(-base / 2, -h / 2), (base / 2, -h / 2), (0.5, h / 2), (-0.5, h / 2)])
    outer_r = h * rng.uniform(0.25, 0.42)
    inner_r = outer_r * rng.uniform(0.45, 0.7)
    cy = h * rng.uniform(-0.12, 0.12)
    a = np.linspace(-np.pi / 2, np.pi / 2, 40)
    x0 = (1.0 + base) / 4 - 0.03
    outer = np.column_stack([x0 + 0.8 * outer_r * np.cos(a), cy + outer_r * np.sin(a)])
    inner = np.column_stack([x0 + 0.8 * inner_r * np.cos(a[::-1]), cy + inner_r * np.sin(a[::-1])])
    side = rng.choice([-1.0, 1.0])  # the handle on the right or the left
    flip = np.array([side, 1.0])
    # the handle: the band between the two arcs, out along the outer one and back along the inner one, so the
    # loop's hole (between the inner arc and the body's wall) stays empty without cutting into the body
    return [body * flip, np.vstack([outer, inner]) * flip]


FAMILIES: dict[str, Callable[[np.random.Generator], Shape]] = dict(
    pen=pen, bottle=bottle, jar=jar, glass=glass, phone=phone, remote=remote, egg=egg, spoon=spoon, cup=cup)


def window(shape: Shape, angle_deg: float, height_px: float, centre: np.ndarray, rng: np.random.Generator,
           tilt: np.ndarray | None = None) -> np.ndarray:
    """2000 events on the outline of ``shape`` (optionally foreshortened by the 2 × 2 ``tilt``) turned to
    ``angle_deg``, ``height_px`` tall, centred at ``centre``, plus 3 % noise events."""
    polys = shape if tilt is None else [p @ tilt.T for p in shape]
    pts = np.vstack(polys)
    scale = height_px / float(np.ptp(pts[:, 1]))
    a = np.radians(angle_deg)
    c, s = np.cos(a), np.sin(a)

    def placed(p: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = p * scale
        return p[:, 0] * c - p[:, 1] * s + centre[0], p[:, 0] * s + p[:, 1] * c + centre[1]

    filled = np.zeros((SENSOR, SENSOR), dtype=bool)  # [y, x]
    for p in polys:
        x, y = placed(p)
        rr, cc = fill_polygon(y, x, filled.shape)
        filled[rr, cc] = True
    outline = filled & ~ndi.binary_erosion(filled)
    ys, xs = np.nonzero(outline)
    if len(xs) == 0:
        return make_events([], [], [], [])
    k = rng.integers(0, len(xs), N_EVENTS)
    x, y = xs[k], ys[k]
    noise = rng.random(N_EVENTS) < NOISE_SHARE
    x = np.where(noise, rng.integers(0, SENSOR, N_EVENTS), x)
    y = np.where(noise, rng.integers(0, SENSOR, N_EVENTS), y)
    return make_events(np.sort(rng.integers(0, 20_000, N_EVENTS)), x, y, rng.integers(0, 2, N_EVENTS))


def _foreshortening(rng: np.random.Generator, max_tilt_deg: float) -> tuple[np.ndarray, float]:
    """A 2 × 2 orthographic foreshortening by cos(τ) along a random direction, and where it turns the +y axis
    (degrees, the angle convention)."""
    tau, d = np.radians(rng.uniform(0.0, max_tilt_deg)), rng.uniform(0.0, np.pi)
    r = np.array([[np.cos(d), -np.sin(d)], [np.sin(d), np.cos(d)]])
    m = r @ np.diag([1.0, np.cos(tau)]) @ r.T
    ax = m @ np.array([0.0, 1.0])
    return m, float(np.degrees(np.arctan2(-ax[0], ax[1])))


NOISE_FILTER_US = 10_000


def _estimate(events: np.ndarray, method: str):
    return estimate_orientation(events, method=method, noise_filter=NOISE_FILTER_US)


def _right(r, truth: float) -> bool:
    return bool(r.reliable and angle_error(r.angle_deg, truth) <= TOLERANCE_DEG)


def run(per_shape: int = 60, seed: int = 7, methods: tuple[str, ...] | None = None) -> dict[str, dict]:
    """``{condition: {family: {method: share}}}`` for the conditions flat, tilted, border and equivariance."""
    methods = tuple(methods or METHODS)
    rng = np.random.default_rng(seed)
    counts: dict[str, dict[str, dict[str, list[int]]]] = {
        c: {f: {m: [0, 0] for m in methods} for f in FAMILIES} for c in ("flat", "tilted", "border", "equivariance")}
    for family, draw in FAMILIES.items():
        for _ in range(per_shape):
            shape = draw(rng)
            angle, height = rng.uniform(-90.0, 90.0), rng.uniform(40.0, 80.0)
            centre = SENSOR / 2 + rng.uniform(-8.0, 8.0, 2)
            turn = float(rng.choice(EQUIVARIANCE_ANGLES))
            tilt, off = _foreshortening(rng, 30.0)
            side = np.zeros(2)
            side[rng.integers(2)] = rng.choice([-1.0, 1.0]) * rng.uniform(40.0, 55.0)
            seeds = rng.integers(1 << 31, size=4)
            flat = window(shape, angle, height, centre, np.random.default_rng(seeds[0]))
            turned = window(shape, angle + turn, height, centre, np.random.default_rng(seeds[1]))
            tilted = window(shape, angle, height, centre, np.random.default_rng(seeds[2]), tilt)
            border = window(shape, angle, height, SENSOR / 2 + side, np.random.default_rng(seeds[3]))
            for m in methods:
                r = _estimate(flat, m)
                for cond, ok in (("flat", _right(r, angle)),
                                 ("tilted", _right(_estimate(tilted, m), angle + off)),
                                 ("border", _right(_estimate(border, m), angle))):
                    counts[cond][family][m][0] += ok
                    counts[cond][family][m][1] += 1
                if r.reliable:
                    counts["equivariance"][family][m][0] += _right(_estimate(turned, m), r.angle_deg + turn)
                    counts["equivariance"][family][m][1] += 1
    out: dict[str, dict] = {}
    for cond, fams in counts.items():
        out[cond] = {f: {m: (k / n if n else None) for m, (k, n) in ms.items()} for f, ms in fams.items()}
        tot = {m: [sum(fams[f][m][i] for f in fams) for i in (0, 1)] for m in methods}
        out[cond]["all"] = {m: (k / n if n else None) for m, (k, n) in tot.items()}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-shape", type=int, default=60)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--json", default=None)
    args = ap.parse_args()
    res = run(args.per_shape, args.seed)
    methods = list(METHODS)
    for cond, fams in res.items():
        print(f"\n{cond} (% within ±10°{', pairs' if cond == 'equivariance' else ''})")
        print("| family | " + " | ".join(METHODS[m].label for m in methods) + " |")
        print("|---|" + "---:|" * len(methods))
        for f, ms in fams.items():
            cells = ["–" if ms[m] is None else f"{100 * ms[m]:.1f}" for m in methods]
            print(f"| {'**all**' if f == 'all' else f} | " + " | ".join(cells) + " |")
    if args.json:
        Path(args.json).write_text(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
