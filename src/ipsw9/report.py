"""Report helpers: per-rule benchmark collection and the chapter overview pages.

``collect_benchmarks`` reads Snakemake's ``benchmark:`` files (one TSV per job, written when the
job ends, with columns ``s``, ``max_rss``, ...) and estimates each job's start as the file's
modification time minus its duration, so the whole run's wall time is the span from the first
start to the last end.
"""

from __future__ import annotations

import html
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.io import Column, TableSchema

BENCHMARK_SCHEMA = TableSchema(
    columns=(
        Column("chapter", "str"),
        Column("rule", "str"),
        Column("wall_s", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("max_rss_mb", "float", nullable=True),
        Column("start_offset_s", "float"),
    ),
    allow_extra=False,
)


def collect_benchmarks(bench_dir: str | os.PathLike[str], since: float | None = None
                       ) -> tuple[pd.DataFrame, float]:
    """Per-rule timings from ``bench_dir/<chapter>/<rule>.tsv`` and the whole run's wall time.

    ``since`` (seconds since the epoch; the run's start, ``$IPSW9_RUN_STARTED``): only files
    written since count, so the table holds the jobs of this run, not those of earlier runs
    (a partial rerun is not reported as the full run, a tile that no longer exists is absent).

    Returns
    -------
    table : one row per benchmark file (``chapter, rule, wall_s, max_rss_mb, start_offset_s``),
        sorted by start; ``start_offset_s`` is seconds after the first job started.
    wall_s : estimated wall time of the run (s): last job end minus first job start.
    """
    rows = []
    for f in sorted(Path(bench_dir).rglob("*.tsv")):
        if since is not None and f.stat().st_mtime < since:
            continue
        t = pd.read_csv(f, sep="\t")
        if t.empty:
            continue
        s = float(t["s"].iloc[-1])
        rss = pd.to_numeric(t.get("max_rss", pd.Series([np.nan])), errors="coerce").iloc[-1]
        rel = f.relative_to(bench_dir)
        chapter = rel.parts[0] if len(rel.parts) > 1 else "pipeline"
        end = f.stat().st_mtime
        rows.append({"chapter": chapter, "rule": f.stem, "wall_s": s,
                     "max_rss_mb": float(rss), "end": end, "start": end - s})
    if not rows:
        return pd.DataFrame(columns=BENCHMARK_SCHEMA.names), 0.0
    df = pd.DataFrame(rows)
    t0 = df["start"].min()
    wall = float(df["end"].max() - t0)
    df["start_offset_s"] = df["start"] - t0
    df = df.sort_values("start_offset_s").drop(columns=["start", "end"]).reset_index(drop=True)
    return df, wall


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


def claims_html(claims: pd.DataFrame) -> str:
    """The chapter's claims ledger (:data:`ipsw9.claims.CLAIMS_SCHEMA`) as an HTML table.

    Every cell is HTML-escaped; numbers are shown to 4 significant figures, missing ones blank.
    """
    cols = ["claim_id", "section", "statement", "evidence", "value", "ci_low", "ci_high",
            "verdict", "robustness", "n_trials", "data"]

    def cell(v: Any) -> str:
        if v is None or (isinstance(v, float) and not np.isfinite(v)) or v is pd.NA:
            return ""
        return html.escape(_fmt(v) if isinstance(v, float) else str(v))

    head = "".join(f"<th>{html.escape(c)}</th>" for c in cols)
    body = "\n".join(
        f'<tr class="verdict-{html.escape(str(r["verdict"]))}">'
        + "".join(f"<td>{cell(r[c])}</td>" for c in cols) + "</tr>"
        for r in claims[cols].to_dict("records")
    )
    return f'<h3>Claims ledger</h3>\n<table class="claims"><tr>{head}</tr>\n{body}\n</table>'


def overview_html(title: str, intro: str, summary: Mapping[str, Any],
                  claims: pd.DataFrame | None = None) -> str:
    """A self-contained HTML page: chapter title, short text, its headline-number table and,
    when given, its claims ledger (:func:`claims_html`)."""
    rows = "\n".join(
        f"<tr><td><code>{html.escape(k)}</code></td><td>{html.escape(_fmt(v))}</td></tr>"
        for k, v in _flatten(summary.get("headline", {}))
    )
    data = summary.get("data", "unknown")
    commit = summary.get("provenance", {}).get("git_commit")
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{html.escape(title)}</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:1em}}table{{border-collapse:collapse}}
td{{border:1px solid #ccc;padding:2px 8px;font-size:90%}}</style></head>
<body><h2>{html.escape(title)}</h2>
<p>{html.escape(intro)}</p>
<p><b>Data:</b> {html.escape(data)}. <b>Code:</b> {html.escape(str(commit))}.</p>
<table><tr><th>headline number</th><th>value</th></tr>
{rows}
</table>
{claims_html(claims) if claims is not None else ""}
</body></html>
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
