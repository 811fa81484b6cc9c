"""The USV camera as a pinhole model: intrinsics, pose, projection, rays.

Image convention (DESIGN.md): continuous coordinates with the origin at the
top-left corner of the top-left pixel, x right, y down; the centre of pixel
(row i, col j) is (j + 0.5, i + 0.5). The pose is given in the OpenCV camera
frame (x right, y down, z forward), so ``cv2.projectPoints`` accepts it.

Mount angles: ``heading_deg`` turns the optical axis clockwise seen from above
(0 = +Y); ``pitch_deg`` > 0 raises it above the horizon; ``roll_deg`` > 0
lowers the right (starboard) side of the camera. They are applied in that
order (yaw, then pitch about the camera's right axis, then roll about its
optical axis).
"""

from __future__ import annotations

import math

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
    uvw = cam @ intrinsics(camera).T
    with np.errstate(divide="ignore", invalid="ignore"):
        uv = uvw[:, :2] / uvw[:, 2:3]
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
    k_inv = np.linalg.inv(intrinsics(camera))
    pix = np.stack([u, v, np.ones_like(u)], axis=-1)
    d_cam = pix @ k_inv.T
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
    # Direction d(v) = A (u, v, 1); horizon where d_z = 0: linear in v.
    m = camera_axes_world(camera).T @ np.linalg.inv(intrinsics(camera))
    # d_z = m[2,0] u + m[2,1] v + m[2,2]
    with np.errstate(divide="ignore", invalid="ignore"):
        return -(m[2, 0] * u + m[2, 2]) / m[2, 1]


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
        "world_to_camera": world_to_camera(camera).tolist(),
        "camera_centre_world": camera_centre_world(camera).tolist(),
        "pose_convention": "OpenCV: x right, y down, z forward; X_cam = R X_world + t",
        "image_convention": "origin at top-left corner of top-left pixel; pixel (i, j) "
        "centre at (j + 0.5, i + 0.5)",
    }
