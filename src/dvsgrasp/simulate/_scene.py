"""The scene: an object on a white table seen by a DVS on the wrist of an approaching, turning hand.

Motion model
------------
The camera rides on the wrist, so the object moves in the image as the hand does:

- **orientation** — the wrist is held at ``rotation_deg`` from the grasp-appropriate orientation,
  with a small wobble (``wobble_deg``, 1–3 Hz) as a hand holds a pose;
- **sway** — the hand's translation in the image plane: per axis a sum of two sinusoids (1.5–4 Hz)
  of random phase, scaled so that the r.m.s. image speed is ``speed_px_s``;
- **tremor** — physiological tremor, 8–12 Hz, ``tremor_px`` amplitude;
- **approach** — the hand closes in, so the object grows by ``approach_per_s`` per second; or, with
  ``time_to_contact_s`` τ, as a real reach looms: the image scale is ``s0 / (1 − t/τ)`` (the distance falls at a
  constant speed and reaches zero at τ), until it has grown ``MAX_APPROACH_GROWTH`` times (40 cm to 10 cm).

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

__all__ = ["MotionConfig", "wrap_angle", "simulate_recording", "recording_seed", "MAX_APPROACH_GROWTH"]

#: With ``MotionConfig.time_to_contact_s``: a recording ends, at the latest, once the image has grown this many
#: times during the approach (a reach from 40 cm to 10 cm).
MAX_APPROACH_GROWTH = 4.0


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
        Relative growth of the object's image per second as the hand approaches (linear; the default's slow drift).
    time_to_contact_s : float, optional
        A real reach instead (ours; docs/simulator.md): the distance falls at a constant speed and would reach
        zero after this many seconds, so the image scale is ``s0 / (1 − t / time_to_contact_s)`` — it grows ever
        faster, as a looming object does — and ``approach_per_s`` is not used. The recording ends, at the
        latest, once the scale has grown :data:`MAX_APPROACH_GROWTH` times.
    scale_range : (float, float)
        The object's initial scale (viewing distance) is drawn from this range.
    max_offset_px : float
        The object's centre starts up to this far from the sensor's centre (kept inside the view).
    """

    frame_rate_hz: float = 1000.0
    speed_px_s: float = 140.0
    tremor_px: float = 0.3
    wobble_deg: float = 1.5
    approach_per_s: float = 0.15
    scale_range: tuple[float, float] = (0.92, 1.05)
    max_offset_px: float = 10.0
    time_to_contact_s: float | None = None

    def __post_init__(self) -> None:
        if self.frame_rate_hz < 1000:
            raise ValueError(f"frame_rate_hz must be >= 1000 (got {self.frame_rate_hz}): the pixel model interpolates linearly between frames")
        if self.speed_px_s <= 0:
            raise ValueError("speed_px_s must be positive: a still object gives no events")
        if self.time_to_contact_s is not None and not (
                self.time_to_contact_s * (1.0 - 1.0 / MAX_APPROACH_GROWTH) * self.frame_rate_hz >= 1.0):
            raise ValueError(f"time_to_contact_s must be None or long enough for one frame of the reach "
                             f"(>= {1.0 / ((1.0 - 1.0 / MAX_APPROACH_GROWTH) * self.frame_rate_hz):.4f} s at "
                             f"{self.frame_rate_hz:g} Hz), got {self.time_to_contact_s}")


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
        tau = self.m.time_to_contact_s
        if tau is None:
            scale = self.s0 * (1.0 + self.m.approach_per_s * t1)
        else:  # looming: the distance falls linearly to zero at tau (the recording stops well before it)
            scale = self.s0 / np.maximum(1.0 - t1 / tau, 1.0 / MAX_APPROACH_GROWTH)
        return cx, cy, theta, scale


def _bbox(texture: ObjectTexture, cx: np.ndarray, cy: np.ndarray, theta: np.ndarray, scale: np.ndarray) -> np.ndarray:
    """Sensor-pixel bounding box (x0, x1, y0, y1) of what is drawn over the given poses."""
    x0, x1, y0, y1 = texture.drawn
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    a = np.deg2rad(theta)[:, None]
    c, s = np.cos(a), np.sin(a)
    px = cx[:, None] + scale[:, None] * (c * corners[:, 0] - s * corners[:, 1])
    py = cy[:, None] + scale[:, None] * (s * corners[:, 0] + c * corners[:, 1])
    return np.array([px.min(), px.max(), py.min(), py.max()])


def _sample(texture: ObjectTexture, cx: Any, cy: Any, theta: Any, scale: Any,
            px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Reflectance at sensor points ``(px, py)`` (pixel centres, y up) for poses: bilinear resample.

    Pose parameters and points broadcast against each other (e.g. poses (F, 1) × points (1, P)).
    The texture has a white margin, so clipping coordinates to it samples white outside the object.
    """
    a = np.deg2rad(theta)
    k = texture.oversample / np.asarray(scale, dtype=np.float64)
    kc, ks = k * np.cos(a), k * np.sin(a)
    cr, cc = texture.center
    n = texture.image.shape[0]
    # object coordinates u = R(−θ)·(p − centre)/scale, then texture row/col (affine in px, py)
    f32 = np.float32
    row = f32(1) * kc * py - ks * px + (cr - kc * cy + ks * cx)
    col = f32(1) * kc * px + ks * py + (cc - kc * cx - ks * cy)
    row = np.clip(row.astype(f32, copy=False), 0.0, n - 1.001)
    col = np.clip(col.astype(f32, copy=False), 0.0, n - 1.001)
    r0 = row.astype(np.int32)
    c0 = col.astype(np.int32)
    fr = row - r0
    fc = col - c0
    flat = texture.image.ravel()
    i = r0 * n + c0
    v00, v01, v10, v11 = flat[i], flat[i + 1], flat[i + n], flat[i + (n + 1)]
    top = v00 + fc * (v01 - v00)
    bottom = v10 + fc * (v11 - v10)
    return top + fr * (bottom - top)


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
    track_pixels: bool = True,
    target_mask: np.ndarray | None = None,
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
    track_pixels : bool
        Simulate only the pixels the motion can change (default). False runs every pixel in every
        frame: several times slower, for checking that the shortcut changes nothing that matters.
    target_mask : ndarray of bool, optional
        For a scene: the texture's pixels where the target is visible. Then ``meta["target_events"]`` says, per
        event, whether it lies on the target (within one sensor pixel of it) when it fired.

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
    if motion.time_to_contact_s is not None:  # a reach ends once the image has grown MAX_APPROACH_GROWTH times
        max_frames = min(max_frames, int(motion.time_to_contact_s * (1.0 - 1.0 / MAX_APPROACH_GROWTH) * 1e6 / dt_us))
    W, H = sensor.width, sensor.height
    # The scene as the sensor last saw it, and the sensor's pixel centres.
    gx, gy = np.meshgrid(np.arange(W, dtype=np.float32) + 0.5, np.arange(H, dtype=np.float32) + 0.5)
    cx, cy, th, sc = traj.at(np.zeros(1))
    scene = _sample(texture, cx[0], cy[0], th[0], sc[0], gx, gy).ravel()
    dvs.reset(scene.reshape(H, W), 0)
    # Frames go in chunks. Per chunk, only the pixels the object's motion can change are simulated:
    # those whose value differs between the chunk's ends, grown by the chunk's largest displacement
    # (so an edge or a thin line that passes a pixel within the chunk is caught), plus any pixel
    # whose photoreceptor has not yet settled. The rest of the array is at rest, which is exact.
    chunk = 8
    t_us = 0
    gxf, gyf = gx.ravel(), gy.ravel()
    prev_pix = np.zeros(0, np.intp)
    mark = np.zeros(W * H, bool)
    all_pix = np.arange(W * H)
    frame_index = 1
    x0, x1, y0, y1 = texture.drawn
    corners = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
    while frame_index <= max_frames:
        idx = np.arange(frame_index, min(frame_index + chunk, max_frames + 1))
        cx, cy, th, sc = traj.at(np.concatenate(([idx[0] - 1], idx)) * dt_us * 1e-6)
        bx0, bx1, by0, by1 = _bbox(texture, cx, cy, th, sc)
        xa, xb = int(np.clip(np.floor(bx0) - 2, 0, W)), int(np.clip(np.ceil(bx1) + 2, 0, W))
        ya, yb = int(np.clip(np.floor(by0) - 2, 0, H)), int(np.clip(np.ceil(by1) + 2, 0, H))
        if xb > xa and yb > ya:
            bgx, bgy = gx[ya:yb, xa:xb], gy[ya:yb, xa:xb]
            box_idx = (np.arange(ya, yb)[:, None] * W + np.arange(xa, xb)[None, :])
            end = _sample(texture, cx[-1], cy[-1], th[-1], sc[-1], bgx, bgy)
            changed = np.abs(end - scene[box_idx]) > 1e-4
            # largest displacement of the object's corners over the chunk
            a = np.deg2rad(th)[:, None]
            pxs = cx[:, None] + sc[:, None] * (np.cos(a) * corners[:, 0] - np.sin(a) * corners[:, 1])
            pys = cy[:, None] + sc[:, None] * (np.sin(a) * corners[:, 0] + np.cos(a) * corners[:, 1])
            reach = int(np.ceil(np.hypot(np.ptp(pxs, axis=0), np.ptp(pys, axis=0)).max())) + 1
            active = ndimage.binary_dilation(changed, iterations=reach) if changed.any() else changed
            active |= ~dvs.settled(scene[box_idx], box_idx)
            pix = box_idx[active]
        else:
            pix = np.zeros(0, np.intp)
        if len(prev_pix):  # pixels left behind by the box whose photoreceptor is still catching up
            behind = prev_pix[~dvs.settled(scene[prev_pix], prev_pix)]
            if len(behind):
                mark[pix] = True
                mark[behind] = True
                pix = np.flatnonzero(mark)
                mark[pix] = False
        if not track_pixels:
            pix = all_pix
        prev_pix = pix
        apx, apy = gxf[pix], gyf[pix]
        times = idx * dt_us
        t_us = int(times[-1])
        values = _sample(texture, cx[1:, None], cy[1:, None], th[1:, None], sc[1:, None], apx[None], apy[None])
        dvs.step_many(values, times, pix)
        if len(pix):
            scene[pix] = values[-1]
        if xb > xa and yb > ya:
            mark[pix] = True  # the simulated pixels already hold their last value
            inside = ~mark[box_idx]
            mark[pix] = False
            scene[box_idx[inside]] = end[inside]
        frame_index = int(idx[-1]) + 1
        if dvs.n_signal >= min_events:
            break
    events = dvs.finish()
    extra: dict[str, Any] = {}
    if target_mask is not None:
        extra["target_events"] = _on_target(texture, target_mask, traj, events)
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
        **extra,
    }
    return Recording(events, W, H, format="sim", meta=meta)


def _on_target(texture: ObjectTexture, target_mask: np.ndarray, traj: _Trajectory, events: np.ndarray) -> np.ndarray:
    """Per event: does its pixel centre lie on the target (grown by one sensor pixel) at its time?"""
    grown = ndimage.binary_dilation(target_mask, iterations=max(1, texture.oversample))
    cx, cy, th, sc = traj.at(events["t"].astype(np.float64) * 1e-6)
    px = events["x"].astype(np.float64) + 0.5
    py = events["y"].astype(np.float64) + 0.5
    a = np.deg2rad(th)
    k = texture.oversample / sc
    cr, cc = texture.center
    # the inverse of the pose, as _sample does it: object coordinates, then the texture's row and column
    row = cr + k * (-np.sin(a) * (px - cx) + np.cos(a) * (py - cy))
    col = cc + k * (np.cos(a) * (px - cx) + np.sin(a) * (py - cy))
    n = grown.shape[0]
    r = np.clip(np.rint(row).astype(np.intp), 0, n - 1)
    c = np.clip(np.rint(col).astype(np.intp), 0, n - 1)
    return grown[r, c]
