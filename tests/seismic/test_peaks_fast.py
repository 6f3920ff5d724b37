"""The compiled Gaussian subtraction equals the numpy path (planted spectra, a crop of F3)."""

from __future__ import annotations

import itertools
import os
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


GRIDS = {  # (ky, kx) voice grids, cycles/sample
    "symmetric": (np.linspace(-0.25, 0.25, 41), np.linspace(0.0, 0.1, 9)),
    "asymmetric": (np.linspace(-0.2, 0.25, 37), np.linspace(0.0, 0.1, 9)),
    "more_kx_than_ky": (np.linspace(-0.25, 0.25, 5), np.linspace(0.0, 0.3, 12)),
}


@needs_numba
@pytest.mark.parametrize("grid", sorted(GRIDS))
def test_a_block_is_picked_as_its_pixels_one_by_one(grid):
    # The kernel picks LANES pixels at a time, one in each SIMD lane: every pixel's result
    # must be what a call with that pixel alone gives, bit for bit, wherever it falls in a
    # pass (first, last, the short last pass; two full passes and a remainder here), whatever
    # its neighbours (planted spectra, a flat one, zeros, NaNs: one where the search for the
    # highest point starts), for every variant.
    from ipsw9.seismic.peaks_fast import LANES

    ky, kx = GRIDS[grid]
    n = 2 * LANES + 45
    spec, _, _ = planted_spectra(n, ky, kx, seed=11)
    spec[LANES - 1] = 1.0  # flat: every voice ties
    spec[LANES] = 0.0  # no energy
    spec[n - 1, 3, 2] = np.nan
    spec[n - 2, 0, 0] = np.nan
    view = np.moveaxis(np.ascontiguousarray(np.moveaxis(spec, 0, 2)), 2, 0)  # as a cube block
    for n_peaks, amp_only, derived in ((4, False, False), (4, False, True), (2, True, True)):
        kw = dict(engine="numba", second_amplitude_only=amp_only, derived_widths=derived)
        block = gaussian_subtraction_fast(view, ky, kx, n_peaks, **kw)
        alone = [gaussian_subtraction_fast(spec[p:p + 1], ky, kx, n_peaks, **kw)
                 for p in range(n)]
        for f in FIELDS:
            np.testing.assert_array_equal(
                getattr(block, f), np.concatenate([getattr(a, f) for a in alone]),
                err_msg=f"{f}, {n_peaks} peaks, second_amplitude_only={amp_only}, "
                        f"derived_widths={derived}")


@needs_numba
@pytest.mark.slow
def test_the_kernel_stays_within_its_buffers(tmp_path):
    # numba does not check indices: a buffer sized by one axis and read along the other writes
    # over the heap unseen.  Compiled with NUMBA_BOUNDSCHECK (a cache of its own), every grid
    # of GRIDS and a 3 x 1 one, every variant, over a full and a short pass.
    import subprocess
    import sys

    code = f"""
import numpy as np
from ipsw9.seismic.peak_methods import planted_spectra
from ipsw9.seismic.peaks_fast import LANES, gaussian_subtraction_fast
grids = {[(g[0].tolist(), g[1].tolist()) for g in GRIDS.values()]!r} + [([-0.2, 0.0, 0.2], [0.1])]
for ky, kx in grids:
    ky, kx = np.array(ky), np.array(kx)
    spec, _, _ = planted_spectra(LANES + 7, ky, kx, seed=1)
    for n, amp_only, derived in ((4, False, False), (4, False, True), (2, True, True)):
        gaussian_subtraction_fast(spec, ky, kx, n, second_amplitude_only=amp_only,
                                  derived_widths=derived)
"""
    env = {**os.environ, "NUMBA_BOUNDSCHECK": "1", "NUMBA_CACHE_DIR": str(tmp_path)}
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-2000:]


@needs_numba
def test_fast_equals_numpy_with_more_kx_than_ky_voices():
    # The kernel's buffers are sized by both axes (the kx factors' exponents share one with
    # the ky factors'): a grid wider in kx than in ky, against the numpy path.
    ky, kx = GRIDS["more_kx_than_ky"]
    spec, _, _ = planted_spectra(500, ky, kx, seed=5)
    ref = gaussian_subtraction(spec, ky, kx, 3)
    fast = gaussian_subtraction_fast(spec, ky, kx, 3, engine="numba")
    assert _agree(ref, fast).mean() >= 0.995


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
    parts = [peaks_from_cube(cube, 4, method="subtraction", memory_mb=64, rows=r)
             for r in row_tiles(cube.shape[2], 3)]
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


# --- derived widths (the layer test's surrogates): 2 exps per grid point instead of 6 ----------

def test_derived_width_plan_finds_the_halves_and_doubles():
    from ipsw9.seismic.peaks_fast import derived_width_plan

    how, src = derived_width_plan((0.5, 0.7, 1.0, 1.4, 2.0, 2.8))
    np.testing.assert_array_equal(how, [1, 1, 0, 0, 2, 2])
    np.testing.assert_array_equal(src, [2, 3, 2, 3, 2, 3])
    # Without the f/2, f, 2f structure every width is evaluated by exp.
    for factors in ((0.5, 1.0, 3.0), (0.6, 1.0, 1.7), (1.0,)):
        how, src = derived_width_plan(factors)
        assert not how.any() and np.array_equal(src, np.arange(len(factors)))
    how, _ = derived_width_plan((0.5, 1.0, 2.0, 3.0))
    np.testing.assert_array_equal(how, [1, 0, 2, 0])


@needs_numba
def test_derived_gaussians_equal_the_direct_exp_to_float32_rounding():
    # The kernel's widths sigma_f = max(f base, f floor) and exponents e = f32(d^2 f32(-1/2
    # sigma^2)): halving/doubling f multiplies e by exactly 4 / 1/4, so exp(e_{f/2}) =
    # exp(e_f)^4 and exp(e_{2f}) = exp(e_f)^(1/4).  From a correctly rounded exp(e_f) (unit
    # roundoff u = 2^-24) the 4th power is within 7u of exp(e_{f/2}) (4u carried, 3 roundings),
    # the 4th root within 2u; floored factors (e <= -27.6) are the floor's constant exactly.
    # All draws go through one call, each in a lane of its own (as the kernel's pixels).
    from ipsw9.seismic.peaks_fast import _derived_lanes

    rng = np.random.default_rng(0)
    k32 = np.linspace(-0.25, 0.25, 41).astype(np.float32)
    floor, lo = 0.0125, np.float32(-27.6)
    tail = np.float32(np.exp(lo))
    u = 2.0**-24
    n = 3000
    k0 = rng.uniform(-0.25, 0.25, n).astype(np.float32)
    base = rng.uniform(0.0, 0.05, n)
    worst = {1: 0.0, 2: 0.0}
    n_live = {1: 0, 2: 0}

    def exponent(f):  # (n,) inv and (41, n) exponents, as the kernel's
        sig = np.maximum(f * base, f * floor)
        inv = (-0.5 / (sig * sig)).astype(np.float32)
        d = k32[:, None] - k0[None, :]
        return inv, d * d * inv[None, :]

    for fm in (1.0, 1.4):
        _, e_m = exponent(fm)
        src = np.where(e_m > lo, np.exp(e_m.astype(float)), tail).astype(np.float32)
        for how, f in ((1, fm / 2), (2, 2 * fm)):
            inv, e = exponent(f)
            np.testing.assert_array_equal(e, 4 * e_m if how == 1 else e_m / 4)
            out = np.empty_like(e)
            _derived_lanes(out, src, k32, k0, False, inv, how, lo, tail, n, np.empty_like(e))
            live = e > lo
            assert (out[~live] == tail).all()
            rel = np.abs(out[live] / np.exp(e[live].astype(float)) - 1)
            worst[how] = max(worst[how], rel.max(initial=0.0))
            n_live[how] += live.sum()
    assert min(n_live.values()) > 10000
    assert worst[1] <= 7 * u and worst[2] <= 2 * u, worst  # both well inside 1e-6


def _expf_against_libm(step: int) -> tuple[int, int]:
    """Every ``step``-th float32 of the kernel's exp domain [-27.6, -0] (by bit pattern, -0
    and the subnormals included, and -27.6 itself) through ``peaks_fast._expf`` and the libm
    ``expf`` numba calls for ``math.exp`` of a float32.  Returns the values tried and those
    that differ (made one at a time: the whole domain is 1.1e9 of them)."""
    import math

    import numba

    from ipsw9.seismic.peaks_fast import _expf

    last = int(np.array([-27.6], np.float32).view(np.uint32)[0] & 0x7FFFFFFF)

    @numba.njit
    def differ(step, last):  # (a loop: libm's expf is a call, one value at a time)
        word = np.empty(1, np.uint32)
        value = word.view(np.float32)
        n = tried = 0
        m = 0
        while m <= last:
            word[0] = np.uint32(0x80000000 | m)
            n += math.exp(value[0]) != _expf(value[0])
            tried += 1
            m = m + step if m + step <= last or m == last else last
        return tried, n

    tried, n = differ(step, last)
    return int(tried), int(n)


def _glibc_expf() -> bool:
    """Whether libm here is glibc's, 2.27 or later (the expf that _expf writes out)."""
    import platform

    name, version = platform.libc_ver()
    return name == "glibc" and tuple(int(p) for p in version.split(".")[:2]) >= (2, 27)


@needs_numba
def test_expf_is_libm_expf_and_correctly_rounded_but_rarely():
    # The kernel's exp is written out (so that it vectorises over the lanes).  On glibc it is
    # libm's expf bit for bit, which keeps the peaks those of the kernel that called libm; on
    # any platform it is within one unit in the last place of an independent reference,
    # float64's exp rounded to float32 (nearly the correctly rounded exp: a double rounding),
    # and rarely off it.
    from ipsw9.seismic.peaks_fast import _expf

    n, differ = _expf_against_libm(step=97)
    assert n > 11_000_000
    if _glibc_expf():
        assert differ == 0
    x = (np.arange(0, 0x41DCCCCD, 4999, dtype=np.uint32) | np.uint32(0x80000000)).view(
        np.float32)
    got = np.array([_expf(v) for v in x], dtype=np.float32)
    ref = np.exp(x.astype(np.float64)).astype(np.float32)
    ulps = np.abs(got.view(np.int32).astype(np.int64) - ref.view(np.int32))
    assert ulps.max() <= 1 and (ulps > 0).mean() < 1e-3


@needs_numba
def test_the_vectorised_exp_lanes_are_libms_exp_lane_by_lane():
    # The kernel runs _expf vectorised over the lanes (_exp_lanes), not the scalar function
    # the tests above call: its factors against a scalar loop of libm's exp with the floor,
    # over full and short passes, with NaN, infinite and zero widths and wavenumbers.
    import math

    import numba

    from ipsw9.seismic.peaks_fast import LANES, _exp_lanes, _expf

    @numba.njit
    def libm_factors(e, lo, tail):
        out = np.empty_like(e)
        for i in range(e.shape[0]):
            for q in range(e.shape[1]):
                out[i, q] = math.exp(e[i, q]) if e[i, q] > lo else tail
        return out

    rng = np.random.default_rng(3)
    k = rng.uniform(-1, 1, 2000).astype(np.float32)
    k[:2] = np.nan, np.inf
    k0 = rng.uniform(-1, 1, LANES).astype(np.float32)
    inv = -rng.uniform(0, 30, LANES).astype(np.float32)
    inv[:3] = np.nan, -np.inf, -0.0
    lo = np.float32(-27.6)
    tail = _expf(lo)
    for nl in (LANES, 77, 1):
        out = np.zeros((k.size, LANES), np.float32)
        expo = np.zeros((k.size, LANES), np.float32)
        _exp_lanes(out, k, k0, False, inv, lo, tail, nl, expo)
        want = libm_factors(expo[:, :nl], lo, tail)
        live = expo[:, :nl] > lo
        if nl == LANES:  # both the exps and the floor are exercised
            assert 0.3 < live.mean() < 0.9
        if _glibc_expf():
            assert out[:, :nl].tobytes() == want.tobytes(), nl
        else:
            np.testing.assert_allclose(out[:, :nl], want, rtol=2**-23)


@needs_numba
@pytest.mark.slow
@pytest.mark.skipif(not _glibc_expf(), reason="libm is not glibc >= 2.27")
def test_expf_is_libm_expf_on_every_float32_of_the_kernels_domain():
    n, differ = _expf_against_libm(step=1)
    assert n == 0x41DCCCCD + 1 and differ == 0


def _surrogate_variant_agrees(exact: PeakSet, fast: PeakSet) -> np.ndarray:
    """Pixels where the surrogate variant's first peak (every field) and second height agree
    with the exact kernel's (to 1e-5 relative)."""
    ok = _agree(PeakSet(*(getattr(exact, f)[:, :1] for f in FIELDS)),
                PeakSet(*(getattr(fast, f)[:, :1] for f in FIELDS)), rtol=1e-5)
    return ok & np.isclose(fast.amplitude[:, 1], exact.amplitude[:, 1], rtol=1e-5, atol=1e-7)


def _same_width_same_second_height(exact: PeakSet, fast: PeakSet) -> None:
    """Where the first pick chose the same width (>= 99.9% of pixels), the second height,
    the highest point left after subtracting it, differs by float32 rounding only."""
    same = fast.sigma[:, 0] == exact.sigma[:, 0]
    assert same.mean() >= 0.999
    a, b = fast.amplitude[same, 1], exact.amplitude[same, 1]
    np.testing.assert_allclose(a, b, rtol=2e-6, atol=1e-6 * exact.amplitude[:, 0].max())


@needs_numba
def test_derived_widths_pick_the_exact_kernels_peaks_on_planted_spectra():
    ky = np.linspace(-0.25, 0.25, 41)
    kx = np.linspace(0.0, 0.1, 9)
    spec, _, _ = planted_spectra(3000, ky, kx, seed=5)
    kw = {"engine": "numba", "second_amplitude_only": True}
    exact = gaussian_subtraction_fast(spec, ky, kx, 2, **kw)
    fast = gaussian_subtraction_fast(spec, ky, kx, 2, derived_widths=True, **kw)
    ok = _surrogate_variant_agrees(exact, fast)
    assert ok.mean() >= 0.999, f"{(~ok).sum()} of {ok.size} planted spectra differ"
    _same_width_same_second_height(exact, fast)
    # The first pick's height and position come before any Gaussian: bit for bit.
    for f in ("amplitude", "ky", "kx"):
        np.testing.assert_array_equal(getattr(fast, f)[:, 0], getattr(exact, f)[:, 0])
    # It is a different computation (float32 rounding differs somewhere), not the same one.
    assert not np.array_equal(fast.energy_fraction[:, 0], exact.energy_fraction[:, 0])
    # Without the structure (no f/2, 2f pairs) the flag changes nothing, bit for bit.
    odd = (0.6, 1.0, 1.7)
    a = gaussian_subtraction_fast(spec, ky, kx, 2, width_factors=odd, **kw)
    b = gaussian_subtraction_fast(spec, ky, kx, 2, width_factors=odd, derived_widths=True, **kw)
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(a, f), getattr(b, f))


def test_derived_widths_numpy_fallback_is_the_numpy_path():
    ky = np.linspace(-0.25, 0.25, 21)
    kx = np.linspace(0.0, 0.1, 5)
    spec, _, _ = planted_spectra(200, ky, kx, seed=6)
    ref = gaussian_subtraction(spec, ky, kx, 2)
    got = gaussian_subtraction_fast(spec, ky, kx, 2, engine="numpy", derived_widths=True)
    for f in FIELDS:
        np.testing.assert_array_equal(getattr(got, f), getattr(ref, f))


@needs_numba
def test_derived_widths_on_f3_crop_and_the_data_tile_follows_the_setting(
        f3_crop_cube, tmp_path, surrogate_peaks):
    from ipsw9.seismic.peaks import PEAKSET_FIELDS, write_peak_tile

    cube = f3_crop_cube
    kw = {"method": "subtraction", "memory_mb": 64, "second_amplitude_only": True}
    exact = peaks_from_cube(cube, 2, **kw)
    fast = surrogate_peaks(cube, 2, **kw)
    ok = _surrogate_variant_agrees(exact, fast)
    assert ok.mean() >= 0.999, f"{(~ok).sum()} of {ok.size} F3 pixels differ"
    _same_width_same_second_height(exact, fast)
    # The data's peaks (the peaks_tile job: write_peak_tile, 4 peaks) follow
    # peaks.derived_widths: without it the exact kernel's, bit for bit; with it (the
    # pipeline's default) the derived widths', bit for bit, which differ in the last bits.
    rows = (0, cube.shape[2])
    direct = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64)
    derived = surrogate_peaks(cube, 4, method="subtraction", memory_mb=64)
    for flag, want in ((False, direct), (True, derived)):
        write_peak_tile(cube, tmp_path / "tile.npy", 4, rows=rows, method="subtraction",
                        memory_mb=1, derived_widths=flag)
        tile = np.load(tmp_path / "tile.npy")
        for k, f in enumerate(PEAKSET_FIELDS):
            np.testing.assert_array_equal(tile[k], getattr(want, f))
    assert not np.array_equal(direct.energy_fraction, derived.energy_fraction)


@needs_numba
def test_derived_widths_keep_the_data_peaks_on_f3_crop(f3_crop_cube, surrogate_peaks):
    """peaks.derived_widths on the data's four peaks: every pick chooses the same width as
    the direct exps, every field agrees to float32 rounding, and a ky that changes at all
    changes only its sign, on the kx = 0 line (a peak and its mirror, equal: a tie)."""
    cube = f3_crop_cube
    direct = peaks_from_cube(cube, 4, method="subtraction", memory_mb=64)
    derived = surrogate_peaks(cube, 4, method="subtraction", memory_mb=64)
    np.testing.assert_allclose(derived.sigma / direct.sigma, 1.0, rtol=1e-5)  # same factor
    assert _agree(direct, derived, rtol=2e-5).all()
    moved = ~np.isclose(derived.ky, direct.ky, rtol=2e-5, atol=1e-7)
    assert moved.any()  # this crop holds such a tie (1 peak of 49,152), so the check bites
    assert (direct.kx[moved] < 1e-12).all()
    np.testing.assert_allclose(derived.ky[moved], -direct.ky[moved], rtol=2e-5)
