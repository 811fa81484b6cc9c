"""Cloud cover as pure data: a seeded cloud layer and what it does to the sun.

``sky.cloud_cover`` in [0, 1] is the fraction of the sky hidden by cloud.

- 0: a clear ``sunsky`` (unchanged).
- 1: full overcast. The sky is the CIE standard overcast sky (luminance
  ``L(g) = Lz (1 + 2 sin g) / 3`` at elevation ``g``; Moon & Spencer 1942,
  CIE S 011/E:2003 type 1), neutral in colour, and the sun is hidden: no
  direct light, so no cast shadow and no self-shadow.
- In between: a layer of clouds ``CLOUD_BASE_M`` above the water, whose
  opacity is a seeded fractal noise thresholded so that the covered fraction
  of the layer is ``cloud_cover``. Seen from the camera it is an environment
  map (the renderer composites it over the clear sky); where it covers the
  sun, the sun's light passes with the cloud's transmittance and its disk
  widens (light scattered around the sun), so cast shadows soften or vanish.

The layer lives in :mod:`scenes` (no renderer): the renderer bakes it into
the sky (:mod:`render.sky`) and ground truth takes the same sun from
:func:`sun_through_clouds`, so image and truth agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

CLOUD_BASE_M = 1500.0
#: Size of the noise tile on the cloud layer (m) and its grid.
TILE_M = 24000.0
GRID = 128
OCTAVES = 5
#: Width of the soft cloud edge, in noise units.
EDGE = 0.3
#: Cloud opacity at which the sun counts as hidden for shadow classes.
SUN_HIDDEN_TRANSMITTANCE = 0.05
#: Extra sun-disk diameter when a cloud half covers it (deg per unit opacity).
SOFTEN_DEG = 3.0
#: Far limit of the layer seen near the horizon (m): clouds merge there.
MAX_RANGE_M = 60000.0


@dataclass(frozen=True)
class SunThroughClouds:
    """The direct sun after the cloud layer: light fraction and apparent diameter."""

    transmittance: float
    angular_diameter_deg: float

    @property
    def hidden(self) -> bool:
        """No direct sunlight worth a shadow class (full overcast, thick cloud)."""
        return self.transmittance < SUN_HIDDEN_TRANSMITTANCE


def _noise_tiles(rng: np.random.Generator) -> list[np.ndarray]:
    return [rng.standard_normal((GRID, GRID)) for _ in range(OCTAVES)]


def fractal_noise(tiles: list[np.ndarray], x_m: np.ndarray, y_m: np.ndarray) -> np.ndarray:
    """Seeded periodic fractal noise on the cloud layer, roughly zero-mean, unit-scale.

    Each octave is a random grid interpolated with cubic splines (periodic), at
    twice the frequency and half the amplitude of the one before.
    """
    out = np.zeros(np.shape(x_m))
    amp, norm = 1.0, 0.0
    for k, tile in enumerate(tiles):
        cells = GRID / TILE_M * (2**k) / 4.0
        coords = np.stack([np.asarray(y_m) * cells, np.asarray(x_m) * cells])
        out += amp * ndimage.map_coordinates(
            tile, coords.reshape(2, -1), order=3, mode="grid-wrap"
        ).reshape(np.shape(x_m))
        norm += amp**2
        amp *= 0.5
    return out / math.sqrt(norm)


def cover_threshold(cloud_cover: float, tiles: list[np.ndarray]) -> float:
    """Noise level above which the layer is cloud, so that ``cloud_cover`` of it is covered."""
    g = np.linspace(0.0, TILE_M, 96, endpoint=False)
    xx, yy = np.meshgrid(g, g)
    values = fractal_noise(tiles, xx, yy).ravel()
    return float(np.quantile(values, 1.0 - cloud_cover))


@dataclass(frozen=True)
class CloudLayer:
    """The seeded cloud layer of one spec; ``opacity(directions)`` in [0, 1]."""

    cover: float
    tiles: tuple
    threshold: float

    @classmethod
    def of(cls, cloud_cover: float, rng: np.random.Generator) -> CloudLayer:
        tiles = _noise_tiles(rng)
        if cloud_cover <= 0.0:
            return cls(0.0, tuple(tiles), math.inf)
        if cloud_cover >= 1.0:
            return cls(1.0, tuple(tiles), -math.inf)
        return cls(float(cloud_cover), tuple(tiles), cover_threshold(cloud_cover, tiles))

    def opacity(self, directions: np.ndarray) -> np.ndarray:
        """(N,) cloud opacity seen along unit world directions (N, 3); 0 below the horizon."""
        d = np.asarray(directions, dtype=np.float64).reshape(-1, 3)
        if self.cover <= 0.0:
            return np.zeros(len(d))
        up = d[:, 2] > 1e-4
        if self.cover >= 1.0:
            return up.astype(np.float64)
        t = np.where(up, np.minimum(CLOUD_BASE_M / np.maximum(d[:, 2], 1e-4), MAX_RANGE_M), 0.0)
        noise = fractal_noise(list(self.tiles), d[:, 0] * t, d[:, 1] * t)
        alpha = np.clip((noise - self.threshold) / EDGE + 0.5, 0.0, 1.0)
        return np.where(up, alpha, 0.0)


def cloud_layer(spec) -> CloudLayer:
    """The cloud layer of a :class:`~scenes.spec.SceneSpec` (its ``clouds`` stream)."""
    return CloudLayer.of(spec.sky.cloud_cover, spec.rng("clouds"))


def sun_through_clouds(spec) -> SunThroughClouds:
    """Transmittance and apparent diameter of the sun under the spec's clouds."""
    base = spec.sun.angular_diameter_deg
    if spec.sky.cloud_cover <= 0.0:
        return SunThroughClouds(1.0, base)
    alpha = float(cloud_layer(spec).opacity(spec.sun_direction()[None, :])[0])
    if spec.sun_direction()[2] <= 0.0:
        alpha = 0.0
    return SunThroughClouds(1.0 - alpha, base + SOFTEN_DEG * min(alpha, 1.0))


def overcast_luminance(elevation_rad: np.ndarray) -> np.ndarray:
    """CIE standard overcast sky, relative to the zenith: ``(1 + 2 sin g) / 3``, 0 below."""
    g = np.asarray(elevation_rad, dtype=np.float64)
    return np.where(g > 0.0, (1.0 + 2.0 * np.sin(np.clip(g, 0.0, None))) / 3.0, 0.0)
