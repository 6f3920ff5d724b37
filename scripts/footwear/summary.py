"""Chapter 2 summary.json: headline numbers beside the chapter's, with provenance."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.tables import SWEEP_SCHEMA
from ipsw9.footwear.verdict import verdicts
from ipsw9.io import read_json, read_table
from ipsw9.provenance import write_summary


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--path", required=True)
    ap.add_argument("--elastic", required=True)
    ap.add_argument("--sweep", required=True)
    ap.add_argument("--stewart", required=True)
    ap.add_argument("--force", required=True)
    ap.add_argument("--summary", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    el, st, fc = (read_json(p) for p in (args.elastic, args.stewart, args.force))
    sw = read_table(args.sweep, SWEEP_SCHEMA)
    gc = el["grid_convergence"]
    headline = {
        "cond_A_fd": {"n": el["standard"]["n"], "value": el["standard"]["cond"]},
        "cond_A_richardson": gc["richardson_cond"],
        "cond_A_fe_finest": list(el["finite_elements"].values())[-1]["cond"],
        "cond_A_chapter": el["chapter"]["cond_printed"],
        "A_richardson": gc["richardson_A"],
        "A_chapter": el["chapter"]["A"],
        "observed_order": gc["observed_order"],
        "closest_reading": {k: v for k, v in el["readings"]["closest_A"][0].items()
                            if k != "A"},
        "cond_range_over_nu": [float(np.min(sw["cond"])), float(np.max(sw["cond"]))],
        "stewart_max_origin_difference_mm": st["max_origin_difference_mm"],
        "stewart_max_origin_difference_deg": st["max_origin_difference_deg"],
        "stewart_max_kink_deg": st["max_kink_deg"],
        "stewart_fk_ik_max_error": st["fk_ik_max_error"],
        "force": {case: {
            "max_irreversibility_percent": max(p["irreversibility_max_percent"]
                                               for p in res["probes"]),
            "jacobian_cond": [p["cond"] for p in res["probes"]],
            "newton_converged": [n["converged"] for n in res["newton"]],
            "runs_to": {m: o["runs_to"] for m, o in res["optimisers"].items()},
        } for case, res in fc["cases"].items()},
        "verdicts": verdicts(el, st, fc),
    }
    write_summary(args.summary, headline, chapter="footwear", inputs=[args.path],
                  config=args.params, synthetic=args.params["path_file"] is None)
    log.info("summary written: %s", args.summary)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
