"""Eq. (9) on prefix sums against hand values and brute-force integration."""

import numpy as np
import pytest

from detector.energy import (
    boundary_energy,
    column_integrals,
    column_sums,
    line_energy,
    line_rows,
    lines_energy,
    row_sums,
    sample_on_boundary,
    step_costs,
)


def brute_force(intensity, domain, y, n=2000):
    """Eq. (9) by midpoint sums on a fine grid of the linearly interpolated columns."""
    h, w = intensity.shape
    t = (np.arange(h * n) + 0.5) / n
    centres = np.arange(h) + 0.5
    cols = []
    for j in range(w):
        jj = np.interp(t, centres, intensity[:, j] * domain[:, j])
        mm = np.interp(t, centres, domain[:, j].astype(float))
        cols.append((jj, mm, t < y[j]))
    a_u = sum(jj[up].sum() for jj, _, up in cols) / n
    n_u = sum(mm[up].sum() for _, mm, up in cols) / n
    a_d = sum(jj[~up].sum() for jj, _, up in cols) / n
    n_d = sum(mm[~up].sum() for _, mm, up in cols) / n
    c_u, c_d = a_u / n_u, a_d / n_d
    e = 0.0
    for jj, mm, up in cols:
        val = np.divide(jj, mm, out=np.zeros_like(jj), where=mm > 0)
        e += (mm * (val - np.where(up, c_u, c_d)) ** 2).sum() / n
    return e, c_u, c_d


def test_hand_computed_split():
    # column [100, 100, 20, 20], split at y = 2: the profile is 100 on [0, 1.5], a ramp
    # to 20 on [1.5, 2.5], 20 on [2.5, 4]. Above: int I = 150 + 40 = 190 -> c_u = 95;
    # int (I - 95)^2 = 1.5 * 25 + int_0^0.5 (5 - 80 u)^2 du = 37.5 + 179.1667. Below is
    # the mirror image (c_d = 25). E = 433.333 per column, three columns.
    img = np.array([[100.0], [100.0], [20.0], [20.0]]) * np.ones((1, 3))
    e, c_u, c_d = boundary_energy(column_sums(img), np.full(3, 2.0))
    assert c_u == pytest.approx(95.0) and c_d == pytest.approx(25.0)
    assert e == pytest.approx(3 * 433.3333333, rel=1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_prefix_sums_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    h, w = 12, 5
    img = np.round(rng.uniform(0, 255, (h, w)) * 8) / 8  # exact in float32, as I_s is
    dom = rng.uniform(size=(h, w)) > 0.3
    dom[:, 0] = True
    # split rows on the sampling grid (multiples of 1/2000), so no sample straddles
    # a split and the midpoint sums are O(1/n^2) accurate
    y = np.round(rng.uniform(0, h, w) * 2000) / 2000
    y[1] = 0.0  # nothing above in this column
    y[2] = h  # nothing below
    got = boundary_energy(column_sums(img, dom), y)
    want = brute_force(img, dom, y, n=2000)
    assert got == pytest.approx(want, rel=1e-7)


def test_line_helpers_agree():
    rng = np.random.default_rng(3)
    img = rng.uniform(0, 255, (20, 30))
    cs = column_sums(img)
    a, b = 0.2, 4.0
    e1 = line_energy(cs, a, b)[0]
    e2 = boundary_energy(cs, line_rows(a, b, 30))[0]
    e3 = lines_energy(cs, np.array([b, 1.0]), np.array([b + 30 * a, 2.0]), chunk=1)[0]
    assert e1 == e2 == pytest.approx(e3, rel=1e-12)
    assert line_rows(a, b, 3) == pytest.approx([4.1, 4.3, 4.5])


def test_step_edge_minimiser_within_the_stated_bias():
    # area-sampled edge at 20 + f: the minimiser sits where the interpolated profile
    # crosses (c_u + c_d) / 2, off by at most 3/2 - sqrt(2) = 0.086 px when c_u, c_d are
    # the plateaus; with 20-row regions the means include part of the ramp: <= 0.09
    ys = np.arange(18.0, 23.0, 0.0005)
    for f in (0.0, 0.1, 0.29, 0.5, 0.71, 0.9):
        img = np.full((40, 3), 50.0)
        img[:20] = 200.0
        img[20] = 200.0 * f + 50.0 * (1 - f)
        cs = column_sums(img)
        e = lines_energy(cs, ys, ys)
        assert abs(ys[np.argmin(e)] - (20 + f)) <= 0.09


def test_sampling_on_the_boundary_interpolates_pixel_centres():
    img = np.arange(16, dtype=float)[:, None] * np.ones((1, 4)) * 10.0
    dom = np.ones((16, 4), bool)
    dom[5, 3] = False
    cs = column_sums(img, dom)
    i_line, m_line = sample_on_boundary(cs, np.array([2.5, 3.0, 0.1, 5.0]))
    # centre of row 2 -> 20; halfway between rows 2 and 3 -> 25; top half-pixel -> 0
    assert i_line[:3] == pytest.approx([20.0, 25.0, 0.0])
    # column 3 at y = 5: halfway between row 4 (in) and row 5 (out): weight 1/2, value
    # of the in-domain neighbour only
    assert m_line[3] == pytest.approx(0.5) and i_line[3] == pytest.approx(40.0)


def test_step_costs_match_energy_differences_for_fixed_means():
    rng = np.random.default_rng(4)
    img = rng.uniform(0, 255, (10, 6))
    dom = rng.uniform(size=(10, 6)) > 0.2
    cs = column_sums(img, dom)
    c_u, c_d = 150.0, 60.0
    cost = step_costs(row_sums(cs, np.arange(6)), c_u, c_d)
    assert cost.shape == (11, 6) and np.all(cost[0] == 0)
    # per column: int_0^k m ((I - c_u)^2 - (I - c_d)^2) = 2 (c_d - c_u) A(k) + (c_u^2 - c_d^2) N(k)
    ks = np.arange(11, dtype=float)
    a, n = column_integrals(cs, np.repeat(ks[:, None], 6, axis=1))
    assert cost == pytest.approx(2 * (c_d - c_u) * a + (c_u**2 - c_d**2) * n)
    # pooled blocks are sums of their columns
    pooled = step_costs(row_sums(cs, np.array([0, 4])), c_u, c_d)
    assert pooled[:, 0] == pytest.approx(cost[:, :4].sum(axis=1))
    assert pooled[:, 1] == pytest.approx(cost[:, 4:].sum(axis=1))
