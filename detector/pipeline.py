"""Steps shared by the shadow-based detectors: preprocessing and shadow verification.

``wei2018`` and its ablations, ``line-global`` and ``curve`` all run the paper's
preprocessing (intrinsic image, eq. 5; histogram trough; background removal) and
minimise the same two-region energy (eq. 9) over different families of boundaries.
Only the optimiser differs, so a comparison between them isolates it.

Shadow verification (eq. 6) has two readings, chosen by ``verify``:

* ``"preprocess"`` (the paper's flow, the default): after preprocessing, candidate
  shadow regions of ``I_s`` are compared with their non-shadow neighbours
  (:mod:`detector.shadow_regions`); with none verified the method stops ("no
  waterline"), otherwise the energy's line is returned as it is.
* ``"final"`` (the ``-strict`` methods): the energy is minimised first and eq. (6) is a
  hard veto on the two regions of the final line.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .base import Outcome, found, not_found
from .energy import ColumnSums, column_sums
from .intrinsic import PAPER_ALPHA, PAPER_BETA, PAPER_ETA, PAPER_OFFSETS, intrinsic_image, luma
from .shadow import check_hsv_shadow, hsv_shadow_mask, region_rgb_means, verify_shadow
from .shadow_regions import verify_candidates
from .threshold import (
    background_mask,
    find_trough,
    histogram,
    relative_sigma,
    smooth_histogram,
)

_CHOICES = {
    "background": ("intrinsic", "gray", "none"),
    "shadow_test": ("tam", "hsv", "none"),
    "intrinsic_range": ("fixed", "minmax"),
    "verify": ("preprocess", "final"),
}


def _as_triple(value: object, name: str) -> tuple[float, float, float]:
    vals = tuple(float(v) for v in value)  # type: ignore[union-attr]
    if len(vals) != 3:
        raise ValueError(f"{name} needs 3 values (R, G, B), got {value!r}")
    return vals  # type: ignore[return-value]


@dataclass(frozen=True)
class PipelineParams:
    """Preprocessing and verification parameters (paper values where it gives them).

    Parameters
    ----------
    alpha, beta : 3 floats
        Linear shadow model of eq. (1); the paper's (2.2, 2.0, 1.7) and (25, 15, 8).
        Used by eq. (6).
    offsets : 3 floats
        Eq. (4)'s ``-beta_H / (1 - alpha_H)``; the paper rounds them to (20, 15, 11) in eq. (5).
    eta : float
        Eq. (4)'s blue exponent; the paper's eq. (5) uses 2.
    intrinsic_range : {"fixed", "minmax"}
        Mapping of eq. (5) onto 0..255 (see :mod:`detector.intrinsic`).
    background : {"intrinsic", "gray", "none"}
        Image the background threshold is taken on: the intrinsic image (the paper),
        the BT.601 gray image (``wei2018-gray``, the paper's Table 3), or no
        background removal at all.
    hist_sigma, trough_ratio, min_mode_fraction : float
        Histogram smoothing, in bins of the image's used range stretched to 256 bins
        (:func:`~detector.threshold.relative_sigma`), and the "clear trough" test; the
        threshold is the lowest clear trough (see :mod:`detector.threshold`).
    min_domain_fraction : float
        Fewer segmented pixels than this share of the image: no waterline. 2 %.
    shadow_test : {"tam", "hsv", "none"}
        Eq. (6) after Tian et al. (the paper), HSV shadow detection (``wei2018-hsv``,
        Table 4), or no verification.
    eps1, eps2 : float
        Eq. (6)'s bounds on the attenuation ratio ``d_H / R_H`` (see :mod:`detector.shadow`).
    min_region_fraction : float
        Each side of the final line must hold this share of the segmented domain. 2 %.
    hsv_min_contrast : float
        HSV ablation, ``verify="final"``: shadow fraction below the line minus above, at
        least. 0.2.
    verify : {"preprocess", "final"}
        Where eq. (6) (or the HSV test) decides: on candidate shadow regions after
        preprocessing, the paper's flow, or as a veto of the final line (``-strict``).
    min_shadow_fraction : float
        ``verify="preprocess"``: smallest candidate shadow region, as a share of the
        segmented domain (tam), or smallest HSV shadow share of it (hsv). 1 %.
    """

    alpha: tuple[float, float, float] = PAPER_ALPHA
    beta: tuple[float, float, float] = PAPER_BETA
    offsets: tuple[float, float, float] = PAPER_OFFSETS
    eta: float = PAPER_ETA
    intrinsic_range: str = "fixed"
    background: str = "intrinsic"
    hist_sigma: float = 2.0
    trough_ratio: float = 0.5
    min_mode_fraction: float = 0.05
    min_domain_fraction: float = 0.02
    shadow_test: str = "tam"
    eps1: float = 0.25
    eps2: float = 4.0
    min_region_fraction: float = 0.02
    hsv_min_contrast: float = 0.2
    verify: str = "preprocess"
    min_shadow_fraction: float = 0.01

    def __post_init__(self) -> None:
        for name in ("alpha", "beta", "offsets"):
            object.__setattr__(self, name, _as_triple(getattr(self, name), name))
        for name, choices in _CHOICES.items():
            if getattr(self, name) not in choices:
                raise ValueError(f"{name} must be one of {choices}, got {getattr(self, name)!r}")
        if any(o <= 0 for o in self.offsets):
            raise ValueError(f"offsets must be > 0, got {self.offsets}")
        if not 0 <= self.eps1 < self.eps2:
            raise ValueError(f"need 0 <= eps1 < eps2, got eps1={self.eps1}, eps2={self.eps2}")
        names = ("min_mode_fraction", "min_domain_fraction", "min_region_fraction")
        for name in (*names, "min_shadow_fraction"):
            if not 0 <= getattr(self, name) < 0.5:
                raise ValueError(f"{name} must be in [0, 0.5), got {getattr(self, name)}")


@dataclass(frozen=True)
class Segmentation:
    """Output of :func:`segment`: the energy's image and domain, plus what led to them.

    Attributes
    ----------
    intensity : (H, W) ndarray of float
        ``I_s`` on 0..255: luma (or, for the HSV ablation, 255 outside detected shadow).
    domain : (H, W) ndarray of bool
        ``Omega``: the pixels left after background removal.
    sums : ColumnSums
        Prefix sums of ``intensity`` over ``domain``.
    threshold : float or None
        Background threshold on the 0..255 axis; None when the histogram had no clear
        trough and the whole image is searched (the paper's fallback).
    note : str
        Why there is no threshold (empty otherwise).
    diagnostics : dict
        Intermediate images: ``"intrinsic"``, ``"histogram"``, ``"background"``, ...
    """

    intensity: np.ndarray
    domain: np.ndarray
    sums: ColumnSums
    threshold: float | None
    note: str
    diagnostics: dict

    @property
    def domain_fraction(self) -> float:
        """Share of the image inside the domain."""
        return self.sums.total_n / self.domain.size


def segment(image: np.ndarray, p: PipelineParams) -> Segmentation:
    """Steps 2-3 of the paper's algorithm: intrinsic image and background removal.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
        RGB image (already validated by the caller's registry wrapper).
    p : PipelineParams

    Returns
    -------
    Segmentation
    """
    gray = luma(image)
    diags: dict = {"gray": gray}
    threshold: float | None = None
    note = "background removal disabled"
    domain = np.ones(gray.shape, dtype=bool)
    if p.background != "none":
        if p.background == "intrinsic":
            values = intrinsic_image(image, p.offsets, p.eta, p.intrinsic_range)
            diags["intrinsic"] = values
            side = "low"  # eq. (5) maps bluish sky and water to low values
        else:
            values, side = gray, "high"  # sky and bright water are bright in gray
        raw = histogram(values)
        sigma = relative_sigma(raw, p.hist_sigma)  # bins of the used range
        hist = smooth_histogram(raw, sigma)
        diags["histogram_sigma"] = sigma
        trough = find_trough(
            hist,
            trough_ratio=p.trough_ratio,
            min_mode_fraction=p.min_mode_fraction,
            background=side,
        )
        diags["histogram"] = hist
        threshold, note = trough.threshold, trough.reason
        if threshold is not None:
            background = background_mask(values, threshold, side)
            diags["background"] = background
            domain = ~background
        else:
            note = f"{note}: whole image searched"
    intensity = gray
    if p.shadow_test == "hsv":
        shadow = hsv_shadow_mask(image)
        diags["hsv_shadow"] = shadow
        intensity = np.where(shadow, 0.0, 255.0)
    diags["domain"] = domain
    return Segmentation(intensity, domain, column_sums(intensity, domain), threshold, note, diags)


def prepare(image: np.ndarray, p: PipelineParams) -> tuple[Segmentation, dict, Outcome | None]:
    """Preprocess and check the domain: ``(segmentation, model, early outcome or None)``.

    ``model`` starts with the preprocessing facts every shadow-based method reports;
    the early outcome is a ``no_waterline`` when the segmented domain cannot hold a
    waterline (too small, or uniform).
    """
    seg = segment(image, p)
    model = {
        "threshold": seg.threshold,
        "whole_image": seg.threshold is None,
        "segmentation_note": seg.note,
        "domain_fraction": round(seg.domain_fraction, 6),
        "histogram_sigma": seg.diagnostics.get("histogram_sigma"),
    }
    problem = domain_problem(seg, p)
    if not problem and p.verify == "preprocess":
        problem = shadow_gate(image, seg, p, model)
    early = not_found(seg.domain.shape[1], problem, model, seg.diagnostics) if problem else None
    return seg, model, early


def shadow_gate(image: np.ndarray, seg: Segmentation, p: PipelineParams, model: dict) -> str:
    """The paper's flow: reason ``I_s`` holds no verified shadow, or ``""`` (facts into model).

    ``tam``: eq. (6) on candidate shadow regions and their non-shadow neighbours
    (:func:`detector.shadow_regions.verify_candidates`). ``hsv``: the HSV detector must
    find coherent shadow (the 3 x 3 erosion of its mask) on at least
    ``min_shadow_fraction`` of the domain and 32 px (the ablation's "detect the shadow
    regions first"); nothing verifies that it is a shadow.
    """
    if p.shadow_test == "tam":
        check = verify_candidates(
            image,
            seg.diagnostics["gray"],
            seg.domain,
            p.alpha,
            p.beta,
            p.eps1,
            p.eps2,
            min_fraction=p.min_shadow_fraction,
        )
        model.update(
            shadow_candidates=check.n_candidates,
            shadow_compared=check.n_compared,
            shadow_verified=check.n_verified,
            shadow_verified_fraction=round(check.verified_fraction, 6),
            candidate_ratio=list(check.best_ratio),
        )
        return "" if check.ok else f"the method stops after preprocessing: {check.reason}"
    if p.shadow_test == "hsv":
        # coherent shadow only: pixels whose 3 x 3 neighbourhood is all detected shadow
        # (a speckled mask from noise or texture is not a shadow region)
        mask = (seg.diagnostics["hsv_shadow"] & seg.domain).view(np.uint8)
        core = cv2.erode(mask, np.ones((3, 3), np.uint8), borderType=cv2.BORDER_REPLICATE)
        share = float(cv2.countNonZero(core)) / seg.sums.total_n
        model["hsv_shadow_fraction"] = round(share, 6)
        if share < p.min_shadow_fraction or cv2.countNonZero(core) < 32:
            return (
                "the method stops after preprocessing: HSV shadow detection found coherent "
                f"shadow on {100 * share:.1f} % of the segmented image "
                f"(< {100 * p.min_shadow_fraction:.1f} %, or under 32 px)"
            )
    return ""


def domain_problem(seg: Segmentation, p: PipelineParams) -> str:
    """Reason the segmented domain cannot hold a waterline, or ``""``."""
    if seg.sums.total_n <= 0 or seg.domain_fraction < p.min_domain_fraction:
        return (
            f"background segmentation left {100 * seg.domain_fraction:.1f} % of the image "
            f"(< {100 * p.min_domain_fraction:.1f} %): nothing to search"
        )
    if seg.sums.total_q - seg.sums.total_a**2 / seg.sums.total_n <= 1e-9 * seg.sums.total_n:
        return "the segmented image is uniform: no intensity contrast to separate"
    return ""


def conclude(
    image: np.ndarray,
    seg: Segmentation,
    boundary: np.ndarray,
    p: PipelineParams,
    model: dict,
) -> Outcome:
    """Final step shared by the shadow-based methods: verify (``-strict`` only), then report.

    Parameters
    ----------
    image : (H, W, 3) ndarray of uint8
    seg : Segmentation
    boundary : (W,) ndarray of float
        Detected boundary rows (may leave ``[0, H]``; those columns become NaN).
    p : PipelineParams
    model : dict
        Fitted parameters so far; verification results are added.

    Returns
    -------
    Outcome
        ``ok`` with the boundary, or ``no_waterline`` (degenerate regions; with
        ``verify="final"`` also eq. (6)'s or the HSV test's reason). With
        ``verify="preprocess"`` eq. (6) on the final regions is reported, not enforced.
    """
    h, w = seg.domain.shape
    diags = seg.diagnostics
    inside = np.isfinite(boundary) & (boundary >= 0.0) & (boundary <= h)
    if not inside.any():
        return not_found(w, "the fitted boundary lies outside the image", model, diags)
    mean_u, mean_d, n_u, n_d = region_rgb_means(image, seg.domain, boundary)
    model.update(
        mean_rgb_above=[round(float(v), 4) for v in mean_u],
        mean_rgb_below=[round(float(v), 4) for v in mean_d],
        n_above=n_u,
        n_below=n_d,
    )
    need = p.min_region_fraction * seg.sums.total_n
    if min(n_u, n_d) < need:
        side = "above" if n_u < n_d else "below"
        return not_found(
            w,
            f"the region {side} the boundary holds {min(n_u, n_d)} px, "
            f"< {100 * p.min_region_fraction:.1f} % of the segmented domain",
            model,
            diags,
        )
    if p.shadow_test == "tam":
        check = verify_shadow(mean_u, mean_d, p.alpha, p.beta, p.eps1, p.eps2)
        model["shadow_ratio"] = list(check.ratio)
        if not check.ok and p.verify == "final":
            return not_found(w, check.reason, model, diags)
    elif p.shadow_test == "hsv":
        ok, contrast, reason = check_hsv_shadow(
            diags["hsv_shadow"], seg.domain, boundary, p.hsv_min_contrast
        )
        model["hsv_shadow_contrast"] = round(contrast, 6)
        if not ok and p.verify == "final":
            return not_found(w, reason, model, diags)
    return found(np.where(inside, boundary, np.nan), model, diags)
