"""line-global: the same energy minimised over all lines."""

import numpy as np
import pytest

from detector import detect
from detector.energy import column_sums, line_energy, lines_energy, row_sums
from detector.global_line import (
    LineGlobalParams,
    block_energies,
    global_line,
    pattern_search,
    pick_candidates,
)
from detector.pipeline import segment
from detector.synthetic import make_scene
from detector.wei2018 import Wei2018Params, gradient_flow


def mean_error(y, truth):
    return float(np.nanmean(np.abs(y - truth)))


@pytest.mark.parametrize(
    "slope, row, noise, seed",
    [(0.05, 150.0, 6.0, 0), (-0.08, 130.0, 10.0, 1), (0.0, 158.4, 4.0, 2), (0.02, 175.3, 15.0, 3)],
)
def test_line_global_error_on_full_scenes(slope, row, noise, seed):
    sc = make_scene(288, 704, slope=slope, waterline_row=row, noise_sigma=noise, seed=seed)
    wl = detect(sc.image, "line-global")
    assert wl.ok
    err = mean_error(wl.y, sc.waterline)
    assert err <= 0.5  # issue 5's requirement
    # and sub-pixel: the energy's edge bias is <= 0.09 px; noise up to 15 adds little
    # over 704 columns (observed 0.005..0.07)
    assert err <= 0.15


@pytest.mark.parametrize("seed", range(4))
def test_line_global_on_two_region_textured_images(seed):
    # bright textured upper region, darker lower region, noise, a tilt
    rng = np.random.default_rng(seed)
    sc = make_scene(
        160,
        320,
        slope=rng.uniform(-0.15, 0.15),
        waterline_row=rng.uniform(50, 110),
        sky_fraction=0.0,
        shadow_length=None,
        bank_texture=0.3,
        noise_sigma=8.0,
        seed=seed,
    )
    wl = detect(sc.image, "line-global")
    assert wl.ok and mean_error(wl.y, sc.waterline) <= 0.5


def random_image(rng, k):
    h, w = int(rng.integers(32, 100)), int(rng.integers(32, 160))
    kind = k % 3
    if kind == 0:  # a scene with random geometry and noise
        return make_scene(
            h,
            w,
            seed=k,
            slope=rng.uniform(-0.3, 0.3),
            waterline_row=rng.uniform(0.3 * h, 0.8 * h),
            noise_sigma=rng.uniform(2, 25),
            shadow_length=rng.uniform(5, 40),
        ).image
    if kind == 1:  # pure noise
        return rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    # noise with a random vertical brightness profile
    return (rng.integers(0, 256, (h, w, 3)) * rng.uniform(0, 1, (h, 1, 1))).astype(np.uint8)


def test_global_energy_never_above_the_flow_from_any_start():
    # same segmented image (background removal off, so every image has a domain),
    # same energy; 18 random images x 10 random starts
    rng = np.random.default_rng(11)
    worse = 0
    for k in range(18):
        img = random_image(rng, k)
        h, w = img.shape[:2]
        cs = segment(img, Wei2018Params(background="none")).sums
        _, _, e_global = global_line(cs, LineGlobalParams())
        for _ in range(10):
            yl, yr = rng.uniform(0, h, 2)
            flow = gradient_flow(cs, (yr - yl) / w, yl)
            # 1e-12 relative: float rounding of two evaluations of the same line
            worse += e_global > flow.energy * (1 + 1e-12)
    assert worse == 0


def test_global_escapes_the_trap_of_the_flow():
    sc = make_scene(144, 352, slope=0.06, waterline_row=80, noise_sigma=5, seed=7)
    trapped = detect(sc.image, "wei2018", L0=(0.0, 5.0))
    assert not trapped.ok
    wl = detect(sc.image, "line-global")
    assert wl.ok and mean_error(wl.y, sc.waterline) <= 0.1


def test_block_energies_approximate_exact_energies():
    sc = make_scene(96, 200, slope=0.05, noise_sigma=4, seed=5)
    cs = segment(sc.image, Wei2018Params()).sums
    rs = row_sums(cs, np.arange(0, 200, 10))
    yl = np.array([20.0, 50.0, 60.0])
    yr = np.array([30.0, 55.0, 40.0])
    approx = block_energies(cs, rs, yl, yr)
    exact = lines_energy(cs, yl, yr)
    # rounding each 10-column block's row moves at most half a row per column
    assert approx == pytest.approx(exact, rel=0.02)


def test_pattern_search_finds_the_bottom_of_a_bowl():
    def bowl(yl, yr):
        return (np.asarray(yl) - 3.3) ** 2 + 2 * (np.asarray(yr) + 1.7) ** 2

    yl, yr, e, step, grid = pattern_search(bowl, 10.0, 10.0, 4.0, 1 / 64)
    assert yl == pytest.approx(3.3, abs=1 / 64) and yr == pytest.approx(-1.7, abs=1 / 64)
    assert step <= 1 / 64 and grid.shape == (9,) and e == grid[4]


def test_candidates_are_separated():
    yl = np.array([0.0, 1.0, 10.0, 20.0])
    yr = np.array([0.0, 1.0, 10.0, 20.0])
    e = np.array([1.0, 2.0, 3.0, 4.0])
    assert pick_candidates(yl, yr, e, 2, 5.0) == [(0.0, 0.0), (10.0, 10.0)]


def test_polish_lowers_the_energy():
    sc = make_scene(96, 200, slope=0.05, noise_sigma=4, seed=5)
    cs = column_sums(segment(sc.image, Wei2018Params()).intensity)
    a1, b1, e1 = global_line(cs, LineGlobalParams(polish=False))
    a2, b2, e2 = global_line(cs, LineGlobalParams(polish=True))
    assert e2 <= e1
    assert line_energy(cs, a2, b2)[0] == pytest.approx(e2, rel=1e-12)
