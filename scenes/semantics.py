"""Semantic classes of scene geometry, shared by labels and ground truth.

Every mesh in a :class:`scenes.geometry.Scene` carries one of these class
names; :mod:`groundtruth` turns them into per-pixel labels. ``sky`` is what a
ray that hits nothing sees. The MaSTr1325/LaRS export maps everything that is
neither water nor sky to obstacle (0).
"""

from __future__ import annotations

#: name -> label id written to ``labels.png``. Ids are stable; append only.
SEMANTIC_IDS: dict[str, int] = {
    "unknown": 0,
    "water": 1,
    "sky": 2,
    "terrain": 3,
    "vegetation": 4,
    "building": 5,
    "bridge": 6,
    "boat": 7,
    "person": 8,
    "pole": 9,
    "railing": 10,
    "wall": 11,
    "buoy": 12,
    "pier": 13,
}

#: RGB colours for label visualisation, one per id.
SEMANTIC_COLOURS: dict[str, tuple[int, int, int]] = {
    "unknown": (0, 0, 0),
    "water": (30, 90, 200),
    "sky": (150, 210, 255),
    "terrain": (140, 100, 50),
    "vegetation": (40, 160, 40),
    "building": (200, 60, 60),
    "bridge": (230, 150, 30),
    "boat": (250, 250, 60),
    "person": (255, 0, 200),
    "pole": (120, 120, 120),
    "railing": (200, 200, 200),
    "wall": (160, 130, 110),
    "buoy": (255, 90, 0),
    "pier": (110, 70, 160),
}


def semantic_id(name: str) -> int:
    """Label id of a class name; raises ``ValueError`` for an unknown class."""
    try:
        return SEMANTIC_IDS[name]
    except KeyError:
        raise ValueError(
            f"unknown semantic class {name!r} (known: {', '.join(SEMANTIC_IDS)})"
        ) from None


def mastr_id(name: str) -> int:
    """MaSTr1325/LaRS semantic id: 0 = obstacle/land, 1 = water, 2 = sky."""
    return {"water": 1, "sky": 2}.get(name, 0)
