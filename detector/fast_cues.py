"""The two local cues of :mod:`detector.cues`, computed in few whole-plane OpenCV passes.

Used by ``line-robust`` and ``curve-robust`` (:func:`detector.robust.evidence_map`);
:func:`detector.cues.mirror_symmetry` and :func:`detector.cues.band_contrasts` stay the
reference definitions (and ``learned-synth``'s features). The results agree with them to
float32 rounding (``tests/detector/test_detector_fast_cues.py``); they are not the same
bit for bit, because the sums are formed in another order:

* **Horizontal pooling** over ``win`` columns (OpenCV's ``BORDER_REFLECT``, window
  ``j - win // 2 .. j + win - 1 - win // 2``) is done on planes padded once with the
  reflected columns, as sums of shifted column slices (binary doubling: 3 additions
  for 8 columns) instead of ``cv2.boxFilter`` (a running sum, ~7x slower per plane).
  Every per-column quantity of the mirror cue is computed on the padded plane, so the
  padded columns hold exactly the reflected columns' values.
* **Mirror concordance in closed form.** With ``S = sum g``, ``Q = sum g^2`` and ``T =
  sum (i + 1/2 - y) g_i`` over the ``2 K`` rows of a window and ``P = sum_k a_k b_k`` (the
  products of the k-th rows above and below), removing the window mean ``m = S / 2K``
  and the odd linear trend ``s = T / (2 st)`` (``st = sum_k tau_k^2 = K^3/3 - K/12``)
  leaves ``cov = P - S^2 / 4K + T^2 / 4 st`` and ``v_above + v_below = Q - S^2 / 2K -
  T^2 / 2 st``: the concordance ``2 cov / (v_above + v_below + floors)`` needs 4 window
  sums, not 10 prefix-sum differences and ~40 passes.
* **Band contrast with the squares shared.** ``e = sum_f d^2 / D`` with ``d = S_above -
  S_below`` and ``D = n (T_above + T_below) - S_above^2 - S_below^2 + n^2 floor^2`` (the
  means' form multiplied by ``n^2``; ``n = win h_rows`` pixels per band), so each row
  band's ``n T - S^2`` is formed once and serves as "above" and as "below". The two
  heights' contrasts enter only through ``min``, and ``e / (1 + e)`` is increasing, so
  the minimum is taken before the mapping.

The variances are not clamped at 0: they are sums of squares, negative only by float32
rounding far below the noise floors that are added to them.
"""

from __future__ import annotations

import cv2
import numpy as np


def window_sums(a: np.ndarray, n: int, axis: int) -> np.ndarray:
    """Sums of ``n`` consecutive entries along ``axis`` of a 2-D array (binary doubling).

    Parameters
    ----------
    a : (R, C) ndarray of float32, C-contiguous
    n : int
        Window length, ``1 <= n <= a.shape[axis]``.
    axis : {0, 1}
        0: down the columns, output ``(R - n + 1, C)``. 1: along the rows, output ``(R,
        C)`` whose last ``n - 1`` columns are not defined (the sums run over the rows
        flattened, so every addition is one contiguous pass; the windows that would
        wrap into the next row are the ones left undefined).

    Returns
    -------
    ndarray of float32
        Entry ``i`` sums entries ``i .. i + n - 1`` along ``axis``.
    """
    if a.ndim != 2 or axis not in (0, 1) or not 1 <= n <= a.shape[axis]:
        raise ValueError(f"need a 2-D array and 1 <= n <= its length, got {a.shape}, {n}")
    if axis == 1:
        flat = np.ascontiguousarray(a).reshape(-1)
        out = np.empty(a.shape, dtype=np.float32)
        _sums_1d(flat, int(n), out.reshape(-1)[: flat.size - n + 1])
        out[-1, a.shape[1] - n + 1 :] = 0.0
        return out
    out = np.empty((a.shape[0] - n + 1, a.shape[1]), dtype=np.float32)
    _sums_1d(a, int(n), out)
    return out


def _sums_1d(a: np.ndarray, n: int, out: np.ndarray) -> None:
    """``out[i] = a[i] + ... + a[i + n - 1]`` along the first axis (``len(out) = len(a) - n + 1``).

    Sums of 2, 4, 8, ... entries by doubling, then one block per binary digit of ``n``
    added into ``out`` (the largest block as its two halves, so it is never formed):
    ``floor(log2 n) + popcount(n) - 1`` passes (a copy for ``n = 1``). ``cv2.add``, not
    ``np.add``: numpy's loop is ~3x slower on operands one float32 apart.
    """
    m = out.shape[0]
    parts, offset, length, rest = [], 0, 1, n
    while rest:  # (length, offset) of the blocks that make up a window, short ones first
        if rest & 1:
            parts.append((length, offset))
            offset += length
        rest >>= 1
        length *= 2
    top, top_offset = parts.pop()
    if top > 1:
        parts += [(top // 2, top_offset), (top // 2, top_offset + top // 2)]
    else:
        parts.append((top, top_offset))
    blocks = {1: a}
    length = 1
    while length < parts[-1][0]:
        prev = blocks[length]
        blocks[2 * length] = cv2.add(prev[: prev.shape[0] - length], prev[length:])
        length *= 2
    if len(parts) == 1:
        np.copyto(out, a[:m])
        return
    (l0, o0), (l1, o1) = parts[0], parts[1]
    cv2.add(blocks[l0][o0 : o0 + m], blocks[l1][o1 : o1 + m], dst=out)
    for length, offset in parts[2:]:
        cv2.add(out, blocks[length][offset : offset + m], dst=out)


def pad_columns(a: np.ndarray, win: int) -> np.ndarray:
    """``a`` with ``win // 2`` reflected columns on the left and ``win - 1 - win // 2`` on the
    right (OpenCV ``BORDER_REFLECT``), so :func:`window_sums` along the columns gives
    ``cv2.boxFilter(a, -1, (win, 1), normalize=False, borderType=cv2.BORDER_REFLECT)``."""
    left = win // 2
    return cv2.copyMakeBorder(a, 0, 0, left, win - 1 - left, cv2.BORDER_REFLECT)


def highpass(
    g: np.ndarray, g_padded: np.ndarray, win: int, sums: np.ndarray | None = None
) -> np.ndarray:
    """``g`` minus its mean over ``win`` columns (``g_padded = pad_columns(g, win)``), (H, W).

    ``sums``, when given, is ``window_sums(g_padded, win, 1)`` (shared with the band cue).
    """
    w = g.shape[1]
    sums = window_sums(g_padded, win, 1) if sums is None else sums
    return cv2.scaleAdd(sums[:, :w], -1.0 / win, g)


def mirror_concordance(
    hp_padded: np.ndarray, k_rows: int, win: int, floor: float, out: np.ndarray | None = None
) -> np.ndarray:
    """:func:`detector.cues.mirror_symmetry` of a plane padded by :func:`pad_columns`.

    Parameters
    ----------
    hp_padded : (H, W + win - 1) ndarray of float32
        The (high-passed) gray plane with its reflected columns.
    k_rows, win, floor : int, int, float
        As :func:`detector.cues.mirror_symmetry`.
    out : (H + 1, W) ndarray of float32, optional
        Where to write the result (every row).

    Returns
    -------
    (H + 1, W) ndarray of float32
        ``max(0, concordance)``; 0 within ``k_rows`` of the top and bottom.
    """
    h, wp = hp_padded.shape
    w, kk = wp - win + 1, int(k_rows)
    if out is None:
        out = np.empty((h + 1, w), dtype=np.float32)
    if h < 2 * kk or kk < 1:
        out[:] = 0.0
        return out
    n = h - 2 * kk + 1  # boundaries y = kk .. h - kk; window rows y - kk .. y + kk - 1
    out[:kk] = 0.0
    out[kk + n :] = 0.0
    g = hp_padded
    both = np.empty((2 * n, wp), dtype=np.float32)  # cov rows, then variance rows
    cov, var = both[:n], both[n:]
    cv2.multiply(g[kk - 1 : kk - 1 + n], g[kk : kk + n], dst=cov)
    for k in range(1, kk):  # P = sum_k a_k b_k (k-th row above and below the boundary)
        cv2.accumulateProduct(g[kk - 1 - k : kk - 1 - k + n], g[kk + k : kk + k + n], cov)
    s = window_sums(g, 2 * kk, 0)
    _sums_1d(cv2.multiply(g, g), 2 * kk, var)  # window_sums(g^2, 2 K, 0), in place
    ramp = (np.arange(2 * kk, dtype=np.float32) + np.float32(0.5 - kk))[:, None]
    t = cv2.filter2D(g, -1, ramp, anchor=(0, 0), borderType=cv2.BORDER_REPLICATE)[:n]
    st = kk**3 / 3.0 - kk / 12.0  # sum of tau_k^2, tau_k = k + 1/2
    s2, t2 = cv2.multiply(s, s), cv2.multiply(t, t)
    cv2.scaleAdd(s2, -0.25 / kk, cov, dst=cov)
    cv2.scaleAdd(t2, 0.25 / st, cov, dst=cov)
    cv2.addWeighted(s2, -0.5 / kk, var, 1.0, 2.0 * floor * floor * kk, dst=var)
    cv2.scaleAdd(t2, -0.5 / st, var, dst=var)
    pooled = window_sums(both, win, 1)
    ratio = cv2.divide(pooled[:n], pooled[n:], scale=2.0)
    np.maximum(ratio[:, :w], 0.0, out=out[kk : kk + n])
    return out


def min_band_contrast(
    features: list[np.ndarray],
    floors: list[float],
    h_rows: int,
    win: int,
    sums: list[np.ndarray | None] | None = None,
    out: np.ndarray | None = None,
) -> np.ndarray:
    """``min`` of :func:`detector.cues.band_contrasts` at heights ``h_rows`` and ``3 h_rows``.

    Parameters
    ----------
    features : list of (H, W + win - 1) ndarray of float32
        Feature planes, centred (mean subtracted) and padded by :func:`pad_columns`.
    floors : list of float
        Noise floor of each feature's standard deviation.
    h_rows, win : int
        Rows of the small band, columns pooled.
    sums : list of ndarray or None, optional
        ``window_sums(f, win, 1)`` of the features where already computed.
    out : (H + 1, W) ndarray of float32, optional
        Where to write the result (every row).

    Returns
    -------
    (H + 1, W) ndarray of float32
        ``m / (1 + m)``, ``m`` the smaller of the two heights' ``e``; 0 within ``3 h_rows``
        of the top and bottom.
    """
    h, wp = features[0].shape
    w, hh = wp - win + 1, int(h_rows)
    if out is None:
        out = np.empty((h + 1, w), dtype=np.float32)
    if h < 6 * hh or hh < 1:
        out[:] = 0.0
        return out
    lo, nk = 3 * hh, h - 6 * hh + 1  # boundaries k = lo .. lo + nk - 1
    out[:lo] = 0.0
    out[lo + nk :] = 0.0
    e = [None, None]
    n1 = float(win * hh)
    sums = [None] * len(features) if sums is None else sums
    for f, fl, f_sums in zip(features, floors, sums, strict=True):
        f_sums = window_sums(f, win, 1) if f_sums is None else f_sums
        s1 = window_sums(f_sums, hh, 0)  # band sums, rows r .. r + hh - 1
        # minus n T of each band (T: sum of squares), so that adding S^2 gives -(n T - S^2)
        q1 = window_sums(window_sums(cv2.multiply(f, f, scale=-n1), win, 1), hh, 0)
        s3 = cv2.add(cv2.add(s1[: -2 * hh], s1[hh:-hh]), s1[2 * hh :])  # three bands stacked
        q3 = cv2.addWeighted(q1[: -2 * hh], 3.0, q1[hh:-hh], 3.0, 0.0)  # n = 3 n1: minus n T
        cv2.scaleAdd(q1[2 * hh :], 3.0, q3, dst=q3)
        for i, (s, q, height) in enumerate(((s1, q1, hh), (s3, q3, 3 * hh))):
            n = float(win * height)
            cv2.accumulateSquare(s, q)  # q = S^2 - n T: minus n^2 times the band's variance
            above, below = slice(lo - height, lo - height + nk), slice(lo, lo + nk)
            den = cv2.addWeighted(q[above], -1.0, q[below], -1.0, n * n * fl * fl)
            d = cv2.subtract(s[above], s[below])
            ratio = cv2.divide(cv2.multiply(d, d), den)
            e[i] = ratio if e[i] is None else cv2.add(e[i], ratio, dst=e[i])
    m = cv2.min(e[0][:, :w], e[1][:, :w])
    cv2.divide(m, cv2.add(m, 1.0), dst=out[lo : lo + nk])
    return out


#: Bytes of one float32 plane of a row tile of :func:`local_cues`.
TILE_BYTES = 1 << 19


def local_cues(
    g: np.ndarray,
    c: np.ndarray,
    win: int,
    mirror: tuple[int, float],
    band: tuple[int, tuple[float, float]],
    tile_bytes: int = TILE_BYTES,
    out: tuple[np.ndarray, np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mirror concordance and band contrast of every row boundary, in tiles of rows.

    Each boundary depends only on the ``max(K, 3 h_rows)`` rows on either side of it, so
    the planes are processed in bands of rows with that overlap (512 KB per plane: the
    cue rows of a 704x288 frame in one tile, whose overlap would cost 10 % more rows, a
    1280x720 frame's in four; 5 % faster there than in tiles half as high). Every pass
    works row by row, so the values are those of the whole plane, up to a few float32
    ulp where ``cv2.filter2D`` takes another code path for a tile's last rows.

    Parameters
    ----------
    g, c : (H, W) ndarray of float32
        Centred gray and chromaticity planes.
    win : int
        Columns pooled.
    mirror : (int, float)
        ``(k_rows, floor)`` of :func:`mirror_concordance`.
    band : (int, (float, float))
        ``(h_rows, (gray floor, chroma floor))`` of :func:`min_band_contrast`.
    tile_bytes : int
        Size of one float32 plane of a tile.
    out : pair of (H + 1, W) ndarray of float32, optional
        Where to write the two results (views of larger arrays, for instance).

    Returns
    -------
    mirror, contrast : (H + 1, W) ndarray of float32
        :func:`mirror_concordance` of the high-passed ``g`` and :func:`min_band_contrast`
        of ``(g, c)``.
    """
    h, w = g.shape
    (k_rows, floor), (h_rows, floors) = mirror, band
    margin = max(int(k_rows), 3 * int(h_rows))
    step = max(4 * margin, tile_bytes // (4 * (w + win - 1)))  # boundaries per tile
    if out is None:
        out = (np.empty((h + 1, w), dtype=np.float32), np.empty((h + 1, w), dtype=np.float32))
    out_m, out_c = out
    if out_m.shape != (h + 1, w) or out_c.shape != (h + 1, w):
        raise ValueError(f"out must hold two ({h + 1}, {w}) planes")
    for o0 in range(0, h + 1, step):
        o1 = min(h + 1, o0 + step)
        a, b = max(0, o0 - margin), min(h, o1 + margin - 1)  # rows these boundaries reach
        g_pad, c_pad = pad_columns(g[a:b], win), pad_columns(c[a:b], win)
        g_sums = window_sums(g_pad, win, 1)  # the high-pass and the band cue both need them
        hp_pad = pad_columns(highpass(g[a:b], g_pad, win, g_sums), win)
        whole = a == 0 and b == h  # one tile: the results go straight to `out`
        m = mirror_concordance(hp_pad, k_rows, win, floor, out_m if whole else None)
        ct = min_band_contrast(
            [g_pad, c_pad], list(floors), h_rows, win, [g_sums, None], out_c if whole else None
        )
        if not whole:
            out_m[o0:o1], out_c[o0:o1] = m[o0 - a : o1 - a], ct[o0 - a : o1 - a]
    return out_m, out_c
