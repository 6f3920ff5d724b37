"""results/equity/summary.json: the chapter's headline numbers with provenance."""

from __future__ import annotations

import argparse

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import read_json, read_table
from ipsw9.provenance import write_summary


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    for a in ("metrics", "band-metrics", "adaptive-metrics", "fit-info", "monitor-info",
              "adaptive-info", "overfit-info", "panel-info", "weights", "summary"):
        parser.add_argument(f"--{a}", required=True)
    parser.add_argument("--truth", default=None, help="generator truth (JSON), if synthetic")
    parser.add_argument("--data", nargs="*", default=[], help="the user's input file(s)")
    args = parser.parse_args(argv)
    configure_logging()

    pinfo, finfo = read_json(args.panel_info), read_json(args.fit_info)
    minfo, ainfo, oinfo = read_json(args.monitor_info), read_json(args.adaptive_info), read_json(args.overfit_info)

    def table(path: str, period: str, keys=("hit_ratio", "information_ratio",
                                            "information_ratio_low", "information_ratio_high",
                                            "annual_excess_return", "annual_return")) -> dict:
        m = read_table(path)
        m = m[(m["period"] == period) & m["metric"].isin(keys)]
        return {mo: {r.metric: r.value for r in g.itertuples()} for mo, g in m.groupby("model")}

    headline = {
        "panel": {k: pinfo[k] for k in ("source", "n_months", "n_assets", "n_factors",
                                        "first_month", "last_month")},
        "train_dates": finfo["train_dates"], "test_dates": finfo["test_dates"],
        "test_metrics": table(args.metrics, "test"),
        "train_metrics": table(args.metrics, "train"),
        "band_rule_test_metrics": table(args.band_metrics, "test",
                                        ("hit_ratio", "information_ratio", "turnover")),
        "top_quintile_test_turnover": {k: v["turnover"] for k, v in table(
            args.metrics, "test", ("turnover",)).items()},
        "adaptive_test_metrics": table(args.adaptive_metrics, "test"),
        "adaptive_common_period_metrics": table(args.adaptive_metrics, "walk_forward"),
        "ga_training_excess_return_monthly": finfo["ga_objective_at_optimum"],
        "nn_inputs": finfo["models"]["nn"]["inputs"],
        "selection_counts": ainfo["selection_counts"],
        "test_spa_vs_index": ainfo["test_spa_vs_index"],
        "monitor": {k: minfo[k] for k in ("detector", "shift", "threshold", "active_at_end")},
        "overfitting": {k: oinfo[k] for k in (
            "n_candidates", "best_candidate", "best_train_information_ratio",
            "best_test_information_ratio", "expected_max_information_ratio_unskilled",
            "deflated_sharpe_ratio", "pbo", "pbo_blocks", "train_spa")},
    }
    if args.truth:
        meta = read_json(args.truth)
        w = read_table(args.weights)
        nnls = w[w["model"] == "nnls"].set_index("factor")["weight"]
        headline["planted"] = {
            "predictive_factors": meta["predictive_factors"],
            "nnls_nonzero_weight_on_predictive": int((nnls[meta["predictive_factors"]] > 0).sum()),
            "nnls_nonzero_weight_on_noise": int((nnls.drop(meta["predictive_factors"]) > 0).sum()),
            "detection": minfo["planted"],
        }
    write_summary(args.summary, headline, chapter="equity", inputs=args.data, config=args.params,
                  synthetic=bool(pinfo["synthetic"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
