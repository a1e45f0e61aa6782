"""The paper's baseline: a k-nearest-neighbour grasp classifier on the same 64 × 64 inputs.

Each head's score is the (rank-tie-broken) fraction of the k nearest training windows (Euclidean
distance on the flattened frames) whose class has that grasp type — three one-vs-all k-NN
classifiers sharing one neighbour search. Ties are broken towards the nearer neighbours (a weight
``1 + 1e-6·(k − rank)``), then by :data:`GRASPS` order, so that ``k = 2`` with two neighbours that
disagree follows the nearer one. A head says "applicable" when at least half the neighbours agree
(threshold 0.5).
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from ._base import GraspModel, as_input_batch

__all__ = ["KnnGraspModel", "knn_neighbours", "knn_scores"]

_CHUNK = 256


def knn_neighbours(reference: np.ndarray, queries: np.ndarray, k: int) -> np.ndarray:
    """Indices ``(n, k)`` of each query's k nearest reference rows, nearest first (Euclidean).

    ``reference`` is ``(m, d)`` and ``queries`` ``(n, d)``, both float32; computed in chunks so the
    distance matrix never exceeds ``256 × m``.
    """
    m = len(reference)
    if not 1 <= k <= m:
        raise ValueError(f"k must be between 1 and the number of reference windows ({m}), got {k}")
    ref = np.ascontiguousarray(reference, dtype=np.float32)
    ref_sq = np.einsum("ij,ij->i", ref, ref)
    out = np.empty((len(queries), k), dtype=np.intp)
    for start in range(0, len(queries), _CHUNK):
        q = np.ascontiguousarray(queries[start : start + _CHUNK], dtype=np.float32)
        # ||q||² is the same for every reference row, so it does not change the ranking.
        d = ref_sq[None, :] - 2.0 * (q @ ref.T)
        part = np.argpartition(d, k - 1, axis=1)[:, :k] if k < m else np.tile(np.arange(m), (len(q), 1))
        order = np.argsort(np.take_along_axis(d, part, axis=1), axis=1, kind="stable")
        out[start : start + len(q)] = np.take_along_axis(part, order, axis=1)
    return out


def knn_scores(neighbours: np.ndarray, reference_targets: np.ndarray, k: int | None = None) -> np.ndarray:
    """Scores ``(n, 3)`` float32 from neighbour indices (nearest first), using the first ``k`` of them."""
    nb = neighbours if k is None else neighbours[:, :k]
    kk = nb.shape[1]
    w = 1.0 + 1e-6 * (kk - np.arange(kk))
    votes = reference_targets[nb].astype(np.float64)  # (n, k, 3)
    return (np.einsum("nkg,k->ng", votes, w) / w.sum()).astype(np.float32)


class KnnGraspModel(GraspModel):
    """k-NN grasp classifier with the same ``predict`` as the CNN model.

    Parameters
    ----------
    reference_inputs : ndarray, shape (m, 64, 64)
        The training windows' grasp inputs.
    reference_targets : ndarray of bool, shape (m, 3)
        Their classes' grasp sets (``grasp_targets``).
    k : int
        Number of neighbours (the paper's best: 2).
    """

    name = "k-NN"

    def __init__(
        self,
        reference_inputs: Any,
        reference_targets: Any,
        k: int = 2,
        metadata: Mapping[str, Any] | None = None,
    ) -> None:
        ref = np.asarray(reference_inputs, dtype=np.float32)
        if ref.ndim != 3 or ref.shape[1] != ref.shape[2]:
            raise ValueError(f"reference_inputs must be (m, size, size), got {ref.shape}")
        tg = np.asarray(reference_targets, dtype=bool)
        if tg.shape != (len(ref), 3):
            raise ValueError(f"reference_targets must be ({len(ref)}, 3), got {tg.shape}")
        super().__init__([0.5, 0.5, 0.5], metadata, input_size=ref.shape[1])
        self.reference = ref.reshape(len(ref), -1)
        self.reference_targets = tg
        self.k = int(k)
        self.name = f"k-NN (k={self.k})"

    def neighbours(self, inputs: Any, k: int | None = None) -> np.ndarray:
        """Indices ``(n, k)`` of the nearest reference windows, nearest first."""
        x = as_input_batch(inputs, self.input_size)
        return knn_neighbours(self.reference, x.reshape(len(x), -1), self.k if k is None else int(k))

    def predict(self, inputs: Any) -> np.ndarray:
        """Per-head fraction of the k nearest reference windows whose class has the grasp, ``(n, 3)`` float32."""
        return knn_scores(self.neighbours(inputs), self.reference_targets)

    def predict_many_k(self, inputs: Any, ks: Sequence[int]) -> dict[int, np.ndarray]:
        """Scores for several k from one neighbour search: ``{k: (n, 3)}``."""
        nb = self.neighbours(inputs, max(ks))
        return {int(k): knn_scores(nb, self.reference_targets, int(k)) for k in ks}
