"""What every grasp classifier offers: ``predict`` → (n, 3) probabilities, plus the per-head decisions."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

from ..taxonomy import GRASPS

__all__ = ["GraspModel", "as_input_batch"]


def as_input_batch(inputs: Any, size: int) -> np.ndarray:
    """``inputs`` as a C-contiguous ``(n, size, size)`` float32 array (a single frame becomes n = 1).

    Raises
    ------
    ValueError
        ``inputs`` is not ``(size, size)`` or ``(n, size, size)`` (``(n, 1, size, size)`` is accepted too).
    """
    x = np.asarray(inputs, dtype=np.float32)
    if x.ndim == 4 and x.shape[1] == 1:
        x = x[:, 0]
    if x.ndim == 2:
        x = x[None]
    if x.ndim != 3 or x.shape[1:] != (size, size):
        raise ValueError(f"grasp inputs must have shape ({size}, {size}) or (n, {size}, {size}), got {np.shape(inputs)}")
    return np.ascontiguousarray(x)


class GraspModel:
    """A grasp-type classifier: three one-vs-all scores per window, in :data:`GRASPS` order.

    Attributes
    ----------
    grasps : tuple of str
        The column names, :data:`GRASPS`.
    thresholds : ndarray of float32, shape (3,)
        Per-head decision thresholds: head j says "applicable" when ``score[:, j] >= thresholds[j]``.
    metadata : dict
        What the model was trained on and how (see ``docs/grasp.md``).
    input_size : int
        Side of the square input frame (64).
    """

    grasps: tuple[str, ...] = GRASPS
    name = "grasp model"

    def __init__(self, thresholds: Any, metadata: Mapping[str, Any] | None = None, input_size: int = 64) -> None:
        self.thresholds = np.asarray(thresholds, dtype=np.float32).reshape(len(GRASPS))
        self.metadata = dict(metadata or {})
        self.input_size = int(input_size)

    @property
    def input_kwargs(self) -> dict[str, Any]:
        """The :func:`~dvsgrasp.grasp.grasp_input` parameters this model was trained with (``size``, ``scale``, ``roi_fraction``)."""
        inp = self.metadata.get("input", {})
        return {"size": self.input_size, "scale": inp.get("scale", "sensor"), "roi_fraction": inp.get("roi_fraction", 0.98)}

    def predict(self, inputs: Any) -> np.ndarray:  # pragma: no cover - abstract
        """Scores ``(n, 3)`` in [0, 1] (float64 for the CNNs, float32 for k-NN) for ``inputs`` of shape ``(n, 64, 64)`` (or one ``(64, 64)`` frame)."""
        raise NotImplementedError

    def predict_sets(self, inputs: Any) -> np.ndarray:
        """Each head's yes/no at its threshold: ``(n, 3)`` bool — the predicted set of applicable grasps."""
        return self.predict(inputs) >= self.thresholds

    def decide(self, inputs: Any) -> np.ndarray:
        """The paper's decision: index (into :data:`GRASPS`) of the highest-scoring head, ``(n,)`` int."""
        return np.argmax(self.predict(inputs), axis=1)

    def __repr__(self) -> str:
        th = ", ".join(f"{g}≥{t:.2f}" for g, t in zip(self.grasps, self.thresholds))
        return f"<{type(self).__name__} {self.name} ({th})>"
