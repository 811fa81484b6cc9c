"""The detector contract: registry, Waterline fields, input errors, bad-input fuzzing."""

import json
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from detector import Waterline, available_methods, detect, get_detector
from detector.synthetic import make_scene

METHODS = [
    "wei2018",
    "wei2018-gray",
    "wei2018-hsv",
    "wei2018-strict",
    "wei2018-gray-strict",
    "wei2018-hsv-strict",
    "line-global",
    "line-global-strict",
    "curve",
    "curve-strict",
    "line-robust",
    "curve-robust",
    "water-edge",
    "otsu-column",
    "canny-hough",
]
# the paper's pipeline and its variants: a lit bank over lit water is "no shadow" for
# them; line-robust / curve-robust use eq. (6) only as a soft score and see the edge
SHADOW_METHODS = METHODS[:10]


def check_contract(wl: Waterline, width: int, method: str) -> None:
    assert isinstance(wl, Waterline) and wl.method == method
    assert wl.y.dtype == np.float64 and wl.y.shape == (width,)
    assert wl.status in ("ok", "no_waterline")
    if wl.ok:
        assert wl.reason == "" and np.isfinite(wl.y).any()
    else:
        assert wl.reason and np.isnan(wl.y).all()
    assert wl.elapsed_s >= 0 and isinstance(wl.diagnostics, dict)
    text = json.dumps(wl.to_json_dict(), allow_nan=False)
    back = json.loads(text)
    assert len(back["y"]) == width and back["params"] == wl.params


def test_registry():
    # learned-synth needs its model file (make train-learned): tests/detector/test_learned_synth.py
    assert available_methods() == METHODS + ["learned-synth"]
    for name in METHODS:
        spec = get_detector(name)
        assert spec.name == name and spec.summary
    with pytest.raises(ValueError, match="unknown method 'nope'; available: wei2018"):
        get_detector("nope")


def test_result_fields_and_json():
    sc = make_scene(96, 200, slope=0.05, noise_sigma=4, seed=1)
    for name in METHODS:
        wl = detect(sc.image, name)
        check_contract(wl, 200, name)
    wl = detect(sc.image)
    assert wl.method == "wei2018" and wl.ok
    assert set(wl.model) >= {"a", "b", "c_u", "c_d", "energy", "iterations", "converged"}
    assert {"intrinsic", "background", "domain", "gray", "histogram"} <= set(wl.diagnostics)
    assert wl.params["beta"] == [25.0, 15.0, 8.0] and wl.params["offsets"] == [20.0, 15.0, 11.0]


@pytest.mark.parametrize(
    "bad, message",
    [
        ([[1, 2, 3]], "numpy ndarray"),
        (np.zeros((32, 32, 3), dtype=np.float32), "dtype must be uint8"),
        (np.zeros((32, 32), dtype=np.uint8), "shape \\(H, W, 3\\)"),
        (np.zeros((32, 32, 4), dtype=np.uint8), "4 channels"),
        (np.zeros((15, 64, 3), dtype=np.uint8), "at least 16x16"),
    ],
)
def test_bad_input_raises_one_clear_value_error(bad, message):
    for name in METHODS:
        with pytest.raises(ValueError, match=message):
            detect(bad, name)


def test_bad_parameters():
    img = np.zeros((16, 16, 3), dtype=np.uint8)
    with pytest.raises(ValueError, match="unknown parameter.*bogus"):
        detect(img, "wei2018", bogus=1)
    with pytest.raises(ValueError, match="eps1 < eps2"):
        detect(img, "wei2018", eps1=3.0, eps2=2.0)
    with pytest.raises(ValueError, match="background"):
        detect(img, "line-global", background="sky")
    # a switch takes a bool only: the string "False" would be truthy, 0 is ambiguous
    for bad in ("False", "no", 0):
        with pytest.raises(ValueError, match="'remove_sky' of method 'line-robust' must be a bool"):
            detect(img, "line-robust", remove_sky=bad)
    assert detect(img, "line-robust", remove_sky=np.bool_(False)).method == "line-robust"
    with pytest.raises(ValueError, match="L0"):
        detect(img, "wei2018", L0=(1.0,))


def bad_images():
    rng = np.random.default_rng(5)
    return {
        "all-black": np.zeros((40, 60, 3), np.uint8),
        "all-white": np.full((40, 60, 3), 255, np.uint8),
        "one-colour": np.full((33, 47, 3), (90, 130, 60), np.uint8),
        "pure-noise": rng.integers(0, 256, (96, 160, 3), dtype=np.uint8),
        "noise-16x16": rng.integers(0, 256, (16, 16, 3), dtype=np.uint8),
        # only lit water: no bank, no sky, no shadow (the waterline is above the frame)
        "no-sky-water-only": make_scene(
            96, 160, waterline_row=-10, sky_fraction=0, shadow_length=0, seed=2
        ).image,
        "no-shadow": make_scene(96, 160, shadow_length=0, seed=1).image,
    }


@pytest.mark.parametrize("case", list(bad_images()))
def test_bad_images_give_no_waterline(case):
    img = bad_images()[case]
    # the classic peers and the robust methods look for edges and mirrors, not shadows:
    # a lit bank over lit water is a boundary for them, so "no-shadow" is only required
    # of the shadow-based methods
    methods = SHADOW_METHODS if case == "no-shadow" else METHODS
    if case == "no-sky-water-only":
        # the HSV ablation in the paper's flow verifies nothing: Tsai's ratio + Otsu
        # splits the water's own smooth texture into coherent "shadow" patches, so it
        # searches and returns a line (its -strict form rejects it, tested here)
        methods = [m for m in methods if m != "wei2018-hsv"]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for name in methods:
            wl = detect(img, name)
            check_contract(wl, img.shape[1], name)
            assert wl.status == "no_waterline", (case, name)


@st.composite
def images(draw):
    h = draw(st.integers(16, 40))
    w = draw(st.integers(16, 48))
    kind = draw(st.sampled_from(["noise", "constant", "bands", "scene", "sparse"]))
    seed = draw(st.integers(0, 2**16))
    rng = np.random.default_rng(seed)
    if kind == "noise":
        return rng.integers(0, 256, (h, w, 3), dtype=np.uint8)
    if kind == "constant":
        return np.full((h, w, 3), rng.integers(0, 256, 3), dtype=np.uint8)
    if kind == "bands":  # random horizontal bands of random colours
        rows = np.sort(rng.integers(0, h, 3))
        img = np.empty((h, w, 3), np.uint8)
        for r in (0, *rows):
            img[r:] = rng.integers(0, 256, 3)
        return img
    if kind == "sparse":  # mostly black with a few saturated pixels
        img = np.zeros((h, w, 3), np.uint8)
        img[rng.uniform(size=(h, w)) < 0.05] = 255
        return img
    return make_scene(
        h,
        w,
        seed=seed,
        slope=float(rng.uniform(-1, 1)),
        waterline_row=float(rng.uniform(-5, h + 5)),
        sky_fraction=float(rng.uniform(0, 1)),
        shadow_length=float(rng.uniform(0, 20)),
        noise_sigma=float(rng.uniform(0, 40)),
        curve_amplitude=float(rng.uniform(0, 5)),
    ).image


@pytest.mark.parametrize("method", METHODS)
@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(img=images())
def test_fuzz_never_raises_or_warns(method, img):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        wl = detect(img, method)
    check_contract(wl, img.shape[1], method)
    if wl.ok:
        finite = wl.y[np.isfinite(wl.y)]
        assert finite.min() >= 0 and finite.max() <= img.shape[0]
