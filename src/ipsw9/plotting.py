"""Matplotlib set-up shared by the figure scripts: headless backend, deterministic PNGs."""

from __future__ import annotations

import os
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt
from matplotlib.transforms import Bbox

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

    The layout (constrained or tight) and the tight box are solved once, without a draw
    (:func:`_solved_tight_bbox`), and each file is drawn once with them:
    ``savefig(bbox_inches="tight")`` draws the whole figure to measure it (images resampled,
    markers placed) before drawing it for real, and again for the twin; the seismic figures'
    saving took about half as long without those draws (F3, benchmarks/seismic_chapter.py).
    The PNG is byte for byte matplotlib's own ``savefig(bbox_inches="tight")``
    (13 kinds of figure in tests/test_plotting.py, 31 checked); where the drawn figure's box is not the
    one measured before (artists that take their size when drawn) it is drawn again.  The SVG
    is cropped to the PNG's box in inches (measured by itself with 72-dpi text, its box was up
    to 2% narrower).
    """
    p = Path(path)
    fmt = p.suffix.lstrip(".") or "png"
    targets = [(p, fmt)] + ([(p.with_suffix(".svg"), "svg")] if fmt == "png" else [])
    bbox = _solved_tight_bbox(fig) if fmt == "png" else "tight"
    for target, kind in targets:
        with atomic_path(target) as tmp:
            fig.savefig(tmp, format=kind, bbox_inches=bbox, metadata=_NO_METADATA.get(kind))
            if kind == "png" and not isinstance(bbox, str):
                # Some artists take their size only when drawn (an expanded legend, a polar
                # sector, a secondary axis of a rescaled one): measured again after the draw,
                # as matplotlib measures, a box that moved is drawn again with it.
                drawn = _tight_bbox(fig)
                if not np.array_equal(drawn.get_points(), bbox.get_points()):
                    bbox = drawn
                    fig.savefig(tmp, format=kind, bbox_inches=bbox,
                                metadata=_NO_METADATA.get(kind))
        if isinstance(bbox, str):
            # Keep the solved layout (a placeholder engine keeps the colorbars' compatibility).
            fig.set_layout_engine("none")
    plt.close(fig)
    return p


def _tight_bbox(fig: matplotlib.figure.Figure) -> Bbox:
    """The figure's padded tight box (inches), measured with its Agg renderer as
    ``savefig(bbox_inches="tight")`` measures it."""
    return fig.get_tightbbox(fig.canvas.get_renderer()).padded(plt.rcParams["savefig.pad_inches"])


def _solved_tight_bbox(fig: matplotlib.figure.Figure) -> Bbox | str:
    """The figure's layout solved and its padded tight box (inches) measured as
    ``savefig(bbox_inches="tight")`` measures them for a PNG, but without its draw; the layout
    engine is then removed, so a save draws the figure once and solves nothing.  ``"tight"``
    (matplotlib's own path) where the canvas has no Agg renderer, the figure's dpi is not the
    PNG's (``savefig.dpi``: text is measured at the dpi it is drawn at) or rcParams would put a
    layout engine back."""
    rc = plt.rcParams
    if not hasattr(fig.canvas, "get_renderer") or rc["savefig.dpi"] not in ("figure", fig.dpi) or (
            rc["figure.autolayout"] or rc["figure.constrained_layout.use"]):
        return "tight"
    engine = fig.get_layout_engine()
    if engine is not None and fig.axes:
        try:
            engine.execute(fig)  # what Figure.draw does first, with its Agg renderer
        except ValueError:  # (as Figure.draw: a layout that cannot be solved is left)
            pass
    fig.set_layout_engine(None)  # the solved axes positions stay
    return _tight_bbox(fig)
