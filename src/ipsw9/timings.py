"""Pipeline timings: per-rule benchmark collection.

``collect_benchmarks`` reads Snakemake's ``benchmark:`` files (one TSV per job, written when the
job ends, with columns ``s``, ``max_rss``, ...) and estimates each job's start as the file's
modification time minus its duration, so the whole run's wall time is the span from the first
start to the last end.
"""

from __future__ import annotations

import os
from pathlib import Path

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
