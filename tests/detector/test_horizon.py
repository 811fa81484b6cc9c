"""``water-edge`` step 5d: an open horizon above a far band that the water models refuse."""

import cv2
import numpy as np
import pytest

from detector import detect
from detector.horizon import open_horizon
from detector.mirror import lmeds_line, share_within
from detector.water_edge import WaterEdgeParams


def open_sea(
    width: int = 352,
    far=(104, 116, 130),
    skyline_rows: np.ndarray | None = None,
    seed: int = 0,
) -> tuple[np.ndarray, float, float]:
    """Sky, a smooth far band of sea from the horizon down, streaked near water below it.

    The far band has neither the near water's streaks nor quite its colour (the seas of
    the ``open-water`` suite: their far band mirrors the sky). Returns the image, the
    horizon's row and the far band's lower edge. ``skyline_rows`` (``(W,)``) raises a
    dark shore of those heights above the horizon instead of an open one.
    """
    rng = np.random.default_rng(seed)
    height = int(round(width * 144 / 352))
    horizon, far_end = round(height * 50 / 144), round(height * 72 / 144)
    rows = np.arange(height)[:, None, None]
    sky = np.array([150.0, 172.0, 205.0]) + 10.0 * rows / horizon
    img = np.broadcast_to(sky, (height, width, 3)).copy()
    img[horizon:far_end] = far
    streaks = rng.normal(0, 12, (height - far_end, 1, 1)) * np.ones((1, width, 1))
    img[far_end:] = np.array([96.0, 110.0, 124.0]) + streaks
    img[far_end:] += rng.normal(0, 5, (height - far_end, width, 1))
    if skyline_rows is not None:
        shore = np.arange(height)[:, None] >= horizon - skyline_rows[None, :]
        shore &= np.arange(height)[:, None] < horizon
        img[shore] = (45, 60, 40)
    img += rng.normal(0, 1.0, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8), float(horizon), float(far_end)


@pytest.mark.parametrize("width", [352, 1280])
def test_water_edge_takes_the_open_horizon_over_a_far_band(width):
    """With the step, the waterline is the horizon; without it, the far band's lower edge."""
    img, horizon, far_end = open_sea(width)
    wl = detect(img, "water-edge")
    off = detect(img, "water-edge", horizon_share=0.0)
    assert wl.status == off.status == "ok"
    assert not wl.model["calm"] and wl.model["horizon_columns"] == width
    assert np.median(np.abs(wl.y - horizon)) < 1.0
    assert np.median(off.y) > horizon + 0.5 * (far_end - horizon)  # what the step mends


def test_open_horizon_lifts_only_the_columns_below_it():
    img, horizon, far_end = open_sea()
    y = np.full(img.shape[1], far_end)
    y[:40] = horizon + 0.5  # already at the horizon: kept as it is
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == img.shape[1] - 40
    np.testing.assert_array_equal(rows[:40], y[:40])
    assert np.all(np.abs(rows[40:] - horizon) < 1.0)


def test_open_horizon_keeps_a_path_that_is_already_there():
    img, horizon, _ = open_sea()
    y = np.full(img.shape[1], horizon + 0.4)
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == 0 and rows is y


def test_open_horizon_refuses_a_dark_band_and_a_skyline():
    """A far coast darker than the water, or a shore whose top is not straight, stays land."""
    dark, _, far_end = open_sea(far=(40, 55, 45))
    y = np.full(dark.shape[1], far_end)
    assert open_horizon(dark, y, tol=0.01, share=0.85, gap=0.01)[1] == 0
    rng = np.random.default_rng(4)
    trees = np.repeat(rng.integers(0, 25, dark.shape[1] // 8), 8).astype(float)
    shore, _, _ = open_sea(skyline_rows=trees)
    assert open_horizon(shore, y, tol=0.01, share=0.85, gap=0.01)[1] == 0


def test_lmeds_line_ignores_a_third_of_outliers_and_takes_positions():
    x = np.arange(60) + 0.5
    rows = 0.25 * x + 7.0
    rows[10:30] = 0.0  # a mast, a gap in the sky
    assert lmeds_line(rows) == pytest.approx((0.25, 7.0))
    some = np.arange(0, 60, 3)
    assert lmeds_line(rows[some], x=x[some]) == pytest.approx((0.25, 7.0))
    with pytest.raises(ValueError, match="W >= 16"):
        lmeds_line(rows[:10])
    assert share_within(rows, 0.25 * x + 7.0, 0.5) == pytest.approx(40 / 60)


def test_horizon_parameters_are_checked():
    with pytest.raises(ValueError, match="horizon_share"):
        WaterEdgeParams(horizon_share=1.5)
    with pytest.raises(ValueError, match="horizon_tol and horizon_gap"):
        WaterEdgeParams(horizon_gap=-0.1)


def test_open_horizon_refuses_a_pale_facade_that_the_sky_mask_takes_for_sky():
    """A bright, smooth, neutral wall is "sky" to the mask, but its windows leave holes."""
    img, horizon, far_end = open_sea()
    y = np.full(img.shape[1], far_end)
    assert open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)[1] == img.shape[1]
    facade = img.copy()
    facade[: int(horizon)] = 200  # pale, neutral, smooth: what the sky mask looks for
    for top in range(6, int(horizon) - 10, 14):  # rows of dark windows
        for left in range(4, img.shape[1] - 12, 16):
            facade[top : top + 8, left : left + 9] = (60, 70, 80)
    assert open_horizon(facade, y, tol=0.01, share=0.85, gap=0.01)[1] == 0


def test_open_horizon_under_a_low_suns_yellow_sky(monkeypatch):
    """A yellow band of sky above the horizon (eq. 5 ~1.0) is still sky to the step."""
    import detector.horizon as horizon_module

    img, horizon, far_end = open_sea()
    low = int(horizon) - 18
    ramp = np.linspace(0.0, 1.0, int(horizon) - low)[:, None, None]
    yellow = np.array([205.0, 175.0, 112.0])  # (R + 20)(G + 15) / (B + 11)^2 ~ 2.8
    img[low : int(horizon)] = ((1 - ramp) * img[low - 1] + ramp * yellow).astype(np.uint8)
    y = np.full(img.shape[1], far_end)
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == img.shape[1] and np.all(np.abs(rows - horizon) < 1.0)
    # with line-robust's own bound (log 2) the mask stops at the yellow band
    monkeypatch.setattr(horizon_module, "SKY_MAX_CHROMA", np.log(2.0))
    monkeypatch.setattr(horizon_module, "OPEN_SKY_MAX_CHROMA", np.log(2.0))
    assert open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)[1] == 0


def test_open_horizon_under_an_orange_sky_towards_a_sun_a_few_degrees_high(monkeypatch):
    """The sky orange down to the horizon (eq. 5 ~1.8, over the stricter bound of log 3)."""
    import detector.horizon as horizon_module

    img, horizon, far_end = open_sea()
    sky = slice(0, int(horizon))
    ramp = np.linspace(0.0, 1.0, int(horizon))[:, None, None] ** 2  # orange towards the sea
    orange = np.array([235.0, 140.0, 70.0])  # (R + 20)(G + 15) / (B + 11)^2 ~ 6.0
    img[sky] = ((1 - ramp) * img[sky] + ramp * orange).astype(np.uint8)
    y = np.full(img.shape[1], far_end)
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == img.shape[1] and np.all(np.abs(rows - horizon) < 1.0)
    # on the stricter mask the sky ends 7 rows up, over the tolerance of 3: not on the line
    monkeypatch.setattr(horizon_module, "OPEN_SKY_MAX_CHROMA", horizon_module.SKY_MAX_CHROMA)
    assert open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)[1] == 0


def test_open_horizon_where_the_sky_mask_runs_on_into_glitter():
    """Warm glitter under the sun joins the sky in a third of the columns: still open."""
    img, horizon, far_end = open_sea()
    # as bright as the sky at the horizon (so the mask runs on into it), smooth, and too
    # warm for line-robust's own mask (eq. (5) ~1.3 > log 2), which stops at the horizon
    glitter = np.array([215.0, 175.0, 100.0])
    img[int(horizon) : int(far_end) + 20, 120:240] = glitter
    y = np.full(img.shape[1], far_end)
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == img.shape[1] and np.all(np.abs(rows - horizon) < 1.0)


def test_open_horizon_keeps_a_boat_whose_beige_cabin_joins_the_sky():
    """In a stretch, a cabin that the looser mask (log 8) takes for sky keeps its columns."""
    img, horizon, far_end = open_sea()
    y = np.full(img.shape[1], horizon + 0.4)
    y[200:280] = far_end
    boat = img.copy()
    top = int(horizon)
    boat[top - 8 : top, 205:225] = (225, 170, 95)  # beige: eq. (5) ~1.4, between the bounds
    boat[top : top + 6, 200:240] = (40, 70, 45)  # a dark green hull, below the horizon
    rows, n = open_horizon(boat, y, tol=0.01, share=0.85, gap=0.01)
    assert n > 0  # the rest of the stretch takes the line
    np.testing.assert_array_equal(rows[205:225], y[205:225])


def test_open_horizon_lifts_a_stretch_of_a_path_that_is_mostly_there():
    # the path is at the horizon in 252 of 352 columns (the median column) and at the far
    # band's lower edge in a stretch of 80 and in one of 6 (under the run of 3 % of the
    # width, ~11 columns): the wide stretch takes the line, the narrow one stays
    img, horizon, far_end = open_sea()
    y = np.full(img.shape[1], horizon + 0.4)
    y[200:280], y[100:106] = far_end, far_end
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == 80
    assert np.all(np.abs(rows[200:280] - horizon) < 1.0)
    np.testing.assert_array_equal(rows[100:106], y[100:106])
    np.testing.assert_array_equal(rows[:200], y[:200])
    # the columns under something standing on the horizon (the sky ends above the line
    # there: a boat or a buoy nearer than the horizon) keep their rows
    boat = img.copy()
    boat[int(horizon) - 12 : int(horizon), 200:240] = (60, 50, 40)
    rows, n = open_horizon(boat, y, tol=0.01, share=0.85, gap=0.01)
    assert 36 <= n <= 40  # the sky mask's 1 px blur takes a column or two by the hull
    np.testing.assert_array_equal(rows[200:240], y[200:240])
    assert np.all(np.abs(rows[244:280] - horizon) < 1.0)


def test_open_horizon_keeps_a_hull_whose_top_is_below_the_horizon():
    """A boat nearer than the horizon, lower than it: the sky reaches the line above it.

    Only the hull's colour tells it from the far band, column by column: the rows it
    would give to the water are darker than the water under the path.
    """
    img, horizon, far_end = open_sea()
    top = int(horizon) + 4
    img[top : int(far_end), 200:230] = (40, 45, 42)  # a dark hull from 4 rows under the line
    y = np.full(img.shape[1], horizon + 0.4)
    y[150:280] = far_end  # a stretch of far band, the hull in its middle
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    np.testing.assert_array_equal(rows[200:230], y[200:230])
    assert np.all(np.abs(rows[150:198] - horizon) < 1.0)
    assert np.all(np.abs(rows[232:280] - horizon) < 1.0)
    assert n >= 130 - 30 - 4


def test_a_wide_frame_is_tested_on_a_copy_and_takes_the_line_in_full():
    """A soft frame 1920 px wide (upscaled): the step runs on a 704 px copy.

    On the full frame the tests are in pixels (the sky mask's gradient, ``line-robust``'s
    windows), and the step did not fire on this one; on the copy it does, and the rows
    it gives the full frame are the horizon's.
    """
    img, horizon, far_end = open_sea(352)
    big = cv2.resize(img, (1920, round(img.shape[0] * 1920 / 352)), interpolation=cv2.INTER_LINEAR)
    zoom = big.shape[0] / img.shape[0]
    y = np.full(big.shape[1], far_end * zoom)
    y[:300] = (horizon + 0.1) * zoom  # already there: kept
    rows, n = open_horizon(big, y, tol=0.01, share=0.85, gap=0.01)
    assert n == big.shape[1] - 300
    np.testing.assert_array_equal(rows[:300], y[:300])
    assert np.median(np.abs(rows[300:] - horizon * zoom)) < 1.0


def _runs(mask: np.ndarray) -> list[tuple[int, int]]:
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_column_test_keeps_or_refuses_whole_stretches(seed):
    """A far band near the darkness threshold, textured column by column.

    Where the whole path is below the line, the columns that keep their rows and those
    that take the line come in runs at least 1 % of the width wide (7 at 704), not in
    single columns of the far band's full depth.
    """
    img, horizon, far_end = open_sea(704, far=(90, 104, 118), seed=seed)
    rng = np.random.default_rng(seed + 10)
    band = img[int(horizon) + 1 : int(far_end)].astype(float)
    band += rng.normal(0, 6, (1, img.shape[1], 1))
    img[int(horizon) + 1 : int(far_end)] = np.clip(band, 0, 255).astype(np.uint8)
    y = np.full(img.shape[1], far_end)
    rows, n = open_horizon(img, y, tol=0.01, share=0.7, gap=0.01)
    lifted = rows != y
    for start, stop in _runs(lifted) + _runs(~lifted):
        assert stop - start >= 7 or (start, stop) == (0, img.shape[1])


def test_a_wide_short_frame_is_tested_as_it_is():
    """1920 x 60: a 704 px copy would be 22 rows, too few for ``line-robust``."""
    img, horizon, far_end = open_sea(352)
    wide = cv2.resize(img, (1920, 60), interpolation=cv2.INTER_AREA)
    zoom = 60 / img.shape[0]
    rows, n = open_horizon(wide, np.full(1920, far_end * zoom), tol=0.01, share=0.85, gap=0.01)
    assert n == 1920 and np.median(np.abs(rows - horizon * zoom)) < 0.5


def test_open_horizon_refuses_an_edge_up_in_the_sky():
    """A colour edge high in an orange sky is no horizon, though the sky runs on below it."""
    img, horizon, far_end = open_sea()
    img[12:28] = (215, 175, 120)  # eq. (5) ~1.0
    img[28 : int(horizon)] = (235, 150, 75)  # ~1.7: line-robust takes the edge at row 12
    y = np.full(img.shape[1], far_end)
    assert open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)[1] == 0


def test_a_stretch_under_warm_glitter_takes_the_line():
    """The looser mask runs on into the glitter; the stricter one ends on the horizon there."""
    img, horizon, far_end = open_sea()
    img[int(horizon) : int(far_end) + 20, 120:240] = (215, 175, 100)
    y = np.full(img.shape[1], horizon + 0.4)
    y[120:240] = far_end
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == 120 and np.all(np.abs(rows[120:240] - horizon) < 1.0)


def test_a_stretch_under_an_orange_sky_takes_the_line(monkeypatch):
    """The stretch's columns follow the looser mask where it differs over a wide run."""
    import detector.horizon as horizon_module

    img, horizon, far_end = open_sea()
    sky = slice(0, int(horizon))
    ramp = np.linspace(0.0, 1.0, int(horizon))[:, None, None] ** 2
    img[sky] = ((1 - ramp) * img[sky] + ramp * np.array([235.0, 140.0, 70.0])).astype(np.uint8)
    y = np.full(img.shape[1], horizon + 0.4)
    y[150:250] = far_end
    rows, n = open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)
    assert n == 100 and np.all(np.abs(rows[150:250] - horizon) < 1.0)
    monkeypatch.setattr(horizon_module, "OPEN_SKY_RUN_FRAC", 10.0)  # no run is that wide
    assert open_horizon(img, y, tol=0.01, share=0.85, gap=0.01)[1] == 0
