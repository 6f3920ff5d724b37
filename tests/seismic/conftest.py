"""Small synthetic inputs of the local-spectrum explorer: a layered section, its S-transform
cube on disk, the peaks picked from it and a two-class pseudosection."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from ipsw9.io import write_table
from ipsw9.seismic.peaks import PEAKS_SCHEMA, PEAKSET_FIELDS, PeakSet, peak_blocks, peaks_from_cube
from ipsw9.seismic.stransform import open_cube, voice_grid, write_cube


@pytest.fixture(scope="session")
def fresh_python():
    """``fresh_python(*argv, numba_cache=None) -> stdout``: ``python *argv`` in a new
    interpreter, as a job runs (the package from ``src/``), numba's cache at ``numba_cache``
    when given (else the package's own).  Its dispatchers' signatures and counters are its
    own, so nothing this process compiled can make an assertion on them pass.  A failure
    fails the test with its stderr."""
    src = Path(__file__).resolve().parents[2] / "src"

    def run(*argv, numba_cache=None) -> str:
        env = {**os.environ, "PYTHONPATH": str(src)}
        if numba_cache is not None:
            env["NUMBA_CACHE_DIR"] = str(numba_cache)
        proc = subprocess.run([sys.executable, *map(str, argv)], capture_output=True,
                              text=True, timeout=300, env=env)
        assert proc.returncode == 0, proc.stderr[-2000:]
        return proc.stdout

    return run


@pytest.fixture(scope="session")
def explorer_dir(tmp_path_factory):
    """A seismic results folder (image.npy, image.json, classes.npy, cube/, peaks.parquet)."""
    d = tmp_path_factory.mktemp("explorer")
    ny, nx = 40, 56
    rng = np.random.default_rng(3)
    y, x = np.mgrid[0:ny, 0:nx]
    img = (np.sin(2 * np.pi * (0.12 * y + 0.02 * x)) * (y < 22)
           + np.sin(2 * np.pi * 0.2 * y) * (y >= 22) + 0.1 * rng.standard_normal((ny, nx)))
    np.save(d / "image.npy", img)
    (d / "image.json").write_text(json.dumps({"sample_interval": 0.004, "sample_unit": "s",
                                              "trace_spacing": 25.0}))
    np.save(d / "classes.npy", ((y >= 22).astype(np.int16) + (x > 40)).astype(np.int16))
    ky, kx = voice_grid((ny, nx), 0.25, 9, 0.1, 4)
    (d / "cube").mkdir()
    write_cube(img, d / "cube" / "cube.npy", ky, kx)
    ps = peaks_from_cube(open_cube(d / "cube" / "cube.json"), 3, method="subtraction",
                         memory_mb=64)
    frame = ps.to_frame(np.repeat(np.arange(ny), nx), np.tile(np.arange(nx), ny))
    write_table(frame, d / "peaks.parquet", PEAKS_SCHEMA)
    return d


@pytest.fixture
def surrogate_peaks():
    """``surrogate_peaks(cube, n_peaks, **kw) -> PeakSet``: the peaks the layer test's
    surrogates pick (:func:`peak_blocks` with ``derived_widths``), blocks stacked."""
    def pick(cube, n_peaks, **kw):
        blocks = [ps for _, ps in peak_blocks(cube, n_peaks, derived_widths=True, **kw)]
        return PeakSet(*[np.concatenate([getattr(ps, f) for ps in blocks])
                         for f in PEAKSET_FIELDS])

    return pick


@pytest.fixture
def layer_test_inputs(tmp_path):
    """``layer_test_inputs(img, ky, kx) -> (attributes, kw)``: the data's peak attributes
    (``attribute_maps`` of 4 peaks picked from its cube, written under ``tmp_path``) and the
    layer-test settings the surrogate-null comparisons share."""
    from ipsw9.seismic.layers import attribute_maps

    def make(img, ky, kx):
        write_cube(img, tmp_path / "c.npy", ky, kx, memory_mb=64)
        attributes = attribute_maps(peaks_from_cube(open_cube(tmp_path / "c.json"), 4,
                                                    method="subtraction", memory_mb=64),
                                    img.shape)
        kw = {"half_window": 4, "lateral": 8, "lags": [1, 2, 4, 8], "alpha": 0.05,
              "correction": "none", "features": "combined", "tolerance": 4.0}
        return attributes, kw

    return make
