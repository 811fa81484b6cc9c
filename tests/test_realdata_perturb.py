"""``python -m realdata.perturb``: perturbed copies of an annotated set."""

import json

import cv2
import numpy as np
import pytest

from realdata.perturb import PerturbError, main, parse_change, perturb_pair, perturb_set


def shore(height: int = 90, width: int = 160) -> tuple[np.ndarray, np.ndarray]:
    """A grey bank over blue water (rows >= 55, a hull dipping to row 70 at columns
    60-99), and its MaSTr-style mask (1 water, 0 other)."""
    rgb = np.zeros((height, width, 3), np.uint8)
    rgb[:] = (120, 120, 110)
    water = np.zeros((height, width), np.uint8)
    water[55:] = 1
    water[55:70, 60:100] = 0
    rgb[water == 1] = (40, 70, 140)
    return rgb, water


def test_geometric_changes_move_the_mask_with_the_image():
    rgb, water = shore()
    for spec in ("size:64x48", "size:200x60", "roll:5", "roll:-12"):
        out_rgb, out_mask = perturb_pair(rgb, water, [parse_change(spec)], np.random.default_rng(0))
        assert out_rgb.shape[:2] == out_mask.shape
        blue = out_rgb[..., 2] > 125  # the water's colour, away from the blended edge
        grey = out_rgb[..., 2] < 115
        assert np.mean(out_mask[blue] == 1) > 0.99 and np.mean(out_mask[grey] == 0) > 0.99
    assert perturb_pair(rgb, water, [parse_change("size:64x48")], None)[0].shape == (48, 64, 3)


def test_photometric_changes_keep_the_mask_and_do_what_they_say():
    rgb, water = shore()
    rng = np.random.default_rng(1)
    noisy, mask = perturb_pair(rgb, water, [parse_change("noise:6")], rng)
    assert np.array_equal(mask, water)
    assert np.std(noisy.astype(float) - rgb) == pytest.approx(6.0, rel=0.05)
    dark, _ = perturb_pair(rgb, water, [parse_change("exposure:-1")], None)
    linear = lambda a: (a / 255.0) ** 2.2  # noqa: E731
    assert linear(dark[0, 0]).mean() == pytest.approx(0.5 * linear(rgb[0, 0]).mean(), rel=0.02)
    warm, _ = perturb_pair(rgb, water, [parse_change("gains:1.2,1,0.8")], None)
    assert warm[0, 0, 0] > rgb[0, 0, 0] and warm[0, 0, 2] < rgb[0, 0, 2]
    blurred, _ = perturb_pair(rgb, water, [parse_change("blur:2")], None)
    assert 40 < blurred[55, 20, 2] < 140 and blurred[20, 20, 2] == rgb[20, 20, 2]  # edge only
    jpeg, _ = perturb_pair(rgb, water, [parse_change("jpeg:50")], None)
    assert 0 < np.abs(jpeg.astype(int) - rgb).mean() < 5


@pytest.mark.parametrize(
    ("spec", "match"),
    [("fog:2", "KIND:ARG"), ("blur:0", "sigma"), ("noise", "KIND:ARG"), ("noise:-1", "sigma"),
     ("jpeg:0", "quality"), ("gains:1,2", "three"), ("size:8x8", "16x16"), ("size:abc", "bad"),
     ("roll:45", "30")],
)  # fmt: skip
def test_bad_perturbations_are_named(spec, match):
    with pytest.raises(PerturbError, match=match):
        parse_change(spec)


def test_a_set_is_written_in_the_mastr_layout_and_reproducibly(tmp_path, capsys):
    src = tmp_path / "src"
    src.mkdir()
    for key in ("0001", "0002"):
        rgb, water = shore()
        cv2.imwrite(str(src / f"{key}.png"), rgb[..., ::-1])
        cv2.imwrite(str(src / f"{key}m.png"), water)
    for out in ("a", "b"):
        assert perturb_set(src, tmp_path / out, ["size:80x60", "noise:4"], seed=3) == 2
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == ["0001.png", "0001m.png", "0002.png", "0002m.png", "perturb.json"]
    for name in names[:4]:
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes()
    # each frame draws its own noise
    a1, a2 = (cv2.imread(str(tmp_path / "a" / f"{k}.png")) for k in ("0001", "0002"))
    assert not np.array_equal(a1, a2)
    recipe = json.loads((tmp_path / "a" / "perturb.json").read_text())
    assert recipe["apply"] == ["size:80x60", "noise:4"] and recipe["frames"] == 2
    assert main([str(src), str(tmp_path / "c"), "--apply", "roll:3"]) == 0
    assert main([str(src), str(tmp_path / "d"), "--apply", "noise"]) == 2
    assert main([str(tmp_path / "missing"), str(tmp_path / "e"), "--apply", "noise:2"]) == 2
    assert main([str(src), str(src), "--apply", "noise:2"]) == 2
    err = capsys.readouterr().err
    assert "KIND:ARG" in err and "not a folder" in err and "source folder" in err


def test_lars_ignore_becomes_the_mastr_id_and_other_layouts_are_refused(tmp_path):
    lars = tmp_path / "lars"
    (lars / "images").mkdir(parents=True)
    (lars / "semantic_masks").mkdir()
    rgb, water = shore()
    water[:10] = 255  # LaRS' ignore
    cv2.imwrite(str(lars / "images" / "a.jpg"), rgb[..., ::-1])
    cv2.imwrite(str(lars / "semantic_masks" / "a.png"), water)
    perturb_set(lars, tmp_path / "out", ["noise:2"])
    mask = cv2.imread(str(tmp_path / "out" / "am.png"), cv2.IMREAD_UNCHANGED)
    assert set(np.unique(mask)) == {0, 1, 4} and (mask[:10] == 4).all()
    flat = tmp_path / "generic"
    flat.mkdir()
    cv2.imwrite(str(flat / "a.png"), rgb[..., ::-1])
    cv2.imwrite(str(flat / "a_mask.png"), water)
    with pytest.raises(PerturbError, match="generic layout"):
        perturb_set(flat, tmp_path / "out2", ["noise:2"])
