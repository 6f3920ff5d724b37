"""CONTRIBUTING rule 12: a job imports only the libraries it uses.  Each script below starts in
a fresh process (``--help``: every module-level import runs, nothing is computed) and must not
load the heavy libraries named beside it; each costs a job ~0.5-0.7 CPU s."""

from __future__ import annotations

import pytest

ESTIMATORS = ("sklearn", "scipy.optimize")

# Jobs that read, gather or write tables and fit nothing (a library a job's function needs
# when it runs, such as scipy.signal for real Poseidon logs in reservoir/prepare.py, is
# imported by that function).
LIGHT_JOBS = {
    "equity/claims.py": ESTIMATORS,
    "seismic/summary.py": ("sklearn", "numba"),
    # The seismic jobs that run no compiled kernel: numba (~0.2 CPU s, ~40 MB) is loaded by
    # the functions that pick peaks or interpolate band-limited voices.
    "seismic/figures.py": ("numba",),
    "seismic/claims.py": ("numba",),
    "seismic/explorer.py": ("numba",),
    "seismic/experiment_figures.py": ("numba",),
    "seismic/layers.py": ("numba",),
    "seismic/denoise_tile.py": ("sklearn", "scipy.stats", "pandas"),
    "seismic/denoise_section.py": ("sklearn", "scipy.stats", "pandas"),
    "reservoir/prepare.py": ("sklearn", "scipy.signal"),
    "reservoir/collect.py": ("sklearn", "scipy.signal", "scipy.stats"),
    "reservoir/summary.py": ("sklearn", "scipy.signal"),
    "reservoir/figures.py": ("sklearn", "scipy.signal", "scipy.stats"),
}


@pytest.mark.parametrize("script", sorted(LIGHT_JOBS))
def test_job_does_not_import_what_it_does_not_use(script, script_imports):
    loaded = script_imports(script, "--help")
    assert "numpy" in loaded  # the probe saw the script's imports
    assert [m for m in LIGHT_JOBS[script] if m in loaded] == []
