"""``water-edge``: the top of the water region, per column, from per-image water models.

Beyond the paper. The waterline of the test bed's truth is the top of the water run
that reaches the bottom of the frame, per column (DESIGN.md): it follows hulls, buoys
and piers down to where they meet the water. So instead of the line between two
regions of a global model, this method finds where water stops, column by column.

Steps (all windows scale with the image: features are computed on a copy
``work_width`` pixels wide, and every row count is a fraction of its height ``h``):

1. **Mirror test** (:mod:`detector.mirror`): per column, the boundary row about which
   the image is most symmetric over ``mirror_depth * h`` rows; if at least
   ``calm_agreement`` of the columns agree on one line, the water is calm and acts as
   a mirror. A mirror repeats a bank's structure *along* the rows too (trunks, windows,
   silhouettes), while swell, a sky's reflection and a dark band between bright sky and
   bright water are symmetric column by column only, and pass the per-column test in
   open water or on wavy water (the path is then forced 17-85 px into the water). So
   the test is made on the row-varying part of L* as well (minus its blur along the row,
   ``mirror_xsigma * w``), with an NCC of 2-D windows (``mirror_cols * w`` columns
   pooled): (a) the per-column line counts only if the 2-D NCC along it reaches
   ``mirror_min_row_ncc``; (b) otherwise the same test on the 2-D NCC (its own line),
   which finds mirrors whose column peaks scatter too much (Figs. of ``paper-figures``,
   marinas); (c) otherwise the straight line along which the median 2-D NCC is largest
   (:func:`detector.mirror.strongest_line`), if it reaches ``mirror_min_line_ncc``: a
   facade's repeated floors, or boats moored in front of a quay with axes of their own,
   give each column several peaks of nearly equal NCC, and no line through the peaks.
2. **Water and land models** (:mod:`detector.water_model`): mixtures of colour and
   texture fitted to seed pixels: on chop the bottom ``seed_frac`` of the frame as water
   and the top ``seed_frac`` as land/sky; on calm water the pixels more than one band
   below the mirror line as water.
3. **Band evidence**: for a boundary ``b`` in column ``j``, the summed log-ratio of
   the ``band_frac * h`` rows below ``b`` minus that of the rows above. On calm water
   the mirror NCC, times ``mirror_weight``, is added, and ``b`` is kept within
   ``corridor_frac * h`` rows of the mirror line (a reflected bank is as "water-like"
   as the bank itself; only the mirror tells them apart). On chop its positive part is
   added with the smaller ``chop_mirror_weight``, for the distorted reflections of
   hulls, which the colour models call "not water".
4. **Path**: an exact Viterbi pass (:func:`detector.curve.viterbi_truncated_l1`)
   maximises the evidence with a truncated-L1 step cost: ``lam`` per row of small
   step, at most ``jump`` for any step, so the path can drop down a hull's side.
5. **Re-fit**: the models are fitted again with the path as the seed boundary (pixels
   more than half a band below it are water, more than half a band above it are not),
   and steps 3-5 are repeated, ``n_iter`` passes in all.

   5b. **A stretch locked deep in the water** (chop only): far water that reflects dark
   trees or hulls looks like them, so the first pass may run the path through the
   chop below it for a stretch, and every re-fit then learns that far water as land.
   Where the path lies more than ``deep_bands`` bands below its median, steps 2-5 run
   again with land seeds from the top seed band only; where that path is higher, it
   is taken (no higher than one band above the median), if it agrees with the first
   on ``deep_agreement`` of the other columns and the rows it gives back to the water
   are streaked along the rows like the water below (anisotropy, ``deep_anisotropy``).
   If not, the same with the two bands above the stretch as water seeds and the path
   kept a band above it there; its rows must also be no more than ``land_darker`` L*
   darker than the water below.

   5c. **A path on top of land** (chop only): a wall, bank or hull between the water
   and the sky that neither seed band shows may be taken for water, and the path then
   runs along its top (the skyline of a backlit park, a river's quay wall, a mountain
   behind moored boats). If the two bands under the path are darker and less streaked
   than the water at the bottom of the frame (or bare of streaks), steps 2-5 run again
   with those bands as land seeds and the path kept a band below the first. The second
   path is taken if the rows it gives to the land are, as a whole, less streaked than
   ``land_anisotropy`` times the water below it and ``land_darker`` L* darker (or less
   streaked than ``bare_anisotropy`` times, whatever their brightness), and then only in
   the columns where those rows, pooled over ``land_window * w`` columns, pass on their
   own. If the whole path passes no test, a stretch more than ``deep_bands`` bands above
   its median is examined alone (a tree crown taken from the sky down at a frame's
   side). Far water seen at a grazing angle is at least as bright as near water (its
   Fresnel reflectance is higher), and where it mirrors a dark bank it is still streaked
   by the waves.
   5d. **An open horizon** (chop only, :mod:`detector.horizon`): where the sky ends on
   a straight line that ``line-robust``'s line agrees with, and the path runs through the
   sea below it (the far band, which mirrors the sky, called not water), the columns
   more than ``horizon_gap`` below the line take it (after step 7).
6. **Sub-pixel rows** at full resolution: on calm water the best mirror axis within
   ``refine_radius`` working pixels of the path (:func:`detector.mirror.refine_on_mirror`);
   on chop the water model fitted again, on full-resolution features of a strip around
   the path, and a second path through it within ``strip_radius`` working pixels
   (:mod:`detector.water_refine`). The strongest colour step, used before, took a white
   hull's lower edge rather than the end of its shaded strip at the water.
7. **Spikes removed**: a running median over ``smooth_frac * W`` columns
   (:func:`running_median`). The path and its refinement are per column, and a few
   columns at a time stray up into a hazy far shore or the superstructure of a moored
   boat, or down into a wave trough; a median removes any excursion narrower than half
   its window and keeps steps (a hull's side) where they are.

A frame is "no waterline" when the path's mean evidence is below ``min_evidence`` of
``2 * band * clip`` (the band evidence of a perfect edge): nothing separates water-like
from other pixels, and no mirror either.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from .base import Outcome, found, not_found, register
from .curve import to_full_resolution, viterbi_truncated_l1
from .horizon import open_horizon
from .hypotheses import band_rows, drop_to_water, lift_deep_stretch
from .mirror import calm_water_test, refine_on_mirror
from .water_model import pixel_features, water_log_ratio
from .water_refine import band_evidence, refine_on_contrast, refine_on_water_model, running_median

MIN_SEED_PIXELS = 256  # ~4 samples per parameter of a 3-component, 5-D mixture (63)


@dataclass(frozen=True)
class WaterEdgeParams:
    """Parameters of ``water-edge`` (fractions are of the working copy's height).

    Parameters
    ----------
    work_width : int
        Width of the working copy. 320.
    seed_frac : float
        Bottom (water) and top (land/sky) seed bands of the first pass. 0.2.
    band_frac : float
        Rows per side of the band evidence. 0.06.
    clip : float
        Log-ratio clip per pixel, nats. 6.
    lam : float
        Step cost per row, in units of ``band * clip / 10``. 6.
    jump : float
        Largest step cost, in units of ``band * clip``. 6 (a one-column spike must gain
        more than twelve bands of evidence). It was 3 before the full-resolution strip
        refinement, which now follows a hull's side within its window; the stiffer coarse
        path no longer dips into hull reflections and wave troughs (Lake Garda median
        5.09 px at 3, 4.69 at 5-6; the demo sweep 12.9 and 6.0 px).
    n_water, n_land : int
        Mixture components. 3, 3.
    n_iter : int
        Passes of fit + path. 3.
    mirror_depth : float
        Rows per side of the mirror test. 0.3.
    calm_agreement : float
        Share of columns whose mirror peak must lie on one line. 0.5 (the Lake Garda dev
        frames, all on chop, reach at most 0.44).
    mirror_min_ncc : float
        Median NCC on that line the calm test also needs. 0.5.
    mirror_highpass : float
        The mirror test compares L* minus its Gaussian blur of this sigma (working
        pixels; 0: raw L*). 16: keeps tree silhouettes, drops the shading ramps that make
        a dark bank between bright sky and bright water look symmetric about its middle.
    mirror_min_row_ncc : float
        Step 1 (a): median 2-D NCC of the row-varying part along the per-column line.
        0.3 (renders: false calms <= 0.14, true calms >= 0.58 but sunsets' dark banks at
        0.29 with the full variance floor, hence a tenth of it there).
    mirror_xsigma : float
        Step 1: blur along the row removed before the 2-D NCC, a fraction of the width
        (0: none, and with ``mirror_cols = 0`` the per-column test alone). 0.05 (0.1: two
        true calms of ``paper-figures`` fewer, with (b) alone).
    mirror_cols : float
        Step 1: columns pooled by the 2-D NCC, a fraction of the width. 0.03 (with (b)
        alone: 0.06 as many calm decisions on the renders; 0 with the row high-pass too
        noisy, 4 true calms of ``paper-figures`` and 16 of the open-water suite lost).
    mirror_min_line_ncc : float
        Step 1 (c): median 2-D NCC along the best straight line (end rows at least
        ``mirror_depth * h`` from the top and bottom) that makes water calm when (a) and
        (b) do not (above 1: off). 0.4 (Lake Garda's chop frames reach at most 0.34;
        the calm renders that (a) and (b) miss, marinas with moored boats and city
        rivers, 0.37-0.85).
    mirror_weight : float
        Weight of the mirror NCC on calm water, in units of ``band * clip``. 2 (3: the
        medians of ``open-water`` 3.40 -> 2.16 px before step 5d's looser sky bound,
        default 1.58 -> 1.46, ``sunset`` 0.165 -> 0.155, but ``haze`` 0.375 -> 0.42 and
        ``paper-figures`` 9.29 -> 9.31).
    corridor_frac : float
        On calm water the path stays this close to the mirror line. 0.06.
    chop_mirror_weight : float
        On chop, the positive part of the mirror NCC is added too, with this weight (units
        of ``band * clip``). 0.5: a hull's reflection under it is water, and what tells it
        from the hull is the symmetry about their contact (Lake Garda median 5.37 px
        without, 5.05-5.22 at 0.25-0.5; 1 lets the waves' symmetry win, 8.8 px).
    refine_radius : float
        Sub-pixel search half-window of the mirror axis on calm water, working pixels. 3.
    strip_radius : float
        On chop, the half-window within which the path is refined by the water model
        fitted again at full resolution (:mod:`detector.water_refine`), working pixels.
        8 (Lake Garda medians: 6.4 px at 3, 5.4 at 8-10, 5.9 at 16).
    edge_gap : int
        Working rows next to a boundary left out of its band evidence. 1.
    refine_depth : float
        Rows per side of the full-resolution mirror refinement, fraction of ``H``. 0.1.
    deep_bands : float
        Step 5b: columns of the chop path deeper than its median by this many bands are
        re-examined (0: off). 2.
    deep_agreement : float
        Step 5b: share of the other columns on which the second hypothesis must lie
        within a band of the path. 0.8.
    deep_anisotropy : float
        Step 5b: the rows taken back must be streaked like water: their median
        anisotropy at least this share of the water's below the path. 0.5 (taken back
        on Lake Garda: 8.0-11.9 dB against 7.7-9.4 below; backlit banks and facades
        that the second hypothesis calls water: -1.9 to 2.5 against 8.6-11.3).
    min_evidence : float
        Mean evidence of the path, as a share of ``2 * band * clip``. 0.25 (the Lake
        Garda frames and the renders of the suites reach 0.33-0.87, a frame of water
        alone 0.18).
    land_anisotropy : float
        Step 5c: the rows given to the land must be less streaked than this share of the
        water's anisotropy below them (0: off). 0.7 (on the suites' chop frames that
        run the test, the land's rows are at 0.09-0.66 of the water's, the far water of
        right paths at 0.84 and more; 0.65-0.8 make the same decisions).
    land_darker : float
        Step 5c: and darker than the water below by this many L* units (step 5b's second
        kind of hypothesis refuses rows this much darker). 3 (walls, banks
        and hulls 5-18 darker; far water 0.3-5 brighter; 1-5 make the same decisions).
    bare_anisotropy : float
        Step 5c: rows with less than this share of the water's anisotropy are land
        however bright they are (sunlit crowns). 0.3 (the land's rows 0.07-0.3 of the
        water's; the far band of the open sea, which loses its streaks, 0.43 and more).
    land_window : float
        Step 5c: columns pooled by the per-column test, a fraction of the width. 0.1
        (0.05 / 0.15: a river's wall half-found, or a marina's front 2-5 px worse).
    smooth_frac : float
        Window of the final running median, a fraction of the width (0: none). 0.03:
        excursions narrower than 1.5 % of the width go, narrow objects with them (Lake
        Garda median 4.69 px without, 4.55 / 4.15 / 4.02 / 4.06 at 0.01 / 0.02 / 0.03 /
        0.05; the renders' frames with a good line gain 0.1-0.5 px).
    horizon_tol, horizon_share, horizon_gap : float
        Step 5d (:mod:`detector.horizon`): the sky's end and ``line-robust``'s line agree
        within ``horizon_tol * H`` on ``horizon_share`` of the columns, and columns more
        than ``horizon_gap * H`` below it take it (share 0: off). 0.01, 0.85, 0.01 (open
        seas 0.90-0.98; Garda's two open horizons 0.71-0.83, its others <= 0.27; a
        city river's straight quay under a pale facade 0.79, refused for its windows).
    """

    work_width: int = 320
    seed_frac: float = 0.2
    band_frac: float = 0.06
    clip: float = 6.0
    lam: float = 6.0
    jump: float = 6.0
    n_water: int = 3
    n_land: int = 3
    n_iter: int = 3
    mirror_depth: float = 0.3
    calm_agreement: float = 0.5
    mirror_min_ncc: float = 0.5
    mirror_highpass: float = 16.0
    mirror_min_row_ncc: float = 0.3
    mirror_xsigma: float = 0.05
    mirror_cols: float = 0.03
    mirror_min_line_ncc: float = 0.4
    mirror_weight: float = 2.0
    corridor_frac: float = 0.06
    chop_mirror_weight: float = 0.5
    refine_radius: float = 3.0
    strip_radius: float = 8.0
    edge_gap: int = 1
    refine_depth: float = 0.1
    deep_bands: float = 2.0
    deep_agreement: float = 0.8
    deep_anisotropy: float = 0.5
    min_evidence: float = 0.25
    smooth_frac: float = 0.03
    land_anisotropy: float = 0.7
    land_darker: float = 3.0
    bare_anisotropy: float = 0.3
    land_window: float = 0.1
    horizon_tol: float = 0.01
    horizon_share: float = 0.85
    horizon_gap: float = 0.01

    def __post_init__(self) -> None:
        if self.work_width < 32:
            raise ValueError(f"work_width must be >= 32, got {self.work_width}")
        for name in ("seed_frac", "band_frac", "mirror_depth", "corridor_frac", "refine_depth"):
            if not 0.0 < getattr(self, name) < 0.5:
                raise ValueError(f"{name} must be in (0, 0.5), got {getattr(self, name)}")
        if min(self.clip, self.lam, self.jump, self.refine_radius, self.strip_radius) <= 0:
            raise ValueError("clip, lam, jump, refine_radius and strip_radius must be > 0")
        if self.mirror_xsigma < 0:
            raise ValueError(f"mirror_xsigma must be >= 0, got {self.mirror_xsigma}")
        if not 0.0 <= self.mirror_cols < 0.5:
            raise ValueError(f"mirror_cols must be in [0, 0.5), got {self.mirror_cols}")
        if not 0.0 <= self.smooth_frac < 0.5:
            raise ValueError(f"smooth_frac must be in [0, 0.5), got {self.smooth_frac}")
        if self.deep_bands < 0 or not 0.0 <= self.deep_agreement <= 1.0:
            raise ValueError("deep_bands must be >= 0 and deep_agreement in [0, 1]")
        if min(self.land_anisotropy, self.land_darker, self.bare_anisotropy) < 0:
            raise ValueError("land_anisotropy, land_darker and bare_anisotropy must be >= 0")
        if not 0.0 < self.land_window < 0.5:
            raise ValueError(f"land_window must be in (0, 0.5), got {self.land_window}")
        if not (0.0 <= self.horizon_tol < 0.5 and 0.0 <= self.horizon_gap < 0.5):
            raise ValueError("horizon_tol and horizon_gap must be in [0, 0.5)")
        if not 0.0 <= self.horizon_share <= 1.0:
            raise ValueError(f"horizon_share must be in [0, 1], got {self.horizon_share}")
        if self.chop_mirror_weight < 0:
            raise ValueError(f"chop_mirror_weight must be >= 0, got {self.chop_mirror_weight}")
        if min(self.n_water, self.n_land, self.n_iter) < 1:
            raise ValueError("n_water, n_land and n_iter must be >= 1")


def _hypothesis(
    feats: np.ndarray,
    ncc: np.ndarray,
    line,
    calm: bool,
    p: WaterEdgeParams,
    top_land=False,
    under=None,
    under_cols=None,
    over=None,
    over_cols=None,
):
    """Steps 2-5: ``(path, strength, ratio)``, or why there is no path (a string).

    ``strength`` is the path's mean evidence as a share of ``2 * band * clip``. With
    ``top_land`` the re-fits take their land seeds from the top seed band only (step 5b).
    With ``under`` (a path, chop only) the first fit also takes the two bands under that
    path as land, and the path stays at least a band below it (step 5c); with
    ``under_cols`` only in those columns. ``over`` and ``over_cols`` do the same with
    the two bands above as water seeds, the path kept a band above (step 5b).
    """
    rows, cols = feats.shape[:2]
    row_idx = np.arange(rows)[:, None]
    bound_idx = np.arange(rows + 1)[:, None]
    band = band_rows(p.band_frac, rows)
    seed = max(1, int(round(p.seed_frac * rows)))
    if calm:
        water = np.broadcast_to(row_idx >= line[None, :] + band, (rows, cols))
    else:
        water = np.broadcast_to(row_idx >= rows - seed, (rows, cols))
    land = np.broadcast_to(row_idx < seed, (rows, cols))
    unit = band * p.clip
    margin = max(1, band // 2)
    if under is not None:
        top = under[None, :] + margin
        under_cols = np.ones(cols, bool) if under_cols is None else under_cols
        extra = (row_idx >= top) & (row_idx < top + 2 * band) & under_cols
        land = (land | extra) & ~water
    if over is not None:
        low = over[None, :] - margin
        over_cols = np.ones(cols, bool) if over_cols is None else over_cols
        extra = (row_idx < low) & (row_idx >= low - 2 * band) & over_cols
        water = (water | extra) & ~land
    # the mirror's share of the evidence, the same in every pass; on calm water the path
    # is also kept in a corridor around the mirror line
    if calm:
        mirror_term = p.mirror_weight * unit * ncc
        outside = np.abs(bound_idx - line[None, :]) > p.corridor_frac * rows
    else:
        mirror_term = p.chop_mirror_weight * unit * np.maximum(ncc, 0.0)
    for _ in range(p.n_iter):
        if water.sum() < MIN_SEED_PIXELS:
            return f"fewer than {MIN_SEED_PIXELS} water seed pixels"
        ratio = water_log_ratio(feats, water, land, p.n_water, p.n_land, clip=p.clip)
        evidence = band_evidence(ratio, band, p.edge_gap) + mirror_term
        if calm:
            evidence = np.where(outside, evidence - 1e3 * unit, evidence)
        if under is not None:
            banned = (bound_idx < under[None, :] + band) & under_cols
            evidence = np.where(banned, evidence - 1e3 * unit, evidence)
        if over is not None:
            banned = (bound_idx > over[None, :] - band) & over_cols
            evidence = np.where(banned, evidence - 1e3 * unit, evidence)
        path = viterbi_truncated_l1(-evidence, p.lam * unit / 10.0, p.jump * unit)
        water = row_idx >= path[None, :] + margin
        land = row_idx < path[None, :] - margin
        if top_land:
            land = land & (row_idx < seed)
    strength = float(np.mean(evidence[path, np.arange(cols)]) / (2 * unit))
    return path, strength, ratio


def _water_edge(image: np.ndarray, p: WaterEdgeParams) -> Outcome:
    height, width = image.shape[:2]
    feats, scale = pixel_features(image, min(p.work_width, width))
    rows = feats.shape[0]
    ncc, line, calm, mirror = calm_water_test(feats[..., 0], p)
    res = _hypothesis(feats, ncc, line, calm, p)
    if isinstance(res, str):
        return not_found(width, res)
    path, strength, ratio = res
    model = {"kind": "curve", "calm": bool(calm), **mirror, "evidence": strength}
    if strength < p.min_evidence:
        return not_found(width, f"no water edge (evidence {strength:.3f})", model)
    if not calm:
        # steps 5b and 5c: second hypotheses for two ways the re-fits lock in an error
        second = functools.partial(_hypothesis, feats, ncc, line, False, p)
        path, model["deep_lifted"] = lift_deep_stretch(feats, path, p, second)
        path, model["land_dropped"] = drop_to_water(feats, path, p, second)
    y = to_full_resolution(path.astype(np.float64), rows, height, width)
    radius = max(2, int(round(p.refine_radius / scale)))
    if calm:
        y = refine_on_mirror(image, y, radius, max(3, int(round(p.refine_depth * height))), 5)
    else:
        # the strip (4 radii tall) stays within two thirds of the frame: on a wide, short
        # frame a strip as tall as the frame would leave no seeds on one side
        strip = min(int(round(p.strip_radius / scale)), height // 6)
        one = max(2, int(round(1.0 / scale)))
        if strip >= 4:
            y = refine_on_water_model(image, y, strip)
            # the model's boundary lies about a row inside the water (blurred features, a
            # water mixture tighter than the land's): snap to the colour step there
            y = refine_on_contrast(image, y, one, one)
        else:  # a frame under 24 rows: the colour step near the path, as before
            y = refine_on_contrast(image, y, radius, one)
    y = running_median(y, p.smooth_frac)
    if not calm:  # step 5d: the sky straight down to a horizon above the path
        y, model["horizon_columns"] = open_horizon(
            image, y, p.horizon_tol, p.horizon_share, p.horizon_gap,
            darker=p.land_darker, band=p.band_frac,
        )  # fmt: skip
    return found(np.clip(y, 0.0, float(height)), model, {"water_ratio": ratio})


register(
    "water-edge",
    WaterEdgeParams,
    "beyond the paper: per-image colour/texture water models, band evidence, mirror "
    "test for calm water, truncated-L1 Viterbi path that follows hulls, sub-pixel rows",
)(_water_edge)
