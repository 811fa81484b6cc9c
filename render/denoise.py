"""Denoising of the linear radiance with Intel Open Image Denoise (OIDN).

The path tracer's radiance is denoised *before* the sensor pipeline, so the
camera noise that :mod:`render.sensor` adds afterwards is the only noise in
the 8-bit image. OIDN is guided by two auxiliary images of the same pixels:

- ``albedo``: the diffuse reflectance seen through the pixel, in [0, 1];
- ``normal``: the shading normal there (world frame), in [-1, 1], and 0 on
  the sky.

Both are computed here by ray casting in the loaded scene at fixed
stratified sub-pixel positions (``strata`` x ``strata`` per pixel, the box
footprint of the film), so they are noise-free and deterministic. Water is a
dielectric coat over a turbid body: most of what a low camera sees on it is a
mirror image. A first-hit albedo would tell OIDN that the water is one flat
colour and it would blur the reflected bank into it. Following OIDN's advice
for specular surfaces, the guide of a water hit is therefore the Fresnel
mix of the body's albedo and the guide of what the mirror ray hits:

    albedo = (1 - F) * albedo_body + F * albedo_reflected        (sky: 1)
    normal = (1 - F) * n_water     + F * n_reflected             (sky: 0)

with F the unpolarised Fresnel reflectance of the water's IOR at the view
angle. The guides are noise-free, so OIDN is told so (``clean_aux``) and
keeps their edges. The result is deterministic (tested across processes).
"""

from __future__ import annotations

import numpy as np

from render.backend import is_vectorised, mitsuba
from render.mitsuba_scene import LoadedScene
from scenes.camera import render_rows

SKY_ALBEDO = 1.0
WATER_IOR_DEFAULT = 1.333


def fresnel_dielectric(cos_i: np.ndarray, ior: float) -> np.ndarray:
    """Unpolarised Fresnel reflectance of a smooth dielectric seen from outside.

    Parameters
    ----------
    cos_i : (N,) float ndarray
        Cosine of the angle between the view ray and the surface normal.
    ior : float
        Relative index of refraction (inside / outside).

    Examples
    --------
    >>> fresnel_dielectric(np.array([1.0, 0.0]), 1.5).round(4).tolist()
    [0.04, 1.0]
    """
    c = np.clip(np.abs(cos_i), 0.0, 1.0)
    sin_t2 = (1.0 - c**2) / ior**2
    cos_t = np.sqrt(np.clip(1.0 - sin_t2, 0.0, 1.0))
    rs = (c - ior * cos_t) / np.maximum(c + ior * cos_t, 1e-12)
    rp = (ior * c - cos_t) / np.maximum(ior * c + cos_t, 1e-12)
    return np.where(sin_t2 >= 1.0, 1.0, 0.5 * (rs**2 + rp**2))


def _surface_guides(loaded: LoadedScene, ray) -> tuple[np.ndarray, ...]:
    """(valid, shape index, albedo (N,3), shading normal (N,3), point (N,3)) of one ray batch."""
    pi = loaded.mi_scene.ray_intersect_preliminary(ray)
    si = pi.compute_surface_interaction(ray)
    albedo = si.bsdf(ray).eval_diffuse_reflectance(si)
    if is_vectorised(loaded.variant):  # one kernel for all outputs, not one per conversion
        import drjit as dr

        dr.eval(pi.t, pi.shape_index, albedo, si.sh_frame.n, si.p)
    # np.asarray first: a direct dtype conversion of a Dr.Jit array is ~100x slower.
    valid = np.atleast_1d(np.asarray(pi.is_valid())).astype(bool)
    shape = np.atleast_1d(np.asarray(pi.shape_index)).astype(np.int64)
    alb, nrm, pos = (
        np.asarray(v).astype(np.float64).reshape(3, -1).T for v in (albedo, si.sh_frame.n, si.p)
    )
    return valid, shape, alb, nrm, pos


def _trace(loaded: LoadedScene, origins: np.ndarray, directions: np.ndarray):
    """Guides of the first hits of N rays, all variants; batched in JIT, looped in scalar."""
    mi = mitsuba(loaded.variant)
    if is_vectorised(loaded.variant):
        o = np.ascontiguousarray(origins, dtype=np.float32)
        d = np.ascontiguousarray(directions, dtype=np.float32)
        ray = mi.Ray3f(
            o=mi.Point3f(o[:, 0], o[:, 1], o[:, 2]), d=mi.Vector3f(d[:, 0], d[:, 1], d[:, 2])
        )
        return _surface_guides(loaded, ray)
    n = len(origins)
    valid, shape = np.zeros(n, bool), np.full(n, -1, np.int64)
    alb, nrm, pos = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 3))
    for k in range(n):
        ray = mi.Ray3f(mi.Point3f(*map(float, origins[k])), mi.Vector3f(*map(float, directions[k])))
        pi = loaded.mi_scene.ray_intersect_preliminary(ray)
        if not pi.is_valid():  # scalar: no BSDF to ask on a miss
            continue
        valid[k], shape[k], alb[k], nrm[k], pos[k] = (v[0] for v in _surface_guides(loaded, ray))
    return valid, shape, alb, nrm, pos


def _camera_rays(loaded: LoadedScene, strata: int) -> tuple[np.ndarray, np.ndarray]:
    """Origins and unit directions of the film's rays at strata x strata points per pixel."""
    mi = mitsuba(loaded.variant)
    cam = loaded.spec.camera
    w, h = cam.width_px, render_rows(cam)
    offs = (np.arange(strata) + 0.5) / strata
    uu = (np.arange(w)[None, :, None, None] + offs[None, None, None, :]) / w
    vv = (np.arange(h)[:, None, None, None] + offs[None, None, :, None]) / h
    u = np.broadcast_to(uu, (h, w, strata, strata)).ravel().astype(np.float32)
    v = np.broadcast_to(vv, (h, w, strata, strata)).ravel().astype(np.float32)
    sensor = loaded.mi_scene.sensors()[0]
    if is_vectorised(loaded.variant):
        ray, _ = sensor.sample_ray(0.0, 0.5, mi.Point2f(u, v), mi.Point2f(0.5, 0.5))
        return np.asarray(ray.o).astype(np.float64).T, np.asarray(ray.d).astype(np.float64).T
    o = np.empty((u.size, 3))
    d = np.empty((u.size, 3))
    for k in range(u.size):
        ray, _ = sensor.sample_ray(
            0.0, 0.5, mi.Point2f(float(u[k]), float(v[k])), mi.Point2f(0.5, 0.5)
        )
        o[k] = [float(c) for c in ray.o]
        d[k] = [float(c) for c in ray.d]
    return o, d


def guide_images(
    loaded: LoadedScene, strata: int = 2, water_ior: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Albedo and normal guide images of the rendered film, see the module docstring.

    Parameters
    ----------
    loaded : LoadedScene
    strata : int
        Sub-pixel positions per axis (``strata**2`` rays per pixel).
    water_ior : float, optional
        IOR for the Fresnel mix on water; default that of the scene's water material.

    Returns
    -------
    albedo, normal : (H_film, W, 3) float32 ndarray
        ``H_film`` is :func:`scenes.camera.render_rows` (the square-pixel film).
    """
    if strata < 1:
        raise ValueError(f"strata must be >= 1, got {strata}")
    cam = loaded.spec.camera
    w, h = cam.width_px, render_rows(cam)
    origins, dirs = _camera_rays(loaded, strata)
    valid, shape, alb, nrm, pos = _trace(loaded, origins, dirs)
    water_idx = [k for k, s in enumerate(loaded.shape_semantics) if s == "water"]
    on_water = valid & np.isin(shape, water_idx)
    alb = np.where(valid[:, None], alb, SKY_ALBEDO)
    nrm = np.where(valid[:, None], nrm, 0.0)
    if np.any(on_water):
        d = dirs[on_water] / np.linalg.norm(dirs[on_water], axis=1, keepdims=True)
        n = nrm[on_water]
        n = np.where((np.einsum("ij,ij->i", n, d) > 0)[:, None], -n, n)
        cos_i = -np.einsum("ij,ij->i", n, d)
        ior = water_ior if water_ior is not None else _water_ior(loaded)
        f = fresnel_dielectric(cos_i, ior)[:, None]
        refl = d + 2.0 * cos_i[:, None] * n
        r_valid, _, r_alb, r_nrm, _ = _trace(loaded, pos[on_water] + 1e-3 * n, refl)
        r_alb = np.where(r_valid[:, None], r_alb, SKY_ALBEDO)
        r_nrm = np.where(r_valid[:, None], r_nrm, 0.0)
        alb[on_water] = (1.0 - f) * alb[on_water] + f * r_alb
        nrm[on_water] = (1.0 - f) * n + f * r_nrm
    shape4 = (h, w, strata * strata, 3)
    albedo = alb.reshape(shape4).mean(axis=2).clip(0.0, 1.0)
    normal = nrm.reshape(shape4).mean(axis=2).clip(-1.0, 1.0)
    return albedo.astype(np.float32), normal.astype(np.float32)


def _water_ior(loaded: LoadedScene) -> float:
    for obj in loaded.scene.objects:
        if obj.semantic == "water" and getattr(obj.material, "ior", None):
            return float(obj.material.ior)
    return WATER_IOR_DEFAULT


def denoise_radiance(radiance: np.ndarray, albedo: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """OIDN's ``RT`` filter (HDR) on linear radiance with its guide images.

    Parameters
    ----------
    radiance, albedo, normal : (H, W, 3) float ndarray
        Same shape; albedo in [0, 1], normal in [-1, 1].

    Returns
    -------
    (H, W, 3) float32 ndarray
        Denoised radiance, negatives clipped to 0.
    """
    if radiance.ndim != 3 or radiance.shape[2] != 3:
        raise ValueError(f"radiance must have shape (H, W, 3), got {radiance.shape}")
    if albedo.shape != radiance.shape or normal.shape != radiance.shape:
        raise ValueError(
            f"guides must match the radiance {radiance.shape}: "
            f"albedo {albedo.shape}, normal {normal.shape}"
        )
    import pyoidn  # lazy: only renders that denoise pay for the import

    out = pyoidn.denoise(
        np.ascontiguousarray(radiance, dtype=np.float32),
        np.ascontiguousarray(albedo, dtype=np.float32),
        np.ascontiguousarray(normal, dtype=np.float32),
        hdr=True,
        clean_aux=True,  # the guides are ray-cast at fixed points: noise-free
    )
    return np.maximum(np.asarray(out, dtype=np.float32), 0.0)
