"""The USV camera as a pinhole model: intrinsics, pose, projection, rays.

Image convention (DESIGN.md): continuous coordinates with the origin at the
top-left corner of the top-left pixel, x right, y down; the centre of pixel
(row i, col j) is (j + 0.5, i + 0.5). The pose is given in the OpenCV camera
frame (x right, y down, z forward), so ``cv2.projectPoints`` accepts it.

Lens distortion follows OpenCV's model (Brown-Conrady: radial ``k1, k2,
k3``, tangential ``p1, p2``) on normalised coordinates ``(x, y) = (X/Z, Y/Z)``:

    r2 = x^2 + y^2,  s = 1 + k1 r2 + k2 r2^2 + k3 r2^3
    x_d = x s + 2 p1 x y + p2 (r2 + 2 x^2),  y_d = y s + p1 (r2 + 2 y^2) + 2 p2 x y

and then ``K``, so ``cv2.projectPoints(X, rvec, tvec, K, dist)`` with the
``K``, pose and ``dist_coeffs`` of ``camera.json`` gives :func:`project`
(the corner-origin convention sits in ``K``; distortion acts before it).
Rays invert it by Newton's method to 1e-12 (:func:`undistort_normalized`).

Mount angles: ``heading_deg`` turns the optical axis clockwise seen from above
(0 = +Y); ``pitch_deg`` > 0 raises it above the horizon; ``roll_deg`` > 0
lowers the right (starboard) side of the camera. They are applied in that
order (yaw, then pitch about the camera's right axis, then roll about its
optical axis).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from scenes.spec import CameraSpec


def render_rows(camera: CameraSpec) -> int:
    """Rows of the square-pixel film that a non-square-pixel image is resampled from.

    Mitsuba's perspective camera has square pixels only; an image with
    ``pixel_aspect`` != 1 is rendered at ``round(height * pixel_aspect)`` rows
    with the same horizontal focal length, then area-averaged to ``height``
    rows (see :func:`render.renderer.render_radiance`).
    """
    return int(round(camera.height_px * camera.pixel_aspect))


#: A distorted image is resampled from an ideal pinhole film this many times finer.
FILM_OVERSAMPLE = 2


@lru_cache(maxsize=32)
def ideal_film(camera: CameraSpec) -> tuple[int, int, float]:
    """(width, height, fx) of the pinhole film a distorted image is resampled from.

    The film is centred on the optical axis, ``FILM_OVERSAMPLE`` times finer than
    the image, and wide enough for the undistorted footprint of every pixel
    (plus 2 px). Without distortion it is the image's own film.
    """
    fx, _ = focal_lengths_px(camera)
    if not is_distorted(camera):
        return camera.width_px, render_rows(camera), fx
    w, h = camera.width_px, camera.height_px
    k = intrinsics(camera)
    uu = np.concatenate(
        [np.linspace(0, w, 257), np.linspace(0, w, 257), np.zeros(129), np.full(129, w)]
    )
    vv = np.concatenate(
        [np.zeros(257), np.full(257, h), np.linspace(0, h, 129), np.linspace(0, h, 129)]
    )
    xs, ys = undistort_normalized(
        (uu - k[0, 2]) / k[0, 0], (vv - k[1, 2]) / k[1, 1], camera.distortion()
    )
    o = FILM_OVERSAMPLE
    half_w = o * (fx * float(np.max(np.abs(xs))) + 2.0)
    half_h = o * (fx * float(np.max(np.abs(ys))) + 2.0)
    return 2 * int(math.ceil(half_w)), 2 * int(math.ceil(half_h)), o * fx


def film_hfov_deg(camera: CameraSpec) -> float:
    """Horizontal field of view of :func:`ideal_film` (the image's own without distortion)."""
    if not is_distorted(camera):
        return camera.hfov_deg
    width, _, fx_film = ideal_film(camera)
    return math.degrees(2.0 * math.atan(0.5 * width / fx_film))


def image_to_film(
    camera: CameraSpec, u: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous image coordinates -> continuous coordinates on :func:`ideal_film`."""
    k = intrinsics(camera)
    xn, yn = undistort_normalized(
        (u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1], camera.distortion()
    )
    width, height, fx_film = ideal_film(camera)
    return fx_film * xn + 0.5 * width, fx_film * yn + 0.5 * height


def focal_lengths_px(camera: CameraSpec) -> tuple[float, float]:
    """(fx, fy) in pixels: fx from the horizontal FOV; fy = fx for square pixels.

    With non-square pixels fy = fx * height / render_rows, i.e. fx divided by
    the effective pixel aspect (the nominal one rounded to whole film rows).

    Examples
    --------
    >>> round(focal_lengths_px(CameraSpec())[0], 4)
    767.0654
    """
    fx = 0.5 * camera.width_px / math.tan(math.radians(camera.hfov_deg) / 2.0)
    if camera.pixel_aspect == 1.0:
        return fx, fx
    return fx, fx * camera.height_px / render_rows(camera)


def is_distorted(camera: CameraSpec) -> bool:
    """Whether the camera has lens distortion."""
    return any(c != 0.0 for c in camera.distortion())


def distort_normalized(
    x: np.ndarray, y: np.ndarray, dist: tuple[float, ...]
) -> tuple[np.ndarray, np.ndarray]:
    """OpenCV's distortion of normalised coordinates (module docstring).

    Examples
    --------
    >>> [round(float(v), 6) for v in distort_normalized(0.5, 0.0, (-0.2, 0.0, 0.0, 0.0, 0.0))]
    [0.475, 0.0]
    """
    k1, k2, p1, p2, k3 = dist
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    r2 = x * x + y * y
    radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
    xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x)
    yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y
    return xd, yd


def undistort_normalized(
    xd: np.ndarray, yd: np.ndarray, dist: tuple[float, ...], tol: float = 1e-12
) -> tuple[np.ndarray, np.ndarray]:
    """Invert :func:`distort_normalized` by Newton's method (analytic Jacobian).

    Raises ``ValueError`` where it does not converge (a point outside the part
    of the image the distortion maps one-to-one).
    """
    k1, k2, p1, p2, k3 = dist
    xd = np.asarray(xd, dtype=np.float64)
    yd = np.asarray(yd, dtype=np.float64)
    x, y = xd.copy(), yd.copy()
    for _ in range(50):
        fx, fy = distort_normalized(x, y, dist)
        ex, ey = fx - xd, fy - yd
        if np.all(np.abs(ex) < tol) and np.all(np.abs(ey) < tol):
            break
        r2 = x * x + y * y
        radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3))
        d_radial = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2)  # d radial / d r2
        a = radial + 2.0 * x * x * d_radial + 2.0 * p1 * y + 6.0 * p2 * x
        b = 2.0 * x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y
        c = 2.0 * x * y * d_radial + 2.0 * p1 * x + 2.0 * p2 * y
        d = radial + 2.0 * y * y * d_radial + 6.0 * p1 * y + 2.0 * p2 * x
        det = a * d - b * c
        det = np.where(np.abs(det) < 1e-12, 1e-12, det)
        x = x - (d * ex - b * ey) / det
        y = y - (-c * ex + a * ey) / det
    fx, fy = distort_normalized(x, y, dist)
    r2 = x * x + y * y
    # The inverse must lie where r -> r (1 + k1 r^2 + ...) still rises (no fold-over).
    rising = 1.0 + r2 * (3.0 * k1 + r2 * (5.0 * k2 + 7.0 * k3 * r2)) > 0.0
    if (
        np.max(np.abs(fx - xd), initial=0.0) > 1e-9
        or np.max(np.abs(fy - yd), initial=0.0) > 1e-9
        or not np.all(rising)
    ):
        raise ValueError("lens distortion is not invertible at some pixels (too strong)")
    return x, y


def intrinsics(camera: CameraSpec) -> np.ndarray:
    """Camera matrix K, (3, 3), principal point at the image centre."""
    fx, fy = focal_lengths_px(camera)
    return np.array(
        [[fx, 0.0, camera.width_px / 2.0], [0.0, fy, camera.height_px / 2.0], [0.0, 0.0, 1.0]]
    )


def vertical_fov_deg(camera: CameraSpec) -> float:
    """Vertical field of view implied by K and the image height."""
    _, fy = focal_lengths_px(camera)
    return math.degrees(2.0 * math.atan(camera.height_px / 2.0 / fy))


def camera_axes_world(camera: CameraSpec) -> np.ndarray:
    """Rows: the camera's right, down and forward unit axes in world coordinates, (3, 3)."""
    h = math.radians(camera.heading_deg)
    p = math.radians(camera.pitch_deg)
    r = math.radians(camera.roll_deg)
    fwd = np.array([math.sin(h), math.cos(h), 0.0])
    right = np.array([math.cos(h), -math.sin(h), 0.0])
    up = np.array([0.0, 0.0, 1.0])
    fwd, up = fwd * math.cos(p) + up * math.sin(p), up * math.cos(p) - fwd * math.sin(p)
    down = -up
    right, down = right * math.cos(r) + down * math.sin(r), down * math.cos(r) - right * math.sin(r)
    return np.stack([right, down, fwd])


def camera_centre_world(camera: CameraSpec) -> np.ndarray:
    """Optical centre (x, y, z) in world metres, shape (3,)."""
    return np.array([camera.x_m, camera.y_m, camera.height_m])


def world_to_camera(camera: CameraSpec) -> np.ndarray:
    """4x4 rigid transform world -> OpenCV camera frame (x right, y down, z fwd)."""
    rot = camera_axes_world(camera)
    out = np.eye(4)
    out[:3, :3] = rot
    out[:3, 3] = -rot @ camera_centre_world(camera)
    return out


def project(camera: CameraSpec, points_world: np.ndarray) -> np.ndarray:
    """Project world points to continuous pixel coordinates.

    Parameters
    ----------
    camera : CameraSpec
    points_world : (N, 3) or (3,) ndarray
        Metres, world frame.

    Returns
    -------
    (N, 2) or (2,) ndarray
        (u, v) = (x, y) image coordinates; NaN for points at or behind the
        camera plane.
    """
    pts = np.asarray(points_world, dtype=np.float64)
    if pts.shape[-1] != 3:
        raise ValueError(f"points_world must have shape (N, 3), got {pts.shape}")
    single = pts.ndim == 1
    pts = pts.reshape(-1, 3)
    xf = world_to_camera(camera)
    cam = pts @ xf[:3, :3].T + xf[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        xn, yn = cam[:, 0] / cam[:, 2], cam[:, 1] / cam[:, 2]
    if is_distorted(camera):
        xn, yn = distort_normalized(xn, yn, camera.distortion())
    k = intrinsics(camera)
    uv = np.stack([k[0, 0] * xn + k[0, 2], k[1, 1] * yn + k[1, 2]], axis=1)
    uv[cam[:, 2] <= 1e-12] = np.nan
    return uv[0] if single else uv


def pixel_ray(camera: CameraSpec, u: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World rays through continuous pixel coordinates.

    Parameters
    ----------
    camera : CameraSpec
    u, v : array_like, same shape S
        Image x (column direction) and y (row direction), continuous.

    Returns
    -------
    origins : (*S, 3) ndarray
        The optical centre, repeated.
    directions : (*S, 3) ndarray
        Unit vectors in world coordinates.
    """
    u = np.asarray(u, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    if u.shape != v.shape:
        raise ValueError(f"u and v must have the same shape, got {u.shape} and {v.shape}")
    k = intrinsics(camera)
    xn, yn = (u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1]
    if is_distorted(camera):
        xn, yn = undistort_normalized(xn, yn, camera.distortion())
    d_cam = np.stack([xn, yn, np.ones_like(xn)], axis=-1)
    d_world = d_cam @ camera_axes_world(camera)
    d_world /= np.linalg.norm(d_world, axis=-1, keepdims=True)
    origins = np.broadcast_to(camera_centre_world(camera), d_world.shape).copy()
    return origins, d_world


def horizon_row(camera: CameraSpec, u: np.ndarray) -> np.ndarray:
    """Row of the true (infinitely distant) horizon at image columns ``u``.

    The horizon is the image of directions with zero elevation; NaN where the
    column does not cross it within the vertical extent of a ray bundle.
    """
    u = np.asarray(u, dtype=np.float64)
    if is_distorted(camera):
        return _horizon_row_by_bisection(camera, u)
    # Direction d(v) = A (u, v, 1); horizon where d_z = 0: linear in v.
    m = camera_axes_world(camera).T @ np.linalg.inv(intrinsics(camera))
    # d_z = m[2,0] u + m[2,1] v + m[2,2]
    with np.errstate(divide="ignore", invalid="ignore"):
        return -(m[2, 0] * u + m[2, 2]) / m[2, 1]


def _horizon_row_by_bisection(camera: CameraSpec, u: np.ndarray) -> np.ndarray:
    """Distorted camera: the row where the ray's elevation changes sign, inside the image."""
    h = camera.height_px
    lo = np.zeros_like(u)  # top row: rays above the horizon
    hi = np.full_like(u, float(h))
    z_lo = pixel_ray(camera, u, lo)[1][..., 2]
    z_hi = pixel_ray(camera, u, hi)[1][..., 2]
    inside = (z_lo > 0.0) & (z_hi < 0.0)
    for _ in range(50):
        mid = 0.5 * (lo + hi)
        up = pixel_ray(camera, u, mid)[1][..., 2] > 0.0
        lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
    return np.where(inside, 0.5 * (lo + hi), np.nan)


def camera_metadata(camera: CameraSpec) -> dict:
    """The dict written to ``camera.json`` (without the conventions version)."""
    return {
        "model": camera.model,
        "width": camera.width_px,
        "height": camera.height_px,
        "hfov_deg": camera.hfov_deg,
        "vfov_deg": vertical_fov_deg(camera),
        "focal_length_mm": camera.focal_length_mm,
        "pixel_aspect": camera.pixel_aspect,
        "pixel_aspect_effective": focal_lengths_px(camera)[0] / focal_lengths_px(camera)[1],
        "K": intrinsics(camera).tolist(),
        "dist_coeffs": list(camera.distortion()),
        "distortion_model": "OpenCV (k1, k2, p1, p2, k3) on normalised coordinates",
        "world_to_camera": world_to_camera(camera).tolist(),
        "camera_centre_world": camera_centre_world(camera).tolist(),
        "pose_convention": "OpenCV: x right, y down, z forward; X_cam = R X_world + t",
        "image_convention": "origin at top-left corner of top-left pixel; pixel (i, j) "
        "centre at (j + 0.5, i + 0.5)",
    }
