"""Matplotlib set-up shared by the figure scripts: headless backend, deterministic PNGs."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from ipsw9.io import atomic_path

plt.rcParams.update({
    "figure.dpi": 110,
    "savefig.dpi": 110,
    "font.size": 9,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "svg.hashsalt": "ipsw9",
})


#: Metadata that would make reruns differ (software version, date), stripped per format.
_NO_METADATA = {"png": {"Software": None}, "svg": {"Date": None, "Creator": None}}


def save_figure(fig: matplotlib.figure.Figure, path: str | os.PathLike[str]) -> Path:
    """Save ``fig`` atomically, and for a ``.png`` path also its vector twin ``.svg`` beside it
    (the report offers both: PNG to look at, SVG to zoom and reuse).  Metadata that would
    change between reruns is stripped, so reruns give identical bytes.

    The layout (constrained or tight) is solved once, for the first file: the twin is drawn
    with the axes where the PNG has them instead of solving it again at the SVG's 72 dpi (a
    fifth of the seismic figures' saving time on F3, tests/test_plotting.py)."""
    p = Path(path)
    fmt = p.suffix.lstrip(".") or "png"
    targets = [(p, fmt)] + ([(p.with_suffix(".svg"), "svg")] if fmt == "png" else [])
    for target, kind in targets:
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=kind, bbox_inches="tight", metadata=_NO_METADATA.get(kind))
        # Keep the solved layout (a placeholder engine keeps the colorbars' compatibility).
        fig.set_layout_engine("none")
    plt.close(fig)
    return p
