"""Collect every rule's benchmark file into results/benchmarks.parquet with a timing figure."""

from __future__ import annotations

import argparse
import logging
import os
from pathlib import Path

import numpy as np

from ipsw9.cli import configure_logging
from ipsw9.io import write_json, write_table
from ipsw9.plotting import plt, save_figure
from ipsw9.timings import BENCHMARK_SCHEMA, collect_benchmarks

log = logging.getLogger("ipsw9.timings")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--bench-dir", required=True, type=Path)
    ap.add_argument("--out", required=True, type=Path)
    ap.add_argument("--wall-json", required=True, type=Path)
    ap.add_argument("--figure", required=True, type=Path)
    args = ap.parse_args(argv)
    configure_logging()
    # Only the jobs of this run (see workflow/rules/runlock.smk, which sets the start time).
    started = os.environ.get("IPSW9_RUN_STARTED")
    table, wall = collect_benchmarks(args.bench_dir, float(started) if started else None)
    # The report job's own timing is not yet written when this runs.
    write_table(table, args.out, BENCHMARK_SCHEMA)
    per_chapter = table.groupby("chapter")["wall_s"].sum().round(3).to_dict()
    write_json({"whole_run_wall_s": round(wall, 3), "sum_of_rule_s": round(float(table["wall_s"].sum()), 3),
                "rules": len(table), "rule_s_by_chapter": per_chapter}, args.wall_json)
    log.info("%d rules, whole run %.1f s wall, %.1f s summed", len(table), wall, table["wall_s"].sum())

    fig, ax = plt.subplots(figsize=(8, max(2.5, 0.22 * len(table))))
    chapters = sorted(table["chapter"].unique())
    colours = dict(zip(chapters, plt.cm.tab10(np.arange(len(chapters)) % 10)))
    y = np.arange(len(table))
    ax.barh(y, table["wall_s"], left=table["start_offset_s"],
            color=[colours[c] for c in table["chapter"]])
    ax.set_yticks(y, [f"{c}: {r}" for c, r in zip(table["chapter"], table["rule"])], fontsize=7)
    ax.invert_yaxis()
    ax.set_xlabel("seconds since the first job started")
    ax.set_title(f"Rule timings (whole run {wall:.0f} s wall on this machine)")
    save_figure(fig, args.figure)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
