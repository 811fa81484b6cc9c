"""Lens distortion in the image: resampling the ideal pinhole film (scenes.camera).

Mitsuba renders a pinhole camera. A distorted camera is rendered as the
pinhole film of :func:`scenes.camera.ideal_film` (centred, twice as fine,
wide enough for every pixel), and each output pixel is the mean of the film,
bilinearly interpolated, at ``strata`` x ``strata`` points of the pixel mapped
through the inverse distortion (:func:`scenes.camera.image_to_film`). The
points are the same for every frame of a camera, so the maps are cached.
Symmetric interpolation kernels do not move an edge: the rendered edge
agrees with the ray-cast truth, which uses the same camera model (tested).
"""

from __future__ import annotations

from functools import lru_cache

import cv2
import numpy as np

from scenes.camera import ideal_film, image_to_film
from scenes.spec import CameraSpec

STRATA = 3


@lru_cache(maxsize=8)
def _maps(camera: CameraSpec, strata: int) -> list[tuple[np.ndarray, np.ndarray]]:
    h, w = camera.height_px, camera.width_px
    out = []
    for a in range(strata):
        for b in range(strata):
            u = np.arange(w)[None, :] + (b + 0.5) / strata
            v = np.arange(h)[:, None] + (a + 0.5) / strata
            fu, fv = image_to_film(camera, *np.broadcast_arrays(u, v))
            # cv2.remap samples at pixel-centre-integer coordinates.
            out.append(((fu - 0.5).astype(np.float32), (fv - 0.5).astype(np.float32)))
    return out


def distort_film(film: np.ndarray, camera: CameraSpec, strata: int = STRATA) -> np.ndarray:
    """(H, W, C) image of the distorted camera from its (Hf, Wf, C) ideal film.

    Parameters
    ----------
    film : (Hf, Wf, C) float ndarray
        Radiance (or any per-pixel quantity) on :func:`scenes.camera.ideal_film`.
    camera : CameraSpec
    strata : int
        Sample points per pixel and axis.
    """
    width, height, _ = ideal_film(camera)
    if film.shape[:2] != (height, width):
        raise ValueError(f"film {film.shape[:2]} is not the camera's ideal film {(height, width)}")
    src = np.ascontiguousarray(film, dtype=np.float32)
    acc = None
    for mx, my in _maps(camera, strata):
        s = cv2.remap(src, mx, my, interpolation=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        acc = s if acc is None else acc + s
    out = acc / float(strata * strata)
    return out.reshape(camera.height_px, camera.width_px, *film.shape[2:])
