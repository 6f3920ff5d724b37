"""Figures: a PNG and its SVG twin, byte-identical across reruns."""

from __future__ import annotations

import numpy as np

from ipsw9.plotting import plt, save_figure


def _draw():
    fig, ax = plt.subplots()
    ax.plot(np.arange(10), np.arange(10) ** 2, label="x²")
    ax.legend()
    return fig


def test_png_and_svg_twin_are_written_and_reproducible(tmp_path):
    a, b = tmp_path / "a" / "fig.png", tmp_path / "b" / "fig.png"
    save_figure(_draw(), a)
    save_figure(_draw(), b)
    for suffix in (".png", ".svg"):
        x, y = a.with_suffix(suffix).read_bytes(), b.with_suffix(suffix).read_bytes()
        assert x == y, suffix
    assert a.read_bytes().startswith(b"\x89PNG")
    svg = a.with_suffix(".svg").read_text()
    assert "<svg" in svg and "<dc:date>" not in svg


def test_a_non_png_path_is_saved_alone(tmp_path):
    save_figure(_draw(), tmp_path / "fig.pdf")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fig.pdf"]
