"""All ground truth of one sample, from the loaded scene the renderer used."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from groundtruth.analytic import analytic_waterline
from groundtruth.labels import instance_labels, mastr_labels, semantic_labels
from groundtruth.raycast import flat_scene_for_truth
from groundtruth.shadows import shadow_maps
from groundtruth.waterline import Waterline, pixel_centre_hits, waterline_by_bisection
from render.mitsuba_scene import LoadedScene

AGREE_PX = 0.5


@dataclass
class GroundTruth:
    """Waterline, labels and shadows of one image, plus the analytic check."""

    waterline: Waterline
    labels: np.ndarray  # (H, W) uint8 semantic ids
    labels_mastr: np.ndarray  # (H, W) uint8 0 obstacle / 1 water / 2 sky
    instances: np.ndarray  # (H, W) uint16
    shadow: np.ndarray  # (H, W) uint8 shadow classes
    sun_visibility: np.ndarray  # (H, W) float32, NaN = sky
    analytic_y: np.ndarray  # (W,) projected z = 0 section, NaN where none
    timings_s: dict[str, float] = field(default_factory=dict)

    def analytic_check(self) -> dict:
        """Agreement of bisection and analytic rows where both exist.

        Columns differing by more than ``AGREE_PX`` are counted as occluded
        (something stands in front of the bank/water curve there).
        """
        y, a = self.waterline.y, self.analytic_y
        both = np.isfinite(y) & np.isfinite(a)
        diff = np.abs(y[both] - a[both])
        agree = diff <= AGREE_PX
        return {
            "columns_compared": int(both.sum()),
            "columns_occluded": int((~agree).sum()),
            "median_abs_diff_px": float(np.median(diff[agree])) if agree.any() else None,
            "max_abs_diff_px_unoccluded": float(diff[agree].max()) if agree.any() else None,
        }


def compute_groundtruth(loaded: LoadedScene, sun_samples: int = 64) -> GroundTruth:
    """Waterline (bisection), labels, instances, shadows and the analytic check."""
    timings = {}
    t0 = time.perf_counter()
    flat = flat_scene_for_truth(loaded)
    hits = pixel_centre_hits(flat)
    t1 = time.perf_counter()
    waterline = waterline_by_bisection(flat, hits)
    t2 = time.perf_counter()
    labels = semantic_labels(flat, hits)
    instances = instance_labels(flat, hits)
    t3 = time.perf_counter()
    shadow, visibility = shadow_maps(flat, hits, sun_samples)
    t4 = time.perf_counter()
    analytic = analytic_waterline(loaded.spec.camera, loaded.scene)
    t5 = time.perf_counter()
    timings.update(
        primary=t1 - t0, waterline=t2 - t1, labels=t3 - t2, shadows=t4 - t3, analytic=t5 - t4
    )
    return GroundTruth(
        waterline, labels, mastr_labels(labels), instances, shadow, visibility, analytic, timings
    )
