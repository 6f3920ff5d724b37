"""The compiled Gaussian subtraction equals the numpy path (planted spectra, a crop of F3)."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

from ipsw9.seismic.peak_methods import planted_spectra
from ipsw9.seismic.peaks import PeakSet, gaussian_subtraction, peaks_from_cube, row_tiles
from ipsw9.seismic.peaks_fast import HAVE_NUMBA, gaussian_subtraction_fast
from ipsw9.seismic.stransform import open_cube, voice_grid, write_cube

needs_numba = pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
F3 = (Path(__file__).resolve().parents[2] / ".." / "shared" / "data" / "seismic"
      / "f3_inline362" / "f3_inline362.npy")
FIELDS = ("ky", "kx", "amplitude", "sigma", "energy_fraction")


def _agree(a: PeakSet, b: PeakSet, rtol: float = 1e-4) -> np.ndarray:
    """Pixels whose peaks agree in every field.  On the kx = 0 line a peak and its mirror are
    the same peak and the sign of ky is a tie broken by rounding: compared sign-free there."""
    def canon(p: PeakSet) -> np.ndarray:
        return np.where(p.kx < 1e-12, np.abs(p.ky), p.ky)

    ok = np.isclose(canon(a), canon(b), rtol=rtol, atol=1e-7).all(1)
    for f in FIELDS[1:]:
        ok &= np.isclose(getattr(a, f), getattr(b, f), rtol=rtol, atol=1e-7, equal_nan=True).all(1)
    return ok


@needs_numba
def test_fast_equals_numpy_on_planted_spectra():
    ky = np.linspace(-0.25, 0.25, 41)
    kx = np.linspace(0.0, 0.1, 9)
    spec, _, _ = planted_spectra(2000, ky, kx, seed=3)
    ref = gaussian_subtraction(spec, ky, kx, 4)
    fast = gaussian_subtraction_fast(spec, ky, kx, 4, engine="numba")
    ok = _agree(ref, fast)
    assert ok.mean() >= 0.999, f"{(~ok).sum()} of {ok.size} planted spectra differ"
    # The dominant peak of every spectrum is the same to float32 rounding.
    np.testing.assert_allclose(fast.amplitude[:, 0], ref.amplitude[:, 0], rtol=1e-6)
    np.testing.assert_allclose(fast.kx[:, 0], ref.kx[:, 0], rtol=1e-5, atol=1e-9)


@needs_numba
def test_fast_non_symmetric_grid_and_strided_input():
    # Asymmetric ky grid (mirror factors computed, not reversed) and a transposed view.
    ky = np.linspace(-0.2, 0.25, 37)
    kx = np.linspace(0.0, 0.12, 7)
    spec, _, _ = planted_spectra(300, ky, kx, seed=8)
    view = np.moveaxis(np.ascontiguousarray(np.moveaxis(spec, 0, 2)), 2, 0)
    assert not view.flags.c_contiguous
    ref = gaussian_subtraction(spec, ky, kx, 3)
    fast = gaussian_subtraction_fast(view, ky, kx, 3, engine="numba")
    assert _agree(ref, fast).mean() >= 0.995


@needs_numba
def test_second_amplitude_only_is_exact_for_the_heights():
    ky = np.linspace(-0.25, 0.25, 41)
    kx = np.linspace(0.0, 0.1, 9)
    spec, _, _ = planted_spectra(500, ky, kx, seed=4)
    full = gaussian_subtraction_fast(spec, ky, kx, 2, engine="numba")
    short = gaussian_subtraction_fast(spec, ky, kx, 2, engine="numba", second_amplitude_only=True)
    np.testing.assert_array_equal(short.amplitude, full.amplitude)
    np.testing.assert_array_equal(short.ky[:, 0], full.ky[:, 0])
    np.testing.assert_array_equal(short.sigma[:, 0], full.sigma[:, 0])
    assert np.isnan(short.sigma[:, 1]).all()


def test_row_tiles_cover_the_image_once():
    for ny, n in ((463, 4), (5, 8), (1, 1)):
        t = row_tiles(ny, n)
        assert len(t) == n and t[0][0] == 0 and t[-1][1] == ny
        assert all(a[1] == b[0] for a, b in itertools.pairwise(t))


@pytest.fixture(scope="module")
def f3_crop_cube(tmp_path_factory):
    if not F3.exists():
        pytest.skip(f"shared seismic data absent ({F3})")
    img = np.load(F3)[150:246, 300:428].astype(float)
    ky, kx = voice_grid(img.shape, 0.25, 41, 0.1, 9)
    path = tmp_path_factory.mktemp("f3") / "cube.npy"
    write_cube(img, path, ky, kx, memory_mb=128)
    return open_cube(path.with_suffix(".json"))


@needs_numba
def test_fast_equals_numpy_on_f3_crop_and_tiles_concatenate(f3_crop_cube):
    cube = f3_crop_cube
    ref = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, engine="numpy")
    fast = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, rows_per_block=7)
    ok = _agree(ref, fast)
    assert ok.mean() >= 0.999, f"{(~ok).sum()} of {ok.size} F3 pixels differ"
    # Row tiles (the scatter jobs) put back together give the whole picture, pixel for pixel.
    parts = [peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, rows=r) for r in row_tiles(cube.shape[2], 3)]
    for f in FIELDS:
        np.testing.assert_array_equal(np.concatenate([getattr(p, f) for p in parts]),
                                      getattr(fast, f))


def test_peak_tile_written_block_by_block_is_the_stacked_array(f3_crop_cube, tmp_path):
    from ipsw9.seismic.peaks import PEAKSET_FIELDS, write_peak_tile

    cube = f3_crop_cube
    rows = row_tiles(cube.shape[2], 3)[1]
    # A small budget: several blocks per tile, each written where its pixels go.
    npix = write_peak_tile(cube, tmp_path / "tile.npy", 4, rows=rows, method="subtraction",
                           memory_mb=0.5)
    ps = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, rows=rows)
    np.save(tmp_path / "ref.npy", np.stack([getattr(ps, f) for f in PEAKSET_FIELDS]))
    assert npix == (rows[1] - rows[0]) * cube.shape[3]
    assert (tmp_path / "tile.npy").read_bytes() == (tmp_path / "ref.npy").read_bytes()
