"""``dvsgrasp info`` and ``dvsgrasp show``: what a recording holds, and what it looks like."""

from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any

import numpy as np

from ..errors import DvsGraspError
from ._types import add_layout_args, layout_kwargs, positive_float, positive_int

def register(sub: Any) -> None:
    from ..io import FORMATS

    p = sub.add_parser("info", help="summarise an event file (format, sensor, events, time span)",
                       description="Summarise an event file without loading it whole.")
    p.add_argument("file", help="event file (aedat, aedat4, raw, dat, bin, es, csv/txt, npz, h5)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--format", choices=FORMATS, help="force the format instead of detecting it")
    add_layout_args(p)
    p.set_defaults(func=cmd_info)

    s = sub.add_parser("show", help="render a window of events as a PNG (or consecutive windows as a GIF)",
                       description="Render window K of N events: ON red, OFF blue, on white; y up.")
    s.add_argument("file", help="event file")
    s.add_argument("--out", required=True, help="output image: .png (one window) or .gif (consecutive windows)")
    s.add_argument("--window", type=int, default=2000, metavar="N", help="events per window (default 2000)")
    s.add_argument("--index", type=int, default=0, metavar="K", help="window to show, from 0 (default 0)")
    s.add_argument("--gif", action="store_true", help="animate consecutive windows K, K+1, ... (implied by a .gif name)")
    s.add_argument("--frames", type=positive_int, default=20, help="windows in the GIF (default 20)")
    s.add_argument("--fps", type=positive_float, default=10.0, help="GIF frames per second (default 10)")
    s.add_argument("--format", choices=FORMATS, help="force the format instead of detecting it")
    add_layout_args(s)
    s.set_defaults(func=cmd_show)


def cmd_info(args: argparse.Namespace) -> int:
    from ..io import summarize_file

    info = summarize_file(args.file, args.format, **layout_kwargs(args))
    if args.json:
        print(json.dumps(info))
        return 0
    rows = [("file", info["path"]), ("format", info["format"]),
            ("sensor", f"{info['width']} x {info['height']} pixels"), ("events", f"{info['n_events']:,}")]
    if info["n_events"]:
        rows += [
            ("ON / OFF", f"{info['n_on']:,} / {info['n_events'] - info['n_on']:,}"),
            ("time", f"{info['t_first_us']} .. {info['t_last_us']} µs ({info['duration_us'] / 1e6:.6f} s)"),
            ("x range", f"{info['x_min']} .. {info['x_max']}"),
            ("y range", f"{info['y_min']} .. {info['y_max']} (y up)"),
        ]
    for key in ("chip", "plugin_name", "source", "sensor_size_from"):
        if key in info:
            rows.append((key.replace("_", " "), str(info[key])))
    width = max(len(k) for k, _ in rows)
    for k, v in rows:
        print(f"{k:<{width}}  {v}")
    return 0


def _title(path: str, rec: Any, k: int, n: int) -> str:
    ev = rec.events
    span = f"t {ev['t'][0] / 1e6:.6f}–{ev['t'][-1] / 1e6:.6f} s ({(ev['t'][-1] - ev['t'][0]) / 1e3:.1f} ms)"
    return (f"{os.path.basename(path)} · window {k} ({n}-event windows) · {span}\n"
            f"{len(ev)} events ({int(np.count_nonzero(ev['p'] == 1))} ON) · {rec.width}x{rec.height} {rec.format}")


def cmd_show(args: argparse.Namespace) -> int:
    from ..io import iter_windows
    from ..viz import event_frame_rgb, save_gif, save_png

    if args.window < 1:
        raise DvsGraspError(f"--window must be >= 1, got {args.window}")
    if args.index < 0:
        raise DvsGraspError(f"--index must be >= 0, got {args.index}")
    suffix = os.path.splitext(args.out)[1].lower()
    args.gif = args.gif or suffix == ".gif"  # the name says what it holds
    if suffix != (".gif" if args.gif else ".png"):
        raise DvsGraspError(f"--out {args.out}: name a .png file for one window, or a .gif file for an animation")
    frames = args.frames if args.gif else 1
    if frames < 1:
        raise DvsGraspError(f"--frames must be >= 1, got {args.frames}")
    picked = []
    count = 0
    for rec in iter_windows(args.file, args.window, args.format, partial=True, **layout_kwargs(args)):
        k = rec.meta["window"]
        count = k + 1
        if k >= args.index:
            picked.append(rec)
            if len(picked) == frames:
                break
    if not picked:
        raise DvsGraspError(
            f"{args.file}: window {args.index} of {args.window} events does not exist; the file holds "
            f"{count} window(s) (the last may be partial)"
        )
    titles = [_title(args.file, r, r.meta["window"], args.window) for r in picked]
    if args.gif:
        save_gif(args.out, [event_frame_rgb(r) for r in picked], titles, fps=args.fps)
        print(f"wrote {args.out}: {len(picked)} frames, windows {picked[0].meta['window']}..{picked[-1].meta['window']}")
    else:
        save_png(args.out, event_frame_rgb(picked[0]), titles[0])
        print(f"wrote {args.out}: window {picked[0].meta['window']} ({len(picked[0])} events)")
    sys.stdout.flush()
    return 0
