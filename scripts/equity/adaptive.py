"""Rolling-window model selection among the walk-forward models and the factor-monitor model,
compared with the static 113/36 split; Hansen SPA / White reality check over the test months."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.evaluation import adaptive_comparison, monitor_from_table
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import FACTOR_MONITOR, METRICS_TABLE, ROLLING_SELECTION, WALK_FORWARD
from ipsw9.io import read_table, write_json, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--panel", required=True)
    parser.add_argument("--monitor", required=True, help="factor_monitor.parquet")
    parser.add_argument("--streams", nargs="+", required=True,
                        help="walk_forward/<model>.parquet of each model")
    parser.add_argument("--walk-forward", required=True, help="all streams (Parquet)")
    parser.add_argument("--selection", required=True)
    parser.add_argument("--metrics", required=True)
    parser.add_argument("--info", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    d = design(load_panel(args.panel), winsor=p["winsor"])
    dates = pd.DatetimeIndex(d.dates)
    streams: dict[str, np.ndarray] = {}
    for path in args.streams:  # each stream's returns on the design's month axis
        wf = read_table(path, WALK_FORWARD)
        for name, g in wf.groupby("strategy", sort=False):
            r = pd.Series(g["portfolio"].to_numpy(), index=pd.DatetimeIndex(g["date"]))
            streams[str(name)] = r.reindex(dates).to_numpy()
    mon = monitor_from_table(read_table(args.monitor, FACTOR_MONITOR), d.dates,
                             list(d.factor_names))
    res = adaptive_comparison(d, streams, mon, split=p["split"], strategy=p["strategy"],
                              adaptive=p["adaptive"], overfit=p["overfit"])
    write_table(res.walk_forward, args.walk_forward, WALK_FORWARD)
    write_table(res.selection, args.selection, ROLLING_SELECTION)
    write_table(res.metrics, args.metrics, METRICS_TABLE)
    write_json(res.info, args.info)
    log.info("selection counts: %s", res.info["selection_counts"])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
