"""The waterline truth rule for annotated masks (DESIGN.md, "Truth from a mask")."""

import numpy as np
import pytest

from groundtruth.mask_truth import default_speck_px, remove_specks, waterline_from_mask


def _mask(h=40, w=30, top=20):
    m = np.zeros((h, w), bool)
    m[top:] = True
    return m


def test_straight_shore_boundary_on_top_edge_of_first_water_row():
    y = waterline_from_mask(_mask(top=20))
    np.testing.assert_array_equal(y, np.full(30, 20.0))


def test_boat_on_the_waterline_bends_the_line():
    m = _mask(top=20)
    m[20:26, 10:15] = False  # a hull joined to the bank above the water
    y = waterline_from_mask(m)
    assert np.all(y[10:15] == 26.0)
    assert np.all(y[:10] == 20.0) and np.all(y[15:] == 20.0)


def test_floating_object_is_followed_when_large_and_filled_when_a_speck():
    m = _mask(top=10)
    m[25:31, 5:12] = False  # a 42 px buoy inside the water, below the shore
    m[35, 20] = False  # a 1 px annotation hole
    y = waterline_from_mask(m)
    assert np.all(y[5:12] == 31.0)  # the lowest run of water ends under the buoy
    assert y[20] == 10.0  # the speck is ignored
    y0 = waterline_from_mask(m, speck_px=0)
    assert y0[20] == 36.0  # without cleaning the hole counts


def test_columns_without_water_and_water_reaching_the_top_are_null():
    m = _mask(top=20)
    m[:, 0:3] = False  # no water
    m[:, 27:] = True  # water up to the top row
    y = waterline_from_mask(m)
    assert np.all(np.isnan(y[0:3])) and np.all(np.isnan(y[27:]))
    assert np.all(y[3:27] == 20.0)


def test_water_specks_in_the_bank_are_ignored():
    m = _mask(top=20)
    m[5:7, 4:6] = True  # 4 px of "water" in the bank
    assert remove_specks(m, 5)[5:7, 4:6].sum() == 0
    y = waterline_from_mask(m, speck_px=5)
    assert y[4] == 20.0


def test_ignore_pixels_above_the_run_make_the_column_null():
    m = _mask(top=20)
    ign = np.zeros_like(m)
    ign[18:20, 7] = True
    y = waterline_from_mask(m, ignore=ign)
    assert np.isnan(y[7]) and y[6] == 20.0


def test_default_speck_scales_with_area():
    assert default_speck_px(720, 1280) == 23
    assert default_speck_px(10, 10) == 4


def test_bad_shapes_are_refused():
    with pytest.raises(ValueError, match=r"\(H, W\)"):
        waterline_from_mask(np.zeros((3, 4, 3), bool))
    with pytest.raises(ValueError, match="differs"):
        waterline_from_mask(np.zeros((3, 4), bool), ignore=np.zeros((4, 3), bool))
