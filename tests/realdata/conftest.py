"""Tiny generated image/mask folders in the dataset layouts (never real photographs)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import pytest

H, W, SHORE = 40, 56, 22  # image size; water starts at row SHORE (truth y = 22)


def scene(shore: int = SHORE, h: int = H, w: int = W) -> tuple[np.ndarray, np.ndarray]:
    """RGB image (sky, bank, dark water) and its MaSTr ids (2 sky, 0 bank, 1 water)."""
    ids = np.zeros((h, w), np.uint8)
    ids[: shore // 2] = 2
    ids[shore:] = 1
    image = np.zeros((h, w, 3), np.uint8)
    image[ids == 2] = (200, 220, 250)
    image[ids == 0] = (60, 120, 50)
    image[ids == 1] = (30, 50, 90)
    return image, ids


def write_rgb(path: Path, image: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), cv2.cvtColor(image, cv2.COLOR_RGB2BGR))


def write_grey(path: Path, ids: np.ndarray) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), ids)


def mastr_folder(root: Path, n: int = 3) -> Path:
    """``NNNN.jpg`` + ``NNNNm.png``; image k has its shore at row SHORE + k."""
    for k in range(n):
        image, ids = scene(SHORE + k)
        write_rgb(root / f"{k:04d}.jpg", image)
        write_grey(root / f"{k:04d}m.png", ids)
    return root


def lars_folder(root: Path, n: int = 2) -> Path:
    """``images/`` + ``semantic_masks/``; the ignore id 255 covers columns 0..4 above the water."""
    for k in range(n):
        image, ids = scene(SHORE + k)
        ids[SHORE + k - 3 : SHORE + k, :5] = 255
        write_rgb(root / "images" / f"frame_{k}.jpg", image)
        write_grey(root / "semantic_masks" / f"frame_{k}.png", ids)
    return root


class Fixtures:
    """The helpers above, handed to tests as one fixture object."""

    H, W, SHORE = H, W, SHORE
    scene = staticmethod(scene)
    write_rgb = staticmethod(write_rgb)
    write_grey = staticmethod(write_grey)
    mastr_folder = staticmethod(mastr_folder)
    lars_folder = staticmethod(lars_folder)


@pytest.fixture
def fx() -> type[Fixtures]:
    return Fixtures


@pytest.fixture
def offset_detector():
    """Register ``test-offset`` (truth + 2 px on the default shore) for one test."""
    from detector import base

    saved = dict(base._REGISTRY)

    @dataclass(frozen=True)
    class NoParams:
        pass

    def body(image, params):
        y = np.full(image.shape[1], SHORE + 2.0)
        return base.found(y, {}, {})

    base.register("test-offset", NoParams, "test: a flat line at SHORE + 2")(body)
    yield "test-offset"
    base._REGISTRY.clear()
    base._REGISTRY.update(saved)


@pytest.fixture
def restore_registry():
    """Put the detector registry back as it was after the test (entry points add to it)."""
    from detector import base

    saved = dict(base._REGISTRY)
    yield
    base._REGISTRY.clear()
    base._REGISTRY.update(saved)
