"""The grasp data of a benchmark directory: every window's back-rotated input, cached in one .npz.

A benchmark directory (written by ``dvsgrasp synth``) holds AEDAT files and ``manifest.jsonl``, one
JSON object per recording with ``file`` (relative path), ``class``, ``instance``, ``pose``,
``rotation_deg``, ``axis_deg`` (ground truth), ``grasps`` and ``split`` (seen / unseen).

Each recording is cut into windows of 2000 events (window k = events [2000k, 2000(k+1)), the last
incomplete window dropped); each goes through the pipeline's own :class:`dvsgrasp.chain.WindowChain`: the
background-activity filter drops noise events, the object selection keeps the object's events, their orientation is
estimated (PRST+NDIST by default, as the paper: its inputs are "back-rotated data based on orientations estimated
from our algorithm") and they are turned into a :func:`grasp_input`. Orientation is the slow step, so the result is cached in
``<cache_dir>/grasp_inputs_<key>.npz``; the key hashes the manifest, the parameters and the source
code of the chain, selection, orientation, ROI and input stages, so a change to any of them rebuilds the cache.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from ..errors import DvsGraspError, FormatError
from ._input import INPUT_SIZE
from ..taxonomy import UNSEEN_CLASSES, grasp_targets
from ..windows import DEFAULT_WINDOW

__all__ = ["GraspData", "manifest_sha256", "load_grasp_data", "ORIENTATIONS"]

#: How the back-rotation angle of each window is obtained: an estimator of the package, or the truth.
ORIENTATIONS = ("combined", "prst", "paper", "pca", "truth")


def manifest_sha256(dataset_dir: str | Path) -> str:
    """SHA-256 (hex) of ``manifest.jsonl``'s bytes."""
    return hashlib.sha256((Path(dataset_dir) / "manifest.jsonl").read_bytes()).hexdigest()


@dataclass
class GraspData:
    """Every window of a benchmark as grasp inputs, with what each window is.

    All arrays have one entry per window. ``inputs`` is ``(n, 64, 64)`` float32; ``classes``,
    ``poses`` str; ``instances``, ``recordings`` (manifest line index), ``windows`` (index within the
    recording) int; ``angle_deg`` the estimated orientation used for back-rotation, ``axis_deg`` the
    ground truth, ``reliable`` whether the estimator trusted its angle (the pipeline abstains otherwise).
    """

    inputs: np.ndarray
    classes: np.ndarray
    instances: np.ndarray
    poses: np.ndarray
    recordings: np.ndarray
    windows: np.ndarray
    angle_deg: np.ndarray
    axis_deg: np.ndarray
    reliable: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.classes)

    @property
    def targets(self) -> np.ndarray:
        """The assigned grasp sets, ``(n, 3)`` bool."""
        return grasp_targets(self.classes)

    @property
    def unseen(self) -> np.ndarray:
        """Windows of the five unseen classes, ``(n,)`` bool."""
        return np.isin(self.classes, UNSEEN_CLASSES)

    @staticmethod
    def concat(parts: "Sequence[GraspData]") -> "GraspData":
        """Several benchmarks' windows as one (e.g. the clean benchmark and a scene copy of it, to train on both).

        The first part's ``meta`` describes the whole; the others are listed in ``meta["also"]`` (their
        ``dataset_dir``, ``manifest_sha256`` and window count). Recording numbers of later parts are shifted past
        the earlier ones', so that a recording number still names one recording.
        """
        if not parts:
            raise ValueError("GraspData.concat needs at least one part")
        if len(parts) == 1:
            return parts[0]
        shift, recordings = 0, []
        for d in parts:
            recordings.append(d.recordings + shift)
            shift += int(d.recordings.max()) + 1 if len(d) else 0
        meta = dict(parts[0].meta)
        meta["also"] = list(meta.get("also", [])) + [{"dataset_dir": d.meta.get("dataset_dir"), "manifest_sha256": d.meta.get("manifest_sha256"),
                         "n_windows": len(d)} for d in parts[1:]]
        cat = {name: np.concatenate([getattr(d, name) for d in parts])
               for name in ("inputs", "classes", "instances", "poses", "windows", "angle_deg", "axis_deg", "reliable")}
        return GraspData(recordings=np.concatenate(recordings), meta=meta, **cat)

    def subset(self, mask: np.ndarray) -> "GraspData":
        """The windows where ``mask`` (bool or indices) selects."""
        return GraspData(
            self.inputs[mask],
            self.classes[mask],
            self.instances[mask],
            self.poses[mask],
            self.recordings[mask],
            self.windows[mask],
            self.angle_deg[mask],
            self.axis_deg[mask],
            self.reliable[mask],
            dict(self.meta),
        )


def _source_hash() -> str:
    """Hash of the code that decides the inputs (orientation, ROI, windows, this input stage)."""
    here = Path(__file__).resolve().parent
    pkg = here.parent
    paths = sorted(
        [here / "_input.py", here / "_dataset.py"]
        + [p for p in (pkg / "orientation").glob("*.py")]
        + [p for p in (pkg / "roi.py", pkg / "windows.py", pkg / "select.py", pkg / "chain.py") if p.exists()]
    )
    h = hashlib.sha256()
    for p in paths:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


_COLUMNS = ("inputs", "classes", "instances", "poses", "recordings", "windows", "angle_deg", "axis_deg", "reliable")


def _recording_inputs(task: tuple[str, int, dict[str, Any], str, int, int, bool, str]) -> dict[str, list[Any]]:
    """One recording's windows as grasp inputs, through the pipeline's own chain (filter, object selection,
    orientation, grasp input). A task of :func:`dvsgrasp.executor.map_tasks`."""
    from ..chain import WindowChain
    from ..io import read_events
    from ..windows import count_windows

    path, r, row, orientation, window, size, noise_filter, scale = task
    truth = orientation == "truth"
    cols: dict[str, list[Any]] = {k: [] for k in _COLUMNS}
    rec = read_events(path)
    chain = WindowChain(rec.sensor_size, "combined" if truth else orientation, noise_filter,
                        input_kwargs={"size": size, "scale": scale})
    for k, w in count_windows(rec.events, window):
        used = chain.filter(w)
        if len(used) < 2:
            continue
        res = chain.after_filter(used, float(row["axis_deg"]) if truth else None, always_input=True)
        if res.input is None:  # no object in view: the pipeline never shows such a window to the heads
            continue
        assert res.orientation is not None
        angle = float(row["axis_deg"]) if truth else float(res.orientation.angle_deg)
        cols["reliable"].append(True if truth else bool(res.orientation.reliable))
        cols["inputs"].append(res.input.astype(np.float16))
        cols["classes"].append(row["class"])
        cols["instances"].append(int(row["instance"]))
        cols["poses"].append(str(row["pose"]))
        cols["recordings"].append(r)
        cols["windows"].append(k)
        cols["angle_deg"].append(angle)
        cols["axis_deg"].append(float(row["axis_deg"]))
    return cols


def _build(
    dataset_dir: Path,
    rows: Sequence[dict[str, Any]],
    orientation: str,
    window: int,
    size: int,
    noise_filter: bool,
    scale: str,
    progress: bool,
    scheduler: str = "processes",
    workers: int = 1,
) -> dict[str, np.ndarray]:
    from tqdm.auto import tqdm

    from ..executor import map_tasks

    if orientation not in ORIENTATIONS:
        raise ValueError(f"orientation must be one of {ORIENTATIONS}, got {orientation!r}")
    tasks = [(str(dataset_dir / row["file"]), r, row, orientation, window, size, noise_filter, scale)
             for r, row in enumerate(rows)]
    cols: dict[str, list[Any]] = {k: [] for k in _COLUMNS}
    for part in tqdm(map_tasks(_recording_inputs, tasks, scheduler, workers), total=len(tasks),
                     desc=f"grasp inputs ({orientation})", unit="rec", disable=not progress):
        for k in _COLUMNS:  # in recording order whatever ran them: the same arrays, the same cache
            cols[k] += part[k]
    if not cols["classes"]:
        raise DvsGraspError(f"{dataset_dir}: no recording holds a full window of {window} events")
    return {
        "inputs": np.stack(cols["inputs"]),
        "classes": np.array(cols["classes"]),
        "instances": np.array(cols["instances"], dtype=np.int64),
        "poses": np.array(cols["poses"]),
        "recordings": np.array(cols["recordings"], dtype=np.int64),
        "windows": np.array(cols["windows"], dtype=np.int64),
        "angle_deg": np.array(cols["angle_deg"], dtype=np.float64),
        "axis_deg": np.array(cols["axis_deg"], dtype=np.float64),
        "reliable": np.array(cols["reliable"], dtype=bool),
    }


def load_grasp_data(
    dataset_dir: str | Path,
    orientation: str = "prst",
    window: int = DEFAULT_WINDOW,
    size: int = INPUT_SIZE,
    cache_dir: str | Path | None = None,
    progress: bool = True,
    noise_filter: bool = True,
    scale: str = "sensor",
    scheduler: str = "processes",
    workers: int = 1,
) -> GraspData:
    """Every window of the benchmark in ``dataset_dir`` as grasp inputs (built once, then read from the cache).

    Parameters
    ----------
    dataset_dir : str or Path
        A benchmark directory with ``manifest.jsonl``.
    orientation : {"prst", "combined", "paper", "pca", "truth"}
        Back-rotation angle: an estimator of :data:`dvsgrasp.orientation.METHODS` (the shipped model was trained
        on ``"prst"``), or the manifest's ground-truth ``axis_deg`` (for studies only). Each window goes through
        the pipeline's :class:`dvsgrasp.chain.WindowChain` (filter, object selection, orientation, input);
        windows that show no object are left out, as the pipeline never shows them to the heads.
    window : int
        Events per window (2000 as in the paper).
    size : int
        Input side (64).
    cache_dir : str, Path or None
        Where the .npz cache lives (default ``<dataset_dir>/cache``).
    progress : bool
        Show a tqdm bar while building.
    noise_filter : bool
        Apply the background-activity filter first, as the pipeline does (default).
    scale : {"roi", "sensor"}
        :func:`grasp_input`'s ``scale``.
    scheduler, workers
        Where the per-recording work of a build runs (:func:`dvsgrasp.executor.map_tasks`); the arrays, and so
        the cache, are the same for every scheduler.

    Raises
    ------
    FileNotFoundError
        The manifest or a recording is missing.
    CorruptDataError, FormatError
        The manifest or a recording is malformed.
    """
    dataset_dir = Path(dataset_dir)
    from ..simulate._dataset import read_manifest

    rows = read_manifest(dataset_dir)
    digest = manifest_sha256(dataset_dir)
    params = {"orientation": orientation, "window": int(window), "size": int(size), "roi_fraction": 0.98, "noise_filter": bool(noise_filter), "scale": scale}
    key_src = json.dumps({"manifest": digest, "params": params, "code": _source_hash()}, sort_keys=True)
    key = hashlib.sha256(key_src.encode()).hexdigest()[:16]
    cache_dir = Path(cache_dir) if cache_dir is not None else dataset_dir / "cache"
    cache = cache_dir / f"grasp_inputs_{key}.npz"
    arrays: dict[str, np.ndarray] | None = None
    if cache.is_file():
        try:
            with np.load(cache, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
        except (OSError, ValueError, KeyError):
            arrays = None  # a damaged cache is rebuilt
    if arrays is None:
        arrays = _build(dataset_dir, rows, orientation, window, size, noise_filter, scale, progress, scheduler,
                        workers)
        cache_dir.mkdir(parents=True, exist_ok=True)
        tmp = cache.with_suffix(".tmp.npz")
        np.savez_compressed(tmp, **arrays)
        tmp.replace(cache)
    dataset_meta: dict[str, Any] = {}
    info = dataset_dir / "benchmark.json"  # the simulator's description of the build (seed, rotations...)
    if info.is_file():
        try:
            dataset_meta = json.loads(info.read_text())
        except (OSError, json.JSONDecodeError):
            raise FormatError(f"{info}: not JSON") from None
    meta = {
        "dataset_dir": str(dataset_dir),
        "manifest_sha256": digest,
        "n_recordings": len(rows),
        "dataset_seed": dataset_meta.get("seed", rows[0].get("seed")),
        "cache": str(cache),
        **params,
    }
    return GraspData(
        arrays["inputs"].astype(np.float32),
        arrays["classes"].astype(str),
        arrays["instances"],
        arrays["poses"].astype(str),
        arrays["recordings"],
        arrays["windows"],
        arrays["angle_deg"],
        arrays["axis_deg"],
        arrays["reliable"],
        meta,
    )
