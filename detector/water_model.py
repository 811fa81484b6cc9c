"""Per-image colour and texture models of water and of what is not water.

``water-edge`` (:mod:`detector.water_edge`) tells water from the rest by what the
image itself shows, in the manner of the semantic segmentation models fitted per
frame on USVs (Kristan et al. 2016): a Gaussian mixture is fitted to pixels that are
surely water (at first the bottom of the frame, later everything well below the
current waterline) and another to pixels that are surely not (at first the top of the
frame), and each pixel gets the log-likelihood ratio of the two.

Features, per pixel of a copy of the image ``work_width`` pixels wide (so every
window below scales with the image):

- CIE L*a*b* colour, after a Gaussian blur of 1 pixel;
- texture energy ``10 log10(1 + Jxx + Jyy)`` of the structure tensor (Sobel gradients of
  L*, Gaussian window of 1 pixel: a wider window spreads the strong gradient
  of the waterline itself several rows into the water, which then looks unlike water);
- anisotropy ``10 log10((1 + Jyy) / (1 + Jxx))``: wind waves seen from a low camera are
  foreshortened into horizontal streaks (strong vertical gradient, weak horizontal),
  trees and hulls are not.

Row position is deliberately *not* a feature: a model seeded at the bottom of the frame
would then call everything below its seed "water" and everything above "not water".

References
----------
M. Kristan, V. Sulic Kenk, S. Kovacic, J. Pers, "Fast image-based obstacle detection
from unmanned surface vehicles", IEEE Trans. Cybernetics 46(3), 2016.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

N_FEATURES = 5
COV_FLOOR = 1.0  # added to every covariance diagonal, in squared feature units
TENSOR_SIGMA = 1.0  # structure-tensor window, working pixels
GRADIENT_CAP_QUANTILE = 0.95  # gradients are clamped at this quantile of their magnitude


def pixel_features(
    image: np.ndarray,
    work_width: int,
    colour_sigma: float = 1.0,
    tensor_sigma: float = TENSOR_SIGMA,
) -> tuple[np.ndarray, float]:
    """Features of a ``work_width``-wide copy of ``image``: ``(h, w, 5) float32`` and the scale.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
        RGB.
    work_width : int
        Width of the working copy (its height keeps the aspect ratio, at least 16).
    colour_sigma, tensor_sigma : float
        Gaussian blur of the colour before L*a*b*, and the structure-tensor window,
        working pixels (0: none).

    Returns
    -------
    features : (h, w, 5) float32 ndarray
        L*, a*, b*, texture energy (dB), anisotropy (dB), see the module docstring.
    scale : float
        ``work_width / W``: working pixels per image pixel.
    """
    if image.ndim != 3 or image.shape[2] != 3:
        raise ValueError(f"image must be (H, W, 3), got {image.shape}")
    height, width = image.shape[:2]
    scale = work_width / width
    rows = max(16, int(round(height * scale)))
    small = cv2.resize(image, (work_width, rows), interpolation=cv2.INTER_AREA)
    small = small.astype(np.float32) / 255.0
    blurred = cv2.GaussianBlur(small, (0, 0), colour_sigma) if colour_sigma > 0 else small
    lab = cv2.cvtColor(blurred, cv2.COLOR_RGB2Lab)
    luma = cv2.cvtColor(small, cv2.COLOR_RGB2Lab)[..., 0]
    gx = cv2.Sobel(luma, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(luma, cv2.CV_32F, 0, 1, ksize=3)
    # clamp the few strongest gradients (object edges, the waterline itself), so that the
    # tensor window's tails do not make the rows next to an edge look textured
    cap = float(np.quantile(np.hypot(gx, gy), GRADIENT_CAP_QUANTILE)) + 1e-3
    gx, gy = np.clip(gx, -cap, cap), np.clip(gy, -cap, cap)
    jxx, jyy = gx * gx, gy * gy
    if tensor_sigma > 0:
        jxx = cv2.GaussianBlur(jxx, (0, 0), tensor_sigma)
        jyy = cv2.GaussianBlur(jyy, (0, 0), tensor_sigma)
    energy = 10.0 * np.log10(1.0 + jxx + jyy)
    anisotropy = 10.0 * np.log10((1.0 + jyy) / (1.0 + jxx))
    feats = np.stack([lab[..., 0], lab[..., 1], lab[..., 2], energy, anisotropy], axis=-1)
    return feats.astype(np.float32), scale


@dataclass(frozen=True)
class Mixture:
    """A Gaussian mixture with full covariances.

    Attributes
    ----------
    weights : (K,) ndarray
    means : (K, D) ndarray
    whiten : (K, D, D) ndarray
        Inverses of the lower Cholesky factors of the covariances.
    """

    weights: np.ndarray
    means: np.ndarray
    whiten: np.ndarray


def _joint(x: np.ndarray, mix: Mixture) -> np.ndarray:
    """``log w_k + log N(x | mu_k, C_k)`` for every sample and component: ``(N, K)``."""
    out = np.empty((x.shape[0], mix.weights.shape[0]))
    const = 0.5 * x.shape[1] * np.log(2.0 * np.pi)
    for k, (w, mean, white) in enumerate(zip(mix.weights, mix.means, mix.whiten)):
        z = (x - mean) @ white.T
        half_logdet = -np.log(np.diag(white)).sum()
        out[:, k] = np.log(w) - 0.5 * np.einsum("ij,ij->i", z, z) - half_logdet - const
    return out


def mixture_loglik(x: np.ndarray, mix: Mixture) -> np.ndarray:
    """Log-density of each row of ``x`` under ``mix``: ``(N,)``."""
    if x.ndim != 2 or x.shape[1] != mix.means.shape[1]:
        raise ValueError(f"x must be (N, {mix.means.shape[1]}), got {x.shape}")
    joint = _joint(x, mix)
    top = joint.max(axis=1)
    return top + np.log(np.exp(joint - top[:, None]).sum(axis=1))


def fit_mixture(x: np.ndarray, n_components: int, n_iter: int = 12) -> Mixture:
    """EM fit of a full-covariance Gaussian mixture, deterministically initialised.

    The samples are split into ``n_components`` equal parts along their first principal
    axis, which seeds the responsibilities; no random numbers are used, so the same
    samples always give the same mixture.

    Parameters
    ----------
    x : (N, D) ndarray
        Samples, ``N >= n_components``.
    n_components : int
    n_iter : int
        EM iterations.

    Returns
    -------
    Mixture

    Examples
    --------
    >>> x = np.concatenate([np.zeros((50, 2)), np.full((50, 2), 20.0)])
    >>> mix = fit_mixture(x, 2)
    >>> sorted(np.round(mix.means[:, 0]).tolist())
    [0.0, 20.0]
    """
    if x.ndim != 2 or x.shape[0] < n_components or n_components < 1:
        raise ValueError(f"need (N, D) samples with N >= {n_components}, got {x.shape}")
    x = x.astype(np.float64)
    n, d = x.shape
    centred = x - x.mean(axis=0)
    _, vecs = np.linalg.eigh(centred.T @ centred + 1e-9 * np.eye(d))
    order = np.argsort(centred @ vecs[:, -1], kind="stable")
    resp = np.zeros((n, n_components))
    for k, part in enumerate(np.array_split(order, n_components)):
        resp[part, k] = 1.0
    for _ in range(n_iter):
        mix = _m_step(x, resp)
        joint = _joint(x, mix)
        joint -= joint.max(axis=1, keepdims=True)
        resp = np.exp(joint)
        resp /= resp.sum(axis=1, keepdims=True)
    return _m_step(x, resp)


def _m_step(x: np.ndarray, resp: np.ndarray) -> Mixture:
    n, d = x.shape
    nk = resp.sum(axis=0) + 1e-9
    means = (resp.T @ x) / nk[:, None]
    whiten = np.empty((len(nk), d, d))
    for k in range(len(nk)):
        diff = x - means[k]
        cov = (resp[:, k, None] * diff).T @ diff / nk[k] + COV_FLOOR * np.eye(d)
        whiten[k] = np.linalg.inv(np.linalg.cholesky(cov))
    return Mixture(nk / n, means, whiten)


def strided_samples(features: np.ndarray, mask: np.ndarray, max_samples: int) -> np.ndarray:
    """At most ``max_samples`` feature rows where ``mask`` holds, evenly strided: ``(N, D)``."""
    if mask.shape != features.shape[:2]:
        raise ValueError(f"mask {mask.shape} does not match features {features.shape[:2]}")
    idx = np.flatnonzero(mask.ravel())
    if idx.size > max_samples:
        idx = idx[np.linspace(0, idx.size - 1, max_samples).astype(np.intp)]
    return features.reshape(-1, features.shape[-1])[idx].astype(np.float64)


def water_log_ratio(
    features: np.ndarray,
    water: np.ndarray,
    land: np.ndarray,
    n_water: int = 3,
    n_land: int = 3,
    outlier_quantile: float = 0.05,
    clip: float = 6.0,
    max_samples: int = 4000,
) -> np.ndarray:
    """Clipped log-likelihood ratio "water" against "not water" per pixel: ``(h, w)``.

    "Not water" is the land/sky mixture *or* an outlier floor: the water log-density
    below which only ``outlier_quantile`` of the water samples fall. A pixel the water
    model explains worse than its own worst 5 % is not water even when the land model,
    fitted on a few seed rows, does not explain it either.

    Parameters
    ----------
    features : (h, w, D) ndarray
        :func:`pixel_features`.
    water, land : (h, w) bool ndarray
        Seed pixels; ``land`` may be empty (then only the outlier floor).
    n_water, n_land : int
        Mixture components.
    outlier_quantile : float
    clip : float
        Ratios are clipped to ``[-clip, clip]`` (nats), so no single pixel decides.
    max_samples : int
        Samples per mixture fit.
    """
    if features.ndim != 3 or water.shape != features.shape[:2] or land.shape != water.shape:
        raise ValueError("features must be (h, w, D) and the seed masks (h, w)")
    x = features.reshape(-1, features.shape[-1]).astype(np.float64)
    seeds = strided_samples(features, water, max_samples)
    if seeds.shape[0] < 4 * n_water:
        raise ValueError("too few water seed pixels")
    water_mix = fit_mixture(seeds, n_water)
    floor = float(np.quantile(mixture_loglik(seeds, water_mix), outlier_quantile))
    other = np.full(x.shape[0], floor)
    land_seeds = strided_samples(features, land, max_samples)
    if land_seeds.shape[0] >= 4 * n_land:
        other = np.logaddexp(mixture_loglik(x, fit_mixture(land_seeds, n_land)), floor)
    ratio = np.clip(mixture_loglik(x, water_mix) - other, -clip, clip)
    return ratio.reshape(features.shape[:2])
