"""compile_kernels: every signature the chapter's jobs call, the same report on every run."""

from __future__ import annotations

import pytest

from ipsw9.seismic import peaks_fast
from ipsw9.seismic.kernels import compile_kernels
from ipsw9.seismic.resources import NUMBA_KERNELS

pytestmark = pytest.mark.skipif(not peaks_fast.HAVE_NUMBA, reason="numba not installed")


def test_compiles_the_signatures_the_jobs_call_and_leaves_nothing(tmp_path):
    kernels, timing = compile_kernels(tmp_path)
    assert list(tmp_path.iterdir()) == []  # its tiny section's files are gone
    assert set(kernels["kernels"]) == set(NUMBA_KERNELS) == set(timing["kernels"])
    pick = kernels["kernels"]["peaks_fast._kernel"]
    # the data's peaks (a cube's row block: a strided view, no width plan), the surrogates'
    # derived widths (int64 plans) and the planted spectra (C order, no plan)
    plan = "array(int64, 1d, C), array(int64, 1d, C), array(int64, 1d, C)"
    assert any("float32, 3d, A" in s and "none, none, none" in s for s in pick)
    assert any("float32, 3d, A" in s and plan in s for s in pick)
    assert any("float32, 3d, C" in s and "none, none, none" in s for s in pick)
    assert kernels["kernels"]["sparse._columns_abs"] and kernels["kernels"]["sparse._rows_compiled"]


def _compile_in_fresh_process(cache, workdir) -> tuple[dict, dict]:
    import json
    import os
    import subprocess
    import sys

    code = ("import json, sys\n"
            "from ipsw9.seismic.kernels import compile_kernels\n"
            "print(json.dumps(compile_kernels(sys.argv[1])))\n")
    proc = subprocess.run([sys.executable, "-c", code, str(workdir)], capture_output=True,
                          text=True, timeout=300, env={**os.environ, "NUMBA_CACHE_DIR": str(cache)})
    assert proc.returncode == 0, proc.stderr[-2000:]
    return tuple(json.loads(proc.stdout.splitlines()[-1]))


@pytest.mark.slow
def test_the_same_kernels_json_compiled_and_loaded(tmp_path):
    """On an empty cache every signature is compiled, on the next run every one is loaded and
    none compiled, and kernels.json is the same either way (no callee kernel that shows only
    when compiled): a rerun of kernels_seismic changes no input of the jobs downstream."""
    cold, cold_timing = _compile_in_fresh_process(tmp_path / "cache", tmp_path)
    warm, warm_timing = _compile_in_fresh_process(tmp_path / "cache", tmp_path)
    assert cold == warm
    n = {k: len(v) for k, v in cold["kernels"].items()}
    assert {k: v["compiled"] for k, v in cold_timing["kernels"].items()} == n
    assert {k: v["loaded"] for k, v in warm_timing["kernels"].items()} == n
    assert all(v["compiled"] == 0 for v in warm_timing["kernels"].values())
    # loading costs a fraction of compiling (measured: 0.45 against 13-19 CPU s)
    assert warm_timing["cpu_seconds"] < cold_timing["cpu_seconds"] / 3


def test_compiled_here_lists_what_the_cache_did_not_hold(tmp_path):
    """A fresh process on an empty cache compiles the band-limited voices' column kernel and
    says so; the
    next process on that cache loads it and lists nothing; one that never imported the
    kernels' modules lists nothing and imports no numba."""
    import json
    import os
    import subprocess
    import sys

    probe = ("import json, sys, numpy as np\n"
             "from ipsw9.seismic.resources import compiled_here\n"
             "if sys.argv[1] == 'call':\n"
             "    from ipsw9.seismic.sparse import _columns_abs\n"
             "    out = np.zeros((1, 3), np.float32)\n"
             "    _columns_abs(np.ones((1, 2), np.complex64), np.zeros(3, np.int64),\n"
             "                 np.ones(3, np.int64), np.full(3, 0.5, np.float32), out)\n"
             "    assert np.allclose(out, 1.0), out\n"
             "print(json.dumps([compiled_here(), 'numba' in sys.modules]))\n")

    def run(mode: str) -> list:
        env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
        proc = subprocess.run([sys.executable, "-c", probe, mode], capture_output=True,
                              text=True, timeout=120, env=env)
        assert proc.returncode == 0, proc.stderr[-2000:]
        return json.loads(proc.stdout.splitlines()[-1])

    assert run("call") == [["sparse._columns_abs (array(complex64, 2d, C), array(int64, 1d, C), array(int64, 1d, C), array(float32, 1d, C), array(float32, 2d, C))"], True]
    assert run("call") == [[], True]
    assert run("none") == [[], False]
