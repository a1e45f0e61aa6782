"""PRST + NDIST (paper Section II-B): symmetry axes of the smoothed ROI frame, the one with the least spread.

Steps, in the paper's words and numbers
---------------------------------------
1. Smoothing (eq. 1): ``I_s = exp(−f_d(I)² / σ²)``, σ = 10 frame pixels, ``f_d`` the Euclidean distance
   transform to the nearest event pixel (scipy's exact EDT).
2. PRST (eq. 2): N = 36 axes through the centroid of the frame's event pixels, 5° apart;
   ``S(θ) = Σ I_s · Γ_θ(I_s) / Σ I_s²`` with ``Γ_θ`` the reflection about the axis.
3. Candidates: the local maxima of S over the axes (circular: the axis at −90° neighbours the one at +85°).
4. Mirror matrix (eq. 3) ``W_k = I_s ∘ Γ_θk(I_s)`` of each candidate and the Sobel edge check: the candidate
   passes when the edges parallel to its axis carry enough of W_k's Sobel gradient (see :func:`edge_scores`).
5. NDIST (eq. 4): ``W_D(k) = Σ W_k · Dist / Σ W_k`` with ``Dist`` the distance of each pixel from the axis;
   the grasp orientation is the passing candidate with the smallest W_D.
6. (Ours, optional, on by default) the chosen grid angle is refined by a parabola through S at the chosen
   axis and its two neighbours, so the answer is not limited to the 5° grid.

How it is fast
--------------
The reflection is done by gathering, not by rotating images. The centroid is rounded to the half-pixel grid
(at most 0.25 frame pixel off, far below σ = 10), which makes every reflection a fixed map between pixel
centres up to an integer shift: for each of the four half-pixel parities and each axis, a nearest-neighbour
index map over a (2·size + 2)² canvas is precomputed once. A window then costs one distance transform, one
gather of 36 × size² values and one matrix-vector product for all of S(θ).

Convention
----------
Frame coordinates ``(u, v)``, v up, ``image[v, u]``, pixel centres at ``u + 0.5``. The axis at angle θ
(degrees from +v, counter-clockwise) has direction ``(−sin θ, cos θ)`` and normal ``(cos θ, sin θ)``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from .. import _accel

__all__ = [
    "PrstTables",
    "prst_tables",
    "smooth",
    "frame_centroid",
    "symmetry_curve",
    "symmetry_curve_reference",
    "local_maxima",
    "edge_scores",
    "weighted_distances",
    "mirror_checks",
    "refine_peak",
    "DEFAULT_SIGMA",
    "DEFAULT_N_AXES",
    "DEFAULT_EDGE_THRESHOLD",
]

#: σ of eq. (1), in frame pixels (the paper's fixed value).
DEFAULT_SIGMA = 10.0
#: Number of axes (5° apart over 180°).
DEFAULT_N_AXES = 36
#: Minimum share of the mirror matrix's Sobel gradient energy across the axis (edges parallel to it).
DEFAULT_EDGE_THRESHOLD = 0.65
#: Frame pixels by which I_s is extended beyond the frame on every side, so reflections do not fall off it.
DEFAULT_MARGIN = 14
#: Sample step of the S sum over the disc (1 = every pixel).
DEFAULT_STRIDE = 2


@dataclass(frozen=True, eq=False)
class PrstTables:
    """Precomputed reflection tables for one frame size, axis count, margin and disc (see the module notes).

    The canvas (``canvas × canvas``, flattened) holds the extended I_s placed so that the half-pixel-rounded
    centroid sits at its centre; for each of the four half-pixel parities (``au + 2 av``):

    - ``disc[parity]``: flat indices of the canvas pixels within ``radius`` of the centre (the S domain);
    - ``inverse[parity]``: the same pixels reflected through the centre (point inversion);
    - ``maps[parity]``: (n_half, n_disc) flat indices of each disc pixel reflected about each of the first
      ``n_half`` axes (nearest pixel); the other half follows by point inversion (see :func:`symmetry_curve`).
    """

    size: int
    n_axes: int
    margin: int
    radius: float
    stride: int
    canvas: int
    axes_deg: np.ndarray  # (n_axes,)
    disc: tuple[np.ndarray, ...]
    inverse: tuple[np.ndarray, ...]
    maps: tuple[np.ndarray, ...]
    frame_maps: tuple[np.ndarray, ...]  # per parity (n_axes, canvas, canvas) int32: every canvas pixel reflected


def _reflection_matrices(axes_deg: np.ndarray) -> np.ndarray:
    """(n, 2, 2) reflections about the axes with directions d = (−sin θ, cos θ) in (u, v): R = 2 d dᵀ − I."""
    th = np.radians(axes_deg)
    c, s = np.cos(th), np.sin(th)
    return np.stack([np.stack([2 * s * s - 1, -2 * s * c], -1), np.stack([-2 * s * c, 2 * c * c - 1], -1)], -2)


def _canvas_centre(k: int, parity: int) -> tuple[float, float]:
    return k // 2 + 0.5 * (parity % 2), k // 2 + 0.5 * (parity // 2)


@lru_cache(maxsize=8)
def prst_tables(
    size: int,
    n_axes: int = DEFAULT_N_AXES,
    margin: int = DEFAULT_MARGIN,
    radius: float | None = None,
    stride: int = DEFAULT_STRIDE,
) -> PrstTables:
    """Tables for a ``size × size`` frame and ``n_axes`` axes from −90°, ``180 / n_axes`` apart.

    ``radius`` (frame pixels) of the disc over which S is summed defaults to the frame's half diagonal + 2.
    ``stride`` 2 sums S over every second pixel of the disc in u and v (a lattice symmetric about the centre,
    the reflected values still read at full resolution): I_s varies over σ = 10 pixels, so the sum changes by
    well under 1 % and the work by a factor of four.
    """
    if radius is None:
        radius = size / np.sqrt(2.0) + 2.0
    # room for the extended frame and for the whole disc around any centroid in the frame (a small frame with a
    # small margin would otherwise read off the canvas)
    k = max(2 * (size + margin) + 2, 2 * int(np.ceil(radius)) + 4)
    axes = -90.0 + (180.0 / n_axes) * np.arange(n_axes)
    n_half = n_axes // 2 if n_axes % 2 == 0 else n_axes
    rm = _reflection_matrices(axes[:n_half])
    rm_all = _reflection_matrices(axes)
    centres = np.arange(k, dtype=np.float64) + 0.5
    discs, inverses, maps, frame_maps = [], [], [], []
    for parity in range(4):
        cu, cv = _canvas_centre(k, parity)
        ru, rv = np.meshgrid(centres - cu, centres - cv)  # [v, u]
        inside = ru * ru + rv * rv <= radius * radius
        if stride > 1:
            # keep |r| in {0, 2, 4, ...} (integer offsets) or {0.5, 2.5, ...} (half-integer): closed under inversion
            inside &= (np.rint(np.abs(ru) - 0.5 * (1 - parity % 2)) % stride == 0)
            inside &= (np.rint(np.abs(rv) - 0.5 * (1 - parity // 2)) % stride == 0)
        pv_i, pu_i = np.nonzero(inside)
        ru_d, rv_d = ru[inside], rv[inside]
        discs.append((pv_i * k + pu_i).astype(np.intp))
        # point inversion through the centre: canvas pixel 2C − P − 1 (exact: the centre is on the half grid)
        iu = np.rint(2 * cu - pu_i - 1).astype(np.intp)
        iv = np.rint(2 * cv - pv_i - 1).astype(np.intp)
        inverses.append(iv * k + iu)
        qu = np.floor(cu + rm[:, 0, 0, None] * ru_d + rm[:, 0, 1, None] * rv_d).astype(np.intp)
        qv = np.floor(cv + rm[:, 1, 0, None] * ru_d + rm[:, 1, 1, None] * rv_d).astype(np.intp)
        maps.append(np.clip(qv, 0, k - 1) * k + np.clip(qu, 0, k - 1))
        fu = np.floor(cu + rm_all[:, 0, 0, None, None] * ru + rm_all[:, 0, 1, None, None] * rv)
        fv = np.floor(cv + rm_all[:, 1, 0, None, None] * ru + rm_all[:, 1, 1, None, None] * rv)
        frame_maps.append((np.clip(fv, 0, k - 1) * k + np.clip(fu, 0, k - 1)).astype(np.int32))
    return PrstTables(
        size=size,
        n_axes=n_axes,
        margin=margin,
        radius=float(radius),
        stride=int(stride),
        canvas=k,
        axes_deg=axes,
        disc=tuple(discs),
        inverse=tuple(inverses),
        maps=tuple(maps),
        frame_maps=tuple(frame_maps),
    )


@lru_cache(maxsize=8)
def _gauss_lut(size: int, sigma: float) -> np.ndarray:
    d2 = np.arange(2 * size * size + 1, dtype=np.float64)
    return np.exp(-d2 / (sigma * sigma)).astype(np.float32)


@lru_cache(maxsize=8)
def _grid_indices(size: int) -> np.ndarray:
    return np.indices((size, size), dtype=np.int32)


def smooth(image: np.ndarray, sigma: float = DEFAULT_SIGMA) -> np.ndarray:
    """Eq. (1): ``I_s = exp(−f_d(I)² / σ²)``, ``f_d`` the exact Euclidean distance to the nearest event pixel.

    Parameters
    ----------
    image : ndarray, shape (size, size)
        Occupancy (nonzero = event pixel); must hold at least one event pixel.
    sigma : float
        In frame pixels.

    Returns
    -------
    ndarray, float32, same shape; 1 on event pixels.
    """
    size = image.shape[0]
    if image.ndim != 2 or image.shape[1] != size:
        raise ValueError(f"expected a square image, got shape {image.shape}")
    # integer squared distances: a table look-up replaces sqrt and exp
    fast = _accel.compiled()
    if fast is not None:  # the exact distance transform, compiled (dvsgrasp._accel): the same integers
        d2 = np.empty((size, size), dtype=np.int32)
        fast.sqdist(np.ascontiguousarray(image != 0).view(np.uint8), size, size, d2)
    else:
        from scipy import ndimage as ndi  # 0.3 s to import in a new process: only without the compiled loops

        ft = ndi.distance_transform_edt(image == 0, return_distances=False, return_indices=True)
        d = ft - _grid_indices(size)
        d2 = d[0] * d[0] + d[1] * d[1]
    return _gauss_lut(size, float(sigma)).take(d2)


def frame_centroid(image: np.ndarray) -> tuple[float, float]:
    """Mean pixel centre ``(u, v)`` of the event pixels of a frame ("the centroid of the events in I_s")."""
    fast = _accel.compiled()
    if fast is not None and image.dtype == np.float32:  # one compiled pass; the sums are exact either way
        n, su, sv = fast.occupancy_sums(np.ascontiguousarray(image), image.shape[0], image.shape[1])
        return su / n, sv / n
    occ = image != 0
    n = float(np.count_nonzero(occ))
    c = np.arange(image.shape[0], dtype=np.float64) + 0.5
    return float(occ.sum(axis=0) @ c) / n, float(occ.sum(axis=1) @ c[: image.shape[0]]) / n


@lru_cache(maxsize=8)
def _falloff(size: int, margin: int, sigma: float) -> np.ndarray:
    """exp(−δ²/σ²) over the extended frame, δ the distance out of the frame (0 inside)."""
    span = np.arange(size + 2 * margin)
    out = np.maximum(np.maximum(margin - span, span - (size + margin - 1)), 0)
    d2 = out[:, None] ** 2 + out[None, :] ** 2
    return np.exp(-d2 / (sigma * sigma)).astype(np.float32)


@lru_cache(maxsize=8)
def _edge_index(size: int, margin: int) -> np.ndarray:
    """Flat frame index of the nearest frame pixel for every pixel of the extended frame (edge padding)."""
    span = np.clip(np.arange(size + 2 * margin) - margin, 0, size - 1)
    return (span[:, None] * size + span[None, :]).astype(np.intp)


@dataclass(frozen=True, eq=False)
class Reflector:
    """One window's extended I_s on the canvas, with the centroid (rounded to the half-pixel grid) at its
    centre; reflects frame pixels about any axis through the centroid (see :func:`symmetry_curve`)."""

    tables: PrstTables
    canvas: np.ndarray  # flat, float32
    parity: int
    offset: tuple[int, int]  # canvas index of frame pixel (0, 0): (ou, ov)
    centre: tuple[float, float]  # (cu, cv), frame coordinates

    def reflect_axes(self, axis_index: np.ndarray, step: int = 1) -> np.ndarray:
        """``Γ_θ(I_s)`` on the frame for grid axes (indices into ``tables.axes_deg``): (len, size, size), or on
        every ``step``-th pixel of the frame in u and v."""
        t = self.tables
        ou, ov = self.offset
        return self.canvas.take(t.frame_maps[self.parity][axis_index, ov : ov + t.size : step, ou : ou + t.size : step])

    def reflect(self, angles_deg: np.ndarray) -> np.ndarray:
        """``Γ_θ(I_s)`` on the frame for any angles: (len(angles), size, size), nearest pixel."""
        t = self.tables
        k, n = t.canvas, t.size
        rm = _reflection_matrices(np.asarray(angles_deg, dtype=np.float64)).astype(np.float32)
        c = np.arange(n, dtype=np.float32) + np.float32(0.5)
        ccu, ccv = _canvas_centre(k, self.parity)
        ru = (c - np.float32(self.centre[0]))[None, None, :]
        rv = (c - np.float32(self.centre[1]))[None, :, None]
        # canvas coordinates of the reflected pixel centres; the canvas rim is always empty, so clip
        qu = (rm[:, 0, 0, None, None] * ru + (rm[:, 0, 1, None, None] * rv + np.float32(ccu))).astype(np.intp)
        qv = (rm[:, 1, 0, None, None] * ru + (rm[:, 1, 1, None, None] * rv + np.float32(ccv))).astype(np.intp)
        np.clip(qu, 0, k - 1, out=qu)
        np.clip(qv, 0, k - 1, out=qv)
        qv *= k
        qv += qu
        return self.canvas.take(qv)


def make_reflector(
    smoothed: np.ndarray,
    centroid: tuple[float, float],
    sigma: float = DEFAULT_SIGMA,
    n_axes: int = DEFAULT_N_AXES,
    margin: int = DEFAULT_MARGIN,
    stride: int = DEFAULT_STRIDE,
) -> Reflector:
    """Place the extended I_s on the canvas so that the centroid (rounded to the half-pixel grid) is its centre.

    Beyond the frame, I_s continues as its border value times ``exp(−δ²/σ²)``, δ the distance out of the frame
    (a lower bound of the true distance to the nearest event, exact where that event lies straight inwards):
    the paper's eq. (1) is defined on the whole plane, and a reflection must not fall off a 60-pixel frame
    that the object fills by construction.
    """
    size = smoothed.shape[0]
    t = prst_tables(size, n_axes, margin, None, stride)
    k = t.canvas
    tu, tv = int(round(2 * centroid[0])), int(round(2 * centroid[1]))
    parity = tu % 2 + 2 * (tv % 2)
    cu, cv = tu / 2.0, tv / 2.0
    ccu, ccv = _canvas_centre(k, parity)
    ou, ov = int(round(ccu - cu)), int(round(ccv - cv))
    canvas = np.empty(k * k, dtype=np.float32)
    fast = _accel.compiled()
    if fast is not None and smoothed.dtype == np.float32:  # one compiled pass: the same float32 products
        fast.reflector_canvas(np.ascontiguousarray(smoothed), size, margin, _falloff(size, margin, float(sigma)), k,
                              ou, ov, canvas)
    else:
        ext = smoothed.reshape(-1).take(_edge_index(size, margin)) * _falloff(size, margin, float(sigma))
        canvas.fill(0.0)
        canvas.reshape(k, k)[ov - margin : ov + size + margin, ou - margin : ou + size + margin] = ext
    return Reflector(tables=t, canvas=canvas, parity=parity, offset=(ou, ov), centre=(cu, cv))


def symmetry_curve(
    smoothed: np.ndarray,
    centroid: tuple[float, float],
    n_axes: int = DEFAULT_N_AXES,
    sigma: float = DEFAULT_SIGMA,
    margin: int = DEFAULT_MARGIN,
    stride: int = DEFAULT_STRIDE,
) -> tuple[np.ndarray, np.ndarray, Reflector]:
    """Eq. (2) for every axis at once, summed over a disc around the centroid.

    ``S(θ) = Σ_D I_s · Γ_θ(I_s) / Σ_D I_s²`` over the disc D of the tables' radius around the (half-pixel
    rounded) centroid, I_s extended beyond the frame (:func:`make_reflector`). A disc is mapped onto itself by
    every reflection through its centre, so S ≤ 1 with equality for a mirror-symmetric image, and no axis is
    favoured by the frame's square shape (over the square frame itself, S leans towards 0°, ±45° and 90°).

    The axes θ and θ + 90° share one gather: reflecting about θ + 90° is reflecting about θ after a point
    inversion through the centre, and the disc is point-symmetric, so
    ``Σ_D I_s(p) Γ_{θ+90}(p) = Σ_D I_s(2c − q) Γ_θ(q)``.

    Returns
    -------
    axes_deg : ndarray, shape (n_axes,)
    symmetry : ndarray, shape (n_axes,)
    reflector : Reflector
        Gives ``Γ_θ(I_s)`` on the frame for the mirror matrices.
    """
    ref = make_reflector(smoothed, centroid, sigma, n_axes, margin, stride)
    t = ref.tables
    p = ref.parity
    half = len(t.maps[p]) != n_axes  # the second half of the axes by point inversion
    # the sums in float64 (float32 values, so every product is exact): the compiled loop and numpy's product
    # agree to the last bits, whatever order each adds in
    fast = _accel.compiled()
    if fast is not None:
        sym = np.empty(n_axes, dtype=np.float64)
        fast.symmetry_sums(ref.canvas, t.disc[p], t.maps[p], t.inverse[p] if half else b"", sym)
        return t.axes_deg, sym, ref
    f = ref.canvas.take(t.disc[p]).astype(np.float64)
    g = ref.canvas.take(t.maps[p]).astype(np.float64)  # (n_half, n_disc)
    den = float(f @ f)
    if not half:
        sym = (g @ f) / den
    else:
        j = ref.canvas.take(t.inverse[p]).astype(np.float64)
        sym = np.concatenate([g @ f, g @ j]) / den
    return t.axes_deg, sym, ref


def symmetry_curve_reference(
    smoothed: np.ndarray,
    centroid: tuple[float, float],
    axes_deg: np.ndarray,
    sigma: float = DEFAULT_SIGMA,
    margin: int = DEFAULT_MARGIN,
    radius: float | None = None,
    order: int = 1,
) -> np.ndarray:
    """The straightforward eq. (2): reflect the extended I_s with ``scipy.ndimage.affine_transform`` once per
    axis and sum over the same disc as :func:`symmetry_curve`. Slow; for tests and the speed benchmark."""
    size = smoothed.shape[0]
    if radius is None:
        radius = size / np.sqrt(2.0) + 2.0
    cu, cv = round(2 * centroid[0]) / 2.0, round(2 * centroid[1]) / 2.0
    ext = (np.pad(smoothed, margin, mode="edge") * _falloff(size, margin, float(sigma))).astype(np.float64)
    # a canvas big enough for the whole disc, the extended frame at its centre
    pad = int(np.ceil(radius)) + 2
    big = np.pad(ext, pad)
    eu, ev = cu + margin + pad, cv + margin + pad  # the centroid in big's (u, v) coordinates
    centres = np.arange(big.shape[0], dtype=np.float64) + 0.5
    ru, rv = np.meshgrid(centres - eu, centres - ev)
    disc = ru * ru + rv * rv <= radius * radius
    centre_idx = np.array([ev - 0.5, eu - 0.5])  # index space (row, col) = (v, u); a centre is at index + 0.5
    from scipy import ndimage as ndi  # the reference only

    out = np.empty(len(axes_deg))
    for i, a in enumerate(np.radians(np.asarray(axes_deg, dtype=np.float64))):
        c, s = np.cos(a), np.sin(a)
        r = np.array([[2 * c * c - 1, -2 * s * c], [-2 * s * c, 2 * s * s - 1]])  # R in (v, u) order
        refl = ndi.affine_transform(big, r, offset=centre_idx - r @ centre_idx, order=order, mode="constant")
        out[i] = float((big * refl)[disc].sum())
    return out / float((big * big)[disc].sum())


#: Values of S(θ) closer than this are equal (a plateau) for :func:`local_maxima`: an exactly symmetric shape's
#: equivalent axes tie, and the last bits of a sum depend on the order an implementation adds in (dvsgrasp._accel).
S_TIE = 1e-12


def local_maxima(values: np.ndarray, tie: float = S_TIE) -> np.ndarray:
    """Indices of the circular local maxima of ``values`` (a plateau counts once, at its first index; neighbours
    closer than ``tie`` are a plateau).

    A constant curve has no maxima; the caller then falls back to the global maximum.
    """
    v = np.asarray(values)
    ext = np.concatenate([v[-1:], v, v[:1]])
    return np.flatnonzero((v > ext[:-2] + tie) & (v >= ext[2:] - tie))


def _sobel(stack: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sobel gradients (d/du, d/dv) of a (K, n, n) stack on the interior (K, n−2, n−2) pixels. No padding: the
    object touches the frame's edges (the box is fitted to it), and a padded border would add false edges."""
    p = stack
    sv = p[:, :-2, :] + 2 * p[:, 1:-1, :] + p[:, 2:, :]  # [1 2 1] along v
    gu = sv[:, :, 2:] - sv[:, :, :-2]
    su = p[:, :, :-2] + 2 * p[:, :, 1:-1] + p[:, :, 2:]  # [1 2 1] along u
    gv = su[:, 2:, :] - su[:, :-2, :]
    return gu, gv


def edge_scores(mirrors: np.ndarray, angles_deg: np.ndarray) -> np.ndarray:
    """The Sobel edge check's score of each mirror matrix: the share of its gradient energy across the axis.

    The paper applies "a Sobel vertical edge detector" to ``W_k`` (vertical = along the axis) "with a fixed
    threshold to eliminate cases where edges parallel to the symmetry axis have insufficient events". Here the
    Sobel gradient is steered to the axis normal ``n`` instead of rotating W_k: an edge parallel to the axis
    has its gradient along ``n``. The score is ``Σ (∇W·n)² / Σ |∇W|²`` in [0, 1]: 1 when every edge runs
    along the axis (the sides of a pen about its long axis), 0 when every edge crosses it, 0.5 for edges at
    45° or an even mix.
    """
    gu, gv = _sobel(mirrors)
    k = len(gu)
    # float32 gradients, their products summed in float64 (exact products: the compiled loop agrees to the last bits)
    gu = gu.reshape(k, -1).astype(np.float64)
    gv = gv.reshape(k, -1).astype(np.float64)
    suu = np.einsum("ij,ij->i", gu, gu)
    svv = np.einsum("ij,ij->i", gv, gv)
    suv = np.einsum("ij,ij->i", gu, gv)
    th = np.radians(np.asarray(angles_deg, dtype=np.float64))
    c, s = np.cos(th), np.sin(th)
    total = suu + svv
    across = c * c * suu + 2 * c * s * suv + s * s * svv  # Σ (∇W·n)², n = (cos θ, sin θ)
    return np.where(total > 0, across / np.maximum(total, 1e-30), 0.0)


def weighted_distances(
    mirrors: np.ndarray, angles_deg: np.ndarray, centre: tuple[float, float], step: int = 1
) -> np.ndarray:
    """Eq. (4): ``W_D = Σ W · Dist / Σ W`` per mirror matrix, Dist the pixel centre's distance from the axis
    (frame pixels). ``step``: the mirrors hold every ``step``-th frame pixel (pixel ``i`` is at ``i·step + 0.5``)."""
    k, size = len(mirrors), mirrors.shape[-1]
    c = np.arange(size, dtype=np.float64) * step + 0.5
    th = np.radians(np.asarray(angles_deg, dtype=np.float64))
    du = ((c - centre[0])[None, None, :] * np.cos(th)[:, None, None]).astype(np.float32)
    dv = ((c - centre[1])[None, :, None] * np.sin(th)[:, None, None]).astype(np.float32)
    dist = np.abs(du + dv).reshape(k, -1)
    w = mirrors.reshape(k, -1)
    den = w.sum(axis=1, dtype=np.float64)
    num = np.einsum("ij,ij->i", w.astype(np.float64), dist.astype(np.float64))  # float64 sums, as edge_scores
    return np.where(den > 0, num / np.maximum(den, 1e-30), np.inf)


def mirror_checks(smoothed: np.ndarray, reflector: Reflector, cand: np.ndarray, cand_deg: np.ndarray,
                  step: int = 1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Steps 4-5 for the candidate axes (indices ``cand`` into the tables' axes, at ``cand_deg``) on every
    ``step``-th frame pixel: the mirror matrices ``W_k`` (K, m, m), their :func:`edge_scores` and their
    :func:`weighted_distances` W_D. The compiled loop where it was built (dvsgrasp._accel), else numpy's."""
    fast = _accel.compiled()
    if fast is None:
        mirrors = smoothed[None, ::step, ::step] * reflector.reflect_axes(cand, step)
        return mirrors, edge_scores(mirrors, cand_deg), weighted_distances(mirrors, cand_deg, reflector.centre, step)
    t = reflector.tables
    m = len(range(0, t.size, step))
    k = len(cand)
    mirrors = np.empty((k, m, m), dtype=np.float32)
    scores, wd = np.empty(k), np.empty(k)
    th = np.radians(np.asarray(cand_deg, dtype=np.float64))
    ou, ov = reflector.offset
    fast.mirror_checks(reflector.canvas, t.frame_maps[reflector.parity], t.canvas,
                       np.ascontiguousarray(cand, dtype=np.intp), ou, ov, t.size, step,
                       np.ascontiguousarray(smoothed, dtype=np.float32), np.cos(th), np.sin(th),
                       float(reflector.centre[0]), float(reflector.centre[1]), mirrors, scores, wd)
    return mirrors, scores, wd


def refine_peak(values: np.ndarray, i: int) -> float:
    """Sub-grid offset (in grid steps, within ±0.5) of the peak at ``i`` from a parabola through its neighbours
    (circular); 0 where the three points do not bend down."""
    n = len(values)
    y0, y1, y2 = float(values[(i - 1) % n]), float(values[i]), float(values[(i + 1) % n])
    den = y0 - 2.0 * y1 + y2
    if not den < 0.0:
        return 0.0
    return min(max(0.5 * (y0 - y2) / den, -0.5), 0.5)
