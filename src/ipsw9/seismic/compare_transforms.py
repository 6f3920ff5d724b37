"""Sections 3.5-3.6's alternatives scored on the S-transform's own tasks, with its planted truth.

Every transform of :data:`~ipsw9.seismic.transforms.TRANSFORMS` gives a local-amplitude cube on
the chapter's voice grid (:func:`~ipsw9.seismic.transforms.local_amplitude_cube`), which then
goes through the *same* peak picker (the chapter's Gaussian subtraction,
:func:`~ipsw9.seismic.peaks_fast.gaussian_subtraction_fast`) and the *same* layer detector
(:func:`~ipsw9.seismic.layers.contrast_map` against phase-randomised surrogates, each
surrogate through the same transform; :func:`~ipsw9.seismic.layers.detect_boundaries`).

Scores (one row per transform, :data:`TRANSFORM_SCHEMA`):

* peak recovery: periodic images of three plane waves at DFT frequencies (the planted spectra's
  distribution of :func:`~ipsw9.seismic.peaks.planted_spectra`, rounded to the image's DFT
  grid) plus white noise; the centre pixel's local spectrum is picked and scored by
  :func:`~ipsw9.seismic.peaks.score_peaks` (Wilson 95% intervals);
* layer-boundary precision/recall/F1 against the synthetic section's planted boundaries, from
  the spectral peak attributes alone (so the transform is all that differs);
* cost: complex values of the representation (``storage_ratio`` to the S-transform's) and the
  cube's seconds on the section (``speedup_vs_stransform``: the S-transform's time over it,
  measured in the same run);
* the chapter's issue 3: how far each local spectrum agrees with the full S-transform's on the
  section (median per-pixel correlation and relative L2 difference, share of pixels whose
  dominant peak lies within half a peak width of the S-transform's).

The compiled picker (numba) is imported where a cube is picked: the figure and claim jobs import
this module for its labels and schemas only, and loading numba cost each of them ~0.2 CPU s and
~40 MB.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.io import Column, TableSchema
from ipsw9.seismic.layers import (
    EDGE_ATTRIBUTES,
    attribute_maps,
    boundary_scores,
    contrast_map,
    detect_boundaries,
    phase_surrogate,
    robust_scale,
    surrogate_rng,
)
from ipsw9.seismic.peak_methods import score_peaks, wilson_interval
from ipsw9.seismic.peaks import PeakSet
from ipsw9.seismic.resources import central_window
from ipsw9.seismic.transforms import TRANSFORMS, local_amplitude_cube, representation_values

__all__ = [
    "TRANSFORM_LABELS",
    "TRANSFORM_SCHEMA",
    "TRANSFORM_TIMING_SCHEMA",
    "central_window",
    "compare_transforms",
    "layer_scores",
    "pick",
    "pixel_spectra",
    "planted_images",
    "spectrum_agreement",
    "transform_verdict",
]

_float = "float"
TRANSFORM_SCHEMA = TableSchema(
    columns=(
        Column("transform", "str"),
        Column("n_spectra", "int"),
        Column("dominant_found", _float),
        Column("dominant_found_ci_low", _float),
        Column("dominant_found_ci_high", _float),
        Column("dominant_position_error", _float, nullable=True),
        Column("secondary_recall", _float),
        Column("secondary_recall_ci_low", _float),
        Column("secondary_recall_ci_high", _float),
        Column("false_peaks_per_spectrum", _float),
        Column("boundary_precision", _float),
        Column("boundary_recall", _float),
        Column("boundary_f1", _float),
        Column("n_surrogates", "int"),
        Column("values", "int", check=lambda v: v > 0, check_doc="> 0"),
        Column("bytes_complex64", "int", check=lambda v: v > 0, check_doc="> 0"),
        Column("storage_ratio", _float),
        Column("spectrum_correlation", _float),
        Column("spectrum_rel_l2", _float),
        Column("dominant_agreement", _float),
    ),
    allow_extra=False,
    unique=("transform",),
)

#: Wall-clock columns, kept out of TRANSFORM_SCHEMA's table so that it is byte-identical run to
#: run: the cube's time on the section, and the S-transform's time over it (> 1: faster).
TRANSFORM_TIMING_SCHEMA = TableSchema(
    columns=(
        Column("transform", "str"),
        Column("cube_seconds", _float, check=lambda v: v >= 0, check_doc=">= 0"),
        Column("speedup_vs_stransform", _float),
    ),
    allow_extra=False,
    unique=("transform",),
)


def planted_images(n: int, size: int, *, seed: int = 0, noise: float = 0.05,
                   secondary: tuple[float, float] = (0.25, 0.6),
                   separation: tuple[float, float] = (1.5, 3.0), gamma: float = 1.0
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` periodic ``size x size`` images of three plane waves with planted truth.

    Wavevectors as in :func:`~ipsw9.seismic.peaks.planted_spectra` (dominant ``|ky|`` in
    [0.05, 0.2], ``kx`` in [0.01, 0.08] cycles/sample, amplitude 1; secondary ``separation``
    widths ``|k0| / (2 pi gamma)`` away, amplitude ratio ``secondary``; third anywhere in the
    band, 0.2-0.4), rounded to the DFT grid (so every transform sees exact plane waves) and
    redrawn where two coincide.  Random phases, white noise of ``noise`` (the dominant's image
    amplitude is 1).  Returns images ``(n, size, size)``, ``k_true`` ``(n, 3, 2)`` cycles/sample
    on the half plane, local amplitudes ``a_true`` ``(n, 3)`` (= image amplitude / 2).
    """
    rng = np.random.default_rng(seed)
    keep_k, keep_a = [], []
    while sum(len(k) for k in keep_k) < n:
        m = 2 * n
        sgn = rng.choice([-1.0, 1.0], m)
        k0 = np.stack([sgn * rng.uniform(0.05, 0.2, m), rng.uniform(0.01, 0.08, m)], -1)
        width = np.hypot(*k0.T) / (2 * np.pi * gamma)
        ang = rng.uniform(0, 2 * np.pi, m)
        k1 = k0 + (rng.uniform(*separation, m) * width)[:, None] * np.stack(
            [np.sin(ang), np.cos(ang)], -1)
        k2 = np.stack([rng.choice([-1.0, 1.0], m) * rng.uniform(0.05, 0.2, m),
                       rng.uniform(0.0, 0.08, m)], -1)
        kt = np.rint(np.stack([k0, k1, k2], 1) * size) / size
        kt = np.where(kt[:, :, 1:2] < 0, -kt, kt)
        kt = np.where((kt[:, :, 1:2] == 0) & (kt[:, :, 0:1] < 0), -kt, kt)  # one of +-k
        amp = np.stack([np.ones(m), rng.uniform(*secondary, m), rng.uniform(0.2, 0.4, m)], 1)
        d = np.hypot(*(kt[:, :, None, :] - kt[:, None, :, :]).transpose(3, 0, 1, 2))
        ok = ((d + np.eye(3) * 9) > 0.5 / size).all(axis=(1, 2)) & (kt[:, 0, 1] > 0)
        keep_k.append(kt[ok])
        keep_a.append(amp[ok])
    kt = np.concatenate(keep_k)[:n]
    amp = np.concatenate(keep_a)[:n]
    phi = rng.uniform(0, 2 * np.pi, (n, 3))
    yy, xx = np.mgrid[0:size, 0:size].astype(float)
    arg = (kt[:, :, 0, None, None] * yy + kt[:, :, 1, None, None] * xx)  # (n, 3, size, size)
    img = (amp[:, :, None, None] * np.cos(2 * np.pi * arg + phi[:, :, None, None])).sum(1)
    img += noise * rng.standard_normal(img.shape)
    return img, kt, amp / 2


def pick(cube: np.ndarray, ky_cps: np.ndarray, kx_cps: np.ndarray, n_peaks: int,
         gamma: float = 1.0) -> PeakSet:
    """The chapter's Gaussian subtraction at every pixel of a cube ``(nky, nkx, Ny, Nx)``."""
    from ipsw9.seismic.peaks_fast import gaussian_subtraction_fast  # (module docstring: why)

    nky, nkx = cube.shape[:2]
    spec = np.moveaxis(cube.reshape(nky, nkx, -1), 2, 0)
    return gaussian_subtraction_fast(spec, ky_cps, kx_cps, n_peaks, gamma=gamma)


def _spectral_features(ps: PeakSet, shape: tuple[int, int]) -> np.ndarray:
    return attribute_maps(ps, shape)


def layer_scores(features: np.ndarray, null_features: Sequence[np.ndarray], truth: np.ndarray,
                 *, half_window: int, lateral: int, alpha: float, tolerance: float,
                 correction: str) -> dict[str, float]:
    """Boundary precision/recall/F1 of the spectral attributes against planted ``truth``.

    ``features`` (4, Ny, Nx) from :func:`~ipsw9.seismic.layers.attribute_maps`; the
    surrogates' are standardised with the data's centre and scale, as in the pipeline.
    """
    centre, scale = robust_scale(features)
    sel = list(EDGE_ATTRIBUTES)
    e, d_v, d_h = contrast_map(((features - centre) / scale)[sel], half_window, lateral,
                               return_parts=True)
    nulls = [contrast_map(((f - centre) / scale)[sel], half_window, lateral)
             for f in null_features]
    res = detect_boundaries(e, nulls, alpha=alpha, half_window=half_window, correction=correction,
                            vertical=np.nan_to_num(d_v, nan=-1) >= np.nan_to_num(d_h, nan=-1))
    return boundary_scores(res.boundaries, truth, tolerance, margin=half_window)


def spectrum_agreement(cube: np.ndarray, reference: np.ndarray, ps: PeakSet,
                       ref_ps: PeakSet, gamma: float = 1.0) -> dict[str, float]:
    """Issue 3: agreement of a cube's local spectra with the full S-transform's.

    Median over pixels of the Pearson correlation and of ``|A - A_S| / |A_S|`` between the two
    local spectra; share of pixels whose dominant peak is within half the S-transform's peak
    width ``|k| / (2 pi gamma)`` of the S-transform's dominant peak.
    """
    nky, nkx = cube.shape[:2]
    a = cube.reshape(nky * nkx, -1).astype(float)
    r = reference.reshape(nky * nkx, -1).astype(float)
    ac, rc = a - a.mean(0), r - r.mean(0)
    den = np.sqrt((ac**2).sum(0) * (rc**2).sum(0))
    corr = np.where(den > 0, (ac * rc).sum(0) / np.where(den > 0, den, 1), np.nan)
    rel = np.linalg.norm(a - r, axis=0) / np.maximum(np.linalg.norm(r, axis=0), 1e-30)
    dist = np.hypot(ps.ky[:, 0] - ref_ps.ky[:, 0], ps.kx[:, 0] - ref_ps.kx[:, 0])
    # the sign of ky is arbitrary on the kx = 0 line: count the mirror as agreeing
    dist = np.minimum(dist, np.hypot(ps.ky[:, 0] + ref_ps.ky[:, 0], ps.kx[:, 0] - ref_ps.kx[:, 0]))
    tol = 0.5 * np.hypot(ref_ps.ky[:, 0], ref_ps.kx[:, 0]) / (2 * np.pi * gamma)
    return {"spectrum_correlation": float(np.nanmedian(corr)),
            "spectrum_rel_l2": float(np.median(rel)),
            "dominant_agreement": float(np.mean(dist <= np.maximum(tol, 1e-12)))}


def compare_transforms(section: np.ndarray, truth: np.ndarray, ky: np.ndarray, kx: np.ndarray,
                       *, gamma: float = 1.0, n_planted: int = 200, planted_size: int = 64,
                       planted_noise: float = 0.05, n_surrogates: int = 4, seed: int = 0,
                       n_peaks: int = 4, layers: Mapping[str, Any],
                       params: Mapping[str, Any],
                       transforms: Sequence[str] = TRANSFORMS) -> pd.DataFrame:
    """Every transform on the same planted images, section, surrogates and detector.

    ``section`` (Ny, Nx) with planted boundaries ``truth``; ``ky, kx`` the section's integer
    voice indices; the planted images use the voice grid of the same wavenumbers in cycles/sample
    rounded to their own size.  ``layers``: ``half_window, lateral, alpha, tolerance,
    correction`` of the layer detector (the config's ``seismic.layers``); ``params``: the
    transforms' settings (:func:`~ipsw9.seismic.transforms.local_amplitude_cube`).  Returns the
    :data:`TRANSFORM_SCHEMA` table.
    """
    from ipsw9.seismic.peaks_fast import gaussian_subtraction_fast

    lay = {k: layers[k] for k in ("half_window", "lateral", "alpha", "tolerance", "correction")}
    ny, nx = section.shape
    ky_cps, kx_cps = np.asarray(ky) / ny, np.asarray(kx) / nx
    pky = np.unique(np.rint(ky_cps * planted_size).astype(np.int64))
    pkx = np.unique(np.rint(kx_cps * planted_size).astype(np.int64))
    imgs, kt, at = planted_images(n_planted, planted_size, seed=seed, noise=planted_noise,
                                  gamma=gamma)
    c = planted_size // 2
    surrogates = [phase_surrogate(section, surrogate_rng(seed, i)) for i in range(n_surrogates)]
    rows, ref_cube, ref_ps = [], None, None
    order = ["stransform"] + [t for t in transforms if t != "stransform"]
    for name in order:  # the S-transform first: the reference of every ratio
        spectra = np.stack([local_amplitude_cube(name, im, pky, pkx, gamma=gamma,
                                                 params=params)[:, :, c, c] for im in imgs])
        found = gaussian_subtraction_fast(spectra, pky / planted_size, pkx / planted_size,
                                          n_peaks, gamma=gamma)
        sc = score_peaks(found, kt, at, gamma=gamma)
        t0 = time.perf_counter()
        cube = local_amplitude_cube(name, section, ky, kx, gamma=gamma, params=params)
        seconds = time.perf_counter() - t0
        ps = pick(cube, ky_cps, kx_cps, n_peaks, gamma)
        feats = _spectral_features(ps, section.shape)
        null_feats = [_spectral_features(pick(local_amplitude_cube(
            name, s, ky, kx, gamma=gamma, params=params), ky_cps, kx_cps, 2, gamma),
            section.shape) for s in surrogates]
        ls = layer_scores(feats, null_feats, truth, **lay)
        if ref_cube is None:
            ref_cube, ref_ps, ref_seconds = cube, ps, seconds
        agree = spectrum_agreement(cube, ref_cube, ps, ref_ps, gamma)
        values = representation_values(name, section.shape, ky, kx, gamma=gamma,
                                        n_sd=dict(params or {}).get("n_sd", 5.0))
        d_lo, d_hi = wilson_interval(sc["dominant_found"], n_planted)
        s_lo, s_hi = wilson_interval(sc["secondary_found"], n_planted)
        rows.append({
            "transform": name, "n_spectra": n_planted,
            "dominant_found": sc["dominant_found"], "dominant_found_ci_low": d_lo,
            "dominant_found_ci_high": d_hi,
            "dominant_position_error": sc["dominant_position_error"],
            "secondary_recall": sc["secondary_found"], "secondary_recall_ci_low": s_lo,
            "secondary_recall_ci_high": s_hi,
            "false_peaks_per_spectrum": sc["false_peaks_per_spectrum"],
            "boundary_precision": ls["precision"], "boundary_recall": ls["recall"],
            "boundary_f1": ls["f1"], "n_surrogates": n_surrogates,
            "values": int(values), "bytes_complex64": int(8 * values),
            "cube_seconds": seconds, "speedup_vs_stransform": ref_seconds / max(seconds, 1e-12),
            **agree,
        })
    df = pd.DataFrame(rows)
    df["storage_ratio"] = df["values"] / df.loc[df["transform"] == "stransform", "values"].iloc[0]
    return df[[*TRANSFORM_SCHEMA.names, *TRANSFORM_TIMING_SCHEMA.names[1:]]]


#: Readable names of the transforms (figures, verdicts).
TRANSFORM_LABELS = {"stransform": "S-transform", "band_limited": "band-limited voices",
                    "dost": "DOST", "gabor": "Gabor (fixed window)",
                    "morlet": "oriented Morlet CWT"}


def transform_verdict(df: pd.DataFrame) -> str:
    """Which transform is best for what, from the comparison table (with its timing columns):
    ties are all named."""
    def top(col: str, low: bool = False) -> str:
        best = df[col].min() if low else df[col].max()
        tied = df[np.isclose(df[col], best, rtol=1e-9, atol=0)]
        return f"{', '.join(TRANSFORM_LABELS[n] for n in tied['transform'])} ({best:.3g})"

    others = df[df["transform"] != "stransform"]
    close = others.loc[others["spectrum_correlation"].idxmax()]
    return (f"best dominant-peak recovery: {top('dominant_found')}; secondary: "
            f"{top('secondary_recall')}; layer F1: {top('boundary_f1')}; least storage: "
            f"{top('storage_ratio', low=True)}; fastest: {top('speedup_vs_stransform')}; "
            f"closest to the S-transform: {TRANSFORM_LABELS[close['transform']]} "
            f"(correlation {close['spectrum_correlation']:.3f})")


def pixel_spectra(section: np.ndarray, ky: np.ndarray, kx: np.ndarray, *, gamma: float,
                  params: Mapping[str, Any], transforms: Sequence[str] = TRANSFORMS
                  ) -> tuple[np.ndarray, tuple[int, int]]:
    """Every transform's local amplitude spectrum at one pixel (the section's row ``Ny // 2``,
    column ``Nx // 3``): ``(len(transforms), len(ky), len(kx))`` float32, and the pixel."""
    ny, nx = np.shape(section)
    py, px = ny // 2, nx // 3
    return np.stack([local_amplitude_cube(n, section, ky, kx, gamma=gamma, params=params)
                     [:, :, py, px] for n in transforms]).astype(np.float32), (py, px)
