"""Section 3.4's comparison: the four peak methods the chapter reports as failed, and every
method (with the pipeline's Gaussian subtraction and the appendix's pick) scored on the same
planted spectra.

* :func:`slices_1d`, :func:`derivative_2d`, :func:`lsq_gaussians`, :func:`kmeans_peaks` - the four
  methods section 3.4 reports as failed, each implemented as well as we could (all vectorised
  over pixels except the least-squares fit, which is inherently per pixel).
* :func:`planted_spectra` - exact local spectra of three plane waves (planted truth),
  :func:`score_peaks` / :func:`method_row` - recovery rates with Wilson intervals,
  :func:`compare_methods` - the table.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from ipsw9.io import Column, TableSchema
from ipsw9.seismic.peaks import PeakSet, _grid_step, gaussian_subtraction, pick_gaus1

__all__ = [
    "PEAK_METHODS_SCHEMA",
    "PEAK_TIMING_SCHEMA",
    "compare_methods",
    "derivative_2d",
    "kmeans_peaks",
    "lsq_gaussians",
    "method_row",
    "plane_wave_local_spectrum",
    "planted_spectra",
    "score_peaks",
    "slices_1d",
    "wilson_interval",
]


# scipy.optimize is imported when first used: the peak-picking jobs do not need it, and
# importing it cost each job ~0.5 s and ~40 MB of its memory budget.
def least_squares(*args, **kwargs):
    """``scipy.optimize.least_squares``, imported on first use."""
    from scipy.optimize import least_squares as fn

    return fn(*args, **kwargs)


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


def compare_methods(n_spectra: int, ky: np.ndarray, kx: np.ndarray, *, n_peaks: int,
                    gamma: float, seed: int, noise: float, n_lsq: int | None) -> pd.DataFrame:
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
    """Wilson score interval (two-sided, level ``1 - alpha``) of a binomial proportion observed
    as ``rate`` over ``n`` trials.

    With ``k = round(rate n)``, ``q = k / n`` and ``z`` the normal quantile ``1 - alpha / 2``:
    ``(q + z^2 / 2n) / (1 + z^2 / n) -+ z sqrt(q (1 - q) / n + z^2 / 4n^2) / (1 + z^2 / n)``,
    the operations of ``statsmodels.stats.proportion.proportion_confint(k, n, alpha,
    method="wilson")`` in their order, so the bounds are its bits (tested); written out because
    importing statsmodels for it cost the comparison's job ~0.8 CPU s.  The bounds are clipped to
    ``[0, 1]`` and to contain ``rate``: in floating point the upper bound for ``n`` successes
    out of ``n`` is 0.9999999999999999, below the rate 1.0, which made the error bar of a
    perfect score negative (matplotlib refuses it).
    """
    from scipy.special import ndtri  # scipy.stats.norm.isf(p) is -ndtri(p)

    if not n > 0:
        raise ValueError(f"a Wilson interval needs at least one trial, got n = {n}")
    k = round(rate * n)
    q = k / n
    z = -float(ndtri(alpha / 2.0))
    z2 = z**2
    denom = 1 + z2 / n
    centre = (q + z2 / (2 * n)) / denom
    dist = z * math.sqrt(q * (1.0 - q) / n + z2 / (4.0 * n**2))
    dist /= denom
    lo, hi = centre - dist, centre + dist
    return float(min(max(lo, 0.0), rate)), float(max(min(hi, 1.0), rate))


