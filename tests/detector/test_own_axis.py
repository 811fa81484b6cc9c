"""``water-edge`` on calm water: an object's own mirror axis, and the band evidence capped there."""

import numpy as np
import pytest

from detector.corridor import corridor_mask, own_axis_rows
from detector.water_edge import _capped_at_own_axis


def ncc_tables():
    """3 columns, mirror line at boundary 20. Column 0: a bank, its NCC peak on the line;
    column 1: a hull whose own axis at 30 peaks both NCCs (0.9 and 0.7) above the line's
    0.6; column 2: the per-column NCC alone peaks at 30 (a uniform hull's reflection
    edge), and the 2-D NCC does not confirm it."""
    ncc = np.zeros((61, 3))
    ncc[20, :] = [0.9, 0.6, 0.6]
    ncc[30, 1:] = 0.9
    ncc_2d = np.zeros_like(ncc)
    ncc_2d[31, 1] = 0.7  # within 2 rows of the peak
    ncc_2d[30, 2] = 0.3
    return ncc, ncc_2d, np.full(3, 20.0)


def calm_corridor(ncc, ncc_2d, line, half_rows, reach_rows, min_ncc):
    """The calm corridor as :func:`detector.mirror.calm_water_test` builds it."""
    own = own_axis_rows(ncc, ncc_2d, line, half_rows, reach_rows, min_ncc)
    return corridor_mask(ncc.shape, line, half_rows, own)


def test_own_axis_rows_marks_only_a_confirmed_axis_below_the_corridor():
    ncc, ncc_2d, line = ncc_tables()
    assert own_axis_rows(ncc, ncc_2d, line, 4.0, 15.0, 0.5).tolist() == [-1, 30, -1]
    # beyond the reach, or a reach inside the band: no axis
    assert own_axis_rows(ncc, ncc_2d, line, 4.0, 9.0, 0.5).tolist() == [-1, -1, -1]
    assert own_axis_rows(ncc, ncc_2d, line, 4.0, 4.0, 0.5).tolist() == [-1, -1, -1]
    # an axis that does not beat the line's NCC by the margin
    weaker = ncc.copy()
    weaker[20, 1] = 0.88
    assert own_axis_rows(weaker, ncc_2d, line, 4.0, 15.0, 0.5).tolist() == [-1, -1, -1]
    with pytest.raises(ValueError, match="differ"):
        own_axis_rows(ncc, ncc_2d[:, :2], line, 4.0, 15.0, 0.5)


def test_the_calm_corridor_reaches_down_to_an_own_mirror_axis():
    ncc, ncc_2d, line = ncc_tables()
    corridor = calm_corridor(ncc, ncc_2d, line, 4.0, 15.0, 0.5)
    band = np.abs(np.arange(61) - 20.0) <= 4.0
    assert np.array_equal(corridor[:, 0], band) and np.array_equal(corridor[:, 2], band)
    # column 1: the band, then down to 2 rows under the own axis
    assert np.array_equal(np.flatnonzero(corridor[:, 1]), np.arange(16, 33))
    # an axis beyond the reach, or one that does not beat the band's NCC, extends nothing
    assert np.array_equal(calm_corridor(ncc, ncc_2d, line, 4.0, 9.0, 0.5)[:, 1], band)
    ncc[20, 1] = 0.88
    assert np.array_equal(calm_corridor(ncc, ncc_2d, line, 4.0, 15.0, 0.5)[:, 1], band)
    with pytest.raises(ValueError, match="differ"):
        calm_corridor(ncc, ncc_2d[:, :2], line, 4.0, 15.0, 0.5)


def test_band_evidence_is_capped_at_the_own_axis():
    # column 1: the hull was taught as water, so an edge near the line (20) above it has more
    # band evidence (10) than the hull's foot (4), more than the mirror term gives back
    ncc, ncc_2d, line = ncc_tables()
    bands = np.zeros((61, 3))
    bands[20, :] = 10.0
    bands[30, :] = 4.0
    mirror_term = 2.0 * 3.0 * ncc  # weight times a unit of band evidence
    own = own_axis_rows(ncc, ncc_2d, line, 4.0, 15.0, 0.5)
    capped = _capped_at_own_axis(bands, own)
    assert np.argmax((bands + mirror_term)[:, 1]) == 20
    assert np.argmax((capped + mirror_term)[:, 1]) == 30  # the mirror decides there
    assert capped[30, 1] == 4.0 and capped[20, 1] == 4.0  # the foot keeps its own evidence
    # columns without an axis, and the input, are left alone
    assert np.array_equal(capped[:, [0, 2]], bands[:, [0, 2]])
    assert bands[20, 1] == 10.0
    assert _capped_at_own_axis(bands, np.full(3, -1)) is bands
