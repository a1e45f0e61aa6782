"""The torch-free run-time: load a model directory and score windows through onnxruntime.

A model directory holds::

    metadata.json   what it is (grasps, thresholds, input parameters, training data, split, version)
    model.onnx      the three heads in one graph: input (n, 1, 64, 64) → probabilities (n, 3)
    knn.npz         the k-NN baseline's reference windows (uint8-quantised frames + grasp sets)
    weights.pt      the torch weights (training and the parity test only; optional at run time)
"""

from __future__ import annotations

import json
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any, Callable, Mapping

import numpy as np

from ..errors import ModelError
from ._base import GraspModel, as_input_batch
from ._knn import KnnGraspModel
from ..taxonomy import GRASPS

__all__ = ["OnnxGraspModel", "load_model", "default_model_dir", "read_metadata", "MODEL_FORMAT", "CLASSIFIERS"]

#: The ``format`` value every metadata.json carries.
MODEL_FORMAT = "dvsgrasp-grasp-model/1"


def default_model_dir() -> Path:
    """The model shipped inside the package (``dvsgrasp/models/default``)."""
    return Path(str(resources.files("dvsgrasp") / "models" / "default"))


def read_metadata(model_dir: str | Path) -> dict[str, Any]:
    """Read and check ``model_dir/metadata.json``.

    Raises
    ------
    ModelError
        The directory or file is missing, not JSON, or lacks the fields a model needs.
    """
    model_dir = Path(model_dir)
    meta_path = model_dir / "metadata.json"
    if not model_dir.is_dir():
        raise ModelError(f"{model_dir}: no such model directory")
    if not meta_path.is_file():
        raise ModelError(f"{meta_path}: missing (a model directory needs metadata.json; train one with `dvsgrasp train`)")
    try:
        meta = json.loads(meta_path.read_text())
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ModelError(f"{meta_path}: unreadable ({exc})") from None
    if not isinstance(meta, dict) or meta.get("format") != MODEL_FORMAT:
        raise ModelError(f"{meta_path}: not a dvsgrasp grasp model (expected format {MODEL_FORMAT!r})")
    if tuple(meta.get("grasps", ())) != GRASPS:
        raise ModelError(f"{meta_path}: grasps are {meta.get('grasps')}, expected {list(GRASPS)}")
    th = meta.get("thresholds")
    if not isinstance(th, dict) or set(th) != set(GRASPS) or not all(isinstance(th[g], (int, float)) for g in GRASPS):
        raise ModelError(f"{meta_path}: 'thresholds' must map each of {list(GRASPS)} to a number")
    size = meta.get("input", {}).get("size")
    if not isinstance(size, int) or size < 2:
        raise ModelError(f"{meta_path}: 'input.size' must be an integer ≥ 2")
    return meta


class OnnxGraspModel(GraspModel):
    """The three grasp CNNs run by onnxruntime on one thread (lowest latency for one window).

    Use :func:`load_model` rather than building one directly.
    """

    name = "CNN3"

    def __init__(self, onnx_path: str | Path, metadata: Mapping[str, Any], threads: int = 1) -> None:
        import onnxruntime as ort

        th = metadata["thresholds"]
        super().__init__([th[g] for g in GRASPS], metadata, input_size=int(metadata["input"]["size"]))
        opts = ort.SessionOptions()
        opts.intra_op_num_threads = int(threads)
        opts.inter_op_num_threads = 1
        opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
        opts.log_severity_level = 3
        try:
            self._session = ort.InferenceSession(str(onnx_path), opts, providers=["CPUExecutionProvider"])
        except Exception as exc:  # onnxruntime raises its own (non-exported) exception types
            raise ModelError(f"{onnx_path}: onnxruntime cannot load it ({str(exc).splitlines()[0]})") from None
        ins, outs = self._session.get_inputs(), self._session.get_outputs()
        if len(ins) != 1 or len(outs) != 1 or list(ins[0].shape[1:]) != [1, self.input_size, self.input_size]:
            raise ModelError(
                f"{onnx_path}: expected one input (n, 1, {self.input_size}, {self.input_size}) and one output, "
                f"got inputs {[i.shape for i in ins]}"
            )
        self._in = ins[0].name
        self._out = outs[0].name
        self.path = Path(onnx_path)

    def predict(self, inputs: Any) -> np.ndarray:
        """Probabilities ``(n, 3)`` float64, columns power, pinch, tripod, for ``(n, 64, 64)`` inputs.

        float64 because a confident head's probability is 1 − 1e-9, not 1.0: ties between confident
        heads (which ``argmax`` would settle by column order) stay apart. Models exported before the
        graph computed its sigmoid in float64 give float32 values, returned as float64.
        """
        x = as_input_batch(inputs, self.input_size)
        if len(x) == 0:
            return np.zeros((0, len(GRASPS)), dtype=np.float64)
        (p,) = self._session.run([self._out], {self._in: x[:, None]})
        return np.asarray(p, dtype=np.float64).reshape(len(x), len(GRASPS))


def _load_knn(model_dir: Path, meta: Mapping[str, Any], k: int | None) -> KnnGraspModel:
    path = model_dir / meta.get("files", {}).get("knn", "knn.npz")
    if not path.is_file():
        raise ModelError(f"{path}: missing (this model directory has no k-NN reference set)")
    try:
        with np.load(path) as z:
            frames = z["frames"]
            targets = z["targets"]
            scale = float(z["scale"]) if "scale" in z else 1.0
    except (OSError, KeyError, ValueError) as exc:
        raise ModelError(f"{path}: unreadable k-NN reference set ({exc})") from None
    kk = int(k if k is not None else meta.get("knn", {}).get("k", 2))
    try:
        return KnnGraspModel(frames.astype(np.float32) / scale, targets, kk, metadata=meta)
    except ValueError as exc:
        raise ModelError(f"{path}: inconsistent k-NN reference set ({exc})") from None


def _load_cnn(model_dir: Path, meta: Mapping[str, Any], k: int | None, threads: int) -> GraspModel:
    onnx_path = model_dir / meta.get("files", {}).get("onnx", "model.onnx")
    if not onnx_path.is_file():
        raise ModelError(f"{onnx_path}: missing (export it with `dvsgrasp export {model_dir} --onnx {onnx_path}`)")
    return OnnxGraspModel(onnx_path, meta, threads=threads)


#: The grasp classifiers a model directory can serve: name -> loader ``(model_dir, metadata, k, threads)``. The CLI's
#: ``--classifier`` choices come from here; adding a classifier is one loader and one entry.
CLASSIFIERS: dict[str, Callable[[Path, Mapping[str, Any], "int | None", int], GraspModel]] = {
    "cnn": _load_cnn,
    "knn": lambda model_dir, meta, k, threads: _load_knn(model_dir, meta, k),
}


def load_model(path: str | Path | None = None, classifier: str = "cnn", k: int | None = None, threads: int = 1) -> GraspModel:
    """Load a grasp model directory (``None``: the default model shipped with the package).

    Parameters
    ----------
    path : str, Path or None
        A directory written by ``dvsgrasp train``.
    classifier : {"cnn", "knn"}
        A name in :data:`CLASSIFIERS`: the three CNNs (through onnxruntime, no torch needed) or the k-NN baseline
        on the directory's reference windows.
    k : int, optional
        Neighbours for ``classifier="knn"`` (default: the metadata's, 2).
    threads : int
        onnxruntime intra-op threads (1 = lowest latency per window).

    Returns
    -------
    GraspModel
        ``.predict(inputs) -> (n, 3)`` scores in :data:`GRASPS` order (float64 for the CNNs), ``.thresholds``, ``.metadata``.

    Raises
    ------
    ModelError
        The directory is missing, unreadable or inconsistent (one-line message naming the file).
    ValueError
        ``classifier`` is not in :data:`CLASSIFIERS`.
    """
    loader = CLASSIFIERS.get(classifier)
    if loader is None:
        raise ValueError(f"classifier must be one of {tuple(CLASSIFIERS)}, got {classifier!r}")
    model_dir = default_model_dir() if path is None else Path(path)
    return loader(model_dir, read_metadata(model_dir), k, threads)


@lru_cache(maxsize=4)
def worker_model(model_dir: str | None = None, classifier: str = "cnn") -> GraspModel:
    """:func:`load_model`, once per process: an onnxruntime session does not travel to the workers of
    :func:`dvsgrasp.executor.map_tasks`; its directory does (None: the shipped model)."""
    return load_model(model_dir, classifier=classifier)
