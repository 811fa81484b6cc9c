"""Produce one dataset sample: render a spec and write its files into a folder."""

from __future__ import annotations

import platform
from pathlib import Path
from typing import Any

from render.renderer import RenderResult, render_spec
from scenes.camera import camera_metadata
from scenes.spec import CONVENTIONS_VERSION, SceneSpec
from sweeps.io import atomic_write_json, atomic_write_text, write_exr, write_png

SAMPLE_FILES = {
    "image": "image.png",
    "radiance": "radiance.exr",
    "spec": "spec.json",
    "camera": "camera.json",
    "sample": "sample.json",
}


def camera_json(spec: SceneSpec) -> dict[str, Any]:
    """Contents of ``camera.json``: intrinsics, OpenCV pose, sun, conventions."""
    data = camera_metadata(spec.camera)
    data["conventions_version"] = CONVENTIONS_VERSION
    data["sun"] = {
        "elevation_deg": spec.sun.elevation_deg,
        "azimuth_deg_from_heading": spec.sun.azimuth_deg,
        "angular_diameter_deg": spec.sun.angular_diameter_deg,
        "direction_world": [float(v) for v in spec.sun_direction()],
    }
    return data


def write_render(result: RenderResult, folder: Path) -> dict[str, Any]:
    """Write image, radiance, spec, camera and sample metadata; return manifest fields."""
    spec = result.loaded.spec
    write_png(folder / SAMPLE_FILES["image"], result.image)
    write_exr(folder / SAMPLE_FILES["radiance"], result.radiance)
    atomic_write_text(folder / SAMPLE_FILES["spec"], spec.to_json() + "\n")
    atomic_write_json(folder / SAMPLE_FILES["camera"], camera_json(spec))
    info = {
        "variant": result.variant,
        "exposure": result.exposure,
        "metered_luminance": result.metered_luminance,
        "scene": result.loaded.scene.metadata,
        "timings_s": {k: round(v, 4) for k, v in result.timings_s.items()},
        "host": {"machine": platform.machine(), "python": platform.python_version()},
    }
    atomic_write_json(folder / SAMPLE_FILES["sample"], info)
    return {"variant": result.variant, "files": dict(SAMPLE_FILES), "timings_s": info["timings_s"]}


def produce_rendered(spec: SceneSpec, folder: Path, variant: str | None = None) -> dict[str, Any]:
    """Render ``spec`` and write the sample into ``folder``."""
    result = render_spec(spec, variant)
    return write_render(result, folder)
