"""Issue 16's figures: the denoising study (section 3.2's SNR goal) and the comparison of the
transforms of sections 3.5-3.6, from their steps' outputs; nothing is recomputed here.

A job apart from ``figures.py``: it waits only for the experiments, and the chapter's own
figures do not wait for them."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging
from ipsw9.io import read_json, read_table
from ipsw9.plotting import save_figure
from ipsw9.seismic import figures
from ipsw9.seismic.compare_transforms import TRANSFORM_SCHEMA, TRANSFORM_TIMING_SCHEMA
from ipsw9.seismic.data import section_kind
from ipsw9.seismic.denoise import DENOISE_SCHEMA


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for flag in ("image", "meta", "denoise-table", "denoise-stats", "denoised", "transforms",
                 "transforms-timing", "spectra", "spectra-meta", "fig-denoise",
                 "fig-transform-comparison"):
        ap.add_argument(f"--{flag}", required=True)
    a = ap.parse_args(argv)
    configure_logging()
    kind = section_kind(read_json(a.meta)["synthetic"])
    save_figure(figures.denoise_figure(np.load(a.image), np.load(a.denoised),
                                       read_table(a.denoise_table, DENOISE_SCHEMA),
                                       read_json(a.denoise_stats), kind=kind), a.fig_denoise)
    comparison = read_table(a.transforms, TRANSFORM_SCHEMA).merge(
        read_table(a.transforms_timing, TRANSFORM_TIMING_SCHEMA), on="transform")
    save_figure(figures.transform_comparison_figure(comparison, np.load(a.spectra),
                                                    read_json(a.spectra_meta)),
                a.fig_transform_comparison)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
