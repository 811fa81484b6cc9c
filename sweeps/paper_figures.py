"""The paper's experiment figures (Wei & He 2018, Figs. 7-14) as scenario families.

Each figure of the experiments section becomes a few explicit scenarios (two
to four seeds and sun positions) with the bank at the paper's range
(15-60 m), built to show what the figure's caption and text describe. The
suite ``paper-figures`` runs them; :func:`figures_section` writes the report
section that sets each figure's scenario beside the paper's caption and
claim. Captions here are short paraphrases, not quotations.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import cv2
import numpy as np

from groundtruth.overlay import GT_COLOUR, draw_waterline
from groundtruth.shadows import SHADOW_CLASSES
from sweeps.config import Scenario
from sweeps.io import read_png
from sweeps.tasks import truth_rows

#: Figure number -> (the paper's setting in our words, what the paper claims).
FIGURES: dict[str, dict[str, str]] = {
    "7": {
        "caption": "Natural lake near sunset: the sun is behind the wooded bank, the water "
        "lies in the bank's shadow and the whole image is very dark.",
        "claim": "detected; eq. (16) error 1.27 px against a hand-drawn line",
    },
    "8": {
        "caption": "Earlier in the day: diffuse light with a faint halo near the sun, a large "
        "dark cast shadow on the water and heavy self-shadow in the foliage.",
        "claim": "detected, not disturbed by the shadows or the halo",
    },
    "9": {
        "caption": "A boat on the water; the cast shadow's colours are close to those of the "
        "trees on the bank that cast it.",
        "claim": "detected; eq. (16) error 1.44 px against a hand-drawn line",
    },
    "10": {
        "caption": "Park lake with a complex background: tourists on the embankment, small "
        "boats and a telegraph pole.",
        "claim": "detected, not disturbed by the complex background",
    },
    "11": {
        "caption": "Strong light reflection near the camera while the rest is very dark; an "
        "arch bridge far away.",
        "claim": "detected, not disturbed by the reflection",
    },
    "12": {
        "caption": "Close to the river guardrails, against the light (backlit), low contrast "
        "and no sky.",
        "claim": "detected (the threshold falls back to the whole image)",
    },
    "13": {
        "caption": "City river: high-rise buildings, bridges, their shadows and reflections on "
        "flickering water.",
        "claim": "detected precisely",
    },
    "14": {
        "caption": "City river with different background buildings, of other shapes and at "
        "other distances.",
        "claim": "detected precisely, whatever the buildings' shape and distance",
    },
}
#: The two figures with a measured error in the paper (eq. 16, px).
PAPER_ERROR_PX = {"7": 1.27, "9": 1.44}
#: Rows below the truth that make up the water band of the shadow-share measure.
SHADOW_BAND_PX = 24
SHADOW_ON_WATER = (SHADOW_CLASSES["penumbra_water"], SHADOW_CLASSES["umbra_water"])
WATER_CLASSES = (SHADOW_CLASSES["lit_water"],) + SHADOW_ON_WATER

#: Flickering water (Fig. 13) and a rough surface spreading the sun's glitter (Fig. 11).
RIPPLE = {"water.wave_amplitude_m": 0.04, "water.wave_wavelength_m": 1.2, "water.roughness": 0.03}
GLITTER = {"water.wave_amplitude_m": 0.05, "water.wave_wavelength_m": 2.0, "water.roughness": 0.08}


def _scenario(
    figure: str, preset: str, params: dict, seed: int, el: float, az: float, extra=None
) -> Scenario:
    """One scenario: preset parameters, seed, sun angles and other dotted changes."""
    changes = {
        "seed": seed,
        "content": {"preset": preset, "params": params},
        "sun.elevation_deg": el,
        "sun.azimuth_deg": az,
        **(extra or {}),
    }
    return Scenario(figure, changes, f"{preset} seed {seed}, sun {el:g} deg high, azimuth {az:g}")


def paper_figure_scenarios() -> tuple[Scenario, ...]:
    """The 31 scenarios of the ``paper-figures`` suite, grouped by figure."""
    out: list[Scenario] = []
    # Fig. 7: sun 3 deg high ahead, hidden by the trees; long shadows over all the
    # water; turbid orange sky; exposed a stop under the metered level.
    for seed, bank in ((0, 35.0), (1, 50.0)):
        for az in (10.0, -20.0):
            lake = {"bank_distance_m": bank, "hills": False}
            dusk = {"sky.turbidity": 6.0, "sensor.ev_bias": -3.0}
            out.append(_scenario("7", "lake", lake, seed, 3.0, az, dusk))
    # Fig. 8: hazy (turbidity 10) weak sun ahead, in or near the view above low
    # trees (camera pitched 3 deg up): a bright aureole near it, the water towards
    # the camera in the trees' shadow, their faces self-shadowed.
    for seed, bank in ((2, 45.0), (3, 55.0)):
        for el, az in ((10.0, 20.0), (14.0, 30.0)):
            lake = {"bank_distance_m": bank, "tree_height_m": [5.0, 10.0], "boat": False}
            haze = {"sky.turbidity": 10.0, "sun.intensity_scale": 0.5, "camera.pitch_deg": 3.0}
            out.append(_scenario("8", "lake", lake, seed, el, az, haze))
    # Fig. 9: a boat on the water in front of the wooded bank, shadows towards it.
    for seed, bank in ((4, 22.0), (5, 35.0)):
        for az in (30.0, -30.0):
            lake = {"bank_distance_m": bank, "boat": True}
            out.append(_scenario("9", "lake", lake, seed, 25.0, az))
    # Fig. 10: the park with many people, boats and the telegraph pole.
    for seed, bank in ((0, 30.0), (1, 45.0)):
        for el, az in ((30.0, 40.0), (45.0, -60.0)):
            park = {"bank_distance_m": bank, "people_count": 16, "boat_count": 4}
            out.append(_scenario("10", "park", park, seed, el, az))
    # Fig. 11: low sun ahead over rough water: the glitter of its reflection near the
    # camera, auto-exposure darkens the rest; the arch bridge 90-130 m behind the bank.
    for seed, bank in ((2, 35.0), (3, 50.0)):
        for az in (0.0, 8.0):
            park = {"bank_distance_m": bank, "bridge_distance_m": bank + 90.0 + 20.0 * (seed - 2)}
            out.append(_scenario("11", "park", park, seed, 12.0, az, GLITTER))
    # Fig. 12: near the guardrail of a city river, sun ahead (backlit), camera
    # pitched down so no sky shows; no bridge in front of the wall.
    for seed, bank in ((0, 25.0), (1, 35.0)):
        for az in (0.0, 12.0):
            river = {"bank_distance_m": bank, "guardrail": True, "bridge_count": 0}
            out.append(_scenario("12", "river", river, seed, 20.0, az, {"camera.pitch_deg": -5.0}))
    # Fig. 13: the city river with bridges; shadows and reflections on rippled water.
    for seed, bank in ((2, 45.0), (3, 60.0)):
        for az in (40.0, 140.0):
            river = {"bank_distance_m": bank, "bridge_count": 2}
            out.append(_scenario("13", "river", river, seed, 25.0, az, RIPPLE))
    # Fig. 14: one, two and three rows of buildings of other heights and distances,
    # no bridge in front of them.
    for seed, rows, heights in ((4, 1, [10.0, 30.0]), (5, 2, [30.0, 90.0]), (6, 3, [60.0, 200.0])):
        river = {
            "bank_distance_m": 50.0,
            "building_rows": rows,
            "building_height_m": heights,
            "bridge_count": 0,
        }
        out.append(_scenario("14", "river", river, seed, 35.0, 60.0))
    return tuple(out)


def shadow_share(folder: Path, band_px: int = SHADOW_BAND_PX) -> float | None:
    """Share of the water band below the truth that lies in cast shadow (``shadow.png``).

    The band is the ``band_px`` rows under the true waterline of each column;
    only its water pixels (lit, penumbra or umbra on water) count. None when
    the band holds no water.
    """
    shadow = read_png(folder / "shadow.png", rgb=False)
    y = truth_rows(folder)
    h = shadow.shape[0]
    rows = np.arange(h)[:, None] + 0.5
    top = np.where(np.isfinite(y), y, np.inf)[None, :]
    band = (rows > top) & (rows < top + band_px)
    water = band & np.isin(shadow, WATER_CLASSES)
    if not water.any():
        return None
    return float(np.isin(shadow[water], SHADOW_ON_WATER).mean())


def thumbnail(folder: Path, width_px: int = 352) -> np.ndarray:
    """The sample's image with its truth drawn (green), shrunk to ``width_px``."""
    img = draw_waterline(read_png(folder / "image.png"), truth_rows(folder), GT_COLOUR, 2)
    h = int(round(img.shape[0] * width_px / img.shape[1]))
    return cv2.resize(img, (width_px, h), interpolation=cv2.INTER_AREA)


def figure_rows(rows: list[dict[str, Any]], shares: dict[str, float | None]) -> list[list[Any]]:
    """Per figure and detector: frames, detections, rate, median eq. (16) error, paper."""
    out = []
    figures = sorted({r["figure"] for r in rows if r.get("figure")}, key=int)
    for fig in figures:
        members = [r for r in rows if r.get("figure") == fig and r["has_truth"]]
        frames = sorted({r["sample_id"] for r in members})
        fs = [shares[s] for s in frames if shares.get(s) is not None]
        for k, det in enumerate(sorted({r["detector"] for r in members})):
            rs = [r for r in members if r["detector"] == det]
            ok = [r["mae_px"] for r in rs if not r["failed"] and r["mae_px"] is not None]
            paper = f"{PAPER_ERROR_PX[fig]:.2f} px" if fig in PAPER_ERROR_PX else "detected"
            out.append(
                [
                    f"Fig. {fig}" if k == 0 else "",
                    float(np.median(fs)) if fs and k == 0 else None,
                    det,
                    len(rs),
                    len(ok),
                    len(ok) / len(rs) if rs else None,
                    float(np.median(ok)) if ok else None,
                    paper,
                ]
            )
    return out


def shadowed_claim(rows: list[dict[str, Any]], shares, detector: str = "wei2018") -> str | None:
    """The issue's check: detection rate and median error on frames with >= 20 % shadow."""
    frames = {s for s, v in shares.items() if v is not None and v >= 0.2}
    rs = [r for r in rows if r["detector"] == detector and r["sample_id"] in frames]
    rs = [r for r in rs if r["has_truth"]]
    if not rs:
        return None
    ok = [r["mae_px"] for r in rs if not r["failed"] and r["mae_px"] is not None]
    med = f"{np.median(ok):.2f} px" if ok else "–"
    return (
        f"{detector} on the {len(rs)} frames whose water band ({SHADOW_BAND_PX} rows under the "
        f"truth) is at least 20 % cast shadow: a line on {len(ok)} ({len(ok) / len(rs):.0%}), "
        f"median eq. (16) error {med}."
    )
