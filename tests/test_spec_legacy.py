"""Spec files of an older schema version keep their defaults, identity and bytes."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from render.renderer import render_spec
from scenes.spec import LEGACY_DEFAULTS, SCHEMA_VERSION, SceneSpec
from scenes.validation import SpecError

LEGACY = Path(__file__).parent / "data" / "legacy_v1"
#: Content hashes the code before schema 2 gave these two files (commit 5fb1921).
LEGACY_HASHES = {"plain": "aa8f16fb6af25d21", "denoised": "01197e6e559ede0a"}


#: The PNGs were rendered on an Intel Xeon. Dr.Jit's LLVM backend compiles for the host
#: CPU (vector width, fused multiply-add), so another CPU rounds some floats differently
#: in the last bits, and a pixel whose value lies on a quantisation boundary lands on the
#: neighbouring DN: 1 pixel of 3168 by 1 DN on an AMD EPYC. Same-machine byte identity
#: is tested in test_render_determinism.py; here at most 3 pixels may differ, by 1 DN.
CROSS_CPU_PIXELS, CROSS_CPU_DN = 3, 1


@pytest.mark.parametrize("name", sorted(LEGACY_HASHES))
def test_schema_1_spec_files_render_the_image_they_rendered_then(name):
    """Files written by the code before schema 2 (88x36 calibration wall, 32 spp).

    ``plain`` is a file from before the denoiser existed (no ``denoise`` key);
    ``denoised`` one that opted in (``denoise: true``, OIDN at high quality).
    The PNGs are the images that code rendered from them (llvm_ad_rgb), to the last
    bit on the machine that wrote them, to rounding on another CPU.
    """
    spec = SceneSpec.from_json((LEGACY / f"{name}.spec.json").read_text())
    assert spec.schema_version == 1 and spec.render.spp == 32
    assert spec.content_hash() == LEGACY_HASHES[name]  # same render seed
    image = render_spec(spec, "llvm_ad_rgb").image
    old = cv2.cvtColor(cv2.imread(str(LEGACY / f"{name}.image.png")), cv2.COLOR_BGR2RGB)
    diff = np.abs(image.astype(np.int16) - old.astype(np.int16)).max(axis=2)
    differ = int((diff > 0).sum())
    assert differ <= CROSS_CPU_PIXELS, f"{differ} of {diff.size} pixels differ"
    assert diff.max() <= CROSS_CPU_DN, f"a pixel differs by {diff.max()} DN"


def test_keys_an_older_spec_leaves_out_take_that_versions_defaults():
    old = SceneSpec.from_dict({"schema_version": 1, "render": {"max_depth": 3}})
    r, s = old.render, old.sensor
    assert (r.spp, r.denoise, r.guide_strata, r.denoise_quality) == (32, False, 2, "high")
    assert (s.read_noise_dn, s.shot_noise_gain) == (0.6, 0.05)
    assert old.render.max_depth == 3 and old.schema_version == 1
    new = SceneSpec.from_dict({"render": {"max_depth": 3}})
    assert new.schema_version == SCHEMA_VERSION == 2
    assert (new.render.spp, new.render.denoise) == (8, True)
    explicit = SceneSpec.from_dict({"schema_version": 1, "render": {"spp": 4, "denoise": True}})
    assert (explicit.render.spp, explicit.render.denoise) == (4, True)  # given keys win
    assert set(LEGACY_DEFAULTS) == {1}


def test_an_older_spec_round_trips_with_its_version_and_identity():
    old = SceneSpec.from_json((LEGACY / "plain.spec.json").read_text())
    again = SceneSpec.from_json(old.to_json())
    assert again == old and again.content_hash() == old.content_hash()
    assert json.loads(old.to_json())["schema_version"] == 1


@pytest.mark.parametrize("version", [0, 3, "1", 1.5])
def test_unknown_schema_versions_are_refused_naming_the_field(version):
    with pytest.raises(SpecError, match="schema_version"):
        SceneSpec.from_dict({"schema_version": version})
