"""CUSUM decision interval calibrated on its own seeds, then judged on fresh ones.

The monitor's ``h`` (``monitor.threshold``) reported on one synthetic draw was chosen on that
same draw, so its false-alarm count there is optimistic.  Here ``h`` is the smallest value of a
grid whose mean number of false alarms (adds of a noise factor) per run, over ``calibration``
seeds, is at most ``target_false_alarms``; false alarms and the planted start / stop detection
delays are then reported over ``evaluation`` seeds that share nothing with the calibration
seeds or the reported draw.  Every run is a fresh :func:`~ipsw9.equity.panel.simulate_equity`
panel with the chapter's generator settings and only its seed changed.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.equity.adaptive import detection_delays, factor_monitor
from ipsw9.equity.panel import design, panel_from_frame, simulate_equity

__all__ = ["calibrate_threshold", "monitor_trials"]


def monitor_trials(seeds: Sequence[int], simulate: Mapping[str, Any],
                   thresholds: Sequence[float], *, shift: float, window: int,
                   winsor: float | None, detector: str) -> pd.DataFrame:
    """One row per (seed, threshold): ``false_alarms`` (noise-factor adds), ``n_noise``,
    ``n_months``, ``start_delay`` / ``stop_delay`` (months, NaN if never detected)."""
    rows = []
    for seed in seeds:
        frame, _, meta = simulate_equity(**{**simulate, "seed": int(seed)})
        d = design(panel_from_frame(frame), winsor=winsor)
        names = list(d.factor_names)
        noise = np.array([meta["roles"][n] == "noise" for n in names])
        on, off = names.index(meta["switch_on_factor"]), names.index(meta["switch_off_factor"])
        for h in thresholds:
            mon = factor_monitor(d.X, d.R, d.valid, detector=detector, shift=shift,
                                 threshold=float(h), window=window)
            start = detection_delays(mon, on, meta["switch_on_row"], "start")
            stop = detection_delays(mon, off, meta["switch_off_row"], "stop")
            rows.append({"seed": int(seed), "threshold": float(h),
                         "false_alarms": int(mon.added[:, noise].sum()),
                         "n_noise": int(noise.sum()), "n_months": int(mon.added.shape[0]),
                         "start_delay": np.nan if start is None else float(start),
                         "stop_delay": np.nan if stop is None else float(stop)})
    return pd.DataFrame(rows)


def calibrate_threshold(trials: pd.DataFrame, target_false_alarms: float) -> float:
    """Smallest threshold whose mean false alarms per run is <= the target (else the largest).

    ``trials`` from :func:`monitor_trials` on the calibration seeds.
    """
    mean = trials.groupby("threshold")["false_alarms"].mean().sort_index()
    ok = mean[mean <= target_false_alarms]
    return float(ok.index[0] if len(ok) else mean.index[-1])
