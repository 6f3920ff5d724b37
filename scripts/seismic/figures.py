"""The seismic chapter's figures (Figures 3.2, 3.3 and issues 3-5's figures) from the compute
steps' outputs; nothing is recomputed here.  Issue 16's experiments are drawn by
``experiment_figures.py``, a job of their own."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging
from ipsw9.io import read_json, read_table
from ipsw9.plotting import save_figure
from ipsw9.seismic import figures
from ipsw9.seismic.data import section_kind
from ipsw9.seismic.layers import peak_attributes_from_table
from ipsw9.seismic.peak_methods import PEAK_METHODS_SCHEMA, PEAK_TIMING_SCHEMA


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    for flag in ("image", "meta", "example", "methods", "methods-timing", "peaks", "classes",
                 "layers", "contrast", "boundaries", "dominant", "sparse", "sparse-timing",
                 "fig-spectrum", "fig-subtraction", "fig-methods", "fig-pseudosection",
                 "fig-layers", "fig-sparse"):
        ap.add_argument(f"--{flag}", required=True)
    ap.add_argument("--truth", nargs="*", default=[], help="planted boundaries (synthetic)")
    a = ap.parse_args(argv)
    configure_logging()
    meta = read_json(a.meta)
    kind = section_kind(meta["synthetic"])
    image = np.load(a.image)
    example = read_json(a.example)
    save_figure(figures.local_spectrum_figure(
        example, sample_interval=meta["sample_interval"], sample_unit=meta["sample_unit"],
        kind=kind), a.fig_spectrum)
    save_figure(figures.subtraction_figure(example, kind=kind), a.fig_subtraction)
    methods = read_table(a.methods, PEAK_METHODS_SCHEMA).merge(
        read_table(a.methods_timing, PEAK_TIMING_SCHEMA), on="method", how="left")
    save_figure(figures.peak_methods_figure(methods), a.fig_methods)
    save_figure(figures.pseudosection_figure(
        image, peak_attributes_from_table(a.peaks, image.shape), np.load(a.classes), meta,
        kind=kind), a.fig_pseudosection)
    save_figure(figures.layers_figure(
        image, np.load(a.contrast), np.load(a.boundaries), read_json(a.layers),
        np.load(a.truth[0]) if a.truth else None, kind=kind), a.fig_layers)
    save_figure(figures.sparse_figure(np.load(a.dominant), read_json(a.sparse),
                                      read_json(a.sparse_timing), kind=kind), a.fig_sparse)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
