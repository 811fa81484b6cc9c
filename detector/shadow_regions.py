"""Shadow verification in preprocessing: does ``I_s`` hold verified shadows at all?

The paper's reading (its section "Waterline detection with shadow verification and
mathematical optimization", and "Discussion and outlook"): candidate shadow regions
of the preprocessed image ``I_s`` are compared with their non-shadow neighbours by
eq. (6); "if there are no shadows in original images, our method will stop working
after the preprocessing step". Only then is the energy (eqs. 7-15) minimised, and its
line is returned as it is.

Candidates, as implemented
--------------------------
The paper does not say how candidates are formed; shadows are "lower than that in
non-shadow background", so they are the dark part of ``I_s``:

0. Everything runs at half resolution (2 x 2 area averages; the domain keeps the
   blocks at least half inside it) when the image is at least 64 x 64: four times
   less work, and the averaging already halves the sensor noise.
1. Otsu's threshold on the luma of the segmented domain ``Omega`` (background removed),
   smoothed by a 5 x 5 Gaussian so that sensor noise does not shred the regions; the
   pixels at or below it are dark.
2. 8-connected components of the dark mask; the ``max_candidates`` largest with at
   least ``min_fraction`` of ``Omega`` are the candidates.
3. Each candidate's non-shadow neighbour is the ring of ``Omega`` pixels within
   ``ring_px`` of it that are not dark; a ring of fewer than ``min_ring_px`` pixels
   cannot be compared and the candidate is skipped.
4. Eq. (6) (:func:`detector.shadow.verify_shadow`) on the two mean colours. The image
   holds verified shadows when at least one candidate passes.

Self-shadows count as shadows here too: "All types of shadow areas are the basement of
our optimization".
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .base import check_plane, validate_image
from .shadow import verify_shadow


@dataclass(frozen=True)
class CandidateCheck:
    """Outcome of :func:`verify_candidates`.

    Attributes
    ----------
    ok : bool
        At least one candidate region passed eq. (6).
    n_candidates, n_compared, n_verified : int
        Candidates found, compared (ring large enough) and verified.
    best_ratio : (3,) tuple of float
        ``d_H / R_H`` of the verified candidate with the largest area (or, if none
        passed, of the largest compared candidate); zeros when none was compared.
    verified_fraction : float
        Share of ``Omega`` covered by verified candidates.
    reason : str
        Why the image holds no verified shadow; empty when ``ok``.
    """

    ok: bool
    n_candidates: int
    n_compared: int
    n_verified: int
    best_ratio: tuple[float, float, float]
    verified_fraction: float
    reason: str


def _halve(
    image: np.ndarray, gray: np.ndarray, domain: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """2 x 2 area averages of the image and gray; the domain keeps blocks half inside it."""
    h, w = (domain.shape[0] // 2) * 2, (domain.shape[1] // 2) * 2
    size = (w // 2, h // 2)
    img = cv2.resize(image[:h, :w], size, interpolation=cv2.INTER_AREA)
    g = cv2.resize(np.asarray(gray[:h, :w], dtype=np.float32), size, interpolation=cv2.INTER_AREA)
    dom = cv2.resize(domain[:h, :w].astype(np.float32), size, interpolation=cv2.INTER_AREA)
    return img, g, dom >= 0.5


def dark_mask(gray: np.ndarray, domain: np.ndarray) -> np.ndarray:
    """``(H, W)`` bool: domain pixels at or below Otsu's threshold of the domain's luma.

    The luma is smoothed (5 x 5 Gaussian) first; ``gray`` and ``domain`` are ``(H, W)``.
    """
    check_plane(gray, "gray")
    gray = cv2.GaussianBlur(np.asarray(gray, dtype=np.float32), (5, 5), 0)
    values = np.clip(np.rint(gray[domain]), 0, 255).astype(np.uint8).reshape(-1, 1)
    if values.size == 0 or int(values.min()) == int(values.max()):
        return np.zeros(gray.shape, dtype=bool)
    t, _ = cv2.threshold(values, 0, 255, cv2.THRESH_BINARY | cv2.THRESH_OTSU)
    return (gray <= t) & domain


def verify_candidates(
    image: np.ndarray,
    gray: np.ndarray,
    domain: np.ndarray,
    alpha: tuple[float, float, float],
    beta: tuple[float, float, float],
    eps1: float,
    eps2: float,
    *,
    min_fraction: float = 0.01,
    max_candidates: int = 6,
    ring_px: int = 8,
    min_ring_px: int = 64,
) -> CandidateCheck:
    """Eq. (6) on candidate shadow regions of the preprocessed image (module docstring).

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image.
    gray : (H, W) ndarray of float
        Its luma, 0..255.
    domain : (H, W) ndarray of bool
        ``Omega``, the pixels left after background removal.
    alpha, beta, eps1, eps2
        As :func:`detector.shadow.verify_shadow`.
    min_fraction : float
        Smallest candidate, as a share of ``Omega``.
    max_candidates : int
        Largest candidates compared.
    ring_px : int
        Width of the neighbour ring, px.
    min_ring_px : int
        Fewest ring pixels a comparison needs.

    Returns
    -------
    CandidateCheck
    """
    validate_image(image)
    check_plane(domain, "domain")
    if gray.shape != domain.shape or image.shape[:2] != domain.shape:
        raise ValueError(f"image {image.shape}, gray {gray.shape}, domain {domain.shape} differ")
    if min(domain.shape) >= 64:  # step 0: half resolution
        image, gray, domain = _halve(image, gray, domain)
        ring_px, min_ring_px = max(1, ring_px // 2), max(1, min_ring_px // 4)
    dark = dark_mask(gray, domain)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(dark.view(np.uint8), connectivity=8)
    n_domain = max(int(domain.sum()), 1)  # shares below are of the (halved) domain
    areas = stats[1:, cv2.CC_STAT_AREA]
    order = [
        k + 1 for k in np.argsort(-areas, kind="stable") if areas[k] >= min_fraction * n_domain
    ]
    order = order[:max_candidates]
    h, w = domain.shape
    ring_kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * ring_px + 1,) * 2)
    compared, verified, verified_px = 0, 0, 0
    best: tuple[float, float, float] | None = None
    first: tuple[float, float, float] | None = None
    for lab in order:
        x0, y0, bw, bh, area = (int(v) for v in stats[lab])
        xa, ya = max(0, x0 - ring_px), max(0, y0 - ring_px)
        xb, yb = min(w, x0 + bw + ring_px), min(h, y0 + bh + ring_px)
        comp = (labels[ya:yb, xa:xb] == lab).astype(np.uint8)
        grown = cv2.dilate(comp, ring_kernel).astype(bool)
        ring = grown & ~dark[ya:yb, xa:xb] & domain[ya:yb, xa:xb]
        n_ring = int(ring.sum())
        if n_ring < min_ring_px:
            continue
        roi = image[ya:yb, xa:xb]
        shadow_rgb = cv2.mean(roi, comp)[:3]
        lit_rgb = cv2.mean(roi, ring.view(np.uint8))[:3]
        check = verify_shadow(np.array(lit_rgb), np.array(shadow_rgb), alpha, beta, eps1, eps2)
        compared += 1
        first = first or check.ratio
        if check.ok:
            verified += 1
            verified_px += area
            best = best or check.ratio
    ok = verified > 0
    if ok:
        reason = ""
    elif not order:
        reason = "no dark region in the preprocessed image large enough to be a shadow"
    elif not compared:
        reason = "no candidate shadow region has non-shadow neighbours to compare with"
    else:
        reason = (
            f"none of the {compared} candidate shadow regions passes eq. (6) against its "
            f"non-shadow neighbours (largest: d/R = {list(first or ())})"
        )
    return CandidateCheck(
        ok,
        len(order),
        compared,
        verified,
        best or first or (0.0, 0.0, 0.0),
        verified_px / n_domain,
        reason,
    )
