"""Make Snakemake's one-file report show large HTML entries (the interactive explorers).

Snakemake's report embeds every result as a ``data:`` URL and shows an HTML result in an
``<iframe src="data:...">``.  Chromium refuses to navigate to a URL longer than 2 MiB, so an
explorer page of a few MiB shows as a blank frame inside ``report.html`` although it opens
fine on its own.  :func:`frames_from_blobs` rewrites the report's viewer so the frame gets a
``blob:`` URL made from the same bytes (no length limit, same content, still one offline file).

The rewrite matches the exact source text of Snakemake's viewer (the ``iframe`` element of the
``html``/``pdf`` case); if a Snakemake release changes it, :class:`ViewerChanged` stops the
report build instead of silently leaving large entries blank.
"""

from __future__ import annotations

#: The iframe of Snakemake's report viewer (snakemake/report/html_reporter, React ``e(...)``).
VIEWER_IFRAME = '"iframe",\n                    { src: this.props.app.state.contentPath,'
PATCHED_IFRAME = ('"iframe",\n                    '
                  "{ src: window.ipsw9BlobUrl(this.props.app.state.contentPath),")

#: Defines ``window.ipsw9BlobUrl(url)``: a ``data:...;base64,`` URL becomes a cached ``blob:``
#: URL of the same bytes and type; any other URL is returned as it is.
BLOB_SCRIPT = """<script>
window.ipsw9BlobUrl = (function () {
  var made = new Map();
  return function (url) {
    if (typeof url !== "string" || url.indexOf("data:") !== 0) { return url; }
    if (made.has(url)) { return made.get(url); }
    var comma = url.indexOf(","), head = url.slice(5, comma);
    if (head.indexOf(";base64") < 0) { return url; }
    var bin = atob(url.slice(comma + 1)), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) { bytes[i] = bin.charCodeAt(i); }
    var blob = URL.createObjectURL(new Blob([bytes], {type: head.split(";")[0]}));
    made.set(url, blob);
    return blob;
  };
})();
</script>
"""


class ViewerChanged(RuntimeError):
    """Snakemake's report viewer no longer has the iframe this module rewrites."""


def frames_from_blobs(page: str) -> str:
    """``page`` (a Snakemake ``report.html``) with its HTML/PDF frames fed ``blob:`` URLs.

    Raises :class:`ViewerChanged` when the viewer's iframe is not found exactly once, or the
    page has no ``</head>`` to hold the helper script.
    """
    if page.count(VIEWER_IFRAME) != 1 or "</head>" not in page:
        raise ViewerChanged(
            "Snakemake's report viewer changed: its iframe for HTML results was not found, so "
            "large HTML entries (the explorers) would stay blank in Chromium; update "
            "ipsw9.report_viewer.VIEWER_IFRAME for this Snakemake version")
    page = page.replace(VIEWER_IFRAME, PATCHED_IFRAME)
    return page.replace("</head>", BLOB_SCRIPT + "</head>", 1)
