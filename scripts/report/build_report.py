"""Build the self-contained HTML report with a nested ``snakemake --report``.

Captions are rendered strictly (any docutils warning fails the build) and safely (no raw HTML,
no file inclusion): see :mod:`ipsw9.strict_report`.

The nested call gets exactly the configuration of the running workflow (passed as JSON) and
the chapters as targets, so it reports the jobs of this run.  The page is then given frames
that show HTML entries of any size (:mod:`ipsw9.report_viewer`).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import yaml

from ipsw9.io import atomic_path
from ipsw9.report_viewer import frames_from_blobs


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--snakefile", required=True)
    ap.add_argument("--config-json", required=True, type=json.loads)
    ap.add_argument("--html", required=True, type=Path)
    ap.add_argument("targets", nargs="*")
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmpdir, atomic_path(args.html) as tmp:
        config_file = Path(tmpdir, "config.yaml")
        config_file.write_text(yaml.safe_dump(args.config_json, sort_keys=True))
        cmd = [sys.executable, "-m", "ipsw9.strict_report", "--snakefile", args.snakefile,
               "--directory", os.getcwd(), "--configfile", str(config_file), "--nolock"]
        # The temporary name keeps the .html suffix, from which snakemake picks the format.
        run = [*cmd, "--report", str(tmp), *args.targets]
        print(" ".join(run), flush=True)
        # Snakemake's report code emits an unawaited-coroutine RuntimeWarning per job; silence it.
        env = {**os.environ, "PYTHONWARNINGS": "ignore::RuntimeWarning"}
        subprocess.run(run, check=True, env=env)
        tmp.write_text(frames_from_blobs(tmp.read_text(encoding="utf-8")), encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
