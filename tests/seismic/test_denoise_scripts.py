"""The verdicts printed in the denoising and transform-comparison figures follow their tables."""

from __future__ import annotations

import pandas as pd

from ipsw9.seismic.compare_transforms import transform_verdict
from ipsw9.seismic.denoise import denoise_verdict


def _row(method, gain, diff, lo, hi):
    return {"method": method, "snr_in_db": 0.0, "gain_db": gain, "best_baseline": "fk_threshold",
            "diff_vs_best_baseline_db": diff, "diff_vs_best_baseline_ci_low": lo,
            "diff_vs_best_baseline_ci_high": hi}


def test_denoise_verdict_says_when_the_s_transform_loses():
    table = pd.DataFrame([_row("st_peaks", 5.0, -2.0, -3.0, -1.0),
                          _row("st_threshold", 7.0, 0.1, -0.5, 0.7),
                          _row("fk_threshold", 7.0, 0.0, 0.0, 0.0)])
    (line,) = denoise_verdict(table)
    assert "st_peaks loses to fk_threshold" in line and "st_threshold ties" in line
    assert line.startswith("0 dB: best st_threshold")


def test_transform_verdict_names_ties_and_the_best():
    cols = ["dominant_found", "secondary_recall", "boundary_f1", "storage_ratio",
            "speedup_vs_stransform", "spectrum_correlation"]
    df = pd.DataFrame([["stransform", 1.0, 0.5, 0.6, 1.0, 1.0, 1.0],
                       ["dost", 0.4, 0.1, 0.3, 0.003, 2.5, 0.7],
                       ["gabor", 1.0, 0.7, 0.4, 1.0, 1.6, 0.9]], columns=["transform", *cols])
    v = transform_verdict(df)
    assert "best dominant-peak recovery: S-transform, Gabor (fixed window) (1)" in v
    assert "layer F1: S-transform (0.6)" in v and "least storage: DOST" in v
    assert "fastest: DOST (2.5)" in v
    assert "closest to the S-transform: Gabor (fixed window)" in v
