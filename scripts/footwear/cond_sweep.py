"""Section 2.4 extension: cond(A) against Poisson's ratio (and mu/lambda) of the shoe."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.elastic_block import poisson_sweep
from ipsw9.footwear.tables import SWEEP_SCHEMA
from ipsw9.io import write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--elastic", required=True, type=json.loads,
                    help="the elastic section of the config (JSON): mu and the amplitudes")
    ap.add_argument("--table", required=True, help="cond_sweep.parquet")
    args = ap.parse_args(argv)
    log = configure_logging()
    p, e = args.params, args.elastic
    nu = np.linspace(p["nu_min"], p["nu_max"], int(p["count"]))
    if p["nu_max"] > 0.45:
        log.warning("nu_max %.3f > 0.45: the FD scheme is far from grid-converged near "
                    "incompressibility and overstates cond(A) there (at nu = 0.499: 287 at "
                    "n = 32, 52 at n = 256); fully integrated bilinear elements lock there; the "
                    "locking-free (B-bar) values are in elastic_block.json 'incompressible'",
                    p["nu_max"])
    sw = poisson_sweep(nu, n=p["n"], mu=e["mu"], a=e["a"], b=e["b"], c=e["c"])
    df = pd.DataFrame({"nu": sw["nu"], "lam": sw["lam"], "mu": np.full(len(nu), e["mu"]),
                       "mu_over_lam": np.where(np.isfinite(sw["mu_over_lam"]),
                                               sw["mu_over_lam"], np.nan),
                       "cond": sw["cond"]})
    write_table(df, args.table, SWEEP_SCHEMA)
    log.info("cond from %.2f to %.2f over nu in [%.2f, %.2f]", df["cond"].min(),
             df["cond"].max(), nu[0], nu[-1])
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
