"""Realism measures: the numbers ``docs/realism.md`` compares between real and simulated DVS128 data.

All are computed per constant-count window (2000 events, window k = events [kN, (k+1)N)):

- ``duration_ms`` — the window's time span, and ``rate_hz`` = N / duration, the event rate;
- ``noise_fraction`` — the share of events without *support*: no event at one of the 8 neighbouring
  pixels in the preceding ``support_us`` (10 ms), the usual background-activity criterion (jAER's
  BackgroundActivityFilter); the history spans windows;
- ``on_fraction`` — ON events / all events;
- ``edge_thickness_px`` — the supported events' pixels, as a binary image, divided by the length of
  that image's skeleton: the mean width (px) of the event bands that edges leave in one window;
- ``events_per_pixel`` — supported events per active pixel.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..events import Recording

__all__ = ["supported_mask", "window_stats"]


def supported_mask(events: np.ndarray, width: int, height: int, support_us: int = 10_000) -> np.ndarray:
    """True for events that have a neighbour (8-neighbourhood) event within ``support_us`` before them.

    Vectorised: one ``searchsorted`` per neighbour offset on the events sorted by (pixel, t).
    """
    n = len(events)
    if n == 0:
        return np.zeros(0, bool)
    x = events["x"].astype(np.int64)
    y = events["y"].astype(np.int64)
    t = events["t"].astype(np.int64)
    t = t - t.min()
    span = int(t.max()) + 2
    pix = y * width + x
    key = pix * span + t
    order = np.argsort(key, kind="stable")
    skey = key[order]
    spix = pix[order]
    st = t[order]
    ok = np.zeros(n, bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dx == 0 and dy == 0:
                continue
            nx, ny = x + dx, y + dy
            inside = (nx >= 0) & (nx < width) & (ny >= 0) & (ny < height)
            npix = ny * width + nx
            j = np.searchsorted(skey, npix * span + t, side="right") - 1
            jj = np.clip(j, 0, n - 1)
            hit = inside & (j >= 0) & (spix[jj] == npix) & (t - st[jj] <= support_us)
            ok |= hit
    return ok


def window_stats(recording: Recording, window: int = 2000, support_us: int = 10_000) -> dict[str, np.ndarray]:
    """Per-window realism measures of a recording (see the module docstring); one array per measure."""
    try:
        from skimage.morphology import skeletonize
    except ImportError:  # pragma: no cover - depends on the install
        raise ImportError("the realism measures need scikit-image: pip install 'dvsgrasp[realism]'") from None

    ev = recording.events
    w, h = recording.width, recording.height
    sup = supported_mask(ev, w, h, support_us)
    k = len(ev) // window
    out: dict[str, Any] = {key: np.zeros(k) for key in
                           ("duration_ms", "rate_hz", "noise_fraction", "on_fraction", "edge_thickness_px",
                            "events_per_pixel")}
    for i in range(k):
        s = slice(i * window, (i + 1) * window)
        e, m = ev[s], sup[s]
        dur = max(int(e["t"][-1] - e["t"][0]), 1)
        img = np.zeros((h, w), bool)
        img[e["y"][m], e["x"][m]] = True
        skel = int(skeletonize(img).sum())
        out["duration_ms"][i] = dur / 1e3
        out["rate_hz"][i] = window / (dur * 1e-6)
        out["noise_fraction"][i] = 1.0 - m.mean()
        out["on_fraction"][i] = e["p"].mean()
        out["edge_thickness_px"][i] = img.sum() / skel if skel else np.nan
        out["events_per_pixel"][i] = m.sum() / img.sum() if img.any() else np.nan
    return out
