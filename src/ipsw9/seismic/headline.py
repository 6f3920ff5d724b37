"""Chapter 3's ``summary.json`` headline, from the chapter's outputs.

Its own module, importing neither pandas nor the chapter's science: the summary job reads the
peak-method table as records (:func:`ipsw9.io.read_records`), and importing pandas and
scipy.ndimage (through :mod:`ipsw9.seismic.claims`) had been two thirds of its CPU seconds.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    import pandas as pd

__all__ = ["chapter_headline"]


def chapter_headline(meta: Mapping[str, Any], cube: Mapping[str, Any],
                     methods: pd.DataFrame | Sequence[Mapping[str, Any]],
                     layers: Mapping[str, Any], sparse: Mapping[str, Any]) -> dict[str, Any]:
    """``summary.json``'s headline: section, voices, the peak methods' recovery rates (with their
    Wilson intervals), the layer test and the band-limited comparison (no timings: they differ
    run to run).

    ``methods``: the peak-method table (``peak_methods.parquet``), a DataFrame or its rows as
    mappings; a method named twice counts as its last row, as ``set_index`` and ``loc`` gave.
    """
    rows = methods.to_dict("records") if hasattr(methods, "to_dict") else methods
    m = {r["method"]: r for r in rows}
    la, sp = layers, sparse
    return {
        "image_shape": meta["shape"], "source": meta["source"],
        "voices": cube["shape"][0] * cube["shape"][1], "n_tiles": len(cube["tiles"]),
        "gamma": cube["gamma"],
        # each recovery rate with its Wilson 95 % interval as <name>_ci_low / <name>_ci_high
        "peak_methods": {
            k: {f"{c}{end}": float(r[f"{c}{end}"])
                for c in ("dominant_found", "secondary_recall")
                for end in ("", "_ci_low", "_ci_high")}
            for k, r in m.items()},
        "subtraction_secondary_recall": float(m["gaussian_subtraction"]["secondary_recall"]),
        "boundary_fraction": la["boundary_fraction"],
        "boundary_scores": la.get("scores"),
        "boundary_f1_by_features": ({k: v["f1"] for k, v in la["scores_by_features"].items()}
                                    if "scores_by_features" in la else None),
        "lateral_correlation_z_lag4_wavenumber": la["correlation_z"][0][
            la["lags"].index(4)] if 4 in la["lags"] else None,
        "sparse_redundancy_ratio": sp["redundancy_ratio"],
        "sparse_dominant_agreement_within_one_step": sp["dominant_agreement_within_one_step"],
    }
