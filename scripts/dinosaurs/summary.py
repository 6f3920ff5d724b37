"""results/dinosaurs/summary.json: headline exponents, test p-values, frequency ratios."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs.scaling import planted_truth_check
from ipsw9.dinosaurs.tables import CLAIMS, CONVERGENCE, SCALING, SYNCHRONY, TESTS
from ipsw9.io import read_json, read_table
from ipsw9.provenance import data_kind, write_summary


def _records(df, key_cols, value_cols):
    out: dict = {}
    for r in df.to_dict("records"):
        d = out
        for k in key_cols[:-1]:
            d = d.setdefault(str(r[k]), {})
        d[str(r[key_cols[-1]])] = {c: r[c] for c in value_cols}
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    for name in ("scaling", "tests", "verbal", "synchrony", "convergence", "summary"):
        parser.add_argument(f"--{name}", required=True)
    parser.add_argument("--truth", default=None, help="truth JSON of the generator, if used")
    parser.add_argument("--inputs", nargs="+", required=True,
                        help="the measurement table (fingerprinted)")
    parser.add_argument("--limbs", default=None, help="limbs.json of the real-limb-data fit")
    parser.add_argument("--limbs-input", default=None, help="the limb table behind --limbs")
    args = parser.parse_args(argv)
    log = configure_logging()
    scaling = read_table(args.scaling, SCALING)
    tests = read_table(args.tests, TESTS)
    claims = read_table(args.verbal, CLAIMS)
    sync = read_table(args.synchrony, SYNCHRONY)
    conv = read_table(args.convergence, CONVERGENCE)
    nmax = int(conv["n_blocks"].max())
    at_max = conv[conv["n_blocks"] == nmax]
    headline = {
        "exponents_1_2": _records(scaling[scaling["fit"] == "optimal_exponents"],
                                  ["group", "parameter"], ["estimate", "ci_low", "ci_high", "n"]),
        "tail_on_leg": _records(scaling[scaling["fit"] != "optimal_exponents"],
                                ["group", "fit", "ci_method", "parameter"],
                                ["estimate", "ci_low", "ci_high"]),
        "tests_p_value": _records(tests, ["group", "test"], ["statistic", "p_value"]),
        "verbal_claims": claims.to_dict("records"),
        "frequency_ratio": _records(sync, ["group", "statistic"],
                                    ["estimate", "ci_low", "ci_high", "p_value", "n"]),
        "block_model_convergence": {
            "n_blocks": nmax,
            "max_relative_error_uniform_vs_beta_n2": float(
                at_max[at_max["case"] == "uniform"]["relative_error"].abs().max()),
            "max_relative_error_tapered_vs_fe": float(
                at_max[at_max["case"] == "tapered"]["relative_error"].abs().max()),
            "within_0_5_percent": bool((at_max["relative_error"].abs() < 0.005).all()),
        },
    }
    synthetic = args.truth is not None
    if synthetic:
        headline["planted_truth_inside_95ci"] = planted_truth_check(scaling, read_json(args.truth))
    inputs = list(args.inputs)
    if args.limbs:
        headline["limbs_real_data"] = {
            "data": "real", "what": "body mass on femoral circumference by gait "
            "(MASSTIMATE, Campione & Evans 2020); the tail analyses above use the "
            f"{'synthetic' if synthetic else 'given'} measurements", **read_json(args.limbs)}
        inputs.append(args.limbs_input)
    write_summary(args.summary, headline, chapter="dinosaurs", inputs=inputs,
                  config=args.params, synthetic=synthetic)
    log.info("wrote %s (%s data); p-values: %s", args.summary,
             data_kind(synthetic),
             {f"{r.group}/{r.test}": float(np.round(r.p_value, 4)) for r in tests.itertuples()})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
