"""The scene: an object on a white table seen by a DVS on the wrist of an approaching, turning hand.

Motion model
------------
The camera rides on the wrist, so the object moves in the image as the hand does:

- **orientation** — the wrist is held at ``rotation_deg`` from the grasp-appropriate orientation,
  with a small wobble (``wobble_deg``, 1–3 Hz) as a hand holds a pose;
- **sway** — the hand's translation in the image plane: per axis a sum of two sinusoids (1.5–4 Hz)
  of random phase, scaled so that the r.m.s. image speed is ``speed_px_s``;
- **tremor** — physiological tremor, 8–12 Hz, ``tremor_px`` amplitude;
- **approach** — the hand closes in, so the object grows by ``approach_per_s`` per second.

Rendering is cheap by design: each object is drawn once, supersampled and optically blurred
(:func:`~dvsgrasp.simulate._objects.render_object`); every frame (``frame_rate_hz``, ≥ 1 kHz) is one
bilinear affine resample of that texture, computed only over the block of pixels the object can
touch (the white background elsewhere does not change, so those pixels stay at rest).

Convention
----------
``rotation_deg`` and the ground-truth axis follow the project's angle convention: degrees from the
sensor's +y axis, counter-clockwise positive; an object drawn with its grasp axis along +y and
rotated by θ has its axis at ``wrap(θ)`` in [−90, 90).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import ndimage

from ..events import Recording
from ._objects import CLASSES, ObjectTexture, render_object
from ._sensor import DvsSensor, SensorConfig

__all__ = ["MotionConfig", "wrap_angle", "simulate_recording", "recording_seed"]


def wrap_angle(deg: float) -> float:
    """An axis angle wrapped to [−90, 90) degrees."""
    return float((deg + 90.0) % 180.0 - 90.0)


@dataclass(frozen=True)
class MotionConfig:
    """How the hand (and so the object in the image) moves during a recording.

    Parameters
    ----------
    frame_rate_hz : float
        Rendering rate (≥ 1 kHz so that the pixel model's linear interpolation holds).
    speed_px_s : float
        R.m.s. image speed of the hand's sway (px/s).
    tremor_px : float
        Amplitude of the 8–12 Hz tremor (px).
    wobble_deg : float
        Amplitude of the wrist's rotational wobble (degrees) about ``rotation_deg``.
    approach_per_s : float
        Relative growth of the object's image per second as the hand approaches.
    scale_range : (float, float)
        The object's initial scale (viewing distance) is drawn from this range.
    max_offset_px : float
        The object's centre starts up to this far from the sensor's centre (kept inside the view).
    """

    frame_rate_hz: float = 1000.0
    speed_px_s: float = 110.0
    tremor_px: float = 0.3
    wobble_deg: float = 1.5
    approach_per_s: float = 0.15
    scale_range: tuple[float, float] = (0.92, 1.05)
    max_offset_px: float = 10.0

    def __post_init__(self) -> None:
        if self.frame_rate_hz < 1000:
            raise ValueError(f"frame_rate_hz must be >= 1000 (got {self.frame_rate_hz}): the pixel model interpolates linearly between frames")
        if self.speed_px_s <= 0:
            raise ValueError("speed_px_s must be positive: a still object gives no events")


def recording_seed(seed: int, name: str, instance: int, pose: str, rotation_deg: float) -> list[int]:
    """The entropy that seeds one recording's motion and noise (a pure function of its identity)."""
    return [int(seed), 3, CLASSES.index(name), int(instance), int(pose == "back"), int(round(rotation_deg * 1000)) + 10**6]


class _Trajectory:
    """Pose of the object in the image as a function of time (seconds)."""

    def __init__(self, rng: np.random.Generator, motion: MotionConfig, rotation_deg: float, texture: ObjectTexture,
                 sensor: SensorConfig) -> None:
        self.theta0 = rotation_deg
        self.m = motion
        self.s0 = rng.uniform(*motion.scale_range)
        x0, x1, y0, y1 = texture.extent
        radius = float(np.hypot(max(-x0, x1), max(-y0, y1))) * self.s0
        room_x = max(0.0, sensor.width / 2 - radius * 0.8 - 2)
        room_y = max(0.0, sensor.height / 2 - radius * 0.8 - 2)
        self.c0 = np.array([
            sensor.width / 2 + rng.uniform(-1, 1) * min(motion.max_offset_px, room_x),
            sensor.height / 2 + rng.uniform(-1, 1) * min(motion.max_offset_px, room_y),
        ])
        self.f = rng.uniform(1.5, 4.0, size=(2, 2))  # (axis, component)
        self.ph = rng.uniform(0, 2 * np.pi, size=(2, 2))
        v = motion.speed_px_s / np.sqrt(2.0)  # per component: r.m.s. of the total = speed
        self.amp = v / (2 * np.pi * self.f)
        self.ft = rng.uniform(8.0, 12.0, size=2)
        self.pht = rng.uniform(0, 2 * np.pi, size=2)
        self.fw, self.phw = rng.uniform(1.0, 3.0), rng.uniform(0, 2 * np.pi)

    def at(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Centre x, centre y (px), angle (deg) and scale at times ``t`` (s)."""
        t = np.asarray(t, dtype=np.float64)[:, None]
        sway = (self.amp[None] * np.sin(2 * np.pi * self.f[None] * t[..., None] + self.ph[None])).sum(-1)
        sway -= (self.amp * np.sin(self.ph)).sum(-1)  # start at c0
        trem = self.m.tremor_px * np.sin(2 * np.pi * self.ft[None] * t + self.pht[None])
        cx = self.c0[0] + sway[:, 0] + trem[:, 0]
        cy = self.c0[1] + sway[:, 1] + trem[:, 1]
        t1 = t[:, 0]
        theta = self.theta0 + self.m.wobble_deg * np.sin(2 * np.pi * self.fw * t1 + self.phw)
        scale = self.s0 * (1.0 + self.m.approach_per_s * t1)
        return cx, cy, theta, scale


def _bbox(texture: ObjectTexture, cx: np.ndarray, cy: np.ndarray, theta: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Sensor-pixel bounding box (x0, x1, y0, y1) of the object over the given poses."""
    x0, x1, y0, y1 = texture.extent
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    a = np.deg2rad(theta)[:, None]
    c, s = np.cos(a), np.sin(a)
    px = cx[:, None] + scale[:, None] * (c * corners[:, 0] - s * corners[:, 1])
    py = cy[:, None] + scale[:, None] * (s * corners[:, 0] + c * corners[:, 1])
    return np.array([px.min(), px.max(), py.min(), py.max()])


def _render(texture: ObjectTexture, cx: float, cy: float, theta: float, scale: float,
            rows: slice, cols: slice) -> np.ndarray:
    """Reflectance of the sensor pixels ``[rows, cols]`` (pixel centres, y up) for one pose."""
    a = np.deg2rad(theta)
    k = texture.oversample / scale
    c, s = np.cos(a), np.sin(a)
    cr, cc = texture.center
    dx0 = cols.start + 0.5 - cx
    dy0 = rows.start + 0.5 - cy
    matrix = np.array([[k * c, -k * s], [k * s, k * c]])
    offset = np.array([k * (-s * dx0 + c * dy0) + cr, k * (c * dx0 + s * dy0) + cc])
    shape = (rows.stop - rows.start, cols.stop - cols.start)
    return ndimage.affine_transform(texture.image, matrix, offset, output_shape=shape, order=1,
                                    mode="constant", cval=1.0, prefilter=False)


def simulate_recording(
    name: str,
    instance: int = 0,
    pose: str = "front",
    rotation_deg: float = 0.0,
    seed: int = 0,
    *,
    min_events: int = 8000,
    max_duration_s: float = 3.0,
    sensor: SensorConfig | None = None,
    motion: MotionConfig | None = None,
    texture: ObjectTexture | None = None,
) -> Recording:
    """Simulate one recording: an object instance in a pose, the wrist at ``rotation_deg``.

    The scene is rendered frame by frame until the sensor has emitted ``min_events`` signal events
    (so a recording holds at least ``min_events // 2000`` full 2000-event windows) or
    ``max_duration_s`` has passed; background activity is then added over the whole duration.

    Parameters
    ----------
    name, instance, pose
        The object (see :data:`~dvsgrasp.simulate.CLASSES`), its instance number and side.
    rotation_deg : float
        The wrist's rotation from the grasp-appropriate orientation = the object's axis angle in the
        image (degrees from +y, CCW positive, before wrapping to [−90, 90)).
    seed : int
        Benchmark seed. The sensor's fixed pattern (threshold mismatch, hot pixels) depends on it
        alone — one camera for the whole benchmark; motion and noise also on the recording's identity.
    min_events : int
        Signal events to collect before stopping.
    max_duration_s : float
        Upper bound on the recording's length.
    sensor, motion : optional
        Sensor and motion parameters (defaults: :class:`SensorConfig`, :class:`MotionConfig`).
    texture : ObjectTexture, optional
        A pre-rendered texture of this object (saves rendering it again for each rotation).

    Returns
    -------
    Recording
        128 × 128 events sorted by ``t`` (µs, from 0), ``format="sim"``; ``meta`` holds the class,
        instance, pose, rotation, ground-truth ``axis_deg`` and ``duration_us``.

    Raises
    ------
    ValueError
        Unknown class or pose, or non-positive ``min_events``.
    """
    sensor = sensor or SensorConfig()
    motion = motion or MotionConfig()
    if min_events <= 0:
        raise ValueError(f"min_events must be positive, got {min_events}")
    if texture is None:
        texture = render_object(name, instance, pose, seed)
    rng = np.random.default_rng(recording_seed(seed, name, instance, pose, rotation_deg))
    traj = _Trajectory(rng, motion, rotation_deg, texture, sensor)
    dvs = DvsSensor(sensor, seed=[int(seed), 4], noise_seed=rng.integers(2**63 - 1))

    dt_us = int(round(1e6 / motion.frame_rate_hz))
    max_frames = int(max_duration_s * 1e6 / dt_us)
    chunk = 16
    W, H = sensor.width, sensor.height
    prev_box = None
    t_us = 0
    started = False
    frame_index = 0
    while frame_index <= max_frames:
        idx = np.arange(frame_index, min(frame_index + chunk, max_frames + 1))
        cx, cy, th, sc = traj.at(idx * dt_us * 1e-6)
        box = _bbox(texture, cx, cy, th, sc)
        both = box if prev_box is None else np.array([min(box[0], prev_box[0]), max(box[1], prev_box[1]),
                                                      min(box[2], prev_box[2]), max(box[3], prev_box[3])])
        prev_box = box
        x0 = int(np.clip(np.floor(both[0]) - 2, 0, W))
        x1 = int(np.clip(np.ceil(both[1]) + 2, 0, W))
        y0 = int(np.clip(np.floor(both[2]) - 2, 0, H))
        y1 = int(np.clip(np.ceil(both[3]) + 2, 0, H))
        rows, cols = slice(y0, max(y1, y0 + 1)), slice(x0, max(x1, x0 + 1))
        for j, i in enumerate(idx):
            t_us = int(i) * dt_us
            if not started:
                full = _render(texture, cx[j], cy[j], th[j], sc[j], slice(0, H), slice(0, W))
                dvs.reset(full, t_us)
                started = True
                continue
            frame = _render(texture, cx[j], cy[j], th[j], sc[j], rows, cols)
            dvs.step(frame, t_us, region=(rows, cols))
        frame_index = int(idx[-1]) + 1
        if dvs.n_signal >= min_events:
            break
    events = dvs.finish()
    meta: dict[str, Any] = {
        "simulator": "dvsgrasp.simulate",
        "class": name,
        "instance": int(instance),
        "pose": pose,
        "rotation_deg": float(rotation_deg),
        "axis_deg": wrap_angle(rotation_deg),
        "seed": int(seed),
        "duration_us": int(t_us),
        "n_signal": int(dvs.n_signal),
    }
    return Recording(events, W, H, format="sim", meta=meta)
