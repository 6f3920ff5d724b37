"""Self-contained interactive HTML pages (Bokeh plots, plain HTML controls, embedded data).

Every page is one file that opens in a browser with no server and no network: BokehJS (core
only, about 1.3 MB) is inlined, the plots are embedded with :func:`bokeh.embed.components`, and
the data the page's own script needs sit in one ``<script type="application/json">`` block.
The controls (``<select>``, checkboxes) and read-outs are ordinary DOM elements with stable ids,
outside Bokeh's shadow DOM, so a reader can use them and a browser test can find them.  The
page's script reaches the Bokeh models by their ``name`` (:js:`ipsw9.model(name)`).

Float arrays travel as little-endian float32 in base64 (:func:`b64_float32`), decoded in the
page by ``ipsw9.f32``.
"""

from __future__ import annotations

import base64
import gzip
import html
import json
import re
from collections.abc import Mapping
from typing import Any

import numpy as np

__all__ = [
    "DATA_ID",
    "b64_float32",
    "embedded_data",
    "f32_from_b64",
    "pack_page",
    "page_html",
    "script_json",
    "unpack_page",
]

DATA_ID = "page-data"

# Helpers shared by every page: the Bokeh model lookup and the float32 decoder.
_HELPERS = """
window.ipsw9 = window.ipsw9 || {};
ipsw9.model = function (name) {
  if (!window.Bokeh || !Bokeh.documents) return null;
  for (const doc of Bokeh.documents) {
    const m = doc.get_model_by_name(name);
    if (m) return m;
  }
  return null;
};
ipsw9.f32 = function (b64) {
  const bin = atob(b64);
  const u8 = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
  return new Float32Array(u8.buffer);
};
ipsw9.image = function (like, flat, h, w) {
  // A 2D array for Bokeh's image glyph: same NDArray class as the one Bokeh decoded (``like``),
  // float32 with shape [h, w].
  return new like.constructor(Float32Array.from(flat), [h, w]);
};
ipsw9.data = JSON.parse(document.getElementById('DATA_ID').textContent);
ipsw9.whenReady = function (names, fn) {  // run fn once Bokeh has built the named models
  const tick = function () {
    if (names.every(n => ipsw9.model(n))) fn(); else setTimeout(tick, 50);
  };
  tick();
};
""".replace("DATA_ID", DATA_ID)

_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1.2em; color: #222; max-width: 1500px; }
h1 { font-size: 1.4em; margin: 0 0 .3em 0; }
.controls { margin: .6em 0; display: flex; gap: 1.2em; flex-wrap: wrap; align-items: center; }
.readout { font-family: ui-monospace, monospace; background: #f3f3f3; padding: .1em .4em; }
.plots { display: flex; gap: 1em; flex-wrap: wrap; align-items: flex-start; }
.plot { display: inline-block; }
.note { font-size: .9em; color: #444; max-width: 75em; }
table.info td { padding: 0 .8em 0 0; font-size: .9em; }
"""


def b64_float32(a: np.ndarray) -> str:
    """``a`` as little-endian float32 bytes (C order) in base64."""
    return base64.b64encode(np.ascontiguousarray(a, dtype="<f4").tobytes()).decode("ascii")


def f32_from_b64(s: str) -> np.ndarray:
    """Inverse of :func:`b64_float32` (flat float32 array)."""
    return np.frombuffer(base64.b64decode(s), dtype="<f4")


def script_json(data: Any) -> str:
    """``data`` as JSON safe inside a ``<script>`` element."""
    # "</" would end the <script> element early; JSON allows the escaped solidus.
    return json.dumps(data, separators=(",", ":"), allow_nan=False).replace("</", "<\\/")


def embedded_data(page: str) -> dict[str, Any]:
    """The JSON data block of a page written by :func:`page_html` (for tests and tools); a
    packed page (:func:`pack_page`) is unpacked first."""
    page = unpack_page(page)
    m = re.search(f'<script type="application/json" id="{DATA_ID}">(.*?)</script>', page, re.S)
    if m is None:
        raise ValueError("no embedded data block in this page")
    return json.loads(m.group(1))


def page_html(title: str, body: str, plots: Mapping[str, Any], data: Any,
              script: str) -> str:
    """One self-contained HTML page.

    ``body`` is trusted HTML written by this package in which ``{plot:NAME}`` marks where the
    Bokeh model ``plots[NAME]`` goes; ``data`` is embedded as JSON (``ipsw9.data`` in the page);
    ``script`` is the page's JavaScript, run after the helpers.  Text from data files must be
    escaped by the caller (:func:`html.escape`) before it is put in ``body``.
    """
    from bokeh.embed import components
    from bokeh.resources import Resources

    res = Resources(mode="inline", components=["bokeh"])
    bokeh_script, divs = components(dict(plots))
    for name, div in divs.items():
        body = body.replace("{plot:" + name + "}", div)
    if "{plot:" in body:
        raise ValueError(f"unfilled plot slot in page body: {re.findall(r'{plot:[^}]*}', body)}")
    return (
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n"
        f"{res.render_js()}\n</head>\n<body>\n{body}\n"
        f'<script type="application/json" id="{DATA_ID}">{script_json(data)}</script>\n'
        f"<script>{_HELPERS}\n{script}\n</script>\n{bokeh_script}\n</body>\n</html>\n"
    )


_PACKED_ID = "ipsw9-packed"
_LOADER = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>TITLE</title></head><body>
<p id="ipsw9-unpack">Unpacking the page... (this needs JavaScript and a browser with
DecompressionStream: Chrome/Edge 80+, Firefox 113+, Safari 16.4+)</p>
<script type="application/octet-stream" id="PACKED_ID">DATA</script>
<script>
(async function () {
  const bin = atob(document.getElementById('PACKED_ID').textContent);
  const u8 = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) u8[i] = bin.charCodeAt(i);
  const page = await new Response(
    new Blob([u8]).stream().pipeThrough(new DecompressionStream('gzip'))).text();
  document.open(); document.write(page); document.close();
})();
</script></body></html>
"""


def pack_page(page: str, title: str = "ipsw9") -> str:
    """A self-extracting copy of ``page``: gzip + base64 inside a small loader that inflates it
    in the browser (``DecompressionStream``) and writes it in place of itself.

    The same page at about a third of the size for Bokeh pages (BokehJS compresses 3.6:1).
    Used for pages that travel inside the Snakemake report, which embeds every result as a
    ``data:`` URL: Chromium does not open a ``data:`` URL longer than 2 MiB in a frame.
    """
    data = base64.b64encode(gzip.compress(page.encode("utf-8"), 9, mtime=0)).decode("ascii")
    return (_LOADER.replace("TITLE", html.escape(title)).replace("PACKED_ID", _PACKED_ID)
            .replace("DATA", data))


def unpack_page(page: str) -> str:
    """The page inside a :func:`pack_page` loader (any other page is returned unchanged)."""
    m = re.search(f'<script type="application/octet-stream" id="{_PACKED_ID}">([^<]*)</script>',
                  page)
    if m is None:
        return page
    return gzip.decompress(base64.b64decode(m.group(1))).decode("utf-8")
