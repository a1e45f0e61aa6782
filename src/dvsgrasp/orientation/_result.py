"""The result of one orientation estimate, with the diagnostics that plots and tests read."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..roi import RoiFrame

__all__ = ["OrientationResult", "wrap_angle", "angle_error"]


def wrap_angle(angle_deg: Any) -> Any:
    """Wrap an axis angle (degrees) into [−90, 90): an orientation is an axis, so it has period 180°."""
    if isinstance(angle_deg, (float, int)):  # a scalar: Python's float modulo is numpy's, and far cheaper
        return float((float(angle_deg) + 90.0) % 180.0 - 90.0)
    wrapped = (np.asarray(angle_deg, dtype=np.float64) + 90.0) % 180.0 - 90.0
    return float(wrapped) if wrapped.ndim == 0 else wrapped


def angle_error(estimate_deg: Any, truth_deg: Any) -> Any:
    """Circular error between two axis angles, in [0, 90] degrees (mod 180°)."""
    return np.abs(wrap_angle(np.asarray(estimate_deg, dtype=np.float64) - np.asarray(truth_deg, dtype=np.float64)))


@dataclass(frozen=True, eq=False)
class OrientationResult:
    """One window's grasp orientation and how it was found.

    Convention
    ----------
    ``angle_deg`` is the axis angle in degrees from the sensor's +y axis, counter-clockwise positive, in
    [−90, 90): a vertical object is 0°, one leaning with its top to the left is positive. The axis direction is
    ``(dx, dy) = (−sin θ, cos θ)`` (y up). It is NaN only where no axis exists (an empty window, every event in
    one pixel); every other degenerate window carries its estimate with ``reliable=False``.

    Attributes
    ----------
    angle_deg : float
        The estimate (PRST+NDIST: the candidate axis with the smallest W_D, refined between grid axes when
        asked; PCA: the first principal axis).
    reliable : bool
        False for degenerate windows (fewer than ``min_events`` events, one pixel, a single straight line) and,
        for PRST, when the chosen axis' S is below ``min_peak_symmetry`` (clutter, no single object).
    method : str
        The name of the method in :data:`dvsgrasp.orientation.METHODS` (``"combined"``, ``"prst"``, ``"paper"``,
        ``"pca"``...).
    reason : str
        Why the estimate is not reliable ("" when it is).
    n_events : int
        Events in the window (before the noise filter and the ROI).
    n_used : int
        Events inside the ROI after the noise filter.
    axes_deg : ndarray, shape (N,)
        PRST: the N axis angles (N = 36, 5° apart), sensor angles in circular order from the lowest: −90° first
        in the sensor's frame (``prst``, ``paper``); in the object's principal frame (``combined``) the first lies
        in [−90°, −85°) and all differ from the frame's turn (``roi.frame_deg``) by multiples of 5°. The frame images (``smoothed``, ``mirror``) show frame angles, i.e.
        these minus ``roi.frame_deg``.
    symmetry : ndarray, shape (N,)
        PRST: S(θ) of each axis (eq. 2).
    candidates_deg : ndarray, shape (K,)
        PRST: the axes at local maxima of S (circular, 180° period).
    wd : ndarray, shape (K,)
        PRST: the weighted axis-normal distance W_D of each candidate (eq. 4), in frame pixels.
    edge_ok : ndarray of bool, shape (K,)
        PRST: whether each candidate passed the Sobel edge check.
    edge_score : ndarray, shape (K,)
        PRST: the share of the mirror matrix's Sobel gradient energy that lies across the axis (edges parallel
        to it); the check passes when it reaches the threshold.
    chosen : int
        PRST: index of the chosen candidate (−1 when none).
    grid_angle_deg : float
        PRST: the chosen candidate's grid angle, before refinement.
    peak_symmetry : float
        PRST: S(θ) of the chosen axis (1 = a perfect mirror image); low values mean clutter or no object.
    roi : RoiFrame or None
        The spatial ROI.
    smoothed : ndarray or None, shape (size, size)
        PRST: I_s = exp(−f_d(I)² / σ²) (eq. 1), ``smoothed[v, u]``.
    mirror : ndarray or None, shape (size, size)
        PRST: the chosen candidate's mirror matrix W_k = I_s ∘ Γ(I_s) (eq. 3); None when ``combined`` chose
        another candidate than PRST's W_D.
    centroid : (u, v)
        PRST: the centroid of the frame's event pixels, through which every axis passes (frame coordinates).
        PCA: the mean of the ROI events (sensor coordinates).
    eigenvalues : ndarray, shape (2,)
        PCA: the covariance eigenvalues (sensor pixels², largest first); also filled for PRST (degeneracy check).
    pca_deg : float
        Every method: the first principal axis of the ROI's events (the PCA estimate), same convention.
    elongation : float
        Every method: √(λ1/λ2) of those events (1 = round; a pen is about 5).
    selected_share : float
        ``combined``: the share of the window's (filtered) events kept as the object (1.0: nothing dropped);
        NaN for the methods without object selection.
    edges_deg : (float, float)
        ``combined`` with ``edges=True``: the directions of the straight edges left and right of the axis that set
        it (``angle_deg`` is their circular mean: both lie within 10° of the axis, each wrapped); NaN where they did
        not (no prominent edge on both sides; otherwise).
    """

    angle_deg: float
    reliable: bool
    method: str
    reason: str = ""
    n_events: int = 0
    n_used: int = 0
    axes_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    symmetry: np.ndarray = field(default_factory=lambda: np.zeros(0))
    candidates_deg: np.ndarray = field(default_factory=lambda: np.zeros(0))
    wd: np.ndarray = field(default_factory=lambda: np.zeros(0))
    edge_ok: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=bool))
    edge_score: np.ndarray = field(default_factory=lambda: np.zeros(0))
    chosen: int = -1
    grid_angle_deg: float = float("nan")
    peak_symmetry: float = float("nan")
    roi: RoiFrame | None = None
    smoothed: np.ndarray | None = None
    mirror: np.ndarray | None = None
    centroid: tuple[float, float] = (float("nan"), float("nan"))
    eigenvalues: np.ndarray = field(default_factory=lambda: np.full(2, np.nan))
    pca_deg: float = float("nan")
    elongation: float = float("nan")
    selected_share: float = float("nan")
    edges_deg: tuple[float, float] = (float("nan"), float("nan"))

    def to_dict(self, diagnostics: bool = False) -> dict[str, Any]:
        """JSON-ready summary: ``angle_deg`` (None for NaN), ``reliable``, ``method``, ``reason``, counts;
        with ``diagnostics`` also the S curve, candidates, W_D, the edge check and ``edges_deg`` where set."""
        a = self.angle_deg
        d: dict[str, Any] = {
            "angle_deg": None if not np.isfinite(a) else round(float(a), 3),
            "reliable": bool(self.reliable),
            "method": self.method,
        }
        if self.reason:
            d["reason"] = self.reason
        d["n_events"] = int(self.n_events)
        d["n_used"] = int(self.n_used)
        if diagnostics and len(self.axes_deg):
            d["axes_deg"] = [float(v) for v in self.axes_deg]
            d["symmetry"] = [round(float(v), 5) for v in self.symmetry]
            d["candidates_deg"] = [float(v) for v in self.candidates_deg]
            d["wd"] = [round(float(v), 4) for v in self.wd]
            d["edge_ok"] = [bool(v) for v in self.edge_ok]
            d["edge_score"] = [round(float(v), 4) for v in self.edge_score]
            d["peak_symmetry"] = round(float(self.peak_symmetry), 5)
            if np.isfinite(self.edges_deg[0]):
                d["edges_deg"] = [round(float(v), 3) for v in self.edges_deg]
        return d
