"""Local evidence for a waterline at each row boundary: mirror symmetry and band contrast.

Used by ``line-robust`` and ``curve-robust`` (:mod:`detector.robust`). Both cues are
computed for every column ``j`` and every integer row boundary ``k`` (between rows
``k - 1`` and ``k``), pooled over a window of ``win`` columns centred on ``j``, and lie
in ``[0, 1]``; ``(H + 1, W)`` arrays, row ``k`` = boundary ``y = k``.

Why not the paper's two-region energy
-------------------------------------
On the rendered lake scenes, with the sky removed by an oracle, the two-region energy
of eq. (9) minimised over all lines lands 7-16 px (median) from the waterline on
the best feature set tried (eq. 5 chromaticity plus log luma) and at the reflected
treeline, ~100 px off, on a third of the frames: below the waterline the water is not
one region but the bank's mirror image, the reflected sky and the cast shadow; the
largest two-region contrast is often between the reflected trees and the reflected
sky. What does mark the waterline in every frame is local:

Mirror symmetry (:func:`mirror_symmetry`)
    Calm water is a mirror: for a level pinhole camera the reflection of a point at
    height ``z`` above the water lies as far below the waterline, in image rows, as the
    point lies above it (both rows are proportional to ``(+-z - h) / d``), so the image is
    symmetric about the waterline, up to the Fresnel gain (< 1) and the water's own
    body colour (an offset). Per window, the ``K`` rows above the boundary, flipped, are
    compared with the ``K`` rows below after removing, per column, the window's mean
    and its linear vertical trend (an odd function, so removing it never removes
    symmetric structure, but it does remove the smooth brightness ramps of water and
    sky that would otherwise dominate). The score is the concordance ``2 cov / (v_above
    + v_below)`` (Lin's form of a correlation): 1 for an exact mirror, ``2 g / (1 + g^2)``
    for a mirror of gain ``g`` (0.8 at ``g = 0.5``), and near 0 when one side is flat,
    which Pearson's correlation is not (a textured bank over a uniform shadow can
    correlate by chance). The variances get a noise floor (``floor`` gray levels), so
    untextured windows score ~0. Anti-symmetry counts as 0.
Band contrast (:func:`band_contrast`)
    The paper's two-region contrast, made local: the means of the ``h`` rows above and
    below the boundary (pooled over the window), ``e = sum_f (m_above - m_below)^2 /
    (v_above + v_below + floor_f^2)`` over the features ``f`` (luma and eq. 5's
    chromaticity), mapped to ``e / (1 + e)``. It carries the waterline where the
    reflection is too hazy to be a mirror (backlit frames: dark self-shadowed bank,
    lighter water), and does not care which side is brighter.
"""

from __future__ import annotations

import cv2
import numpy as np

from .base import check_plane


def _prefix(a: np.ndarray) -> np.ndarray:
    """``(H + 1, W)`` float32 column prefix sums (row 0 = 0)."""
    out = np.zeros((a.shape[0] + 1, a.shape[1]), dtype=np.float32)
    np.cumsum(a, axis=0, dtype=np.float32, out=out[1:])
    return out


def _box(a: np.ndarray, win: int, normalize: bool) -> np.ndarray:
    """Sum (or mean) over ``win`` neighbouring columns, reflected at the image sides."""
    return cv2.boxFilter(a, -1, (int(win), 1), normalize=normalize, borderType=cv2.BORDER_REFLECT)


def mirror_symmetry(gray: np.ndarray, k_rows: int = 12, win: int = 16, floor: float = 1.0):
    """Mirror-symmetry score of every row boundary (see module docstring).

    Parameters
    ----------
    gray : (H, W) ndarray of float
        Gray image on 0..255.
    k_rows : int
        Rows compared on each side of the boundary.
    win : int
        Columns pooled per window.
    floor : float
        Noise floor of the per-pixel standard deviation, gray levels.

    Returns
    -------
    (H + 1, W) ndarray of float32
        ``max(0, concordance)`` in ``[0, 1]``; 0 within ``k_rows`` of the top and bottom.
    """
    check_plane(gray, "gray")
    g = np.ascontiguousarray(gray, dtype=np.float32)
    g = g - np.float32(g.mean())  # NCC ignores offsets; small values keep float32 sums exact
    h, w = g.shape
    kk = int(k_rows)
    out = np.zeros((h + 1, w), dtype=np.float32)
    if h < 2 * kk or kk < 1:
        return out
    centres = (np.arange(h, dtype=np.float32) + 0.5)[:, None]
    c1, c2, cr = _prefix(g), _prefix(g * g), _prefix(g * centres)
    ys = np.arange(kk, h - kk + 1)
    yc = ys[:, None].astype(np.float32)
    sab = np.zeros((ys.size, w), dtype=np.float32)
    tmp = np.empty_like(sab)
    n = ys.size
    for k in range(kk):  # pairs (k-th row above, k-th row below), tau_k = k + 1/2
        np.multiply(g[kk - 1 - k : kk - 1 - k + n], g[kk + k : kk + k + n], out=tmp)
        sab += tmp
    sa, sb = c1[ys] - c1[ys - kk], c1[ys + kk] - c1[ys]
    saa, sbb = c2[ys] - c2[ys - kk], c2[ys + kk] - c2[ys]
    ta = yc * sa - (cr[ys] - cr[ys - kk])  # sum tau_k a_k (a_k: k-th row above)
    tb = (cr[ys + kk] - cr[ys]) - yc * sb  # sum tau_k b_k
    st = np.float32(kk**3 / 3.0 - kk / 12.0)  # sum tau_k^2
    m = (sa + sb) * np.float32(0.5 / kk)  # window mean (even part)
    s = (tb - ta) / (2 * st)  # linear trend coefficient (odd part)
    half = np.float32(0.5 * kk * kk)  # sum tau_k
    # residuals a' = a - m + s tau, b' = b - m - s tau; their sums of products and squares
    cov = sab - m * (sa + sb) + kk * m * m + s * (tb - ta) - s * s * st
    va = saa - 2.0 * m * sa + kk * m * m + 2.0 * s * (ta - m * half) + s * s * st
    vb = sbb - 2.0 * m * sb + kk * m * m - 2.0 * s * (tb - m * half) + s * s * st
    lam = floor * floor * kk * win
    cov = _box(cov, win, False)
    va = _box(np.maximum(va, 0), win, False) + np.float32(lam)
    vb = _box(np.maximum(vb, 0), win, False) + np.float32(lam)
    # concordance 2 cov / (va + vb), not Pearson's cov / sqrt(va vb): it also falls when
    # one side is flat, so a textured bank above a uniform shadow does not look mirrored
    out[ys] = np.maximum(2.0 * cov / (va + vb), 0.0)
    return out


def band_contrast(
    features: list[np.ndarray], floors: list[float], h_rows: int = 4, win: int = 16
) -> np.ndarray:
    """Local two-band contrast of every row boundary, in ``[0, 1)`` (see module docstring).

    Parameters
    ----------
    features : list of (H, W) ndarray of float
        Feature planes (e.g. luma, eq. 5 chromaticity).
    floors : list of float
        Noise floor of each feature's standard deviation, in its units.
    h_rows : int
        Rows of each band.
    win : int
        Columns pooled per window.

    Returns
    -------
    (H + 1, W) ndarray of float32
        ``e / (1 + e)``; 0 within ``h_rows`` of the top and bottom.
    """
    h, w = features[0].shape
    hh = int(h_rows)
    out = np.zeros((h + 1, w), dtype=np.float32)
    if h < 2 * hh or hh < 1:
        return out
    n = h - 2 * hh + 1
    e = np.zeros((n, w), dtype=np.float32)
    for f, fl in zip(features, floors, strict=True):
        check_plane(f, "feature")
        f32 = np.ascontiguousarray(f, dtype=np.float32)
        f32 = f32 - np.float32(f32.mean())
        # mean over rows r..r+h-1 and win columns around j, stored at row r
        mean = cv2.boxFilter(
            f32, -1, (int(win), hh), anchor=(int(win) // 2, 0), borderType=cv2.BORDER_REFLECT
        )
        sq = cv2.boxFilter(
            f32 * f32, -1, (int(win), hh), anchor=(int(win) // 2, 0), borderType=cv2.BORDER_REFLECT
        )
        ma, mb = mean[:n], mean[hh : hh + n]  # band above boundary k = hh + i, band below
        qa, qb = sq[:n], sq[hh : hh + n]
        var = np.maximum(qa - ma * ma, 0) + np.maximum(qb - mb * mb, 0) + np.float32(fl * fl)
        e += (ma - mb) ** 2 / var
    ys = np.arange(hh, h - hh + 1)
    out[ys] = e / (1.0 + e)
    return out
