"""``dvsgrasp train`` and ``dvsgrasp export``: the grasp CNNs (torch needed only here)."""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

from ..errors import DvsGraspError
from ._types import nonnegative_float, positive_int, window_size


def _need_torch() -> None:
    try:
        import torch  # noqa: F401
    except ImportError:
        raise DvsGraspError("training and export need torch: pip install 'dvsgrasp[train]'") from None


def _params(args: argparse.Namespace) -> dict[str, Any] | None:
    """The training parameters the command line sets (None: none; the training's defaults then hold)."""
    p: dict[str, Any] = {}
    if args.zoom_log2 is not None:
        p["zoom_log2"] = args.zoom_log2
    if args.balanced is not None:
        p["balanced"] = args.balanced
    return p or None


def _train(args: argparse.Namespace) -> int:
    _need_torch()
    from ..grasp._train import train_model

    arch = None if args.members is None else {"members": args.members}
    t0 = time.perf_counter()
    meta = train_model(
        args.dataset_dir,
        args.out,
        seed=args.seed,
        orientation=args.orientation,
        protocol=args.protocol,
        cache_dir=args.cache,
        progress=not args.quiet,
        arch=arch,
        params=_params(args),
        window=args.window,
        also=args.also_train,
        scale=args.scale,
    )
    total = time.perf_counter() - t0
    tr, sp = meta["training"], meta["split"]
    print(
        f"trained 3 heads on {sp['n_train']} windows of {len(sp['train_classes'])} classes "
        f"({meta['arch'].get('members', 1)} member(s) each, {tr['epochs']} epochs, {tr['train_seconds']:.0f} s training, {total:.0f} s in all) -> {args.out}"
    )
    print(f"held out: {sp['n_test_seen']} seen windows ({sp['protocol']} protocol), {sp['n_test_unseen']} unseen windows")
    return 0


def _export(args: argparse.Namespace) -> int:
    _need_torch()
    from ..grasp._train import export_model

    path = export_model(args.model_dir, args.onnx)
    print(f"wrote {path}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    p = subparsers.add_parser(
        "train",
        help="train the three grasp CNNs on a benchmark",
        description=(
            "Train the power, pinch and tripod CNNs (one-vs-all) on the seen classes of a benchmark "
            "directory and write a model directory (weights.pt, model.onnx, knn.npz, metadata.json). "
            "The per-window inputs are cached in DATASET_DIR/cache."
        ),
    )
    p.add_argument("dataset_dir", type=Path, metavar="DATASET_DIR", help="benchmark directory with manifest.jsonl")
    p.add_argument("--out", type=Path, required=True, metavar="MODEL_DIR", help="model directory to write")
    p.add_argument("--seed", type=int, default=0, help="training seed (default 0); ensemble member k uses seed + k")
    from ..grasp._dataset import ORIENTATIONS
    from ..windows import DEFAULT_WINDOW

    p.add_argument(
        "--orientation",
        choices=ORIENTATIONS,
        default="prst",
        help="back-rotation angle of each window: an orientation method (default prst: PRST+NDIST, as the paper "
             "trains on its own estimates) or the ground truth (truth)",
    )
    p.add_argument(
        "--protocol",
        choices=("instance", "pose", "few"),
        default="instance",
        help="seen test split: one held-out instance per class (default), the back pose, or all but one instance",
    )
    p.add_argument(
        "--members",
        type=positive_int,
        default=None,
        metavar="N",
        help="ensemble members per head, their probabilities averaged (default: the shipped model's architecture)",
    )
    p.add_argument(
        "--zoom-log2",
        type=nonnegative_float,
        default=None,
        metavar="Z",
        help="also zoom each training input by 2**u, u uniform in ±Z (1: apparent sizes x0.5-x2, the viewing "
        "distance of an approach; default 0, the shipped model's training)",
    )
    p.add_argument("--balanced", action=argparse.BooleanOptionalAction, default=None,
                   help="weight each head's positive windows by its negatives / positives (a class-balanced loss); "
                        "default: the shipped model's training (docs/grasp.md)")
    p.add_argument("--window", type=window_size, default=DEFAULT_WINDOW, metavar="N",
                   help=f"events per training window (default {DEFAULT_WINDOW}, the paper's); run the model with the same "
                        "`dvsgrasp run --window N`")
    p.add_argument("--scale", choices=("sensor", "roi"), default="sensor",
                   help="the input's square: the sensor's size, so the apparent size is kept (default, the shipped "
                        "model's), or the object's ROI box, which then fills the input whatever its distance; the "
                        "pipeline builds each window's input as its model was trained (docs/grasp.md)")
    p.add_argument("--also-train", type=Path, action="append", default=[], metavar="DIR",
                   help="another benchmark of the same classes and instances whose training windows join DATASET_DIR's "
                        "(e.g. a copy with a hand holding each object, docs/scenes.md); repeatable")
    p.add_argument("--cache", type=Path, default=None, metavar="DIR", help="input cache folder (default DATASET_DIR/cache)")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    p.set_defaults(func=_train)

    e = subparsers.add_parser(
        "export",
        help="export a model directory's grasp CNNs to ONNX",
        description="Export the torch weights of a model directory to an ONNX file (input (n,1,64,64) -> probabilities (n,3)).",
    )
    e.add_argument("model_dir", type=Path, metavar="MODEL_DIR")
    e.add_argument("--onnx", type=Path, required=True, metavar="PATH", help="ONNX file to write")
    e.set_defaults(func=_export)
