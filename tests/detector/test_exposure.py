"""``detector.exposure``: the gamma that lifts an underexposed frame, and water-edge with it."""

import cv2
import numpy as np
import pytest

from detector import detect
from detector.exposure import dark_frame_gamma, lifted_darks
from detector.synthetic import make_reflection_scene
from detector.water_edge import WaterEdgeParams
from groundtruth.metrics import score_waterline


def test_the_gamma_maps_the_lower_halfs_median_to_the_level():
    img = np.full((10, 8, 3), 8, np.uint8)
    assert dark_frame_gamma(img, 30.0) == pytest.approx(np.log(30 / 255) / np.log(8 / 255))
    lifted, gamma = lifted_darks(img, 30.0)
    assert gamma == pytest.approx(0.6182, abs=1e-4)
    assert np.all(lifted == 30)
    # only the lower half counts: a bright sky over dark water still lifts, dark sky over
    # bright water does not
    img[:5] = 250
    assert dark_frame_gamma(img, 30.0) < 1.0
    img[:5], img[5:] = 8, 90
    assert dark_frame_gamma(img, 30.0) == 1.0
    # at or above the level, or with the lift off, the frame itself comes back
    same, g = lifted_darks(img, 30.0)
    assert same is img and g == 1.0
    assert dark_frame_gamma(np.full((4, 4, 3), 5, np.uint8), 0.0) == 1.0
    # a black half counts as gray level 1, so the gamma stays finite
    assert dark_frame_gamma(np.zeros((4, 4, 3), np.uint8), 30.0) == pytest.approx(0.3863, abs=1e-4)


def test_bad_frames_and_levels_are_refused():
    with pytest.raises(ValueError, match="uint8"):
        dark_frame_gamma(np.zeros((4, 4, 3), np.float32), 30.0)
    with pytest.raises(ValueError, match="level"):
        dark_frame_gamma(np.zeros((4, 4, 3), np.uint8), 300.0)
    with pytest.raises(ValueError, match="dark_level"):
        WaterEdgeParams(dark_level=-1.0)


def _backlit(seed: int, stops: float) -> tuple[np.ndarray, np.ndarray]:
    """A reflection scene whose bank and water are ``stops`` darker in linear light, the sky
    as bright as before: a backlit shore exposed for the sky."""
    sc = make_reflection_scene(288, 704, seed=seed)
    linear = (sc.image / 255.0) ** 2.2
    sky = cv2.cvtColor(sc.image, cv2.COLOR_RGB2GRAY) > 150
    linear[~sky] /= 2.0**stops
    return np.clip(np.rint(255.0 * linear ** (1 / 2.2)), 0, 255).astype(np.uint8), sc.waterline


@pytest.mark.parametrize("seed", [0, 1])
def test_a_backlit_bank_exposed_for_the_sky_is_found_once_lifted(seed):
    # 7 stops under, the bank, its reflection and the water lie at gray 2-8 (L* under 3):
    # under the cues' noise floors the path takes the skyline (~90 px off, measured);
    # lifted, the mirror is found again (0.15 px)
    img, truth = _backlit(seed, 7.0)
    on = detect(img, "water-edge")
    off = detect(img, "water-edge", dark_level=0.0)
    assert on.model["dark_gamma"] < 0.7 and "dark_gamma" not in off.model
    assert score_waterline(on.y, truth).mae_px < 0.5
    assert score_waterline(off.y, truth).mae_px > 30.0


def test_a_well_exposed_frame_is_not_touched():
    sc = make_reflection_scene(288, 704, seed=2)
    on, off = detect(sc.image, "water-edge"), detect(sc.image, "water-edge", dark_level=0.0)
    assert np.array_equal(on.y, off.y) and "dark_gamma" not in on.model
