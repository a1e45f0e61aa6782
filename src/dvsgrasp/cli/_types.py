"""Argument types that refuse impossible values at parse time (argparse prints usage and one error line)."""

from __future__ import annotations

import argparse
import math
from typing import Callable


def _number(kind: type, low: float, inclusive: bool, what: str) -> Callable[[str], float]:
    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not math.isfinite(value) or value < low or (value == low and not inclusive):
            raise argparse.ArgumentTypeError(f"{text!r}: expected {what}")
        return value

    parse.__name__ = kind.__name__  # argparse names the type in its messages
    return parse


positive_int = _number(int, 1, True, "an integer >= 1")
nonnegative_int = _number(int, 0, True, "an integer >= 0")
positive_float = _number(float, 0.0, False, "a number > 0")
nonnegative_float = _number(float, 0.0, True, "a number >= 0")
window_size = _number(int, 10, True, "at least 10 events per window")


def positive_float_or_off(text: str) -> float | str:
    """A number > 0, or the string ``"off"``: a threshold that can be turned off."""
    if text.strip().lower() == "off":
        return "off"
    try:
        return positive_float(text)
    except argparse.ArgumentTypeError as exc:
        raise argparse.ArgumentTypeError(f"{exc} (or 'off')") from None


def sensor_size(text: str) -> tuple[int, int]:
    """``"240x180"`` → ``(240, 180)``."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r}: expected WIDTHxHEIGHT, e.g. 240x180") from None
    if w < 1 or h < 1:
        raise argparse.ArgumentTypeError(f"{text!r}: width and height must be >= 1")
    return w, h


def add_layout_args(p: argparse.ArgumentParser) -> None:
    """``--columns``, ``--y-down``/``--y-up``, ``--sensor``: the layout of a bare .npy array (4, N) or (N, 4)."""
    g = p.add_argument_group("layout of a bare .npy array (which the file does not state)")
    g.add_argument("--columns", metavar="ORDER", help="its rows (4, N) or columns (N, 4) in order, e.g. xytp")
    y = g.add_mutually_exclusive_group()
    y.add_argument("--y-down", dest="y_down", action="store_const", const=True,
                   help="y counts rows from the top (turned upright on reading)")
    y.add_argument("--y-up", dest="y_down", action="store_const", const=False, help="y already counts up")
    g.add_argument("--sensor", type=sensor_size, metavar="WxH", help="sensor size (default: max + 1 of x and y)")


def layout_kwargs(args: argparse.Namespace) -> dict:
    """The read options :func:`add_layout_args` collected (only those given)."""
    given = {"columns": getattr(args, "columns", None), "y_down": getattr(args, "y_down", None),
             "sensor_size": getattr(args, "sensor", None)}
    return {k: v for k, v in given.items() if v is not None}


def scheduler(text: str) -> str:
    """``processes``, ``dask`` or ``tcp://HOST:PORT`` (:func:`dvsgrasp.executor.check_scheduler`)."""
    from ..errors import DvsGraspError
    from ..executor import check_scheduler

    try:
        return check_scheduler(text)
    except DvsGraspError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_scheduler_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--scheduler", type=scheduler, default="processes", metavar="WHERE",
                   help="where the per-recording work runs: processes (a local pool of --workers, default), dask "
                        "(a local Dask cluster of --workers) or tcp://HOST:PORT (a Dask scheduler; its workers must "
                        "see the same data folder); the results are the same")
