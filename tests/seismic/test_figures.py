"""The seismic figures: what their vector twins hold."""

from __future__ import annotations

import numpy as np

from ipsw9.plotting import save_figure
from ipsw9.seismic.figures import layers_figure


def test_layers_figure_rasterizes_the_boundary_dots_in_the_svg_only(tmp_path):
    """The detected boundaries are thousands of dots over a raster image: the SVG twin holds
    them as one embedded image, not an element a dot, and the PNG is the same bytes as with
    the dots drawn one by one."""
    rng = np.random.default_rng(1)
    image = rng.standard_normal((60, 90))
    boundaries = rng.random(image.shape) < 0.3
    contrast = rng.random(image.shape)
    stats = {"features": "combined", "lags": [1, 2, 4], "attributes": ["a", "b"],
             "correlation": [[0.5, 0.4, 0.2], [0.3, 0.2, 0.1]],
             "correlation_null_mean": [[0.4, 0.3, 0.1], [0.2, 0.1, 0.0]],
             "correlation_null_sd": [[0.05] * 3, [0.05] * 3], "null_contrast_q95": 1.5,
             "alpha": 0.05, "n_surrogates": 19}
    saved = {}
    for rasterized in (True, False):
        fig = layers_figure(image, contrast, boundaries, stats, None, kind="real")
        (dots,) = [ln for ln in fig.axes[2].lines if ln.get_marker() == "."]
        assert dots.get_rasterized()
        dots.set_rasterized(rasterized)
        path = tmp_path / f"layers_{rasterized}.png"
        save_figure(fig, path)
        saved[rasterized] = (path.read_bytes(), path.with_suffix(".svg").read_text())
    assert saved[True][0] == saved[False][0]
    # Drawn one by one, each dot is a <use> of the marker (the text's glyphs are <use>s too).
    extra_uses = saved[False][1].count("<use ") - saved[True][1].count("<use ")
    assert extra_uses == int(boundaries.sum())
    assert saved[True][1].count("<image ") == saved[False][1].count("<image ") + 1
    assert len(saved[True][1]) < len(saved[False][1])
