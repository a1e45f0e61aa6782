"""Pictures of events: ON red, OFF blue, on white.

Convention
----------
Frames are indexed ``img[y, x]`` (row = y, y up), so show them with ``imshow(img, origin="lower")``;
:func:`save_png` and :func:`save_gif` do that and label the axes. A pixel that saw only ON events is
pure red (255, 0, 0), only OFF events pure blue (0, 0, 255); a pixel with both is the mix in
proportion to its ON share (purple for half and half); a pixel with none stays white.
"""

from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

from .errors import FormatError
from .events import Recording, check_events

__all__ = ["ON_RGB", "OFF_RGB", "event_frame_rgb", "event_counts", "save_png", "save_gif", "render_figure"]

ON_RGB = (255, 0, 0)
OFF_RGB = (0, 0, 255)


def _split(events: Any, sensor_size: tuple[int, int] | None) -> tuple[np.ndarray, int, int]:
    if isinstance(events, Recording):
        w, h = sensor_size if sensor_size is not None else events.sensor_size
        events = events.events
    else:
        if sensor_size is None:
            raise FormatError("event_frame_rgb: pass sensor_size=(width, height) with a bare event array")
        w, h = sensor_size
    check_events(events, what="event_frame_rgb")
    w, h = int(w), int(h)
    if w <= 0 or h <= 0:
        raise FormatError(f"sensor size must be positive, got {w}x{h}")
    return events, w, h


def event_counts(events: Any, sensor_size: tuple[int, int] | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``(on, off)`` event counts per pixel, each of shape ``(H, W)`` int64, indexed ``[y, x]``.

    Events outside the sensor are ignored.
    """
    ev, w, h = _split(events, sensor_size)
    x = ev["x"].astype(np.int64)
    y = ev["y"].astype(np.int64)
    inside = (x >= 0) & (x < w) & (y >= 0) & (y < h)
    idx = (y * w + x)[inside]
    on = ev["p"][inside] == 1
    n_on = np.bincount(idx[on], minlength=w * h).reshape(h, w)
    n_off = np.bincount(idx[~on], minlength=w * h).reshape(h, w)
    return n_on, n_off


def event_frame_rgb(events: Any, sensor_size: tuple[int, int] | None = None) -> np.ndarray:
    """Render events as an RGB image: ON red, OFF blue, white background.

    Parameters
    ----------
    events : Recording or ndarray of EVENT_DTYPE
    sensor_size : (width, height), optional
        Required for a bare array; defaults to the recording's.

    Returns
    -------
    ndarray, shape (H, W, 3), uint8
        Indexed ``[y, x]`` with row 0 = the bottom row of the sensor: plot with ``origin="lower"``.
    """
    n_on, n_off = event_counts(events, sensor_size)
    total = n_on + n_off
    img = np.full(total.shape + (3,), 255, dtype=np.uint8)
    hit = total > 0
    frac_on = n_on[hit] / total[hit]
    img[hit, 0] = np.rint(255 * frac_on).astype(np.uint8)
    img[hit, 1] = 0
    img[hit, 2] = np.rint(255 * (1 - frac_on)).astype(np.uint8)
    return img


def render_figure(image: np.ndarray, title: str | None = None, scale: float = 4.0, legend: bool = True) -> Any:
    """A matplotlib Figure showing ``image`` (y up) with axis labels, a title and an ON/OFF legend."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    image = np.asarray(image)
    if image.ndim != 3 or image.shape[2] != 3:
        raise FormatError(f"expected an (H, W, 3) image, got shape {image.shape}")
    h, w = image.shape[:2]
    inch = max(3.0, min(10.0, scale * max(w, h) / 100))
    fig = Figure(figsize=(inch * w / max(w, h) + 2.2, inch * h / max(w, h) + 1.3), dpi=100)
    ax = fig.add_subplot(1, 1, 1)
    ax.imshow(image, origin="lower", interpolation="nearest", extent=(-0.5, w - 0.5, -0.5, h - 0.5))
    ax.set_xlabel("x (pixel)")
    ax.set_ylabel("y (pixel, up)")
    if title:
        ax.set_title(title, fontsize=8)
    if legend:
        ax.legend(
            handles=[Patch(color=np.array(ON_RGB) / 255, label="ON"), Patch(color=np.array(OFF_RGB) / 255, label="OFF")],
            loc="upper left",
            bbox_to_anchor=(1.02, 1.0),
            fontsize=7,
            frameon=False,
        )
    fig.tight_layout()
    return fig


def save_png(path: "str | os.PathLike[str]", image: Any, title: str | None = None, *, sensor_size=None, scale: float = 4.0) -> None:
    """Save an event picture as a PNG with axes, title and an ON/OFF legend.

    ``image`` is an (H, W, 3) frame from :func:`event_frame_rgb`, or events (a Recording, or an
    array with ``sensor_size``) that are rendered first.
    """
    if not (isinstance(image, np.ndarray) and image.dtype.names is None):
        image = event_frame_rgb(image, sensor_size)
    fig = render_figure(image, title, scale)
    fig.savefig(os.fspath(path), format="png")


def _figure_to_pil(fig: Any) -> Any:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from PIL import Image

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3].copy())


def save_gif(
    path: "str | os.PathLike[str]",
    images: Sequence[np.ndarray],
    titles: Sequence[str] | None = None,
    *,
    fps: float = 10.0,
    scale: float = 4.0,
) -> None:
    """Save an animated GIF (Pillow) of event frames, one titled figure per frame, looping."""
    if len(images) == 0:
        raise FormatError(f"{os.fspath(path)}: no frames to write")
    frames = [
        _figure_to_pil(render_figure(img, titles[i] if titles else None, scale)) for i, img in enumerate(images)
    ]
    frames[0].save(
        os.fspath(path),
        format="GIF",
        save_all=True,
        append_images=frames[1:],
        duration=max(20, int(round(1000 / fps))),
        loop=0,
    )


# ----------------------------------------------------------------------------------------------------------------
# orientation (windows, ROI, PRST+NDIST and PCA): overlays and diagnostics


def axis_segment(centre: tuple[float, float], angle_deg: float, half_length: float) -> tuple[np.ndarray, np.ndarray]:
    """End points ``(xs, ys)`` of the axis at ``angle_deg`` (from +y, CCW) through ``centre``, y up."""
    t = np.radians(angle_deg)
    dx, dy = -np.sin(t) * half_length, np.cos(t) * half_length
    return np.array([centre[0] - dx, centre[0] + dx]), np.array([centre[1] - dy, centre[1] + dy])


def draw_orientation(ax: Any, events: Any, sensor_size: tuple[int, int], results: dict[str, Any]) -> None:
    """Draw a window (ON red, OFF blue) with the estimated axes on a matplotlib axes, sensor coordinates.

    ``results`` maps a label to an :class:`~dvsgrasp.orientation.OrientationResult`; a PRST-based result's axis is a
    solid green line through its centroid (converted from the frame) with its 98 % box in grey, a PCA result's
    a dashed black line through the events' mean.
    """
    w, h = sensor_size
    ax.imshow(event_frame_rgb(events, sensor_size), origin="lower", extent=(0, w, 0, h), interpolation="nearest")
    for label, r in results.items():
        if r is None or not np.isfinite(r.angle_deg):
            continue
        if len(r.axes_deg) and r.roi is not None:  # a PRST-based result: its centroid is in frame coordinates
            cx, cy = r.roi.to_sensor(*r.centroid)
            corners = r.roi.corners()  # the 98 % box, turned with the frame where the method turns it
            ax.plot(corners[:, 0], corners[:, 1], color="#999999", lw=0.8)
            style = dict(color="#1e8449", lw=2.0)
            half = 0.6 * float(np.max(np.ptp(corners, axis=0)))
        else:
            cx, cy = r.centroid[0] + 0.5, r.centroid[1] + 0.5
            style = dict(color="black", lw=1.5, ls="--")
            half = 0.5 * max(w, h) * 0.5
        xs, ys = axis_segment((float(cx), float(cy)), r.angle_deg, half)
        ax.plot(xs, ys, label=label, **style)
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_xticks([])
    ax.set_yticks([])


def prst_diagnostics_figure(result: Any, title: str = "") -> Any:
    """A figure of one PRST+NDIST estimate: the ROI frame, I_s with the candidate axes, S(θ), the chosen W_k."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(15, 3.9))
    axes = fig.subplots(1, 4)
    n = result.smoothed.shape[0]
    axes[0].imshow(result.roi.image, origin="lower", cmap="gray_r", extent=(0, n, 0, n))
    turn = result.roi.frame_deg  # the frame images show frame angles: sensor angles minus the frame's turn
    axes[0].set_title("ROI frame I (occupancy, 60×60)" if not turn else
                      f"ROI frame I (60×60), turned {turn:+.0f}°\nalong the events' principal axis", fontsize=9)
    axes[1].imshow(result.smoothed, origin="lower", cmap="magma", extent=(0, n, 0, n))
    for k, a in enumerate(result.candidates_deg):
        xs, ys = axis_segment(result.centroid, a - turn, n / 2)
        chosen = k == result.chosen
        axes[1].plot(xs, ys, color="#2ecc71" if chosen else "#5dade2", lw=2.2 if chosen else 1.2,
                     ls="-" if result.edge_ok[k] else ":", label=f"{a:+.0f}°  W_D={result.wd[k]:.1f}")
    axes[1].set_xlim(0, n)
    axes[1].set_ylim(0, n)
    axes[1].set_title("I_s = exp(−f_d(I)²/σ²), candidates")
    axes[1].legend(fontsize=7, loc="lower right")
    axes[2].plot(result.axes_deg, result.symmetry, "o-", ms=3, color="#c0392b")
    for a in result.candidates_deg:
        axes[2].axvline(a, color="#5dade2", lw=0.8)
    axes[2].axvline(result.angle_deg, color="#2ecc71", lw=2, label=f"chosen {result.angle_deg:+.1f}°")
    axes[2].set_xlabel("axis angle θ (deg from +y)")
    axes[2].set_ylabel("S(θ)")
    axes[2].set_title("PRST symmetry S(θ), 36 axes")
    axes[2].legend(fontsize=8)
    axes[2].grid(alpha=0.3)
    if result.mirror is not None:  # (``combined`` keeps only the mirror matrix of PRST's own choice)
        axes[3].imshow(result.mirror, origin="lower", cmap="viridis", extent=(0, n, 0, n))
    xs, ys = axis_segment(result.centroid, result.grid_angle_deg - turn, n / 2)
    axes[3].plot(xs, ys, color="white", lw=1)
    axes[3].set_xlim(0, n)
    axes[3].set_ylim(0, n)
    axes[3].set_title(f"mirror matrix W_k at {result.grid_angle_deg:+.0f}°")
    for ax in (axes[0], axes[1], axes[3]):
        ax.set_xlabel("u (frame px)")
        ax.set_ylabel("v (frame px)")
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
