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
from .events import EVENT_DTYPE, Recording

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
    if not isinstance(events, np.ndarray) or events.dtype.names is None or not {"x", "y", "p"} <= set(events.dtype.names):
        raise FormatError(f"expected an event array with fields x, y, p (dtype {EVENT_DTYPE}), got {type(events)}")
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
    import matplotlib

    matplotlib.use("Agg", force=False)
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
