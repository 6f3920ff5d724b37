"""Scaling regressions of section 1.2: Figure 1.4 lines, (1.1) invariant, (1.2) exponents, tests."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.scaling import scaling_study
from ipsw9.dinosaurs.tables import BANDS, CLAIMS, INVARIANTS, SCALING, TESTS
from ipsw9.io import read_table, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--measurements", required=True, help="validated measurements")
    for name in ("scaling", "tests", "invariants", "verbal", "bands"):
        parser.add_argument(f"--{name}", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    res = scaling_study(read_table(args.measurements, MEASUREMENTS), alpha=p["alpha"],
                        n_boot=p["n_boot"], boot_seed=p["boot_seed"])
    write_table(res.scaling, args.scaling, SCALING)
    write_table(res.tests, args.tests, TESTS)
    write_table(res.invariants, args.invariants, INVARIANTS)
    write_table(res.claims, args.verbal, CLAIMS)
    write_table(res.bands, args.bands, BANDS)
    for r in res.claims.itertuples():
        log.info("claim %s (%s): stated %s, published exponents give %.3g, data %.3g "
                 "[%.3g, %.3g]", r.claim, r.group, r.stated, r.implied_by_published,
                 r.estimate, r.ci_low, r.ci_high)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
