"""CONTRIBUTING rule 12: a job imports only the libraries it uses.  Each script below starts in
a fresh process (``--help``: every module-level import runs, nothing is computed) and must not
load the heavy libraries named beside it; each costs a job ~0.5-0.7 CPU s."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ESTIMATORS = ("sklearn", "scipy.optimize")
PROBE = """\
import contextlib, io, json, runpy, sys
sys.argv = [sys.argv[1], "--help"]
with contextlib.redirect_stdout(io.StringIO()):
    try:
        runpy.run_path(sys.argv[0], run_name="__main__")
    except SystemExit as e:
        assert not e.code, e.code
print(json.dumps(sorted(sys.modules)))
"""

# Jobs that read, gather or write tables and fit nothing (a library a job's function needs
# when it runs, such as scipy.signal for real Poseidon logs in reservoir/prepare.py, is
# imported by that function).
LIGHT_JOBS = {
    "equity/claims.py": ESTIMATORS,
    "seismic/summary.py": ("sklearn",),
    "reservoir/prepare.py": ("sklearn", "scipy.signal"),
    "reservoir/collect.py": ("sklearn", "scipy.signal", "scipy.stats"),
    "reservoir/summary.py": ("sklearn", "scipy.signal"),
    "reservoir/figures.py": ("sklearn", "scipy.signal", "scipy.stats"),
}


@pytest.mark.parametrize("script", sorted(LIGHT_JOBS))
def test_job_does_not_import_what_it_does_not_use(script):
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    run = subprocess.run([sys.executable, "-c", PROBE, str(ROOT / "scripts" / script)],
                         capture_output=True, text=True, env=env, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    loaded = set(json.loads(run.stdout.splitlines()[-1]))
    assert "numpy" in loaded  # the probe saw the script's imports
    assert [m for m in LIGHT_JOBS[script] if m in loaded] == []
