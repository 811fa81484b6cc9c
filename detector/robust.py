"""``line-robust`` and ``curve-robust``: waterline detection that holds up on rendered scenes.

``line-global`` and ``curve`` keep the paper's pipeline and change only the optimiser
(a clean ablation of the gradient flow). On physically based renders that pipeline
fails for reasons of the paper's model, not of the optimiser (see ``docs/detectors.md``,
"On rendered scenes"): the histogram has no clear trough, so the sky stays in; the
water below the waterline is a mirror image of the bank, often *brighter* than the
self-shadowed bank, so no region below the line is a darker cast shadow and eq. (6)
rejects even the true waterline. These two methods keep the paper's ideas where they
survive and replace the rest:

1. **Sky removal** by connectivity, brightness, eq. (5) chromaticity and smoothness
   (:mod:`detector.sky`), no histogram mode needed; the boundary is constrained to lie
   below the sky in every column.
2. **Local evidence** (:mod:`detector.cues`) per column and row boundary, in ``[0, 1 +
   contrast_weight]``: mirror symmetry of calm water plus ``contrast_weight`` times the
   paper's two-region contrast restricted to bands of ``band_rows`` rows on each side
   (luma and eq. 5 chromaticity, sign-agnostic; the smaller of ``band_rows`` and
   ``3 band_rows``).
3. **Exhaustive search** over all lines (``line-robust``): every line whose end rows lie
   on a ``coarse_step`` grid, scored on blocks of ``2 block`` columns that see their best
   evidence within half a grid step; the best ``n_candidates`` separated basins refined
   to 1 px on ``block``-column blocks (compass search), then to ``fine_step`` on the
   per-column evidence (Catmull-Rom interpolation between rows). ``curve-robust``
   (:mod:`detector.robust_curve`) then runs an exact Viterbi pass on the blocks within
   ``corridor`` rows of that line, with a total-variation cost ``lam`` per row of step
   between neighbouring blocks, and refines each column to sub-pixel.
4. **Soft shadow verification**: eq. (6) (as :mod:`detector.shadow` reads it) on bands of
   ``shadow_rows`` rows above and below each candidate gives a score ``s`` in ``[0, 1]``
   (1 inside ``[eps1 R, eps2 R]`` in every channel, halving per factor of 2 outside, 0
   when below is not darker in some channel); candidates are ranked by ``evidence * (1 +
   shadow_weight * s)``. A cast shadow below the line is thus a tie-breaker (it decides
   between the top and the bottom edge of a shadow band), never a veto.
5. **Acceptance**: the best line's mean evidence per column must reach
   ``min_evidence`` (for ``curve-robust`` too); otherwise ``no_waterline`` with the
   number in the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from .base import Outcome, found, not_found, register
from .fast_cues import local_cues
from .intrinsic import PAPER_ALPHA, PAPER_BETA, PAPER_ETA, PAPER_OFFSETS, log_chromaticity, luma
from .robust_lines import (
    _block_centres,
    _block_index,
    compass_search,
    compass_searches,
    exhaustive_picks,
)
from .robust_search import (
    CubicRows,
    block_sums,
    max_over_rows,
    pooled_columns,
    rank_lines,
    shadow_score,
)
from .sky import sky_bottom, sky_mask

#: Score of a row boundary inside the sky (a penalty: below any possible evidence).


FORBIDDEN = -2.0


@dataclass(frozen=True)
class RobustParams:
    """Parameters of ``line-robust`` (``curve-robust`` adds :class:`RobustCurveParams`).

    Parameters
    ----------
    alpha, beta : 3 floats
        Eq. (1)'s linear shadow model (paper values), for the soft eq. (6) score.
    offsets, eta : 3 floats, float
        Eq. (5) (paper values), for the chromaticity feature.
    remove_sky : bool
        Remove the sky (:func:`~detector.sky.sky_mask`) and keep the boundary below it.
    mirror_rows, window, mirror_floor : int, int, float
        Mirror cue: rows per side (12), columns per window (16), noise floor (1 gray level).
    band_rows, contrast_weight, luma_floor, chroma_floor : int, float, float, float
        Band-contrast cue: rows per band (4), weight relative to the mirror cue (1),
        noise floors of luma (2 gray levels) and of eq. (5) (0.02).
    block : int
        Columns per block of the coarse search and the DP. 8.
    coarse_step, fine_step : float
        End-row grid of the exhaustive line stage (4 px) and final resolution (1/8 px).
    n_candidates : int
        Coarse basins refined and ranked. 3.
    shadow_weight, shadow_rows, eps1, eps2 : float, int, float, float
        Soft eq. (6): weight ``gamma`` (0.25: a verified shadow is worth 25 % more
        evidence), band height (16 rows), bounds (as ``wei2018``).
    min_evidence : float
        Mean evidence per column the best line needs. 0.2 (pure noise and striped
        water alone reach ~0.1, the dev renders' waterlines 0.58-1.22).
    """

    alpha: tuple[float, float, float] = PAPER_ALPHA
    beta: tuple[float, float, float] = PAPER_BETA
    offsets: tuple[float, float, float] = PAPER_OFFSETS
    eta: float = PAPER_ETA
    remove_sky: bool = True
    mirror_rows: int = 12
    window: int = 16
    mirror_floor: float = 1.0
    band_rows: int = 4
    contrast_weight: float = 1.0
    luma_floor: float = 2.0
    chroma_floor: float = 0.02
    block: int = 8
    coarse_step: float = 4.0
    fine_step: float = 0.125
    n_candidates: int = 3
    shadow_weight: float = 0.25
    shadow_rows: int = 16
    eps1: float = 0.25
    eps2: float = 4.0
    min_evidence: float = 0.2

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "offsets"):
            vals = tuple(float(v) for v in getattr(self, name))
            if len(vals) != 3:
                raise ValueError(f"{name} needs 3 values (R, G, B), got {getattr(self, name)!r}")
            object.__setattr__(self, name, vals)
        if any(o <= 0 for o in self.offsets):
            raise ValueError(f"offsets must be > 0, got {self.offsets}")
        ints = ("mirror_rows", "window", "band_rows", "block", "n_candidates", "shadow_rows")
        if any(int(getattr(self, n)) < 1 for n in ints):
            raise ValueError(f"{', '.join(ints)} must be >= 1")
        if not (self.coarse_step >= 1 and 0 < self.fine_step <= 1):
            raise ValueError("need coarse_step >= 1 and 0 < fine_step <= 1")
        if not 0 <= self.eps1 < self.eps2:
            raise ValueError(f"need 0 <= eps1 < eps2, got eps1={self.eps1}, eps2={self.eps2}")
        floors = (self.mirror_floor, self.luma_floor, self.chroma_floor)
        if min(floors) <= 0 or self.contrast_weight < 0 or self.shadow_weight < 0:
            raise ValueError("floors must be > 0, contrast_weight and shadow_weight >= 0")


@dataclass(frozen=True)
class Evidence:
    """Per-column evidence of :func:`evidence_map` and what it was made of.

    Attributes
    ----------
    score : (H + 1, W) ndarray of float32
        Evidence of a boundary at row ``k`` in column ``j``; :data:`FORBIDDEN` inside the sky.
    sky : (H, W) ndarray of bool
    domain : (H, W) ndarray of bool
        Pixels outside the sky.
    diagnostics : dict
    cache : dict
        Per-image memo of :func:`shadow_score` (the candidates and the final line often
        have the same bands), and ``"padded_rows"``: :func:`pad_rows` of ``score`` once
        the line search has built it.
    """

    score: np.ndarray
    sky: np.ndarray
    domain: np.ndarray
    diagnostics: dict
    cache: dict = field(default_factory=dict, compare=False, repr=False)


def evidence_map(image: np.ndarray, p: RobustParams) -> Evidence:
    """Sky removal and the two local cues, combined (steps 1-2 of the module docstring).

    Both cues pool ``window`` columns, so they are computed on column pairs averaged
    (half the work, the windows still span ``window`` px) and repeated back to full
    width; frames narrower than 64 px are used as they are. The cues are those of
    :mod:`detector.cues`, computed in whole-plane OpenCV passes (:mod:`detector.fast_cues`),
    and only on the rows below the sky's lowest extent across the frame (with the rows
    their windows reach above): above, every boundary is forbidden, and the diagnostic
    ``mirror`` and ``contrast`` maps hold 0 there.
    """
    h, w = image.shape[:2]
    gray = luma(image)
    chroma = log_chromaticity(image, p.offsets, p.eta)
    sky = sky_mask(image, gray=gray, chroma=chroma) if p.remove_sky else np.zeros((h, w), bool)
    bottom = sky_bottom(sky)  # (W,): boundaries above bottom[j] are forbidden in column j
    # the cues only for the rows below the sky's lowest extent in every column (what
    # they need of the rows above included): the boundaries above are all forbidden
    first = max(0, int(bottom.min()) - max(p.mirror_rows, 3 * p.band_rows))
    pool = POOL_COLUMNS if w >= 32 * POOL_COLUMNS else 1
    win = max(1, p.window // pool)
    g, c = (_pooled(a, pool) for a in (gray, chroma))
    # centred features keep the float32 window sums accurate (the cues ignore offsets)
    g, c = (np.subtract(a[first:], np.float32(a.mean()), dtype=np.float32) for a in (g, c))
    # mirror cue on the horizontally high-passed gray image: the mirror image of a bank
    # (trunks, crowns, bushes) varies along the row, while a horizontally uniform
    # profile (ripples seen at grazing angles, a smooth brightness extremum) is
    # symmetric about many rows without being a reflection; band contrast at two band
    # heights, the smaller counts: a boundary between two extended regions shows at
    # both, a periodic texture (ripples) only at the small one
    mirror = np.zeros((h + 1, g.shape[1]), dtype=np.float32)  # diagnostics: 0 above `first`
    contrast = np.zeros_like(mirror)
    local_cues(
        g,
        c,
        win,
        (p.mirror_rows, p.mirror_floor),
        (p.band_rows, (p.luma_floor, p.chroma_floor)),
        out=(mirror[first:], contrast[first:]),
    )
    # mirror + weight * contrast
    below = cv2.scaleAdd(contrast[first:], float(p.contrast_weight), mirror[first:])
    score = np.empty((h + 1, w), dtype=np.float32)
    score[:first] = FORBIDDEN
    if pool > 1:  # each pooled column's evidence to all of its columns (nearest neighbour)
        _repeat_columns(below, pool, score[first:])
    else:
        score[first:] = below
    last = int(bottom.max())  # rows first .. last - 1: forbidden above each column's bottom
    if last > first:
        rows = np.arange(first, last, dtype=np.int32)[:, None]  # (int32: a faster compare)
        above = rows < bottom.astype(np.int32)[None, :]
        np.putmask(score[first:last], above, np.float32(FORBIDDEN))
    diags = {"gray": gray, "sky": sky, "mirror": mirror, "contrast": contrast, "evidence": score}
    return Evidence(score, sky, ~sky, diags)


#: Columns averaged per evidence column (frames at least ``32`` times as wide).
POOL_COLUMNS = 2


def _repeat_columns(a: np.ndarray, pool: int, out: np.ndarray) -> None:
    """``out[:, j] = a[:, j // pool]``, the columns past ``pool`` times ``a``'s copying the last.

    A nearest-neighbour resize by an integer factor, as an interleave of ``pool`` copies
    (``cv2.merge``, 4x faster than ``cv2.resize``), written in place when ``out`` is
    contiguous and exactly as wide.
    """
    rows, m = a.shape
    wide = pool * m
    view = out.reshape(rows, m, pool) if out.shape[1] == wide and out.flags.c_contiguous else None
    merged = cv2.merge([a] * pool, dst=view)
    if view is None or merged.ctypes.data != view.ctypes.data:  # not written in place
        np.copyto(out[:, :wide], merged.reshape(rows, wide))
    out[:, wide:] = out[:, wide - 1 : wide]


def _pooled(a: np.ndarray, pool: int) -> np.ndarray:
    """Mean of groups of ``pool`` neighbouring columns (trailing columns dropped), float32."""
    a = np.asarray(a, dtype=np.float32)
    if pool == 1:
        return a
    wp = pool * (a.shape[1] // pool)
    out = np.add(a[:, 0:wp:pool], a[:, 1:wp:pool])
    for k in range(2, pool):
        out += a[:, k:wp:pool]
    return np.multiply(out, np.float32(1.0 / pool), out=out)


def pad_rows(score: np.ndarray) -> np.ndarray:
    """``score`` with its first row repeated once above and its last row twice below."""
    return np.concatenate((score[:1], score, score[-1:], score[-1:]), axis=0)


def interpolated_total(
    score: np.ndarray, y: np.ndarray, padded: np.ndarray | None = None
) -> np.ndarray:
    """``sum_j score_j(y_j)``, Catmull-Rom interpolation between rows, shape ``y.shape[:-1]``.

    The cubic through the four nearest rows passes through the samples and is
    continuous with a continuous slope, so the compass search of the fine stage sees
    no steps between rows. The end rows are repeated, so nothing is extrapolated.

    Parameters
    ----------
    score : (H + 1, W) ndarray
    y : (..., W) ndarray of float
        Boundaries (clipped to ``[0, H]``).
    padded : ndarray, optional
        ``pad_rows(score)``, when the caller evaluates many boundaries.
    """
    n_rows, w = score.shape
    padded = pad_rows(score) if padded is None else padded
    yc = np.clip(y, 0.0, n_rows - 1.0)
    k = np.minimum(np.floor(yc).astype(np.intp), n_rows - 1)  # padded rows k .. k + 3
    u = yc - k
    flat = padded.ravel()
    idx = k * w + np.arange(w)
    p0, p1, p2, p3 = flat[idx], flat[idx + w], flat[idx + 2 * w], flat[idx + 3 * w]
    cubic = (
        p1
        + 0.5 * u * (p2 - p0)
        + u * u * (p0 - 2.5 * p1 + 2.0 * p2 - 0.5 * p3)
        + u * u * u * (1.5 * (p1 - p2) + 0.5 * (p3 - p0))
    )
    return cubic.sum(axis=-1)


def search_line(image: np.ndarray, ev: Evidence, p: RobustParams) -> tuple[float, float, dict]:
    """Best line ``(y at x = 0, y at x = W)`` by exhaustive search, refinement and ranking."""
    score = ev.score
    n_rows, w = score.shape
    h = n_rows - 1
    starts = np.arange(0, w, p.block)
    x = np.arange(w) + 0.5
    # the fine stage on the pooled columns (the columns of a pool hold the same evidence
    # but where the sky's bottom differs between them): a pool's columns are summed at the
    # line's row at the pool's centre (their own rows differ from it by the line's slope
    # per column: a second-order change of the total; the same lines to the fine step on
    # all but a few frames, 1.2x faster)
    pool = POOL_COLUMNS if w >= 32 * POOL_COLUMNS else 1
    if pool > 1:
        pooled, t_fine = pooled_columns(score, pool)
        cubic = CubicRows(pooled)
    else:
        cubic, t_fine = CubicRows(score), x / w
        ev.cache["padded_rows"] = cubic.padded  # pad_rows(score), for conclude_robust
    # the blocks' sums from the pools' sums where the pools tile the blocks (1 / pool of
    # the strided reads; the same sums up to the order of the float32 additions)
    if pool > 1 and p.block % pool == 0:
        block_sum, pair_sum = block_sums(pooled, p.block // pool)
    else:
        block_sum, pair_sum = block_sums(score, p.block)  # (H + 1, B), (H + 1, ceil(B / 2))
    block_table = block_sum.ravel()

    t_coarse = _block_centres(starts, w)

    def coarse(yl: np.ndarray, yr: np.ndarray) -> np.ndarray:
        """``(yl, yr) -> minus the evidence`` of lines on the ``block``-column blocks."""
        idx = _block_index(yl, yr, t_coarse, h)
        return -np.take(block_table, idx).sum(axis=1, dtype=np.float64)

    # exhaustive stage on blocks twice as wide, each block seeing its best evidence within
    # half a grid step, so a narrow mirror peak between two grid lines is not lost
    reach = int(p.coarse_step // 2) * 2 + 1
    wide_sum = max_over_rows(pair_sum, reach)

    def fine(yl: np.ndarray, yr: np.ndarray) -> np.ndarray:
        return -cubic.line_totals(yl, yr, t_fine)

    # every line with end rows on the coarse grid; the gathers depend on the frame's size
    # only, so they are built once per size (in passes of lines: small temporaries)
    picks = exhaustive_picks(
        wide_sum, h, w, p.block, float(p.coarse_step), p.n_candidates, 2.0 * p.coarse_step
    )
    # the coarse searches side by side (one call of the block energy per round); the fine
    # ones one after the other (each keeps its band of cubic coefficients)
    starts = compass_searches(coarse, {}, picks, 0.5 * p.coarse_step, 1.0)
    memo_fine: dict = {}
    found_lines = []
    for cl, cr, _ in starts:
        left, right, e = compass_search(fine, memo_fine, cl, cr, 1.0, p.fine_step)
        if any(max(abs(left - q[0]), abs(right - q[1])) < 0.5 for q in found_lines):
            continue  # converged onto a line already found
        found_lines.append((left, right, -e / w))
    ranked, unscored = rank_lines(image, ev.domain, found_lines, p, ev.cache)
    _, left, right, best, _ = ranked[0]
    cands = [[round(v, 4) for v in (lt, rt, ev_, s)] for _, lt, rt, ev_, s in ranked]
    cands += [[round(lt, 4), round(rt, 4), round(ev_, 4), None] for lt, rt, ev_ in unscored]
    return left, right, {"candidates": cands, "line_evidence": round(best, 6)}


def conclude_robust(
    image: np.ndarray, ev: Evidence, y: np.ndarray, p: RobustParams, model: dict
) -> Outcome:
    """Acceptance and model facts shared by both methods.

    The acceptance test uses the best *line's* mean evidence (``model["line_evidence"]``)
    for both methods: a free curve collects the largest evidence of every column and
    would lift pure noise over any fixed threshold.
    """
    h, w = ev.domain.shape
    inside = np.isfinite(y) & (y >= 0.0) & (y <= h)
    if not inside.any():
        return not_found(w, "the boundary lies outside the image", model, ev.diagnostics)
    yi = np.where(inside, y, 0.0)
    allowed = ev.score[np.clip(np.rint(yi).astype(np.intp), 0, h), np.arange(w)] > FORBIDDEN
    use = inside & allowed
    if use.all():  # no column copy needed (the usual case)
        per_col = interpolated_total(ev.score, yi, ev.cache.get("padded_rows")) / w
    else:
        per_col = interpolated_total(ev.score[:, use], yi[use]) / max(int(use.sum()), 1)
    s, ratio = shadow_score(image, ev.domain, np.where(use, y, np.nan), p, ev.cache)
    model.update(
        evidence=round(float(per_col), 6) if use.any() else 0.0,
        shadow_score=round(s, 6),
        shadow_ratio=ratio,
        # the share numpy's mean gives (an exact count over the size, correctly rounded)
        sky_fraction=round(cv2.countNonZero(ev.sky.view(np.uint8)) / ev.sky.size, 6),
    )
    gate = float(model.get("line_evidence", 0.0))
    if not use.any():
        return not_found(w, "the boundary lies in the sky in every column", model, ev.diagnostics)
    if gate < p.min_evidence:
        return not_found(
            w,
            f"no waterline evidence: mean mirror-symmetry plus band contrast along the best "
            f"line is {gate:.3f} (< {p.min_evidence:g})",
            model,
            ev.diagnostics,
        )
    return found(np.where(use, y, np.nan), model, ev.diagnostics)


def prepare_evidence(image: np.ndarray, p: RobustParams) -> tuple[Evidence | None, Outcome | None]:
    """Evidence map, or an early ``no_waterline`` when the sky leaves nothing to search."""
    ev = evidence_map(image, p)
    h, w = image.shape[:2]
    # the forbidden rows of a column are those above its lowest sky pixel, so its last
    # row boundary is allowed unless its evidence is NaN: the full test is only a fallback
    allowed = bool((ev.score[-1] > FORBIDDEN).any()) or bool((ev.score > FORBIDDEN).any())
    n_domain = h * w - cv2.countNonZero(ev.sky.view(np.uint8))
    if not allowed or n_domain < 0.02 * h * w:
        return None, not_found(w, "the sky fills the frame: nothing to search", {}, ev.diagnostics)
    return ev, None


def _line_robust(image: np.ndarray, p: RobustParams) -> Outcome:
    ev, early = prepare_evidence(image, p)
    if early is not None:
        return early
    w = image.shape[1]
    left, right, facts = search_line(image, ev, p)
    a, b = (right - left) / w, left
    model = {"kind": "line", "a": a, "b": b, **facts}
    return conclude_robust(image, ev, a * (np.arange(w) + 0.5) + b, p, model)


register(
    "line-robust",
    RobustParams,
    "beyond the paper: sky removal by connectivity, mirror-symmetry + local band "
    "contrast evidence, exhaustive line search, eq. (6) as a soft score",
)(_line_robust)
