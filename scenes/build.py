"""Build the renderer-neutral :class:`~scenes.geometry.Scene` of a spec."""

from __future__ import annotations

import numpy as np
import trimesh

from scenes.geometry import Material, Scene, SceneObject
from scenes.presets import get_preset
from scenes.spec import SceneSpec, WaterSpec


def build_scene(spec: SceneSpec) -> Scene:
    """Run the spec's preset with the spec's own content generator.

    The same spec always yields bit-identical meshes: every random choice is
    drawn from ``spec.rng("content")``.
    """
    preset = get_preset(spec.content.preset)
    scene = preset.build(spec, spec.rng("content"))
    if not any(o.semantic == "water" for o in scene.objects):
        scene.add(flat_water(spec.water))
    scene.metadata.setdefault("preset", spec.content.preset)
    return scene


def water_material(water: WaterSpec) -> Material:
    return Material("water", water.body_rgb, roughness=water.roughness, ior=water.ior)


def flat_water(water: WaterSpec, name: str = "water") -> SceneObject:
    """The mean water plane z = 0 as two triangles of half-size ``extent_m``.

    Large enough that it meets the sky within a small fraction of a pixel of
    the true horizon (the sunsky sky is black below the horizon).
    """
    e = water.extent_m
    verts = np.array([[-e, -e, 0.0], [e, -e, 0.0], [e, e, 0.0], [-e, e, 0.0]])
    faces = np.array([[0, 1, 2], [0, 2, 3]])
    mesh = trimesh.Trimesh(verts, faces, process=False)
    return SceneObject(name, mesh, "water", water_material(water))
