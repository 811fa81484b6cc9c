"""Build the renderer-neutral :class:`~scenes.geometry.Scene` of a spec.

The preset builds the content from the spec's ``content`` random stream; the
water surface is added here from :class:`~scenes.spec.WaterSpec` and the
``water`` stream, so wave settings never change the content and vice versa.
"""

from __future__ import annotations

from scenes.geometry import Material, Scene, SceneObject
from scenes.presets import get_preset
from scenes.spec import SceneSpec, WaterSpec
from scenes.terrain import Shoreline, shoreline_from_data
from scenes.water import draw_wave_field, flat_water_mesh, wavy_water_mesh

#: Extra angle beyond half the horizontal FOV over which the water is wavy.
WAVE_SECTOR_MARGIN_DEG = 35.0


def build_scene(spec: SceneSpec) -> Scene:
    """Run the spec's preset with the spec's own content generator, add the water.

    The same spec always yields bit-identical meshes: every random choice is
    drawn from ``spec.rng("content")`` (content) or ``spec.rng("water")``
    (waves).
    """
    preset = get_preset(spec.content.preset)
    scene = preset.build(spec, spec.rng("content"))
    if not any(o.semantic == "water" for o in scene.objects):
        scene.add(water_object(spec, shoreline_of(scene)))
    scene.metadata.setdefault("preset", spec.content.preset)
    return scene


def water_material(water: WaterSpec) -> Material:
    """The Fresnel-coated body material of the spec's water."""
    return Material("water", water.body_rgb, roughness=water.roughness, ior=water.ior)


def flat_water(water: WaterSpec, name: str = "water") -> SceneObject:
    """The mean water plane z = 0 as two triangles of half-size ``extent_m``.

    Large enough that it meets the sky within a small fraction of a pixel of
    the true horizon (the sunsky sky is black below the horizon).
    """
    return SceneObject(name, flat_water_mesh(water.extent_m), "water", water_material(water))


def shoreline_of(scene: Scene) -> Shoreline | None:
    """The preset's main shoreline, stored as ``metadata["shoreline_curve"]``."""
    data = scene.metadata.get("shoreline_curve")
    return None if data is None else shoreline_from_data(data)


def water_object(spec: SceneSpec, shoreline: Shoreline | None = None) -> SceneObject:
    """Calm (flat) or wavy water for ``spec``; waves fade out towards ``shoreline``."""
    water = spec.water
    if water.wave_amplitude_m <= 0.0:
        return flat_water(water)
    cam = spec.camera
    field = draw_wave_field(
        spec.rng("water"),
        water.wave_amplitude_m,
        water.wave_wavelength_m,
        cam.heading_deg + water.wave_direction_deg,
        water.wave_spread_deg,
        water.wave_components,
    )
    mesh = wavy_water_mesh(
        field,
        (cam.x_m, cam.y_m),
        cam.heading_deg,
        cam.hfov_deg / 2.0 + WAVE_SECTOR_MARGIN_DEG,
        water.wave_extent_m,
        water.extent_m,
        shoreline,
    )
    return SceneObject("water", mesh, "water", water_material(water))
