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


def save_figure(fig: matplotlib.figure.Figure, path: str | os.PathLike[str]) -> Path:
    """Save ``fig`` atomically; PNG metadata stripped so reruns give identical bytes."""
    p = Path(path)
    fmt = p.suffix.lstrip(".") or "png"
    with atomic_path(p) as tmp:
        fig.savefig(tmp, format=fmt, bbox_inches="tight",
                    metadata={"Software": None} if fmt == "png" else None)
    plt.close(fig)
    return p
