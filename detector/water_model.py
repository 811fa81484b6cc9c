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

import functools
from dataclasses import dataclass

import cv2
import numpy as np

from .noise import noise_sigma

N_FEATURES = 5
COV_FLOOR = 1.0  # added to every covariance diagonal, in squared feature units
TENSOR_SIGMA = 1.0  # structure-tensor window, working pixels
GRADIENT_CAP_QUANTILE = 0.95  # gradients are clamped at this quantile of their magnitude
SOBEL_GAIN = 12.0  # sum of the squares of the 3x3 Sobel kernel: its gain on white noise power


def pixel_features(
    image: np.ndarray,
    work_width: int,
    colour_sigma: float = 1.0,
    tensor_sigma: float = TENSOR_SIGMA,
    noise_blur: float = 0.0,
    noise_share: float = 0.0,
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
    noise_blur : float
        The least blur against sensor noise, working pixels: both sigmas are raised to it
        (:func:`detector.noise.denoise_sigma`; 0 on a clean frame).
    noise_share : float
        The share of the working L*'s noise power (:func:`detector.noise.noise_sigma`)
        taken off the structure tensor: white noise adds the same energy to both of its
        diagonal terms, so it raises every pixel's texture energy and pulls its anisotropy
        to 0 dB (a smooth near band of water under noise stops looking like the streaked
        chop above it). 0: none.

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
    colour_sigma, tensor_sigma = max(colour_sigma, noise_blur), max(tensor_sigma, noise_blur)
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
    if noise_share > 0:  # white noise adds 12 sigma^2 to each (12: the Sobel's sum of squares)
        excess = np.float32(SOBEL_GAIN * noise_share * noise_sigma(luma) ** 2)
        jxx, jyy = np.maximum(jxx - excess, 0.0), np.maximum(jyy - excess, 0.0)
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


def quadratic_design(x: np.ndarray, centre: np.ndarray) -> np.ndarray:
    """Monomials of ``x - centre`` up to degree 2, one per row: ``(D (D + 1) / 2 + D + 1, N)``.

    Rows: the products ``u_i u_j`` for ``i <= j`` (row-major upper triangle), then
    ``u_i``, then 1. A Gaussian's log-density is linear in them, so one matrix product
    scores every sample under every component (:func:`mixture_coefficients`), and the
    sums of an EM M-step are one product of the responsibilities with them. Samples run
    along the rows, so every product and reduction reads contiguous memory.

    The second moments are raw (not about each component's mean); with the features'
    ranges (|u| < ~100) and the covariance floor of 1, float64 loses ~1e-12 of it.
    """
    if x.ndim != 2 or centre.shape != (x.shape[1],):
        raise ValueError(f"x must be (N, D) and centre (D,), got {x.shape}, {centre.shape}")
    n, d = x.shape
    n_quad = d * (d + 1) // 2
    out = np.empty((n_quad + d + 1, n))
    u = out[n_quad : n_quad + d]
    np.subtract(x.T, centre[:, None], out=u)
    row = 0
    for i in range(d):
        for j in range(i, d):
            np.multiply(u[i], u[j], out=out[row])
            row += 1
    out[-1] = 1.0
    return out


@functools.cache
def _triangle(d: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Row-major upper-triangle indices of a ``d x d`` matrix, and 1 / 2 for (off-)diagonal."""
    iu, ju = np.triu_indices(d)
    twice = np.where(iu == ju, 1.0, 2.0)
    for a in (iu, ju, twice):
        a.setflags(write=False)
    return iu, ju, twice


def mixture_coefficients(mix: Mixture, centre: np.ndarray) -> np.ndarray:
    """Coefficients ``(D (D + 1) / 2 + D + 1, K)`` of ``log w_k + log N(x | mu_k, C_k)``.

    For the monomials of :func:`quadratic_design` with the same ``centre``:
    ``-(u - m)' P (u - m) / 2`` with ``m = mu - centre`` and ``P = C^-1``, expanded.
    """
    d = mix.means.shape[1]
    iu, ju, twice = _triangle(d)
    prec = np.swapaxes(mix.whiten, 1, 2) @ mix.whiten  # (K, D, D)
    m = mix.means - centre
    pm = np.einsum("kij,kj->ki", prec, m)
    half_logdet = -np.log(np.diagonal(mix.whiten, axis1=1, axis2=2)).sum(axis=1)
    const = 0.5 * d * np.log(2.0 * np.pi)
    return np.concatenate(
        [
            (-0.5 * twice) * prec[:, iu, ju],
            pm,
            (np.log(mix.weights) - 0.5 * np.einsum("ki,ki->k", m, pm) - half_logdet - const)[
                :, None
            ],
        ],
        axis=1,
    ).T


def _logsumexp_components(joint: np.ndarray) -> np.ndarray:
    """``log sum_k exp(joint[k])`` of a ``(K, N)`` array: ``(N,)``."""
    top = np.max(joint, axis=0)
    total = np.zeros_like(top)
    for row in joint:
        total += np.exp(row - top)
    return top + np.log(total)


def mixture_loglik(x: np.ndarray, mix: Mixture) -> np.ndarray:
    """Log-density of each row of ``x`` under ``mix``: ``(N,)``."""
    if x.ndim != 2 or x.shape[1] != mix.means.shape[1]:
        raise ValueError(f"x must be (N, {mix.means.shape[1]}), got {x.shape}")
    centre = mix.weights @ mix.means
    return _logsumexp_components(mixture_coefficients(mix, centre).T @ quadratic_design(x, centre))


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
    centre = x.mean(axis=0)
    centred = x - centre
    _, vecs = np.linalg.eigh(centred.T @ centred + 1e-9 * np.eye(d))
    order = np.argsort(centred @ vecs[:, -1], kind="stable")
    resp = np.zeros((n_components, n))
    for k, part in enumerate(np.array_split(order, n_components)):
        resp[k, part] = 1.0
    design = quadratic_design(x, centre)
    for _ in range(n_iter):
        joint = mixture_coefficients(_m_step(design, resp, d, centre), centre).T @ design
        joint -= joint.max(axis=0, keepdims=True)
        resp = np.exp(joint)
        resp /= resp.sum(axis=0, keepdims=True)
    return _m_step(design, resp, d, centre)


def _m_step(design: np.ndarray, resp: np.ndarray, d: int, centre: np.ndarray) -> Mixture:
    """Weights, means and whitening of each component from the weighted monomial sums."""
    n = design.shape[1]
    sums = resp @ design.T  # (K, n_monomials): sum r u_i u_j, sum r u_i, sum r
    nk = sums[:, -1] + 1e-9
    iu, ju, _ = _triangle(d)
    m = sums[:, iu.size : iu.size + d] / nk[:, None]
    second = np.empty((resp.shape[0], d, d))
    second[:, iu, ju] = sums[:, : iu.size] / nk[:, None]
    second[:, ju, iu] = second[:, iu, ju]
    cov = second - m[:, :, None] * m[:, None, :] + COV_FLOOR * np.eye(d)
    whiten = np.linalg.inv(np.linalg.cholesky(cov))
    return Mixture(nk / n, m + centre, whiten)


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
    # the seeds' and the pixels' scores share one centre and one set of coefficients
    # (what mixture_loglik would build for each)
    centre = water_mix.weights @ water_mix.means
    coef = mixture_coefficients(water_mix, centre)
    seed_loglik = _logsumexp_components(coef.T @ quadratic_design(seeds, centre))
    floor = float(np.quantile(seed_loglik, outlier_quantile))
    land_seeds = strided_samples(features, land, max_samples)
    has_land = land_seeds.shape[0] >= 4 * n_land
    if has_land:
        land_coef = mixture_coefficients(fit_mixture(land_seeds, n_land), centre)
        coef = np.concatenate([coef, land_coef], axis=1)
    joint = coef.T @ quadratic_design(x, centre)
    other = np.logaddexp(_logsumexp_components(joint[n_water:]), floor) if has_land else floor
    ratio = np.clip(_logsumexp_components(joint[:n_water]) - other, -clip, clip)
    return ratio.reshape(features.shape[:2])
