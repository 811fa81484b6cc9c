"""The fast paths of line-robust / curve-robust compute what the plain formulas compute.

Each shortcut (flood fill instead of labelling, cropped shadow bands, memoised
energies, greedy picking without a sort, the rewritten mirror cue) is checked against
the direct computation it replaces, on random inputs built to hit the edge cases.
"""

import numpy as np
import pytest

from detector.cues import mirror_symmetry
from detector.global_line import pattern_search, pick_candidates
from detector.robust import RobustParams, shadow_score
from detector.robust_lines import compass_search, pick_lines
from detector.shadow import region_rgb_means, tam_attenuation
from detector.sky import _top_components, _top_components_labelled


@pytest.mark.parametrize("seed", range(6))
def test_top_components_by_flood_fill_equal_the_labelling(seed):
    rng = np.random.default_rng(seed)
    cand = rng.random((40, 70)) < rng.uniform(0.35, 0.75)
    cand[0, :5] = True  # at least one top component
    for min_pixels in (1, 30, 300):
        got = _top_components(cand, min_pixels)
        assert got.dtype == bool and got.shape == cand.shape
        np.testing.assert_array_equal(got, _top_components_labelled(cand, min_pixels))


def test_more_top_components_than_a_uint8_mask_holds():
    # 300 single-column components at the top: the fallback labels the whole frame
    cand = np.zeros((20, 600), dtype=bool)
    cand[:, ::2] = True
    cand[:, 300] = True
    got = _top_components(cand, 15)
    np.testing.assert_array_equal(got, cand)
    assert not _top_components(cand, 21).any()


@pytest.mark.parametrize("seed", range(4))
def test_greedy_candidates_without_a_sort_match_the_sorted_ones(seed):
    rng = np.random.default_rng(seed)
    ends = np.arange(0.0, 60.0, 4.0)
    yl, yr = (g.ravel() for g in np.meshgrid(ends, ends, indexing="ij"))
    energy = np.round(rng.normal(size=yl.size), 1)  # many exact ties
    for k in (1, 3, 10):
        assert pick_lines(yl, yr, energy, k, 8.0) == pick_candidates(yl, yr, energy, k, 8.0)


def _memoised(energy_fn):
    """The memo the line search used before :func:`compass_search`: numpy arrays in and out."""
    cache = {}

    def energy(yl, yr):
        keys = list(zip(yl.tolist(), yr.tolist(), strict=True))
        todo = [i for i, k in enumerate(keys) if k not in cache]
        if todo:
            for i, e in zip(todo, energy_fn(yl[todo], yr[todo]).tolist(), strict=True):
                cache[keys[i]] = e
        return np.array([cache[k] for k in keys])

    return energy


@pytest.mark.parametrize("seed", range(4))
def test_compass_search_equals_pattern_search_on_a_memoised_energy(seed):
    rng = np.random.default_rng(seed)
    table = np.round(rng.normal(size=(64, 64)), 1)  # a rough landscape with many exact ties
    batches = ([], [])

    def energy_fn(which):
        def energy(yl, yr):
            batches[which].append(list(zip(yl.tolist(), yr.tolist(), strict=True)))
            i, j = (np.clip(np.floor(v * 2.0), 0, 63).astype(int) for v in (yl, yr))
            return table[i, j] + 0.01 * (yl - 12.0) ** 2 + 0.01 * (yr - 20.0) ** 2

        return energy

    memo, reference = {}, _memoised(energy_fn(0))
    for start in ((10.0, 10.0), (20.0, 4.0), (10.0, 10.0)):  # the third meets the memo
        want = pattern_search(reference, *start, 2.0, 0.125)[:3]
        got = compass_search(energy_fn(1), memo, *start, 2.0, 0.125)
        assert got == want
    assert batches[0] == batches[1]  # the same lines, in the same batches


@pytest.mark.parametrize("seed", range(4))
def test_side_by_side_compass_searches_make_the_moves_of_single_ones(seed):
    from detector.robust_lines import compass_searches

    rng = np.random.default_rng(seed)
    table = np.round(rng.normal(size=(80, 80)), 1)
    calls = []

    def energy(yl, yr):
        calls.append(yl.size)
        i, j = (np.clip(np.floor(v * 2.0), 0, 79).astype(int) for v in (yl, yr))
        return table[i, j] + 0.01 * (yl - 15.0) ** 2 + 0.02 * (yr - 25.0) ** 2

    starts = [(8.0, 8.0), (30.0, 12.0), (8.0, 9.0), (20.0, 36.0)]
    memo: dict = {}
    want = [compass_search(energy, memo, *st, 4.0, 1.0) for st in starts]
    n_single = len(calls)
    got = compass_searches(energy, {}, starts, 4.0, 1.0)
    assert got == want
    assert len(calls) - n_single < n_single  # fewer calls side by side


def _mirror_direct(g, k_rows, win, floor):
    """The mirror concordance of ``cues`` computed per window in float64, no prefix sums."""
    h, w = g.shape
    out = np.zeros((h + 1, w))
    tau = np.arange(k_rows) + 0.5
    cov, va, vb = (np.zeros((h + 1, w)) for _ in range(3))
    for y in range(k_rows, h - k_rows + 1):
        above = g[y - 1 - np.arange(k_rows)]  # k-th row above, (K, W)
        below = g[y + np.arange(k_rows)]
        m = 0.5 * (above.mean(axis=0) + below.mean(axis=0))
        s = (tau @ below - tau @ above) / (2.0 * (tau @ tau))
        a_res = above - m + s * tau[:, None]
        b_res = below - m - s * tau[:, None]
        cov[y], va[y], vb[y] = (a_res * b_res).sum(0), (a_res**2).sum(0), (b_res**2).sum(0)
    pad = np.pad(np.arange(w), win, mode="symmetric")  # OpenCV BORDER_REFLECT
    cols = [pad[j + win - win // 2 : j + win - win // 2 + win] for j in range(w)]
    lam = floor * floor * k_rows * win
    for y in range(k_rows, h - k_rows + 1):
        c = np.array([cov[y, cs].sum() for cs in cols])
        v = np.array([va[y, cs].sum() + vb[y, cs].sum() for cs in cols]) + 2 * lam
        out[y] = np.maximum(2.0 * c / v, 0.0)
    return out


def test_mirror_cue_equals_the_direct_per_window_computation():
    rng = np.random.default_rng(5)
    h, w, y0 = 48, 40, 21
    top = rng.normal(0.0, 20.0, (h - y0, w))
    g = np.concatenate((top[-y0:], 0.6 * top[::-1] + 7.0)) + rng.normal(0.0, 1.0, (h, w))
    g = g + np.linspace(0, 15, h)[:, None]  # a vertical ramp, removed as the odd part
    got = mirror_symmetry(g.astype(np.float32), k_rows=6, win=8, floor=1.0)
    want = _mirror_direct(g, 6, 8, 1.0)
    np.testing.assert_allclose(got, want, atol=2e-4)  # float32 prefix sums
    assert got[y0].mean() > 0.8 and np.abs(got[y0 - 4]).mean() < got[y0].mean() / 2


@pytest.mark.parametrize("seed", range(4))
def test_shadow_score_on_cropped_bands_equals_the_whole_frame(seed):
    rng = np.random.default_rng(seed)
    h, w = 120, 90
    image = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    image[60:] //= 2  # a darker lower part
    domain = rng.random((h, w)) > 0.1
    y = 55.0 + rng.uniform(-30, 30) * np.linspace(-1, 1, w) + rng.uniform(0, 1, w)
    y[rng.random(w) < 0.2] = np.nan
    p = RobustParams()
    # the unshortened eq. (6) score: bands built on the whole frame
    rows = np.arange(h)[:, None] + 0.5
    yy = np.where(np.isfinite(y), y, -1e9)
    band = domain & (np.abs(rows - yy[None, :]) <= p.shadow_rows)
    mean_u, mean_d, _, _ = region_rgb_means(image, band, yy)
    ratio = (mean_u - mean_d) / tam_attenuation(mean_d, p.alpha, p.beta)
    s, got_ratio = shadow_score(image, domain, y, p)
    assert got_ratio == [round(float(r), 4) for r in ratio]
    if np.all(ratio > 0):
        lo = np.log2(p.eps1 / ratio)
        want = 2.0 ** -np.maximum(np.maximum(lo, np.log2(ratio / p.eps2)), 0.0).max()
        assert s == want
    else:
        assert s == 0.0
    assert shadow_score(image, domain, np.full(w, np.nan), p) == (0.0, [0.0, 0.0, 0.0])


def test_exhaustive_gathers_are_built_once_per_size_and_read_only():
    from detector.robust_lines import _block_centres, _block_index
    from detector.robust_lines import exhaustive_lines as _exhaustive_lines

    yl, yr, idx = _exhaustive_lines(40, 96, 8, 4.0)
    assert _exhaustive_lines(40, 96, 8, 4.0)[2] is idx  # cached
    assert not (yl.flags.writeable or yr.flags.writeable or idx.flags.writeable)
    ends = np.append(np.arange(0.0, 40.0, 4.0), 40.0)
    assert yl.size == ends.size**2 and idx.shape == (ends.size**2, 6)
    wide = np.arange(0, 96, 8)[::2]
    np.testing.assert_array_equal(idx, _block_index(yl, yr, _block_centres(wide, 96), 40))
    # a line's gathers: the nearest row boundary at each wide block's centre, clipped
    i = int(np.flatnonzero((yl == 8.0) & (yr == 36.0))[0])
    centres = 0.5 * (wide + np.append(wide[1:], 96))
    rows = np.clip(np.floor(8.0 + 28.0 * centres / 96 + 0.5), 0, 40)
    np.testing.assert_array_equal(idx[i], rows * 6 + np.arange(6))


def test_exactness_test_of_the_block_sums():
    from detector.robust_lines import sums_are_exact

    assert sums_are_exact(np.zeros((3, 4), np.float32), 10)
    assert sums_are_exact(np.array([[1.0, -32.0, 0.5]], np.float32), 80)
    # with 2^-10 the smallest, every entry is taken as a multiple of 2^-33 (the unit in the
    # last place of a float32 in [2^-10, 2^-9)): 32 is 2^38 of them, 2^15 of those 2^53
    tiny = np.array([[2.0**-10, 32.0]], np.float32)
    assert sums_are_exact(tiny, 2**15 - 1) and not sums_are_exact(tiny, 2**15)
    assert not sums_are_exact(np.array([[1.0, np.nan]], np.float32), 2)
    assert not sums_are_exact(np.array([[1.0, np.inf]], np.float32), 2)


@pytest.mark.parametrize("seed", range(3))
def test_exhaustive_energies_equal_numpy_take_and_sum(seed):
    from detector.robust_lines import exhaustive_energies, exhaustive_lines

    rng = np.random.default_rng(seed)
    h, w = 61, 250
    yl, yr, idx = exhaustive_lines(h, w, 8, 4.0)
    table = (rng.random((h + 1, idx.shape[1])) * 30 - 2).astype(np.float32)
    table[rng.random(table.shape) < 0.2] = -32.0
    for t in (table, table * np.float32(2.0**-40)):  # exact: remap + reduce; not: numpy
        want = -np.take(t.ravel(), idx).sum(axis=1, dtype=np.float64)
        np.testing.assert_array_equal(exhaustive_energies(t, h, w, 8, 4.0), want)
    t = table.copy()
    t[3, 2] = 1e-30  # far below the others: the sums are not exact, numpy's order is used
    want = -np.take(t.ravel(), idx).sum(axis=1, dtype=np.float64)
    np.testing.assert_array_equal(exhaustive_energies(t, h, w, 8, 4.0), want)


def test_log_chromaticity_on_planes_equals_the_transform_on_every_rgb_triple():
    from detector.intrinsic import _combine, log_chromaticity

    v = np.arange(256, dtype=np.uint8)
    every = np.stack(np.meshgrid(v, v, v, indexing="ij"), axis=-1).reshape(4096, 4096, 3)
    for offsets in ((20.0, 15.0, 11.0), (20.83, 15.0, 11.43)):
        want = _combine(every, offsets, [1.0, 1.0, -2.0])
        got = log_chromaticity(every, offsets, 2.0)
        np.testing.assert_array_equal(got.view(np.int32), want.view(np.int32))


@pytest.mark.parametrize("seed", range(6))
def test_pruned_exhaustive_picks_equal_the_greedy_choice_on_every_line(seed):
    from detector.robust_lines import (
        exhaustive_energies,
        exhaustive_lines,
        exhaustive_picks,
        pick_lines,
    )

    rng = np.random.default_rng(seed)
    h, w = int(rng.integers(40, 90)), int(rng.integers(64, 300))
    yl, yr, idx = exhaustive_lines(h, w, 8, 4.0)
    # few distinct values (many exactly equal sums: the first minimum must be found),
    # a ridge (a waterline), forbidden rows at the top
    table = np.round(rng.random((h + 1, idx.shape[1])) * 4.0).astype(np.float32) / 4
    table[int(rng.integers(10, h)), :] += np.float32(rng.integers(1, 8))
    table[: int(rng.integers(0, 10))] = -16.0
    inexact = table.copy()
    inexact[1, 1] = 1e-30  # the sums are no longer exact: no pruning, numpy's sums
    for t in (table, inexact):
        energies = exhaustive_energies(t, h, w, 8, 4.0)
        for k in (1, 3, 8):
            want = pick_lines(yl, yr, energies, k, 8.0)
            assert exhaustive_picks(t, h, w, 8, 4.0, k, 8.0) == want


@pytest.mark.parametrize(("h", "w", "step"), [(288, 704, 4.0), (301, 700, 4.5), (97, 1000, 3.0)])
def test_a_cell_of_lines_stays_within_the_bound_rows_of_its_centre(h, w, step):
    from detector.robust_lines import _exhaustive_cells, exhaustive_lines

    yl, yr, idx = exhaustive_lines(h, w, 8, step)
    cell, reps = _exhaustive_cells(h, w, 8, step)
    rows = idx // idx.shape[1]
    assert np.abs(rows - rows[reps[cell]]).max() <= np.ceil(step) + 1


def test_pooled_columns_sum_each_group_at_its_centre():
    from detector.robust_search import pooled_columns

    score = np.arange(3 * 7, dtype=np.float32).reshape(3, 7)
    sums, centres = pooled_columns(score, 2)
    np.testing.assert_array_equal(sums[:, :3], score[:, 0:6:2] + score[:, 1:6:2])
    np.testing.assert_array_equal(sums[:, 3], score[:, 6])  # the odd last column alone
    np.testing.assert_allclose(centres, np.array([1.0, 3.0, 5.0, 6.5]) / 7)


@pytest.mark.parametrize("seed", range(6))
def test_rank_lines_skips_only_lines_that_cannot_come_first(seed):
    from detector.robust_search import rank_lines

    rng = np.random.default_rng(seed)
    h, w = 80, 64
    image = rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    image[40:] //= 2
    domain = np.ones((h, w), dtype=bool)
    p = RobustParams()
    lines = [(rng.uniform(10, 70), rng.uniform(10, 70), rng.uniform(0.2, 1.0)) for _ in range(4)]
    ranked, unscored = rank_lines(image, domain, lines, p)
    t = (np.arange(w) + 0.5) / w
    full = []
    for i, (left, right, ev) in enumerate(lines):
        s = shadow_score(image, domain, left + (right - left) * t, p)[0]
        full.append((ev * (1.0 + p.shadow_weight * s), i))
    full.sort(key=lambda r: (-r[0], r[1]))
    assert ranked[0][:3] == (full[0][0], *lines[full[0][1]][:2])
    assert len(ranked) + len(unscored) == len(lines)
    for _, _, ev in unscored:  # even with s = 1 below the best rank
        assert ev * (1.0 + p.shadow_weight) < ranked[0][0]


def test_end_rows_are_the_grid_and_the_bottom_each_once():
    from detector.robust_lines import end_rows

    assert end_rows(10, 3.0).tolist() == [0.0, 3.0, 6.0, 9.0, 10.0]
    assert end_rows(8, 4.0).tolist() == [0.0, 4.0, 8.0]
    for h in range(16, 740, 37):
        for step in (1.0, 2.5, 4.0, 7.3):
            grid = np.append(np.arange(0.0, h, step), float(h))
            np.testing.assert_array_equal(end_rows(h, step), np.unique(grid))
