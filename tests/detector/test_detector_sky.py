"""Sky removal without a histogram trough (detector.sky)."""

import numpy as np

from detector.sky import sky_bottom, sky_mask
from detector.synthetic import make_reflection_scene, make_scene


def test_sky_of_a_reflection_scene_and_not_its_reflection():
    sc = make_reflection_scene(160, 320, waterline_row=90, bank_height=50, seed=0)
    sky = sky_mask(sc.image)
    rows = np.arange(160)[:, None] + 0.5 * np.ones((1, 320))
    truth = rows < sc.skyline[None, :]
    # all of it but the ~2 rows next to the skyline, whose gradient is the edge's
    assert sky[rows[:, 0] < sc.skyline.min() - 2.5].all()
    assert not (sky & ~truth).any()  # the mirrored sky at the bottom is not connected
    assert np.all(sky_bottom(sky) <= np.ceil(sc.skyline) + 1)


def test_whitish_sunset_sky_is_sky_yellow_green_crowns_are_not():
    img = np.zeros((60, 80, 3), np.uint8)
    img[:20] = (227, 225, 191)  # backlit, yellowish-white sky (eq. 5 value ~0.4)
    img[20:] = (20, 30, 15)
    assert sky_mask(img)[:18].all() and not sky_mask(img)[20:].any()
    crowns = img.copy()
    crowns[:20] = (150, 170, 60)  # lit foliage, bright and smooth but green (eq. 5 ~1.3)
    assert not sky_mask(crowns).any()


def test_no_sky_and_small_patches():
    sc = make_scene(96, 160, sky_fraction=0.0, seed=3)
    assert not sky_mask(sc.image).any()
    img = np.full((100, 100, 3), 30, np.uint8)
    img[:3, 10:13] = (200, 220, 240)  # 9 px touching the top: < 0.5 % of the frame
    assert not sky_mask(img).any()
    assert sky_bottom(np.zeros((5, 4), bool)).tolist() == [0, 0, 0, 0]


def test_textured_bright_top_is_not_sky():
    rng = np.random.default_rng(0)
    img = np.full((60, 80, 3), 40, np.uint8)
    # bright, neutral, but textured in 3x3-px patches: fails the smoothness test
    patches = rng.integers(120, 255, (7, 27, 1)).repeat(3, axis=0).repeat(3, axis=1)
    img[:20] = patches[:20, :80]
    assert sky_mask(img).sum() < 0.005 * img.shape[0] * img.shape[1]
