"""The sky as Mitsuba emitters: a clear ``sunsky``, or one baked with the spec's clouds.

With ``sky.cloud_cover`` = 0 the scene has one ``sunsky`` emitter, as before.
With clouds, the sky is an ``envmap`` baked here from :mod:`scenes.clouds`:
each texel is the clear Hosek-Wilkie sky (Mitsuba's own ``sunsky`` with the
sun switched off, evaluated in the texel's direction) covered by the cloud
layer's opacity, over a cloud radiance with the CIE overcast distribution.
A scene holds one environment emitter only, so with clouds the direct sun is
a distant emissive disk (``SUN_DISK_DISTANCE_M`` away, subtending the sun's
apparent diameter, uniform radiance: Mitsuba's own sun, the sunsky
evaluated at the sun, dimmed by the clouds' transmittance there and widened
by them, see :func:`scenes.clouds.sun_through_clouds`). It casts the same
umbra and penumbra as the sunsky's sun. Ground truth treats the disk as sky
(its shape id is ``SUN_DISK_ID``). A hidden sun, or one below the horizon,
is left out.

Cloud brightness: the overcast zenith luminance ``Lz`` is set so that the
overcast sky's horizontal illuminance ``7 pi Lz / 9`` (the integral of the
CIE overcast distribution) is ``OVERCAST_FRACTION`` of what the clear sun and
sky would give at that sun elevation (overcast daylight is typically a fifth
to a half of clear daylight); the sunlit clouds of a broken sky are uniform, with the
luminance of a sky giving ``BROKEN_CLOUD_FRACTION`` of the clear
illuminance, which makes them brighter than the blue sky between them.
Colour: neutral (clouds scatter all wavelengths alike). These two fractions
are model choices, not measurements.

The envmap's frame was measured (a bitmap that encodes its own texel
coordinates, evaluated in known directions): with ``to_world`` a +90 deg
rotation about x, texel ``(u, v)`` looks along zenith angle ``pi v`` and
world azimuth ``atan2(y, x) = 2 pi (1/4 - u)`` (the seam u = 0 is +Y, so probe
both sides of it).
"""

from __future__ import annotations

import math

import numpy as np

from render.backend import is_vectorised, mitsuba
from render.sensor import LUMA
from scenes.clouds import cloud_layer, overcast_luminance, sun_through_clouds
from scenes.spec import SceneSpec

OVERCAST_FRACTION = 0.3
#: Sunlit clouds of a broken sky are brighter than an overcast deck.
BROKEN_CLOUD_FRACTION = 0.8
SUN_DISK_ID = "sun_disk"
SUN_DISK_DISTANCE_M = 1.0e5


def sunsky_dict(spec: SceneSpec) -> dict:
    """Mitsuba ``sunsky``: local frame Z up, ``sun_direction`` towards the sun."""
    return {
        "type": "sunsky",
        "sun_direction": [float(v) for v in spec.sun_direction()],
        "turbidity": spec.sky.turbidity,
        "albedo": spec.sky.ground_albedo,
        "sun_scale": spec.sun.intensity_scale,
        "sky_scale": spec.sky.intensity_scale,
        "sun_aperture": spec.sun.angular_diameter_deg,
    }


def envmap_size(variant: str) -> tuple[int, int]:
    """(width, height) of the baked sky: 1024x512 in JIT variants, 256x128 in scalar."""
    return (1024, 512) if is_vectorised(variant) else (256, 128)


def texel_directions(width: int, height: int) -> np.ndarray:
    """(height, width, 3) unit world directions of the envmap's texel centres."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    theta = np.pi * v[:, None]
    phi = 2.0 * np.pi * (0.25 - u[None, :])
    return np.stack(
        np.broadcast_arrays(
            np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)
        ),
        axis=-1,
    )


def eval_emitter(mi, variant: str, emitter, directions: np.ndarray) -> np.ndarray:
    """(N, 3) radiance an environment emitter sends along -direction (seen looking along it)."""
    d = np.asarray(directions, dtype=np.float32).reshape(-1, 3)
    if is_vectorised(variant):
        import drjit as dr

        si = dr.zeros(mi.SurfaceInteraction3f, len(d))
        si.wi = -mi.Vector3f(d[:, 0], d[:, 1], d[:, 2])
        return np.asarray(emitter.eval(si)).astype(np.float64).T
    out = np.zeros((len(d), 3))
    for k, dk in enumerate(d):
        si = mi.SurfaceInteraction3f()
        si.wi = -mi.Vector3f(*map(float, dk))
        out[k] = [float(c) for c in emitter.eval(si)]
    return out


def sun_radiance(spec: SceneSpec, variant: str) -> np.ndarray:
    """(3,) radiance of the clear sun's disk: the ``sunsky`` with its sky switched off."""
    mi = mitsuba(variant)
    sun_only = mi.load_dict({**sunsky_dict(spec), "sky_scale": 0.0})
    return eval_emitter(mi, variant, sun_only, spec.sun_direction()[None, :])[0]


def clear_illuminance(
    spec: SceneSpec, sky_rgb: np.ndarray, dirs: np.ndarray, sun_rgb: np.ndarray
) -> float:
    """Horizontal illuminance (luminance units) of the clear sun (``sun_rgb``) and sky."""
    h, w = dirs.shape[:2]
    theta = np.pi * (np.arange(h) + 0.5) / h
    solid = (np.pi / h) * (2 * np.pi / w) * np.sin(theta)[:, None]
    up = np.clip(dirs[..., 2], 0.0, None)
    e_sky = float(np.sum((sky_rgb @ LUMA) * up * solid))
    sun = spec.sun_direction()
    if sun[2] <= 0.0:
        return e_sky
    l_sun = sun_rgb @ LUMA
    half = math.radians(spec.sun.angular_diameter_deg) / 2.0
    return e_sky + float(l_sun) * 2 * math.pi * (1 - math.cos(half)) * float(sun[2])


def baked_sky(spec: SceneSpec, variant: str, sun_rgb: np.ndarray | None = None) -> np.ndarray:
    """(H, W, 3) float32 envmap of the clear sky under the spec's clouds.

    ``sun_rgb`` is :func:`sun_radiance` of the spec, if already evaluated.
    """
    mi = mitsuba(variant)
    w, h = envmap_size(variant)
    dirs = texel_directions(w, h)
    flat = dirs.reshape(-1, 3)
    sky_only = mi.load_dict({**sunsky_dict(spec), "sun_scale": 0.0})
    clear = np.maximum(eval_emitter(mi, variant, sky_only, flat), 0.0).reshape(h, w, 3)
    if sun_rgb is None:
        sun_rgb = sun_radiance(spec, variant)
    e_clear = clear_illuminance(spec, clear, dirs, sun_rgb)
    elevation = np.arcsin(np.clip(dirs[..., 2], -1.0, 1.0))
    if spec.sky.cloud_cover >= 1.0:  # CIE overcast deck
        lum = OVERCAST_FRACTION * e_clear / (7 * np.pi / 9) * overcast_luminance(elevation)
    else:  # sunlit broken clouds: uniform, as bright as a sky of that illuminance
        lum = np.where(elevation > 0.0, BROKEN_CLOUD_FRACTION * e_clear / np.pi, 0.0)
    cloud = lum[..., None] * np.ones(3)
    alpha = cloud_layer(spec).opacity(flat).reshape(h, w, 1)
    return ((1.0 - alpha) * clear + alpha * cloud).astype(np.float32)


def sun_disk_shape(
    spec: SceneSpec, variant: str, sun_rgb: np.ndarray, transmittance: float, diameter_deg: float
) -> dict:
    """The direct sun (clear radiance ``sun_rgb``) as a distant emissive disk facing the scene."""
    mi = mitsuba(variant)
    sun = spec.sun_direction()
    radiance = np.maximum(sun_rgb, 0.0)
    radius = SUN_DISK_DISTANCE_M * math.tan(math.radians(diameter_deg) / 2.0)
    centre = SUN_DISK_DISTANCE_M * sun
    up = [0.0, 0.0, 1.0] if abs(sun[2]) < 0.99 else [0.0, 1.0, 0.0]
    to_world = mi.ScalarTransform4f().look_at(
        origin=[float(c) for c in centre], target=[0.0, 0.0, 0.0], up=up
    ) @ mi.ScalarTransform4f().scale([radius, radius, 1.0])
    return {
        "type": "disk",
        "to_world": to_world,
        "bsdf": {"type": "diffuse", "reflectance": {"type": "rgb", "value": [0.0, 0.0, 0.0]}},
        "emitter": {
            "type": "area",
            "radiance": {"type": "rgb", "value": [float(v * transmittance) for v in radiance]},
        },
    }


def sky_emitters(spec: SceneSpec, variant: str) -> dict[str, dict]:
    """The scene dict's emitter entries (and the sun disk shape) for the spec's sky."""
    if spec.sky.cloud_cover <= 0.0:
        return {"sky": sunsky_dict(spec)}
    mi = mitsuba(variant)
    sun_rgb = sun_radiance(spec, variant)
    out: dict[str, dict] = {
        "sky": {
            "type": "envmap",
            "bitmap": mi.Bitmap(baked_sky(spec, variant, sun_rgb)),
            "to_world": mi.ScalarTransform4f().rotate([1, 0, 0], 90),
        }
    }
    sun = sun_through_clouds(spec)
    if not sun.hidden and spec.sun_direction()[2] > 0.0:
        out[SUN_DISK_ID] = sun_disk_shape(
            spec, variant, sun_rgb, sun.transmittance, sun.angular_diameter_deg
        )
    return out
