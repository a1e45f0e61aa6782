"""``dvsgrasp synth``: build the open household-object benchmark (simulated DVS128 recordings)."""

from __future__ import annotations

import argparse
import os
import re
import sys

from ._types import add_scheduler_arg


def register(subparsers: argparse._SubParsersAction) -> None:
    from ..simulate._clutter import SCENES

    p = subparsers.add_parser(
        "synth",
        help="simulate the 20-class household-object benchmark (AEDAT 2.0 files + manifest.jsonl)",
        description=(
            "Simulate a DVS128 on the wrist of a prosthetic hand looking at the paper's 20 household object "
            "classes: one AEDAT 2.0 file per class x instance x pose x wrist rotation, and OUT_DIR/manifest.jsonl "
            "(written last) with the ground-truth grasp axis and grasps of each recording."
        ),
    )
    p.add_argument("out_dir", metavar="OUT_DIR", help="folder to write the benchmark into (created if needed)")
    p.add_argument("--seed", type=int, default=0, help="benchmark seed: same seed, same events (default 0)")
    p.add_argument("--classes", nargs="+", metavar="CLASS", help="only these classes (snake_case names; default all 20)")
    p.add_argument("--instances", type=int, default=3, metavar="K", help="instances per class (default 3)")
    p.add_argument("--rotation-step", type=float, default=5.0, metavar="DEG",
                   help="wrist rotation step over -90..90 degrees (default 5)")
    p.add_argument("--min-windows", type=int, default=4, metavar="N",
                   help="full 2000-event windows per recording, at least (default 4)")
    p.add_argument("--workers", type=int, default=None, metavar="N", help="processes (default: all cores)")
    p.add_argument("--scene", choices=SCENES, default="clean",
                   help="clean: the object alone on white (the paper's view, default); cluttered: other objects, the "
                        "table's edge and texture, a hand, the distance; mixed: half and half; held: a hand holds the "
                        "object, nothing else in view (docs/scenes.md)")
    p.add_argument("--tilt", type=float, default=0.0, metavar="DEG",
                   help="turn each recording's object out of the image plane by up to ±DEG degrees (foreshortened; "
                        "default 0: facing the sensor, as in the paper; docs/simulator.md)")
    p.add_argument("--solid", action="store_true",
                   help="with --tilt: draw each object as a solid seen through a pinhole (perspective; the flat classes' "
                        "side walls), not a flat drawing turned orthographically (docs/simulator.md)")
    p.add_argument("--size-range", type=float, nargs=2, metavar=("LO", "HI"),
                   help="vary the viewing distance: each recording's apparent size times a factor drawn log-uniformly "
                        "in [LO, HI] (e.g. 0.5 2: from twice to half the distance; default: the paper's nearly fixed "
                        "distance; clean scenes only; docs/simulator.md)")
    p.add_argument("--speed-range", type=float, nargs=2, metavar=("LO", "HI"),
                   help="vary the hand's speed: each recording's sway speed (140 px/s) times a factor drawn "
                        "log-uniformly in [LO, HI] (e.g. 0.05 0.3: slow, long, noisy windows like the real BioLab "
                        "recordings; default: a hand in motion; docs/simulator.md)")
    p.add_argument("--approach", type=float, nargs=2, metavar=("LO", "HI"),
                   help="a real reach in every recording: its time to contact drawn log-uniformly in [LO, HI] seconds, "
                        "so the object looms until its image has grown 4 times (40 cm to 10 cm); e.g. 0.5 2 "
                        "with --min-windows 8 (default: none; with --scene, the whole scene looms; docs/simulator.md)")
    p.add_argument("--contact-sheet", metavar="PATH", help="also save a PNG with one event frame per class, instance and pose")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    add_scheduler_arg(p)
    p.set_defaults(func=_run)


#: build_benchmark's parameter names in its messages, and the flags that set them
_FLAG_OF = {"instances": "--instances", "min_windows": "--min-windows", "rotation step": "--rotation-step",
            "tilt_deg": "--tilt", "solid": "--solid", "size_range": "--size-range", "speed_range": "--speed-range",
            "approach_range": "--approach"}
_FLAGS = re.compile(r"\b(" + "|".join(_FLAG_OF) + r")\b")


def _run(args: argparse.Namespace) -> int:
    from ..simulate import build_benchmark
    from ..simulate._dataset import check_options

    size_range = tuple(args.size_range) if args.size_range else None
    speed_range = tuple(args.speed_range) if args.speed_range else None
    approach_range = tuple(args.approach) if args.approach else None
    try:  # the library's checks, once; its parameter names become the flags here
        check_options(args.classes, args.instances, args.rotation_step, args.min_windows, args.scene, args.tilt,
                      args.solid, size_range, speed_range, approach_range)
    except ValueError as exc:
        msg = str(exc)
        if not msg.startswith("unknown object class"):  # that one echoes the user's word: leave it as typed
            msg = _FLAGS.sub(lambda m: _FLAG_OF[m.group(0)], msg)
        print(f"dvsgrasp: error: {msg}", file=sys.stderr)
        return 2
    if args.workers is not None and args.workers < 1:
        print("dvsgrasp: error: --workers must be >= 1", file=sys.stderr)
        return 2
    if os.path.exists(args.out_dir) and not os.path.isdir(args.out_dir):
        print(f"dvsgrasp: error: {args.out_dir}: exists and is not a folder", file=sys.stderr)
        return 1
    rows = build_benchmark(
        args.out_dir,
        seed=args.seed,
        classes=args.classes,
        instances=args.instances,
        rotation_step=args.rotation_step,
        workers=args.workers,
        min_windows=args.min_windows,
        contact_sheet=args.contact_sheet,
        progress=not args.no_progress,
        scheduler=args.scheduler,
        scene=args.scene,
        tilt_deg=args.tilt,
        solid=args.solid,
        size_range=size_range,
        speed_range=speed_range,
        approach_range=approach_range,
    )
    n_events = sum(r["n_events"] for r in rows)
    print(f"wrote {len(rows)} recordings ({n_events} events) and {args.out_dir.rstrip('/')}/manifest.jsonl")
    if args.contact_sheet:
        print(f"wrote {args.contact_sheet}")
    return 0
