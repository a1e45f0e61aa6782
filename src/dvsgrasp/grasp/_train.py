"""Training the three grasp CNNs (needs torch) and writing a model directory.

Protocol (paper Sec. III): train on the 15 seen classes only. The seen test column holds recordings
that training never saw — by default one whole *instance* of every seen class (its highest instance
number, both poses); the unseen column is fork, pan, comb, table_tennis_bat and spoon. Two further
protocols check generalisation beyond the simulator's own shapes: ``"pose"`` (train on the front pose,
test on the back) and ``"few"`` (train on one instance per class, test on all the others).

Each head is trained one-versus-all with the plain binary cross-entropy, so its probability estimates
P(grasp applicable | window) under the training classes' prior (tripod suits 11 of the 15 seen
classes, power 8, pinch 7). That is what the paper's decision wants: the arg-max of calibrated
per-head probabilities is the grasp most likely to be among the assigned ones, and 0.5 is each head's
accuracy-maximising threshold. (``balanced=True`` weights positives by negatives / positives instead.) Augmentation: mirror
left-right and up-down (the grasp of a mirrored object is the same one; the estimated axis is an
axis, so up and down are interchangeable), a small random rotation (the orientation estimate is
off by a few degrees at run time), a small zoom and shift (distance and aim of the approach) and a
stretch across the axis (an unseen instance has other proportions: with only two training instances
per class this is what keeps a held-out phone from looking like nothing the heads know).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from .._version import __version__
from ..errors import DvsGraspError, ModelError
from ._dataset import GraspData, load_grasp_data
from ._model import DEFAULT_ARCH, build_network, export_onnx, network_from_state
from ._onnx import MODEL_FORMAT, read_metadata
from ..taxonomy import GRASPS, SEEN_CLASSES, UNSEEN_CLASSES, grasp_targets
from ..windows import DEFAULT_WINDOW

__all__ = ["PROTOCOLS", "class_folds", "split_windows", "matching_windows", "train_network", "train_model", "export_model", "load_network", "DEFAULT_TRAINING"]

#: The train / test splits of the seen classes (see the module docstring).
PROTOCOLS = ("instance", "pose", "few")

#: Training parameters of the shipped model.
DEFAULT_TRAINING: Mapping[str, Any] = {
    "batch_size": 64,
    "lr": 2e-3,
    "weight_decay": 1e-4,
    "sample_budget": 160_000,  # windows drawn in total (epochs = budget / training windows, 2..40)
    "min_epochs": 2,
    "max_epochs": 40,
    "jitter_deg": 5.0,
    "scale_jitter": 0.1,
    "zoom_log2": 0.0,  # > 0: also zoom by 2**u, u uniform in ±zoom_log2 (1.0: apparent sizes ×0.5–×2)
    "aspect_jitter": 0.12,
    "shift": 0.05,
    "flip": True,
    "balanced": False,  # True: pos_weight = negatives / positives per head
    "knn_reference_per_class": 120,
    "knn_k": 2,
}


def class_folds(n_folds: int = 5) -> list[tuple[str, ...]]:
    """The seen classes dealt into ``n_folds`` folds for leave-classes-out validation.

    Fold i holds every ``n_folds``-th seen class from the i-th on, in Table I order (grouped by grasp
    set), so each fold mixes grasp sets: with 5 folds, three classes each — e.g. bottle, wallet,
    scissors. Holding a fold out of training and testing on it mimics the unseen column without
    touching the five unseen classes, so choices made on it (training parameters, ensemble size) are
    not tuned to the unseen column.
    """
    if not 1 <= n_folds <= len(SEEN_CLASSES):
        raise ValueError(f"n_folds must be in 1..{len(SEEN_CLASSES)}, got {n_folds}")
    return [tuple(SEEN_CLASSES[i::n_folds]) for i in range(n_folds)]


def matching_windows(data: GraspData, mask: np.ndarray, other: GraspData) -> np.ndarray:
    """Which windows of ``other`` have the (class, instance, pose) of a window of ``data[mask]``: the same role in
    another build of the benchmark (e.g. its scene copy), whatever instances that build holds."""
    keys = set(zip(data.classes[mask].tolist(), data.instances[mask].tolist(), data.poses[mask].tolist()))
    return np.fromiter((k in keys for k in zip(other.classes.tolist(), other.instances.tolist(), other.poses.tolist())),
                       dtype=bool, count=len(other))


def split_windows(data: GraspData, protocol: str = "instance", hold_out: Sequence[str] = ()) -> dict[str, np.ndarray]:
    """Boolean masks ``train``, ``test_seen``, ``test_unseen`` over ``data``'s windows.

    ``hold_out`` (seen classes, e.g. one of :func:`class_folds`) moves those classes out of training
    and the seen column into the unseen column, every instance of them: leave-classes-out validation.

    Raises
    ------
    ValueError
        Unknown ``protocol``, or ``hold_out`` names a class that is not seen.
    DvsGraspError
        The data leaves a split empty (e.g. a seen class with a single instance under ``"instance"``).
    """
    if protocol not in PROTOCOLS:
        raise ValueError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
    bad = sorted(set(hold_out) - set(SEEN_CLASSES))
    if bad:
        raise ValueError(f"hold_out must name seen classes, got {bad}")
    if hold_out:
        unseen = np.isin(data.classes, list(hold_out))
        seen = np.isin(data.classes, SEEN_CLASSES) & ~unseen
    else:
        unseen = np.isin(data.classes, UNSEEN_CLASSES)
        seen = np.isin(data.classes, SEEN_CLASSES)
    train = np.zeros(len(data), dtype=bool)
    test = np.zeros(len(data), dtype=bool)
    for c in np.unique(data.classes[seen]):
        m = data.classes == c
        inst = np.unique(data.instances[m])
        if protocol == "instance":
            held = data.instances == inst.max()
            if len(inst) < 2:
                raise DvsGraspError(f"class {c!r} has one instance: the 'instance' protocol needs two or more")
        elif protocol == "few":
            held = data.instances != inst.min()
            if len(inst) < 2:
                raise DvsGraspError(f"class {c!r} has one instance: the 'few' protocol needs two or more")
        else:
            poses = sorted(np.unique(data.poses[m]))
            if len(poses) < 2:
                raise DvsGraspError(f"class {c!r} has one pose: the 'pose' protocol needs two")
            first = "front" if "front" in poses else poses[0]
            held = data.poses != first
        train |= m & ~held
        test |= m & held
    if not train.any() or not test.any():
        raise DvsGraspError("the split leaves no training or no seen test windows")
    return {"train": train, "test_seen": test, "test_unseen": unseen}


def _augment(x, rng_t, jitter_deg: float, flip: bool, scale_jitter: float = 0.0, shift: float = 0.0,
             aspect_jitter: float = 0.0, zoom_log2: float = 0.0):
    """Random mirror (left-right, up-down), rotation by up to ±jitter_deg, zoom by up to ±scale_jitter and
    (``zoom_log2`` > 0) by a factor 2**u, u uniform in ±zoom_log2 (the viewing distance: apparent sizes ×0.5–×2 for
    1.0), stretch across the axis by up to ±aspect_jitter (other proportions of an instance) and shift by up to
    ±shift (fraction of the frame's half-side) of a (b, 1, s, s) batch."""
    import torch
    import torch.nn.functional as F

    b = x.shape[0]

    def uniform(lim: float):
        return (torch.rand(b, generator=rng_t) * 2 - 1) * lim

    ang = uniform(math.radians(jitter_deg))
    zoom = 1.0 + uniform(scale_jitter)
    if zoom_log2 > 0:  # drawn only when asked, so that the shipped model's augmentation stream is unchanged
        zoom = zoom * torch.pow(2.0, uniform(zoom_log2))
    sx = 1.0 + uniform(aspect_jitter)  # widths change, the length along the axis stays
    sy = torch.ones(b)
    if flip:
        sx = sx * torch.where(torch.rand(b, generator=rng_t) < 0.5, -1.0, 1.0)
        sy = sy * torch.where(torch.rand(b, generator=rng_t) < 0.5, -1.0, 1.0)
    cos, sin = torch.cos(ang) * zoom, torch.sin(ang) * zoom
    theta = torch.zeros(b, 2, 3)
    theta[:, 0, 0] = cos * sx
    theta[:, 0, 1] = -sin * sy
    theta[:, 1, 0] = sin * sx
    theta[:, 1, 1] = cos * sy
    theta[:, 0, 2] = uniform(2 * shift)
    theta[:, 1, 2] = uniform(2 * shift)
    grid = F.affine_grid(theta, list(x.shape), align_corners=False)
    return F.grid_sample(x, grid, mode="bilinear", padding_mode="zeros", align_corners=False)


def train_network(
    inputs: np.ndarray,
    targets: np.ndarray,
    seed: int = 0,
    arch: Mapping[str, Any] = DEFAULT_ARCH,
    params: Mapping[str, Any] = DEFAULT_TRAINING,
    progress: bool = True,
    log: Callable[[str], None] | None = None,
):
    """Train the three heads on ``inputs`` ``(n, s, s)`` with targets ``(n, 3)`` bool; returns ``(net, history)``.

    With ``arch["members"] = M > 1`` the M ensemble members are trained one after another, member k
    exactly as a one-member network with seed ``seed + k`` (its own initialisation, batch order and
    augmentation), and merged into one grouped network whose heads average them (see
    :mod:`dvsgrasp.grasp._model`). Seeded: the same inputs, seed and torch build give the same weights
    (single-process CPU). ``history`` holds the mean training loss per epoch (the members' mean), and the
    epochs, steps (per member) and seconds taken.
    """
    from ._model import merge_members

    members = int(arch.get("members", 1))
    if members < 1:
        raise ValueError(f"arch['members'] must be at least 1, got {members}")
    one = {**arch, "members": 1}
    nets, histories = [], []
    t0 = time.perf_counter()
    for k in range(members):
        desc = "train grasp CNNs" if members == 1 else f"train grasp CNNs, member {k + 1}/{members}"
        net, h = _train_one(inputs, targets, seed + k, one, params, progress, log, desc)
        nets.append(net)
        histories.append(h)
    history = {
        "loss": [round(float(v), 5) for v in np.mean([h["loss"] for h in histories], axis=0)],
        "epochs": histories[0]["epochs"],
        "steps": histories[0]["steps"],
        "seconds": round(time.perf_counter() - t0, 2),
    }
    if members == 1:
        return nets[0], history
    return merge_members(nets, arch), history


def _train_one(inputs, targets, seed: int, arch: Mapping[str, Any], params: Mapping[str, Any], progress: bool, log, desc: str):
    """One three-head network (the body of :func:`train_network`)."""
    import torch
    from tqdm.auto import tqdm

    x_all = np.ascontiguousarray(inputs, dtype=np.float32)
    y_all = np.asarray(targets, dtype=np.float32)
    n = len(x_all)
    if n == 0 or y_all.shape != (n, len(GRASPS)):
        raise ValueError(f"need (n, s, s) inputs and (n, 3) targets, got {x_all.shape} and {y_all.shape}")
    p = {**DEFAULT_TRAINING, **params}
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    net = build_network(
        tuple(arch["channels"]), int(arch["hidden"]), float(arch["dropout"]), int(arch["size"]), bool(arch.get("batchnorm", False))
    )
    pos = y_all.sum(0)
    neg = n - pos
    # A head whose targets are all one value still trains (weight 1) — it just learns the constant.
    weights = np.where(pos > 0, neg / np.maximum(pos, 1), 1.0) if p["balanced"] else np.ones(len(GRASPS))
    pos_weight = torch.tensor(weights, dtype=torch.float32)
    bs = int(p["batch_size"])
    epochs = int(np.clip(math.ceil(p["sample_budget"] / n), p["min_epochs"], p["max_epochs"]))
    steps_per_epoch = math.ceil(n / bs)
    total = epochs * steps_per_epoch
    opt = torch.optim.AdamW(net.parameters(), lr=float(p["lr"]), weight_decay=float(p["weight_decay"]))
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=float(p["lr"]), total_steps=total, pct_start=0.15)
    loss_fn = torch.nn.BCEWithLogitsLoss(pos_weight=pos_weight)
    x_t = torch.from_numpy(x_all[:, None])
    y_t = torch.from_numpy(y_all)
    history: dict[str, Any] = {"loss": [], "epochs": epochs, "steps": total}
    bar = tqdm(total=total, desc=desc, unit="step", disable=not progress)
    net.train()
    for epoch in range(epochs):
        order = torch.from_numpy(rng.permutation(n))
        run = 0.0
        for s in range(steps_per_epoch):
            idx = order[s * bs : (s + 1) * bs]
            xb = _augment(x_t[idx], gen, float(p["jitter_deg"]), bool(p["flip"]), float(p["scale_jitter"]), float(p["shift"]), float(p["aspect_jitter"]),
                          float(p["zoom_log2"]))
            loss = loss_fn(net(xb), y_t[idx])
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            sched.step()
            run += loss.item() * len(idx)
            bar.update(1)
        history["loss"].append(round(run / n, 5))
        bar.set_postfix(epoch=epoch + 1, loss=f"{run / n:.4f}")
        if log is not None:
            log(f"{desc}: epoch {epoch + 1}/{epochs}: loss {run / n:.4f}")
    bar.close()
    net.eval()
    return net, history


def torch_probabilities(net, inputs: np.ndarray, batch: int = 512) -> np.ndarray:
    """The torch path's probabilities ``(n, 3)`` float64 (for parity checks and evaluation without ONNX)."""
    import torch

    x = np.ascontiguousarray(inputs, dtype=np.float32)
    out = []
    with torch.no_grad():
        for s in range(0, len(x), batch):
            out.append(net.probabilities(torch.from_numpy(x[s : s + batch, None])).numpy())
    return np.concatenate(out) if out else np.zeros((0, len(GRASPS)), dtype=np.float64)


def _knn_reference(data: GraspData, per_class: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A class-balanced, evenly spread subset of the training windows for the shipped k-NN."""
    rng = np.random.default_rng(seed)
    keep = []
    for c in np.unique(data.classes):
        idx = np.flatnonzero(data.classes == c)
        if len(idx) > per_class:
            idx = np.sort(rng.choice(idx, per_class, replace=False))
        keep.append(idx)
    sel = np.concatenate(keep)
    return data.inputs[sel], grasp_targets(data.classes[sel])


def load_network(model_dir: str | Path):
    """The torch network of a model directory (from ``weights.pt``).

    Raises
    ------
    ModelError
        ``weights.pt`` is missing or does not fit the metadata's architecture.
    """
    import torch

    model_dir = Path(model_dir)
    meta = read_metadata(model_dir)
    path = model_dir / meta.get("files", {}).get("weights", "weights.pt")
    if not path.is_file():
        raise ModelError(f"{path}: missing (the torch weights are needed to export or to check parity)")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        return network_from_state(state, meta["arch"])
    except (RuntimeError, KeyError, OSError, ValueError) as exc:
        raise ModelError(f"{path}: does not fit the architecture in metadata.json ({str(exc).splitlines()[0]})") from None


def export_model(model_dir: str | Path, onnx_path: str | Path) -> Path:
    """Export a model directory's torch weights to an ONNX file (input (n, 1, 64, 64) → probabilities (n, 3))."""
    meta = read_metadata(model_dir)
    net = load_network(model_dir)
    onnx_path = Path(onnx_path)
    onnx_path.parent.mkdir(parents=True, exist_ok=True)
    export_onnx(net, str(onnx_path), size=int(meta["input"]["size"]))
    return onnx_path


def train_model(
    dataset_dir: str | Path,
    out_dir: str | Path,
    seed: int = 0,
    orientation: str = "prst",
    protocol: str = "instance",
    params: Mapping[str, Any] | None = None,
    arch: Mapping[str, Any] | None = None,
    cache_dir: str | Path | None = None,
    progress: bool = True,
    data: GraspData | None = None,
    scale: str = "sensor",
    window: int = DEFAULT_WINDOW,
    also: Sequence[str | Path] = (),
) -> dict[str, Any]:
    """Train on a benchmark's seen training split and write a model directory; returns its metadata.

    ``window``: events per window of the training inputs (the paper's 2000; the pipeline that uses the model
    should cut windows of the same length, and warns where it does not).

    ``also``: more benchmarks of the same classes and instances (e.g. a scene copy of ``dataset_dir``) whose
    training windows join the first's (:meth:`GraspData.concat`): the split is ``dataset_dir``'s, and of the
    others only the windows of its training (class, instance, pose) are used (:func:`matching_windows`), so
    nothing of its held-out instances is trained on. The metadata's ``dataset`` and ``split`` are the first
    benchmark's (``split.n_train`` counts every training window); ``dataset.also`` lists the others.

    The directory gets ``weights.pt``, ``model.onnx``, ``knn.npz`` and ``metadata.json`` (dataset
    manifest hash and seed, split, orientation method, training parameters and time, package version,
    per-head thresholds).
    """
    import torch

    t_start = time.perf_counter()
    p = {**DEFAULT_TRAINING, **(params or {})}
    a = {**DEFAULT_ARCH, **(arch or {})}
    if data is not None and also:
        raise ValueError("train_model: give `also` with dataset_dir, not with `data`")

    def load(d: str | Path) -> GraspData:
        return load_grasp_data(d, orientation=orientation, size=int(a["size"]), cache_dir=cache_dir,
                               progress=progress, scale=scale, window=window)

    data = load(dataset_dir) if data is None else data
    extra = [load(d) for d in also]
    t_inputs = time.perf_counter() - t_start
    # the split is the first benchmark's; the others add only the windows of its training (class, instance, pose)
    masks = split_windows(data, protocol)
    train = data.subset(masks["train"])
    if extra:
        train = GraspData.concat([train, *(e.subset(matching_windows(data, masks["train"], e)) for e in extra)])
    net, history = train_network(train.inputs, train.targets, seed=seed, arch=a, params=p, progress=progress)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    torch.save(net.state_dict(), out / "weights.pt")
    export_onnx(net, str(out / "model.onnx"), size=int(a["size"]))
    ref_x, ref_y = _knn_reference(train, int(p["knn_reference_per_class"]), seed)
    np.savez_compressed(out / "knn.npz", frames=np.round(ref_x * 255).astype(np.uint8), targets=ref_y, scale=np.float32(255))

    def instances(mask: np.ndarray) -> dict[str, list[int]]:
        return {str(c): sorted({int(i) for i in data.instances[mask & (data.classes == c)]}) for c in sorted(set(data.classes[mask]))}

    meta = {
        "format": MODEL_FORMAT,
        "package_version": __version__,
        "grasps": list(GRASPS),
        "thresholds": {g: 0.5 for g in GRASPS},
        "input": {"size": int(a["size"]), "roi_fraction": 0.98, "window": int(data.meta.get("window", DEFAULT_WINDOW)), "orientation": str(data.meta.get("orientation", orientation)), "polarity": "ignored", "scale": str(data.meta.get("scale", scale)), "noise_filter": bool(data.meta.get("noise_filter", True))},
        "arch": {k: (list(v) if isinstance(v, tuple) else v) for k, v in a.items()},
        "training": {
            "seed": int(seed),
            "member_seeds": [int(seed) + k for k in range(int(a.get("members", 1)))],
            **{k: v for k, v in p.items() if not k.startswith("knn")},
            "epochs": history["epochs"],
            "steps": history["steps"],
            "loss_per_epoch": history["loss"],
            "train_seconds": history["seconds"],
            "input_seconds": round(t_inputs, 2),
            "torch_version": torch.__version__,
        },
        "dataset": {
            "dir": str(data.meta.get("dataset_dir", dataset_dir)),
            "manifest_sha256": data.meta.get("manifest_sha256"),
            "seed": data.meta.get("dataset_seed"),
            "n_recordings": data.meta.get("n_recordings"),
            "n_windows": len(data),
            **({"also": train.meta["also"]} if extra else {}),
        },
        "split": {
            "protocol": protocol,
            "train_classes": sorted({str(c) for c in train.classes}),
            "unseen_classes": list(UNSEEN_CLASSES),
            "train_instances": instances(masks["train"]),
            "test_seen_instances": instances(masks["test_seen"]),
            "train_poses": sorted({str(pose) for pose in train.poses}),
            "n_train": len(train),
            "n_test_seen": int(masks["test_seen"].sum()),
            "n_test_unseen": int(masks["test_unseen"].sum()),
        },
        "knn": {"k": int(p["knn_k"]), "n_reference": int(len(ref_x)), "per_class": int(p["knn_reference_per_class"]), "quantised": "uint8 / 255"},
        "files": {"onnx": "model.onnx", "weights": "weights.pt", "knn": "knn.npz"},
    }
    (out / "metadata.json").write_text(json.dumps(meta, indent=2) + "\n")
    return meta
