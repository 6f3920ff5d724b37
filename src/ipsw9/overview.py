"""The report's reading pages: each chapter's overview and the claims ledger of all chapters.

A chapter's overview opens with its headline numbers as ``estimate [95 % CI] unit`` beside the
value the proceedings print and the verdict of the claim it bears on (the entries are listed in
``workflow/report/headline.yaml``), then its claims ledger, the inputs it read (file and
SHA-256), and every number of its ``summary.json`` (readable, collapsed), which also downloads
as JSON.  Every value is HTML-escaped.
"""

from __future__ import annotations

import base64
import html
import json
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np
import pandas as pd


def _flatten(d: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, Mapping):
            out += _flatten(v, key + ".")
        else:
            out.append((key, v))
    return out


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:.4g}"
    if isinstance(v, list) and len(v) <= 6 and all(isinstance(x, int | float) for x in v):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    text = str(v)
    return text if len(text) <= 120 else text[:117] + "..."


def _cell(v: Any, digits: int = 4) -> str:
    """One HTML table cell's text, escaped: missing values (None, NA, NaN, inf) blank, floats
    to ``digits`` significant figures, anything else as ``str``."""
    if v is None or v is pd.NA or (isinstance(v, float | np.floating) and not np.isfinite(v)):
        return ""
    if isinstance(v, float | np.floating):
        return html.escape(f"{float(v):.{digits}g}")
    return html.escape(str(v))


def claims_html(claims: pd.DataFrame) -> str:
    """The chapter's claims ledger (:data:`ipsw9.claims.CLAIMS_SCHEMA`) as an HTML table.

    Every cell is HTML-escaped; numbers are shown to 4 significant figures, missing ones blank.
    """
    cols = ["claim_id", "section", "statement", "evidence", "value", "ci_low", "ci_high",
            "verdict", "robustness", "n_trials", "data"]
    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "\n".join(
        f'<tr class="verdict-{html.escape(str(r["verdict"]))}">'
        + "".join(f"<td>{_cell(r[c])}</td>" for c in cols) + "</tr>"
        for r in claims[cols].to_dict("records")
    )
    return f'<h3>Claims ledger</h3>\n<table class="claims"><tr>{head}</tr>\n{body}\n</table>'


#: Keys of a summary node that hold its point estimate and its 95 % interval.
ESTIMATE_KEYS = ("estimate", "value", "mean")
CI_KEYS = (("ci_low", "ci_high"), ("ci95_lower", "ci95_upper"), ("lo", "hi"), ("low", "high"))
#: Suffixes of sibling keys that hold a number's interval (``information_ratio_low``, ...).
CI_SIBLINGS = (("_low", "_high"), ("_ci_low", "_ci_high"), ("_lo", "_hi"))


def _number(v: Any) -> float | None:
    if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
        return None
    return float(v)


def estimate_of(node: Any) -> tuple[float | None, float | None, float | None] | None:
    """``(estimate, ci_low, ci_high)`` of a summary node: a number, or a mapping with one of
    :data:`ESTIMATE_KEYS` and optionally a pair of :data:`CI_KEYS`; None if it is neither."""
    if (x := _number(node)) is not None:
        return x, None, None
    if not isinstance(node, Mapping):
        return None
    est = next((_number(node[k]) for k in ESTIMATE_KEYS if k in node), None)
    for lo, hi in CI_KEYS:
        if lo in node and hi in node:
            return est, _number(node[lo]), _number(node[hi])
    return (est, None, None) if est is not None else None


def resolve(headline: Mapping[str, Any], key: str) -> Any:
    """The node at dotted ``key`` of a summary's headline (KeyError naming the missing part)."""
    node: Any = headline
    for i, part in enumerate(key.split(".")):
        if not isinstance(node, Mapping) or part not in node:
            raise KeyError(f"summary headline has no {'.'.join(key.split('.')[:i + 1])!r}")
        node = node[part]
    return node


def format_estimate(est: float | None, lo: float | None = None, hi: float | None = None,
                    digits: int = 3) -> str:
    """``"0.481 [0.141, 0.822]"``: the estimate and its interval to ``digits`` significant
    figures; an interval without an estimate shows as ``"[lo, hi]"``, nothing as ``""``."""
    def g(x: float | None) -> str:
        if x is None or not np.isfinite(x):
            return "n/a"
        return f"{x:.{digits}g}"

    ci = f"[{g(lo)}, {g(hi)}]" if lo is not None or hi is not None else ""
    if est is None:
        return ci
    return f"{g(est)} {ci}".strip()


def _with_sibling_interval(headline: Mapping[str, Any], key: str,
                           got: tuple[float | None, float | None, float | None]
                           ) -> tuple[float | None, float | None, float | None]:
    """A bare number's interval from its siblings ``<name>_low``/``<name>_high`` (or the other
    :data:`CI_SIBLINGS`), when the summary keeps it that way."""
    if got[1] is not None or got[2] is not None:
        return got
    *parent, name = key.split(".")
    node = resolve(headline, ".".join(parent)) if parent else headline
    for lo, hi in CI_SIBLINGS:
        if f"{name}{lo}" in node and f"{name}{hi}" in node:
            return got[0], _number(node[f"{name}{lo}"]), _number(node[f"{name}{hi}"])
    return got


def headline_table(headline: Mapping[str, Any], entries: Iterable[Mapping[str, Any]],
                   claims: pd.DataFrame | None = None, *, data: str = "synthetic"
                   ) -> pd.DataFrame:
    """One row per entry of ``workflow/report/headline.yaml`` for a chapter.

    Columns ``quantity, estimate, ci_low, ci_high, unit, proceedings, verdict, claim_id``: the
    numbers come from the summary's ``headline`` at the entry's ``key`` (the interval from the
    node's :data:`CI_KEYS` or the number's :data:`CI_SIBLINGS`); the verdict from the claims
    ledger's row ``claim`` (blank when the entry names none).  A key the summary lacks, or a
    claim the ledger lacks, raises (the overview must not silently drop a number), except on
    ``data="real"``, where numbers scored against a planted truth do not exist: their row says
    so.
    """
    verdicts = ({} if claims is None else
                dict(zip(claims["claim_id"].astype(str), claims["verdict"].astype(str))))
    rows = []
    for e in entries:
        try:
            node = resolve(headline, e["key"])
        except KeyError:
            if data != "real":
                raise
            rows.append({"quantity": e["label"], "estimate": None, "ci_low": None,
                         "ci_high": None, "unit": "not computed on these data",
                         "proceedings": e.get("proceedings") or "", "verdict": "",
                         "claim_id": ""})
            continue
        got = estimate_of(node)
        if got is None:
            raise ValueError(f"headline {e['key']!r} is neither a number nor an estimate")
        got = _with_sibling_interval(headline, e["key"], got)
        claim = e.get("claim")
        if claim is not None and claims is not None and str(claim) not in verdicts:
            raise KeyError(f"headline {e['key']!r}: no claim {claim!r} in the claims ledger")
        rows.append({"quantity": e["label"], "estimate": got[0], "ci_low": got[1],
                     "ci_high": got[2], "unit": e.get("unit") or "",
                     "proceedings": e.get("proceedings") or "",
                     "verdict": verdicts.get(str(claim), "") if claim is not None else "",
                     "claim_id": "" if claim is None else str(claim)})
    return pd.DataFrame(rows, columns=["quantity", "estimate", "ci_low", "ci_high", "unit",
                                       "proceedings", "verdict", "claim_id"])


def _headline_html(table: pd.DataFrame) -> str:
    if table.empty:
        return ""
    e = html.escape
    body = "\n".join(
        f'<tr class="verdict-{e(r.verdict)}"><td>{e(r.quantity)}</td>'
        f'<td class="num">{e(format_estimate(r.estimate, r.ci_low, r.ci_high))}</td>'
        f"<td>{e(r.unit)}</td><td>{e(r.proceedings)}</td><td>{e(r.verdict)}</td>"
        f"<td>{e(r.claim_id)}</td></tr>"
        for r in table.astype(object).where(table.notna(), None).itertuples()
    )
    return ("<h3>Headline numbers</h3>\n<table class=\"headline\"><tr><th>quantity</th>"
            "<th>estimate [95 % CI]</th><th>unit</th><th>the proceedings</th><th>verdict</th>"
            f"<th>claim</th></tr>\n{body}\n</table>")


def _summary_rows(headline: Mapping[str, Any], prefix: str = "") -> list[tuple[str, str]]:
    """(readable key, value) of every number of the summary, an estimate with its interval
    in one cell."""
    out: list[tuple[str, str]] = []
    for k, v in headline.items():
        key = f"{prefix}{k}"
        got = estimate_of(v) if isinstance(v, Mapping) else None
        if got is not None and (got[1] is not None or got[0] is not None):
            rest = {kk: vv for kk, vv in v.items()
                    if kk not in ESTIMATE_KEYS and kk not in sum(CI_KEYS, ())}
            out.append((key, format_estimate(*got, digits=4)))
            out += _summary_rows(rest, key + " › ")
        elif isinstance(v, Mapping):
            out += _summary_rows(v, key + " › ")
        else:
            out.append((key, _fmt(v)))
    return out


def _inputs_html(summary: Mapping[str, Any]) -> str:
    inputs = summary.get("provenance", {}).get("inputs") or {}
    if not inputs:
        return "<p><b>Inputs:</b> made by the pipeline's seeded generators.</p>"
    rows = "".join(f"<tr><td><code>{html.escape(str(p))}</code></td>"
                   f"<td><code>{html.escape(str(d)[:16])}…</code></td></tr>"
                   for p, d in inputs.items())
    return f"<h3>Inputs</h3><table><tr><th>file</th><th>SHA-256</th></tr>{rows}</table>"


def overview_html(title: str, intro: str, summary: Mapping[str, Any],
                  claims: pd.DataFrame | None = None,
                  headline: Iterable[Mapping[str, Any]] = ()) -> str:
    """A self-contained HTML page: chapter title and text, the headline table
    (:func:`headline_table` of ``headline``'s entries), the claims ledger
    (:func:`claims_html`), the inputs, and every summary number (collapsed), with the
    summary as a JSON download."""
    numbers = summary.get("headline", {})
    table = headline_table(numbers, headline, claims, data=str(summary.get("data")))
    rows = "\n".join(f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td></tr>"
                      for k, v in _summary_rows(numbers))
    data = summary.get("data", "unknown")
    commit = summary.get("provenance", {}).get("git_commit")
    download = base64.b64encode(json.dumps(summary, indent=2).encode()).decode()
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:72em;margin:1em}}table{{border-collapse:collapse;
margin-bottom:1em}}td,th{{border:1px solid #ccc;padding:2px 8px;font-size:90%;vertical-align:top}}
td.num{{white-space:nowrap;font-variant-numeric:tabular-nums}}
tr.verdict-reproduced td{{background:#eef8ee}}tr.verdict-contradicted td{{background:#fbeaea}}
tr.verdict-explained td,tr.verdict-conditional td{{background:#fdf6e3}}</style></head>
<body><h2>{html.escape(title)}</h2>
<p>{html.escape(intro)}</p>
<p><b>Data:</b> {html.escape(str(data))}. <b>Code:</b> {html.escape(str(commit))}.</p>
{_headline_html(table)}
{claims_html(claims) if claims is not None else ""}
{_inputs_html(summary)}
<details><summary>Every number of summary.json ({len(rows.splitlines())} rows)
</summary><table><tr><th>key</th><th>value</th></tr>
{rows}
</table></details>
<p><a download="summary.json" href="data:application/json;base64,{download}">Download
summary.json</a> (headline numbers, configuration and provenance).</p>
</body></html>
"""


def table_page(table: pd.DataFrame, title: str, note: str = "", digits: int = 4) -> str:
    """A table as a self-contained HTML page for the report (instead of a picture of a table):
    every cell escaped (:func:`_cell`), floats to ``digits`` significant figures, missing
    values blank."""
    e = html.escape
    head = "".join(f"<th>{e(str(c))}</th>" for c in table.columns)
    body = "\n".join("<tr>" + "".join(f"<td>{_cell(v, digits)}</td>" for v in row) + "</tr>"
                     for row in table.itertuples(index=False))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{e(title)}</title>
<style>body{{font-family:sans-serif;margin:1em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;font-size:90%;vertical-align:top}}</style></head>
<body><h3>{e(title)}</h3>{f"<p>{e(note)}</p>" if note else ""}
<table><tr>{head}</tr>
{body}
</table></body></html>
"""


def ledger_html(claims: pd.DataFrame) -> str:
    """The claims of every chapter (``chapter`` + :data:`ipsw9.claims.CLAIMS_SCHEMA` columns)
    as one self-contained page, filterable by chapter, verdict, data kind and free text.

    Values are HTML-escaped; the filter is a few lines of inline JavaScript that hide rows.
    """
    counts = claims.groupby(["chapter", "verdict"]).size().unstack(fill_value=0)
    summary = counts.to_html(border=0, escape=True)

    def options(col: str) -> str:
        vals = sorted(map(str, claims[col].unique()))
        return "".join(f'<option value="{html.escape(v)}">{html.escape(v)}</option>'
                       for v in vals)

    table = claims_html(claims.drop(columns="chapter").assign(
        claim_id=claims["chapter"].astype(str) + "/" + claims["claim_id"].astype(str)))
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>Claims ledger</title>
<style>body{{font-family:sans-serif;margin:1em}}table{{border-collapse:collapse}}
td,th{{border:1px solid #ccc;padding:2px 6px;font-size:85%;vertical-align:top}}</style></head>
<body><h2>Claims ledger: every conclusion of the proceedings and the evidence that tests it</h2>
<p>Verdicts: <b>reproduced</b>, <b>contradicted</b>, <b>explained</b> (a discrepancy whose cause
is shown), <b>conditional</b> (holds only under the stated assumption), <b>open</b>,
<b>not_testable</b> (these data cannot decide it; synthetic data seeded with a chapter's own
numbers never "reproduce" them).</p>
{summary}
<p>Chapter <select id="f-chapter"><option value="">all</option>{options("chapter")}</select>
Verdict <select id="f-verdict"><option value="">all</option>{options("verdict")}</select>
Data <select id="f-data"><option value="">all</option>{options("data")}</select>
Text <input id="f-text" size="20"></p>
{table}
<script>
function applyFilter() {{
  var c = document.getElementById("f-chapter").value,
      v = document.getElementById("f-verdict").value,
      d = document.getElementById("f-data").value,
      t = document.getElementById("f-text").value.toLowerCase();
  var rows = document.querySelectorAll("table.claims tr");
  for (var i = 1; i < rows.length; i++) {{
    var cells = rows[i].cells, id = cells[0].textContent;
    var ok = (!c || id.indexOf(c + "/") === 0) && (!v || cells[7].textContent === v)
             && (!d || cells[10].textContent === d)
             && (!t || rows[i].textContent.toLowerCase().indexOf(t) >= 0);
    rows[i].style.display = ok ? "" : "none";
  }}
}}
["f-chapter", "f-verdict", "f-data"].forEach(function (id) {{
  document.getElementById(id).addEventListener("change", applyFilter); }});
document.getElementById("f-text").addEventListener("input", applyFilter);
</script></body></html>
"""
