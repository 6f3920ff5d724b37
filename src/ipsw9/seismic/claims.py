"""Chapter 3's claims ledger (see :mod:`ipsw9.claims`), built from the chapter's outputs.

New here: :func:`pseudosection_agreement`, the adjusted Rand index of the spectral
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
from sklearn.cluster import KMeans
from sklearn.metrics import adjusted_rand_score

from ipsw9.claims import Claim, ledger
from ipsw9.seismic.layers import robust_scale, trace_attributes

__all__ = ["chapter_claims", "chapter_headline", "pseudosection_agreement"]


def pseudosection_agreement(classes: np.ndarray, units: np.ndarray, image: np.ndarray,
                            seeds: Sequence[int] = (0, 1, 2, 3, 4)) -> dict[str, Any]:
    """ARI of the pseudosection and of a trace-attribute k-means baseline against the units.

    ``classes`` (Ny, Nx) the pipeline's k-means classes of the peak features; ``units`` (Ny, Nx)
    planted unit labels; the baseline clusters the robust-scaled trace attributes of ``image``
    into as many classes, once per seed.  Returns ``ari_spectral``, ``ari_trace`` (per seed),
    ``n_classes``.
    """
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
                   alpha: float = 0.05) -> pd.DataFrame:
    """The ledger rows of chapter 3 (sections 3.2-3.9); with ``denoise`` and ``transforms``,
    also those of its open goals (:func:`open_goal_claims`)."""
    rows: list[Claim] = []
    if denoise is not None and transforms is not None:
        rows += open_goal_claims(denoise, transforms)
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
            f"{sub['dominant_found']:.0%} [{sub['dominant_found_ci_low']:.0%}, "
            f"{sub['dominant_found_ci_high']:.0%}]; best other, {best_other}, "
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


def chapter_headline(meta: Mapping[str, Any], cube: Mapping[str, Any], methods: pd.DataFrame,
                     layers: Mapping[str, Any], sparse: Mapping[str, Any]) -> dict[str, Any]:
    """``summary.json``'s headline: section, voices, the peak methods' recovery rates, the layer
    test and the band-limited comparison (no timings: they differ run to run)."""
    m = methods.set_index("method")
    la, sp = layers, sparse
    return {
        "image_shape": meta["shape"], "source": meta["source"],
        "voices": cube["shape"][0] * cube["shape"][1], "n_tiles": len(cube["tiles"]),
        "gamma": cube["gamma"],
        "peak_methods": {
            k: {"dominant_found": float(r["dominant_found"]),
                "secondary_recall": float(r["secondary_recall"])}
            for k, r in m.iterrows()},
        "subtraction_secondary_recall": float(m.loc["gaussian_subtraction", "secondary_recall"]),
        "boundary_fraction": la["boundary_fraction"],
        "boundary_scores": la.get("scores"),
        "boundary_f1_by_features": ({k: v["f1"] for k, v in la["scores_by_features"].items()}
                                    if "scores_by_features" in la else None),
        "lateral_correlation_z_lag4_wavenumber": la["correlation_z"][0][
            la["lags"].index(4)] if 4 in la["lags"] else None,
        "sparse_redundancy_ratio": sp["redundancy_ratio"],
        "sparse_dominant_agreement_within_one_step": sp["dominant_agreement_within_one_step"],
    }
