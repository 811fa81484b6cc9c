"""Per-pixel semantic labels and instance ids from the pixel-centre rays."""

from __future__ import annotations

import numpy as np

from groundtruth.raycast import Hits, instance_of_hits, semantic_of_hits
from render.mitsuba_scene import LoadedScene
from scenes.semantics import SEMANTIC_COLOURS, SEMANTIC_IDS, mastr_id

#: LaRS uses 255 and MaSTr1325 uses 4 for "ignore"; we never need it (every
#: pixel's class is known exactly), so the export holds only 0, 1, 2.
MASTR_LEGEND = {"obstacle": 0, "water": 1, "sky": 2}


def semantic_labels(loaded: LoadedScene, hits: Hits) -> np.ndarray:
    """(H, W) uint8 ids of :data:`scenes.semantics.SEMANTIC_IDS`."""
    cam = loaded.spec.camera
    names = semantic_of_hits(loaded, hits)
    lut = {name: SEMANTIC_IDS[name] for name in set(names)}
    ids = np.array([lut[n] for n in names], dtype=np.uint8)
    return ids.reshape(cam.height_px, cam.width_px)


def instance_labels(loaded: LoadedScene, hits: Hits) -> np.ndarray:
    """(H, W) uint16 object instance ids (0 = none: water, sky, terrain...)."""
    cam = loaded.spec.camera
    ids = instance_of_hits(loaded, hits)
    return np.clip(ids, 0, 65535).astype(np.uint16).reshape(cam.height_px, cam.width_px)


def mastr_labels(labels: np.ndarray) -> np.ndarray:
    """MaSTr1325/LaRS semantic mask: 0 = obstacle/land, 1 = water, 2 = sky."""
    lut = np.zeros(256, dtype=np.uint8)
    for name, k in SEMANTIC_IDS.items():
        lut[k] = mastr_id(name)
    return lut[labels]


def colourise(ids: np.ndarray, colours_by_id: dict[int, tuple[int, int, int]]) -> np.ndarray:
    """(H, W, 3) uint8 picture of an id map."""
    lut = np.zeros((256, 3), dtype=np.uint8)
    for k, rgb in colours_by_id.items():
        lut[k] = rgb
    return lut[ids]


def label_legend() -> dict:
    """The legend written to ``labels.json``."""
    return {
        "labels.png": {name: k for name, k in SEMANTIC_IDS.items()},
        "labels_mastr.png": MASTR_LEGEND,
        "instances.png": "uint16 object instance id per pixel, 0 = none",
        "colours": {name: list(SEMANTIC_COLOURS[name]) for name in SEMANTIC_IDS},
    }
