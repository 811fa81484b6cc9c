"""``water-edge``: its DP, band evidence, mixtures, mirror test, and detections."""

import itertools

import cv2
import numpy as np
import pytest

from detector import detect, mirror
from detector.curve import viterbi_truncated_l1
from detector.hypotheses import drop_to_water, lift_deep_stretch
from detector.mirror import (
    calm_water_test,
    mirror_line,
    mirror_ncc,
    mirror_ncc_on,
    strongest_line,
)
from detector.synthetic import make_reflection_scene, make_scene
from detector.water_edge import WaterEdgeParams, band_evidence, rises_removed, running_median
from detector.water_model import fit_mixture, mixture_loglik, pixel_features, water_log_ratio


def brute_force_path_cost(cost, lam, jump):
    """Exact optimum by enumerating every path (tiny problems only)."""
    k, n = cost.shape
    best = np.inf
    for path in itertools.product(range(k), repeat=n):
        p = np.array(path)
        c = cost[p, np.arange(n)].sum() + np.minimum(lam * np.abs(np.diff(p)), jump).sum()
        best = min(best, c)
    return best


@pytest.mark.parametrize("seed", range(6))
def test_truncated_l1_viterbi_is_optimal(seed):
    rng = np.random.default_rng(seed)
    cost = rng.normal(size=(5, 5))
    lam, jump = rng.uniform(0.05, 1.0), rng.uniform(0.2, 2.0)
    path = viterbi_truncated_l1(cost, lam, jump)
    got = cost[path, np.arange(5)].sum() + np.minimum(lam * np.abs(np.diff(path)), jump).sum()
    assert got == pytest.approx(brute_force_path_cost(cost, lam, jump), abs=1e-12)


@pytest.mark.parametrize("seed", range(4))
def test_truncated_l1_viterbi_is_optimal_among_ties(seed):
    # integer costs and steps: many paths tie, and the vectorised way back must still
    # pick predecessors the forward totals agree with
    rng = np.random.default_rng(100 + seed)
    cost = rng.integers(0, 3, size=(5, 6)).astype(float)
    path = viterbi_truncated_l1(cost, 1.0, 2.0)
    got = cost[path, np.arange(6)].sum() + np.minimum(np.abs(np.diff(path)), 2.0).sum()
    assert got == brute_force_path_cost(cost, 1.0, 2.0)


def test_truncated_l1_pays_a_jump_for_a_hull():
    # a deep notch (a hull's bottom, 8 rows down over 3 columns): L1 alone would not
    # follow it at lam = 1, the truncated cost lets it step for the price of two jumps
    cost = np.zeros((12, 9))
    cost[:, :] = 1.0
    cost[2, [0, 1, 2, 6, 7, 8]] = -1.0
    cost[10, 3:6] = -1.0
    path = viterbi_truncated_l1(cost, lam=1.0, jump=2.0)
    assert path.tolist() == [2, 2, 2, 10, 10, 10, 2, 2, 2]
    assert viterbi_truncated_l1(cost, lam=1.0, jump=20.0).tolist() == [2] * 9


def test_band_evidence_peaks_at_the_boundary():
    ratio = np.vstack([np.full((10, 3), -2.0), np.full((10, 3), 2.0)])
    ev = band_evidence(ratio, 4)
    assert ev.shape == (21, 3)
    assert np.all(np.argmax(ev, axis=0) == 10) and ev[10, 0] == pytest.approx(16.0)
    with pytest.raises(ValueError, match="band >= 1"):
        band_evidence(ratio, 0)


def test_mixture_is_deterministic_and_separates_clusters():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.normal(0, 1, (300, 3)), rng.normal(12, 1, (300, 3))])
    a, b = fit_mixture(x, 2), fit_mixture(x.copy(), 2)
    assert np.array_equal(a.means, b.means) and np.array_equal(a.whiten, b.whiten)
    assert sorted(np.round(a.means[:, 0]).tolist()) == [0.0, 12.0]
    # a point between the clusters is far less likely than one in either
    ll = mixture_loglik(np.array([[0.0] * 3, [6.0] * 3, [12.0] * 3]), a)
    assert ll[1] < ll[0] - 10 and ll[1] < ll[2] - 10
    with pytest.raises(ValueError, match="N >= 2"):
        fit_mixture(x[:1], 2)


def test_mixture_loglik_matches_the_gaussian_density_term_by_term():
    # the quadratic-monomial evaluation against log sum_k w_k N(x | mu_k, C_k) written
    # out from the definition, on features of the module's range (L* ~50, 5-D)
    rng = np.random.default_rng(3)
    x = rng.normal(0, 1, (500, 5)) * [20, 10, 10, 8, 6] + [50, 0, 10, 20, 0]
    mix = fit_mixture(x, 3)
    dens = np.zeros(x.shape[0])
    for w, mean, white in zip(mix.weights, mix.means, mix.whiten):
        cov = np.linalg.inv(white.T @ white)
        d = x - mean
        maha = np.einsum("ni,ij,nj->n", d, np.linalg.inv(cov), d)
        norm = np.sqrt((2 * np.pi) ** 5 * np.linalg.det(cov))
        dens += w * np.exp(-0.5 * maha) / norm
    assert np.allclose(mixture_loglik(x, mix), np.log(dens), rtol=0, atol=1e-9)
    assert mix.weights.sum() == pytest.approx(1.0)


def test_water_log_ratio_signs():
    feats = np.zeros((40, 30, 5), np.float32)
    feats[:20, :, 0] = 20.0  # "land": dark
    feats[20:, :, 0] = 70.0  # "water": bright
    feats += np.random.default_rng(1).normal(0, 1, feats.shape).astype(np.float32)
    rows = np.arange(40)[:, None] * np.ones((1, 30))
    ratio = water_log_ratio(feats, rows >= 32, rows < 8)
    # a typical water pixel beats the 5 % outlier floor by ~(chi2_5(0.95) - chi2_5(0.5)) / 2
    # = 3.4 nats; land is clipped at -6
    assert np.median(ratio[20:]) > 1 and np.median(ratio[:20]) == -6.0


def test_mirror_line_finds_a_reflection_axis():
    sc = make_reflection_scene(120, 240, waterline_row=60.0, bank_height=40.0, seed=2)
    luma = sc.image.mean(axis=2)
    a, b, agreement, strength = mirror_line(mirror_ncc(luma, 30, 0.5))
    assert agreement > 0.8 and strength > 0.8
    assert abs(a) < 0.01 and b == pytest.approx(60.0, abs=1.0)


def test_mirror_ncc_windows_and_one_row_per_column():
    # the 2-D window pools the sums of 11 columns: equal to the NCC of the stacked columns;
    # the per-column version at a level boundary is the full map's row
    rng = np.random.default_rng(3)
    luma = cv2.GaussianBlur(rng.normal(0, 10, (60, 40)).astype(np.float32), (0, 0), 1.5)
    full = mirror_ncc(luma, 12, 0.05, 11)
    above = luma[30 - 12 : 30][::-1, 15:26].T.ravel().astype(np.float64)
    below = luma[30 : 30 + 12, 15:26].T.ravel().astype(np.float64)
    cov = np.mean(above * below) - above.mean() * below.mean()
    ref = cov / np.sqrt((above.var() + 0.05) * (below.var() + 0.05))
    assert full[30, 20] == pytest.approx(ref, abs=1e-9)
    # boundaries whose windows reach past the frame (edge rows repeated) agree too
    for row in (0, 3, 30, 55, 60):
        on = mirror_ncc_on(luma, np.full(40, row), 12, 0.05, 11)
        assert np.allclose(on, full[row], atol=1e-12)
    assert np.array_equal(mirror_ncc(luma, 12, 0.5), mirror_ncc(luma, 12, 0.5, 1))


# straight, tilted and curved lit shores, and calm mirrors, at three image widths:
# every window of the method scales with the image, so its error (in image pixels)
# stays small at every size. Bounds: measured 0.05-0.32 px; 1 px is a third of the
# working pixel at 1920 px.
@pytest.mark.parametrize("width", [384, 704, 1920])
def test_detects_lit_shores_and_mirrors_at_any_size(width):
    height = int(width * 0.41)
    lit = make_scene(height, width, seed=3, shadow_length=0)
    mirror = make_reflection_scene(height, width, seed=3, bank_height=0.3 * height)
    for scene, calm in ((lit, False), (mirror, True)):
        wl = detect(scene.image, "water-edge")
        assert wl.ok and wl.model["calm"] is calm
        assert np.mean(np.abs(wl.y - scene.waterline)) < 1.0


def open_water_with_bands(seed: int, height=288, width=704, horizon=100, axis=190):
    """Sky over open water whose rows of lightness are symmetric about ``axis``, inside it.

    The bands (a cosine of 28 rows under a Gaussian envelope of 45 rows, 14 L levels) are
    constant along each row, as long swell and the sky's reflection seen from a low
    camera make them; wind waves (noise blurred 10 x 1 pixels) and sensor noise on top.
    """
    rng = np.random.default_rng(seed)
    y = np.arange(height)[:, None] + 0.5
    sky = np.array([175.0, 190.0, 205.0]) - 0.25 * y[..., None] + np.zeros((1, width, 3))
    bands = 14.0 * np.cos(2 * np.pi * (y - axis) / 28.0) * np.exp(-(((y - axis) / 45.0) ** 2))
    noise = rng.normal(0, 1, (height, width)).astype(np.float32)
    waves = cv2.GaussianBlur(noise, (0, 0), sigmaX=10, sigmaY=1.0)
    waves *= 5.0 / waves.std()
    water = np.array([55.0, 70.0, 80.0]) + (bands + waves)[..., None]
    img = np.where((y < horizon)[..., None], sky, water) + rng.normal(0, 1.5, (height, width, 3))
    return np.clip(img, 0, 255).astype(np.uint8)


@pytest.mark.parametrize("seed", range(3))
def test_symmetric_bands_in_open_water_are_no_mirror(seed):
    # every column's profile is symmetric about row 190, 90 rows below the horizon: the
    # per-column test agrees on that line (0.90-0.94 of the columns, median NCC 0.72);
    # alone (the previous method, xsigma = cols = 0) it keeps the path in the water, 27 px
    # off. A mirror repeats what varies along the row too: along that line the 2-D NCC of
    # the row-varying part is ~0 (measured < 0.01), so the chop models find the horizon
    # (measured 0.85-0.91 px)
    img = open_water_with_bands(seed)
    wl = detect(img, "water-edge")
    assert wl.ok and not wl.model["calm"] and wl.model["mirror_agreement"] > 0.8
    assert wl.model["mirror_row_ncc"] < 0.1 and wl.model["mirror_ncc_2d"] < 0.2
    assert np.mean(np.abs(wl.y - 100.0)) < 2.0
    old = detect(img, "water-edge", mirror_xsigma=0.0, mirror_cols=0.0)
    assert old.model["calm"] and np.mean(np.abs(old.y - 100.0)) > 20.0


@pytest.mark.parametrize("slope", [0.06, -0.06])
def test_a_tilted_mirror_stays_calm(slope):
    # a 42-row tilt across the frame: the 2-D window (0.03 W) and the row high-pass lower
    # the median NCC on the line from 0.96 to 0.76, still calm; error measured 0.10-0.11 px
    sc = make_reflection_scene(288, 704, slope=slope, seed=5, bank_height=0.3 * 288)
    wl = detect(sc.image, "water-edge")
    assert wl.ok and wl.model["calm"] and wl.model["mirror_agreement"] > 0.8
    assert np.mean(np.abs(wl.y - sc.waterline)) < 0.5


def test_a_dark_calm_bank_stays_calm(monkeypatch):
    # a sunset: a near-black bank (L* 2-4) mirrored under a bright sky. Its row-varying
    # part is faint, so the check along the line uses a tenth of the NCC's variance
    # floor (measured 0.57; with the full floor 0.13, under the 0.3 needed: chop, 113 px).
    # The dark-frame lift (lower half at gray 9, lifted to 30) makes the full floor enough
    # too, so the floor is checked with the lift off
    sc = make_reflection_scene(
        288,
        704,
        seed=5,
        bank_height=0.4 * 288,
        bank_rgb=(6, 8, 5),
        sky_rgb=(240, 190, 120),
        body_rgb=(4, 4, 4),
    )
    wl = detect(sc.image, "water-edge")
    assert wl.ok and wl.model["calm"] and wl.model["mirror_row_ncc"] > 0.45
    assert np.mean(np.abs(wl.y - sc.waterline)) < 0.5
    monkeypatch.setattr(mirror, "MIRROR_FLOOR_LINE", mirror.MIRROR_FLOOR)
    assert not detect(sc.image, "water-edge", dark_level=0.0).model["calm"]
    assert detect(sc.image, "water-edge").model["calm"]


def test_strongest_line_takes_the_axis_most_columns_share():
    # two axes, rows 20 and 31, each the peak of half the columns (alternating): no line
    # through the peaks holds half of them, but along row 31 every column scores 0.8
    ncc = np.zeros((41, 60))
    ncc[31, :] = 0.8
    ncc[20, ::2] = 0.9
    ncc[31, 1::2] = 0.95
    assert mirror_line(ncc)[2] < 0.6
    a, b, strength = strongest_line(ncc, 10, 35, 1)
    assert a == 0.0 and b == 31.0 and strength == pytest.approx(0.875)
    # a tilted axis: rows 10 to 30 across the width, found on a grid of 2 rows
    tilted = np.zeros((41, 60))
    tilted[np.round(10 + 20 * (np.arange(60) + 0.5) / 60).astype(int), np.arange(60)] = 1.0
    a, b, strength = strongest_line(tilted, 0, 40, 2)
    assert (a * 60, b, strength) == (pytest.approx(20.0), 10.0, 1.0)
    with pytest.raises(ValueError, match="lo <= hi"):
        strongest_line(ncc, 30, 20)


def calm_marina(seed: int, height=288, width=704, quay=150.0, boat_axis=168.0):
    """A calm harbour: a facade of uneven floors behind a quay, two white boats moored
    in front with their own, lower, reflection axis over 58 % of the width; the water
    mirrors everything with a gain of 0.6 plus the water body's light. Returns the RGB
    image and the truth: the quay line, and the boats' axis where they are."""
    rng = np.random.default_rng(seed)
    y = np.arange(height)[:, None] + 0.5
    x = np.arange(width)[None, :] + 0.5
    tops = np.cumsum(rng.uniform(18.0, 32.0, 8))  # floor heights over the quay
    shift = rng.uniform(0.0, 40.0, 8)  # windows not above one another

    def facade(above):
        k = np.minimum(np.searchsorted(tops, above), 7)
        base = np.where(k > 0, tops[np.maximum(k - 1, 0)], 0.0)
        u = above - base
        rad = np.where(u < 7.0, 200.0, 150.0)
        windows = (((x + shift[k]) % 40.0) < 18.0) & (u > 10.0) & (u < 0.75 * (tops[k] - base))
        return np.where(above < 130.0, np.where(windows, 60.0, rad), 225.0)

    img = np.where(quay - y >= 0, facade(quay - y), 0.6 * facade(y - quay) + 20.0)
    boats = ((x[0] > 40) & (x[0] < 260)) | ((x[0] > 330) & (x[0] < 520))
    hull = boat_axis - y
    img = np.where((hull >= 0) & (hull < 22.0) & boats, 235.0, img)
    img = np.where((hull < 0) & (hull > -22.0) & boats, 0.6 * 235.0 + 20.0, img)
    truth = np.where(boats, boat_axis, quay)
    img = img[..., None] * np.array([1.0, 0.97, 0.92]) + rng.normal(0, 2.0, (height, width, 3))
    return np.clip(np.rint(img), 0, 255).astype(np.uint8), truth


def test_a_calm_marina_with_scattered_mirror_peaks_is_calm():
    # the boats' axis and the quay's split the columns' NCC peaks: neither the per-column
    # test (agreement 0.08) nor the 2-D one (0.08) finds a line through them, and the chop
    # models take the boats' tops (13.1 px). Along the best straight line the median 2-D
    # NCC is 0.50 (Lake Garda's chop frames: at most 0.34): calm, 3.3 px (the white hulls
    # have no structure to mirror, so their own line comes from the colour step alone)
    img, truth = calm_marina(0)
    wl = detect(img, "water-edge")
    assert wl.ok and wl.model["calm"] and wl.model["mirror_line_ncc"] > 0.45
    assert max(wl.model["mirror_agreement"], wl.model["mirror_agreement_2d"]) < 0.2
    assert np.mean(np.abs(wl.y - truth)) < 4.0
    off = detect(img, "water-edge", mirror_min_line_ncc=2.0)
    assert not off.model["calm"] and np.mean(np.abs(off.y - truth)) > 10.0


def deep_stretch_case(between_anisotropy: float):
    """A chop path (60 working rows) at row 20, but 40 rows deeper over columns 0-29;
    features: anisotropy 10 dB (the water's streaks) everywhere except the rows the
    lift would give back, which get ``between_anisotropy``."""
    feats = np.zeros((60, 100, 5), np.float32)
    feats[..., 4] = 10.0
    feats[21:40, :30, 4] = between_anisotropy
    path = np.full(100, 20, np.intp)
    path[:30] = 40
    return feats, path


@pytest.mark.parametrize(
    "between, other_rest, lifted",
    [
        (9.0, 20, 30),  # streaked like the water below: taken back
        (1.0, 20, 0),  # a bank or facade (no streaks): kept
        (9.0, 35, 0),  # the second hypothesis moved the rest of the line: not trusted
    ],
)
def test_a_stretch_locked_deep_in_the_water_is_taken_back(between, other_rest, lifted):
    # band = round(0.06 * 60) = 4 rows: the path's median is row 20, so columns 0-29 (20
    # rows deeper, > 2 bands) are re-examined. The second hypothesis (land seeds from the
    # top band only) is given here: the true row 18 on the deep stretch, `other_rest`
    # elsewhere. A lift stops one band above the median (row 16), here at row 18
    feats, path = deep_stretch_case(between)
    other = np.full(100, other_rest, np.intp)
    other[:30] = 18
    calls = []

    def second(**options):
        calls.append(options)
        return other, 1.0, None

    out, n = lift_deep_stretch(feats, path, WaterEdgeParams(), second)
    # a refused lift tries the second kind of hypothesis (water seeds above the stretch)
    assert calls[0] == {"top_land": True} and len(calls) == (1 if lifted else 2)
    if not lifted:
        assert calls[1]["over"] is path
        assert np.array_equal(calls[1]["over_cols"], np.arange(100) < 30)
    assert n == lifted
    expected = np.where(np.arange(100) < 30, 18, 20) if lifted else path
    assert np.array_equal(out, expected)
    off = lift_deep_stretch(feats, path, WaterEdgeParams(deep_bands=0), second)
    assert off[1] == 0 and np.array_equal(off[0], path)


@pytest.mark.parametrize("between_l, lifted", [(0.0, 30), (-10.0, 0)])
def test_a_deep_stretch_is_taken_back_by_water_seeds_above_it(between_l, lifted):
    # the re-fits with land seeds from the top band alone stay in the chop (they give
    # the same path back); with the rows just above the stretch taught as water the path
    # reaches row 18. Those rows are streaked like the water below; taken back unless
    # they are darker than it (a hull's lower strip, which such seeds make water too)
    feats, path = deep_stretch_case(9.0)
    feats[21:40, :30, 0] = between_l
    lifted_path = path.copy()
    lifted_path[:30] = 18

    def second(**options):
        return (path if "top_land" in options else lifted_path), 1.0, None

    out, n = lift_deep_stretch(feats, path, WaterEdgeParams(), second)
    assert n == lifted
    assert np.array_equal(out, lifted_path if lifted else path)


def land_under_path_case(wall_cols: slice, wall_l: float, wall_anisotropy: float):
    """A chop path (60 working rows) at row 15 on top of a wall (rows 15-29, columns
    ``wall_cols``) that the models took for water; water (L* 40, anisotropy 10 dB) below
    and in the other columns, from row 15 down."""
    feats = np.zeros((60, 100, 5), np.float32)
    feats[15:, :, 0] = 40.0
    feats[15:, :, 4] = 10.0
    feats[15:30, wall_cols, 0] = wall_l
    feats[15:30, wall_cols, 4] = wall_anisotropy
    return feats, np.full(100, 15, np.intp)


@pytest.mark.parametrize(
    "wall_l, wall_anisotropy, dropped",
    [
        (10.0, 1.0, True),  # dark and without streaks: a wall, bank or hull
        (60.0, 5.0, False),  # brighter, half as streaked: far water at a grazing angle
        (60.0, 1.0, True),  # brighter but without streaks: a sunlit crown or wall
        (10.0, 10.0, False),  # dark but streaked: far water mirroring a dark bank
    ],
)
def test_a_path_on_top_of_land_drops_to_the_water(wall_l, wall_anisotropy, dropped):
    # the second hypothesis (land seeds under the path) is given: row 30, the wall's foot
    feats, path = land_under_path_case(slice(None), wall_l, wall_anisotropy)
    other = np.full(100, 30, np.intp)
    calls = []

    def second(**options):
        calls.append(options)
        return other, 1.0, None

    out, n = drop_to_water(feats, path, WaterEdgeParams(), second)
    # the cheap test on the two bands under the path already tells far water (bright, or
    # streaked) from land: no second hypothesis is run for it
    assert len(calls) == (1 if dropped else 0)
    assert all(c.keys() == {"under"} and c["under"] is path for c in calls)
    assert n == (100 if dropped else 0)
    assert np.array_equal(out, other if dropped else path)
    off = drop_to_water(feats, path, WaterEdgeParams(land_anisotropy=0), second)
    assert off[1] == 0 and np.array_equal(off[0], path)


def test_a_path_drops_only_where_the_land_is():
    # the wall spans columns 0-49; elsewhere the first path was right and the second runs
    # 15 rows into the water. The local test pools 11 columns (0.1 W, odd), so the
    # decision switches within half a window (5 columns) of the wall's end
    feats, path = land_under_path_case(slice(0, 50), 10.0, 1.0)
    other = np.full(100, 30, np.intp)
    out, n = drop_to_water(feats, path, WaterEdgeParams(), lambda **k: (other, 1.0, None))
    assert np.all(out[:45] == 30) and np.all(out[56:] == 15)
    assert 45 <= n <= 55


def test_a_stretch_on_top_of_a_sunlit_crown_drops_alone():
    # columns 80-99: the path runs along a crown's top (row 3), 12 rows above the rest
    # (median 15, band 4: more than 2 bands). The crown is brighter than the water but
    # bare of streaks. Over the whole path the two bands under it are mostly water, so
    # only the stretch is examined, with land seeds under the path there alone
    feats, path = land_under_path_case(slice(80, 100), 45.0, 0.5)
    feats[3:15, 80:, 0], feats[3:15, 80:, 4] = 45.0, 0.5
    path[80:] = 3
    other = np.where(np.arange(100) < 80, 27, 15)
    calls = []

    def second(**options):
        calls.append(options)
        return other, 1.0, None

    out, n = drop_to_water(feats, path, WaterEdgeParams(), second)
    assert len(calls) == 1 and np.array_equal(calls[0]["under_cols"], np.arange(100) >= 80)
    assert n == 20 and np.all(out == 15)
    # with bare rows not taken for land (bare_anisotropy 0), a crown brighter than the
    # water stays: it might be far water at a grazing angle
    kept = drop_to_water(feats, path, WaterEdgeParams(bare_anisotropy=0.0), second)
    assert kept[1] == 0 and np.array_equal(kept[0], path)


def test_follows_a_hull_down_to_the_water():
    sc = make_scene(288, 704, seed=4, shadow_length=0)
    img = sc.image.copy()
    truth = sc.waterline.copy()
    cols = slice(300, 420)
    bottom = int(round(sc.waterline[360])) + 30  # a hull reaching 30 rows into the water
    img[int(sc.waterline[360]) - 20 : bottom, cols] = (235, 235, 230)
    truth[cols] = bottom
    wl = detect(img, "water-edge")
    err = np.abs(wl.y - truth)
    assert np.median(err[cols]) < 1.0 and np.median(err) < 1.0
    # a straight line cannot: line-robust stays at the shore under the hull
    assert np.median(np.abs(detect(img, "line-robust").y[cols] - truth[cols])) > 20


def test_water_alone_is_no_waterline():
    only_water = make_scene(96, 160, waterline_row=-10, sky_fraction=0, shadow_length=0, seed=2)
    wl = detect(only_water.image, "water-edge")
    assert not wl.ok and "evidence" in wl.reason


def test_params_are_checked():
    with pytest.raises(ValueError, match="band_frac must be in"):
        WaterEdgeParams(band_frac=0.7)
    with pytest.raises(ValueError, match="work_width"):
        WaterEdgeParams(work_width=8)
    with pytest.raises(ValueError, match="chop_mirror_weight"):
        WaterEdgeParams(chop_mirror_weight=-0.5)
    with pytest.raises(ValueError, match="flat_edge_ratio >= 1"):
        WaterEdgeParams(flat_edge_ratio=0.5)
    with pytest.raises(ValueError, match="corridor_reach"):
        WaterEdgeParams(corridor_reach=1.5)
    with pytest.raises(ValueError, match="smooth_frac"):
        WaterEdgeParams(smooth_frac=0.5)
    with pytest.raises(ValueError, match="chop_smooth_frac"):
        WaterEdgeParams(chop_smooth_frac=-0.1)
    with pytest.raises(ValueError, match="mirror_xsigma"):
        WaterEdgeParams(mirror_xsigma=-0.1)
    with pytest.raises(ValueError, match="mirror_cols"):
        WaterEdgeParams(mirror_cols=0.5)
    with pytest.raises(ValueError, match="land_window"):
        WaterEdgeParams(land_window=0.0)
    with pytest.raises(ValueError, match="land_anisotropy, land_darker and bare_anisotropy"):
        WaterEdgeParams(land_darker=-1.0)


def test_running_median_removes_spikes_and_keeps_steps():
    # a 704-column line with a 9-column spike up (a far shore seen through haze), a
    # 9-column dip and a step of 30 rows (a hull's side): the 21-column median (0.03 W)
    # removes both excursions, narrower than half its window, and leaves the step sharp
    y = np.full(704, 150.0)
    y[100:109] = 120.0
    y[300:309] = 170.0
    y[500:] = 180.0
    out = running_median(y, 0.03)
    assert np.all(out[:500] == 150.0) and np.all(out[500:] == 180.0)
    # a wider excursion (a buoy 40 columns wide) is kept
    y[200:240] = 165.0
    assert np.all(running_median(y, 0.03)[205:235] == 165.0)
    assert np.array_equal(running_median(y, 0.0), y)
    with pytest.raises(ValueError, match=r"\(W,\)"):
        running_median(np.zeros((2, 3)), 0.03)


def test_calm_rises_go_with_the_wider_window_and_dips_stay():
    # 704 columns: a 14-column rise (the path up a hull's end) and a 14-column dip (a
    # small hull nearer than the bank). The 21-column median (0.03 W) keeps both; with
    # the 35-column window for rises (0.05 W) the rise goes, the dip stays, and a step
    # (a hull's side) stays sharp
    y = np.full(704, 150.0)
    y[100:114] = 130.0
    y[300:314] = 165.0
    y[500:] = 180.0
    assert np.all(running_median(y, 0.03)[100:114] == 130.0)
    out = rises_removed(y, 0.03, 0.05)
    assert np.all(out[:300] == 150.0) and np.all(out[300:314] == 165.0)
    assert np.all(out[314:500] == 150.0) and np.all(out[500:] == 180.0)
    assert np.array_equal(rises_removed(y, 0.03, 0.0), running_median(y, 0.03))


def rows_banded_water(seed: int, amp: float = 40.0):
    """A calm bank (:func:`make_reflection_scene`) whose water carries a row-uniform
    profile of its own (bands of ~4 rows, ``amp`` gray levels rms): the column profiles
    below the waterline no longer mirror those above, the row-varying part still does."""
    sc = make_reflection_scene(288, 704, seed=seed)
    rng = np.random.default_rng(seed)
    y = np.arange(288)[:, None] + 0.5
    profile = cv2.GaussianBlur(rng.normal(0, 1, (288, 1)), (1, 0), sigmaX=0.01, sigmaY=1.5)
    profile /= profile.std()
    depth = np.clip((y - sc.waterline[None, :]).astype(int), 0, 287)
    bands = np.where(y > sc.waterline[None, :], amp * profile[depth, 0], 0.0)
    return np.clip(sc.image + bands[..., None], 0, 255).astype(np.uint8), sc.waterline


def test_water_calm_by_the_2d_test_keeps_its_ncc_in_the_evidence():
    # the bands put the per-column test's line elsewhere (its 2-D check: NCC 0.00, not
    # calm by (a)); the 2-D test finds the waterline (agreement 1.0, median NCC 0.81),
    # where the per-column NCC is only 0.57. The evidence's mirror term is the larger of
    # the two, so along the line it holds the 2-D test's median; the plain scene, calm by
    # test (a), keeps the per-column NCC (0.98) either way
    img, truth = rows_banded_water(3)
    plain = make_reflection_scene(288, 704, seed=3).image
    medians = {}
    for name, image in (("banded", img), ("plain", plain)):
        feats, scale = pixel_features(image, 320)
        for on in (True, False):
            p = WaterEdgeParams(mirror_2d_evidence=on)
            ncc, line, calm, model, _, _ = calm_water_test(feats[..., 0], p)
            assert calm
            cols = np.arange(ncc.shape[1])
            truth_work = np.interp((cols + 0.5) / scale, np.arange(704) + 0.5, truth) * scale
            assert np.median(np.abs(line - truth_work)) < 1.0
            medians[name, on] = float(np.median(ncc[np.round(line).astype(int), cols]))
            medians[name, "model"] = model
    assert medians["banded", "model"]["mirror_row_ncc"] < 0.3  # not calm by test (a)
    assert medians["banded", True] == pytest.approx(
        medians["banded", "model"]["mirror_ncc_2d"], abs=1e-6
    )
    assert medians["banded", False] < medians["banded", True] - 0.15
    assert medians["plain", True] == medians["plain", False] > 0.95


def calm_bank_with_a_flat_hull(seed: int, drop: float = 8.0):
    """A calm mirrored bank with a uniform red hull moored in front (columns 300-419):
    40 rows of hull over 40 rows of its reflection (gain 0.7 plus the water's light),
    meeting ``drop`` rows below the bank's waterline; both taller than the mirror
    refinement's 29-row window. Returns the image, the truth and the hull's columns."""
    sc = make_reflection_scene(288, 704, seed=seed)
    img = sc.image.astype(float)
    hull = (np.arange(704) >= 300) & (np.arange(704) < 420)
    truth = np.where(hull, sc.waterline + drop, sc.waterline)
    y = np.arange(288)[:, None] + 0.5
    above = hull & (y < truth) & (y >= truth - 40)
    below = hull & (y >= truth) & (y < truth + 40)
    red = np.array([200.0, 60.0, 50.0])
    img[above] = red
    img[below] = 0.7 * red + np.array([24.0, 30.0, 30.0])
    img += np.random.default_rng(seed).normal(0, 2.0, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8), truth, hull


@pytest.mark.parametrize("seed", [0, 1])
def test_a_flat_hull_on_calm_water_takes_its_colour_step(seed):
    # nothing in the hull or its reflection for the mirror NCC to match (median NCC
    # there ~0): the best axis is noise, 2.4-5.0 px off (measured, drops of 6-10 rows);
    # the colour step where hull and reflection meet is exact to 0.4 px. The mirrored
    # bank keeps its mirror axis (0.1 px either way)
    img, truth, hull = calm_bank_with_a_flat_hull(seed)
    on = detect(img, "water-edge")
    off = detect(img, "water-edge", flat_mirror_ncc=-1.0)
    assert on.model["calm"] and off.model["calm"]
    err_on, err_off = np.abs(on.y - truth), np.abs(off.y - truth)
    assert np.median(err_on[hull]) < 0.8 < 2.0 < np.median(err_off[hull])
    assert np.median(err_on[~hull]) == pytest.approx(np.median(err_off[~hull]), abs=0.02)
    assert np.median(err_on[~hull]) < 0.3


def test_the_calm_refinement_reaches_a_hulls_contact_beyond_its_radius():
    # a uniform hull 30 rows tall on a striped bank, and its reflection (0.9 as bright),
    # axis at boundary 100; the coarse path lies 10 rows inside the reflection. Within
    # 6 rows of it the best NCC is ~0.7 (14.9 px off, on the radius' edge); the contact,
    # 10 rows away, mirrors to NCC 0.99, so a reach of 14 rows takes it; residual 0
    # (the far axis must match exactly) never does on a noisy frame
    from detector.water_refine import refine_calm

    rng = np.random.default_rng(0)
    h, w, axis = 200, 64, 100
    bank = np.empty((axis, w, 3))
    stripes = rng.uniform(40, 220, (axis - 30, 1, 3))
    bank[: axis - 30] = stripes + rng.normal(0, 20, (axis - 30, w, 3))
    bank[axis - 30 :] = [40.0, 60.0, 160.0]
    img = np.concatenate([bank, 0.9 * bank[::-1]])[:h] + rng.normal(0, 4.0, (h, w, 3))
    img = np.clip(img, 0, 255).astype(np.uint8)
    y0 = np.full(w, axis + 10.0)
    near = refine_calm(img, y0, 6, 40, 2, 0.3, 6.0)
    far = refine_calm(img, y0, 6, 40, 2, 0.3, 6.0, reach=14, residual=0.3)
    strict = refine_calm(img, y0, 6, 40, 2, 0.3, 6.0, reach=14, residual=0.0)
    assert np.median(np.abs(near - axis)) > 10.0
    assert np.median(np.abs(far - axis)) < 0.1
    assert np.array_equal(strict, near)
    with pytest.raises(ValueError, match="mirror_reach"):
        WaterEdgeParams(mirror_reach_residual=1.5)
