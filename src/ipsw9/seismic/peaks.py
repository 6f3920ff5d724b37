"""Peaks of local spectra (section 3.4): Gaussian subtraction and the methods it was tested against.

A local spectrum here is the S-transform amplitude ``|S[ky, kx; y, x]|`` of one pixel on the voice
grid (half plane ``kx >= 0``), an array ``(nky, nkx)``; many pixels are ``(npix, nky, nkx)``.
Wavenumbers are in cycles/sample.

The transform's own peak shape: for a plane wave ``a cos(2 pi k0.x + phi)`` the local amplitude at
voice ``k`` is ``(a/2) exp(-2 pi^2 gamma^2 |k - k0|^2 / |k|^2)`` (plus its mirror at ``-k0``), a
Gaussian of standard deviation ``|k0| / (2 pi gamma)`` near ``k0``.  Gaussian subtraction uses that
width times an optimised factor.

Methods (all vectorised over pixels except the least-squares fit, which is inherently per pixel):

* :func:`gaussian_subtraction` - the chapter's method (highest point, fit a Gaussian of
  optimised width around it, subtract, repeat; symmetric pairs through the mirror term).
* :func:`pick_gaus1` - the appendix's MATLAB ``pick``/``gaus1``: multiplicative removal
  ``P <- P - gaus1 * P`` at the peak and at its mirror, fixed ``sig``.
* :func:`slices_1d`, :func:`derivative_2d`, :func:`lsq_gaussians`, :func:`kmeans_peaks` - the four
  methods section 3.4 reports as failed, each implemented as well as we could.
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ipsw9.io import Column, TableSchema


# scipy.optimize and statsmodels are imported when first used: the peak-picking jobs need
# neither, and importing them cost each job ~0.5 s and ~40 MB of its memory budget.
def least_squares(*args, **kwargs):
    """``scipy.optimize.least_squares``, imported on first use."""
    from scipy.optimize import least_squares as fn

    return fn(*args, **kwargs)


def proportion_confint(*args, **kwargs):
    """``statsmodels.stats.proportion.proportion_confint``, imported on first use."""
    from statsmodels.stats.proportion import proportion_confint as fn

    return fn(*args, **kwargs)

__all__ = [
    "PEAKSET_FIELDS",
    "PEAKS_SCHEMA",
    "PEAK_METHODS_SCHEMA",
    "PEAK_TIMING_SCHEMA",
    "PeakSet",
    "compare_methods",
    "derivative_2d",
    "dip_degrees",
    "gaussian_subtraction",
    "kmeans_peaks",
    "lsq_gaussians",
    "peaks_from_cube",
    "peakset_from_frame",
    "pick_gaus1",
    "plane_wave_local_spectrum",
    "planted_spectra",
    "row_tiles",
    "score_peaks",
    "slices_1d",
]

PEAKS_SCHEMA = TableSchema(
    columns=(
        Column("y", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("x", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("rank", "int", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("ky", "float"),
        Column("kx", "float", check=lambda v: v >= -1e-12, check_doc=">= 0 (half plane)"),
        Column("wavenumber", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("dip_deg", "float", check=lambda v: np.abs(v) <= 90, check_doc="in [-90, 90]"),
        Column("amplitude", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("sigma", "float", check=lambda v: v >= 0, check_doc=">= 0"),
        Column("energy_fraction", "float", check=lambda v: (v >= 0) & (v <= 1),
               check_doc="in [0, 1]"),
    ),
    allow_extra=False,
    unique=("y", "x", "rank"),
)

PEAK_METHODS_SCHEMA = TableSchema(
    columns=(
        Column("method", "str"),
        Column("n_spectra", "int"),
        Column("dominant_found", "float"),
        Column("dominant_found_ci_low", "float"),
        Column("dominant_found_ci_high", "float"),
        Column("dominant_position_error", "float"),
        Column("dominant_amplitude_rel_error", "float"),
        Column("secondary_recall", "float"),
        Column("secondary_recall_ci_low", "float"),
        Column("secondary_recall_ci_high", "float"),
        Column("secondary_position_error", "float", nullable=True),
        Column("secondary_amplitude_rel_error", "float", nullable=True),
        Column("third_recall", "float"),
        Column("false_peaks_per_spectrum", "float"),
    ),
    allow_extra=False,
    unique=("method",),
)

#: The wall-clock cost of each method, kept apart from :data:`PEAK_METHODS_SCHEMA` (whose table
#: is then byte-identical between runs): ``compare_methods`` returns both sets of columns.
PEAK_TIMING_SCHEMA = TableSchema(
    columns=(
        Column("method", "str"),
        Column("us_per_pixel", "float", check=lambda v: v >= 0, check_doc=">= 0"),
    ),
    allow_extra=False,
    unique=("method",),
)


PEAKSET_FIELDS = ("ky", "kx", "amplitude", "sigma", "energy_fraction")


@dataclass
class PeakSet:
    """Peaks of ``npix`` local spectra, ``n`` per pixel, ranked by pick order.

    ky, kx : (npix, n) cycles/sample (kx >= 0); amplitude : (npix, n) in spectrum units;
    sigma : (npix, n) fitted Gaussian standard deviation, cycles/sample;
    energy_fraction : (npix, n) share of the pixel's spectral energy (sum of squares) the
    fitted peak explains.
    """

    ky: np.ndarray
    kx: np.ndarray
    amplitude: np.ndarray
    sigma: np.ndarray
    energy_fraction: np.ndarray

    @property
    def wavenumber(self) -> np.ndarray:
        return np.hypot(self.ky, self.kx)

    @property
    def dip_deg(self) -> np.ndarray:
        return dip_degrees(self.ky, self.kx)

    def to_frame(self, y: np.ndarray, x: np.ndarray) -> pd.DataFrame:
        """Long table (one row per pixel and peak) in the ``PEAKS_SCHEMA`` layout."""
        npix, n = self.ky.shape
        return pd.DataFrame({
            "y": np.repeat(np.asarray(y, dtype=np.int64), n),
            "x": np.repeat(np.asarray(x, dtype=np.int64), n),
            "rank": np.tile(np.arange(n, dtype=np.int64), npix),
            "ky": self.ky.ravel(), "kx": self.kx.ravel(),
            "wavenumber": self.wavenumber.ravel(), "dip_deg": self.dip_deg.ravel(),
            "amplitude": self.amplitude.ravel(), "sigma": self.sigma.ravel(),
            "energy_fraction": self.energy_fraction.ravel(),
        })


def dip_degrees(ky: np.ndarray, kx: np.ndarray) -> np.ndarray:
    """Dip of the wavefronts of wavevector ``(ky, kx)`` in image (sample/trace) units, degrees.

    Phase is constant on ``ky y + kx x = c``, i.e. slope ``dy/dx = -kx/ky`` (y down): positive
    dip = reflector deepening to the right; in ``[-90, 90]``, ``+-90`` for ``ky = 0``.
    """
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.degrees(np.arctan(-kx / ky))
    return np.where(ky == 0, np.where(kx == 0, 0.0, -90.0), d)


def _parabolic(left: np.ndarray, mid: np.ndarray, right: np.ndarray) -> np.ndarray:
    """Offset in grid steps (|.| <= 0.5) of the vertex of the parabola through three samples."""
    den = left - 2 * mid + right
    with np.errstate(divide="ignore", invalid="ignore"):
        off = 0.5 * (left - right) / den
    return np.where((den < 0) & np.isfinite(off), np.clip(off, -0.5, 0.5), 0.0)


def _refine(r: np.ndarray, iy: np.ndarray, ix: np.ndarray, ky: np.ndarray, kx: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray]:
    """Sub-grid peak location by 3-point parabolas along each axis (edges: grid point)."""
    n = np.arange(r.shape[0])
    nky, nkx = r.shape[1:]
    iy0, iy1 = np.clip(iy - 1, 0, nky - 1), np.clip(iy + 1, 0, nky - 1)
    ix0, ix1 = np.clip(ix - 1, 0, nkx - 1), np.clip(ix + 1, 0, nkx - 1)
    mid = r[n, iy, ix]
    oy = _parabolic(r[n, iy0, ix], mid, r[n, iy1, ix])
    ox = _parabolic(r[n, iy, ix0], mid, r[n, iy, ix1])
    oy = np.where((iy == 0) | (iy == nky - 1), 0.0, oy)
    ox = np.where((ix == 0) | (ix == nkx - 1), 0.0, ox)
    # Grid may be non-uniform: interpolate along the axis coordinates.
    ky_ref = np.interp(iy + oy, np.arange(nky), ky)
    kx_ref = np.interp(ix + ox, np.arange(nkx), kx)
    return ky_ref, kx_ref


def _gauss_axes(k0y: np.ndarray, k0x: np.ndarray, sig: np.ndarray, ky: np.ndarray,
                kx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Separable factors of ``g(k - k0) `` and its mirror ``g(k + k0)``: (npix, nky) / (npix, nkx)."""
    s2 = 2 * sig[:, None] ** 2
    gy = np.exp(-((ky[None, :] - k0y[:, None]) ** 2) / s2)
    gx = np.exp(-((kx[None, :] - k0x[:, None]) ** 2) / s2)
    my = np.exp(-((ky[None, :] + k0y[:, None]) ** 2) / s2)
    mx = np.exp(-((kx[None, :] + k0x[:, None]) ** 2) / s2)
    return gy, gx, my, mx


_EXP_FLOOR = np.float32(-27.6)


def _grid_step(k: np.ndarray) -> float:
    d = np.diff(np.unique(k))
    return float(d.min()) if d.size else 1.0


def gaussian_subtraction(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4,
                         *, gamma: float = 1.0,
                         width_factors: Sequence[float] = (0.5, 0.7, 1.0, 1.4, 2.0, 2.8),
                         chunk: int = 4096, trace: list[np.ndarray] | None = None) -> PeakSet:
    """The chapter's peak picking (section 3.4, Figure 3.3), vectorised over all pixels.

    Repeat ``n_peaks`` times on the residual ``R`` (initially the spectrum):
    1. the highest point, refined to sub-grid position ``k0`` by parabolas, height ``A``;
    2. the width ``sigma = f |k0| / (2 pi gamma)`` (the transform's resolution at ``k0``, floored
       at one grid step) with ``f`` from ``width_factors`` minimising
       ``sum (R - A m)^2``, ``m = g(k - k0) + g(k + k0)`` (the symmetric pair, so a peak near
       ``kx = 0`` is removed with its mirror); separable Gaussians make every sum a bilinear form;
    3. ``R <- max(R - A m, 0)``.

    Parameters
    ----------
    spectra : (npix, nky, nkx) local amplitude spectra.
    ky, kx : (nky,), (nkx,) voice wavenumbers, cycles/sample.

    trace : if a list, the residual of the first chunk is appended before each pick and at the
        end (``n_peaks + 1`` arrays, for Figure 3.3).

    Returns
    -------
    :class:`PeakSet` of shape (npix, n_peaks).
    """
    spectra = np.asarray(spectra)
    if spectra.ndim != 3:
        raise ValueError(f"spectra must be (npix, nky, nkx), got {spectra.shape}")
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    npix = spectra.shape[0]
    out = {k: np.zeros((npix, n_peaks)) for k in ("ky", "kx", "amplitude", "sigma", "ef")}
    floor = min(_grid_step(ky), _grid_step(kx) if kx.size > 1 else _grid_step(ky))
    ky32, kx32 = ky.astype(np.float32), kx.astype(np.float32)
    factors = np.asarray(width_factors, dtype=float)
    for c0 in range(0, npix, chunk):
        # float32 work arrays (the cube's precision): half the memory traffic of float64.
        r = np.array(spectra[c0: c0 + chunk], dtype=np.float32)
        c = r.shape[0]
        total = np.square(r).sum((1, 2), dtype=np.float64)
        total = np.where(total > 0, total, 1.0)
        rows = np.arange(c)
        for j in range(n_peaks):
            if trace is not None and c0 == 0:
                trace.append(r.copy())
            flat = r.reshape(c, -1).argmax(axis=1)
            iy, ix = np.unravel_index(flat, r.shape[1:])
            amp = r[rows, iy, ix]
            k0y, k0x = _refine(r, iy, ix, ky, kx)
            base = np.hypot(k0y, k0x) / (2 * np.pi * gamma)
            rr = np.square(r).sum((1, 2), dtype=np.float64)
            # All candidate widths at once: sig (c, nf); separable Gaussians (c, nf, nky|nkx),
            # in float32 like the spectra (only the small (c, nf) sums go to float64).
            sig = np.maximum(factors[None, :] * base[:, None], factors[None, :] * floor)
            inv = (-0.5 / sig**2).astype(np.float32)[:, None, :]
            k0y32, k0x32 = k0y.astype(np.float32), k0x.astype(np.float32)
            # Layout (c, nk, nf) so the batched matmuls below see contiguous operands.
            # Exponents floored at -27.6 (1e-12): far tails would otherwise be subnormal
            # float32 numbers, on which every later multiply runs ~10x slower.
            gy, gx, my, mx = (
                np.exp(np.maximum(np.square(k[None, :, None] + sgn * k0[:, None, None]) * inv,
                                  _EXP_FLOOR))
                for k, k0, sgn in ((ky32, k0y32, -1), (kx32, k0x32, -1), (ky32, k0y32, 1),
                                   (kx32, k0x32, 1)))
            # Bilinear forms gy^T R gx for every pixel and width: one batched matmul each.
            rg = ((np.matmul(r, gx) * gy).sum(1, dtype=np.float64)
                  + (np.matmul(r, mx) * my).sum(1, dtype=np.float64))

            def s2(u: np.ndarray, v: np.ndarray) -> np.ndarray:
                return (u * v).sum(1, dtype=np.float64)

            gg = s2(gy, gy) * s2(gx, gx) + s2(my, my) * s2(mx, mx) + 2 * s2(gy, my) * s2(gx, mx)
            a64 = amp.astype(np.float64)[:, None]
            sse = rr[:, None] - 2 * a64 * rg + a64**2 * gg
            best = np.argmin(sse, axis=1)
            best_sig = sig[rows, best]
            gyb, gxb, myb, mxb = (g[rows, :, best] for g in (gy, gx, my, mx))
            model = np.multiply(gyb[:, :, None], gxb[:, None, :])
            model += myb[:, :, None] * mxb[:, None, :]
            model *= amp[:, None, None]
            sl = slice(c0, c0 + c)
            out["ky"][sl, j], out["kx"][sl, j] = k0y, np.abs(k0x)
            out["amplitude"][sl, j], out["sigma"][sl, j] = amp, best_sig
            # ||A m||^2 = A^2 gg at the chosen width: no pass over the model needed.
            out["ef"][sl, j] = np.clip(a64[:, 0] ** 2 * gg[rows, best] / total, 0, 1)
            np.subtract(r, model, out=r)
            np.maximum(r, 0, out=r)
        if trace is not None and c0 == 0:
            trace.append(r.copy())
    return PeakSet(out["ky"], out["kx"], out["amplitude"], out["sigma"], out["ef"])


def gaus1(k0y: np.ndarray, k0x: np.ndarray, ky: np.ndarray, kx: np.ndarray, sig: float
          ) -> np.ndarray:
    """The appendix's ``gaus1``: ``exp(-2 pi^2 |k - k0|^2 / (|k|^2 + 1e-8) / sig^2)``.

    The width scales with the evaluation point's ``|k|`` (the S-transform's resolution), as in
    the MATLAB (there with ``f/M, k/N`` as the normalised coordinates, here cycles/sample).
    Shapes: ``k0y, k0x`` (npix,), result (npix, nky, nkx).
    """
    d2 = ((ky[None, :, None] - k0y[:, None, None]) ** 2
          + (kx[None, None, :] - k0x[:, None, None]) ** 2)
    k2 = ky[:, None] ** 2 + kx[None, :] ** 2
    return np.exp(-2 * np.pi**2 * d2 / (k2[None] + 1e-8) / sig**2)


def pick_gaus1(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4,
               *, sig: float = 1.5, chunk: int = 4096) -> PeakSet:
    """The appendix's ``pick``: multiplicative removal of each peak and its mirror.

    For each of ``n_peaks`` picks: ``(f0, k0) = argmax P``; ``P <- P - gaus1(k0) * P``;
    ``P <- P - gaus1(-k0) * P`` (the MATLAB's ``sub_pmat``/``sub_pmat1``), vectorised over pixels.
    ``sigma`` is reported as the effective width at the peak, ``sig |k0| / (2 pi)``; the
    energy fraction as the share of energy removed by the pick.
    """
    spectra = np.asarray(spectra)
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    npix = spectra.shape[0]
    out = {k: np.zeros((npix, n_peaks)) for k in ("ky", "kx", "amplitude", "sigma", "ef")}
    for c0 in range(0, npix, chunk):
        p = np.array(spectra[c0: c0 + chunk], dtype=np.float64)
        c = p.shape[0]
        rows = np.arange(c)
        total = np.einsum("pij,pij->p", p, p)
        total = np.where(total > 0, total, 1.0)
        sl = slice(c0, c0 + c)
        for j in range(n_peaks):
            iy, ix = np.unravel_index(p.reshape(c, -1).argmax(axis=1), p.shape[1:])
            amp = p[rows, iy, ix]
            k0y, k0x = ky[iy], kx[ix]
            before = np.einsum("pij,pij->p", p, p)
            p = p - gaus1(k0y, k0x, ky, kx, sig) * p
            p = p - gaus1(-k0y, -k0x, ky, kx, sig) * p
            after = np.einsum("pij,pij->p", p, p)
            out["ky"][sl, j], out["kx"][sl, j], out["amplitude"][sl, j] = k0y, k0x, amp
            out["sigma"][sl, j] = sig * np.hypot(k0y, k0x) / (2 * np.pi)
            out["ef"][sl, j] = np.clip((before - after) / total, 0, 1)
    return PeakSet(out["ky"], out["kx"], out["amplitude"], out["sigma"], out["ef"])


def _top_candidates(spectra: np.ndarray, mask: np.ndarray, n: int, ky: np.ndarray,
                    kx: np.ndarray) -> PeakSet:
    """The ``n`` highest points of ``spectra`` where ``mask`` (npix, nky, nkx) is True."""
    npix = spectra.shape[0]
    score = np.where(mask, spectra, -np.inf).reshape(npix, -1)
    order = np.argsort(-score, axis=1)[:, :n]
    val = np.take_along_axis(score, order, axis=1)
    iy, ix = np.unravel_index(order, spectra.shape[1:])
    ok = np.isfinite(val)
    amp = np.where(ok, val, 0.0)
    zeros = np.zeros_like(amp)
    return PeakSet(np.where(ok, ky[iy], np.nan), np.where(ok, kx[ix], np.nan), amp, zeros,
                   zeros.copy())


def slices_1d(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4) -> PeakSet:
    """1D slices: local maxima along ``ky`` in every ``kx`` column, the highest ``n_peaks``.

    A 2D peak is a 1D maximum in every column it spans, so one peak yields several candidates
    (the failure section 3.4 reports: slices do not uniquely identify 2D peaks).
    """
    s = np.asarray(spectra, dtype=float)
    pad = np.pad(s, ((0, 0), (1, 1), (0, 0)), constant_values=-np.inf)
    mask = (s > pad[:, :-2, :]) & (s >= pad[:, 2:, :])
    return _top_candidates(s, mask, n_peaks, np.asarray(ky, float), np.asarray(kx, float))


def _local_max_2d(s: np.ndarray) -> np.ndarray:
    """8-neighbour discrete local maxima (gradient sign change in every direction)."""
    pad = np.pad(s, ((0, 0), (1, 1), (1, 1)), constant_values=-np.inf)
    ny, nx = s.shape[1:]
    mask = np.ones(s.shape, dtype=bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            if dy or dx:
                nb = pad[:, 1 + dy: 1 + dy + ny, 1 + dx: 1 + dx + nx]
                # Ties broken towards the earlier neighbour so a flat top yields one maximum.
                mask &= (s > nb) if (dy, dx) < (0, 0) else (s >= nb)
    return mask


def derivative_2d(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4, *,
                  noise_mads: float = 3.0) -> PeakSet:
    """2D discrete derivative: 8-neighbour local maxima above a noise floor, highest first.

    The noise floor (``median + noise_mads * 1.4826 MAD`` of each pixel's spectrum) is what the
    chapter lacked: without it "far too many local extrema" at the noise level were found.
    """
    s = np.asarray(spectra, dtype=float)
    flat = s.reshape(s.shape[0], -1)
    med = np.median(flat, axis=1)
    mad = np.median(np.abs(flat - med[:, None]), axis=1)
    floor = (med + noise_mads * 1.4826 * mad)[:, None, None]
    mask = _local_max_2d(s) & (s > floor)
    return _top_candidates(s, mask, n_peaks, np.asarray(ky, float), np.asarray(kx, float))


def _fill_missing(ps: PeakSet, fallback: PeakSet) -> PeakSet:
    miss = ~np.isfinite(ps.ky)
    return PeakSet(np.where(miss, fallback.ky, ps.ky), np.where(miss, fallback.kx, ps.kx),
                   np.where(miss, fallback.amplitude, ps.amplitude), ps.sigma, ps.energy_fraction)


def lsq_gaussians(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4, *,
                  gamma: float = 1.0, max_nfev: int = 200) -> PeakSet:
    """Least-squares sum of ``n_peaks`` Gaussian pairs (heights, widths, positions free).

    Model ``sum_j A_j [g(k - k_j; s_j) + g(k + k_j; s_j)]`` fitted by trust-region least squares
    (``scipy.optimize.least_squares``) from the 2D-derivative candidates.  The problem is
    non-linear with ``4 n_peaks`` parameters per pixel, so it is solved pixel by pixel: this is the
    cost section 3.4 reports.
    """
    s = np.asarray(spectra, dtype=float)
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    init = _fill_missing(derivative_2d(s, ky, kx, n_peaks), slices_1d(s, ky, kx, n_peaks))
    gy, gx = np.meshgrid(ky, kx, indexing="ij")
    floor = _grid_step(ky)
    kmax = max(np.abs(ky).max(), np.abs(kx).max())
    out = {k: np.zeros((s.shape[0], n_peaks)) for k in ("ky", "kx", "amplitude", "sigma", "ef")}

    def model(theta: np.ndarray) -> np.ndarray:
        a, y0, x0, sg = theta.reshape(4, -1)[:, :, None, None]
        e = 2 * sg**2
        return (a * (np.exp(-((gy - y0) ** 2 + (gx - x0) ** 2) / e)
                     + np.exp(-((gy + y0) ** 2 + (gx + x0) ** 2) / e))).sum(0)

    for i in range(s.shape[0]):  # one non-linear fit per pixel (the method's nature)
        sig0 = np.maximum(np.hypot(init.ky[i], init.kx[i]) / (2 * np.pi * gamma), floor)
        theta0 = np.concatenate([np.maximum(init.amplitude[i], 1e-9), init.ky[i], init.kx[i],
                                 sig0])
        lo = np.concatenate([np.zeros(n_peaks), -kmax * np.ones(n_peaks),
                             np.zeros(n_peaks) - floor, 0.3 * floor * np.ones(n_peaks)])
        hi = np.concatenate([np.full(n_peaks, 10 * s[i].max() + 1e-9), kmax * np.ones(n_peaks),
                             kmax * np.ones(n_peaks), 0.5 * np.ones(n_peaks)])
        theta0 = np.clip(theta0, lo + 1e-12, hi - 1e-12)
        res = least_squares(lambda t, i=i: (model(t) - s[i]).ravel(), theta0, bounds=(lo, hi),
                            max_nfev=max_nfev, method="trf")
        a, y0, x0, sg = res.x.reshape(4, -1)
        order = np.argsort(-a)
        out["ky"][i], out["kx"][i] = y0[order], np.abs(x0[order])
        out["amplitude"][i], out["sigma"][i] = a[order], sg[order]
    return PeakSet(out["ky"], out["kx"], out["amplitude"], out["sigma"], out["ef"])


def kmeans_peaks(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int = 4, *,
                 n_iter: int = 20, noise_mads: float = 3.0) -> PeakSet:
    """k-means clustering of each spectrum's voices (weighted Lloyd), all pixels at once.

    The voices above the noise floor are points ``k`` with weights ``P(k)^2``; ``n_peaks``
    centroids start at the 2D-derivative candidates and move by weighted Lloyd iterations,
    vectorised as ``(npix, nvoices, n_peaks)`` distance arrays.  Each cluster's peak is its
    weighted centroid with amplitude the cluster's maximum.
    """
    s = np.asarray(spectra, dtype=float)
    ky = np.asarray(ky, dtype=float)
    kx = np.asarray(kx, dtype=float)
    npix = s.shape[0]
    init = _fill_missing(derivative_2d(s, ky, kx, n_peaks, noise_mads=noise_mads),
                         slices_1d(s, ky, kx, n_peaks))
    pts = np.stack(np.meshgrid(ky, kx, indexing="ij"), -1).reshape(-1, 2)  # (nv, 2)
    flat = s.reshape(npix, -1)
    med = np.median(flat, axis=1, keepdims=True)
    mad = np.median(np.abs(flat - med), axis=1, keepdims=True)
    w = np.clip(flat - (med + noise_mads * 1.4826 * mad), 0, None) ** 2  # (npix, nv)
    cen = np.stack([init.ky, init.kx], -1)  # (npix, n, 2)
    for _ in range(n_iter):
        d2 = ((pts[None, :, None, :] - cen[:, None, :, :]) ** 2).sum(-1)  # (npix, nv, n)
        lab = d2.argmin(-1)
        onehot = (lab[..., None] == np.arange(n_peaks)) * w[..., None]  # (npix, nv, n)
        mass = onehot.sum(1)
        new = np.einsum("pvn,vd->pnd", onehot, pts) / np.where(mass > 0, mass, 1)[..., None]
        cen = np.where((mass > 0)[..., None], new, cen)
    d2 = ((pts[None, :, None, :] - cen[:, None, :, :]) ** 2).sum(-1)
    lab = d2.argmin(-1)
    amp = np.where(lab[..., None] == np.arange(n_peaks), flat[..., None], 0).max(1)
    order = np.argsort(-amp, axis=1)
    cen = np.take_along_axis(cen, order[..., None], axis=1)
    amp = np.take_along_axis(amp, order, axis=1)
    zeros = np.zeros_like(amp)
    return PeakSet(cen[..., 0], np.abs(cen[..., 1]), amp, zeros, zeros.copy())


def plane_wave_local_spectrum(ky: np.ndarray, kx: np.ndarray, k0: np.ndarray, a: np.ndarray,
                              phi: np.ndarray, gamma: float = 1.0) -> np.ndarray:
    """Exact local S-spectrum at pixel ``(0, 0)`` of ``h = sum_j a_j cos(2 pi k_j.x + phi_j)``.

    ``S(k) = sum_j (a_j/2) [e^{i phi_j} G_k(k_j - k) + e^{-i phi_j} G_k(k_j + k)]`` with
    ``G_k(f) = exp(-2 pi^2 gamma^2 |f|^2 / |k|^2)`` (the definition applied to a line spectrum).

    Shapes: ``k0`` (npix, nw, 2) cycles/sample, ``a, phi`` (npix, nw); result |S| of shape
    (npix, nky, nkx).
    """
    gy, gx = np.meshgrid(np.asarray(ky, float), np.asarray(kx, float), indexing="ij")
    k2 = gy**2 + gx**2
    k2 = np.where(k2 > 0, k2, 1e-300)  # nu = 0: G is a delta (the mean)
    c = -2 * np.pi**2 * gamma**2
    dy_m = k0[:, :, 0, None, None] - gy
    dx_m = k0[:, :, 1, None, None] - gx
    dy_p = k0[:, :, 0, None, None] + gy
    dx_p = k0[:, :, 1, None, None] + gx
    e = np.exp(1j * phi)[:, :, None, None]
    s = (0.5 * a[:, :, None, None]
         * (e * np.exp(c * (dy_m**2 + dx_m**2) / k2) + e.conj() * np.exp(c * (dy_p**2 + dx_p**2) / k2)))
    return np.abs(s.sum(1))


def planted_spectra(n: int, ky: np.ndarray, kx: np.ndarray, *, gamma: float = 1.0, seed: int = 0,
                    noise: float = 0.02, secondary: tuple[float, float] = (0.25, 0.6),
                    separation: tuple[float, float] = (1.5, 3.0)
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local spectra of three plane waves with planted truth (for the method comparison).

    Wave 0 (dominant, amplitude 1 in the image) at a random wavevector in the seismic band
    (|ky| in [0.05, 0.2], kx in [0.01, 0.08] cycles/sample); wave 1 (secondary, amplitude ratio in
    ``secondary``) ``separation`` widths ``|k0|/(2 pi gamma)`` away from it in a random
    direction; wave 2 (third, ratio 0.2-0.4) anywhere in the band.  Random phases; additive
    noise ``noise`` times the dominant local amplitude, through ``|S + noise|``.

    Returns ``spectra`` (n, nky, nkx), ``k_true`` (n, 3, 2) with ``kx >= 0``, and the planted
    local amplitudes ``a_true`` (n, 3) (= image amplitude / 2).
    """
    rng = np.random.default_rng(seed)
    sgn = rng.choice([-1.0, 1.0], n)
    k0 = np.stack([sgn * rng.uniform(0.05, 0.2, n), rng.uniform(0.01, 0.08, n)], -1)
    width = np.hypot(k0[:, 0], k0[:, 1]) / (2 * np.pi * gamma)
    ang = rng.uniform(0, 2 * np.pi, n)
    dist = rng.uniform(*separation, n) * width
    k1 = k0 + dist[:, None] * np.stack([np.sin(ang), np.cos(ang)], -1)
    sg2 = rng.choice([-1.0, 1.0], n)
    k2 = np.stack([sg2 * rng.uniform(0.05, 0.2, n), rng.uniform(0.0, 0.08, n)], -1)
    kt = np.stack([k0, k1, k2], 1)
    kt = np.where(kt[:, :, 1:2] < 0, -kt, kt)  # represent each wave on the half plane
    amp = np.stack([np.ones(n), rng.uniform(*secondary, n), rng.uniform(0.2, 0.4, n)], 1)
    phi = rng.uniform(0, 2 * np.pi, (n, 3))
    spec = plane_wave_local_spectrum(ky, kx, kt, amp, phi, gamma)
    cplx = (rng.standard_normal(spec.shape) + 1j * rng.standard_normal(spec.shape)) / np.sqrt(2)
    spec = np.abs(spec + noise * 0.5 * cplx)
    return spec, kt, amp / 2


def score_peaks(found: PeakSet, k_true: np.ndarray, a_true: np.ndarray, *, gamma: float = 1.0,
                tolerance: float = 0.5, min_amplitude: float = 0.1) -> dict[str, float]:
    """Accuracy of recovered peaks against planted ones.

    A planted peak is *found* when a recovered peak lies within ``tolerance`` times its width
    ``|k|/(2 pi gamma)`` (the dominant matched first, then the secondary among the remaining
    peaks, then the third); errors are reported for found peaks.  Recovered peaks with amplitude
    above ``min_amplitude`` times the dominant that match no planted peak are *false peaks*.
    """
    fk = np.stack([found.ky, found.kx], -1)  # (n, m, 2)
    n, m = fk.shape[:2]
    fk = np.where(np.isfinite(fk), fk, np.inf)
    used = np.zeros((n, m), dtype=bool)
    res: dict[str, float] = {"n_spectra": float(n)}
    names = ("dominant", "secondary", "third")
    for j, name in enumerate(names):
        tol = tolerance * np.hypot(*k_true[:, j].T) / (2 * np.pi * gamma)
        d = np.hypot(*(fk - k_true[:, j, None, :]).transpose(2, 0, 1))
        d = np.where(used, np.inf, d)
        best = d.argmin(1)
        dist = d[np.arange(n), best]
        hit = dist <= tol
        used[np.arange(n)[hit], best[hit]] = True
        amp = found.amplitude[np.arange(n), best]
        res[f"{name}_found"] = float(hit.mean())
        res[f"{name}_position_error"] = float(np.median(dist[hit])) if hit.any() else np.nan
        rel = np.abs(amp[hit] - a_true[hit, j]) / a_true[hit, j]
        res[f"{name}_amplitude_rel_error"] = float(np.median(rel)) if hit.any() else np.nan
    big = found.amplitude > min_amplitude * a_true[:, :1]
    res["false_peaks_per_spectrum"] = float((big & ~used).sum(1).mean())
    return res


def compare_methods(n_spectra: int, ky: np.ndarray, kx: np.ndarray, *, n_peaks: int = 4,
                    gamma: float = 1.0, seed: int = 0, noise: float = 0.02,
                    n_lsq: int | None = None) -> pd.DataFrame:
    """Section 3.4's comparison with numbers: every method on the same planted spectra.

    ``n_lsq`` limits the least-squares method to the first spectra (it is timed per pixel, and
    is orders of magnitude slower).  Returns one row per method (``PEAK_METHODS_SCHEMA`` + ``PEAK_TIMING_SCHEMA``), with
    Wilson 95% confidence intervals of the dominant and secondary recovery rates.
    """
    spec, kt, at = planted_spectra(n_spectra, ky, kx, gamma=gamma, seed=seed, noise=noise)
    methods: dict[str, Callable[..., PeakSet]] = {
        "gaussian_subtraction": lambda s: gaussian_subtraction(s, ky, kx, n_peaks, gamma=gamma),
        "pick_gaus1": lambda s: pick_gaus1(s, ky, kx, n_peaks),
        "slices_1d": lambda s: slices_1d(s, ky, kx, n_peaks),
        "derivative_2d": lambda s: derivative_2d(s, ky, kx, n_peaks),
        "lsq_gaussians": lambda s: lsq_gaussians(s, ky, kx, n_peaks, gamma=gamma),
        "kmeans": lambda s: kmeans_peaks(s, ky, kx, n_peaks),
    }
    rows = []
    for name, fn in methods.items():
        m = n_spectra if (name != "lsq_gaussians" or n_lsq is None) else min(n_lsq, n_spectra)
        t0 = time.perf_counter()
        found = fn(spec[:m])
        dt = time.perf_counter() - t0
        rows.append(method_row(name, found, kt[:m], at[:m], gamma=gamma, seconds=dt))
    return pd.DataFrame(rows)


def method_row(name: str, found: PeakSet, k_true: np.ndarray, a_true: np.ndarray, *,
               gamma: float, seconds: float) -> dict[str, float | str]:
    """One ``PEAK_METHODS_SCHEMA`` + ``PEAK_TIMING_SCHEMA`` row: ``found`` scored against the
    planted peaks (:func:`score_peaks`), with Wilson 95% intervals of the recovery rates
    (binomial over the ``m`` planted spectra) and the time per pixel."""
    m = len(a_true)
    sc = score_peaks(found, k_true, a_true, gamma=gamma)
    d_lo, d_hi = wilson_interval(sc["dominant_found"], m)
    s_lo, s_hi = wilson_interval(sc["secondary_found"], m)
    return {
        "method": name, "n_spectra": m,
        "dominant_found": sc["dominant_found"],
        "dominant_found_ci_low": d_lo, "dominant_found_ci_high": d_hi,
        "secondary_recall_ci_low": s_lo, "secondary_recall_ci_high": s_hi,
        "dominant_position_error": sc["dominant_position_error"],
        "dominant_amplitude_rel_error": sc["dominant_amplitude_rel_error"],
        "secondary_recall": sc["secondary_found"],
        "secondary_position_error": sc["secondary_position_error"],
        "secondary_amplitude_rel_error": sc["secondary_amplitude_rel_error"],
        "third_recall": sc["third_found"],
        "false_peaks_per_spectrum": sc["false_peaks_per_spectrum"],
        "us_per_pixel": 1e6 * seconds / m,
    }


def wilson_interval(rate: float, n: int, alpha: float = 0.05) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion observed as ``rate`` over ``n`` trials.

    The bounds are clipped to ``[0, 1]`` and to contain ``rate``: in floating point the upper
    bound for ``n`` successes out of ``n`` is 0.9999999999999999, below the rate 1.0, which made
    the error bar of a perfect score negative (matplotlib refuses it).
    """

    lo, hi = proportion_confint(round(rate * n), n, alpha=alpha, method="wilson")
    return float(min(max(lo, 0.0), rate)), float(max(min(hi, 1.0), rate))


def peakset_from_frame(df: pd.DataFrame, shape: tuple[int, int]) -> PeakSet:
    """Rebuild a :class:`PeakSet` (pixels in row-major order) from a ``PEAKS_SCHEMA`` table."""
    ny, nx = shape
    n = int(df["rank"].max()) + 1
    if len(df) != ny * nx * n:
        raise ValueError(f"peaks table has {len(df)} rows; expected {ny * nx} pixels x {n} peaks")
    d = df.sort_values(["y", "x", "rank"])
    get = {c: d[c].to_numpy(dtype=float).reshape(ny * nx, n)
           for c in ("ky", "kx", "amplitude", "sigma", "energy_fraction")}
    return PeakSet(get["ky"], get["kx"], get["amplitude"], get["sigma"], get["energy_fraction"])


def row_tiles(ny: int, n_tiles: int) -> list[tuple[int, int]]:
    """Image rows ``[y0, y1)`` of each of ``n_tiles`` peak-picking jobs (contiguous, in order;
    surplus tiles are empty ``(ny, ny)`` ranges when there are more tiles than rows)."""
    if n_tiles < 1:
        raise ValueError(f"n_tiles must be >= 1, got {n_tiles}")
    edges = np.linspace(0, ny, n_tiles + 1).round().astype(int)
    return [(int(a), int(b)) for a, b in itertools.pairwise(edges)]


def peaks_from_cube(cube, n_peaks: int = 4, *, method: str = "subtraction", gamma: float = 1.0,
                    rows_per_block: int | None = None, sig: float = 1.5,
                    memory_mb: float = 256.0, rows: tuple[int, int] | None = None,
                    engine: str = "auto", second_amplitude_only: bool = False) -> PeakSet:
    """Peaks of every pixel of an :class:`~ipsw9.seismic.stransform.STCube`, in row blocks.

    A block of image rows is read from the cube (``nky nkx rows Nx`` float32) and picked by
    ``method`` (``"subtraction"``: the chapter's Gaussian subtraction, by the compiled
    :func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast` reading the block in place, or
    the numpy :func:`gaussian_subtraction` with ``engine="numpy"``; ``"pick"``: the appendix's
    :func:`pick_gaus1`).  ``rows = (y0, y1)`` restricts to those image rows (one scatter job);
    pixels are returned in row-major order.  ``second_amplitude_only`` (subtraction only): the
    last pick reports its height only (see :mod:`ipsw9.seismic.peaks_fast`).  ``rows_per_block`` defaults to what fits
    ``memory_mb`` (the numpy paths hold about 10 float64 copies of a block, the compiled one the
    block itself).
    """
    from ipsw9.seismic.peaks_fast import gaussian_subtraction_fast

    nky, nkx, ny, nx = cube.shape
    y_lo, y_hi = (0, ny) if rows is None else (int(rows[0]), int(rows[1]))
    if not 0 <= y_lo <= y_hi <= ny:
        raise ValueError(f"rows {rows} outside the image's {ny} rows")
    compiled = method == "subtraction" and engine != "numpy"
    if rows_per_block is None:
        per_row = (2 * 4 if compiled else 10 * 8) * nky * nkx * nx
        rows_per_block = int(max(1, memory_mb * 2**20 // per_row))
    rows_per_block = min(rows_per_block, max(1, y_hi - y_lo))
    buf = np.empty(nky * nkx * rows_per_block * nx, dtype=np.float32)  # reused by every block
    out = [np.empty(((y_hi - y_lo) * nx, n_peaks)) for _ in PEAKSET_FIELDS]  # filled per block
    for y0 in range(y_lo, y_hi, rows_per_block):
        y1 = min(y_hi, y0 + rows_per_block)
        block = cube.rows(y0, y1, out=buf)  # (nky, nkx, r, Nx)
        spec = np.moveaxis(block.reshape(nky, nkx, -1), 2, 0)  # (pixels, nky, nkx), a view
        if method == "subtraction":
            ps = gaussian_subtraction_fast(
                spec, cube.ky_cps, cube.kx_cps, n_peaks, gamma=gamma, engine=engine,
                second_amplitude_only=second_amplitude_only)
        elif method == "pick":
            ps = pick_gaus1(spec, cube.ky_cps, cube.kx_cps, n_peaks, sig=sig)
        else:
            raise ValueError(f"unknown peak method {method!r} (use 'subtraction' or 'pick')")
        sl = slice((y0 - y_lo) * nx, (y1 - y_lo) * nx)
        for arr, f in zip(out, PEAKSET_FIELDS):
            arr[sl] = getattr(ps, f)
    return PeakSet(*out)
