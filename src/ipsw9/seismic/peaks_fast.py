"""Gaussian subtraction (section 3.4) at the speed of one pass over the cube: a compiled kernel.

:func:`~ipsw9.seismic.peaks.gaussian_subtraction` (the pure-numpy path, kept as the reference)
spends its time on temporaries: every pick builds ``(pixels, voices, widths)`` Gaussians and
models in memory.  Here the same algorithm runs pixel by pixel in a numba kernel whose working
set (one spectrum, its residual and the ``2 x widths`` separable Gaussians) stays in cache, with
the same float32 residual / float64 sums as the numpy path, so the peaks agree to float32
rounding (``tests/seismic/test_peaks_fast.py`` checks them against the numpy path on planted
spectra and on a crop of F3).  Two exact savings:

* Gaussian factors whose exponent is below the floor ``-27.6`` are the floor's constant
  ``exp(-27.6)`` without calling ``exp`` (the numpy path computes and then floors them);
* on a ky grid symmetric about 0 (:func:`~ipsw9.seismic.stransform.voice_grid` makes one) the
  mirror factor ``exp(-(ky + k0y)^2 / 2 s^2)`` is the direct one read backwards.

``second_amplitude_only`` (for the layer test's surrogates, whose attributes use only the first
peak and the second peak's height): the last pick stops at its height, the highest point of the
residual, which is exactly the ``amplitude`` the full pick reports; its position is the grid
point, and ``sigma``/``energy_fraction`` are NaN.

Without numba installed, :func:`gaussian_subtraction_fast` falls back to the numpy path.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from ipsw9.seismic.peaks import PeakSet, _grid_step, gaussian_subtraction

try:  # numba is optional: the numpy path is the reference and the fallback.
    import numba

    HAVE_NUMBA = True
except ImportError:  # pragma: no cover - exercised only where numba is missing
    numba = None
    HAVE_NUMBA = False

__all__ = ["HAVE_NUMBA", "gaussian_subtraction_fast"]

_FLOOR32 = np.float32(-27.6)


def _kernel(spec, ky, kx, n_peaks, gamma, factors, floor, mirror_ky, amp_only_last,
            o_ky, o_kx, o_amp, o_sig, o_ef):  # pragma: no cover - compiled, tested via wrapper
    npix, nky, nkx = spec.shape
    nf = factors.size
    f32 = np.float32
    lo = f32(-27.6)
    tail = math.exp(lo)  # the numpy path's floored value, exp(-27.6) in float32
    ky32 = ky.astype(np.float32)
    kx32 = kx.astype(np.float32)
    # The residual is held transposed, (kx, ky): the loops over ky are then contiguous and
    # independent (SIMD), while each ky row's sum over kx keeps its order.
    r = np.empty((nkx, nky), np.float32)
    gy = np.empty((nf, nky), np.float32)
    my = np.empty((nf, nky), np.float32)
    gx = np.empty((nf, nkx), np.float32)
    mx = np.empty((nf, nkx), np.float32)
    tg = np.empty(nky, np.float32)
    tm = np.empty(nky, np.float32)
    acc = np.empty(nky)
    sse = np.empty(nf)
    gg = np.empty(nf)
    two_pi_gamma = 2.0 * np.pi * gamma
    half = f32(0.5)
    two = f32(2.0)
    zero = f32(0.0)
    cm = np.empty(nky, np.float32)  # each ky row's highest residual (over kx)
    for p in range(npix):
        for j in range(nkx):
            for i in range(nky):
                r[j, i] = f32(spec[p, i, j])
        # Energy and row maxima in one contiguous (SIMD) pass; the sums keep their order.
        for i in range(nky):
            acc[i] = 0.0
            cm[i] = r[0, i]
        for j in range(nkx):
            for i in range(nky):
                v = r[j, i]
                acc[i] += f32(v * v)
                cm[i] = v if v > cm[i] else cm[i]
        total = 0.0
        for i in range(nky):
            total += acc[i]
        rr = total
        if not total > 0:
            total = 1.0
        for pk in range(n_peaks):
            # Highest point, first in (ky, kx) row-major order as numpy's argmax: the first
            # ky row holding the highest row maximum, then the first kx in it that reaches it.
            best = cm[0]
            iy = 0
            for i in range(1, nky):
                if cm[i] > best:
                    best = cm[i]
                    iy = i
            ix = 0
            while ix < nkx - 1 and r[ix, iy] != best:  # (NaN-safe bound)
                ix += 1
            amp = best
            if amp_only_last and pk == n_peaks - 1:
                o_ky[p, pk] = ky[iy]
                o_kx[p, pk] = abs(kx[ix])
                o_amp[p, pk] = amp
                o_sig[p, pk] = np.nan
                o_ef[p, pk] = np.nan
                break
            # Sub-grid position: 3-point parabolas (as peaks._refine / _parabolic, float32).
            oy = 0.0
            if 0 < iy < nky - 1:
                den = r[ix, iy - 1] - two * amp + r[ix, iy + 1]
                if den < 0:
                    off = half * (r[ix, iy - 1] - r[ix, iy + 1]) / den
                    if np.isfinite(off):
                        oy = min(max(float(off), -0.5), 0.5)
            ox = 0.0
            if 0 < ix < nkx - 1:
                den = r[ix - 1, iy] - two * amp + r[ix + 1, iy]
                if den < 0:
                    off = half * (r[ix - 1, iy] - r[ix + 1, iy]) / den
                    if np.isfinite(off):
                        ox = min(max(float(off), -0.5), 0.5)
            k0y = _interp(iy + oy, ky)
            k0x = _interp(ix + ox, kx)
            base = math.hypot(k0y, k0x) / two_pi_gamma
            k0y32 = f32(k0y)
            k0x32 = f32(k0x)
            a64 = float(amp)
            for f in range(nf):
                sig = max(factors[f] * base, factors[f] * floor)
                inv = f32(-0.5 / (sig * sig))
                for i in range(nky):
                    d = ky32[i] - k0y32
                    e = d * d * inv
                    gy[f, i] = math.exp(e) if e > lo else tail
                if mirror_ky:
                    for i in range(nky):
                        my[f, i] = gy[f, nky - 1 - i]
                else:
                    for i in range(nky):
                        d = ky32[i] + k0y32
                        e = d * d * inv
                        my[f, i] = math.exp(e) if e > lo else tail
                for j in range(nkx):
                    d = kx32[j] - k0x32
                    e = d * d * inv
                    gx[f, j] = math.exp(e) if e > lo else tail
                    d = kx32[j] + k0x32
                    e = d * d * inv
                    mx[f, j] = math.exp(e) if e > lo else tail
                # Bilinear forms gy^T R gx + my^T R mx: (R gx)_i for all ky rows at once.
                for i in range(nky):
                    tg[i] = zero
                    tm[i] = zero
                for j in range(nkx):
                    g = gx[f, j]
                    m = mx[f, j]
                    for i in range(nky):
                        tg[i] += r[j, i] * g
                        tm[i] += r[j, i] * m
                rg = 0.0
                syy = 0.0
                smm = 0.0
                sym = 0.0
                for i in range(nky):
                    rg += float(f32(tg[i] * gy[f, i])) + float(f32(tm[i] * my[f, i]))
                    syy += f32(gy[f, i] * gy[f, i])
                    smm += f32(my[f, i] * my[f, i])
                    sym += f32(gy[f, i] * my[f, i])
                sxx = 0.0
                snn = 0.0
                sxn = 0.0
                for j in range(nkx):
                    sxx += f32(gx[f, j] * gx[f, j])
                    snn += f32(mx[f, j] * mx[f, j])
                    sxn += f32(gx[f, j] * mx[f, j])
                gg[f] = syy * sxx + smm * snn + 2 * sym * sxn
                sse[f] = rr - 2 * a64 * rg + a64 * a64 * gg[f]
            b = 0
            for f in range(1, nf):
                if sse[f] < sse[b]:
                    b = f
            o_ky[p, pk] = k0y
            o_kx[p, pk] = abs(k0x)
            o_amp[p, pk] = amp
            o_sig[p, pk] = max(factors[b] * base, factors[b] * floor)
            o_ef[p, pk] = min(max(a64 * a64 * gg[b] / total, 0.0), 1.0)
            # R <- max(R - A m, 0), its energy and row maxima for the next pick, in one pass.
            for i in range(nky):
                acc[i] = 0.0
                cm[i] = zero
            for j in range(nkx):
                g = gx[b, j]
                m = mx[b, j]
                for i in range(nky):
                    v = gy[b, i] * g
                    v = v + my[b, i] * m
                    v = v * amp
                    v = r[j, i] - v
                    v = v if v > zero else zero
                    r[j, i] = v
                    acc[i] += f32(v * v)
                    cm[i] = v if v > cm[i] else cm[i]
            rr = 0.0
            for i in range(nky):
                rr += acc[i]


def _interp(pos, axis):  # pragma: no cover - compiled
    """``np.interp(pos, arange(n), axis)`` for ``pos`` in ``[0, n - 1]``."""
    n = axis.size
    i = math.floor(pos)
    if i >= n - 1:
        return axis[n - 1]
    if i < 0:
        return axis[0]
    t = pos - i
    return axis[i] + t * (axis[i + 1] - axis[i])


if HAVE_NUMBA:
    _interp = numba.njit(cache=True, nogil=True)(_interp)
    _kernel = numba.njit(cache=True, nogil=True)(_kernel)


def gaussian_subtraction_fast(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray,
                              n_peaks: int = 4, *, gamma: float = 1.0,
                              width_factors: Sequence[float] = (0.5, 0.7, 1.0, 1.4, 2.0, 2.8),
                              second_amplitude_only: bool = False, engine: str = "auto"
                              ) -> PeakSet:
    """The chapter's Gaussian subtraction, same algorithm and result as
    :func:`~ipsw9.seismic.peaks.gaussian_subtraction` (to float32 rounding), compiled.

    Parameters
    ----------
    spectra : (npix, nky, nkx) local amplitude spectra, any strides (a transposed view of a
        cube block is read in place, nothing is copied).
    ky, kx : (nky,), (nkx,) voice wavenumbers, cycles/sample.
    second_amplitude_only : with ``n_peaks = 2``-style use: the last pick reports only its
        height (see the module docstring).
    engine : ``"numba"``, ``"numpy"`` (the reference path) or ``"auto"`` (numba if installed).

    Returns
    -------
    :class:`~ipsw9.seismic.peaks.PeakSet` of shape (npix, n_peaks).
    """
    if engine == "auto":
        engine = "numba" if HAVE_NUMBA else "numpy"
    spectra = np.asarray(spectra)
    if spectra.ndim != 3:
        raise ValueError(f"spectra must be (npix, nky, nkx), got {spectra.shape}")
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    if engine == "numpy":
        ps = gaussian_subtraction(spectra, ky, kx, n_peaks, gamma=gamma,
                                  width_factors=width_factors)
        if second_amplitude_only:
            ps.sigma[:, -1] = np.nan
            ps.energy_fraction[:, -1] = np.nan
        return ps
    if engine != "numba":
        raise ValueError(f"engine must be 'auto', 'numba' or 'numpy', got {engine!r}")
    if not HAVE_NUMBA:
        raise RuntimeError("engine='numba' needs numba installed")
    npix = spectra.shape[0]
    out = [np.zeros((npix, n_peaks)) for _ in range(5)]
    floor = min(_grid_step(ky), _grid_step(kx) if kx.size > 1 else _grid_step(ky))
    mirror = bool(np.array_equal(ky.astype(np.float32)[::-1], -ky.astype(np.float32)))
    if spectra.dtype != np.float32:
        spectra = spectra.astype(np.float32)
    _kernel(spectra, ky, kx, int(n_peaks), float(gamma),
            np.asarray(width_factors, dtype=float), float(floor), mirror,
            bool(second_amplitude_only), *out)
    return PeakSet(*out)
