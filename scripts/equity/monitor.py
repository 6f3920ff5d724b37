"""Factor monitoring: rolling IC t-statistics and CUSUM / Page-Hinkley add-drop alarms; on the
synthetic panel, detection delays of the planted changes against the 24-month delay."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.adaptive import detection_delays, factor_monitor
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import FACTOR_MONITOR
from ipsw9.io import read_json, write_json, write_table


def evaluate(mon, names: list[str], meta: dict, t_crit: float, oos_delay: int) -> dict:
    """Delays of the planted start/stop and false alarms on the noise factors."""
    on, off = names.index(meta["switch_on_factor"]), names.index(meta["switch_off_factor"])
    noise = [i for i, n in enumerate(names) if meta["roles"][n] == "noise"]
    r_on, r_off = meta["switch_on_row"], meta["switch_off_row"]
    after_on = np.flatnonzero(mon.ic_t[r_on:, on] > t_crit)
    after_off = np.flatnonzero(mon.ic_t[r_off:, off] < t_crit)
    n_months = mon.added.shape[0]
    return {
        "start_delay_months": detection_delays(mon, on, r_on, "start"),
        "stop_delay_months": detection_delays(mon, off, r_off, "stop"),
        "rolling_t_start_delay_months": int(after_on[0]) + 1 if after_on.size else None,
        "rolling_t_stop_delay_months": int(after_off[0]) + 1 if after_off.size else None,
        "out_of_sample_delay_months": oos_delay,
        "noise_false_alarms": int(mon.added[:, noise].sum()),
        "noise_false_alarms_per_100_factor_months": float(
            100 * mon.added[:, noise].sum() / (len(noise) * n_months)),
        "noise_factors_ever_added": int(mon.added[:, noise].any(0).sum()),
        "n_noise_factors": len(noise),
        "predictive_factors_added": [names[i] for i in range(len(names))
                                     if meta["roles"][names[i]] != "noise"
                                     and mon.added[:, i].any()],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True)
    parser.add_argument("--truth", default=None, help="generator truth (JSON), if synthetic")
    parser.add_argument("--monitor", required=True, help="factor_monitor.parquet")
    parser.add_argument("--info", required=True, help="detection summary (JSON)")
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    mp = p["monitor"]
    d = design(load_panel(args.panel), winsor=p["winsor"])
    names = list(d.factor_names)
    results = {}
    for det in ("cusum", "page_hinkley"):
        results[det] = factor_monitor(d.X, d.R, d.valid, detector=det, shift=mp["shift"],
                                      threshold=mp["threshold"], window=mp["window"])
    mon = results[mp["detector"]]
    M, K = mon.ic.shape
    table = pd.DataFrame({
        "date": np.repeat(d.dates, K), "factor": np.tile(names, M),
        "ic": mon.ic.reshape(-1), "ic_mean": mon.ic_mean.reshape(-1),
        "ic_t": mon.ic_t.reshape(-1), "statistic": mon.stat.reshape(-1),
        "active": mon.active.reshape(-1), "added": mon.added.reshape(-1),
        "dropped": mon.dropped.reshape(-1), "sign": mon.sign.reshape(-1)})
    info: dict = {"detector": mp["detector"], "shift": mp["shift"],
                  "threshold": mp["threshold"], "window": mp["window"],
                  "adds": {n: int(c) for n, c in zip(names, mon.added.sum(0))},
                  "drops": {n: int(c) for n, c in zip(names, mon.dropped.sum(0))},
                  "active_at_end": [n for n, a in zip(names, mon.active[-1]) if a]}
    if args.truth:
        meta = read_json(args.truth)
        info["planted"] = {det: evaluate(r, names, meta, mp["t_crit"], mp["oos_delay"])
                           for det, r in results.items()}
        log.info("planted changes: %s", info["planted"])
    write_table(table, args.monitor, FACTOR_MONITOR)
    write_json(info, args.info)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
