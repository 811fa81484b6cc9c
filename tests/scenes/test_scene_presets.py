"""Procedural presets: determinism, variety, semantics, expected content."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from scenes.build import build_scene
from scenes.geometry import Scene
from scenes.semantics import SEMANTIC_IDS
from scenes.spec import SceneSpec

PRESETS = ("lake", "park", "river", "open", "marina")
#: Presets with a bank ahead (``bank_distance_m`` in their metadata).
BANKED = ("lake", "park", "river", "marina")

EXPECTED_CLASSES = {
    "lake": {"terrain", "vegetation", "water"},
    "park": {"terrain", "wall", "vegetation", "person", "pole", "railing", "bridge", "water"},
    "river": {"terrain", "wall", "building", "bridge", "railing", "pole", "water"},
    "open": {"boat", "buoy", "water"},
    "marina": {"terrain", "wall", "pier", "boat", "railing", "building", "water"},
}


def spec_for(preset: str, seed: int, **params) -> SceneSpec:
    return SceneSpec.from_dict({"seed": seed, "content": {"preset": preset, "params": params}})


def fingerprint(scene: Scene) -> str:
    """SHA-256 over every vertex, face, colour, instance id and transform."""
    h = hashlib.sha256()
    for obj in scene.objects:
        h.update(obj.name.encode())
        h.update(np.ascontiguousarray(obj.mesh.vertices, dtype=np.float64).tobytes())
        h.update(np.ascontiguousarray(obj.mesh.faces, dtype=np.int64).tobytes())
        if obj.vertex_colors is not None:
            h.update(np.ascontiguousarray(obj.vertex_colors).tobytes())
        if obj.face_instance_ids is not None:
            h.update(np.ascontiguousarray(obj.face_instance_ids).tobytes())
    for g in scene.groups:
        h.update(g.name.encode())
        h.update(np.ascontiguousarray(g.transforms).tobytes())
        h.update(np.ascontiguousarray(g.instance_ids).tobytes())
        for p in g.prototypes:
            h.update(np.ascontiguousarray(p.mesh.vertices).tobytes())
            h.update(np.ascontiguousarray(p.mesh.faces).tobytes())
            if p.vertex_colors is not None:
                h.update(np.ascontiguousarray(p.vertex_colors).tobytes())
    return h.hexdigest()


def classes(scene: Scene) -> set[str]:
    return {o.semantic for o in scene.objects} | {
        p.semantic for g in scene.groups for p in g.prototypes
    }


@pytest.mark.parametrize("preset", PRESETS)
def test_same_seed_is_bit_identical(preset):
    a = build_scene(spec_for(preset, 7))
    b = build_scene(spec_for(preset, 7))
    assert fingerprint(a) == fingerprint(b)
    assert a.metadata == b.metadata


@pytest.mark.parametrize("preset", PRESETS)
def test_seeds_give_different_scenes(preset):
    scenes = [build_scene(spec_for(preset, s)) for s in range(3)]
    assert len({fingerprint(s) for s in scenes}) == 3
    key = "bank_distance_m" if preset in BANKED else "coast_distance_m"
    assert len({s.metadata[key] for s in scenes}) == 3


@pytest.mark.parametrize("preset", PRESETS)
@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_every_mesh_has_a_semantic_class_and_faces(preset, seed):
    scene = build_scene(spec_for(preset, seed))
    real = set(SEMANTIC_IDS) - {"unknown", "sky"}
    for obj in scene.objects:
        assert obj.semantic in real, obj.name
        assert len(obj.mesh.faces) > 0 and np.isfinite(obj.mesh.vertices).all(), obj.name
    for g in scene.groups:
        assert len({p.semantic for p in g.prototypes}) == 1, g.name
        for p in g.prototypes:
            assert p.semantic in real, g.name
        assert len(g.transforms) == len(g.instance_ids) > 0


@pytest.mark.parametrize("preset", PRESETS)
def test_each_preset_has_its_expected_classes(preset):
    for seed in range(4):
        got = classes(build_scene(spec_for(preset, seed)))
        missing = EXPECTED_CLASSES[preset] - got
        assert not missing, f"{preset} seed {seed} lacks {missing}"


def test_optional_content_appears_when_asked():
    lake = build_scene(spec_for("lake", 3, boat=True, hills=True))
    assert {"boat"} <= classes(lake) and any(o.name == "hills" for o in lake.objects)
    park = build_scene(spec_for("park", 3, boat_count=4, people_count=10))
    assert "boat" in classes(park)
    people = next(o for o in park.objects if o.semantic == "person")
    assert len(np.unique(people.face_instance_ids)) == 10
    river = build_scene(spec_for("river", 3, boat_count=2, bridge_count=2))
    assert river.metadata["bridge_count"] >= 1 and "boat" in classes(river)


def test_lake_forest_is_dense_and_instanced():
    scene = build_scene(spec_for("lake", 0))
    n_instances = sum(len(g.transforms) for g in scene.groups)
    assert n_instances >= 200
    assert len(scene.groups) >= 8  # several distinct prototypes
    tree_ids = np.concatenate([g.instance_ids for g in scene.groups])
    assert len(np.unique(tree_ids)) == len(tree_ids)


def test_front_trees_overhang_the_water():
    scene = build_scene(spec_for("lake", 1, bank_distance_m=40.0, shoreline="straight"))
    shore_y = scene.metadata["shoreline_curve"]["distance_m"]
    angle = np.radians(scene.metadata["shoreline_angle_deg"])
    over_water = 0
    for g in scene.groups:
        crown_lo = g.prototypes[0].mesh.bounds
        for xf in g.transforms:
            v = crown_lo @ xf[:3, :3].T + xf[:3, 3]
            shore_here = shore_y + np.tan(angle) * xf[0, 3]
            over_water += bool(v[:, 1].min() < shore_here - 1.0)
    assert over_water >= 20


def test_bank_distance_spans_the_range():
    for preset in ("lake", "park", "river"):
        d = [build_scene(spec_for(preset, s)).metadata["bank_distance_m"] for s in range(8)]
        assert all(10.0 <= v <= 150.0 for v in d), (preset, d)
        assert max(d) - min(d) > 30.0, (preset, d)


def test_fixing_one_parameter_keeps_the_other_draws():
    free = build_scene(spec_for("lake", 5))
    fixed = build_scene(spec_for("lake", 5, tree_count=50))
    for key in ("bank_distance_m", "shoreline", "bank_height_m", "conifer_fraction"):
        assert free.metadata[key] == fixed.metadata[key]
    bank_a = next(o for o in free.objects if o.name == "bank").mesh.vertices
    bank_b = next(o for o in fixed.objects if o.name == "bank").mesh.vertices
    assert np.array_equal(bank_a, bank_b)
