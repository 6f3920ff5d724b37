"""CUSUM decision interval h calibrated on separate synthetic seeds; false alarms and detection
delays of the calibrated and the configured h over fresh seeds."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.calibration import calibrate_threshold, monitor_trials
from ipsw9.equity.tables import CUSUM_TRIALS
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--trials", required=True, help="cusum_trials.parquet")
    parser.add_argument("--info", required=True, help="calibration summary (JSON)")
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    mp, sim = p["monitor"], dict(p["simulate"])
    base = int(sim.pop("seed", 20050516))
    kw = {"shift": mp["shift"], "window": mp["window"], "winsor": p["winsor"],
          "detector": mp["detector"]}
    # seeds disjoint from the reported draw (base) and from each other
    calib_seeds = [base + 1000 + i for i in range(int(mp["calibration_seeds"]))]
    eval_seeds = [base + 5000 + i for i in range(int(mp["evaluation_seeds"]))]
    calib = monitor_trials(calib_seeds, sim, mp["thresholds"], **kw)
    h = calibrate_threshold(calib, float(mp["target_false_alarms"]))
    hs = sorted({h, float(mp["threshold"])})
    fresh = monitor_trials(eval_seeds, sim, hs, **kw)
    trials = pd.concat([calib.assign(role="calibration"), fresh.assign(role="evaluation")],
                       ignore_index=True)
    write_table(trials, args.trials, CUSUM_TRIALS)
    summary = {}
    for name, th in (("calibrated", h), ("configured", float(mp["threshold"]))):
        f = fresh[fresh["threshold"] == th]
        summary[name] = {
            "threshold": th, "n_seeds": len(f),
            "false_alarms_per_run": float(f["false_alarms"].mean()),
            "start_detected": float(f["start_delay"].notna().mean()),
            "stop_detected": float(f["stop_delay"].notna().mean()),
            "median_start_delay": float(np.nanmedian(f["start_delay"]))
            if f["start_delay"].notna().any() else None,
            "median_stop_delay": float(np.nanmedian(f["stop_delay"]))
            if f["stop_delay"].notna().any() else None}
        log.info("%s h = %g: %s", name, th, summary[name])
    write_json({"target_false_alarms": float(mp["target_false_alarms"]),
                "calibration_seeds": calib_seeds, "evaluation_seeds": eval_seeds, **summary},
               args.info)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
