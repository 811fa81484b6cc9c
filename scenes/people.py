"""People on a bank: simple standing or walking figures in varied clothes.

A person is legs, a torso, arms and a head (some with a hat or a sun
umbrella), 1.5-1.9 m tall, built at the origin facing +x and returned as
(mesh, rgb) parts, so many of them merge into one vertex-coloured object.
"""

from __future__ import annotations

import math

import numpy as np
import trimesh

from scenes.geometry import similarity

Part = tuple[trimesh.Trimesh, tuple[float, float, float]]

#: Linear-RGB skin tones and clothing colours.
SKIN_RGB = ((0.45, 0.3, 0.22), (0.32, 0.2, 0.13), (0.18, 0.1, 0.06), (0.55, 0.4, 0.3))
CLOTH_RGB = (
    (0.6, 0.6, 0.58),
    (0.03, 0.03, 0.035),
    (0.45, 0.04, 0.04),
    (0.05, 0.1, 0.3),
    (0.5, 0.35, 0.03),
    (0.08, 0.2, 0.08),
    (0.35, 0.12, 0.3),
    (0.2, 0.18, 0.15),
    (0.55, 0.25, 0.3),
)
HAIR_RGB = ((0.02, 0.015, 0.01), (0.1, 0.06, 0.03), (0.3, 0.22, 0.1), (0.25, 0.25, 0.25))


def limb(p0, p1, radius_m: float, sections: int = 7) -> trimesh.Trimesh:
    """A cylinder between two points."""
    p0, p1 = np.asarray(p0, dtype=float), np.asarray(p1, dtype=float)
    return trimesh.creation.cylinder(radius=radius_m, segment=np.stack([p0, p1]), sections=sections)


def _pick(rng: np.random.Generator, options) -> tuple[float, float, float]:
    return options[int(rng.integers(len(options)))]


def person(rng: np.random.Generator, height_m: float | None = None) -> list[Part]:
    """One figure standing at the origin, facing +x.

    Parameters
    ----------
    rng : numpy Generator
    height_m : float, optional
        Drawn from 1.5-1.9 m when not given.
    """
    h = float(rng.uniform(1.5, 1.9)) if height_m is None else height_m
    stride = rng.uniform(0.0, 0.28) * h if rng.uniform() < 0.4 else 0.0
    top, bottom, skin = _pick(rng, CLOTH_RGB), _pick(rng, CLOTH_RGB), _pick(rng, SKIN_RGB)
    hip, shoulder = 0.5 * h, 0.81 * h
    half_hip = 0.055 * h
    parts: list[Part] = []
    if rng.uniform() < 0.25:
        skirt = trimesh.creation.cone(radius=0.14 * h, height=0.5 * h, sections=10)
        skirt.apply_translation([0.0, 0.0, 0.12 * h])
        parts.append((skirt, bottom))
        for side in (-1, 1):
            parts.append(
                (limb([0, side * 0.04 * h, 0], [0, side * 0.04 * h, 0.2 * h], 0.028 * h), skin)
            )
    else:
        for side, swing in ((-1, 1.0), (1, -1.0)):
            foot = [swing * stride / 2, side * half_hip, 0.0]
            parts.append((limb(foot, [0.0, side * half_hip, hip], 0.038 * h), bottom))
    torso = trimesh.creation.cylinder(radius=1.0, height=shoulder - hip + 0.02 * h, sections=10)
    torso.apply_scale([0.1 * h, 0.135 * h, 1.0])
    torso.apply_translation([0.0, 0.0, (hip + shoulder) / 2])
    parts.append((torso, top))
    for side in (-1, 1):
        hand = [rng.uniform(-0.08, 0.12) * h, side * 0.19 * h, 0.45 * h]
        parts.append((limb([0.0, side * 0.15 * h, shoulder - 0.03 * h], hand, 0.03 * h), top))
    head = trimesh.creation.icosphere(subdivisions=1, radius=0.062 * h)
    head.apply_scale([1.0, 0.9, 1.15])
    head.apply_translation([0.0, 0.0, 0.915 * h])
    parts.append((head, skin))
    extra = rng.uniform()
    if extra < 0.2:
        hat = trimesh.creation.cylinder(radius=0.11 * h, height=0.02 * h, sections=12)
        hat.apply_translation([0.0, 0.0, 0.975 * h])
        parts.append((hat, _pick(rng, CLOTH_RGB)))
    elif extra < 0.35:
        parts += sun_umbrella(rng, h)
    else:
        hair = trimesh.creation.icosphere(subdivisions=1, radius=0.066 * h)
        hair.apply_scale([1.0, 0.92, 0.8])
        hair.apply_translation([-0.008 * h, 0.0, 0.94 * h])
        parts.append((hair, _pick(rng, HAIR_RGB)))
    return parts


def sun_umbrella(rng: np.random.Generator, height_m: float) -> list[Part]:
    """A parasol held above the head: a shallow cone on a stick."""
    colour = _pick(rng, CLOTH_RGB[2:])
    hand = np.array([0.12 * height_m, 0.17 * height_m, 0.6 * height_m])
    tip = hand + [0.0, -0.1 * height_m, 0.55 * height_m]
    canopy = trimesh.creation.cone(radius=0.5, height=0.22, sections=12)
    canopy.apply_translation(tip - [0.0, 0.0, 0.2])
    return [(limb(hand, tip, 0.008), (0.1, 0.1, 0.1)), (canopy, colour)]


def place_person(parts: list[Part], x_m: float, y_m: float, z_m: float, yaw_rad: float):
    """The parts moved to stand at (x, y, z), facing ``yaw_rad`` from +x."""
    xf = similarity([x_m, y_m, z_m], yaw_rad)
    return [(m.copy().apply_transform(xf), rgb) for m, rgb in parts]


def facing_water_yaw(rng: np.random.Generator, normal_xy: np.ndarray) -> float:
    """A yaw mostly towards the water (along ``normal_xy``), sometimes along the bank."""
    base = math.atan2(normal_xy[1], normal_xy[0])
    if rng.uniform() < 0.35:
        return base + rng.choice([-1.0, 1.0]) * math.pi / 2 + rng.normal(0.0, 0.2)
    return base + rng.normal(0.0, 0.5)
