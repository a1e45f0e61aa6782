"""Grasp-type detection (paper Sec. II-C): back-rotated 64 × 64 inputs → three one-vs-all heads.

Run time needs only numpy and onnxruntime::

    model = load_model()                          # the shipped default (dvsgrasp/models/default)
    x = grasp_input(window, angle_deg)            # (64, 64) float32, estimated axis vertical
    scores = model.predict(x[None])[0]            # power, pinch, tripod probabilities
    grasp = GRASPS[scores.argmax()]               # the paper's decision

Training (``train_model``) and export need torch (``pip install dvsgrasp[train]``); they import it
only when called.
"""

from __future__ import annotations

from ._base import GraspModel
from ._decision import DECISION_RULES, DEFAULT_RULE, decide
from ._input import INPUT_SIZE, grasp_input, grasp_inputs
from ._knn import KnnGraspModel
from ._metrics import (
    calibration_curve,
    constant_scores,
    exact_set_accuracy,
    exact_set_ceiling,
    expected_calibration_error,
    grasp_metrics,
    paper_rule_accuracy,
    per_head_accuracy,
    per_head_balanced_accuracy,
)
from ._onnx import CLASSIFIERS, OnnxGraspModel, default_model_dir, load_model, read_metadata
from ..taxonomy import (
    CLASSES,
    GRASPS,
    SEEN_CLASSES,
    TABLE_I,
    UNSEEN_CLASSES,
    assigned_grasps,
    grasp_index,
    grasp_targets,
    is_correct,
    paper_rule_correct,
)

__all__ = [
    "GRASPS",
    "TABLE_I",
    "CLASSES",
    "SEEN_CLASSES",
    "UNSEEN_CLASSES",
    "assigned_grasps",
    "grasp_index",
    "grasp_targets",
    "is_correct",
    "paper_rule_correct",
    "decide",
    "DECISION_RULES",
    "DEFAULT_RULE",
    "INPUT_SIZE",
    "grasp_input",
    "grasp_inputs",
    "GraspModel",
    "OnnxGraspModel",
    "KnnGraspModel",
    "load_model",
    "CLASSIFIERS",
    "read_metadata",
    "default_model_dir",
    "paper_rule_accuracy",
    "exact_set_accuracy",
    "exact_set_ceiling",
    "per_head_accuracy",
    "per_head_balanced_accuracy",
    "expected_calibration_error",
    "calibration_curve",
    "constant_scores",
    "grasp_metrics",
    "train_model",
    "export_model",
    "load_grasp_data",
]


def __getattr__(name: str):
    # torch-dependent and dataset entry points, imported on first use
    if name in ("train_model", "export_model"):
        from . import _train

        return getattr(_train, name)
    if name == "load_grasp_data":
        from ._dataset import load_grasp_data

        return load_grasp_data
    raise AttributeError(f"module 'dvsgrasp.grasp' has no attribute {name!r}")
