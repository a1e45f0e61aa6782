"""``dvsgrasp run`` / ``demo`` / ``bench``: the pipeline on files, on the embedded sample, and timed."""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any

from ..errors import DvsGraspError
from ._types import (add_layout_args, add_scheduler_arg, layout_kwargs, nonnegative_float,
                     positive_float_or_off, positive_int, window_size)


def _classifier(kind: str, model_dir: str | None) -> Any:
    from ..grasp import load_model

    return load_model(model_dir, classifier=kind)


def _config(args: argparse.Namespace) -> Any:
    from ..pipeline import PipelineConfig

    rearm = getattr(args, "rearm", None)
    ev = getattr(args, "min_evidence", None)  # None: not given, the config's default; "off": no sequential rule
    more = {} if ev is None else {"min_evidence": None if ev == "off" else ev}
    return PipelineConfig(n_events=args.window, orientation=args.orientation, grasp_rule=args.grasp_rule,
                          rearm_us=None if rearm is None else int(rearm * 1e6), **more)


def _add_out_and_real(p: argparse.ArgumentParser, default_out: str) -> None:
    """``--out`` (the report folder) and ``--real`` (extra real recordings) of ``demo`` and ``bench``."""
    p.add_argument("--out", default=default_out, help=f"output folder (default ./{default_out})")
    p.add_argument("--real", metavar="PATH", help="a real recording, or a folder of them")


def _add_model_args(p: argparse.ArgumentParser) -> None:
    from ..grasp import CLASSIFIERS

    p.add_argument("--classifier", choices=tuple(CLASSIFIERS), default="cnn", help="grasp classifier")
    p.add_argument("--model", metavar="MODEL_DIR", help="model directory (default: the shipped model)")


def _add_common(p: argparse.ArgumentParser) -> None:
    p.add_argument("--window", type=window_size, default=2000, metavar="N", help="events per window (default 2000)")
    from ..orientation import DEFAULT_METHOD, METHODS

    p.add_argument("--orientation", choices=tuple(METHODS), default=DEFAULT_METHOD,
                   help=f"orientation method (default {DEFAULT_METHOD})")
    from ..grasp import DECISION_RULES, DEFAULT_RULE

    p.add_argument("--grasp-rule", choices=DECISION_RULES, default=DEFAULT_RULE,
                   help=f"how the grasp is decided from the heads (default {DEFAULT_RULE}; pinch_first: pinch wherever "
                        "the pinch head says yes, else as applicable; applicable: the grasp most likely applicable "
                        "under Table I, tripod wherever power wins; argmax: the paper's; docs/grasp.md)")
    _add_model_args(p)


def _print_window(file: str, w: Any, as_json: bool) -> None:
    if as_json:
        print(json.dumps({"file": file, **w.to_json()}), flush=True)
        return
    angle = "   --  " if w.angle_deg is None else f"{w.angle_deg:+7.1f}"
    scores = " ".join(f"{g}={s:.2f}" for g, s in w.scores.items()) or f"({w.reason or 'no orientation'})"
    print(f"  window {w.window:4d}  t={w.t_start_us / 1e6:9.3f}s  angle {angle} deg  "
          f"grasp {w.grasp or '-':6s}  {scores}", flush=True)


def _print_command(file: str, d: Any, as_json: bool) -> None:
    if as_json:
        print(json.dumps({"file": file, "command": d.to_json()}), flush=True)
    else:
        print(f"  -> command: rotate wrist to {d.angle_deg:+.1f} deg, grasp {d.grasp} (windows "
              f"{d.windows[0]}-{d.windows[-1]})", flush=True)


def _parallel_runs(args: argparse.Namespace, config: Any, hand: Any) -> Any:
    """``(path, decision, stats, error)`` per file from :func:`dvsgrasp.pipeline.run_files`, printing its windows and
    commanding the hand here (the workers drive none); a failed file has no decision and its error as a string."""
    from ..pipeline import command_hand, run_files

    _classifier(args.classifier, args.model)  # a bad model directory: one error here, not one per file
    for r in run_files(args.files, args.model, args.classifier, config, layout_kwargs(args), args.scheduler,
                       args.workers):
        if not args.json:
            print(f"{r.path}:")
        for w in r.windows:
            _print_window(r.path, w, args.json)
        if r.decision is not None and r.decision.issued:
            command_hand(hand, r.decision)
        yield r.path, r.decision, r.stats, r.error


def _serial_runs(args: argparse.Namespace, config: Any, hand: Any) -> Any:
    from ..pipeline import run_file

    model = _classifier(args.classifier, args.model)
    for path in args.files:
        if not args.json:
            print(f"{path}:")
        try:
            decision, stats = run_file(path, model, config, hand, args.realtime,
                                       on_window=lambda w, p=path: _print_window(p, w, args.json),
                                       on_command=(lambda d, p=path: _print_command(p, d, args.json))
                                       if args.rearm is not None else None, layout=layout_kwargs(args))
        except DvsGraspError as exc:  # one bad file must not stop the others
            yield path, None, None, str(exc)
            continue
        yield path, decision, stats, None


def cmd_run(args: argparse.Namespace) -> int:
    from ..hand import SimulatedHand, UdpHand

    config = _config(args)
    parallel = args.workers > 1 or args.scheduler != "processes"
    if parallel and (args.realtime or args.rearm is not None):
        raise DvsGraspError("--workers/--scheduler run recorded files as separate tasks: not with --realtime or --rearm")
    hand = UdpHand(args.udp) if args.udp else SimulatedHand()
    status = 0
    runs = _parallel_runs(args, config, hand) if parallel else _serial_runs(args, config, hand)
    for path, decision, stats, error in runs:
        if error is not None:  # one bad file must not stop the others
            print(f"dvsgrasp: error: {error}", file=sys.stderr)
            status = 1
            continue
        if args.json:
            print(json.dumps({"file": path, "decision": decision.to_json(), "stats": stats.to_json()}), flush=True)
        elif decision.issued:
            print(f"  -> rotate wrist to {decision.angle_deg:+.1f} deg, grasp {decision.grasp} "
                  f"(confidence {decision.confidence:.2f}, windows {decision.windows[0]}-{decision.windows[-1]})")
        else:
            print(f"  -> no command: {decision.reason}")
        if not args.json and (stats.dropped_invalid or stats.dropped_noise):
            print(f"  events: {stats.received} received, {stats.used} used, {stats.dropped_noise} noise, "
                  f"{stats.dropped_invalid} invalid dropped, {stats.pending} in the last partial window")
    if isinstance(hand, UdpHand):
        if hand.failed:
            print(f"dvsgrasp: warning: {hand.failed} of {hand.failed + hand.sent} UDP commands failed", file=sys.stderr)
        hand.close()
    return status


def cmd_demo(args: argparse.Namespace) -> int:
    from ..demo import run_demo

    run_demo(args.out, real=args.real, seed=args.seed, model=_classifier(args.classifier, args.model))
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from ..bench import run_bench
    from ..demo import find_real_recordings

    run_bench(args.out, real=find_real_recordings(args.real), model=_classifier(args.classifier, args.model),
              repeat=args.repeat, reference=not args.no_reference)
    return 0


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("run", help="orientation and grasp per window, and the fused hand command per file",
                       description="Run the real-time pipeline over event files: one decision per window, then one "
                       "hand command per file (or the reason it abstained).")
    p.add_argument("files", nargs="+", metavar="FILE",
                   help="event files; or a live source: camera, camera:NAME, tcp://HOST:PORT (dv-processing), "
                   "dv:PATH.aedat4 (a recording played through the live code path)")
    _add_common(p)
    p.add_argument("--rearm", type=nonnegative_float, metavar="SECONDS",
                   help="for live streams: a new approach (and command) may begin this long after a command; "
                   "each command is printed as it issues")
    from ..pipeline import DEFAULT_MIN_EVIDENCE

    p.add_argument("--min-evidence", type=positive_float_or_off, metavar="E",
                   help="the sequential rule: command after two windows once their summed log-odds for the grasp "
                   f"reach E (default {DEFAULT_MIN_EVIDENCE:g}, one window's evidence at p = 0.999; 'off': wait for three "
                   "windows; docs/pipeline.md)")
    p.add_argument("--realtime", action="store_true", help="replay at the recording's own pace")
    p.add_argument("--udp", metavar="HOST:PORT", help="send the hand commands as JSON over UDP")
    p.add_argument("--json", action="store_true", help="one JSON line per window, then one per file")
    p.add_argument("--workers", type=positive_int, default=1,
                   help="run the files as separate tasks on this many processes (default 1: one after another); "
                   "the output is the same, in file order")
    add_scheduler_arg(p)
    add_layout_args(p)
    p.set_defaults(func=cmd_run)

    p = sub.add_parser("demo", help="the whole job on a small simulated sample (and the real pen, if found)",
                       description="Simulate a few household objects, run the pipeline on them (and on the real "
                       "DVS128 pen recordings when ../shared/data/real or --real is present), print the decisions and "
                       "the hand commands, and write a report.")
    _add_out_and_real(p, "dvsgrasp-demo")
    p.add_argument("--seed", type=int, default=0)
    _add_model_args(p)
    p.set_defaults(func=cmd_demo)

    p = sub.add_parser("bench", help="latency per window per stage (median, p99) and throughput, vs a reference",
                       description="Time the pipeline on one core, stage by stage and end to end, on simulated "
                       "windows and on the real DVS128 pen recordings when found, side by side with a straightforward "
                       "reference implementation; writes bench.md, bench.json and bench.png.")
    _add_out_and_real(p, "dvsgrasp-bench")
    p.add_argument("--repeat", type=positive_int, default=3, help="passes over the windows (default 3)")
    p.add_argument("--no-reference", action="store_true", help="skip the (slow) reference implementation")
    _add_model_args(p)
    p.set_defaults(func=cmd_bench)
