"""Local evidence for a waterline at each row boundary: mirror symmetry and band contrast.

The reference definitions of the two cues of ``line-robust`` and ``curve-robust``
(:mod:`detector.robust`), which compute them in whole-plane OpenCV passes
(:mod:`detector.fast_cues`, tested against these functions); ``learned-synth``'s
features call :func:`mirror_symmetry` itself. Both cues are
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
    prefixes = _prefixes(g, centres)
    n = h - 2 * kk + 1  # boundaries ys = kk .. h - kk
    # in bands of rows: every step is per row (the box filter runs along rows only), so
    # the result is the same bit for bit, and the temporaries stay small enough to be
    # reused from the heap instead of being page-faulted in afresh for every frame
    rows = max(8, TILE_BYTES // (4 * w))
    for i0 in range(0, n, rows):
        i1 = min(n, i0 + rows)
        _mirror_rows(g, prefixes, kk, i0, i1, win, floor, out[kk + i0 : kk + i1])
    return out


#: Bytes of one float32 temporary of the tiled cues (see :func:`mirror_symmetry`).
TILE_BYTES = 1 << 17


def _mirror_rows(g, prefixes, kk: int, i0: int, i1: int, win: int, floor: float, out) -> None:
    """:func:`mirror_symmetry` for boundaries ``kk + i0 .. kk + i1 - 1``, written to ``out``."""
    c1, c2, cr = prefixes
    n, w = i1 - i0, g.shape[1]
    yc = np.arange(kk + i0, kk + i1, dtype=np.float32)[:, None]
    sab = np.zeros((n, w), dtype=np.float32)
    tmp = np.empty_like(sab)
    for k in range(kk):  # pairs (k-th row above, k-th row below), tau_k = k + 1/2
        np.multiply(g[kk - 1 - k + i0 : kk - 1 - k + i1], g[kk + k + i0 : kk + k + i1], out=tmp)
        sab += tmp
    # window sums above (rows ys - kk .. ys - 1) and below (ys .. ys + kk - 1), as slices
    lo, mid, hi = slice(i0, i1), slice(kk + i0, kk + i1), slice(2 * kk + i0, 2 * kk + i1)
    sa, sb = c1[mid] - c1[lo], c1[hi] - c1[mid]
    saa, sbb = c2[mid] - c2[lo], c2[hi] - c2[mid]
    ta = yc * sa
    ta -= cr[mid] - cr[lo]  # sum tau_k a_k (a_k: k-th row above)
    tb = cr[hi] - cr[mid]
    tb -= yc * sb  # sum tau_k b_k
    st = np.float32(kk**3 / 3.0 - kk / 12.0)  # sum tau_k^2
    ssum = sa + sb
    m = ssum * np.float32(0.5 / kk)  # window mean (even part)
    tdiff = tb - ta
    s = tdiff / (2 * st)  # linear trend coefficient (odd part)
    half = np.float32(0.5 * kk * kk)  # sum tau_k
    # residuals a' = a - m + s tau, b' = b - m - s tau; their sums of products and squares
    # (the common terms are computed once; every operation and its order are unchanged)
    kmm = kk * m
    kmm *= m
    sst = s * s
    sst *= st
    two_m, two_s, m_half = 2.0 * m, 2.0 * s, m * half
    cov = sab - np.multiply(m, ssum, out=tmp)
    cov += kmm
    cov += np.multiply(s, tdiff, out=tmp)
    cov -= sst
    va = _quadratic(saa, two_m, sa, kmm, two_s, np.subtract(ta, m_half, out=ta), sst, 1.0, tmp)
    vb = _quadratic(sbb, two_m, sb, kmm, two_s, np.subtract(tb, m_half, out=tb), sst, -1.0, tmp)
    lam = floor * floor * kk * win
    cov = _box(cov, win, False)
    va = _box(np.maximum(va, 0, out=va), win, False)
    va += np.float32(lam)
    vb = _box(np.maximum(vb, 0, out=vb), win, False)
    vb += np.float32(lam)
    # concordance 2 cov / (va + vb), not Pearson's cov / sqrt(va vb): it also falls when
    # one side is flat, so a textured bank above a uniform shadow does not look mirrored
    cov *= 2.0
    va += vb
    np.divide(cov, va, out=cov)
    np.maximum(cov, 0.0, out=out)


def _prefixes(g: np.ndarray, centres: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Column prefix sums (row 0 = 0) of ``g``, ``g^2`` and ``g * centres``: 3 x ``(H + 1, W)``.

    One row-by-row float32 accumulation of the three planes side by side: the same
    sequential sums as ``np.cumsum(axis=0)``, bit for bit, in a third of the time.
    """
    h, w = g.shape
    acc = np.empty((h + 1, 3, w), dtype=np.float32)
    acc[0] = 0.0
    np.copyto(acc[1:, 0], g)
    np.multiply(g, g, out=acc[1:, 1])
    np.multiply(g, centres, out=acc[1:, 2])
    for i in range(1, h + 1):  # acc[i] = row i - 1 + acc[i - 1] (IEEE addition commutes)
        np.add(acc[i], acc[i - 1], out=acc[i])
    return acc[:, 0], acc[:, 1], acc[:, 2]


def _quadratic(sxx, two_m, sx, kmm, two_s, t_shift, sst, sign, tmp):
    """``sxx - 2m sx + k m^2 + sign 2s (t - m half) + s^2 st`` in the original order, float32."""
    v = sxx - np.multiply(two_m, sx, out=tmp)
    v += kmm
    np.multiply(two_s, t_shift, out=tmp)
    if sign > 0:
        v += tmp
    else:
        v -= tmp
    v += sst
    return v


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
    return band_contrasts(features, floors, (h_rows,), win)[0]


def band_contrasts(
    features: list[np.ndarray], floors: list[float], heights: tuple[int, ...], win: int = 16
) -> list[np.ndarray]:
    """:func:`band_contrast` for several band heights, sharing the centred features.

    Parameters
    ----------
    features, floors, win
        As :func:`band_contrast`.
    heights : tuple of int
        Rows of each band, one output per height.

    Returns
    -------
    list of (H + 1, W) ndarray of float32
        :func:`band_contrast` of each height, bit for bit.
    """
    for f in features:
        check_plane(f, "feature")
    h, w = features[0].shape
    centred = []
    for f in features:
        f32 = np.ascontiguousarray(f, dtype=np.float32)
        f32 = f32 - np.float32(f32.mean())
        centred.append((f32, f32 * f32))
    scratch = (np.empty((h, w), dtype=np.float32), np.empty((h, w), dtype=np.float32))
    return [_band_contrast(centred, floors, int(hh), int(win), scratch) for hh in heights]


def _band_contrast(centred, floors, hh: int, win: int, scratch) -> np.ndarray:
    """One height of :func:`band_contrasts` on ``(f - mean f, (f - mean f)^2)`` pairs.

    ``scratch`` holds two ``(H, W)`` float32 buffers for the box filters (reused by every
    feature and height, so each frame touches less fresh memory).
    """
    h, w = centred[0][0].shape
    out = np.zeros((h + 1, w), dtype=np.float32)
    if h < 2 * hh or hh < 1:
        return out
    n = h - 2 * hh + 1
    e = out[hh : h - hh + 1]  # accumulated in place (zeros), mapped to e / (1 + e) at the end
    rows = max(8, TILE_BYTES // (4 * w))  # row bands: small temporaries (see mirror_symmetry)
    t1, t2 = np.empty((rows, w), dtype=np.float32), np.empty((rows, w), dtype=np.float32)
    mean, sq = scratch
    box = {"anchor": (win // 2, 0), "borderType": cv2.BORDER_REFLECT}
    for (f32, f32sq), fl in zip(centred, floors, strict=True):
        # mean over rows r..r+h-1 and win columns around j, stored at row r
        cv2.boxFilter(f32, -1, (win, hh), dst=mean, **box)
        cv2.boxFilter(f32sq, -1, (win, hh), dst=sq, **box)
        for i0 in range(0, n, rows):
            i1 = min(n, i0 + rows)
            _band_rows(mean, sq, hh, i0, i1, fl, t1[: i1 - i0], t2[: i1 - i0], e[i0:i1])
    np.divide(e, np.add(e, 1.0, out=np.empty_like(e)), out=e)
    return out


def _band_rows(mean, sq, hh: int, i0: int, i1: int, fl: float, t1, t2, e) -> None:
    """``e += (ma - mb)^2 / var`` for boundaries ``hh + i0 .. hh + i1 - 1`` (one feature).

    ``var = max(qa - ma^2, 0) + max(qb - mb^2, 0) + floor^2``; ``ma, qa`` are the box means
    of the band above, ``mb, qb`` those of the band below (feature and its square).
    """
    ma, mb = mean[i0:i1], mean[hh + i0 : hh + i1]  # band above boundary k = hh + i, below
    qa, qb = sq[i0:i1], sq[hh + i0 : hh + i1]
    np.subtract(qa, np.multiply(ma, ma, out=t1), out=t1)
    np.maximum(t1, 0, out=t1)
    np.subtract(qb, np.multiply(mb, mb, out=t2), out=t2)
    np.maximum(t2, 0, out=t2)
    t1 += t2
    t1 += np.float32(fl * fl)
    np.subtract(ma, mb, out=t2)
    np.multiply(t2, t2, out=t2)
    np.divide(t2, t1, out=t2)
    e += t2
