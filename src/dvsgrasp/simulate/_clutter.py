"""Scenes, not cut-outs: the target among other objects, on a table with an edge and a texture, held by a hand.

A camera on the wrist moves with the hand, so everything static in the view moves in the image together: the
target, the objects around it, the table's edge and its texture. A scene is therefore drawn once, in the target's
object coordinates (its grasp axis along +y), as one reflectance texture that the recording's trajectory moves and
turns as it moves the target alone in a clean scene (:func:`~dvsgrasp.simulate.simulate_recording`). The hand that
holds the target moves with it and is part of the same texture.

What a cluttered scene holds (each drawn from the recording's own random stream, so a scene is a pure function of
the benchmark seed and the recording's identity):

- **the table**: a grey surface with a low-contrast printed texture (smoothed noise, wood-like streaks), and with
  probability ``p_edge`` the table's edge, a straight step to a darker surface somewhere in the view (the target
  stands on either side of it: on the table, or on the dark side);
- **0–3 other objects** of the 20 classes (other instances, any pose, any angle, 0.6–1.1 × the target's scale),
  placed around the target 0.45–1.3 × its size away from it, so some touch it or cover part of it, and some are
  partly outside the view;
- **a hand** holding the target with probability ``p_hand``: a palm beside one end of the target, four fingers
  across it and a thumb from the palm along it, in a skin grey, drawn over the target;
- **the distance**: the whole scene is drawn at one scale per recording, 0.7–1.4 × the clean benchmark's
  (the approach from far to near), so the target may reach the border of the view.

The target's own pixels (where it is visible, not covered by the hand or another object) are kept as a mask, so the
simulator can say which events the target made (``meta["target_events"]``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np
from scipy import ndimage

from ._objects import CLASSES, POSES, ObjectTexture, _Canvas, render_object

__all__ = ["SCENES", "ClutterConfig", "HELD", "compose_scene"]

#: ``dvsgrasp synth --scene``: the paper's clean view, every recording a cluttered scene, half of each, or every
#: recording's target held by a hand and nothing else in view (:data:`HELD`).
SCENES = ("clean", "cluttered", "mixed", "held")

_SKIN = (0.45, 0.72)


@lru_cache(maxsize=160)
def _object(name: str, instance: int, pose: str, seed: int) -> ObjectTexture:
    """render_object, once per worker process (the other objects of the scenes repeat: 120 textures at most)."""
    return render_object(name, instance, pose, seed)


@dataclass(frozen=True)
class ClutterConfig:
    """How cluttered a scene is.

    Parameters
    ----------
    max_others : int
        At most this many other objects (uniform 0..max).
    p_hand : float
        Probability that a hand holds the target.
    p_edge : float
        Probability that the table's edge is in view.
    scale_range : (float, float)
        The whole scene's scale (distance), times the clean benchmark's.
    texture_contrast : float
        Peak-to-peak contrast of the table's printed texture (reflectance units).
    half_px : float
        Half-size of the scene's canvas in sensor pixels at scale 1 (it must cover the view at the smallest
        scale, turned by any angle).
    oversample : int
        Texture pixels per sensor pixel.
    """

    max_others: int = 3
    p_hand: float = 0.5
    p_edge: float = 0.5
    scale_range: tuple[float, float] = (0.7, 1.4)
    texture_contrast: float = 0.12
    half_px: float = 150.0
    oversample: int = 2


#: ``--scene held``: a hand holds the target (the long real pen's case) and nothing else is in view: no other object,
#: no table edge, an untextured grey table, the clean benchmark's distance (docs/scenes.md).
HELD = ClutterConfig(max_others=0, p_hand=1.0, p_edge=0.0, scale_range=(1.0, 1.0), texture_contrast=0.0)


def _paste(canvas: np.ndarray, tex: ObjectTexture, os_: int, half: float, cx: float, cy: float, angle_deg: float,
           scale: float) -> np.ndarray:
    """Draw an object texture onto the scene canvas at (cx, cy) (scene px), turned and scaled; return its alpha."""
    n = canvas.shape[0]
    # scene canvas pixel (row, col) -> scene coordinates -> object coordinates -> object texture pixel
    a = np.radians(angle_deg)
    c, s = np.cos(a), np.sin(a)
    k = tex.oversample / (os_ * scale)  # object texture pixels per scene canvas pixel
    m = np.array([[c, -s], [s, c]]) * k  # (row, col) of the scene, turned by −angle, into the object's (row, col)
    cr, cc = tex.center
    centre_scene = np.array([(cy + half) * os_ - 0.5, (cx + half) * os_ - 0.5])
    offset = np.array([cr, cc]) - m @ centre_scene
    obj = ndimage.affine_transform(tex.image, m, offset=offset, output_shape=(n, n), order=1, cval=1.0)
    alpha = np.clip((1.0 - obj) / 0.04, 0.0, 1.0)
    canvas *= 1.0 - alpha
    canvas += alpha * obj
    return alpha


def _hand(g: np.random.Generator, os_: int, half: float, extent: tuple[float, float, float, float]) -> tuple[np.ndarray, np.ndarray]:
    """A hand holding the target at one end: (reflectance, alpha) on the scene canvas."""
    cv = _Canvas(os_, half)
    x0, x1, y0, y1 = extent
    w = x1 - x0
    end = g.choice([-1.0, 1.0])  # which end of the target the hand holds
    yc = (y0 + 0.22 * (y1 - y0)) if end < 0 else (y1 - 0.22 * (y1 - y0))
    side = g.choice([-1.0, 1.0])  # the palm left or right of the target
    palm_x = side * (w / 2 + g.uniform(6, 12))
    palm = cv.ellipse(palm_x, yc, g.uniform(9, 13), g.uniform(12, 16), angle=g.uniform(-20, 20))
    mask = palm.copy()
    finger_w = g.uniform(4.5, 6.0)
    for i in range(4):  # fingers wrap across the target from the palm's side
        fy = yc + (i - 1.5) * finger_w * g.uniform(1.05, 1.25)
        reach = w / 2 + g.uniform(2, 7)
        mask |= cv.segment((palm_x, fy), (-side * reach, fy + g.uniform(-3, 3)), finger_w)
    ty = yc + end * g.uniform(10, 16)  # the thumb, along the target from the palm
    mask |= cv.segment((palm_x, yc), (side * g.uniform(0, w / 3), ty), finger_w * 1.1)
    skin = g.uniform(*_SKIN)
    img = np.where(mask, skin, 1.0).astype(np.float32)
    img = ndimage.gaussian_filter(img, 0.8 * os_, mode="nearest")
    alpha = ndimage.gaussian_filter(mask.astype(np.float32), 0.8 * os_)
    return img, np.clip(alpha, 0.0, 1.0)


def compose_scene(
    name: str,
    instance: int,
    pose: str,
    seed: int,
    rng: np.random.Generator,
    config: ClutterConfig | None = None,
) -> tuple[ObjectTexture, np.ndarray, dict[str, Any]]:
    """One cluttered scene around a target (module notes).

    Returns
    -------
    (texture, target_mask, contents)
        The scene as an :class:`ObjectTexture` whose ``extent`` is the target's (its ``draw_extent`` the
        whole canvas); a bool mask, same shape as ``texture.image``, of the pixels where the target is visible;
        and a JSON-able description of what the scene holds.
    """
    cfg = config or ClutterConfig()
    os_ = cfg.oversample
    target = _object(name, instance, pose, seed)
    scale = float(rng.uniform(*cfg.scale_range))
    half = cfg.half_px / scale  # the canvas covers the view at this distance
    cv = _Canvas(os_, half)
    # the table: a grey surface with printed streaks and blotches, then maybe its edge and the darker floor
    n = cv.img.shape[0]
    base = rng.uniform(0.6, 0.85)
    noise = ndimage.gaussian_filter(rng.standard_normal((n, n)).astype(np.float32), (3.0 * os_, 12.0 * os_))
    noise /= max(float(np.abs(noise).max()), 1e-6)
    grain = ndimage.rotate(noise, rng.uniform(0, 180), reshape=False, mode="reflect")
    table = base + 0.5 * cfg.texture_contrast * grain
    edge = bool(rng.random() < cfg.p_edge)
    contents: dict[str, Any] = {"scene": "cluttered", "scale": round(scale, 4), "table_edge": edge, "others": []}
    if edge:
        a = np.radians(rng.uniform(0, 180))
        d = rng.uniform(0.35, 0.9) * 64.0 / scale * rng.choice([-1.0, 1.0])
        beyond = (cv.x * np.cos(a) + cv.y * np.sin(a)) > d
        table = np.where(beyond, rng.uniform(0.15, 0.35), table)
        # the edge's normal is at a from +x, so the edge itself runs at a from +y (counter-clockwise): its axis
        contents["table_edge_deg"] = round(((float(np.degrees(a)) + 90.0) % 180.0) - 90.0, 2)
    img = ndimage.gaussian_filter(table.astype(np.float32), 0.6 * os_)
    x0, x1, y0, y1 = target.extent
    size = max(x1 - x0, y1 - y0)
    n_others = int(rng.integers(0, cfg.max_others + 1))
    placed = []
    for _ in range(n_others):
        other = str(rng.choice([c for c in CLASSES if c != name]))
        inst = int(rng.integers(0, 3))
        opose = str(rng.choice(POSES))
        tex = _object(other, inst, opose, seed)
        direction = rng.uniform(0, 2 * np.pi)
        dist = rng.uniform(0.45, 1.3) * size
        oscale = rng.uniform(0.6, 1.1)
        ang = rng.uniform(-90, 90)
        ox, oy = dist * np.cos(direction), dist * np.sin(direction)
        placed.append((tex, ox, oy, ang, oscale))
        contents["others"].append({"class": other, "instance": inst, "pose": opose, "x_px": round(float(ox), 2),
                                   "y_px": round(float(oy), 2), "angle_deg": round(float(ang), 2),
                                   "scale": round(float(oscale), 3)})
    # painter's order: objects behind the target, the target, objects in front (they may cover part of it), hand
    front = rng.random(len(placed)) < 0.3
    for (tex, ox, oy, ang, osc), f in zip(placed, front):
        if not f:
            _paste(img, tex, os_, half, ox, oy, ang, osc)
    target_alpha = _paste(img, target, os_, half, 0.0, 0.0, 0.0, 1.0)
    visible = target_alpha
    for (tex, ox, oy, ang, osc), f, info in zip(placed, front, contents["others"]):
        info["in_front"] = bool(f)
        if f:
            al = _paste(img, tex, os_, half, ox, oy, ang, osc)
            visible = visible * (1.0 - al)
    hand = bool(rng.random() < cfg.p_hand)
    contents["hand"] = hand
    if hand:
        h_img, h_alpha = _hand(rng, os_, half, target.extent)
        img = img * (1.0 - h_alpha) + h_alpha * h_img
        visible = visible * (1.0 - h_alpha)
    img = np.clip(img, 0.0, 1.0).astype(np.float32)
    # the texture's own scale is the clean one: the trajectory's scale multiplies it (see simulate_recording)
    scene = ObjectTexture(img, os_, target.extent, draw_extent=(-half, half, -half, half))
    return scene, visible > 0.5, contents
