"""The DVS pixel model: rendered intensity frames in, address-events out.

The model follows the DVS128 pixel (Lichtsteiner, Posch & Delbruck, IEEE JSSC 43(2), 2008) and the
way ESIM and v2e emulate it, reduced to what a 128 × 128 array needs, and vectorised over pixels:

1. **Photoreceptor.** The pixel sees the log of the intensity, ``L = ln(I + I_dark)``. The
   logarithmic front end is what gives the 120 dB range; ``I_dark`` (the photodiode dark current,
   relative to the white background = 1) keeps black from being −∞.
2. **Finite bandwidth.** The photoreceptor is a first-order low-pass whose cut-off frequency grows
   with the photocurrent: ``f_3dB(I) = cutoff_hz · max(I, 0.05)`` (bright pixels are fast, dark ones
   slow — the reason edges of dark objects trail). It is integrated exactly for a signal that is
   constant over one frame interval.
3. **Change detector.** Each pixel remembers the (filtered) log intensity at its last event. When the
   filtered value has moved by ``k`` ON (or OFF) thresholds since then, it emits ``k`` events, the
   ``j``-th at the moment the linearly interpolated signal crosses ``memory ± j·C`` — so one frame
   can give several events per pixel with timestamps *between* frames, and frames at ≥ 1 kHz keep
   that interpolation faithful for hand-held motion. The thresholds ``C_on``, ``C_off`` differ from
   pixel to pixel (Gaussian mismatch, ``threshold_mismatch``).
4. **Refractory period.** After an event the pixel is held in reset for ``refractory_us``; crossings
   during that time are lost (the memory still follows the signal, as the held reset does).
5. **Background activity.** Junction leakage makes every pixel emit ON events at ``leak_rate_hz``
   (Poisson), shot noise emits ON and OFF events at ``shot_noise_rate_hz`` and a few ``hot_pixels``
   fire at ``hot_pixel_rate_hz``. Noise events are independent of the signal; one that falls within
   the refractory period of another event of its pixel is dropped, so the final stream respects the
   refractory period everywhere.

Convention
----------
Frames are arrays ``frame[y, x]`` of linear intensity relative to the white background (1.0), y up
(row 0 is the bottom row), as :mod:`dvsgrasp.events` states. Times are integer microseconds.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Iterable

import numpy as np

from ..events import EVENT_DTYPE, Recording

__all__ = ["SensorConfig", "DvsSensor", "simulate_events"]


@dataclass(frozen=True)
class SensorConfig:
    """Parameters of the DVS pixel array, with their physical meaning.

    The defaults describe a DVS128 under indoor light, grounded in Lichtsteiner et al. 2008 and
    tuned within those bounds against the real DVS128 pen recordings (``docs/realism.md``).

    Parameters
    ----------
    width, height : int
        Pixel array size (DVS128: 128 × 128).
    threshold_on, threshold_off : float
        Mean ON / OFF contrast threshold, as a change of natural-log intensity. The DVS128 paper
        reports thresholds settable down to ~10 % contrast and uses ~15 %; ON and OFF are set by
        separate biases and are rarely equal. The defaults (0.21 ≈ 23 % ON, 0.29 ≈ 34 % OFF, mean
        0.25) are within typical jAER bias settings and reproduce the real DVS128 pen recordings'
        2–3 events per edge pixel and their ON-heavy polarity balance (``docs/realism.md``).
    threshold_mismatch : float
        Pixel-to-pixel standard deviation of the thresholds (log units). DVS128: 2.1 % contrast.
    refractory_us : int
        Time a pixel is held in reset after each event (µs). A bias setting; ~100 µs–1 ms in practice.
    cutoff_hz : float
        Photoreceptor −3 dB bandwidth at the white background's intensity. The DVS128 reaches ~3 kHz
        in bright light; indoors (a few hundred lux) a few hundred Hz.
    dark_intensity : float
        Photodiode dark current relative to the white background (sets the floor of the log).
    leak_rate_hz : float
        Leak ON events per pixel per second (background activity; DVS128 order 0.1 Hz at room temperature).
    shot_noise_rate_hz : float
        Shot-noise events per pixel per second, half ON, half OFF.
    hot_pixels : int
        Number of hot pixels (placed at random, fixed per seed).
    hot_pixel_rate_hz : float
        Mean event rate of a hot pixel (each one drawn ±50 % around it), half ON, half OFF.
    """

    width: int = 128
    height: int = 128
    threshold_on: float = 0.21
    threshold_off: float = 0.29
    threshold_mismatch: float = 0.021
    refractory_us: int = 300
    cutoff_hz: float = 300.0
    dark_intensity: float = 1e-4
    leak_rate_hz: float = 0.08
    shot_noise_rate_hz: float = 0.04
    hot_pixels: int = 3
    hot_pixel_rate_hz: float = 12.0

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0:
            raise ValueError(f"sensor size must be positive, got {self.width}x{self.height}")
        if min(self.threshold_on, self.threshold_off) <= 0:
            raise ValueError("contrast thresholds must be positive")
        if self.threshold_mismatch < 0 or self.refractory_us < 0 or self.cutoff_hz <= 0:
            raise ValueError("threshold_mismatch and refractory_us must be >= 0, cutoff_hz > 0")
        if min(self.leak_rate_hz, self.shot_noise_rate_hz, self.hot_pixel_rate_hz) < 0 or self.hot_pixels < 0:
            raise ValueError("noise rates and the hot-pixel count must be >= 0")

    def noiseless(self) -> "SensorConfig":
        """The same sensor without background activity or hot pixels (for tests and figures)."""
        return replace(self, leak_rate_hz=0.0, shot_noise_rate_hz=0.0, hot_pixels=0)


class DvsSensor:
    """A DVS pixel array with state: feed it frames in time order, collect events.

    Parameters
    ----------
    config : SensorConfig
        The array's parameters.
    seed : int or sequence of int
        Seeds the chip's fixed pattern: threshold mismatch and hot pixels.
    noise_seed : int or sequence of int, optional
        Seeds what differs between recordings with the same chip: the pixels' initial phase and
        the background activity (default: derived from ``seed``).

    Notes
    -----
    ``reset(frame, t_us)`` puts every pixel at rest on the first frame (its memory a random fraction
    of a threshold away from the signal, as in an array that has been running for a while);
    ``step(frame, t_us)`` advances by one frame and returns that interval's signal events;
    ``finish()`` adds the background activity for the whole time fed, enforces the refractory period
    on the noise, and returns the sorted event array. ``step`` may be given a ``region`` (row and
    column slices) or a list of ``pixels`` when the rest of the frame is known not to change: the
    other pixels are then left at rest, which is exact for them and much faster for a small object
    on a white background; ``step_many`` runs several such frames at once.

    Attributes
    ----------
    threshold_on, threshold_off : ndarray, shape (height * width,)
        Each pixel's thresholds (log units), flat: index ``y * width + x``.
    hot_pixels : ndarray of int
        Flat indices of the hot pixels; ``hot_rates_hz`` their rates.
    n_signal : int
        Signal (non-noise) events emitted since :meth:`reset`.
    """

    def __init__(
        self,
        config: SensorConfig | None = None,
        seed: int | Iterable[int] = 0,
        noise_seed: int | Iterable[int] | None = None,
    ) -> None:
        self.config = config or SensorConfig()
        c = self.config
        fixed = np.random.default_rng(seed)
        shape = c.height * c.width  # the state is kept flat: index y * width + x
        # The fixed pattern of this chip. Threshold mismatch: Gaussian, clipped so that no pixel has a
        # (non-physical) near-zero threshold.
        floor = 0.2 * min(c.threshold_on, c.threshold_off)
        self.threshold_on = np.maximum(c.threshold_on + c.threshold_mismatch * fixed.standard_normal(shape), floor)
        self.threshold_off = np.maximum(c.threshold_off + c.threshold_mismatch * fixed.standard_normal(shape), floor)
        n_hot = min(c.hot_pixels, c.width * c.height)
        self.hot_pixels = fixed.choice(c.width * c.height, size=n_hot, replace=False)
        self.hot_rates_hz = c.hot_pixel_rate_hz * fixed.uniform(0.5, 1.5, n_hot)
        # What changes from one recording to the next: the pixels' phase and the noise.
        self._rng = np.random.default_rng(fixed.integers(2**63 - 1) if noise_seed is None else noise_seed)
        self._phase = self._rng.random(shape)
        self._noise_seed = int(self._rng.integers(2**63 - 1))
        self._filtered: np.ndarray | None = None
        self._memory: np.ndarray | None = None
        self._last_us: np.ndarray | None = None
        self._t_us: int | None = None
        self._t0_us: int | None = None
        self._chunks: list[np.ndarray] = []
        self.n_signal = 0

    # -- photoreceptor ------------------------------------------------------------------------------
    def log_intensity(self, frame: np.ndarray) -> np.ndarray:
        """``ln(I + I_dark)`` of a frame of linear intensities (white background = 1)."""
        return np.log(np.maximum(frame, 0.0) + self.config.dark_intensity)

    def _check(self, frame: np.ndarray) -> None:
        c = self.config
        if frame.shape != (c.height, c.width):
            raise ValueError(f"frame has shape {frame.shape}, the sensor is {c.height} rows x {c.width} columns")

    def reset(self, frame: np.ndarray, t_us: int) -> None:
        """Start at time ``t_us`` with every pixel at rest on ``frame`` (shape ``(height, width)``)."""
        frame = np.asarray(frame, dtype=np.float64)
        self._check(frame)
        log = self.log_intensity(frame).ravel()
        self._filtered = log
        # memory = signal − d with d uniform in (−C_off, C_on): the pixels start at random phase.
        d = self._phase * (self.threshold_on + self.threshold_off) - self.threshold_off
        self._memory = log - 0.999 * d
        self._last_us = np.full(log.shape, np.iinfo(np.int64).min // 2, dtype=np.int64)
        self._t_us = int(t_us)
        self._t0_us = int(t_us)
        self._chunks = []
        self.n_signal = 0

    def step(
        self,
        frame: np.ndarray,
        t_us: int,
        region: tuple[slice, slice] | None = None,
        pixels: np.ndarray | None = None,
    ) -> int:
        """Advance to time ``t_us`` where the scene is ``frame``; return the number of new signal events.

        Parameters
        ----------
        frame : ndarray
            Linear intensity (white background = 1): shape (height, width); or the shape of
            ``region``; or, with ``pixels``, one value per listed pixel.
        t_us : int
            Time of the frame (µs), later than the previous one.
        region : (slice, slice), optional
            Rows and columns that ``frame`` covers; pixels outside stay at rest.
        pixels : array of int, optional
            Flat pixel indices (``y * width + x``, distinct) that ``frame`` gives values for; the
            others stay at rest.

        Raises
        ------
        ValueError
            Called before :meth:`reset`, time not increasing, or a frame of the wrong shape.
        """
        c = self.config
        frame = np.asarray(frame, dtype=np.float64)
        if pixels is not None:
            idx = np.asarray(pixels, dtype=np.intp)
            if frame.shape != idx.shape:
                raise ValueError(f"{frame.size} values for {idx.size} pixels")
        elif region is not None:
            rows, cols = region
            r = np.arange(c.height)[rows]
            q = np.arange(c.width)[cols]
            if frame.shape != (len(r), len(q)):
                raise ValueError(f"frame has shape {frame.shape}, its region is {(len(r), len(q))}")
            idx = (r[:, None] * c.width + q[None, :]).ravel()
        else:
            self._check(frame)
            idx = np.arange(c.width * c.height)
        return self.step_many(frame.reshape(1, -1), [t_us], idx)

    def step_many(self, frames: np.ndarray, times_us: np.ndarray | list[int], pixels: np.ndarray) -> int:
        """Advance through several frames that change only ``pixels``; return the new signal events.

        Parameters
        ----------
        frames : ndarray, shape (n_frames, n_pixels)
            Linear intensity of the listed pixels in each frame.
        times_us : array of int, shape (n_frames,)
            Frame times (µs), strictly increasing, after the previous frame.
        pixels : array of int, shape (n_pixels,)
            Distinct flat pixel indices ``y * width + x``; the other pixels stay at rest.

        Raises
        ------
        ValueError
            Called before :meth:`reset`, times not increasing, or shapes that do not match.
        """
        if self._filtered is None or self._t_us is None:
            raise ValueError("DvsSensor.step called before reset")
        c = self.config
        idx = np.asarray(pixels, dtype=np.intp)
        frames = np.asarray(frames, dtype=np.float64)
        times = np.asarray(times_us, dtype=np.int64)
        if frames.ndim != 2 or frames.shape != (len(times), len(idx)):
            raise ValueError(f"frames have shape {frames.shape}, expected ({len(times)}, {len(idx)})")
        dts = np.diff(np.concatenate(([self._t_us], times)))
        if len(dts) and dts.min() <= 0:
            k = int(np.argmax(dts <= 0))
            prev = self._t_us if k == 0 else int(times[k - 1])
            raise ValueError(f"frame time {int(times[k])} µs is not after the previous frame ({prev} µs)")
        if len(idx) == 0 or len(times) == 0:
            if len(times):
                self._t_us = int(times[-1])
            return 0
        # Gather the pixels' state once, run the frames on compact arrays, scatter it back.
        filt = self._filtered[idx]
        mem = self._memory[idx]
        last = self._last_us[idx]
        th_on = self.threshold_on[idx]
        th_off = self.threshold_off[idx]
        log = self.log_intensity(frames)
        # First-order low-pass, exact for an input held over each interval; f_3dB ∝ photocurrent.
        gain = -np.expm1(-(2.0 * np.pi * c.cutoff_hz * 1e-6) * np.maximum(frames, 0.05) * dts[:, None])
        t_prev = self._t_us
        total = 0
        for f in range(len(times)):
            new = filt + gain[f] * (log[f] - filt)
            d1 = new - mem
            fire = (d1 >= th_on) | (d1 <= -th_off)
            if fire.any():
                j = np.nonzero(fire)[0]
                total += self._emit(idx, j, filt[j] - mem[j], d1[j], th_on[j], th_off[j], mem, last,
                                    t_prev, int(times[f]))
            filt = new
            t_prev = int(times[f])
        self._filtered[idx] = filt
        self._memory[idx] = mem
        self._last_us[idx] = last
        self._t_us = int(times[-1])
        self.n_signal += total
        return total

    def _emit(self, idx: np.ndarray, j: np.ndarray, d0: np.ndarray, d1: np.ndarray, th_on: np.ndarray,
              th_off: np.ndarray, mem: np.ndarray, last: np.ndarray, t_prev: int, t_now: int) -> int:
        """Events of the firing pixels ``j`` (positions in ``idx``) over one interval; updates mem, last."""
        c = self.config
        dt = t_now - t_prev
        on = d1 > 0
        th = np.where(on, th_on, th_off)
        n_pix = np.floor(np.abs(d1) / th).astype(np.int64)
        mem[j] += np.where(on, n_pix * th, -n_pix * th)
        # The k-th crossing (k = 0..n−1) is at level (k+1)·C from the memory, reached at the time
        # fraction ((k+1)·C − d0)/(d1 − d0) of the interval (linear interpolation between frames).
        slope = np.abs(d1 - d0)  # log change over the interval (> C here)
        step = th / slope * dt  # µs between successive crossings
        signed_d0 = np.where(on, d0, -d0)
        t_first = t_prev + (th - signed_d0) / slope * dt
        # Refractory period, in closed form for evenly spaced crossings: skip to the first crossing at
        # least refractory_us after the pixel's last event, then keep every m-th.
        start = (last[j] + c.refractory_us).astype(np.float64)
        k0 = np.maximum(0.0, np.ceil((start - t_first + 1e-6) / step)).astype(np.int64)
        m = np.maximum(1, np.ceil((c.refractory_us + 1e-6) / step)).astype(np.int64)
        kept = np.maximum(0, -((k0 - n_pix) // m))  # ceil((n − k0)/m), ≥ 0
        total = int(kept.sum())
        if total == 0:
            return 0
        owner = np.repeat(np.arange(len(j)), kept)
        ends = np.cumsum(kept)
        offsets = np.arange(total) - np.repeat(ends - kept, kept)
        k = k0[owner] + offsets * m[owner]
        t = np.minimum(np.floor(t_first[owner] + k * step[owner]).astype(np.int64), t_now)
        pix = idx[j]
        ev = np.empty(total, dtype=EVENT_DTYPE)
        ev["t"] = t
        ev["x"] = pix[owner] % c.width
        ev["y"] = pix[owner] // c.width
        ev["p"] = on[owner]
        self._chunks.append(ev)
        sel = kept > 0
        last[j[sel]] = t[ends[sel] - 1]  # each pixel's last kept event
        return total

    def settled(self, frame: np.ndarray, pixels: np.ndarray, tol: float = 3e-3) -> np.ndarray:
        """Whether each of ``pixels`` (flat indices) has its photoreceptor within ``tol`` (log units) of ``frame``."""
        if self._filtered is None:
            raise ValueError("DvsSensor.settled called before reset")
        return np.abs(self._filtered[pixels] - self.log_intensity(np.asarray(frame, np.float64))) <= tol

    # -- background activity ------------------------------------------------------------------------
    def _noise(self, t0: int, t1: int) -> np.ndarray:
        c = self.config
        rng = np.random.default_rng(self._noise_seed)
        span_s = (t1 - t0) * 1e-6
        n_px = c.width * c.height
        parts = []
        for rate, pol in ((c.leak_rate_hz, 1), (c.shot_noise_rate_hz / 2, 1), (c.shot_noise_rate_hz / 2, 0)):
            counts = rng.poisson(rate * span_s, n_px)
            pix = np.repeat(np.arange(n_px), counts)
            parts.append((pix, np.full(len(pix), pol, np.int8)))
        if len(self.hot_pixels):
            counts = rng.poisson(self.hot_rates_hz * span_s)
            pix = np.repeat(self.hot_pixels, counts)
            parts.append((pix, rng.integers(0, 2, len(pix)).astype(np.int8)))
        pix = np.concatenate([p for p, _ in parts])
        pol = np.concatenate([q for _, q in parts])
        ev = np.empty(len(pix), dtype=EVENT_DTYPE)
        ev["t"] = rng.integers(t0, t1, len(pix), endpoint=True) if t1 > t0 else t0
        ev["x"] = pix % c.width
        ev["y"] = pix // c.width
        ev["p"] = pol
        return ev

    def finish(self) -> np.ndarray:
        """The signal events so far plus background activity over the time fed, sorted by ``t``.

        Raises
        ------
        ValueError
            Called before :meth:`reset`.
        """
        if self._t0_us is None or self._t_us is None:
            raise ValueError("DvsSensor.finish called before reset")
        signal = np.concatenate(self._chunks) if self._chunks else np.empty(0, EVENT_DTYPE)
        noise = self._noise(self._t0_us, self._t_us)
        return merge_with_refractory(signal, noise, self.config)


def merge_with_refractory(signal: np.ndarray, noise: np.ndarray, config: SensorConfig) -> np.ndarray:
    """Merge noise into signal events, dropping noise events that break the refractory period.

    Signal events already respect it (the pixel model enforces it); a noise event is dropped when
    another event of its pixel lies within ``refractory_us`` before or after it. The result is
    sorted by ``t`` (stable: ties keep signal before noise, and signal order).
    """
    w = config.width
    if len(noise) and config.refractory_us > 0:
        allev = np.concatenate([signal, noise])
        is_noise = np.zeros(len(allev), bool)
        is_noise[len(signal):] = True
        pix = allev["y"].astype(np.int64) * w + allev["x"]
        order = np.lexsort((allev["t"], pix))
        pix_s, t_s = pix[order], allev["t"][order]
        same_prev = np.zeros(len(order), bool)
        same_prev[1:] = pix_s[1:] == pix_s[:-1]
        gap_prev = np.full(len(order), np.iinfo(np.int64).max)
        gap_prev[1:] = t_s[1:] - t_s[:-1]
        close_prev = same_prev & (gap_prev < config.refractory_us)
        close_next = np.zeros(len(order), bool)
        close_next[:-1] = close_prev[1:]
        bad = np.zeros(len(allev), bool)
        bad[order] = close_prev | close_next
        keep = ~(bad & is_noise)
        noise = allev[len(signal):][keep[len(signal):]]
    merged = np.concatenate([signal, noise])
    return merged[np.argsort(merged["t"], kind="stable")]


def simulate_events(
    frames: np.ndarray | Iterable[np.ndarray],
    times_us: np.ndarray | Iterable[int],
    config: SensorConfig | None = None,
    seed: int | Iterable[int] = 0,
) -> Recording:
    """Run a DVS over a sequence of frames and return the events as a :class:`~dvsgrasp.Recording`.

    Parameters
    ----------
    frames : ndarray, shape (n, height, width), or an iterable of (height, width) frames
        Linear intensity (white = 1), y up (row 0 is the bottom row).
    times_us : array of int, shape (n,)
        Frame times in µs, strictly increasing. The first frame is the pixels' resting state; events
        come from the changes after it. Use ≥ 1 kHz frames for moving scenes.
    config : SensorConfig, optional
        Sensor parameters (DVS128 defaults).
    seed : int
        Same seed, same frames → the same events, byte for byte.

    Returns
    -------
    Recording
        Events sorted by ``t``, within the sensor, ``format="sim"``.

    Raises
    ------
    ValueError
        Frames and times of different lengths, fewer than one frame, or a frame of the wrong shape.
    """
    config = config or SensorConfig()
    times = np.asarray(list(times_us) if not isinstance(times_us, np.ndarray) else times_us, dtype=np.int64)
    sensor = DvsSensor(config, seed)
    n = 0
    for i, frame in enumerate(frames):
        if i >= len(times):
            raise ValueError(f"more frames than times ({len(times)})")
        if i == 0:
            sensor.reset(frame, int(times[0]))
        else:
            sensor.step(frame, int(times[i]))
        n += 1
    if n == 0:
        raise ValueError("simulate_events needs at least one frame")
    if n != len(times):
        raise ValueError(f"{n} frames but {len(times)} times")
    events = sensor.finish()
    return Recording(events, config.width, config.height, format="sim", meta={"simulator": "dvsgrasp.simulate"})
