"""sweeps.energy_premise: the best straight line, and where eq. (9) puts its minimum."""

import numpy as np
import pytest

from detector import detect
from detector.synthetic import make_scene
from sweeps.energy_premise import best_line_l1, premise_check

H, W = 144, 352


def test_best_line_is_exact_on_a_line():
    x = np.arange(W) + 0.5
    a, b, err = best_line_l1(0.05 * x + 60.0)
    assert a == pytest.approx(0.05, abs=1e-6) and b == pytest.approx(60.0, abs=1e-4)
    assert err < 1e-4


def test_best_line_ignores_a_hull_as_eq16_does():
    # a hull pulls a quarter of the columns 20 px down: the eq. (16)-best line stays on
    # the other three quarters (error 0.25 * 20 = 5 px), where a least-squares fit tilts
    # and shifts towards the hull (observed 5.94 px: 0.9 px worse)
    x = np.arange(W) + 0.5
    y = 0.02 * x + 100.0
    y[40:128] += 20.0
    y[[0, 5]] = np.nan
    a, b, err = best_line_l1(y)
    assert err == pytest.approx(20.0 * 88 / (W - 2), abs=0.05)
    assert a == pytest.approx(0.02, abs=1e-3) and b == pytest.approx(100.0, abs=0.3)
    f = np.isfinite(y)
    la, lb = np.polyfit(x[f], y[f], 1)
    assert np.abs(la * x[f] + lb - y[f]).mean() > err + 0.5


def test_best_line_needs_two_columns():
    with pytest.raises(ValueError, match="two truth columns"):
        best_line_l1(np.r_[5.0, np.full(9, np.nan)])
    with pytest.raises(ValueError, match="shape"):
        best_line_l1(np.zeros((2, 3)))


def test_premise_holds_on_the_paper_scene():
    # lit bank above a darker cast shadow: eq. (9)'s minimum is the waterline, and the
    # flow started on it stays (moves ~0.005 px; bound: the 0.09 px energy bias)
    sc = make_scene(H, W, slope=0.06, waterline_row=80, noise_sigma=5, seed=7)
    c = premise_check(sc.image, sc.waterline)
    assert c.problem == "" and c.energy_prefers_truth
    assert c.ceiling_px < 1e-3 and c.global_px < 0.1
    assert c.oracle_moved_px < 0.1 and c.c_u > c.c_d


def _crown_scene() -> tuple[np.ndarray, np.ndarray]:
    """Sunlit crowns (rows 0-40) over a self-shadowed bank (40-80) over shadowed water.

    The paper's premise holds at the waterline (row 80: the water is darker than the
    bank), but the step from the crowns to the shadowed bank is far larger; all three
    are green enough that the intrinsic image keeps them (no background removed).
    """
    rng = np.random.default_rng(3)
    img = np.empty((H, W, 3))
    img[:40], img[40:80], img[80:] = (150, 170, 80), (40, 50, 25), (32, 40, 20)
    img += rng.normal(0.0, 2.0, img.shape)
    return np.clip(np.rint(img), 0, 255).astype(np.uint8), np.full(W, 80.0)


def test_a_larger_step_in_the_bank_wins_over_the_waterline():
    image, truth = _crown_scene()
    c = premise_check(image, truth)
    assert c.problem == "" and c.domain_fraction == 1.0
    assert c.c_u > c.c_d  # the premise holds at the truth ...
    assert not c.energy_prefers_truth  # ... but eq. (9) is far lower at the crown step
    assert c.e_global < 0.1 * c.e_truth
    assert c.global_px == pytest.approx(40.0, abs=0.5)
    # the truth is not even a local minimum: the flow started there walks to the step
    assert c.oracle_moved_px == pytest.approx(40.0, abs=0.5)
    # and wei2018 itself returns that step, as the check predicts
    wl = detect(image, method="wei2018")
    assert wl.status == "ok"
    assert float(np.mean(np.abs(wl.y - truth))) == pytest.approx(c.global_px, abs=0.5)


def test_problem_domain_is_reported_not_scored():
    flat = np.full((H, W, 3), 90, dtype=np.uint8)
    c = premise_check(flat, np.full(W, 70.0))
    assert c.problem and np.isnan(c.e_truth) and np.isnan(c.oracle_px)
    assert not c.energy_prefers_truth


def test_script_reports_a_shadowed_sample_and_skips_an_unshadowed_one(tmp_path, capsys):
    import json

    import cv2

    from tests.conftest import load_script

    image, truth = _crown_scene()
    for name, water_class in (("shadowed", 7), ("lit", 2)):
        d = tmp_path / name
        d.mkdir()
        cv2.imwrite(str(d / "image.png"), image[..., ::-1])
        shadow = np.full((H, W), 1, np.uint8)
        shadow[80:] = water_class
        cv2.imwrite(str(d / "shadow.png"), shadow)
        (d / "waterline.json").write_text(json.dumps({"y": truth.tolist()}), encoding="utf-8")
    assert load_script("energy_premise").main([str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("sample_id,coverage,wei2018_status")
    rows = [r.split(",") for r in out[1:] if r.startswith(("shadowed", "lit"))]
    assert [r[0] for r in rows] == ["shadowed"]  # the lit sample is under --min-share
    row = dict(zip(out[0].split(","), rows[0], strict=True))
    assert row["wei2018_status"] == "ok" and row["energy_prefers_truth"] == "False"
    assert float(row["wei2018_px"]) == pytest.approx(40.0, abs=0.5)
    assert "1 samples with coverage >= 0.2: wei2018 lines on 1 (100%)" in out[-1]
