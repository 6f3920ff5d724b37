"""Self-contained interactive pages: data block round trip and escaping, no external resources."""

from __future__ import annotations

import re

import numpy as np
import pytest

from ipsw9.interactive import (
    b64_float32,
    embedded_data,
    f32_from_b64,
    pack_page,
    page_html,
    script_json,
    unpack_page,
)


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


def test_packed_page_unpacks_to_the_same_page_at_a_fraction_of_the_size():
    page = page_html("t", "{plot:p}", {"p": _figure()}, {"x": 1}, "")
    packed = pack_page(page, "t")
    assert unpack_page(packed) == page and unpack_page(page) == page
    assert embedded_data(packed) == {"x": 1}
    # BokehJS compresses ~3.6:1; base64 costs 4/3: well under half the size
    assert len(packed) < 0.45 * len(page)
    assert not re.search(r'<script[^>]+src=|<link[^>]+href=', packed)


def test_packed_page_runs_in_chromium_from_a_data_url_frame(chromium_browser, tmp_path):
    """What the Snakemake report does with an HTML result: a frame whose src is a data: URL."""
    import base64
    import time

    page = page_html("t", '<span id="v"></span>{plot:p}', {"p": _figure()}, {"x": 41},
                     "ipsw9.whenReady([], () => { document.getElementById('v').textContent ="
                     " String(ipsw9.data.x + 1); document.body.dataset.ready = '1'; });")
    uri = "data:text/html;charset=utf8;base64," + base64.b64encode(
        pack_page(page).encode()).decode()
    assert len(uri) < 2 * 2**20  # Chromium's limit for a data: URL in a frame
    host = tmp_path / "host.html"
    host.write_text("<html><body></body></html>")
    b = chromium_browser
    b.get(host.as_uri())
    b.execute_script("const f = document.createElement('iframe'); f.id = 'f';"
                     " f.src = arguments[0]; document.body.appendChild(f);", uri)
    b.switch_to.frame(b.find_element("id", "f"))
    try:
        deadline = time.time() + 20
        while time.time() < deadline and not b.execute_script(
                "return document.body && document.body.dataset.ready === '1'"):
            time.sleep(0.05)
        assert b.find_element("id", "v").text == "42"
        assert b.execute_script("return typeof Bokeh") == "object"
    finally:
        b.switch_to.default_content()
