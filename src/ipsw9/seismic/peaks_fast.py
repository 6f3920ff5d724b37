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

``derived_widths`` (the layer test's surrogates, and the data's peaks under the pipeline's
``peaks.derived_widths``, its default): the width factors ``0.5, 1.0, 2.0`` and
``0.7, 1.4, 2.8`` are ``f/2, f, 2f`` exactly in binary, so (``sigma = f max(base, floor)``)
the narrow and wide widths' exponents are exactly 4 and 1/4 times the middle one's: their
Gaussians are the 4th power and the 4th root of its ``exp`` (:func:`derived_width_plan`; each
width's own exponent still decides the floor; a wide factor whose middle one is floored is by
``exp``).  Per pixel of an F3 surrogate that is ~116 ``exp`` calls in place of ~271, the
Gaussians within 7 and 2 units of float32 roundoff of the direct ones; the chosen widths were
the same in every pixel tried and the second heights within 6e-7, so the null is the exact
kernel's (tests/seismic/test_layers.py).  Measured (2-core shared machine,
``time.process_time``, best of 3, one F3 surrogate's band-limited voices, 463 x 951 pixels):
kernel 3.64 us/pixel exact (3.68 before this change), 3.22 with derived widths (-11%, 0.18 s
a surrogate); ``surrogate_attributes`` 2.69 s -> 2.60 s a surrogate.  The data's four peaks
of the whole F3 section (440,313 pixels) with derived widths: 2.9-3.3 -> 2.3-2.4 CPU s for
half the section (-20 to -30%); no chosen width changed, every field within 1.3e-5 relative
of the direct exps' (energy fractions; amplitudes 4.5e-6), and 225 of the 1.76 million peaks,
all on the ``kx = 0`` line, came out as their mirror (the sign of ``ky``, where a peak and its
mirror are equal, is a tie broken by rounding; wavenumber and dip are the same).  Order-free
(split or float32 SIMD) width-fit sums were tried for the surrogates and measured no faster:
they are kept serial, as the data's.

Without numba installed, :func:`gaussian_subtraction_fast` falls back to the numpy path (for
which ``derived_widths`` changes nothing).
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

__all__ = ["HAVE_NUMBA", "derived_width_plan", "gaussian_subtraction_fast"]

_FLOOR32 = np.float32(-27.6)


def _kernel(spec, ky, kx, n_peaks, gamma, factors, how, src, order, floor, mirror_ky,
            amp_only_last, o_ky, o_kx, o_amp, o_sig, o_ef):  # pragma: no cover - compiled, tested via wrapper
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
            # Widths in the order ``order``: those by exp (how = 0) before those derived from
            # them (how = 1: 4th power, 2: 4th root of width src's Gaussians; _derived).
            for t in range(nf):
                f = t
                h = 0
                if how is not None:  # (None: compiled without the derived widths' code)
                    f = order[t]
                    h = how[f]
                sig = max(factors[f] * base, factors[f] * floor)
                inv = f32(-0.5 / (sig * sig))
                if h != 0:
                    s = src[f]
                    _derived(gy[f], gy[s], ky32, k0y32, False, inv, h, lo, tail)
                    if not mirror_ky:
                        _derived(my[f], my[s], ky32, k0y32, True, inv, h, lo, tail)
                    _derived(gx[f], gx[s], kx32, k0x32, False, inv, h, lo, tail)
                    _derived(mx[f], mx[s], kx32, k0x32, True, inv, h, lo, tail)
                else:
                    for i in range(nky):
                        d = ky32[i] - k0y32
                        e = d * d * inv
                        gy[f, i] = math.exp(e) if e > lo else tail
                    if not mirror_ky:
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
                if mirror_ky:
                    for i in range(nky):
                        my[f, i] = gy[f, nky - 1 - i]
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
            if pk == n_peaks - 1:
                break  # no next pick: its residual would never be read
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


def _derived(out, src_row, k, k0, plus, inv, how, lo, tail):  # pragma: no cover - compiled
    """A derived width's Gaussian factor ``out[i] = exp(e_i)``, ``e_i = (k_i -+ k0)^2 inv``
    (``+`` if ``plus``), ``exp(-27.6)`` where ``e_i <= -27.6`` (float32, as the direct one).
    ``how = 1``, half the width of ``src_row``'s (``e_i`` is exactly 4 times its exponent):
    ``src_row[i]^4``; ``how = 2``, twice the width (a quarter of its exponent):
    ``sqrt(sqrt(src_row[i]))`` where ``src_row[i]`` is not floored, else by ``exp``."""
    four = np.float32(4.0)
    if how == 1:
        for i in range(k.size):  # no call in the loop
            d = k[i] + k0 if plus else k[i] - k0
            e = d * d * inv
            b2 = src_row[i] * src_row[i]
            out[i] = b2 * b2 if e > lo else tail
    else:
        for i in range(k.size):  # no call in the loop (measured faster than one loop)
            d = k[i] + k0 if plus else k[i] - k0
            e = d * d * inv
            out[i] = math.sqrt(math.sqrt(src_row[i])) if e * four > lo else tail
        for i in range(k.size):  # where src_row is floored and out is not: by exp
            d = k[i] + k0 if plus else k[i] - k0
            e = d * d * inv
            if e > lo and not e * four > lo:
                out[i] = math.exp(e)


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
    _derived = numba.njit(cache=True, nogil=True, inline="always")(_derived)
    _kernel = numba.njit(cache=True, nogil=True)(_kernel)


def derived_width_plan(width_factors: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    """Which width factors' Gaussians can be derived from another's, exactly in exponent.

    A factor ``f`` whose ``f / 2`` and ``2 f`` are also factors (equal in float64: halving and
    doubling are exact) is evaluated by ``exp``; ``f / 2`` then has exactly 4 times its
    exponent (``sigma = f max(base, floor)`` scales exactly by 2) and is its 4th power, ``2 f``
    a quarter of it, its 4th root.  Every other factor is evaluated by ``exp``.

    Returns
    -------
    how : (nf,) int64, 0 (by ``exp``), 1 (4th power of ``src``), 2 (4th root of ``src``).
    src : (nf,) int64, the factor each is derived from (itself for ``how = 0``).
    """
    fac = [float(f) for f in width_factors]
    how = np.zeros(len(fac), dtype=np.int64)
    src = np.arange(len(fac), dtype=np.int64)
    mids = [i for i, f in enumerate(fac) if f > 0 and f / 2 in fac and 2 * f in fac]
    for m in mids:
        for i, f in enumerate(fac):
            if how[i] == 0 and i not in mids:
                if f == fac[m] / 2:
                    how[i], src[i] = 1, m
                elif f == 2 * fac[m]:
                    how[i], src[i] = 2, m
    return how, src


def gaussian_subtraction_fast(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray,
                              n_peaks: int = 4, *, gamma: float = 1.0,
                              width_factors: Sequence[float] = (0.5, 0.7, 1.0, 1.4, 2.0, 2.8),
                              second_amplitude_only: bool = False,
                              derived_widths: bool = False, engine: str = "auto") -> PeakSet:
    """The chapter's Gaussian subtraction, same algorithm and result as
    :func:`~ipsw9.seismic.peaks.gaussian_subtraction` (to float32 rounding), compiled.

    Parameters
    ----------
    spectra : (npix, nky, nkx) local amplitude spectra, any strides (a transposed view of a
        cube block is read in place, nothing is copied).
    ky, kx : (nky,), (nkx,) voice wavenumbers, cycles/sample.
    second_amplitude_only : with ``n_peaks = 2``-style use: the last pick reports only its
        height (see the module docstring).
    derived_widths : the Gaussians of the widths ``f / 2`` and ``2 f`` as the 4th power and
        4th root of those of ``f`` (:func:`derived_width_plan`; factors without that structure
        by ``exp`` as without it): the same Gaussians to float32 rounding (relative 1e-6,
        ``tests/seismic/test_peaks_fast.py``), not bit for bit, and so the peaks within ~1e-5
        relative (the module docstring's F3 numbers).  The layer test's
        surrogates use it, and the data's peaks under ``peaks.derived_widths`` (the
        pipeline's default); off here, so a call without it is the exact kernel's.  Without
        numba (``engine="numpy"``) it has no effect.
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
    factors = np.asarray(width_factors, dtype=float)
    how = src = order = None
    if derived_widths:
        how, src = derived_width_plan(factors)
        order = np.argsort(how, kind="stable")  # widths by exp before those derived from them
    _kernel(spectra, ky, kx, int(n_peaks), float(gamma), factors, how, src, order, float(floor),
            mirror,
            bool(second_amplitude_only), *out)
    return PeakSet(*out)
