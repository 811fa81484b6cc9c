"""Slow: the default render quality does not change detector results (full resolution)."""

from __future__ import annotations

import pytest

from sweeps.config import SweepConfig
from sweeps.quality import run_quality


@pytest.mark.slow
def test_default_spp_changes_detections_by_less_than_0p2_px(tmp_path):
    cfg = SweepConfig(
        name="quality-test",
        scenes=("lake",),
        seeds=(3,),
        sun_elev=(20.0,),
        sun_azim=(25.0, 150.0),
        detectors=("all",),
    )
    summary = run_quality(
        cfg, tmp_path, reference_spp=256, progress=False, log=lambda *a, **k: None
    )
    assert summary["pairs"] >= 2
    assert summary["pairs_working"] >= 2, "no detector found the waterline at both qualities"
    assert summary["mean_abs_diff_px_working"] < 0.2, summary
