"""Bank terrain: a height field whose shoreline follows a chosen curve.

The shoreline is ``y = y_s(x)`` (world metres; the camera looks along +Y from
near the origin). Across the bank the height follows a profile in the offset
``s = y - y_s(x)``: an underwater toe, a slope (or a wall) that crosses the
water plane z = 0 exactly at s = 0, and a top at ``bank_height_m``. Because
the profile is piecewise linear and has a mesh node at s = 0, the mesh's own
intersection with z = 0 passes through (x_i, y_s(x_i)) at every grid column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import trimesh

SHORELINE_SHAPES = ("straight", "curved", "irregular", "cove", "headland")

#: Linear-RGB base colours of bank surface materials (slope, top).
BANK_MATERIALS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "grass": ((0.16, 0.12, 0.07), (0.09, 0.16, 0.05)),
    "soil": ((0.17, 0.12, 0.08), (0.14, 0.11, 0.07)),
    "stone": ((0.22, 0.21, 0.19), (0.10, 0.15, 0.06)),
    "concrete": ((0.34, 0.33, 0.31), (0.30, 0.29, 0.27)),
}


@dataclass(frozen=True)
class Shoreline:
    """The curve y = y_s(x) along which the bank meets the water plane.

    Attributes
    ----------
    distance_m : float
        y_s(0): distance from the camera's ground point to the shore, ahead.
    shape : str
        One of :data:`SHORELINE_SHAPES`.
    angle_deg : float
        Rotation of the mean shoreline (positive: the right side recedes).
    amplitude_m : float
        Size of the curve: sagitta of ``curved`` at x = +-scale_m, depth of a
        ``cove``, reach of a ``headland``, std of ``irregular``.
    scale_m : float
        Horizontal scale: half-width of the cove/headland, correlation length
        of the noise, half-chord of the curve.
    centre_m : float
        x of the cove/headland centre.
    noise : tuple of (amplitude, wavenumber, phase) triples
        Pre-drawn sinusoids for ``irregular`` (drawn from the spec's RNG).
    """

    distance_m: float
    shape: str = "straight"
    angle_deg: float = 0.0
    amplitude_m: float = 0.0
    scale_m: float = 40.0
    centre_m: float = 0.0
    noise: tuple[tuple[float, float, float], ...] = ()

    def __post_init__(self) -> None:
        if self.shape not in SHORELINE_SHAPES:
            raise ValueError(f"shoreline shape {self.shape!r} is not one of {SHORELINE_SHAPES}")

    def y(self, x_m: np.ndarray) -> np.ndarray:
        """y_s(x) for an array of x (metres)."""
        x = np.asarray(x_m, dtype=np.float64)
        y = self.distance_m + math.tan(math.radians(self.angle_deg)) * x
        a, s = self.amplitude_m, self.scale_m
        if self.shape == "curved":
            y = y + a * (x / s) ** 2
        elif self.shape == "cove":
            y = y + a * np.exp(-0.5 * ((x - self.centre_m) / s) ** 2)
        elif self.shape == "headland":
            y = y - a * np.exp(-0.5 * ((x - self.centre_m) / s) ** 2)
        elif self.shape == "irregular":
            for amp, k, phase in self.noise:
                y = y + amp * np.sin(k * x + phase)
        return y


def irregular_noise(
    rng: np.random.Generator, amplitude_m: float, scale_m: float, n_terms: int = 8
) -> tuple[tuple[float, float, float], ...]:
    """Random sinusoids whose sum has std ~= ``amplitude_m`` and length scale ``scale_m``.

    Wavenumbers spread over an octave band around 2 pi / scale_m with a 1/k
    amplitude fall-off, so the shoreline meanders at several scales.
    """
    k0 = 2.0 * math.pi / scale_m
    ks = k0 * 2.0 ** rng.uniform(-1.5, 1.5, n_terms)
    amps = 1.0 / ks
    amps *= amplitude_m * math.sqrt(2.0) / math.sqrt(np.sum(amps**2))
    phases = rng.uniform(0.0, 2.0 * math.pi, n_terms)
    return tuple((float(a), float(k), float(p)) for a, k, p in zip(amps, ks, phases))


@dataclass(frozen=True)
class BankProfile:
    """Height across the bank as a function of the offset s = y - y_s(x).

    ``slope_deg`` = 90 gives a vertical wall (embankment, calibration).
    """

    height_m: float = 1.0
    slope_deg: float = 25.0
    toe_depth_m: float = 1.5
    depth_m: float = 250.0

    def nodes(self) -> tuple[np.ndarray, np.ndarray]:
        """Offsets s (m) and heights z (m) of the piecewise-linear profile."""
        if self.slope_deg >= 89.9:
            run_below, run_above = 0.02, 0.02
        else:
            t = math.tan(math.radians(self.slope_deg))
            run_below, run_above = self.toe_depth_m / t, self.height_m / t
        s = [-run_below - 30.0, -run_below, 0.0, run_above]
        z = [-self.toe_depth_m, -self.toe_depth_m, 0.0, self.height_m]
        s_top = run_above
        for step in (0.5, 2.0, 6.0, 15.0, 40.0, 100.0):
            if s_top + step < self.depth_m:
                s.append(s_top + step)
                z.append(self.height_m)
        s.append(max(self.depth_m, s_top + 1.0))
        z.append(self.height_m)
        return np.asarray(s), np.asarray(z)


def bank_mesh(
    shoreline: Shoreline,
    profile: BankProfile,
    half_width_m: float = 400.0,
    dx_m: float = 0.5,
    material: str = "grass",
    top_undulation: tuple[float, float] = (0.0, 30.0),
    rng: np.random.Generator | None = None,
) -> tuple[trimesh.Trimesh, np.ndarray]:
    """Triangulated bank height field and its per-vertex colours.

    Parameters
    ----------
    shoreline, profile
        The plan curve and the cross profile.
    half_width_m, dx_m : float
        x extent [-half_width_m, half_width_m] and column spacing.
    material : str
        Key of :data:`BANK_MATERIALS`.
    top_undulation : (amplitude_m, length_m)
        Gentle random relief of the bank top, zero at the slope's crest.
    rng : numpy Generator, optional
        Needed when the undulation amplitude is non-zero.

    Returns
    -------
    mesh : trimesh.Trimesh
    vertex_colors : (V, 3) ndarray, linear RGB
    """
    if material not in BANK_MATERIALS:
        raise ValueError(f"bank material {material!r} is not one of {sorted(BANK_MATERIALS)}")
    n_x = int(round(2 * half_width_m / dx_m)) + 1
    x = np.linspace(-half_width_m, half_width_m, n_x)
    s, z_prof = profile.nodes()
    ys = shoreline.y(x)
    xx = np.repeat(x[:, None], len(s), axis=1)
    yy = ys[:, None] + s[None, :]
    zz = np.repeat(z_prof[None, :], n_x, axis=0)
    amp, length = top_undulation
    crest = s[np.argmax(z_prof >= profile.height_m)]
    if amp > 0.0:
        if rng is None:
            raise ValueError("rng is required for a non-zero top undulation")
        kx, ky = rng.uniform(0.5, 1.5, 2) * 2 * math.pi / length
        px, py = rng.uniform(0, 2 * math.pi, 2)
        ramp = np.clip((s - crest) / 20.0, 0.0, 1.0)[None, :]
        zz = zz + ramp * amp * (np.sin(kx * xx + px) * np.sin(ky * yy + py))
    vertices = np.stack([xx, yy, zz], axis=-1).reshape(-1, 3)
    n_s = len(s)
    idx = np.arange(n_x * n_s).reshape(n_x, n_s)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    # Counter-clockwise seen from above (+Z normals on the flat top).
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    slope_rgb, top_rgb = (np.asarray(c) for c in BANK_MATERIALS[material])
    w = np.clip((s - crest) / 1.5, 0.0, 1.0)[None, :, None]
    colours = (1.0 - w) * slope_rgb + w * top_rgb
    colours = np.broadcast_to(colours, (n_x, n_s, 3)).reshape(-1, 3).copy()
    return mesh, colours
