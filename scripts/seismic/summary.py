"""results/seismic/summary.json: the chapter's headline numbers and provenance."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.provenance import write_summary


def _load(path: str) -> dict:
    return json.loads(Path(path).read_text())


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--meta", required=True)
    ap.add_argument("--cube", required=True)
    ap.add_argument("--peak-stats", required=True)
    ap.add_argument("--methods", required=True)
    ap.add_argument("--classes", required=True)
    ap.add_argument("--layers", required=True)
    ap.add_argument("--sparse", required=True)
    ap.add_argument("--inputs", nargs="*", default=[])
    ap.add_argument("--out", required=True)
    a = ap.parse_args(argv)
    configure_logging()
    meta, cube = _load(a.meta), _load(a.cube)
    # peak_stats and classes hold only speeds now, which the headline leaves out (they differ
    # run to run); the rule still waits for them.
    la, sp = _load(a.layers), _load(a.sparse)
    methods = pd.read_parquet(a.methods).set_index("method")
    headline = {
        "image_shape": meta["shape"], "source": meta["source"],
        "voices": cube["shape"][0] * cube["shape"][1], "n_tiles": len(cube["tiles"]),
        "gamma": cube["gamma"],
        "peak_methods": {
            m: {"dominant_found": float(r["dominant_found"]),
                "secondary_recall": float(r["secondary_recall"])}
            for m, r in methods.iterrows()},
        "subtraction_secondary_recall": float(methods.loc["gaussian_subtraction",
                                                          "secondary_recall"]),
        "boundary_fraction": la["boundary_fraction"],
        "boundary_scores": la.get("scores"),
        "boundary_f1_by_features": ({k: v["f1"] for k, v in la["scores_by_features"].items()}
                                    if "scores_by_features" in la else None),
        "lateral_correlation_z_lag4_wavenumber": la["correlation_z"][0][
            la["lags"].index(4)] if 4 in la["lags"] else None,
        "sparse_redundancy_ratio": sp["redundancy_ratio"],
        "sparse_dominant_agreement_within_one_step": sp["dominant_agreement_within_one_step"],
    }
    write_summary(a.out, headline, chapter="seismic", inputs=a.inputs, config=a.params,
                  synthetic=bool(meta["synthetic"]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
