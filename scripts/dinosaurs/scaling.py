"""Scaling regressions of section 1.2: Figure 1.4 lines, (1.1) invariant, (1.2) exponents, tests."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import scaling as sc
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.tables import CLAIMS, INVARIANTS, SCALING, TESTS
from ipsw9.io import read_table, write_table


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--table", required=True)
    parser.add_argument("--scaling", required=True)
    parser.add_argument("--tests", required=True)
    parser.add_argument("--invariants", required=True)
    parser.add_argument("--claims", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    alpha = float(p.get("alpha", 0.05))
    df = read_table(args.table, MEASUREMENTS)

    fits, tests = sc.fit_groups(df, "leg_length_m", "tail_length_m", "group", alpha=alpha,
                                n_boot=int(p.get("n_boot", 2000)),
                                random_state=int(p.get("boot_seed", 0)), name="tail_on_leg")
    exp_rows, test_rows, inv = [], [], []
    exps = {}
    for g, sub in df.groupby("group", sort=True):
        lt, ll, rt = (sub[c].to_numpy() for c in ("tail_length_m", "leg_length_m",
                                                   "tail_radius_m"))
        f = sc.optimal_exponents(lt, ll, rt, alpha)
        exps[g] = f
        ci = f.conf_int()
        exp_rows += [{"group": g, "fit": "optimal_exponents", "parameter": name,
                      "estimate": est, "ci_low": lo, "ci_high": hi, "n": f.n, "ci_method": "t"}
                     for name, est, (lo, hi) in zip(f.names, f.params, ci)]
        test_rows += [{"group": g, "test": t.test, "statistic": t.statistic,
                       "p_value": t.p_value} for t in sc.exponent_tests(lt, ll, rt)]
        a_pub, b_pub = sc.PUBLISHED_EXPONENTS.get(g, (np.nan, np.nan))
        inv.append(pd.DataFrame({
            "taxon": sub["taxon"].to_numpy(), "group": g, "leg_length_m": ll,
            "log10_invariant_1_1": sc.log_invariant(lt, ll, rt),
            "log10_optimal_1_2": sc.log_invariant(lt, ll, rt, *f.params[:2]),
            "log10_published_1_2": sc.log_invariant(lt, ll, rt, a_pub, b_pub),
            "log10_cantilever": sc.log_invariant(lt, ll, rt, *sc.CANTILEVER),
        }))
        log.info("%s: a = %.3f [%.3f, %.3f], b = %.3f [%.3f, %.3f]; SD of log (1.1) %.3f, "
                 "of optimal %.3f", g, f.params[0], *ci[0], f.params[1], *ci[1],
                 np.std(inv[-1]["log10_invariant_1_1"], ddof=1), f.log_sd)
    scaling = pd.concat([fits, pd.DataFrame(exp_rows)], ignore_index=True)
    tests = pd.concat([tests, pd.DataFrame(test_rows)], ignore_index=True)
    write_table(scaling, args.scaling, SCALING)
    write_table(tests, args.tests, TESTS)
    write_table(pd.concat(inv, ignore_index=True), args.invariants, INVARIANTS)
    claims = sc.verbal_claims(df, exps, alpha)
    write_table(claims, args.claims, CLAIMS)
    for r in claims.itertuples():
        log.info("claim %s (%s): stated %s, published exponents give %.3g, data %.3g "
                 "[%.3g, %.3g]", r.claim, r.group, r.stated, r.implied_by_published,
                 r.estimate, r.ci_low, r.ci_high)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
