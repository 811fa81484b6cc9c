"""Same spec + seed + variant -> byte-identical image.png; other seeds differ."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np

from render.renderer import render_spec
from scenes.spec import SceneSpec
from sweeps.io import encode_png

TINY_LAKE = {
    "camera": {"width_px": 88, "height_px": 36},
    "render": {"spp": 4},
    "content": {"preset": "lake", "params": {"tree_count": 40, "bank_distance_m": 30}},
}


def png_bytes(spec: SceneSpec, variant: str) -> bytes:
    return encode_png(render_spec(spec, variant).image)


def test_same_spec_same_bytes_other_seed_differs(variant):
    spec = SceneSpec.from_dict(TINY_LAKE)
    a, b = png_bytes(spec, variant), png_bytes(spec, variant)
    assert a == b
    other = png_bytes(spec.replace(seed=1), variant)
    assert other != a


def test_same_bytes_in_a_separate_process(variant, tmp_path):
    spec = SceneSpec.from_dict(TINY_LAKE)
    here = png_bytes(spec, variant)
    out = tmp_path / "img.png"
    code = (
        "import sys; from scenes.spec import SceneSpec; from render.renderer import "
        "render_spec; from sweeps.io import write_png\n"
        "spec = SceneSpec.from_json(open(sys.argv[1]).read())\n"
        "write_png(sys.argv[2], render_spec(spec, sys.argv[3]).image)"
    )
    (tmp_path / "spec.json").write_text(spec.to_json())
    subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "spec.json"), str(out), variant],
        check=True,
        timeout=300,
        cwd=os.path.dirname(os.path.dirname(__file__)),
    )
    assert out.read_bytes() == here


def test_lit_shoreline_is_not_blank(variant):
    res = render_spec(SceneSpec.from_dict(TINY_LAKE), variant)
    assert np.isfinite(res.radiance).all()
    assert res.image.std() > 10  # sky, trees and water are distinguishable
