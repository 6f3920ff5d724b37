"""Factor monitoring: rolling IC t-statistics and CUSUM / Page-Hinkley add-drop alarms; on the
synthetic panel, detection delays of the planted changes against the 24-month delay."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.equity.evaluation import monitor_run
from ipsw9.equity.panel import design, load_panel
from ipsw9.equity.tables import FACTOR_MONITOR
from ipsw9.io import read_json, write_json, write_table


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
    run = monitor_run(design(load_panel(args.panel), winsor=p["winsor"]), p["monitor"],
                      read_json(args.truth) if args.truth else None)
    if "planted" in run.info:
        log.info("planted changes: %s", run.info["planted"])
    write_table(run.table, args.monitor, FACTOR_MONITOR)
    write_json(run.info, args.info)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
