"""Self-contained interactive pages: data block round trip and escaping, no external resources."""

from __future__ import annotations

import re

import numpy as np
import pytest

from ipsw9.interactive import b64_float32, embedded_data, f32_from_b64, page_html, script_json


def _figure():
    from bokeh.plotting import figure

    p = figure(width=200, height=200)
    p.line([0, 1], [1, 0])
    return p


def test_page_is_self_contained_and_its_data_survive_script_breaking_text():
    a = np.array([0.5, -1.25, np.pi, np.nan, 1e-30], dtype=np.float32)
    data = {"label": "</script><script>alert(1)</script>", "a": b64_float32(a)}
    page = page_html("t <&>", '<div id="p">{plot:p}</div>', {"p": _figure()}, data,
                     "document.body.dataset.ready = '1';")
    got = embedded_data(page)
    assert got["label"] == data["label"]
    np.testing.assert_array_equal(f32_from_b64(got["a"]), a)
    assert page.count("</script><script>alert") == 0
    assert "<title>t &lt;&amp;&gt;</title>" in page
    # nothing fetched from elsewhere: no script or stylesheet by URL
    assert not re.search(r'<script[^>]+src=|<link[^>]+href=', page)


def test_page_refuses_unfilled_plot_slots_and_nan_in_json():
    with pytest.raises(ValueError, match="unfilled"):
        page_html("t", "{plot:p} {plot:missing}", {"p": _figure()}, {}, "")
    with pytest.raises(ValueError):
        script_json({"x": float("nan")})
