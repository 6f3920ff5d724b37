"""Simulate the default reservoir data set (12 wells, Ricker synthetics, Gardner density).

Writes the attribute table, the per-sample truth (band-limited velocity, velocity without the
thin beds) and the planted parameters as JSON; see ``ipsw9.reservoir.data.simulate_reservoir``.
"""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import write_json, write_table
from ipsw9.reservoir.data import simulate_reservoir
from ipsw9.reservoir.tables import TRUTH_SCHEMA


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--table", required=True, help="attribute table (.parquet)")
    ap.add_argument("--truth-table", required=True, help="per-sample truth (.parquet)")
    ap.add_argument("--truth", required=True, help="planted parameters (.json)")
    args = ap.parse_args(argv)
    log = configure_logging()
    p = dict(args.params)
    if "spike_velocity" in p:
        p["spike_velocity"] = tuple(p["spike_velocity"])
    data, truth_table, truth = simulate_reservoir(**p)
    log.info("simulated %d wells, %d samples, attributes %s", data["well"].nunique(), len(data),
             truth["attributes"])
    write_table(data, args.table)
    write_table(truth_table, args.truth_table, TRUTH_SCHEMA)
    write_json(truth, args.truth)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
