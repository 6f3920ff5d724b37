"""Real limb data (MASSTIMATE): body mass on femoral circumference by gait, fits and tests.

Writes ``limb_scaling.parquet`` (OLS/SMA lines per gait and pooled, exact and BCa intervals),
``limb_tests.parquet`` (isometry, slope = 2.749, common slope/elevation) and ``limbs.json``
(headline); the figure is drawn by the chapter's figures step.
"""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs.limbs import limb_headline, limb_scaling, read_masstimate
from ipsw9.dinosaurs.tables import SCALING, TESTS
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--limbs", required=True, help="MASSTIMATE dino_comparisons.csv")
    ap.add_argument("--fits", required=True)
    ap.add_argument("--tests", required=True)
    ap.add_argument("--headline", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    taxa = read_masstimate(a.limbs)
    log.info("%s: %d taxa (%s)", a.limbs, len(taxa), taxa["group"].value_counts().to_dict())
    fits, tests = limb_scaling(taxa, alpha=p["alpha"], n_boot=p["n_boot"],
                               random_state=p["boot_seed"])
    write_table(fits, a.fits, SCALING)
    write_table(tests, a.tests, TESTS)
    write_json(limb_headline(fits, tests), a.headline)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
