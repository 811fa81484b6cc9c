"""``detector.water_refine``: the strip, its boundary, and the edge a hull's wet strip hides."""

import numpy as np
import pytest

from detector import detect
from detector.synthetic import make_scene
from detector.water_edge import refine_on_contrast
from detector.water_refine import refine_on_water_model, strip_boundary, unwarp_strip


def test_unwarp_strip_follows_the_path_and_clamps_at_the_edges():
    img = np.arange(10)[:, None, None] * np.ones((10, 3, 3), np.uint8)
    strip, top = unwarp_strip(img, np.array([1.0, 5.0, 9.6]), 2)
    assert top.tolist() == [-1, 3, 8]
    # column 0 starts above the frame (clamped to row 0), column 2 runs past its bottom
    assert strip[..., 0].T.tolist() == [[0, 0, 1, 2], [3, 4, 5, 6], [8, 9, 9, 9]]
    with pytest.raises(ValueError, match="y0"):
        unwarp_strip(img, np.zeros(4), 2)


def test_strip_boundary_finds_the_peak_with_a_sub_row_vertex():
    rows = np.arange(21)[:, None]
    # a symmetric tent peaking between boundaries 12 and 13 in every column
    evidence = -np.abs(rows - 12.5) * np.ones((1, 5))
    b = strip_boundary(evidence, 5, 15, step_cost=1.0, max_cost=3.0)
    assert b == pytest.approx(np.full(5, 12.5), abs=1e-9)
    with pytest.raises(ValueError, match="lo"):
        strip_boundary(evidence, 15, 16, 1.0, 3.0)


def test_refinement_pulls_a_coarse_path_onto_the_edge():
    # a lit shore at 704 px; the coarse path is 6 rows off (the working copy's rows are
    # 2.2 image rows here). The model's boundary keeps a bias of about a row (half-pixel
    # feature blurs), which water-edge's final colour-step snap removes.
    sc = make_scene(288, 704, seed=5, shadow_length=0)
    for offset in (-6.0, 6.0):
        y = refine_on_water_model(sc.image, sc.waterline + offset, 18)
        assert abs(np.median(y - sc.waterline)) < 1.5
        assert np.percentile(np.abs(y - sc.waterline), 90) < 2.5


def hull_with_wet_strip(seed: int):
    """A white hull over a dark, shaded strip at the water: the truth is the strip's foot."""
    sc = make_scene(288, 704, seed=seed, shadow_length=0)
    img, truth = sc.image.copy(), sc.waterline.copy()
    cols = slice(250, 470)
    foot = int(round(sc.waterline[360])) + 24
    rng = np.random.default_rng(seed)
    img[foot - 50 : foot - 6, cols] = 235  # white topsides
    strip = np.array([55.0, 58.0, 62.0]) + rng.normal(0, 3, (6, 220, 3))
    img[foot - 6 : foot, cols] = np.clip(strip, 0, 255).astype(np.uint8)
    truth[cols] = foot
    return img, truth, cols


@pytest.mark.parametrize("seed", [0, 1])
def test_water_edge_ends_a_hull_where_the_water_starts(seed):
    img, truth, cols = hull_with_wet_strip(seed)
    wl = detect(img, "water-edge")
    assert wl.ok and not wl.model["calm"]
    inner = slice(cols.start + 20, cols.stop - 20)  # away from the hull's ends
    assert np.median(np.abs(wl.y[inner] - truth[inner])) < 1.0
    # the strongest colour step near the truth is the topsides' lower edge, 6 rows up:
    # a step detector within that reach stops there; the water model does not
    step = refine_on_contrast(img, truth, 12, 2)
    assert np.median(truth[inner] - step[inner]) == pytest.approx(6.0, abs=1.0)


@pytest.mark.parametrize("shape", [(100, 2000), (36, 88), (17, 300)])
def test_wide_short_and_tiny_frames_keep_their_precision(shape):
    # the strip is capped at two thirds of the frame (a 2000 x 100 frame would otherwise
    # cut a strip as tall as the frame, with no seeds on one side), and frames under 24
    # rows keep the colour-step refinement; measured 0.04-0.15 px, 1 px is the bound the
    # other sizes use
    sc = make_scene(*shape, seed=1, shadow_length=0)
    wl = detect(sc.image, "water-edge")
    assert wl.ok and np.mean(np.abs(wl.y - sc.waterline)) < 1.0


def test_running_median_equals_scipy_median_filter_and_keeps_steps():
    """The numpy running median gives scipy.ndimage.median_filter's values, bit for bit."""
    from scipy.ndimage import median_filter

    from detector.water_refine import running_median

    rng = np.random.default_rng(3)
    for _ in range(200):
        width = int(rng.integers(3, 900))
        y = rng.normal(100.0, 20.0, width)
        y[rng.integers(0, width, 4)] = rng.normal(0.0, 300.0, 4)  # spikes
        frac = float(rng.uniform(0.004, 0.2))
        k = int(round(frac * width)) | 1
        expected = median_filter(y, size=k, mode="nearest") if k >= 3 else y
        np.testing.assert_array_equal(running_median(y, frac), expected)
    clean = np.r_[np.full(50, 10.0), np.full(50, 30.0)]
    step = clean.copy()
    step[20] = 90.0  # a one-column spike goes, the step stays where it is
    np.testing.assert_array_equal(running_median(step, 0.05), clean)
