"""The fast paths of line-robust / curve-robust agree with the reference formulas.

``detector.fast_cues`` and ``detector.robust_search`` recompute what ``detector.cues``,
``scipy.ndimage`` and the plain numpy forms compute, in fewer OpenCV passes. Each is
pinned here to its reference on random inputs (and on synthetic shorelines for the
whole evidence map), with tolerances from float32 rounding: the cues' sums run over
at most ~100 float32 terms of centred values, so they agree to ~1e-5 of a score in
[0, 1]; anything that must be exact (window sums of integers, row ranges, maxima,
the sky mask) is compared exactly.
"""

import cv2
import numpy as np
import pytest
from scipy.ndimage import maximum_filter1d

from detector.cues import band_contrasts, mirror_symmetry
from detector.fast_cues import (
    highpass,
    local_cues,
    min_band_contrast,
    mirror_concordance,
    pad_columns,
    window_sums,
)
from detector.robust import (
    FORBIDDEN,
    RobustParams,
    evidence_map,
    interpolated_total,
    shadow_score,
)
from detector.robust_search import CubicRows, block_sums, max_over_rows, shadow_band_rows
from detector.sky import sky_bottom, sky_mask
from detector.synthetic import make_scene


def _scene(seed: int, width: int = 256, height: int = 120):
    rng = np.random.default_rng(seed)
    return make_scene(
        height,
        width,
        waterline_row=rng.uniform(0.4, 0.7) * height,
        slope=rng.uniform(-0.08, 0.08),
        shadow_length=rng.uniform(8, 20),
        noise_sigma=rng.uniform(2, 8),
        seed=seed,
    ).image


@pytest.mark.parametrize("axis", [0, 1])
def test_window_sums_equal_direct_sums(axis):
    rng = np.random.default_rng(0)
    a = rng.integers(-50, 50, (41, 37)).astype(np.float32)  # integer sums: exact
    for n in range(1, a.shape[axis] + 1):
        got = window_sums(a, n, axis)
        if axis == 0:
            want = np.stack([a[i : i + n].sum(axis=0) for i in range(a.shape[0] - n + 1)])
            np.testing.assert_array_equal(got, want)
        else:
            want = np.stack([a[:, j : j + n].sum(axis=1) for j in range(a.shape[1] - n + 1)], 1)
            np.testing.assert_array_equal(got[:, : a.shape[1] - n + 1], want)
    with pytest.raises(ValueError):
        window_sums(a, 0, axis)


@pytest.mark.parametrize("width, win", [(40, 8), (9, 8), (5, 8), (30, 16), (12, 1)])
def test_padded_window_sums_are_opencvs_reflected_box_filter(width, win):
    rng = np.random.default_rng(width)
    a = rng.normal(0.0, 30.0, (12, width)).astype(np.float32)
    got = window_sums(pad_columns(a, win), win, 1)[:, :width]
    want = cv2.boxFilter(a, -1, (win, 1), normalize=False, borderType=cv2.BORDER_REFLECT)
    # OpenCV keeps a running sum along the row: its float32 drift bounds the agreement
    np.testing.assert_allclose(got, want, atol=1e-3 * win)


def _mirror_float64(g: np.ndarray, k: int, win: int, floor: float) -> np.ndarray:
    """The mirror concordance of ``detector.cues`` per window, in float64, no shortcuts."""
    h, w = g.shape
    tau = np.arange(k) + 0.5
    cov, var = np.zeros((h + 1, w)), np.zeros((h + 1, w))
    for y in range(k, h - k + 1):
        above, below = g[y - 1 - np.arange(k)], g[y + np.arange(k)]
        m = 0.5 * (above.mean(axis=0) + below.mean(axis=0))
        s = (tau @ below - tau @ above) / (2.0 * (tau @ tau))
        a_res, b_res = above - m + s * tau[:, None], below - m - s * tau[:, None]
        cov[y] = (a_res * b_res).sum(0)
        var[y] = (a_res**2).sum(0) + (b_res**2).sum(0)
    cols = np.pad(np.arange(w), win, mode="symmetric")  # OpenCV BORDER_REFLECT
    out = np.zeros((h + 1, w))
    for j in range(w):
        js = cols[j + win - win // 2 : j + win - win // 2 + win]
        c, v = cov[:, js].sum(1), var[:, js].sum(1) + 2 * floor * floor * k * win
        out[:, j] = np.maximum(2.0 * c / v, 0.0)
    out[:k], out[h - k + 1 :] = 0.0, 0.0
    return out


@pytest.mark.parametrize("seed", range(3))
def test_mirror_concordance_equals_the_float64_definition_and_the_reference(seed):
    rng = np.random.default_rng(seed)
    h, w, y0, k, win = 60, 36, 27, 6, 8
    top = rng.normal(0.0, 20.0, (h - y0, w))
    g = np.concatenate((top[-y0:], 0.7 * top[::-1] + 5.0)) + rng.normal(0.0, 1.0, (h, w))
    g = (g - g.mean()).astype(np.float32)
    got = mirror_concordance(pad_columns(g, win), k, win, 1.0)
    np.testing.assert_allclose(got, _mirror_float64(g.astype(np.float64), k, win, 1.0), atol=2e-5)
    np.testing.assert_allclose(got, mirror_symmetry(g, k, win, 1.0), atol=2e-4)  # float32 prefixes
    assert got[y0].mean() > 0.8


@pytest.mark.parametrize("seed", range(3))
def test_min_band_contrast_equals_the_reference_at_both_heights(seed):
    rng = np.random.default_rng(seed)
    g = rng.normal(100.0, 10.0, (70, 45))
    g[31:] += rng.uniform(5, 40)  # a step at boundary 31
    c = rng.normal(0.5, 0.05, g.shape)
    feats = [np.float32(a - a.mean()) for a in (g, c)]
    small, large = band_contrasts([g, c], [2.0, 0.02], (4, 12), 8)
    got = min_band_contrast([pad_columns(f, 8) for f in feats], [2.0, 0.02], 4, 8)
    assert got.shape == small.shape
    np.testing.assert_allclose(got, np.minimum(small, large), atol=1e-5)
    assert np.all(np.argmax(got, axis=0) == 31)


def test_tiles_of_rows_give_the_whole_plane_values():
    rng = np.random.default_rng(3)
    g = np.float32(rng.normal(0.0, 20.0, (150, 60)))
    c = np.float32(rng.normal(0.0, 0.1, (150, 60)))
    args = (8, (12, 1.0), (4, (2.0, 0.02)))
    whole = local_cues(g, c, *args, tile_bytes=1 << 30)
    for tile in (1, 4096, 20000):
        for got, want in zip(local_cues(g, c, *args, tile_bytes=tile), whole):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-6)
    hp = highpass(g, pad_columns(g, 8), 8)
    np.testing.assert_allclose(
        whole[0], mirror_concordance(pad_columns(hp, 8), 12, 8, 1.0), atol=1e-6
    )


def test_catmull_rom_rows_equal_interpolated_total():
    rng = np.random.default_rng(4)
    score = rng.random((50, 40)).astype(np.float32)
    cubic = CubicRows(score, margin=2)
    for trial in range(12):  # far jumps rebuild the band, near ones reuse it
        y = rng.uniform(-3, 53, (7, 40)) if trial % 4 == 0 else 20 + rng.uniform(-2, 2, (5, 40))
        want = interpolated_total(score, y)
        # the reference forms the cubic's coefficients in float32, CubicRows in float64
        np.testing.assert_allclose(cubic.totals(y), want, rtol=1e-6)
    with pytest.raises(ValueError):
        cubic.totals(np.zeros(40))


@pytest.mark.parametrize("width, block", [(64, 8), (61, 8), (40, 3), (7, 8)])
def test_block_sums_and_row_maxima_equal_reduceat_and_scipy(width, block):
    rng = np.random.default_rng(width)
    score = rng.random((30, width)).astype(np.float32)
    blocks, pairs = block_sums(score, block)
    starts = np.arange(0, width, block)
    np.testing.assert_allclose(blocks, np.add.reduceat(score, starts, axis=1), rtol=1e-6)
    np.testing.assert_allclose(pairs, np.add.reduceat(score, starts[::2], axis=1), rtol=1e-6)
    for reach in (1, 3, 5):
        np.testing.assert_array_equal(
            max_over_rows(pairs, reach), maximum_filter1d(pairs, reach, axis=0)
        )


def test_shadow_band_rows_are_the_rows_the_float_tests_select():
    rng = np.random.default_rng(5)
    rows = np.arange(-40, 160)[:, None]
    for trial in range(60):
        y = rng.uniform(-20, 120, 50)
        if trial % 3 == 0:
            y = np.round(y * 2) / 2  # exactly on row centres and boundaries
        elif trial % 3 == 1:
            y = np.round(y) + rng.choice([0.0, 1e-13, -1e-13, 5e-15], y.size)
        y[rng.random(y.size) < 0.1] = np.nan
        r = float(rng.choice([16, 3, 2.5]))
        yy = np.where(np.isfinite(y), y, -1e9)
        band, above = np.abs(rows + 0.5 - yy) <= r, rows + 0.5 < yy
        up0, up1, down0, down1 = shadow_band_rows(y, r)
        np.testing.assert_array_equal((rows >= up0) & (rows < up1), band & above)
        np.testing.assert_array_equal((rows >= down0) & (rows < down1), band & ~above)


def test_shadow_score_memo_returns_the_same_score_for_the_same_bands():
    rng = np.random.default_rng(6)
    image = rng.integers(0, 256, (90, 70, 3), dtype=np.uint8)
    image[50:] //= 2
    domain = rng.random((90, 70)) > 0.1
    p, cache = RobustParams(), {}
    y = np.full(70, 48.3)
    first = shadow_score(image, domain, y, p, cache)
    assert first == shadow_score(image, domain, y, p) and len(cache) == 1
    assert shadow_score(image, domain, y + 0.1, p, cache) == first  # same rows: a cache hit
    assert len(cache) == 1


def _reference_evidence(image: np.ndarray, p: RobustParams) -> np.ndarray:
    """``evidence_map``'s score as the previous release built it from ``detector.cues``."""
    from detector.intrinsic import log_chromaticity, luma

    h, w = image.shape[:2]
    gray, chroma = luma(image), log_chromaticity(image, p.offsets, p.eta)
    g, c = (
        (a[:, 0 : w - w % 2 : 2] + a[:, 1 : w - w % 2 : 2]) * np.float32(0.5)
        for a in (gray, chroma)
    )
    win = p.window // 2
    hp = g - cv2.boxFilter(g, -1, (win, 1), borderType=cv2.BORDER_REFLECT)
    mirror = mirror_symmetry(hp, p.mirror_rows, win, p.mirror_floor)
    small, large = band_contrasts([g, c], [p.luma_floor, p.chroma_floor], (4, 12), win)
    score = np.repeat(mirror + p.contrast_weight * np.minimum(small, large), 2, axis=1)
    if w % 2:
        score = np.concatenate((score, score[:, -1:]), axis=1)
    sky = sky_mask(image, gray=gray, chroma=chroma)
    score[np.arange(h + 1)[:, None] < sky_bottom(sky)[None, :]] = FORBIDDEN
    return score


@pytest.mark.parametrize("seed, width", [(0, 256), (1, 257), (2, 300)])
def test_evidence_map_equals_the_reference_evidence(seed, width):
    image = _scene(seed, width)
    p = RobustParams()
    got, want = evidence_map(image, p).score, _reference_evidence(image, p)
    assert (want == FORBIDDEN).any() and (want > 0.5).any()  # a sky and some evidence
    np.testing.assert_array_equal(got == FORBIDDEN, want == FORBIDDEN)
    np.testing.assert_allclose(
        got, want, atol=2e-4
    )  # both float32; the reference's prefix sums drift


def _reference_sky(image: np.ndarray, min_area: float = 0.005) -> np.ndarray:
    """The sky mask's definition, written plainly (labelling instead of flood fills)."""
    from detector.intrinsic import log_chromaticity, luma
    from detector.sky import SKY_MAX_CHROMA

    gray, chroma = luma(image), log_chromaticity(image)
    otsu, _ = cv2.threshold(
        np.clip(gray + 0.5, 0, 255).astype(np.uint8), 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU
    )
    smooth = cv2.GaussianBlur(gray, (0, 0), 1.0)
    gx, gy = (cv2.Sobel(smooth, cv2.CV_32F, dx, 1 - dx, ksize=3) for dx in (1, 0))
    grad = cv2.magnitude(gx, gy) * 0.125
    cand = (gray > otsu) & (chroma <= SKY_MAX_CHROMA) & (grad <= 6.0)
    n, comp, stats, _ = cv2.connectedComponentsWithStats(cand.view(np.uint8), connectivity=4)
    top = np.unique(comp[0][cand[0]])
    keep = np.zeros(n, dtype=bool)
    keep[top[stats[top, cv2.CC_STAT_AREA] >= min_area * cand.size]] = True
    return keep[comp]


@pytest.mark.parametrize("seed", range(4))
def test_sky_mask_is_its_plain_definition(seed):
    image = _scene(seed)
    want = _reference_sky(image)
    assert 0.05 < want.mean() < 0.6  # these scenes have a sky above the bank
    np.testing.assert_array_equal(sky_mask(image), want)
