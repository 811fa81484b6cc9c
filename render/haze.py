"""Haze and aerial perspective: an analytic model applied with each pixel's distance.

Set by the meteorological visibility ``V`` (``sky.visibility_km``; 0 = clear
air). Koschmieder's law gives the extinction coefficient of the haze from the
2 % contrast threshold that defines ``V``: ``beta = -ln(0.02) / V = 3.912 / V``.
The haze is grey (aerosol extinction varies little across the visible band)
and fills an exponential layer of scale height ``HAZE_SCALE_HEIGHT_M`` above
the water, so the optical depth along a ray leaving height ~0 at elevation
``theta`` over a distance ``d`` is

    tau = beta * H * (1 - exp(-d sin(theta) / H)) / sin(theta)     (-> beta d as theta -> 0)

which also bounds the haze in front of the sky (``d`` infinite). A pixel's
radiance ``L0`` becomes

    L = L0 T + A (1 - T),   T = exp(-tau),

with ``A`` the airlight: the radiance of the sky (sun excluded) just above the
horizon (``AIRLIGHT_ELEVATION_DEG``) in the ray's azimuth, so haze is brighter
towards the sun as in photographs. On water the light seen is partly the
mirror image, which has travelled on to the mirror hit: with Fresnel
reflectance ``F`` and transmittances ``T1`` (camera to water) and ``T2``
(water to the mirror hit),

    L = L0 ((1 - F) T1 + F T1 T2) + F T1 A (1 - T2) + A (1 - T1),

which treats the body and mirror parts of ``L0`` as equally bright (the
renderer does not separate them). Distances come from the film's own camera
rays (:mod:`render.film_rays`), averaged over each pixel's sub-pixel samples.

References
----------
Koschmieder, H. (1924). Theorie der horizontalen Sichtweite. Beitr. Phys.
freien Atm. 12, 33-53. (the visibility-extinction relation, V = 3.912 / beta)
"""

from __future__ import annotations

import math

import numpy as np

from render.backend import mitsuba
from render.film_rays import FilmPaths
from render.mitsuba_scene import LoadedScene
from render.sky import eval_emitter, sunsky_dict

KOSCHMIEDER = -math.log(0.02)  # 3.912
HAZE_SCALE_HEIGHT_M = 1200.0
AIRLIGHT_ELEVATION_DEG = 1.0
AIRLIGHT_AZIMUTHS = 360


def extinction_per_m(visibility_km: float) -> float:
    """Koschmieder: extinction coefficient (1/m) of a visibility in km.

    Examples
    --------
    >>> round(extinction_per_m(10.0) * 1e4, 4)   # 10 km: 3.912e-4 per metre
    3.912
    """
    if not visibility_km > 0.0:
        raise ValueError(f"visibility must be > 0 km, got {visibility_km}")
    return KOSCHMIEDER / (visibility_km * 1000.0)


def optical_depth(
    distance_m: np.ndarray, sin_elevation: np.ndarray, beta_per_m: float
) -> np.ndarray:
    """Optical depth of the exponential haze layer along rays from the water's height.

    Parameters
    ----------
    distance_m : (N,) float ndarray
        Length of the ray; ``inf`` for rays that leave the scene (sky).
    sin_elevation : (N,) float ndarray
        Sine of the ray's elevation (> 0 upwards).
    beta_per_m : float
        Extinction coefficient at the water's height.

    Examples
    --------
    >>> optical_depth(np.array([1000.0, np.inf]), np.array([0.0, 1.0]), 1e-3).round(3).tolist()
    [1.0, 1.2]
    """
    d = np.asarray(distance_m, dtype=np.float64)
    s = np.asarray(sin_elevation, dtype=np.float64)
    h = HAZE_SCALE_HEIGHT_M
    level = np.abs(s) < 1e-6
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        x = np.where(level, 0.0, d * s / h)
        layer = np.where(level, d, h * -np.expm1(-x) / np.where(level, 1.0, s))
    layer = np.where(np.isfinite(d), layer, np.where(s > 1e-6, h / np.maximum(s, 1e-6), np.inf))
    return beta_per_m * layer


def airlight_table(loaded: LoadedScene) -> np.ndarray:
    """(AIRLIGHT_AZIMUTHS, 3) sky radiance just above the horizon, by world azimuth.

    Row ``k`` is the direction ``atan2(y, x) = 2 pi k / AIRLIGHT_AZIMUTHS``;
    the sun is left out (a sky-only copy of the scene's ``sunsky``).
    """
    mi = mitsuba(loaded.variant)
    sky = mi.load_dict({**sunsky_dict(loaded.spec), "sun_scale": 0.0})
    phi = 2.0 * np.pi * np.arange(AIRLIGHT_AZIMUTHS) / AIRLIGHT_AZIMUTHS
    el = np.radians(AIRLIGHT_ELEVATION_DEG)
    dirs = np.stack(
        [np.cos(el) * np.cos(phi), np.cos(el) * np.sin(phi), np.full_like(phi, np.sin(el))], 1
    )
    return np.maximum(eval_emitter(mi, loaded.variant, sky, dirs), 0.0)


def _airlight(table: np.ndarray, directions: np.ndarray) -> np.ndarray:
    phi = np.mod(np.arctan2(directions[:, 1], directions[:, 0]), 2 * np.pi)
    x = phi / (2 * np.pi) * len(table)
    k0 = np.floor(x).astype(int) % len(table)
    k1 = (k0 + 1) % len(table)
    w = (x - np.floor(x))[:, None]
    return (1 - w) * table[k0] + w * table[k1]


def apply_haze(
    radiance: np.ndarray, loaded: LoadedScene, paths: FilmPaths, visibility_km: float
) -> np.ndarray:
    """Attenuate ``radiance`` and add airlight, see the module docstring.

    Parameters
    ----------
    radiance : (H_film, W, 3) float ndarray
        Linear radiance of the film (before resampling of non-square pixels).
    loaded : LoadedScene
    paths : FilmPaths
        The film's traced rays (same film size).
    visibility_km : float

    Returns
    -------
    (H_film, W, 3) float32 ndarray
    """
    if radiance.shape != (paths.height, paths.width, 3):
        raise ValueError(
            f"radiance {radiance.shape} does not match the film {(paths.height, paths.width, 3)}"
        )
    beta = extinction_per_m(visibility_km)
    dirs = paths.directions
    first = paths.first
    t1 = np.exp(-optical_depth(first.distance_m, dirs[:, 2], beta))
    table = airlight_table(loaded)
    air = _airlight(table, dirs)
    gain = t1.copy()  # what multiplies L0
    add = air * (1.0 - t1)[:, None]  # airlight in front of the first hit
    w = paths.on_water
    if np.any(w):
        f, m = paths.fresnel[w], paths.mirror
        md = paths.mirror_directions
        t2 = np.exp(-optical_depth(m.distance_m, md[:, 2], beta))
        gain[w] = t1[w] * ((1.0 - f) + f * t2)
        add[w] += (f * t1[w] * (1.0 - t2))[:, None] * _airlight(table, md)
    gain_px = paths.per_pixel(gain)[..., None]
    add_px = paths.per_pixel(add)
    return (radiance * gain_px + add_px).astype(np.float32)
