"""Rerun cost of the pipeline: after a complete run, how long does a no-op ``snakemake`` take?

Goal (foundation issue): a second ``snakemake --cores 2`` right after a complete run does nothing
and returns in under 5 s. Printed side by side with the bare interpreter + snakemake start-up
(``snakemake --version``), measured in the same run, so the ratio shows what the DAG costs.

    python benchmarks/workflow_rerun.py [--configfile config/test.yaml] [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def timed(cmd: list[str]) -> tuple[float, str]:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, proc.stdout + proc.stderr


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--configfile", default=str(ROOT / "config" / "test.yaml"))
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as wd:
        base = [sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                "--directory", wd, "--configfile", args.configfile, "--cores", "2"]
        full, _ = timed(base)
        noop, startup = [], []
        for _ in range(args.repeats):
            t, out = timed(base)
            assert "Nothing to be done" in out, out[-2000:]
            noop.append(t)
            startup.append(timed([sys.executable, "-m", "snakemake", "--version"])[0])
    n, s = statistics.median(noop), statistics.median(startup)
    print(f"config: {args.configfile}")
    print(f"complete run                 : {full:8.2f} s")
    print(f"no-op rerun (median of {args.repeats})   : {n:8.2f} s   goal < 5 s: {'met' if n < 5 else 'MISSED'}")
    print(f"snakemake --version start-up : {s:8.2f} s")
    print(f"ratio no-op / start-up       : {n / s:8.2f}")
    print(f"ratio no-op / complete run   : {n / full:8.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
