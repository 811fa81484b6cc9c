"""Parameters of ``water-edge`` (:mod:`detector.water_edge`), with the figures that set them."""

from __future__ import annotations

from dataclasses import dataclass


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
    mirror_2d_evidence : bool
        Step 3, on water that test (b) found calm: the mirror term is the larger of the
        per-column NCC and the 2-D NCC of the row-varying part, per boundary (the 2-D
        test's line, and the per-column NCC within the corridor weak: on the demo's
        lake under a high sun the per-column peaks lie 20-60 rows above the bank).
        True (False: the per-column NCC alone, as tests (a) and (c) use it).
    mirror_weight : float
        Weight of the mirror NCC on calm water, in units of ``band * clip``. 2 (3: the
        medians of ``open-water`` 3.40 -> 2.16 px before step 5d's looser sky bound,
        default 1.58 -> 1.46, ``sunset`` 0.165 -> 0.155, but ``haze`` 0.375 -> 0.42 and
        ``paper-figures`` 9.29 -> 9.31; on the code of 2026-12-22: the demo 1.043 ->
        1.020, mean 2.15 -> 1.53, but ``haze`` 0.327 -> 0.354 and ``paper-figures``'
        mean 10.38 -> 10.52).
    corridor_frac : float
        On calm water the path stays this close to the mirror line. 0.06.
    corridor_reach : float
        On calm water, a column may also go below that corridor, down to an object's own
        mirror axis within this fraction of ``h`` under the line, where both NCCs
        confirm it (:func:`detector.corridor.own_axis_rows`; at most ``corridor_frac``:
        off). 0.25 (hulls and buoys nearer than the bank: ``paper-figures`` 8.75 -> 7.11
        px, the demo 1.11 -> 1.08).
    own_axis_cap : bool
        On water that tests (a) or (b) find calm, in a column with such an own axis, no
        boundary's band evidence may exceed the axis's
        (:func:`detector.water_edge._capped_at_own_axis`): the calm seeds teach a near
        hull as water, so an edge above it (its cabin's foot) out-scored its foot.
        ``paper-figures`` 4.56 -> 3.56 px (its two lakes with a near boat 7.0 -> 3.4-3.6),
        ``overcast`` two rivers 1.0-1.05 -> 0.87-0.90, one marina of ``open-water`` 3.91
        -> 3.29; the demo's 20 deg frame 0.90 -> 0.97. True (False: the ablation).
    chop_mirror_weight : float
        On chop, the positive part of the mirror NCC is added too, with this weight (units
        of ``band * clip``). 0.5: a hull's reflection under it is water, and what tells it
        from the hull is the symmetry about their contact (Lake Garda median 5.37 px
        without, 5.05-5.22 at 0.25-0.5; 1 lets the waves' symmetry win, 8.8 px).
    refine_radius : float
        Sub-pixel search half-window of the mirror axis on calm water, working pixels. 3.
    mirror_reach, mirror_reach_residual : float
        On calm water, a column may take a mirror axis up to ``mirror_reach`` working
        pixels from the path (5.5), where that axis leaves at most
        ``mirror_reach_residual`` (0.3) of the mismatch ``1 - NCC`` of the best axis within
        ``refine_radius``, and that one reaches ``flat_mirror_ncc``
        (:func:`detector.water_refine.refine_calm`). Over a uniform hull and its reflection
        the path may lie several rows inside either (the colour models cannot tell them
        apart). ``open-water``'s marinas 4.18 -> 3.98 px (mean 6.22 -> 5.46), ``overcast``
        0.297 -> 0.260, ``haze`` 0.372 -> 0.327. At 5.0 the taller hulls of one of the
        three marina scenes stay (``open-water`` 2.49 px, against 1.74); 6.0 moves the demo
        1.05 -> 1.06. The whole search within 5 px instead (``refine_radius = 5``): the
        demo 1.05 -> 1.58 (the mirror axis of a near, flared hull lies a few rows off its
        contact line). 0: off.
    strip_radius : float
        On chop, the half-window within which the path is refined by the water model
        fitted again at full resolution (:mod:`detector.water_refine`), working pixels.
        8 (Lake Garda medians: 6.4 px at 3, 5.4 at 8-10, 5.9 at 16).
    edge_gap : int
        Working rows next to a boundary left out of its band evidence. 1.
    refine_depth : float
        Rows per side of the full-resolution mirror refinement, fraction of ``H``. 0.1.
    flat_mirror_ncc, flat_edge_ratio : float
        Step 6 on calm water (:func:`detector.water_refine.refine_calm`): a column whose
        best mirror NCC near the path stays below ``flat_mirror_ncc`` takes the colour
        step instead, if that step is more than ``flat_edge_ratio`` times the median step
        of the same rows (a uniform hull over its reflection). 0.3 and 6 (the demo sweep
        1.23 -> 1.11 px; at a ratio of 3, ``sunset`` 0.165 -> 0.169). ``flat_mirror_ncc =
        -1`` turns it off.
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
    smooth_frac, chop_smooth_frac : float
        Window of the final running median on calm water and on chop, a fraction of the
        width (0: none). 0.03 and 0.04: excursions narrower than half the window go,
        narrow objects with them. Earlier rounds, one window for both: Lake Garda median
        4.69 px without, 4.55 / 4.15 / 4.02 / 4.06 at 0.01 / 0.02 / 0.03 / 0.05. This
        round, on chop 0.04: Garda 3.93 -> 3.82 (38 frames better, 13 worse),
        ``backlight`` 4.171 -> 4.165; at 0.05 ``backlight`` 4.173. On calm water 0.04
        cuts boats 20 px wide in the parks of ``overcast`` and ``haze`` (0.26-0.29 ->
        0.33-0.35 px), though the demo sweep's boat stern goes (1.08 -> 0.99).
    calm_rise_frac : float
        Step 7 on calm water: a second running median over this fraction of the width,
        taken where it is the lower row, so that stretches *above* their neighbours (the
        path up a hull's end, a mast, a far shore) go up to half its width, while those
        below them (a hull nearer than the bank meets the water lower) keep the narrow
        window (0: off). 0.05 (``open-water`` 2.81 -> 2.57 px, ``paper-figures`` 7.11 ->
        7.01, ``haze`` 0.374 -> 0.372, ``overcast`` 0.296 -> 0.297; at 0.06: 2.53, 6.96,
        0.362, 0.298).

    noise_target : float
        Sensor noise (:func:`detector.noise.noise_sigma`, gray levels) above which the
        features are made robust to it: the colour blur and the tensor window raised to
        bring the noise down to this level (:func:`detector.noise.denoise_sigma`), and
        the share of the noise power above it taken off the structure tensor
        (:func:`detector.noise.excess_share`), on the working copy; the blur alone in the
        strip refinement (0: off). 1.7: the noisiest render of the suites reads 1.39, the
        noisiest Lake Garda frame 0.64, so neither changes. Lake Garda with white noise of
        8 levels per channel (``python -m realdata.perturb ... --apply noise:8``, gray
        5.2-5.6): median 5.46 -> 4.21 px; cropped to 4:3 and resized to 512x384 with
        that noise: 2.77 -> 2.16 px, mean 11.2 -> 9.0. The strip refinement takes the
        blur only.
    dark_level : float
        Gray level (0-255) under which the median of the frame's lower half makes it
        underexposed, and to which a gamma lifts it (:mod:`detector.exposure`; 0: off).
        30: ``paper-figures``' four backlit sunsets (Fig. 8, lower halves at 5-8) 105-121
        -> 0.2-0.3 px, that suite's mean 24.6 -> 10.4 px; ``sunset`` mean 0.23 -> 0.16.
        The Lake Garda frames (58-89, 23-35 three stops under) do not change. At 45 the
        lift reaches Fig. 11's evening parks too, three of them 3.8-6.8 -> 8.1-14.7 px.
    horizon_tol, horizon_share, horizon_gap : float
        Step 5d (:mod:`detector.horizon`): the sky's end and ``line-robust``'s line agree
        within ``horizon_tol * H`` on ``horizon_share`` of the columns, and columns more
        than ``horizon_gap * H`` below it take it (share 0: off). 0.01, 0.7, 0.01 (open
        seas 0.75-0.98, the lowest where boats and an island stand on a fifth of the
        horizon; Garda's two open horizons 0.71-0.83, at the horizon already, its others
        <= 0.27; a city river's straight quay under a pale facade 0.79, refused for its
        windows). 0.85 before: with the column-by-column tests of step 5d the lower
        share mends six more open seas of ``open-water`` (0.9-2.4 -> 0.7-1.4 px), and
        costs three open seas of its noisy-sensor renders 0.4 -> 0.6-1.0 px.
    horizon_run : float
        Step 5d where the path is at the horizon in its median column: stretches below
        the line at least this share of the width wide, in whose columns the sky ends on
        the line (no more than ``horizon_tol * H`` above it), take it. 0.03: four open
        seas of ``backlight`` 2.6-7.3 -> 0.3-1.8 px (the suite 4.17 -> 3.98), one of
        ``open-water`` 4.0 -> 0.3 px (1.74 -> 1.66); no frame of any suite or of Lake
        Garda worse.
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
    mirror_2d_evidence: bool = True
    mirror_weight: float = 2.0
    corridor_frac: float = 0.06
    corridor_reach: float = 0.25
    own_axis_cap: bool = True
    chop_mirror_weight: float = 0.5
    refine_radius: float = 3.0
    mirror_reach: float = 5.5
    mirror_reach_residual: float = 0.3
    strip_radius: float = 8.0
    edge_gap: int = 1
    refine_depth: float = 0.1
    flat_mirror_ncc: float = 0.3
    flat_edge_ratio: float = 6.0
    deep_bands: float = 2.0
    deep_agreement: float = 0.8
    deep_anisotropy: float = 0.5
    min_evidence: float = 0.25
    smooth_frac: float = 0.03
    chop_smooth_frac: float = 0.04
    calm_rise_frac: float = 0.05
    land_anisotropy: float = 0.7
    land_darker: float = 3.0
    bare_anisotropy: float = 0.3
    land_window: float = 0.1
    horizon_tol: float = 0.01
    horizon_share: float = 0.7
    horizon_gap: float = 0.01
    horizon_run: float = 0.03
    noise_target: float = 1.7
    dark_level: float = 30.0

    def __post_init__(self) -> None:
        if self.work_width < 32:
            raise ValueError(f"work_width must be >= 32, got {self.work_width}")
        if not 0.0 <= self.corridor_reach < 1.0:
            raise ValueError(f"corridor_reach must be in [0, 1), got {self.corridor_reach}")
        for name in ("seed_frac", "band_frac", "mirror_depth", "corridor_frac", "refine_depth"):
            if not 0.0 < getattr(self, name) < 0.5:
                raise ValueError(f"{name} must be in (0, 0.5), got {getattr(self, name)}")
        if min(self.clip, self.lam, self.jump, self.refine_radius, self.strip_radius) <= 0:
            raise ValueError("clip, lam, jump, refine_radius and strip_radius must be > 0")
        if self.mirror_reach < 0 or not 0.0 <= self.mirror_reach_residual <= 1.0:
            raise ValueError("mirror_reach must be >= 0 and mirror_reach_residual in [0, 1]")
        if not 0.0 <= self.dark_level < 255.0:
            raise ValueError(f"dark_level must be in [0, 255), got {self.dark_level}")
        if self.noise_target < 0:
            raise ValueError(f"noise_target must be >= 0, got {self.noise_target}")
        if self.mirror_xsigma < 0:
            raise ValueError(f"mirror_xsigma must be >= 0, got {self.mirror_xsigma}")
        if not 0.0 <= self.mirror_cols < 0.5:
            raise ValueError(f"mirror_cols must be in [0, 0.5), got {self.mirror_cols}")
        for name in ("smooth_frac", "chop_smooth_frac", "calm_rise_frac"):
            if not 0.0 <= getattr(self, name) < 0.5:
                raise ValueError(f"{name} must be in [0, 0.5), got {getattr(self, name)}")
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
        if not (-1.0 <= self.flat_mirror_ncc <= 1.0 and self.flat_edge_ratio >= 1.0):
            raise ValueError("flat_mirror_ncc must be in [-1, 1] and flat_edge_ratio >= 1")
        if self.chop_mirror_weight < 0:
            raise ValueError(f"chop_mirror_weight must be >= 0, got {self.chop_mirror_weight}")
        if min(self.n_water, self.n_land, self.n_iter) < 1:
            raise ValueError("n_water, n_land and n_iter must be >= 1")
