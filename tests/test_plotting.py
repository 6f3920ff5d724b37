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


def _tight_with_outside_legend():
    fig, ax = plt.subplots(layout="tight")
    ax.plot(np.arange(5), label="a series with a long name")
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0))
    return fig


def _overhanging_suptitle():
    fig, ax = plt.subplots(1, 2, figsize=(4, 2.5))
    ax[0].imshow(np.outer(np.arange(40.0), np.arange(60.0)), aspect="auto")
    ax[1].plot(np.arange(5), ".")
    fig.suptitle("a suptitle much wider than the figure it sits on, hanging over both edges")
    return fig


def _constrained_suptitle_and_image():
    fig, ax = plt.subplots(2, 1, figsize=(4, 4), constrained_layout=True)
    im = ax[0].imshow(np.sin(np.arange(600.0)).reshape(20, 30), aspect="auto")
    fig.colorbar(im, ax=ax[0])
    ax[1].bar(np.arange(3), [1, 10, 100])
    ax[1].set_yscale("log")
    ax[1].set_xticks(np.arange(3), ["one", "two", "three"], rotation=30, ha="right")
    fig.suptitle("constrained, with a suptitle")
    return fig


def _other_dpi():
    fig, ax = plt.subplots(dpi=72)
    ax.plot(np.arange(3))
    ax.set_title("drawn at 72 dpi, saved at savefig.dpi")
    return fig


def _polar_sector():
    fig = plt.figure()
    ax = fig.add_subplot(projection="polar")
    ax.plot(np.linspace(0, np.pi / 2, 20), np.linspace(0, 1, 20))
    ax.set_thetamax(90)  # the sector takes its size when drawn
    return fig


def _expanded_legends():
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1], label="a")
    ax.plot([1, 0], label="b")
    ax.legend(mode="expand", bbox_to_anchor=(-0.3, 1.02, 1.6, 0.1), loc="lower left", ncols=2)
    fig.legend(mode="expand", bbox_to_anchor=(0, 1.2, 1, 0.1), loc="lower left", ncols=2)
    return fig


def _secondary_axis_of_a_rescaled_one():
    fig, ax = plt.subplots()
    ax.plot([1, 10, 100], [1, 2, 3])
    ax.secondary_xaxis("top", functions=(lambda x: x * 1000, lambda x: x / 1000))
    ax.set_xscale("log")
    return fig


def _subfigures_compressed_and_outside_legend():
    fig = plt.figure(layout="constrained")
    left, right = fig.subfigures(1, 2)
    left.subplots().plot([0, 1], label="a long long label")
    axs = right.subplots(2, 1)
    im = axs[0].imshow(np.arange(100.0).reshape(10, 10))
    right.colorbar(im, ax=axs, extend="both", label="cb")
    left.suptitle("left")
    right.supxlabel("right x")
    fig.legend(loc="outside right upper")
    return fig


def _artists_beside_the_axes():
    from matplotlib.offsetbox import AnchoredText
    from mpl_toolkits.axes_grid1 import make_axes_locatable

    fig, ax = plt.subplots(layout="compressed")
    im = ax.imshow(np.arange(100.0).reshape(10, 10))
    fig.colorbar(im, cax=make_axes_locatable(ax).append_axes("right", size="5%", pad=0.05))
    ax.add_artist(AnchoredText("anchored", loc="upper left", bbox_to_anchor=(1.2, 1.0),
                               bbox_transform=ax.transAxes))
    ax.table(cellText=[["a", "b" * 40]], loc="bottom")
    fig.add_artist(plt.Text(1.1, 0.5, "text outside", transform=fig.transFigure))
    fig.supylabel("a supylabel")
    return fig


def _three_d_and_empty():
    fig = plt.figure()
    fig.add_subplot(1, 2, 1, projection="3d").plot([0, 1], [0, 1], [0, 1])
    fig.text(0.7, 0.5, "no axes here")
    return fig


FIGURES = [_draw, _constrained_with_colorbar, _tight_with_outside_legend,
           _overhanging_suptitle, _constrained_suptitle_and_image, _other_dpi, _polar_sector,
           _expanded_legends, _secondary_axis_of_a_rescaled_one,
           _subfigures_compressed_and_outside_legend, _artists_beside_the_axes,
           _three_d_and_empty, plt.figure]


def test_the_png_is_matplotlibs_own_tight_save_byte_for_byte(tmp_path):
    from PIL import Image

    for make in FIGURES:
        own = tmp_path / f"{make.__name__}_own.png"
        fig = make()
        fig.savefig(own, format="png", bbox_inches="tight", metadata={"Software": None})
        plt.close(fig)
        ours = save_figure(make(), tmp_path / f"{make.__name__}.png")
        assert ours.read_bytes() == own.read_bytes(), make.__name__
        # The twin covers the same box: its size in points is the PNG's in pixels at 72/dpi.
        svg = ours.with_suffix(".svg").read_text()
        w_pt, h_pt = (float(svg.split(f'{k}="', 1)[1].split("pt", 1)[0])
                      for k in ("width", "height"))
        w_px, h_px = Image.open(ours).size
        dpi = plt.rcParams["savefig.dpi"]
        if make is not _other_dpi:  # (matplotlib's own path: the SVG measures itself)
            assert abs(w_pt - w_px * 72 / dpi) < 1 and abs(h_pt - h_px * 72 / dpi) < 1, make


def test_each_file_is_drawn_once(tmp_path, monkeypatch):
    import matplotlib.figure

    draws = []
    draw = matplotlib.figure.Figure.draw
    monkeypatch.setattr(matplotlib.figure.Figure, "draw",
                        lambda self, renderer: draws.append(1) or draw(self, renderer))
    fig = _constrained_suptitle_and_image()
    fig.savefig(tmp_path / "own.png", format="png", bbox_inches="tight")
    plt.close(fig)
    assert len(draws) == 2  # matplotlib's tight save: a measuring draw, then the PNG's
    draws.clear()
    save_figure(_constrained_suptitle_and_image(), tmp_path / "fig.png")
    assert len(draws) == 2  # the PNG's and the SVG's, nothing drawn to measure
    draws.clear()
    save_figure(_expanded_legends(), tmp_path / "legends.png")
    assert len(draws) == 3  # the legends took their width when drawn: the PNG drawn again
