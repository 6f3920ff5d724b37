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


def _constrained_with_colorbar():
    fig, ax = plt.subplots(1, 2, constrained_layout=True)
    im = ax[0].imshow(np.arange(12.0).reshape(3, 4))
    fig.colorbar(im, ax=ax[0], label="a long colorbar label")
    ax[1].plot(np.arange(5))
    ax[1].set(title="a title", ylabel="a label")
    return fig


def test_the_layout_is_solved_once_and_the_png_is_matplotlibs_own(tmp_path, monkeypatch):
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    calls = []
    execute = ConstrainedLayoutEngine.execute
    monkeypatch.setattr(ConstrainedLayoutEngine, "execute",
                        lambda self, fig: calls.append(1) or execute(self, fig))
    # Matplotlib's own save of the PNG alone: its bytes and its number of layout solves.
    alone = tmp_path / "alone.png"
    fig = _constrained_with_colorbar()
    fig.savefig(alone, format="png", bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    solves_alone, calls[:] = len(calls), []
    save_figure(_constrained_with_colorbar(), tmp_path / "fig.png")
    assert len(calls) == solves_alone > 0  # the SVG twin solves no layout of its own
    assert (tmp_path / "fig.png").read_bytes() == alone.read_bytes()
    assert "<svg" in (tmp_path / "fig.svg").read_text()
