"""results/seismic/claims.parquet: chapter 3's claims ledger (with the pseudosection's ARI)."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.claims import write_ledger
from ipsw9.cli import configure_logging
from ipsw9.io import read_json, read_table, write_json
from ipsw9.seismic.claims import chapter_claims, pseudosection_agreement, spectrum_smoothness
from ipsw9.seismic.compare_transforms import TRANSFORM_SCHEMA
from ipsw9.seismic.denoise import DENOISE_SCHEMA
from ipsw9.seismic.peak_methods import PEAK_METHODS_SCHEMA, PEAK_TIMING_SCHEMA
from ipsw9.seismic.stransform import open_cube


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--methods", required=True)
    ap.add_argument("--methods-timing", required=True, help="us_per_pixel of each method")
    ap.add_argument("--layers", required=True)
    ap.add_argument("--sparse", required=True)
    ap.add_argument("--image", required=True)
    ap.add_argument("--classes", required=True)
    ap.add_argument("--units", nargs="*", default=[], help="planted unit labels (.npy), synthetic")
    ap.add_argument("--denoise", required=True, help="denoise.parquet")
    ap.add_argument("--transforms", required=True, help="transform_comparison.parquet")
    ap.add_argument("--cube", required=True, help="cube index (Figure 3.2's local spectra)")
    ap.add_argument("--peak-stats", required=True, help="peaks_stats.json (n_peaks)")
    ap.add_argument("--example", required=True, help="peaks_example.json (Figure 3.3's pixel)")
    ap.add_argument("--data", required=True, choices=["synthetic", "real"])
    ap.add_argument("--agreement", required=True, help="ARI summary (JSON)")
    ap.add_argument("--claims", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    agreement = None
    if args.units:
        agreement = pseudosection_agreement(np.load(args.classes), np.load(args.units[0]),
                                            np.load(args.image))
        log.info("ARI: %s", agreement)
    write_json(agreement or {}, args.agreement)
    smoothness = spectrum_smoothness(open_cube(args.cube), read_json(args.peak_stats)["n_peaks"])
    methods = read_table(args.methods, PEAK_METHODS_SCHEMA).merge(
        read_table(args.methods_timing, PEAK_TIMING_SCHEMA), on="method", how="left")
    claims = chapter_claims(methods, read_json(args.layers), read_json(args.sparse), agreement,
                            data=args.data, denoise=read_table(args.denoise, DENOISE_SCHEMA),
                            transforms=read_table(args.transforms, TRANSFORM_SCHEMA),
                            smoothness=smoothness, example=read_json(args.example))
    write_ledger(claims, args.claims, log)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
