"""The ``dvsgrasp`` command line: argument parsing only; every command calls the library.

Each command group lives in its own module (``_io.py``: info, show; ``_synth.py``: synth;
``_orient.py``: orient; ``_grasp.py``: train, export; ``_evaluate.py``: evaluate; ``_run.py``: run,
demo, bench) exposing ``register(subparsers)``; a registered sub-parser sets ``func(args) -> int``.

Errors about the data (:class:`dvsgrasp.DvsGraspError`, a missing file) are printed as one line
``dvsgrasp: error: ...`` and the exit status is 1 — never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from typing import Sequence

from .. import _accel
from .._version import __version__
from ..errors import DvsGraspError

_COMMAND_MODULES = ("_io", "_synth", "_orient", "_run", "_grasp", "_label", "_evaluate")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="dvsgrasp",
        description="Wrist orientation and grasp type for a prosthetic hand from DVS events.",
    )
    parser.add_argument("--version", action="version",
                        version=f"dvsgrasp {__version__} (hot loops: {_accel.name()}; docs/pipeline.md, \"Speed\")")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in _COMMAND_MODULES:
        try:
            module = importlib.import_module(f".{name}", __name__)
        except ModuleNotFoundError as exc:  # a command group not written yet
            if exc.name == f"{__name__}.{name}":
                continue
            raise
        module.register(sub)
    return parser


def _showwarning(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
    print(f"dvsgrasp: warning: {message}", file=sys.stderr)


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    warnings.showwarning = _showwarning
    try:
        return int(args.func(args) or 0)
    except DvsGraspError as exc:
        print(f"dvsgrasp: error: {exc}", file=sys.stderr)
        return 1
    except FileNotFoundError as exc:
        print(f"dvsgrasp: error: {exc.filename or exc}: no such file", file=sys.stderr)
        return 1
    except BrokenPipeError:
        return 0
    except OSError as exc:  # a folder where a file should be, a file where a folder should be, no permission...
        where = exc.filename or ""
        print(f"dvsgrasp: error: {where}{': ' if where else ''}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 130
