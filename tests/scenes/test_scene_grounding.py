"""Nothing floats: trees, people and lamps stand on the bank, boats sit in the water."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh

from scenes.build import build_scene
from scenes.spec import SceneSpec


def surface_height(mesh: trimesh.Trimesh, xy: np.ndarray) -> np.ndarray:
    """Highest z of ``mesh`` straight above/below each (x, y) query point (NaN if none)."""
    tri = mesh.triangles
    out = np.full(len(xy), np.nan)
    lo, hi = tri[:, :, :2].min(axis=1), tri[:, :, :2].max(axis=1)
    for i, (x, y) in enumerate(xy):
        cand = np.flatnonzero((lo[:, 0] <= x) & (hi[:, 0] >= x) & (lo[:, 1] <= y) & (hi[:, 1] >= y))
        if len(cand) == 0:
            continue
        t = tri[cand]
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        v0, v1 = b[:, :2] - a[:, :2], c[:, :2] - a[:, :2]
        v2 = np.array([x, y]) - a[:, :2]
        den = v0[:, 0] * v1[:, 1] - v1[:, 0] * v0[:, 1]
        ok = np.abs(den) > 1e-12
        u = np.where(ok, (v2[:, 0] * v1[:, 1] - v1[:, 0] * v2[:, 1]) / np.where(ok, den, 1), -1)
        v = np.where(ok, (v0[:, 0] * v2[:, 1] - v2[:, 0] * v0[:, 1]) / np.where(ok, den, 1), -1)
        inside = (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
        if inside.any():
            z = a[:, 2] + u * (b[:, 2] - a[:, 2]) + v * (c[:, 2] - a[:, 2])
            out[i] = z[inside].max()
    return out


def build(preset: str, seed: int, **params):
    spec = SceneSpec.from_dict({"seed": seed, "content": {"preset": preset, "params": params}})
    return build_scene(spec)


def ground_mesh(scene) -> trimesh.Trimesh:
    parts = [o.mesh for o in scene.objects if o.name in ("bank", "embankment")]
    return trimesh.util.concatenate(parts)


@pytest.mark.parametrize("seed", [0, 1])
def test_trees_stand_in_the_ground(seed):
    scene = build("lake", seed, tree_count=120)
    ground = ground_mesh(scene)
    for g in scene.groups:
        base = g.transforms[:, :3, 3]
        z = surface_height(ground, base[:, :2])
        lowest = [
            (g.prototypes[0].mesh.vertices @ xf[:3, :3].T + xf[:3, 3])[:, 2].min()
            for xf in g.transforms
        ]
        assert np.all(np.asarray(lowest) < z - 0.05), g.name  # trunk reaches into the soil
        assert np.all(base[:, 2] > z - 1.0), g.name  # and is not buried


def test_people_and_lamps_stand_on_the_path():
    scene = build("park", 2, people_count=12, bridge=False)
    ground = ground_mesh(scene)
    people = next(o for o in scene.objects if o.semantic == "person")
    for iid in np.unique(people.face_instance_ids):
        faces = people.mesh.faces[people.face_instance_ids == iid]
        v = people.mesh.vertices[np.unique(faces)]
        feet = v[v[:, 2] < v[:, 2].min() + 0.02]
        z = surface_height(ground, feet[:, :2])
        assert np.nanmax(np.abs(feet[:, 2] - z)) < 0.05, iid
    poles = next(o for o in scene.objects if o.semantic == "pole")
    assert poles.mesh.bounds[0, 2] < surface_height(ground, poles.mesh.vertices[:1, :2])[0]


@pytest.mark.parametrize("preset", ["lake", "park", "river"])
def test_boats_sit_in_the_water_clear_of_the_bank(preset):
    params = {"boat": True} if preset == "lake" else {"boat_count": 3}
    scene = build(preset, 4, **params)
    boats = next(o for o in scene.objects if o.semantic == "boat")
    ground = ground_mesh(scene)
    for iid in np.unique(boats.face_instance_ids):
        faces = boats.mesh.faces[boats.face_instance_ids == iid]
        v = boats.mesh.vertices[np.unique(faces)]
        assert v[:, 2].min() < -0.1 and v[:, 2].max() > 0.2
        under = surface_height(ground, v[:, :2])
        assert np.all(np.isnan(under) | (under < -1.0)), iid  # over water, not over land
