"""Large HTML entries (the explorers) show inside report.html: frames get blob: URLs."""

from __future__ import annotations

import base64
import time

import pytest

from ipsw9.report_viewer import (
    BLOB_SCRIPT,
    PATCHED_IFRAME,
    VIEWER_IFRAME,
    ViewerChanged,
    frames_from_blobs,
)


def test_the_viewer_iframe_is_rewritten_once_and_a_changed_viewer_stops_the_build():
    page = f"<html><head></head><body><script>e({VIEWER_IFRAME} x)</script></body></html>"
    out = frames_from_blobs(page)
    assert out.count(PATCHED_IFRAME) == 1 and VIEWER_IFRAME not in out
    assert out.count("window.ipsw9BlobUrl = ") == 1 and out.index(BLOB_SCRIPT) < out.index("<body>")
    with pytest.raises(ViewerChanged, match="report viewer changed"):
        frames_from_blobs("<html><head></head><body>e('iframe', {src: x})</body></html>")


def test_the_pipelines_report_has_the_rewritten_viewer(test_run):
    page = (test_run / "results" / "report.html").read_text()
    assert page.count(PATCHED_IFRAME) == 1 and VIEWER_IFRAME not in page


def _frame_loads(browser, src_js: str, timeout: float = 20.0) -> bool:
    browser.execute_script(f"""
        window.__loaded = false;
        window.addEventListener("message", function (m) {{ if (m.data === "loaded")
            window.__loaded = true; }});
        var f = document.createElement("iframe");
        f.src = {src_js};
        document.body.appendChild(f);""")
    deadline = time.time() + timeout
    while time.time() < deadline:
        if browser.execute_script("return window.__loaded"):
            return True
        time.sleep(0.1)
    return False


def test_a_page_over_chromiums_2_mib_url_limit_shows_in_a_frame_only_through_a_blob(
        test_run, chromium_browser):
    """In a real Chromium: a 3 MiB HTML page as a data: URL (what Snakemake embeds) stays blank
    in a frame; the same URL through the report's ``ipsw9BlobUrl`` loads."""
    inner = ('<html><body><script>parent.postMessage("loaded", "*")</script><!--'
             + "x" * (3 << 20) + "--></body></html>")
    url = "data:text/html;charset=utf8;base64," + base64.b64encode(inner.encode()).decode()
    browser = chromium_browser
    browser.get((test_run / "results" / "report.html").as_uri())
    browser.execute_script("window.__big = arguments[0];", url)
    assert not _frame_loads(browser, "window.__big", timeout=5.0)  # the bug this fixes
    browser.get((test_run / "results" / "report.html").as_uri())
    browser.execute_script("window.__big = arguments[0];", url)
    assert _frame_loads(browser, "window.ipsw9BlobUrl(window.__big)")
