"""Gaussian subtraction (section 3.4) at the speed of one pass over the cube: a compiled kernel.

:func:`~ipsw9.seismic.peaks.gaussian_subtraction` (the pure-numpy path, kept as the reference)
spends its time on temporaries: every pick builds ``(pixels, voices, widths)`` Gaussians and
models in memory.  Here the same algorithm runs in a numba kernel, with the same float32
residual / float64 sums as the numpy path, so the peaks agree to float32 rounding
(``tests/seismic/test_peaks_fast.py`` checks them against the numpy path on planted spectra and
on a crop of F3).  The kernel takes :data:`LANES` (128) pixels at a time, each pixel in a SIMD
lane of every buffer: the loops over lanes are what the compiler vectorises, while each
pixel's arithmetic, and the order of each of its sums, is that of picking it alone, so a block
is picked as its pixels one by one, bit for bit (tested), and the peaks are bit for bit those
of the kernel before it, which took one pixel at a time (checked on the whole F3 section: the
data's four peaks with and without ``derived_widths``, two surrogates' picks, and a ky grid
without the mirror symmetry; 22 arrays, all the same bytes).  Measured side by side
(``time.process_time``, 2-core shared machine, per pixel): the data's four peaks with derived
widths 11.6-12.3 -> 7.1-7.6 us, a surrogate-style pick (2 peaks, the second's height only)
3.1-3.5 -> 2.3-2.5 us, on 32 rows of the F3 cube in one process (9.9-10.6 -> 6.5-7.0 and
2.7-2.9 -> 2.1 us at another moment, with a second copy of the comparison beside it: the
machine's speed moved more than the second process did); the whole section's
four peaks 5.09 -> 3.51 CPU s (one process each, one after the other, the cube's reads
included).  Two exact savings:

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
kernel's (tests/seismic/test_layers.py).  Measured when they came in, with the kernel that
took one pixel at a time (2-core shared machine, ``time.process_time``, best of 3, one F3
surrogate's band-limited voices, 463 x 951 pixels): 3.64 us/pixel exact, 3.22 with derived
widths (-11%, 0.18 s a surrogate); ``surrogate_attributes`` 2.69 s -> 2.60 s a surrogate.  The
data's four peaks of the whole F3 section (440,313 pixels) with derived widths: 2.9-3.3 ->
2.3-2.4 CPU s for half the section (-20 to -30%); no chosen width changed, every field within
1.3e-5 relative of the direct exps' (energy fractions; amplitudes 4.5e-6), and 225 of the 1.76
million peaks,
all on the ``kx = 0`` line, came out as their mirror (the sign of ``ky``, where a peak and its
mirror are equal, is a tie broken by rounding; wavenumber and dip are the same).  Order-free
(split or float32 SIMD) width-fit sums were tried for the surrogates and measured no faster:
each pixel's sums are kept serial, as the data's (the SIMD lanes hold different pixels, never
parts of one pixel's sum).

The Gaussians' ``exp`` is :func:`_expf`, glibc's ``expf`` written out in double precision
(a cubic and two table gathers) so that the compiler vectorises it over the lanes; libm's is a
call, one lane at a time.  On every float32 the kernel passes it (``[-27.6, 0]``, 1.1e9
values) it is libm's ``expf`` bit for bit here (glibc 2.36 on x86-64, which runs its
FMA-compiled ``expf`` on this CPU; the slow test in tests/seismic/test_peaks_fast.py checks
the whole domain against whichever glibc it runs on), so the peaks are those of the kernel
that called libm: the whole-F3 check above was rerun with it, 22 arrays, the same bytes.
Against any libm it is within one unit in the last place of float64's exp rounded to float32
(tested), and it gives the same bits on every platform.  Measured in one process
(``time.process_time``, 2-core shared machine), per pixel of 64 rows of an F3 surrogate's
band-limited voices and 32 rows of the F3 cube, six alternations, medians: a surrogate-style
pick 1.57 -> 1.35 us, the data's four peaks with derived widths 5.0 -> 3.7 us.  Without it
an ablation (``exp(e)`` replaced by ``e``) measured 2.0 -> 1.5 us for the surrogate pick:
libm's calls were a quarter of the pick.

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


# Pixels per pass of the kernel, each in a SIMD lane.  LLVM vectorises the lane loops 16 wide
# (float32, AVX-512) and interleaves them 4 times, 64 pixels an iteration: with fewer lanes the
# vector body never runs and the loops run scalar.  Measured on 32 rows of the F3 cube, one
# process, best of 2 (time.process_time, 2-core machine), per pixel: the data's 4 peaks 7.3-8.2
# us with the kernel before, which took one pixel at a time, 6.1-6.4 with 16 lanes, 5.6-5.7 with
# 64, 4.9-5.4 with 128, 5.2-5.5 with 256, 5.7-6.1 with 512; a surrogate-style pick (2 peaks, the
# second's height only) 2.1-2.3 us before, 1.56-1.58 with 128.  The working set at 128 lanes
# (~0.5 MB: the spectra and residuals, six widths' Gaussians) stays in the core's L2.
LANES = 128


def _kernel(spec, ky, kx, n_peaks, gamma, factors, how, src, order, floor, mirror_ky,
            amp_only_last, o_ky, o_kx, o_amp, o_sig,
            o_ef):  # pragma: no cover - compiled, tested via wrapper
    # LANES pixels at a time, pixel q of the pass in lane q of every buffer (the last axis):
    # the loops over lanes are contiguous and independent, so they run as SIMD, while each
    # pixel's own arithmetic, its sums' order included, is that of picking it alone (the
    # pick of a block is the pick of its pixels one by one, bit for bit:
    # tests/seismic/test_peaks_fast.py).  Per lane: the residual (kx, ky), the Gaussians'
    # separable factors per width, the sums of the width fit.
    npix, nky, nkx = spec.shape
    nf = factors.size
    f32 = np.float32
    lo = f32(-27.6)
    tail = _expf(lo)  # the numpy path's floored value, exp(-27.6) in float32
    ky32 = ky.astype(np.float32)
    kx32 = kx.astype(np.float32)
    nlane = LANES
    r = np.empty((nkx, nky, nlane), np.float32)
    gy = np.empty((nf, nky, nlane), np.float32)
    my = np.empty((nf, nky, nlane), np.float32)
    gx = np.empty((nf, nkx, nlane), np.float32)
    mx = np.empty((nf, nkx, nlane), np.float32)
    gyb = np.empty((nky, nlane), np.float32)  # the chosen width's factors, for the residual
    myb = np.empty((nky, nlane), np.float32)
    gxb = np.empty((nkx, nlane), np.float32)
    mxb = np.empty((nkx, nlane), np.float32)
    tg = np.empty((nky, nlane), np.float32)
    tm = np.empty((nky, nlane), np.float32)
    # exponents before their exp (_exp_lanes, _derived_lanes), of the ky and the kx factors
    expo = np.empty((max(nky, nkx), nlane), np.float32)
    acc = np.empty((nky, nlane))
    cm = np.empty((nky, nlane), np.float32)  # each ky row's highest residual (over kx)
    sse = np.empty((nf, nlane))
    gg = np.empty((nf, nlane))
    total = np.empty(nlane)
    rr = np.empty(nlane)
    amp = np.empty(nlane, np.float32)
    iy = np.empty(nlane, np.int64)
    ix = np.empty(nlane, np.int64)
    best_width = np.empty(nlane, np.int64)
    k0y = np.empty(nlane)
    k0x = np.empty(nlane)
    k0y32 = np.empty(nlane, np.float32)
    k0x32 = np.empty(nlane, np.float32)
    base = np.empty(nlane)
    inv = np.empty(nlane, np.float32)
    rg = np.empty(nlane)
    syy = np.empty(nlane)
    smm = np.empty(nlane)
    sym = np.empty(nlane)
    sxx = np.empty(nlane)
    snn = np.empty(nlane)
    sxn = np.empty(nlane)
    two_pi_gamma = 2.0 * np.pi * gamma
    half = f32(0.5)
    two = f32(2.0)
    zero = f32(0.0)
    for p0 in range(0, npix, nlane):
        nl = min(nlane, npix - p0)
        for j in range(nkx):
            for i in range(nky):
                for q in range(nl):
                    r[j, i, q] = f32(spec[p0 + q, i, j])
        # Energy and row maxima; each lane's sums over kx and then over ky in order.
        for i in range(nky):
            for q in range(nl):
                acc[i, q] = 0.0
                cm[i, q] = r[0, i, q]
        for j in range(nkx):
            for i in range(nky):
                for q in range(nl):
                    v = r[j, i, q]
                    acc[i, q] += f32(v * v)
                    c = cm[i, q]
                    cm[i, q] = v if v > c else c
        for q in range(nl):
            total[q] = 0.0
        for i in range(nky):
            for q in range(nl):
                total[q] += acc[i, q]
        for q in range(nl):
            rr[q] = total[q]
            if not total[q] > 0:
                total[q] = 1.0
        for pk in range(n_peaks):
            # Highest point, first in (ky, kx) row-major order as numpy's argmax: the first
            # ky row holding the highest row maximum, then the first kx in it that reaches it.
            for q in range(nl):
                amp[q] = cm[0, q]
                iy[q] = 0
            for i in range(1, nky):
                for q in range(nl):
                    c = cm[i, q]
                    higher = c > amp[q]
                    amp[q] = c if higher else amp[q]
                    iy[q] = i if higher else iy[q]
            for q in range(nl):
                x = 0
                while x < nkx - 1 and r[x, iy[q], q] != amp[q]:  # (NaN-safe bound)
                    x += 1
                ix[q] = x
            if amp_only_last and pk == n_peaks - 1:
                for q in range(nl):
                    p = p0 + q
                    o_ky[p, pk] = ky[iy[q]]
                    o_kx[p, pk] = abs(kx[ix[q]])
                    o_amp[p, pk] = amp[q]
                    o_sig[p, pk] = np.nan
                    o_ef[p, pk] = np.nan
                break
            # Sub-grid position: 3-point parabolas (as peaks._refine / _parabolic, float32).
            for q in range(nl):
                y = iy[q]
                x = ix[q]
                a = amp[q]
                oy = 0.0
                if 0 < y < nky - 1:
                    den = r[x, y - 1, q] - two * a + r[x, y + 1, q]
                    if den < 0:
                        off = half * (r[x, y - 1, q] - r[x, y + 1, q]) / den
                        if np.isfinite(off):
                            oy = min(max(float(off), -0.5), 0.5)
                ox = 0.0
                if 0 < x < nkx - 1:
                    den = r[x - 1, y, q] - two * a + r[x + 1, y, q]
                    if den < 0:
                        off = half * (r[x - 1, y, q] - r[x + 1, y, q]) / den
                        if np.isfinite(off):
                            ox = min(max(float(off), -0.5), 0.5)
                k0y[q] = _interp(y + oy, ky)
                k0x[q] = _interp(x + ox, kx)
                base[q] = math.hypot(k0y[q], k0x[q]) / two_pi_gamma
                k0y32[q] = f32(k0y[q])
                k0x32[q] = f32(k0x[q])
            # Widths in the order ``order``: those by exp (how = 0) before those derived from
            # them (how = 1: 4th power, 2: 4th root of width src's Gaussians; _derived_lanes).
            for t in range(nf):
                f = t
                h = 0
                if how is not None:  # (None: compiled without the derived widths' code)
                    f = order[t]
                    h = how[f]
                fac = factors[f]
                for q in range(nl):
                    sig = max(fac * base[q], fac * floor)
                    inv[q] = f32(-0.5 / (sig * sig))
                if h != 0:
                    s = src[f]
                    _derived_lanes(gy[f], gy[s], ky32, k0y32, False, inv, h, lo, tail, nl, expo)
                    if not mirror_ky:
                        _derived_lanes(my[f], my[s], ky32, k0y32, True, inv, h, lo, tail, nl,
                                       expo)
                    _derived_lanes(gx[f], gx[s], kx32, k0x32, False, inv, h, lo, tail, nl, expo)
                    _derived_lanes(mx[f], mx[s], kx32, k0x32, True, inv, h, lo, tail, nl, expo)
                else:
                    _exp_lanes(gy[f], ky32, k0y32, False, inv, lo, tail, nl, expo)
                    if not mirror_ky:
                        _exp_lanes(my[f], ky32, k0y32, True, inv, lo, tail, nl, expo)
                    _exp_lanes(gx[f], kx32, k0x32, False, inv, lo, tail, nl, expo)
                    _exp_lanes(mx[f], kx32, k0x32, True, inv, lo, tail, nl, expo)
                if mirror_ky:
                    for i in range(nky):
                        for q in range(nl):
                            my[f, i, q] = gy[f, nky - 1 - i, q]
                # Bilinear forms gy^T R gx + my^T R mx: (R gx)_i for all ky rows at once.
                for i in range(nky):
                    for q in range(nl):
                        tg[i, q] = zero
                        tm[i, q] = zero
                for j in range(nkx):
                    for i in range(nky):
                        for q in range(nl):
                            rv = r[j, i, q]
                            tg[i, q] += rv * gx[f, j, q]
                            tm[i, q] += rv * mx[f, j, q]
                for q in range(nl):
                    rg[q] = 0.0
                    syy[q] = 0.0
                    smm[q] = 0.0
                    sym[q] = 0.0
                    sxx[q] = 0.0
                    snn[q] = 0.0
                    sxn[q] = 0.0
                for i in range(nky):
                    for q in range(nl):
                        g = gy[f, i, q]
                        m = my[f, i, q]
                        rg[q] += float(f32(tg[i, q] * g)) + float(f32(tm[i, q] * m))
                        syy[q] += f32(g * g)
                        smm[q] += f32(m * m)
                        sym[q] += f32(g * m)
                for j in range(nkx):
                    for q in range(nl):
                        g = gx[f, j, q]
                        m = mx[f, j, q]
                        sxx[q] += f32(g * g)
                        snn[q] += f32(m * m)
                        sxn[q] += f32(g * m)
                for q in range(nl):
                    gg[f, q] = syy[q] * sxx[q] + smm[q] * snn[q] + 2 * sym[q] * sxn[q]
                    # ``a`` is float32, as the one-pixel kernel's ``float(amp)`` was (numba
                    # keeps float() of a float32 as float32): a * a is a float32 product,
                    # 2 * a a float64 one.
                    a = amp[q]
                    sse[f, q] = rr[q] - 2 * a * rg[q] + a * a * gg[f, q]
            for q in range(nl):
                b = 0
                for f in range(1, nf):
                    if sse[f, q] < sse[b, q]:
                        b = f
                best_width[q] = b
                p = p0 + q
                a = amp[q]
                o_ky[p, pk] = k0y[q]
                o_kx[p, pk] = abs(k0x[q])
                o_amp[p, pk] = a
                o_sig[p, pk] = max(factors[b] * base[q], factors[b] * floor)
                o_ef[p, pk] = min(max(a * a * gg[b, q] / total[q], 0.0), 1.0)
            if pk == n_peaks - 1:
                break  # no next pick: its residual would never be read
            # R <- max(R - A m, 0), its energy and row maxima for the next pick, in one pass.
            for q in range(nl):
                b = best_width[q]
                for i in range(nky):
                    gyb[i, q] = gy[b, i, q]
                    myb[i, q] = my[b, i, q]
                for j in range(nkx):
                    gxb[j, q] = gx[b, j, q]
                    mxb[j, q] = mx[b, j, q]
            for i in range(nky):
                for q in range(nl):
                    acc[i, q] = 0.0
                    cm[i, q] = zero
            for j in range(nkx):
                for i in range(nky):
                    for q in range(nl):
                        v = gyb[i, q] * gxb[j, q]
                        v = v + myb[i, q] * mxb[j, q]
                        v = v * amp[q]
                        v = r[j, i, q] - v
                        v = v if v > zero else zero
                        r[j, i, q] = v
                        acc[i, q] += f32(v * v)
                        c = cm[i, q]
                        cm[i, q] = v if v > c else c
            for q in range(nl):
                rr[q] = 0.0
            for i in range(nky):
                for q in range(nl):
                    rr[q] += acc[i, q]


def _exponents_lanes(expo, k, k0, plus, inv, nl):  # pragma: no cover - compiled
    """A width's Gaussian exponents, lanes ``0 .. nl - 1``: ``expo[i, q] = (k_i -+ k0_q)^2
    inv_q`` (``+`` if ``plus``), float32.  ``expo`` (>= n, LANES) for the ``n = k.size`` voices
    of ``k``; ``k0``, ``inv`` (LANES,) float32.  One loop without calls (SIMD)."""
    for i in range(k.size):
        for q in range(nl):
            d = k[i] + k0[q] if plus else k[i] - k0[q]
            expo[i, q] = d * d * inv[q]


def _exp_lanes(out, k, k0, plus, inv, lo, tail, nl, expo):  # pragma: no cover - compiled
    """A width's Gaussian factor by exp, lanes ``0 .. nl - 1``: ``out[i, q] = exp(e)`` for the
    exponents ``e`` of :func:`_exponents_lanes` (held in ``expo``), ``exp(-27.6)`` where
    ``e <= -27.6`` (float32).  ``out`` (n, LANES) float32.  ``exp`` is :func:`_expf`, which
    the compiler vectorises across the lanes (libm's ``expf`` is a call it cannot)."""
    _exponents_lanes(expo, k, k0, plus, inv, nl)
    for i in range(k.size):
        for q in range(nl):
            e = expo[i, q]
            live = e > lo
            g = _expf(e if live else lo)  # (clamped: a floored or NaN lane stays in the tables)
            out[i, q] = g if live else tail


def _derived_lanes(out, src_rows, k, k0, plus, inv, how, lo,
                   tail, nl, expo):  # pragma: no cover - compiled
    """A derived width's Gaussian factor, lanes ``0 .. nl - 1``: ``out[i, q] = exp(e)``, as
    :func:`_exp_lanes` (``src_rows`` shaped as ``out``).  ``how = 1``, half the width of
    ``src_rows``' (``e`` is exactly 4 times its exponent): ``src_rows[i, q]^4``; ``how = 2``,
    twice the width (a quarter of its exponent): ``sqrt(sqrt(src_rows[i, q]))`` where
    ``src_rows[i, q]`` is not floored, else by ``exp`` (:func:`_expf`)."""
    four = np.float32(4.0)
    _exponents_lanes(expo, k, k0, plus, inv, nl)
    if how == 1:
        for i in range(k.size):  # no call in the loop
            for q in range(nl):
                b2 = src_rows[i, q] * src_rows[i, q]
                out[i, q] = b2 * b2 if expo[i, q] > lo else tail
    else:
        for i in range(k.size):  # no call in the loop
            for q in range(nl):
                live = expo[i, q] * four > lo
                out[i, q] = math.sqrt(math.sqrt(src_rows[i, q])) if live else tail
        for i in range(k.size):  # where src_rows is floored and out is not: by exp
            for q in range(nl):
                e = expo[i, q]
                if e > lo and not e * four > lo:
                    out[i, q] = _expf(e)


# expf as glibc computes it (since 2.27; the algorithm of Arm's optimized-routines, MIT):
# exp(x) = 2^(k/N) 2^(r/N), N = 32, k = round(x N / ln 2), r the remainder, 2^(r/N) a cubic
# in double precision, the product rounded once to float32.  Written out so that the compiler
# can vectorise it over the kernel's lanes: the two factors of 2^(k/N) are table gathers.
# The tables are computed here from their definition (2^(j/N) rounded to double, 60 digits
# first); the four constants are the algorithm's.  On every float32 of the kernel's domain
# [-27.6, 0] this is bit for bit the libm ``expf`` numba calls on glibc, checked on all 1.1e9
# of them (tests/seismic/test_peaks_fast.py samples them; a slow test takes them all).
_EXP2F_BITS = 5
_EXP2F_N = 1 << _EXP2F_BITS


def _exp2_fraction_table(n: int) -> np.ndarray:
    """``2^(j / n)`` for ``j = 0 .. n - 1``, each rounded to the nearest double."""
    from decimal import Decimal, localcontext

    with localcontext() as ctx:
        ctx.prec = 60
        ln2 = Decimal(2).ln()
        return np.array([float((Decimal(j) / n * ln2).exp()) for j in range(n)])


_EXP2F_FRACTIONS = _exp2_fraction_table(_EXP2F_N)
# 2^floor(k / N) for floor(k / N) in [-64, 0] (x down to -64 ln 2), from index 0
_EXP2F_POWERS = np.array([2.0**e for e in range(-64, 1)])
_EXPF_INV_LN2_N = float.fromhex("0x1.71547652b82fep+0") * _EXP2F_N
_EXPF_SHIFT = float.fromhex("0x1.8p+52")  # adding it rounds to an integer, ties to even
_EXPF_C0 = float.fromhex("0x1.c6af84b912394p-5") / _EXP2F_N / _EXP2F_N / _EXP2F_N
_EXPF_C1 = float.fromhex("0x1.ebfce50fac4f3p-3") / _EXP2F_N / _EXP2F_N
_EXPF_C2 = float.fromhex("0x1.62e42ff0c52d6p-1") / _EXP2F_N


def _expf(x):  # pragma: no cover - compiled, tested against libm
    """``exp(x)`` of a float32 ``x`` in the kernel's ``[-27.6, 0]``, float32: glibc's
    ``expf`` bit for bit there (see above; tested on that domain only).  No branch, no call.
    The tables hold ``x`` down to ``-64 ln 2``; below it, or for NaN, the gathers would read
    out of bounds, so callers clamp first (:func:`_exp_lanes`)."""
    xd = np.float64(x)
    z = _EXPF_INV_LN2_N * xd
    kd = z + _EXPF_SHIFT
    kd = kd - _EXPF_SHIFT  # round(z): the two roundings are the algorithm's, kept apart
    r = z - kd
    k = np.int64(kd)
    # 2^(k/N) = 2^((k mod N)/N) 2^floor(k/N): the second factor a power of two, exact
    s = (_EXP2F_FRACTIONS[k & (_EXP2F_N - 1)]
         * _EXP2F_POWERS[(k >> _EXP2F_BITS) + _EXP2F_POWERS.size - 1])
    c = _EXPF_C0 * r + _EXPF_C1
    r2 = r * r
    y = _EXPF_C2 * r + 1.0
    y = c * r2 + y
    return np.float32(y * s)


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
    _expf = numba.njit(cache=True, nogil=True)(_expf)
    # The helpers are called, not inlined into the kernel by numba: measured as fast, and the
    # kernel's first compile took 13.3 CPU s against 15.2 inlined (a busy machine).
    _exponents_lanes = numba.njit(cache=True, nogil=True)(_exponents_lanes)
    _exp_lanes = numba.njit(cache=True, nogil=True)(_exp_lanes)
    _derived_lanes = numba.njit(cache=True, nogil=True)(_derived_lanes)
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
