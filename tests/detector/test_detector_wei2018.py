"""Wei & He 2018: the gradient flow (eqs. 11, 15) and the whole pipeline, with ablations."""

import numpy as np
import pytest

from detector import detect
from detector.energy import evaluate, line_rows
from detector.pipeline import segment
from detector.synthetic import make_scene
from detector.wei2018 import (
    Wei2018Params,
    default_start,
    gradient_flow,
    normalised_gradient,
)

H, W = 144, 352


@pytest.fixture(scope="module")
def scene():
    # tilted waterline (0.06 rows per column: 21 rows across), texture, noise 5
    return make_scene(H, W, slope=0.06, waterline_row=80, noise_sigma=5, seed=7)


@pytest.fixture(scope="module")
def sums(scene):
    return segment(scene.image, Wei2018Params()).sums


def mean_error(y, truth):
    return float(np.nanmean(np.abs(y - truth)))


@pytest.mark.parametrize(
    "a0, b0",
    [(0.0, 50.0), (0.0, 110.0), (0.1, 40.0), (-0.05, 100.0)],
    ids=["above", "below", "tilted-above", "tilted-below"],
)
def test_flow_converges_to_the_line_from_reasonable_starts(scene, sums, a0, b0):
    # starts up to 30 rows and 0.16 of slope away, all inside the segmented domain
    flow = gradient_flow(sums, a0, b0)
    assert flow.converged and flow.iterations < 500
    assert flow.energy <= flow.energy_start
    # the edge is area-sampled, so sub-pixel accuracy is expected: observed ~0.005 px,
    # bounded here by the 0.09 px discretisation bias of the energy plus noise
    assert mean_error(line_rows(flow.a, flow.b, W), scene.waterline) <= 0.1


def test_flow_stop_rule_and_iteration_cap(sums):
    capped = gradient_flow(sums, 0.0, 40.0, max_iter=5)
    assert capped.iterations == 5 and not capped.converged
    loose = gradient_flow(sums, 0.0, 40.0, epsilon=0.5)
    tight = gradient_flow(sums, 0.0, 40.0, epsilon=1e-4)
    assert loose.iterations < tight.iterations
    assert tight.energy <= loose.energy


def test_flow_direction_follows_eq11(sums, scene):
    # a line in the bright bank (pixels on it look like R_u) must move down (dE/db < 0),
    # a line in the dark shadow must move up
    for y0, sign in ((60.0, -1.0), (95.0, 1.0)):
        y = np.full(W, y0) + 0.06 * (np.arange(W) - W / 2)
        _, c_u, c_d, i_line, m_line = evaluate(sums, y)
        g_a, g_b = normalised_gradient(i_line, m_line, c_u, c_d)
        assert np.sign(g_b) == sign and abs(g_b) > 0.5 and abs(g_a) <= 1.0


def test_default_start_is_the_median_row_of_the_domain():
    dom = np.zeros((20, 16), bool)
    dom[10:] = True
    assert default_start(dom) == (0.0, 15.0)
    assert default_start(np.zeros((20, 16), bool)) == (0.0, 10.0)


def test_pipeline_finds_the_tilted_waterline(scene):
    wl = detect(scene.image, "wei2018")
    assert wl.ok and wl.reason == ""
    assert mean_error(wl.y, scene.waterline) <= 0.1
    m = wl.model
    assert m["a"] == pytest.approx(0.06, abs=0.002)
    assert m["converged"] and m["energy"] <= m["energy_L0"]
    assert m["threshold"] is not None and not m["whole_image"]
    assert m["c_u"] > m["c_d"]
    assert all(0.25 <= r <= 4.0 for r in m["shadow_ratio"])


def test_start_in_the_background_is_a_trap(scene):
    # L0 inside the removed sky: eq. (11) has no support there, the flow cannot move
    wl = detect(scene.image, "wei2018", L0=(0.0, 5.0))
    assert not wl.ok and wl.model["iterations"] == 1
    assert "holds 0 px" in wl.reason


def test_no_shadow_stops_the_method(scene):
    flat = make_scene(H, W, slope=0.06, waterline_row=80, noise_sigma=5, seed=7, shadow_length=0)
    for method in ("wei2018", "wei2018-gray", "wei2018-strict", "wei2018-gray-strict"):
        wl = detect(flat.image, method)
        assert wl.status == "no_waterline" and "shadow" in wl.reason
        assert np.isnan(wl.y).all()
    # the paper's flow stops before the energy: no line was ever fitted
    wl = detect(flat.image, "wei2018")
    assert "stops after preprocessing" in wl.reason and "a" not in wl.model
    assert wl.model["shadow_candidates"] >= 1 and wl.model["shadow_verified"] == 0
    assert "shadow" in detect(flat.image, "wei2018-hsv-strict").reason


def test_both_readings_share_the_flow_and_eps1_gates_the_paper_flow(scene):
    # where eq. (6) passes both before and after the energy, the two readings return the
    # same line (one flow); where a strict veto and the paper's flow differ is tested on
    # the mirror scene (test_detector_robust). eps1 above every candidate's d/R stops
    # the paper's flow before any line is fitted.
    paper = detect(scene.image, "wei2018")
    strict = detect(scene.image, "wei2018-strict")
    assert paper.ok and strict.ok and paper.model["shadow_verified"] >= 1
    np.testing.assert_array_equal(strict.y, paper.y)
    ratio = max(paper.model["candidate_ratio"])
    gated = detect(scene.image, "wei2018", eps1=ratio + 0.1, eps2=ratio + 5.0)
    assert not gated.ok and "stops after preprocessing" in gated.reason and "a" not in gated.model


def test_paper_fallback_whole_image_without_clear_trough():
    # no sky, shadow down to the bottom: one histogram mode, so the whole image is searched
    sc = make_scene(H, W, slope=-0.04, sky_fraction=0.0, shadow_length=None, noise_sigma=5, seed=3)
    wl = detect(sc.image, "wei2018")
    assert wl.model["whole_image"] and wl.model["threshold"] is None
    assert wl.ok and mean_error(wl.y, sc.waterline) <= 0.1


def test_ablations_are_the_same_method_with_one_step_swapped(scene):
    gray = detect(scene.image, "wei2018-gray")
    hsv = detect(scene.image, "wei2018-hsv")
    assert gray.params["background"] == "gray" and gray.params["shadow_test"] == "tam"
    assert hsv.params["background"] == "intrinsic" and hsv.params["shadow_test"] == "hsv"
    # the gray threshold removes the sky but not the lit water (as bright as the bank in
    # gray), so the domain keeps both edges of the shadow band: as a veto of the final
    # line eq. (6) rejects it (-strict); in the paper's flow the shadow is verified
    # first and the line lands on the upper edge, less precisely than with the
    # intrinsic image (observed 0.33 px against 0.006 px)
    strict = detect(scene.image, "wei2018-gray-strict")
    assert strict.model["threshold"] is not None and not strict.ok
    assert gray.ok and gray.model["shadow_verified"] >= 1
    full = detect(scene.image, "wei2018")
    assert mean_error(full.y, scene.waterline) < mean_error(gray.y, scene.waterline) <= 0.5
    # HSV detection segments this clean synthetic shadow well (the paper's failure
    # needs self-shadows and reflections); the line is then the binary mask's edge
    assert hsv.ok and mean_error(hsv.y, scene.waterline) <= 1.0
    assert hsv.model["hsv_shadow_contrast"] > 0.8  # shadow share below minus above
