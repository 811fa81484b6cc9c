"""``water-edge``: the top of the water region, per column, from per-image water models.

Beyond the paper. The waterline of the test bed's truth is the top of the water run
that reaches the bottom of the frame, per column (DESIGN.md): it follows hulls, buoys
and piers down to where they meet the water. So instead of the line between two
regions of a global model, this method finds where water stops, column by column.

Steps (all windows scale with the image: features are computed on a copy
``work_width`` pixels wide, and every row count is a fraction of its height ``h``):

0. **An underexposed frame** (:mod:`detector.exposure`): where the median gray of the
   frame's lower half is below ``dark_level``, a gamma lifts it to that level (a bank
   backlit at sunset and its reflection lie under the cues' noise floors).
   **Sensor noise** (:mod:`detector.noise`): where the frame's noise is above
   ``noise_target`` gray levels, the features of steps 2 and 6 are blurred down to it,
   and in step 2 the share of the noise power above it is taken off the structure
   tensor (white noise adds texture energy everywhere and pulls the anisotropy of the
   streaks to 0 dB). Clean frames are not touched.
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
   the mirror NCC, times ``mirror_weight``, is added (where test (b) found the water
   calm, the larger of the per-column and the 2-D NCC), and ``b`` is kept within
   ``corridor_frac * h`` rows of the mirror line (a reflected bank is as "water-like"
   as the bank itself; only the mirror tells them apart), or down to an object's own
   mirror axis below it; in such a column no boundary's band evidence may exceed the
   axis's (``own_axis_cap``, where tests (a) or (b) found the water calm: the calm
   seeds teach a near hull as water). On chop the
   NCC's positive part is added with the smaller ``chop_mirror_weight``, for the
   distorted reflections of hulls, which the colour models call "not water".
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
   ``refine_radius`` working pixels of the path (or within ``mirror_reach``, where that
   one mirrors much better: the contact of a uniform hull and its reflection, when the
   path lies several rows inside either), or the colour step in columns where
   no mirror NCC there reaches ``flat_mirror_ncc`` and one step stands out (a uniform
   hull over its reflection; :func:`detector.water_refine.refine_calm`);
   on chop the water model fitted again, on full-resolution features of a strip around
   the path, and a second path through it within ``strip_radius`` working pixels
   (:mod:`detector.water_refine`). The strongest colour step, used before, took a white
   hull's lower edge rather than the end of its shaded strip at the water.
7. **Spikes removed**: a running median over ``smooth_frac * W`` columns on calm water,
   ``chop_smooth_frac * W`` on chop (:func:`running_median`); on calm water the larger
   row of that and a median over ``calm_rise_frac * W`` (rises go, dips stay). The path
   and its refinement are per column, and a few columns at a time stray up into a hazy
   far shore or the superstructure of a moored boat, or down into a wave trough; a
   median removes any excursion narrower than half its window and keeps steps (a
   hull's side) where they are.

A frame is "no waterline" when the path's mean evidence is below ``min_evidence`` of
``2 * band * clip`` (the band evidence of a perfect edge): nothing separates water-like
from other pixels, and no mirror either.
"""

from __future__ import annotations

import functools

import numpy as np

from .base import Outcome, found, not_found, register
from .curve import to_full_resolution, viterbi_truncated_l1
from .exposure import lifted_darks
from .horizon import open_horizon
from .hypotheses import band_rows, drop_to_water, lift_deep_stretch
from .mirror import calm_water_test
from .noise import denoise_sigma, excess_share, noise_sigma
from .water_edge_params import WaterEdgeParams
from .water_model import pixel_features, water_log_ratio
from .water_refine import (
    band_evidence,
    refine_calm,
    refine_on_contrast,
    refine_on_water_model,
    rises_removed,
    running_median,
)

MIN_SEED_PIXELS = 256  # ~4 samples per parameter of a 3-component, 5-D mixture (63)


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
    corridor=None,
    own_rows=None,
):
    """Steps 2-5: ``(path, strength, ratio)``, or why there is no path (a string).

    ``strength`` is the path's mean evidence as a share of ``2 * band * clip``. On calm
    water the path keeps to ``corridor`` (boundaries, from step 1), and in the columns
    where ``own_rows`` (step 1) gives an object's own mirror axis, no boundary's band
    evidence exceeds that axis's (:func:`_capped_at_own_axis`). With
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
        outside = ~corridor
    else:
        mirror_term = p.chop_mirror_weight * unit * np.maximum(ncc, 0.0)
    for _ in range(p.n_iter):
        if water.sum() < MIN_SEED_PIXELS:
            return f"fewer than {MIN_SEED_PIXELS} water seed pixels"
        ratio = water_log_ratio(feats, water, land, p.n_water, p.n_land, clip=p.clip)
        bands = band_evidence(ratio, band, p.edge_gap)
        if calm and own_rows is not None:
            bands = _capped_at_own_axis(bands, own_rows)
        evidence = bands + mirror_term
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


def _capped_at_own_axis(bands: np.ndarray, own_rows: np.ndarray) -> np.ndarray:
    """``bands`` (boundaries x columns) with each column that has an own axis capped at
    the band evidence of that axis's row (``own_rows``: -1 where none).

    The calm seeds are the pixels under the mirror line, so a hull nearer than the bank
    is taught as water, and an edge above it (the foot of its cabin) collects more
    band evidence than the hull's foot (18-37 more per column on `paper-figures`' lakes
    with a near boat). With the cap, the band evidence cannot outweigh the mirror there,
    which is largest at the hull's foot by the axis's definition, while the foot keeps
    its own band evidence against the neighbouring columns (a buoy unlike the water).
    """
    cols = np.flatnonzero(own_rows >= 0)
    if cols.size == 0:
        return bands
    out = bands.copy()
    at_axis = bands[own_rows[cols], cols]
    out[:, cols] = np.minimum(bands[:, cols], at_axis[None, :])
    return out


def _water_edge(image: np.ndarray, p: WaterEdgeParams) -> Outcome:
    height, width = image.shape[:2]
    # an underexposed frame (a backlit bank at sunset) lifted over the cues' noise floors
    image, gamma = lifted_darks(image, p.dark_level)
    # sensor noise: the blur that brings it down to noise_target (0 on a clean frame)
    noise = noise_sigma(image) if p.noise_target > 0 else 0.0
    work = min(p.work_width, width)
    share = excess_share(noise, p.noise_target)
    blur = denoise_sigma(noise * work / width, p.noise_target)
    feats, scale = pixel_features(image, work, noise_blur=blur, noise_share=share)
    rows = feats.shape[0]
    ncc, line, calm, mirror, corridor, own_rows = calm_water_test(feats[..., 0], p)
    own_rows = own_rows if p.own_axis_cap else None
    res = _hypothesis(feats, ncc, line, calm, p, corridor=corridor, own_rows=own_rows)
    if isinstance(res, str):
        return not_found(width, res)
    path, strength, ratio = res
    model = {"kind": "curve", "calm": bool(calm), **mirror, "evidence": strength}
    if gamma != 1.0:
        model["dark_gamma"] = round(gamma, 4)
    if strength < p.min_evidence:
        return not_found(width, f"no water edge (evidence {strength:.3f})", model)
    if not calm:
        # steps 5b and 5c: second hypotheses for two ways the re-fits lock in an error
        second = functools.partial(_hypothesis, feats, ncc, line, False, p)
        path, model["deep_lifted"] = lift_deep_stretch(feats, path, p, second)
        path, model["land_dropped"] = drop_to_water(feats, path, p, second)
    y = to_full_resolution(path.astype(np.float64), rows, height, width)
    radius = max(2, int(round(p.refine_radius / scale)))
    one = max(2, int(round(1.0 / scale)))
    if calm:
        depth = max(3, int(round(p.refine_depth * height)))
        reach = int(round(p.mirror_reach / scale))
        y = refine_calm(
            image, y, radius, depth, one, p.flat_mirror_ncc, p.flat_edge_ratio,
            reach, p.mirror_reach_residual,
        )  # fmt: skip
    else:
        # the strip (4 radii tall) stays within two thirds of the frame: on a wide, short
        # frame a strip as tall as the frame would leave no seeds on one side
        strip = min(int(round(p.strip_radius / scale)), height // 6)
        if strip >= 4:
            # the blur only: the noise power taken off the strip's texture as well moved the
            # open seas' horizon (noisy renders of `open-water` 2.46 -> 2.87 px)
            y = refine_on_water_model(image, y, strip, denoise_sigma(noise, p.noise_target))
            # the model's boundary lies about a row inside the water (blurred features, a
            # water mixture tighter than the land's): snap to the colour step there
            y = refine_on_contrast(image, y, one, one)
        else:  # a frame under 24 rows: the colour step near the path, as before
            y = refine_on_contrast(image, y, radius, one)
    if calm:  # rises up to half calm_rise_frac wide go, dips keep the narrow window
        y = rises_removed(y, p.smooth_frac, p.calm_rise_frac)
    else:
        y = running_median(y, p.chop_smooth_frac)
    if not calm:  # step 5d: the sky straight down to a horizon above the path
        y, model["horizon_columns"] = open_horizon(
            image, y, p.horizon_tol, p.horizon_share, p.horizon_gap,
            darker=p.land_darker, band=p.band_frac, run=p.horizon_run,
        )  # fmt: skip
    return found(np.clip(y, 0.0, float(height)), model, {"water_ratio": ratio})


register(
    "water-edge",
    WaterEdgeParams,
    "beyond the paper: per-image colour/texture water models, band evidence, mirror "
    "test for calm water, truncated-L1 Viterbi path that follows hulls, sub-pixel rows",
)(_water_edge)
