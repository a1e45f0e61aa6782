"""``dvsgrasp orient``: the orientation of every window of one or more event files."""

from __future__ import annotations

import argparse
import json
from typing import Any

from ..errors import DvsGraspError
from ._types import add_layout_args, add_scheduler_arg, layout_kwargs, nonnegative_int, positive_int


def register(sub: Any) -> None:
    from ..windows import DEFAULT_BA_DT_US

    p = sub.add_parser(
        "orient",
        help="estimate the grasp orientation of every window (combined, PRST+NDIST, the paper's, PCA)",
        description=(
            "Cut each file into windows of N events (window k = events [kN, (k+1)N)) and print the "
            "grasp-appropriate axis of each: degrees from +y, counter-clockwise positive, in [-90, 90)."
        ),
    )
    p.add_argument("files", nargs="+", metavar="FILE", help="event files")
    p.add_argument("--window", type=int, default=2000, metavar="N", help="events per window (default 2000)")
    p.add_argument("--duration", type=int, metavar="US",
                   help="time windows of this many µs instead of N-event windows (empty windows are skipped)")
    from ..orientation import DEFAULT_METHOD, METHODS

    p.add_argument("--method", choices=tuple(METHODS), default=DEFAULT_METHOD,
                   help=f"estimator (default {DEFAULT_METHOD}): " + "; ".join(f"{k}: {v.description}" for k, v in METHODS.items()))
    p.add_argument("--json", action="store_true", help="one JSON object per window")
    p.add_argument(
        "--noise-filter",
        type=nonnegative_int,
        default=DEFAULT_BA_DT_US,
        metavar="DT_US",
        help=f"background-activity filter support time in µs, memory across windows (default {DEFAULT_BA_DT_US}, or a "
             "tenth of a slower window's span, at most 100 ms; 0 = off)",
    )
    p.add_argument("--no-refine", action="store_true", help="report the 5° grid axis, no sub-grid refinement")
    p.add_argument("--edges", action="store_true",
                   help="with --method combined: the object's straight edges on both sides of the axis set it last "
                        "(a box turned in depth; an option, not the default: docs/orientation.md, 'Straight edges')")
    p.add_argument("--diagnostics", action="store_true", help="with --json: add S(θ), candidates, W_D, edge check")
    p.add_argument("--partial", action="store_true", help="also the last, shorter window")
    p.add_argument("--format", help="force the input format instead of detecting it")
    p.add_argument("--workers", type=positive_int, default=1,
                   help="estimate the files as separate tasks on this many processes (default 1: streamed, one "
                   "after another); the output is the same, in file order")
    add_scheduler_arg(p)
    add_layout_args(p)
    p.set_defaults(func=cmd_orient)


def _print(path: str, i: int, window: tuple[int, int, int, int, Any], args: argparse.Namespace) -> None:
    k, t0, t1, n, res = window
    if i == 0 and not args.json:
        print(f"{path}:")
    if args.json:
        d = {"file": path, "window": k, "t_start_us": t0, "t_end_us": t1, "n_events": n}
        d.update({key: v for key, v in res.to_dict(args.diagnostics).items() if key != "n_events"})
        print(json.dumps(d), flush=True)
    else:
        angle = "    --  " if res.angle_deg != res.angle_deg else f"{res.angle_deg:+8.2f}"
        note = "" if res.reliable else f"  (unreliable: {res.reason})"
        print(f"  window {k:5d}  t={t0 / 1e6:10.4f}s  angle {angle} deg{note}", flush=True)


def cmd_orient(args: argparse.Namespace) -> int:
    from ..orientation import orient_files, orient_windows

    if args.window < 1:
        raise DvsGraspError(f"--window must be >= 1, got {args.window}")
    if args.duration is not None and args.duration < 1:
        raise DvsGraspError(f"--duration must be >= 1 µs, got {args.duration}")
    if args.edges and args.method != "combined":
        raise DvsGraspError(f"--edges is a step of --method combined, not of {args.method}")
    opts = dict(n_events=args.window, method=args.method, noise_dt_us=args.noise_filter, refine=not args.no_refine,
                edges=args.edges, partial=args.partial, format=args.format, duration_us=args.duration, layout=layout_kwargs(args))
    if args.workers > 1 or args.scheduler != "processes":  # one task per file, printed in file order
        for path, windows in orient_files(args.files, args.scheduler, args.workers, **opts):
            for i, w in enumerate(windows):
                _print(path, i, w, args)
        return 0
    for path in args.files:  # streamed: each window printed as soon as it is estimated
        for i, w in enumerate(orient_windows(path, **opts)):
            _print(path, i, w, args)
    return 0
