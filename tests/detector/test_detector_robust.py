"""line-robust and curve-robust: the failure modes of the renders, reproduced in numpy."""

import numpy as np
import pytest

from detector import detect
from detector.robust import RobustParams, evidence_map, interpolated_total, shadow_score
from detector.synthetic import make_reflection_scene, make_scene

SHADOW_PIPELINE = ["wei2018", "line-global", "curve"]


def mae(y, truth):
    return float(np.nanmean(np.abs(y - truth)))


@pytest.mark.parametrize("seed, slope", [(0, 0.0), (1, 0.03), (2, -0.05)])
def test_calm_water_mirror_brighter_than_the_bank(seed, slope):
    # the renders' failure: no darker region below the waterline, so eq. (6) as a veto
    # of the final line rejects the paper's pipeline whatever the optimiser (-strict)
    sc = make_reflection_scene(288, 704, slope=slope, seed=seed)
    for name in SHADOW_PIPELINE:
        wl = detect(sc.image, f"{name}-strict")
        assert not wl.ok and "not darker" in wl.reason
    # in the paper's flow eq. (6) only checks that the image holds shadows (here the dark
    # trunks and crowns pass); eq. (9) is symmetric, so the brighter mirror below does
    # not stop the energy from finding the edge (observed 0.06-0.18 px for the lines)
    for name in SHADOW_PIPELINE:
        wl = detect(sc.image, name)
        assert wl.ok and wl.model["shadow_verified"] >= 1, name
        assert mae(wl.y, sc.waterline) <= (0.5 if name != "curve" else 1.5), name
    # the mirror is the robust methods' evidence
    for name in ("line-robust", "curve-robust"):
        wl = detect(sc.image, name)
        assert wl.ok and mae(wl.y, sc.waterline) <= 0.5, name
        assert wl.model["shadow_score"] == 0.0  # verification is reported, not a veto


def test_hazy_reflection_is_found_by_the_band_contrast():
    # a weak mirror (gain 0.15) under a strong water body: the contrast cue carries it
    sc = make_reflection_scene(200, 400, gain=0.15, body_rgb=(40, 48, 46), seed=4)
    wl = detect(sc.image, "line-robust")
    assert wl.ok and mae(wl.y, sc.waterline) <= 1.0
    off = detect(sc.image, "line-robust", contrast_weight=0.0, min_evidence=0.0)
    assert mae(off.y, sc.waterline) > mae(wl.y, sc.waterline)


def test_cast_shadow_band_picks_its_upper_edge():
    # paper-style scene: both edges of the shadow band are strong; the soft eq. (6)
    # score ranks the upper one (verified shadow below) first
    errs = []
    for seed in range(4):
        rng = np.random.default_rng(seed)
        sc = make_scene(
            288,
            704,
            slope=rng.uniform(-0.08, 0.08),
            waterline_row=rng.uniform(110, 200),
            shadow_length=rng.uniform(20, 60),
            noise_sigma=rng.uniform(2, 8),
            seed=seed,
        )
        wl = detect(sc.image, "line-robust")
        assert wl.ok and wl.model["shadow_score"] == 1.0
        errs.append(mae(wl.y, sc.waterline))
    assert max(errs) <= 1.0


def test_curve_robust_follows_a_bend_the_line_cannot():
    sc = make_scene(288, 704, curve_amplitude=12.0, shadow_length=None, noise_sigma=3, seed=5)
    line = detect(sc.image, "line-robust")
    curve = detect(sc.image, "curve-robust")
    assert curve.ok and mae(curve.y, sc.waterline) <= 1.5
    assert mae(line.y, sc.waterline) > 3.0 * mae(curve.y, sc.waterline)


def test_striped_water_alone_has_no_waterline():
    # wind ripples: horizontal stripes are symmetric about every crest and give a
    # strong 4-row contrast; the horizontal high-pass and the 12-row band reject them
    img = make_scene(288, 704, waterline_row=-10, sky_fraction=0, shadow_length=0, seed=3)
    for name in ("line-robust", "curve-robust"):
        wl = detect(img.image, name)
        assert not wl.ok and "no waterline evidence" in wl.reason
        assert wl.model["line_evidence"] < 0.2


def test_sky_constrains_the_boundary_and_sky_only_frames_stop():
    sc = make_reflection_scene(160, 320, waterline_row=100, bank_height=40, seed=6)
    ev = evidence_map(sc.image, RobustParams())
    assert (ev.score[:50] == -2.0).all()  # above the skyline (~60): forbidden
    nosky = evidence_map(sc.image, RobustParams(remove_sky=False))
    assert (nosky.score > -2.0).all()
    sky = np.full((40, 64, 3), (200, 220, 240), np.uint8)
    wl = detect(sky, "line-robust")
    assert not wl.ok and "sky fills the frame" in wl.reason


def test_interpolated_total_and_soft_shadow_score():
    score = np.zeros((11, 3))
    score[5] = 1.0
    score[4] = score[6] = 0.5  # a parabola through (4, .5), (5, 1), (6, .5)
    y = np.array([[5.0, 5.0, 5.0], [5.5, 5.5, 5.5]])
    # Catmull-Rom through (4, .5), (5, 1), (6, .5), (7, 0): 0.8125 at 5.5
    assert interpolated_total(score, y) == pytest.approx([3.0, 3 * 0.8125])
    ys = np.linspace(4.0, 6.0, 81)[:, None] * np.ones((1, 3))
    tot = interpolated_total(score, ys)
    assert np.abs(np.diff(tot)).max() < 0.1  # continuous between rows
    # the end rows are repeated, not extrapolated: with the two bottom rows forbidden
    # (-2), a cubic extrapolated from rows 7..10 would give +2 at the bottom row
    low = np.zeros((11, 3))
    low[9:] = -2.0
    assert interpolated_total(low, np.full((1, 3), 10.0)) == pytest.approx([-6.0])
    assert interpolated_total(low, np.full((1, 3), 0.0)) == pytest.approx([0.0])
    p = RobustParams()
    img = np.zeros((40, 20, 3), np.uint8)
    shadow = np.array([30.0, 40.0, 50.0])
    img[:20] = np.rint(np.array(p.alpha) * shadow + np.array(p.beta))  # eq. (1): T = a t + b
    img[20:] = shadow
    dom = np.ones((40, 20), bool)
    s, ratio = shadow_score(img, dom, np.full(20, 20.0), p)
    assert s == 1.0 and ratio == pytest.approx([1.0, 1.0, 1.0], abs=0.02)
    dark = np.array([10.0, 12.0, 15.0])
    img[20:] = dark
    img[:20] = np.rint(dark + 6.0 * ((np.array(p.alpha) - 1) * dark + np.array(p.beta)))
    s6, _ = shadow_score(img, dom, np.full(20, 20.0), p)  # d = 6 R: 1.5 x above eps2 = 4
    assert s6 == pytest.approx(4.0 / 6.0, abs=0.02)
    assert shadow_score(img[::-1].copy(), dom, np.full(20, 20.0), p)[0] == 0.0


def test_bad_parameters_are_rejected():
    img = np.zeros((16, 16, 3), np.uint8)
    with pytest.raises(ValueError, match="eps1 < eps2"):
        detect(img, "line-robust", eps1=2.0, eps2=1.0)
    with pytest.raises(ValueError, match="corridor"):
        detect(img, "curve-robust", corridor=-1)
    with pytest.raises(ValueError, match="must be >= 1"):
        detect(img, "line-robust", block=0)


def test_soft_shadow_score_breaks_the_tie_between_the_edges_of_a_shadow_band():
    # lit bank, a 30-row cast shadow, water of the bank's colour: both edges are the same
    # step; only eq. (6) tells that the shadow lies *below* the waterline (row 70)
    rows = {0.25: [], 0.0: []}
    for seed in range(6):
        rng = np.random.default_rng(seed)
        img = np.zeros((160, 320, 3))
        img[:] = (90, 130, 60)
        img[70:100] = (30, 42, 32)
        img = np.clip(np.rint(img + 3 * rng.standard_normal(img.shape)), 0, 255)
        for weight in rows:
            wl = detect(img.astype(np.uint8), "line-robust", shadow_weight=weight)
            rows[weight].append(float(np.nanmedian(wl.y)))
    assert np.allclose(rows[0.25], 70.0, atol=0.5)
    assert any(abs(r - 100.0) < 0.5 for r in rows[0.0])  # without it: either edge
