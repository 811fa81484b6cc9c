"""``lake``: a natural lake outside a city (paper, experiment I).

A wooded bank: a height-field shore (straight or curved) with a dense band of
deciduous and conifer trees whose front crowns overhang the water, so a sun
behind the trees casts dark shadows onto it.

Parameters left as ``None`` are drawn from the spec's seed (always drawn, in a
fixed order, so that fixing one never changes the others).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from scenes.geometry import Material, Scene, SceneObject
from scenes.presets import register
from scenes.terrain import SHORELINE_SHAPES, BankProfile, Shoreline, bank_mesh, irregular_noise
from scenes.validation import SpecError, bounded, check_fields, choice
from scenes.vegetation import ForestParams, forest


@dataclass(frozen=True)
class LakeParams:
    bank_distance_m: float | None = bounded(None, 10.0, 150.0, "shore distance ahead; None = drawn")
    shoreline: str | None = choice(None, SHORELINE_SHAPES, "None = drawn")
    shoreline_amplitude_m: float | None = bounded(None, 0.0, 60.0, "None = drawn")
    shoreline_angle_deg: float | None = bounded(None, -40.0, 40.0, "None = drawn")
    bank_height_m: float | None = bounded(None, 0.1, 10.0, "None = drawn")
    bank_slope_deg: float = bounded(28.0, 5.0, 90.0)
    bank_material: str = choice("grass", ("grass", "soil", "stone", "concrete"))
    tree_count: int | None = bounded(None, 0, 3000, "None = drawn")
    conifer_fraction: float | None = bounded(None, 0.0, 1.0, "None = drawn")
    tree_height_m: tuple[float, float] = (8.0, 20.0)
    forest_depth_m: float = bounded(45.0, 2.0, 300.0)
    autumn: float = bounded(0.0, 0.0, 1.0, "share of deciduous crowns in autumn colours")

    def __post_init__(self) -> None:
        check_fields(self)
        lo, hi = self.tree_height_m
        if not 1.0 <= lo <= hi <= 80.0:
            raise SpecError(f"tree_height_m: {self.tree_height_m!r} needs 1 <= low <= high <= 80")


def resolved(value, drawn):
    """The fixed parameter if given, else the value drawn from the seed."""
    return drawn if value is None else value


def draw_shoreline(rng, distance_m, shape, amplitude_m, angle_deg, shape_weights) -> Shoreline:
    """A random shoreline; given values override the draws (all draws always happen)."""
    d_shape = str(rng.choice(SHORELINE_SHAPES, p=shape_weights))
    d_amp = float(rng.uniform(0.08, 0.3)) * distance_m
    d_angle = float(rng.normal(0.0, 8.0))
    d_scale = float(rng.uniform(0.4, 1.2)) * distance_m
    d_centre = float(rng.uniform(-0.3, 0.3)) * distance_m
    noise_rng_seed = int(rng.integers(0, 2**31))
    shape = resolved(shape, d_shape)
    amp = resolved(amplitude_m, d_amp)
    if shape == "headland":
        amp = min(amp, 0.6 * distance_m)
    noise = ()
    if shape == "irregular":
        noise = irregular_noise(np.random.default_rng(noise_rng_seed), 0.35 * amp, d_scale)
    return Shoreline(distance_m, shape, resolved(angle_deg, d_angle), amp, d_scale, d_centre, noise)


@register("lake", LakeParams, "natural lake: wooded bank, trees casting shadows on the water")
def build(spec, rng) -> Scene:
    p: LakeParams = spec.content.parsed_params()
    distance = resolved(p.bank_distance_m, float(rng.uniform(20.0, 110.0)))
    shoreline = draw_shoreline(
        rng,
        distance,
        p.shoreline,
        p.shoreline_amplitude_m,
        p.shoreline_angle_deg,
        [0.3, 0.3, 0.2, 0.1, 0.1],
    )
    height = resolved(p.bank_height_m, float(rng.uniform(0.4, 2.0)))
    n_trees = resolved(p.tree_count, int(rng.integers(250, 450)))
    conifer = resolved(p.conifer_fraction, float(rng.uniform(0.1, 0.6)))
    profile = BankProfile(height_m=height, slope_deg=p.bank_slope_deg, depth_m=400.0)
    half_width = max(300.0, 2.5 * distance)
    mesh, colours = bank_mesh(
        shoreline,
        profile,
        half_width,
        dx_m=0.5,
        material=p.bank_material,
        top_undulation=(0.6, 40.0),
        rng=rng,
    )
    scene = Scene()
    scene.add(
        SceneObject(
            "bank",
            mesh,
            "terrain",
            Material("diffuse", use_vertex_colors=True),
            vertex_colors=colours,
        )
    )
    fp = ForestParams(
        count=n_trees,
        conifer_fraction=conifer,
        height_range_m=p.tree_height_m,
        depth_range_m=(0.6, p.forest_depth_m),
        half_width_m=half_width * 0.6,
        autumn=p.autumn,
        shrub_count=int(n_trees * 0.6),
    )
    scene.groups += forest(rng, shoreline, fp, profile)
    scene.metadata.update(
        {
            "bank_distance_m": distance,
            "shoreline": shoreline.shape,
            "shoreline_amplitude_m": shoreline.amplitude_m,
            "shoreline_angle_deg": shoreline.angle_deg,
            "bank_height_m": height,
            "tree_count": n_trees,
            "conifer_fraction": conifer,
        }
    )
    return scene
