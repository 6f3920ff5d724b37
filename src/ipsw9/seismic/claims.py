"""Chapter 3's claims ledger (see :mod:`ipsw9.claims`), built from the chapter's outputs.

Figures 3.2 and 3.3 (rows ``fig-3.2``, ``fig-3.3``): :func:`spectrum_smoothness` measures how
Gaussian-like the section's local spectra are -- the R^2 of the Gaussians the chapter's
subtraction fits at each sampled pixel -- beside the same R^2 for a white-noise image
transformed on the same voices, which tests the chapter's guess that the smoothness is the
transform's (its redundancy), not the data's; :func:`repick_share` counts pixels whose later
picks land back on an earlier one.

Also here: :func:`pseudosection_agreement`, the adjusted Rand index of the spectral
pseudosection (``classes.npy``) against the planted geological units, beside a baseline that
needs no S-transform -- k-means of the plain trace attributes (log envelope, instantaneous
frequency) with the same number of classes.  Everything else is read from the peak-method
table, the layer statistics and the band-limited comparison.  The synthetic section is planted
from a geological model, not from the chapter's numbers (it printed none), so its verdicts
stand; on real data without planted units the scored rows are ``not_testable``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.claims import Claim, ledger
from ipsw9.seismic.headline import chapter_headline
from ipsw9.seismic.layers import robust_scale, trace_attributes
from ipsw9.seismic.peaks import PeakSet, gaussian_subtraction
from ipsw9.seismic.stransform import stransform2d

__all__ = ["GAUSSIAN_LIKE", "NOISE_PATCH", "chapter_claims", "chapter_headline", "figure_claims",
           "gaussian_r2", "pseudosection_agreement", "repick_share", "spectrum_smoothness"]

#: Figure 3.2's "smooth, Gaussian-like" peaks: the chapter's ``n_peaks`` fitted Gaussians
#: explain at least this share of the median sampled pixel's spectrum (R^2, :func:`gaussian_r2`).
GAUSSIAN_LIKE = 0.75
#: side (samples, traces) of the white-noise image whose local spectra are the smoothness null
NOISE_PATCH = 256


def _rate_ci(row: Mapping[str, Any], key: str) -> str:
    """``row[key]`` as a percentage with its interval: "22% [13%, 34%]"."""
    return f"{row[key]:.0%} [{row[key + '_ci_low']:.0%}, {row[key + '_ci_high']:.0%}]"


def gaussian_r2(spectra: np.ndarray, ky: np.ndarray, kx: np.ndarray, n_peaks: int, *,
                gamma: float) -> tuple[np.ndarray, PeakSet]:
    """How Gaussian each local spectrum is: R^2 of the chapter's ``n_peaks`` fitted Gaussians.

    ``spectra`` (npix, nky, nkx) amplitude spectra on voices ``ky``, ``kx`` (cycles/sample);
    the peaks are picked by :func:`ipsw9.seismic.peaks.gaussian_subtraction` (section 3.4) and
    their model ``M = sum_j A_j [g_j(k - k_j) + g_j(k + k_j)]`` (each pick with its mirror)
    scored as ``1 - sum (S - M)^2 / sum (S - mean S)^2`` per pixel (the subtraction's own
    clipped residual would forgive every overshoot).  Returns R^2 and the picks.
    """
    S = np.asarray(spectra, dtype=float)
    ky, kx = np.asarray(ky, float), np.asarray(kx, float)
    picks = gaussian_subtraction(S, ky, kx, n_peaks, gamma=gamma, chunk=max(1, S.shape[0]))
    model = np.zeros_like(S)
    for j in range(picks.ky.shape[1]):       # a handful of picks, vectorised over pixels
        a, k0y, k0x, sig = (getattr(picks, f)[:, j] for f in ("amplitude", "ky", "kx", "sigma"))

        def g(k: np.ndarray, k0: np.ndarray, sig: np.ndarray = sig) -> np.ndarray:
            return np.exp(-0.5 * ((k[None, :] - k0[:, None]) / sig[:, None]) ** 2)

        model += a[:, None, None] * (g(ky, k0y)[:, :, None] * g(kx, k0x)[:, None, :]
                                     + g(ky, -k0y)[:, :, None] * g(kx, -k0x)[:, None, :])
    spread = np.square(S - S.mean((1, 2), keepdims=True)).sum((1, 2))
    r2 = 1.0 - np.square(S - model).sum((1, 2)) / np.where(spread > 0, spread, 1.0)
    return r2, picks


def repick_share(picks: PeakSet) -> float:
    """Share of pixels where a later pick lies within one fitted width (``sigma``) of an
    earlier pick or of its mirror ``-k``: the subtraction did not expose a new peak there."""
    ky, kx, sig = picks.ky, picks.kx, picks.sigma
    repicked = np.zeros(ky.shape[0], dtype=bool)
    for i in range(1, ky.shape[1]):          # a handful of ranks, vectorised over pixels
        for j in range(i):
            d = np.minimum(np.hypot(ky[:, i] - ky[:, j], kx[:, i] - kx[:, j]),
                           np.hypot(ky[:, i] + ky[:, j], kx[:, i] + kx[:, j]))
            repicked |= d < sig[:, j]
    return float(repicked.mean())


def spectrum_smoothness(cube, n_peaks: int, *, n_pixels: int = 256, seed: int = 0
                        ) -> dict[str, Any]:
    """Figures 3.2-3.3's numbers over the section: :func:`gaussian_r2` and
    :func:`repick_share` at ``n_pixels`` pixels drawn (seeded, without replacement) from
    ``cube`` (:class:`ipsw9.seismic.stransform.STCube`), and the same R^2 at as many pixels
    of a white-noise image (:data:`NOISE_PATCH` square, or the section's shape if smaller)
    transformed with the cube's gamma on its voices rounded to the noise image's DFT grid.

    White noise has no smooth spectrum of its own, so a Gaussian-like R^2 on noise is the
    transform's doing (its Gaussian windows), which is what the chapter conjectures.
    Returns ``data_r2``, ``noise_r2`` (per pixel), ``repick_share``, ``n_pixels``,
    ``n_peaks``, ``noise_shape``.
    """
    _, _, ny, nx = cube.shape
    gamma = float(cube.meta["gamma"])
    rng = np.random.default_rng(seed)
    n = int(min(n_pixels, ny * nx))
    flat = rng.choice(ny * nx, size=n, replace=False)
    spectra = np.stack([cube.pixel(int(f // nx), int(f % nx)) for f in flat])
    data_r2, picks = gaussian_r2(spectra, cube.ky_cps, cube.kx_cps, n_peaks, gamma=gamma)
    py, px = min(ny, NOISE_PATCH), min(nx, NOISE_PATCH)
    kyi = np.unique(np.round(cube.ky_cps * py).astype(np.int64))
    kxi = np.unique(np.round(cube.kx_cps * px).astype(np.int64))
    noise = rng.standard_normal((py, px))
    at = rng.choice(py * px, size=min(n, py * px), replace=False)
    ys, xs = at // px, at % px
    # one ky row of voices at a time: only the drawn pixels of each voice are kept
    amp = np.concatenate([np.abs(stransform2d(noise, [k], kxi, gamma))[:, :, ys, xs]
                          for k in kyi], axis=0)
    noise_r2, _ = gaussian_r2(np.moveaxis(amp, -1, 0), kyi / py, kxi / px, n_peaks,
                                    gamma=gamma)
    return {"data_r2": data_r2.tolist(), "noise_r2": noise_r2.tolist(),
            "repick_share": repick_share(picks), "n_pixels": n, "n_peaks": int(n_peaks),
            "noise_shape": [py, px]}


def figure_claims(smoothness: Mapping[str, Any], example: Mapping[str, Any],
                  methods: pd.DataFrame, *, data: str) -> list[Claim]:
    """Rows ``fig-3.2`` and ``fig-3.3``.

    ``fig-3.2`` (a typical local spectrum; section 3.4: its peaks are smooth and Gaussian-like,
    "a reflection of the redundancy in the S-transform"): ``reproduced`` when the median
    :func:`gaussian_r2` is at least :data:`GAUSSIAN_LIKE` both on the section and on white
    noise (so the transform makes it so), ``contradicted`` otherwise (the evidence says which
    part fails; on synthetic data a section that is not Gaussian-like says only something about
    the generator: ``not_testable``).  Value: the section's median R^2.

    ``fig-3.3`` (subtracting the fitted Gaussian exposes the next peak, "high peaks shadowed by
    adjacent higher peaks"): on the planted spectra of ``peak_methods.parquet`` the
    subtraction's secondary-peak recall against the plain local maxima ranked by height
    (``derivative_2d``, no subtraction): ``reproduced`` when its Wilson interval lies above
    theirs, ``contradicted`` when its recall is not higher, ``conditional`` between.  The
    example pixel's residual energy after each pick (the figure's panels) and the section's
    :func:`repick_share` are in the evidence.  Value: the subtraction's secondary recall.
    """
    rows = []
    d = float(np.median(smoothness["data_r2"]))
    z = float(np.median(smoothness["noise_r2"]))
    k, n = smoothness["n_peaks"], smoothness["n_pixels"]
    both = d >= GAUSSIAN_LIKE and z >= GAUSSIAN_LIKE
    why = ("" if both else
           ": the section's spectra are not Gaussian-like" if d < GAUSSIAN_LIKE else
           ": Gaussian-like on the section but not on noise, so the smoothness is the data's, "
           "not the transform's")
    verdict = ("reproduced" if both else
               "not_testable" if d < GAUSSIAN_LIKE and data == "synthetic" else "contradicted")
    rows.append(Claim(
        "fig-3.2", "3.2, 3.4",
        "Figure 3.2: a typical local spectrum; its peaks are smooth and Gaussian-like, "
        "apparently a reflection of the S-transform's redundancy rather than of the data.",
        f"The {k} Gaussians picked by subtraction (each with its mirror) explain a median "
        f"R^2 = {d:.2f} of the local spectrum at {n} pixels of the section and {z:.2f} at as "
        f"many pixels of a {smoothness['noise_shape'][0]} x {smoothness['noise_shape'][1]} "
        f"white-noise image on the same voices (rule: at least {GAUSSIAN_LIKE:g} on both)"
        f"{why}.", verdict, data, value=d, n_trials=int(n)))

    m = methods.set_index("method")
    if {"gaussian_subtraction", "derivative_2d"} <= set(m.index):
        sub, loc = m.loc["gaussian_subtraction"], m.loc["derivative_2d"]
        res = [np.square(np.asarray(r, float)).sum() for r in example["residuals"]]
        steps = ", ".join(f"{r / res[0]:.1%}" for r in res[1:])
        above = bool(sub["secondary_recall_ci_low"] > loc["secondary_recall_ci_high"])
        higher = bool(sub["secondary_recall"] > loc["secondary_recall"])
        rows.append(Claim(
            "fig-3.3", "3.4",
            "Figure 3.3: subtracting a Gaussian fitted at the highest peak exposes the next "
            "one, also a peak shadowed by an adjacent higher one; repeated, the major peaks "
            "are found in turn (in mirror pairs).",
            f"Planted spectra ({int(sub['n_spectra'])}, secondary peak 1.5-3 widths from the "
            f"dominant): secondary found by subtraction in {_rate_ci(sub, 'secondary_recall')}, "
            f"by local maxima ranked by height {_rate_ci(loc, 'secondary_recall')}. "
            f"The figure's pixel keeps {steps} of its energy after each pick; over "
            f"{smoothness['n_pixels']} pixels a later pick lands within a fitted width of an "
            f"earlier one at {smoothness['repick_share']:.1%}.",
            "reproduced" if above else ("conditional" if higher else "contradicted"), data,
            value=float(sub["secondary_recall"]), ci_low=float(sub["secondary_recall_ci_low"]),
            ci_high=float(sub["secondary_recall_ci_high"]), n_trials=int(sub["n_spectra"])))
    return rows


def pseudosection_agreement(classes: np.ndarray, units: np.ndarray, image: np.ndarray,
                            seeds: Sequence[int] = (0, 1, 2, 3, 4)) -> dict[str, Any]:
    """ARI of the pseudosection and of a trace-attribute k-means baseline against the units.

    ``classes`` (Ny, Nx) the pipeline's k-means classes of the peak features; ``units`` (Ny, Nx)
    planted unit labels; the baseline clusters the robust-scaled trace attributes of ``image``
    into as many classes, once per seed.  Returns ``ari_spectral``, ``ari_trace`` (per seed),
    ``n_classes``.
    """
    # scikit-learn here, not at import: the chapter's summary job imports this module too.
    from sklearn.cluster import KMeans
    from sklearn.metrics import adjusted_rand_score

    k = int(np.unique(classes).size)
    f = trace_attributes(image)
    med, scale = robust_scale(f)
    X = ((f - med) / scale).reshape(f.shape[0], -1).T
    truth = np.asarray(units).ravel()
    ari_trace = [float(adjusted_rand_score(truth, KMeans(k, n_init=4, random_state=s)
                                           .fit_predict(X))) for s in seeds]
    return {"ari_spectral": float(adjusted_rand_score(truth, np.asarray(classes).ravel())),
            "ari_trace": ari_trace, "n_classes": k}


def open_goal_claims(denoise: pd.DataFrame, transforms: pd.DataFrame) -> list[Claim]:
    """Rows for the chapter's open goals (issue 16): section 3.2's SNR goal and the tools of
    3.5-3.6, from ``denoise.parquet`` and ``transform_comparison.parquet``.  Both experiments
    run on seeded synthetic sections that carry none of the chapter's numbers, so they decide
    the claims (``data = synthetic`` whatever the section of the run)."""
    rows = []
    st = denoise[denoise["method"] == "st_peaks"].sort_values("snr_in_db")
    beats = (st["diff_vs_best_baseline_ci_low"] > 0).to_numpy()
    loses = (st["diff_vs_best_baseline_ci_high"] < 0).to_numpy()
    mid = st.iloc[len(st) // 2]
    rows.append(Claim(
        "3.2-snr-goal", "3.2",
        "The local spectra can improve the section's signal-to-noise ratio (the chapter's goal).",
        f"S-transform restricted to each pixel's retained peaks, parameters calibrated on separate "
        f"seeds: gain {mid['gain_db']:.1f} dB at {mid['snr_in_db']:g} dB input, "
        f"{mid['diff_vs_best_baseline_db']:+.1f} dB against the best of f-k, wavelet and curvelet "
        f"thresholds; ahead (95 % CI above 0) at {int(beats.sum())} of {len(st)} input SNRs, "
        f"behind at {int(loses.sum())}; robustness: share of SNRs where it is ahead.",
        "reproduced" if beats.all() else ("conditional" if beats.any() else "contradicted"),
        "synthetic", value=float(mid["gain_db"]), ci_low=float(mid["gain_db_ci_low"]),
        ci_high=float(mid["gain_db_ci_high"]), robustness=float(beats.mean()),
        n_trials=int(mid["n_seeds"])))
    t = transforms.set_index("transform")
    ref = t.loc["stransform"]
    scores = ("dominant_found", "secondary_recall", "boundary_f1")
    alt = [n for n in ("gabor", "morlet") if n in t.index]
    better = {n: [s for s in scores if t.loc[n, s] > ref[s]] for n in alt}
    best = max(alt, key=lambda n: t.loc[n, "secondary_recall"])
    rows.append(Claim(
        "3.5-directional", "3.5-3.6",
        "Localised Fourier (Gabor) and directional wavelet tools apply directly to the problem.",
        "Same peak picker and layer detector on each cube: "
        + "; ".join(f"{n} better than the S-transform on {', '.join(b) or 'none'}"
                    for n, b in better.items())
        + f" (secondary recall {t.loc[best, 'secondary_recall']:.2f} vs "
          f"{ref['secondary_recall']:.2f}; layer F1 {t.loc[best, 'boundary_f1']:.2f} vs "
          f"{ref['boundary_f1']:.2f}).",
        "reproduced" if any(len(b) == len(scores) for b in better.values())
        else ("conditional" if any(better.values()) else "contradicted"),
        "synthetic", value=float(t.loc[best, "secondary_recall"]),
        ci_low=float(t.loc[best, "secondary_recall_ci_low"]),
        ci_high=float(t.loc[best, "secondary_recall_ci_high"]),
        n_trials=int(t.loc[best, "n_spectra"])))
    if "dost" in t.index:
        d = t.loc["dost"]
        small, agrees = d["storage_ratio"] < 0.01, d["dominant_agreement"] >= 0.9
        rows.append(Claim(
            "3.6-dost", "3.6",
            "A fast, non-redundant analogue of the S-transform (the DOST) would do the job.",
            f"DOST: {d['storage_ratio']:.4f} of the cube's values with an exact inverse, but its "
            f"dominant peak agrees with the S-transform's at {d['dominant_agreement']:.0%} of "
            f"pixels and its layer F1 is {d['boundary_f1']:.2f} (S-transform "
            f"{ref['boundary_f1']:.2f}): its octave bands are too coarse for peak picking.",
            "reproduced" if small and agrees else ("conditional" if small else "contradicted"),
            "synthetic", value=float(d["dominant_agreement"]), n_trials=int(d["n_spectra"])))
    return rows


def chapter_claims(methods: pd.DataFrame, layers: Mapping[str, Any], sparse: Mapping[str, Any],
                   agreement: Mapping[str, Any] | None, *, data: str,
                   denoise: pd.DataFrame | None = None, transforms: pd.DataFrame | None = None,
                   smoothness: Mapping[str, Any] | None = None,
                   example: Mapping[str, Any] | None = None,
                   alpha: float = 0.05) -> pd.DataFrame:
    """The ledger rows of chapter 3 (sections 3.2-3.9); with ``denoise`` and ``transforms``,
    also those of its open goals (:func:`open_goal_claims`); with ``smoothness``
    (:func:`spectrum_smoothness`) and ``example`` (``peaks_example.json``), those of Figures
    3.2 and 3.3 (:func:`figure_claims`)."""
    rows: list[Claim] = []
    if denoise is not None and transforms is not None:
        rows += open_goal_claims(denoise, transforms)
    if smoothness is not None and example is not None:
        rows += figure_claims(smoothness, example, methods, data=data)
    m = methods.set_index("method")

    # ---- 3.4: Gaussian subtraction, chosen over the other peak methods
    if "gaussian_subtraction" in m.index:
        sub = m.loc["gaussian_subtraction"]
        others = m.drop(index=["gaussian_subtraction", "pick_gaus1_literal"], errors="ignore")
        best_other = others["dominant_found"].idxmax()
        beats = bool(sub["dominant_found_ci_low"] > others["dominant_found_ci_high"].max())
        ties = bool(sub["dominant_found"] >= others["dominant_found"].max())
        rows.append(Claim(
            "3.4-subtraction", "3.4",
            "Gaussian subtraction is the peak-finding method to use (1-D slices, 2-D "
            "derivatives, least squares and k-means were tried and set aside).",
            f"Planted spectra ({int(sub['n_spectra'])}): subtraction finds the dominant peak in "
            f"{_rate_ci(sub, 'dominant_found')}; best other, {best_other}, "
            f"{others.loc[best_other, 'dominant_found']:.0%}.",
            "reproduced" if beats else ("conditional" if ties else "contradicted"), data,
            value=float(sub["dominant_found"]), ci_low=float(sub["dominant_found_ci_low"]),
            ci_high=float(sub["dominant_found_ci_high"]), n_trials=int(sub["n_spectra"])))
        if "lsq_gaussians" in m.index:
            ratio = float(m.loc["lsq_gaussians", "us_per_pixel"] / sub["us_per_pixel"])
            rows.append(Claim(
                "3.4-lsq-cost", "3.4",
                "Least squares over a sum of Gaussians failed because of its computational cost.",
                # The ratio itself is a wall-clock measurement (it differs run to run), so the
                # ledger records only the side of 10x it falls on; the number is in
                # peak_methods_timing.parquet, keeping claims.parquet byte-identical across runs.
                "Time per pixel, least squares / subtraction: "
                f"{'more' if ratio > 10 else 'less'} than 10x (this run's ratio is in "
                "peak_methods_timing.parquet).",
                "reproduced" if ratio > 10 else "contradicted", data,
                n_trials=int(m.loc["lsq_gaussians", "n_spectra"])))
        if "slices_1d" in m.index:
            fs, fsub = m.loc["slices_1d", "false_peaks_per_spectrum"], sub[
                "false_peaks_per_spectrum"]
            rows.append(Claim(
                "3.4-slices-duplicate", "3.4",
                "1-D slices find the same 2-D peak several times.",
                f"False peaks per spectrum: slices {fs:.2f}, subtraction {fsub:.2f}.",
                "reproduced" if fs > fsub else "contradicted", data, value=float(fs),
                n_trials=int(m.loc["slices_1d", "n_spectra"])))

    # ---- the appendix's code, literally, against its corrected reading
    if {"pick_gaus1", "pick_gaus1_literal"} <= set(m.index):
        lit, cor = m.loc["pick_gaus1_literal"], m.loc["pick_gaus1"]
        rows.append(Claim(
            "3.9-appendix-pick", "3.9",
            "The appendix's MATLAB pick/gaus1 removes each picked peak (and its mirror).",
            f"Ported literally it centres each window one grid step off the peak: secondary "
            f"peak found in {lit['secondary_recall']:.0%} of planted spectra against "
            f"{cor['secondary_recall']:.0%} for the corrected pick_gaus1, "
            f"{lit['false_peaks_per_spectrum']:.2f} vs {cor['false_peaks_per_spectrum']:.2f} "
            "false peaks per spectrum (value: literal secondary recall).",
            "explained" if lit["secondary_recall"] < cor["secondary_recall"] else "reproduced",
            data, value=float(lit["secondary_recall"]),
            ci_low=float(lit["secondary_recall_ci_low"]),
            ci_high=float(lit["secondary_recall_ci_high"]), n_trials=int(lit["n_spectra"])))

    # ---- 3.5: edges from the local spectra (the chapter's idea) against trace attributes
    sc = layers.get("scores_by_features")
    if sc:
        f1 = {k: v["f1"] for k, v in sc.items()}
        spectral_better = f1.get("spectral", 0) > f1.get("trace", 0)
        rows.append(Claim(
            "3.5-spectral-edges", "3.5",
            "Spectral peak attributes of the local spectra locate layer boundaries (the "
            "chapter's issue 2, left undone at the workshop).",
            f"F1 against the planted boundaries: spectral attributes alone (the chapter's idea) "
            f"{f1.get('spectral', float('nan')):.3f}, plain trace attributes (baseline) "
            f"{f1.get('trace', float('nan')):.3f}, combined {f1.get('combined', float('nan')):.3f}"
            " (value: spectral).",
            "reproduced" if spectral_better else "contradicted", data,
            value=f1.get("spectral"), n_trials=int(sc["spectral"]["n_true"])))
    elif "scores" not in layers:
        rows.append(Claim(
            "3.5-spectral-edges", "3.5",
            "Spectral peak attributes of the local spectra locate layer boundaries.",
            "No planted boundaries in these data.", "not_testable", data, n_trials=0))

    # ---- 3.5: lateral continuity of the attributes against phase-randomised surrogates
    n_sur = int(layers.get("n_surrogates", 0))
    p = np.asarray(layers.get("correlation_pvalue", [[np.nan]]), float)
    floor = 1.0 / (n_sur + 1)
    attainable = floor <= alpha
    rows.append(Claim(
        "3.5-continuity", "3.5",
        "Layers are laterally continuous in the spectral attributes.",
        f"Neighbour correlation of the attributes against {n_sur} phase-randomised surrogates "
        "(same amplitude spectrum, so exactly the data's 2-D autocorrelation; only the phase "
        f"alignment is removed): smallest p = {np.nanmin(p):.3f}; with {n_sur} surrogates p "
        f"cannot go below {floor:.3f}" + ("" if attainable else f" > {alpha:g}, so the test "
                                          "cannot reject") + ".",
        ("reproduced" if np.nanmin(p) <= alpha else "contradicted") if attainable
        else "not_testable", data, value=float(np.nanmin(p)), n_trials=n_sur))

    # ---- 3.6: the band-limited (non-redundant) transform
    if sparse:
        err = float(sparse["max_relative_amplitude_difference"])
        red = float(sparse["redundancy_ratio"])
        rows.append(Claim(
            "3.6-band-limited", "3.6",
            "A band-limited, non-redundant S-transform would cut the transform's redundancy "
            "at little loss.",
            f"Coarse (band-limited) voices hold {red:.1f}x fewer samples; interpolated back "
            f"to the full grid the amplitude differs by at most {err:.1%} (value) and the "
            f"dominant peak agrees within half a step at "
            f"{sparse['dominant_agreement_within_half_step']:.1%} of pixels (its speed, a "
            "wall-clock measurement, is in the sparse step's sparse.json, not in the ledger).",
            # the verdict is on memory and accuracy; the timing is not judged (it depends on
            # the machine's load) and stays out of the ledger so that it is byte-identical
            "reproduced" if red > 1 and err < 0.05 else "contradicted", data, value=err))

    # ---- 3.2 / 3.7: the pseudosection classifies the geology
    if agreement is not None:
        base = np.asarray(agreement["ari_trace"], float)
        a = float(agreement["ari_spectral"])
        frac = float(np.mean(a > base))
        rows.append(Claim(
            "3.2-pseudosection", "3.2, 3.7",
            "Classifying each pixel by its spectral peaks gives an enhanced pseudosection.",
            f"Adjusted Rand index against the planted units: spectral pseudosection {a:.3f}; "
            f"k-means of trace attributes ({agreement['n_classes']} classes) "
            f"{base.min():.3f}-{base.max():.3f} over {base.size} seeds; robustness: share of "
            "baseline seeds it beats.",
            "reproduced" if frac == 1 else ("conditional" if frac > 0 else "contradicted"),
            data, value=a, robustness=frac, n_trials=int(base.size)))
    else:
        rows.append(Claim(
            "3.2-pseudosection", "3.2, 3.7",
            "Classifying each pixel by its spectral peaks gives an enhanced pseudosection.",
            "No planted units in these data to score the classes against.",
            "not_testable", data, n_trials=0))

    # ---- open
    rows.append(Claim(
        "3.7-back-to-seismic", "3.7",
        "Open: what the enhanced pseudosection means for interpretation of real seismic.",
        "Not computable without interpreted real sections.", "open", data, n_trials=0))
    return ledger(rows)
