"""Cloud cover: the baked sky, the sun through clouds, overcast truth (scenes.clouds)."""

from __future__ import annotations

import numpy as np
import pytest

from groundtruth.shadows import SHADOW_CLASSES, shadow_maps
from groundtruth.waterline import pixel_centre_hits
from render.mitsuba_scene import load_scene
from render.renderer import render_radiance
from render.sky import baked_sky, envmap_size, texel_directions
from scenes.build import build_scene
from scenes.clouds import CloudLayer, cloud_layer, sun_through_clouds
from scenes.spec import SceneSpec

CALIB = {
    "camera": {"width_px": 88, "height_px": 36, "height_m": 1.2, "pitch_deg": 5.0},
    "sun": {"elevation_deg": 30.0, "azimuth_deg": 160.0},
    "render": {"spp": 32},
    "content": {"preset": "calibration", "params": {"bank_distance_m": 30.0}},
}


def test_layer_covers_the_asked_fraction_and_is_seeded():
    rng = np.random.default_rng(5)
    d = rng.normal(size=(20000, 3))
    d[:, 2] = np.abs(d[:, 2]) + 0.3  # upward directions, not too close to the horizon
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    for cover in (0.2, 0.6):
        spec = SceneSpec.from_dict({"seed": 3, "sky": {"cloud_cover": cover}})
        alpha = cloud_layer(spec).opacity(d)
        # 20k directions see a patch ~10 km wide of a 24 km tile: +-0.15 of the cover
        assert alpha.mean() == pytest.approx(cover, abs=0.15)
        again = cloud_layer(SceneSpec.from_dict({"seed": 3, "sky": {"cloud_cover": cover}}))
        assert np.array_equal(again.opacity(d), alpha)
    other = cloud_layer(SceneSpec.from_dict({"seed": 4, "sky": {"cloud_cover": 0.6}}))
    assert not np.array_equal(other.opacity(d), alpha)
    assert np.all(CloudLayer.of(1.0, rng).opacity(d) == 1.0)


def test_overcast_sky_follows_the_cie_distribution_and_hides_the_sun(variant):
    spec = SceneSpec.from_dict({**CALIB, "sky": {"cloud_cover": 1.0}})
    sky = baked_sky(spec, variant)
    w, h = envmap_size(variant)
    lum = sky @ np.array([0.2126, 0.7152, 0.0722])
    zenith, horizon = lum[0].mean(), lum[h // 2 - 1].mean()
    # CIE overcast: L(g) = Lz (1 + 2 sin g) / 3: zenith / horizon = 3
    assert zenith / horizon == pytest.approx(3.0, rel=0.03)
    assert np.allclose(sky[..., 0], sky[..., 2], rtol=1e-5)  # neutral grey
    assert sun_through_clouds(spec).hidden


def test_overcast_truth_has_no_shadow_at_all(variant):
    spec = SceneSpec.from_dict({**CALIB, "sky": {"cloud_cover": 1.0}})
    loaded = load_scene(spec, build_scene(spec), variant)
    classes, _ = shadow_maps(loaded, pixel_centre_hits(loaded), 16)
    present = set(np.unique(classes).tolist())
    assert present <= {SHADOW_CLASSES[k] for k in ("sky", "lit", "lit_water")}
    assert SHADOW_CLASSES["lit_water"] in present


def test_a_barely_clouded_sky_renders_like_the_clear_sunsky():
    """Envmap frame and sun disk: cover ~0 through the baked route matches the sunsky.

    Wall (sun + sky) and sky pixels within 4 % (envmap texels of 0.35 deg and
    another sampling of the sun: noise at 32 spp is ~1 % on these means).
    """
    clear = SceneSpec.from_dict(CALIB)
    clouded = SceneSpec.from_dict({**CALIB, "sky": {"cloud_cover": 1e-9}})
    assert sun_through_clouds(clouded).transmittance == 1.0
    out = []
    for spec in (clear, clouded):
        loaded = load_scene(spec, build_scene(spec), "llvm_ad_rgb")
        out.append(render_radiance(loaded, spp=64, seed=2))
    sky_rows, wall_rows = slice(0, 6), slice(14, 18)
    for rows in (sky_rows, wall_rows):
        a, b = out[0][rows].mean(axis=(0, 1)), out[1][rows].mean(axis=(0, 1))
        np.testing.assert_allclose(b, a, rtol=0.04)


def test_texel_directions_cover_the_sphere_once():
    d = texel_directions(64, 32)
    assert d.shape == (32, 64, 3)
    np.testing.assert_allclose(np.linalg.norm(d, axis=-1), 1.0)
    assert d[0, :, 2].min() > 0.99 and d[-1, :, 2].max() < -0.99
