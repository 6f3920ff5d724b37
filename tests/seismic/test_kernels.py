"""compile_kernels: every signature the chapter's jobs call, the same report on every run."""

from __future__ import annotations

import json

import pytest

from ipsw9.seismic import peaks_fast
from ipsw9.seismic.resources import NUMBA_KERNELS

pytestmark = pytest.mark.skipif(not peaks_fast.HAVE_NUMBA, reason="numba not installed")


COMPILE = ("import json, sys\n"
           "from ipsw9.seismic.kernels import compile_kernels\n"
           "print(json.dumps(compile_kernels(sys.argv[1], n_ky=int(sys.argv[2]),"
           " n_kx=int(sys.argv[3]))))\n")


def _last_json(stdout: str):
    return json.loads(stdout.splitlines()[-1])


def _compile_in_fresh_process(fresh_python, workdir, *, cache=None, n_ky: int = 41,
                              n_kx: int = 9) -> tuple[dict, dict]:
    return tuple(_last_json(fresh_python("-c", COMPILE, workdir, n_ky, n_kx,
                                         numba_cache=cache)))


PLAN = "array(int64, 1d, C), array(int64, 1d, C), array(int64, 1d, C)"


def test_compiles_the_signatures_the_jobs_call_and_leaves_nothing(fresh_python, tmp_path):
    kernels, timing = _compile_in_fresh_process(fresh_python, tmp_path)
    assert list(tmp_path.iterdir()) == []  # its tiny section's files are gone
    assert set(kernels["kernels"]) == set(NUMBA_KERNELS) == set(timing["kernels"])
    pick = kernels["kernels"]["peaks_fast._kernel"]
    # the data's peaks (a cube's row block: a strided view, no width plan), the surrogates'
    # derived widths (int64 plans) and the planted spectra (C order, no plan)
    assert len(pick) == 3
    assert any("float32, 3d, A" in s and "none, none, none" in s for s in pick)
    assert any("float32, 3d, A" in s and PLAN in s for s in pick)
    assert any("float32, 3d, C" in s and "none, none, none" in s for s in pick)
    assert len(kernels["kernels"]["sparse._columns_abs"]) == 1
    assert len(kernels["kernels"]["sparse._rows_compiled"]) == 1
    assert len(kernels["kernels"]["sparse._voice_spectrum"]) == 1
    assert len(kernels["kernels"]["sparse._voice_samples"]) == 1


def test_every_compiled_kernel_of_the_chapter_is_reported():
    """A numba kernel missing from NUMBA_KERNELS would compile unseen by compiled_here (and
    by the tile jobs' test): every dispatcher at module level in ipsw9.seismic is listed, but
    the five that are compiled into the pick (its callees, loaded with it)."""
    import importlib
    import pkgutil

    import ipsw9.seismic

    found = set()
    for info in pkgutil.iter_modules(ipsw9.seismic.__path__):
        mod = importlib.import_module(f"ipsw9.seismic.{info.name}")
        for attr, value in vars(mod).items():
            if hasattr(value, "stats") and hasattr(value, "py_func"):
                found.add((mod.__name__, attr))
    callees = {("ipsw9.seismic.peaks_fast", name)
               for name in ("_interp", "_expf", "_exponents_lanes", "_exp_lanes",
                            "_derived_lanes")}
    assert found - callees == set(NUMBA_KERNELS.values())
    assert callees <= found


@pytest.mark.slow
def test_the_same_kernels_json_compiled_and_loaded(fresh_python, tmp_path):
    """On an empty cache every signature is compiled, on the next run every one is loaded and
    none compiled, and kernels.json is the same either way (no callee kernel that shows only
    when compiled)."""
    cold, cold_timing = _compile_in_fresh_process(fresh_python, tmp_path, cache=tmp_path / "cache")
    warm, warm_timing = _compile_in_fresh_process(fresh_python, tmp_path, cache=tmp_path / "cache")
    assert cold == warm
    n = {k: len(v) for k, v in cold["kernels"].items()}
    assert {k: v["compiled"] for k, v in cold_timing["kernels"].items()} == n
    assert {k: v["loaded"] for k, v in warm_timing["kernels"].items()} == n
    assert all(v["compiled"] == 0 for v in warm_timing["kernels"].values())
    # loading costs a fraction of compiling (measured: 0.45 against 13-19 CPU s)
    assert warm_timing["cpu_seconds"] < cold_timing["cpu_seconds"] / 3


COLUMNS_PROBE = """\
import json, sys
import numpy as np
from ipsw9.seismic.resources import compiled_here
if sys.argv[1] == "call":
    from ipsw9.seismic.sparse import _columns_abs
    out = np.zeros((1, 3), np.float32)
    _columns_abs(np.ones((1, 2), np.complex64), np.zeros(3, np.int64), np.ones(3, np.int64),
                 np.full(3, 0.5, np.float32), out)
    assert np.allclose(out, 1.0), out
print(json.dumps([compiled_here(), "numba" in sys.modules]))
"""


def test_compiled_here_lists_what_the_cache_did_not_hold(fresh_python, tmp_path):
    """A fresh process on an empty cache compiles the band-limited voices' column kernel and
    says so; the next process on that cache loads it and lists nothing; one that never
    imported the kernels' modules lists nothing and imports no numba."""
    columns = ("sparse._columns_abs (array(complex64, 2d, C), array(int64, 1d, C), "
               "array(int64, 1d, C), array(float32, 1d, C), array(float32, 2d, C))")
    def probe(mode: str) -> list:
        return _last_json(fresh_python("-c", COLUMNS_PROBE, mode, numba_cache=tmp_path))

    assert probe("call") == [[columns], True]
    assert probe("call") == [[], True]
    assert probe("none") == [[], False]


PICK_ONE_KX = """\
import json, sys
import numpy as np
from ipsw9.seismic.peaks import peak_blocks
from ipsw9.seismic.resources import compiled_here
from ipsw9.seismic.stransform import open_cube, write_cube
img = np.cos(np.arange(24.0)[:, None] * 0.8) * np.ones((1, 32))
write_cube(img, sys.argv[1] + "/cube.npy", np.arange(-4, 5), [0], memory_mb=64)
cube = open_cube(sys.argv[1] + "/cube.json")
for derived in (False, True):
    for _ in peak_blocks(cube, 2, method="subtraction", memory_mb=1.0, derived_widths=derived):
        pass
print(json.dumps(compiled_here()))
"""


@pytest.mark.slow
def test_a_one_voice_axis_is_compiled_too(fresh_python, tmp_path):
    """With one kx voice (``transform.n_kx: 1``) the pick's view of a block is Fortran-ordered,
    a signature of its own: compiled with the run's voice counts, the jobs' pick of such a cube
    compiles nothing; the default counts' signatures hold no such layout."""
    default, _ = _compile_in_fresh_process(fresh_python, tmp_path)
    assert not any("3d, F" in s for s in default["kernels"]["peaks_fast._kernel"])
    cache = tmp_path / "cache"
    one_kx, _ = _compile_in_fresh_process(fresh_python, tmp_path, cache=cache, n_kx=1)
    assert sum("float32, 3d, F" in s for s in one_kx["kernels"]["peaks_fast._kernel"]) == 2
    work = tmp_path / "work"
    work.mkdir()
    assert _last_json(fresh_python("-c", PICK_ONE_KX, work, numba_cache=cache)) == []
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    # the same job on an empty cache compiles: the check above is sensitive
    assert _last_json(fresh_python("-c", PICK_ONE_KX, fresh, numba_cache=tmp_path / "empty"))
