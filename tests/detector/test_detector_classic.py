"""Classic peers: per-column Otsu boundary, Canny + Hough line."""

import math

import cv2
import numpy as np
import pytest

from detector import detect
from detector.classic import column_otsu, dark_run_boundary, hough_to_line
from detector.synthetic import make_scene


def mean_error(y, truth):
    return float(np.nanmean(np.abs(y - truth)))


def test_column_otsu_on_two_levels():
    g = np.full((20, 3), 50.0)
    g[:12] = 200.0
    g[:, 2] = 90.0  # one flat column
    t, sep = column_otsu(g)
    assert 50 < t[0] <= 200 and t[0] == t[1]
    assert sep[:2] == pytest.approx([150.0, 150.0])
    assert sep[2] == 0.0


def test_dark_run_boundary():
    dark = np.array([[0, 0, 1], [0, 1, 1], [1, 0, 1], [1, 1, 0], [1, 1, 0], [0, 1, 0]], dtype=bool)
    rows, length = dark_run_boundary(dark)
    # column 0: run rows 2-4; column 1: runs at 1 (length 1) and 3-5 (length 3);
    # column 2: run 0-2 starts at the top
    assert rows.tolist() == [2, 3, 0]
    assert length.tolist() == [3, 3, 3]


def test_otsu_column_on_a_two_region_image():
    sc = make_scene(
        160,
        320,
        slope=0.1,
        waterline_row=80,
        sky_fraction=0,
        shadow_length=None,
        noise_sigma=4,
        seed=1,
    )
    wl = detect(sc.image, "otsu-column")
    assert wl.ok and np.isfinite(wl.y).mean() > 0.95
    # integer row boundaries: at most 0.5 px of quantisation plus noise
    assert mean_error(wl.y, sc.waterline) <= 0.6


def test_hough_to_line_conversion():
    # horizontal: rho = 40 in OpenCV's pixel-centre coordinates is y = 40.5 here
    a, b = hough_to_line(40.0, math.pi / 2)
    assert a == pytest.approx(0.0, abs=1e-12) and b == pytest.approx(40.5)
    # theta = 100 deg, rho = 50: the OpenCV point (0, 50 / sin(100 deg)) is pixel-centre
    # coordinates; in continuous coordinates it is shifted by (0.5, 0.5)
    theta = math.radians(100.0)
    a, b = hough_to_line(50.0, theta)
    y_cv = 50.0 / math.sin(theta)
    assert a * 0.5 + b == pytest.approx(y_cv + 0.5)
    assert a == pytest.approx(-1.0 / math.tan(theta))


def test_canny_hough_on_a_tilted_edge():
    sc = make_scene(
        160,
        320,
        slope=0.1,
        waterline_row=80,
        sky_fraction=0,
        shadow_length=None,
        noise_sigma=4,
        seed=1,
    )
    wl = detect(sc.image, "canny-hough")
    assert wl.ok and wl.model["a"] == pytest.approx(0.1, abs=0.01)
    # Canny marks the pixel on one side of the edge: up to ~0.5 px of bias
    assert mean_error(wl.y, sc.waterline) <= 1.0


def test_canny_threshold_follows_the_gradients_not_the_brightness():
    # a dark frame under a bright sky band: bank 20, water 50 gray levels. Otsu's
    # intensity threshold (~94 here) used as Canny's gradient threshold loses the
    # waterline's edge; the gradient quantile (floored at 40) keeps it
    rng = np.random.default_rng(2)
    img = np.zeros((160, 320, 3))
    img[:30] = 220
    img[30:90] = 20
    img[90:] = 50
    img = np.clip(np.rint(img + 1.5 * rng.standard_normal(img.shape)), 0, 255).astype(np.uint8)
    gray = cv2.GaussianBlur(cv2.cvtColor(img, cv2.COLOR_RGB2GRAY), (0, 0), 1.5)
    otsu = cv2.threshold(gray, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)[0]
    assert otsu > 80
    old = detect(img, "canny-hough", canny_high=otsu).diagnostics["edges"]
    new = detect(img, "canny-hough")
    assert new.model["canny_high"] == 40.0  # the 70 % quantile is below the floor
    assert (old[87:93] > 0).sum() == 0 and (new.diagnostics["edges"][87:93] > 0).sum() >= 300
    wl = detect(img[40:], "canny-hough")  # without the sky band only the waterline is left
    assert wl.ok and abs(np.nanmedian(wl.y) - 50.0) <= 1.0


def test_classic_methods_without_structure():
    flat = np.full((40, 60, 3), 120, dtype=np.uint8)
    assert detect(flat, "canny-hough").reason == "Canny found no edges"
    assert "two-class boundary" in detect(flat, "otsu-column").reason
    noise = np.random.default_rng(0).integers(0, 256, (120, 200, 3), dtype=np.uint8)
    assert not detect(noise, "otsu-column").ok
    assert not detect(noise, "canny-hough").ok


@pytest.mark.parametrize("method", ["canny-hough", "otsu-column"])
def test_classic_peers_behave_alike_at_any_resolution(method):
    """One shoreline at 512x288 and the same image enlarged to 1920x1080: same line.

    Before the pixel lengths (blur, Hough distance step, fit band, column jump)
    were scaled with the image height, ``canny-hough`` found no line on 5 of 6
    such scenes at 1920x1080. Tolerance: 1 row at 288 rows.
    """
    for seed in range(3):
        small = make_scene(288, 512, slope=0.01 * (seed - 1), seed=seed, shadow_length=None).image
        big = cv2.resize(small, (1920, 1080), interpolation=cv2.INTER_LINEAR)
        rows = {}
        for image in (small, big):
            h, w = image.shape[:2]
            wl = detect(image, method=method)
            assert wl.status == "ok", (h, wl.reason)
            x = np.array([0.25, 0.5, 0.75])
            rows[h] = np.interp(x * w, np.arange(w) + 0.5, wl.y) / h
        np.testing.assert_allclose(rows[1080], rows[288], atol=1.0 / 288)
