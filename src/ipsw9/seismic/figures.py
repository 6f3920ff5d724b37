"""Figures of the seismic chapter (proceedings Figures 3.2 and 3.3, and the chapter's issues).

Each function takes the numbers the compute steps wrote and returns a Figure; nothing here
computes the chapter's science (no transform, pick, fit or test).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ipsw9.plotting import plt
from ipsw9.seismic.compare_transforms import TRANSFORM_LABELS, transform_verdict
from ipsw9.seismic.denoise import METHOD_LABELS, denoise_verdict

__all__ = ["comparison_region", "denoise_figure", "layers_figure", "local_spectrum_figure",
           "peak_methods_figure", "pseudosection_figure", "sparse_figure", "subtraction_figure",
           "transform_comparison_figure"]


def local_spectrum_figure(example: Mapping[str, Any], *, sample_interval: float,
                          sample_unit: str, kind: str) -> plt.Figure:
    """Figure 3.2: one pixel's local spectrum |S| on the full plane (``S[-k] = conj S[k]``)
    and its profile over ky.  ``example`` is the peaks step's ``peaks_example.json``."""
    spec = np.asarray(example["residuals"][0])
    ky, kx = np.asarray(example["ky"]), np.asarray(example["kx"])
    y0, x0 = example["pixel"]
    ny, nx = example["image_shape"]
    unit = "Hz" if sample_unit == "s" else "1/m"
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    # The half plane kx >= 0 and its mirror |S(-k)| = |S(k)| (real image).
    im = ax[0].pcolormesh(kx, ky, spec, shading="nearest", cmap="viridis")
    ax[0].pcolormesh(-kx[::-1], -ky[::-1], spec[::-1, ::-1], shading="nearest", cmap="viridis",
                     vmin=im.norm.vmin, vmax=im.norm.vmax)
    ax[0].set(xlabel="kx (cycles/trace)", ylabel="ky (cycles/sample)",
              title=f"local spectrum |S| at pixel ({y0}, {x0})")
    ax[0].locator_params(axis="x", nbins=5)
    fig.colorbar(im, ax=ax[0], label="|S| (image amplitude units)")
    ax[1].plot(ky / sample_interval, spec.max(axis=1), "k.-")
    ax[1].set(xlabel=f"ky ({unit})", ylabel="max over kx of |S|", title="profile over ky")
    fig.suptitle(f"Proceedings Figure 3.2 reproduced: a local spectrum, eq. (3.1), gamma = "
                 f"{example['gamma']:g} ({kind}, {ny} x {nx}; {ky.size} x {kx.size} voices)",
                 fontsize=10)
    return fig


def subtraction_figure(example: Mapping[str, Any], *, kind: str) -> plt.Figure:
    """Figure 3.3: the Gaussian-subtraction sequence at the example pixel (residual before each
    pick and at the end, the picks marked)."""
    res = [np.asarray(r) for r in example["residuals"]]
    ky, kx = np.asarray(example["ky"]), np.asarray(example["kx"])
    pk_y, pk_x = example["picks"]["ky"], example["picks"]["kx"]
    n_peaks = len(pk_y)
    y0, x0 = example["pixel"]
    fig, axes = plt.subplots(1, len(res), figsize=(2.6 * len(res), 3.3), sharey=True,
                             constrained_layout=True)
    vmax = float(res[0].max())
    im = None
    for j, (axj, r) in enumerate(zip(axes, res)):
        im = axj.pcolormesh(kx, ky, r, shading="nearest", vmin=0, vmax=vmax, cmap="viridis")
        if j < n_peaks:
            axj.plot(pk_x[j], pk_y[j], "r+", ms=10)
        axj.set(title="spectrum" if j == 0 else f"after {j} peak{'s' * (j > 1)}",
                xlabel="kx (c/trace)")
    axes[0].set_ylabel("ky (cycles/sample)")
    fig.colorbar(im, ax=list(axes), fraction=0.02, label="residual |S|")
    fig.suptitle(f"Proceedings Figure 3.3 reproduced: Gaussian subtraction at pixel ({y0}, {x0}),"
                 f" red + = picked peak, removed with its mirror -k ({kind})", fontsize=10)
    return fig


def peak_methods_figure(df: pd.DataFrame) -> plt.Figure:
    """Section 3.4's comparison: recovery rates (Wilson 95% CI) and cost per pixel of each
    method; ``df`` is ``peak_methods.parquet`` joined with its timing table on ``method``."""
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8), constrained_layout=True)
    x = np.arange(len(df))
    for off, col, lab in ((-0.2, "dominant_found", "dominant found"),
                          (0.2, "secondary_recall", "secondary found")):
        err = np.vstack([df[col] - df[f"{col}_ci_low"], df[f"{col}_ci_high"] - df[col]])
        ax[0].bar(x + off, df[col], 0.4, yerr=err, capsize=2, label=lab)
    ax[0].set_xticks(x, df["method"], rotation=30, ha="right")
    ax[0].set(ylim=(0, 1.15), ylabel="fraction of spectra",
              title="planted peaks recovered (Wilson 95% CI)")
    ax[0].legend(fontsize=7, loc="upper right", ncol=2)
    ax[1].bar(x, df["us_per_pixel"])
    ax[1].set_yscale("log")
    ax[1].set_xticks(x, df["method"], rotation=30, ha="right")
    ax[1].set(ylabel="microseconds per pixel", title="cost per local spectrum")
    sub = df.set_index("method").loc["gaussian_subtraction"]
    fig.suptitle(f"Section 3.4's peak methods on {int(sub['n_spectra'])} synthetic planted local"
                 f" spectra (3 plane waves each): subtraction finds the dominant peak in "
                 f"{sub['dominant_found']:.0%}, the secondary in {sub['secondary_recall']:.0%}, "
                 f"at {sub['us_per_pixel']:.0f} us/pixel", fontsize=9)
    return fig


def pseudosection_figure(image: np.ndarray, attributes: np.ndarray, classes: np.ndarray,
                         meta: Mapping[str, Any], *, kind: str) -> plt.Figure:
    """Section, dominant |k|, dominant dip, A2/A1 and the k-means classes, one panel each.

    ``attributes`` is :func:`~ipsw9.seismic.layers.attribute_maps` ``(4, Ny, Nx)`` (|k_1|,
    dip_1, log A_1, A_2/A_1); ``meta`` is ``image.json`` (axes).
    """
    ny, nx = image.shape
    n_cls = int(classes.max()) + 1
    y0, x0 = meta["y_start"], meta["x_start"]
    ext = [x0, x0 + nx * meta["trace_spacing"], y0 + ny * meta["sample_interval"], y0]
    yl = "time (s)" if meta["sample_unit"] == "s" else "depth (m)"
    panels = [
        (image, "section", "gray", None),
        (attributes[0], "dominant |k| (cycles/sample)", "viridis", None),
        (attributes[1], "dominant dip (deg, pixel units)", "coolwarm", (-45, 45)),
        (attributes[3], "secondary / dominant amplitude", "magma", (0, 1)),
        (classes, f"k-means classes ({n_cls}, ordered by dominant |k|)",
         plt.get_cmap("tab10" if n_cls <= 10 else "viridis", n_cls), (-0.5, n_cls - 0.5)),
    ]
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 2.2 * len(panels)), sharex=True,
                             constrained_layout=True)
    for axj, (arr, title, cmap, lim) in zip(axes, panels):
        v = np.percentile(np.abs(arr), 99) if title == "section" else None
        kw = {"vmin": -v, "vmax": v} if v else ({"vmin": lim[0], "vmax": lim[1]} if lim else {})
        im = axj.imshow(arr, aspect="auto", cmap=cmap, extent=ext, interpolation="nearest", **kw)
        axj.set(title=title, ylabel=yl)
        axj.grid(False)
        cb = fig.colorbar(im, ax=axj, fraction=0.03)
        if arr is classes:
            cb.set_ticks(range(n_cls))
    axes[-1].set_xlabel("distance (m)")
    fig.suptitle(f"Pseudosection (sections 3.2, 3.4) of the {kind} ({ny} x {nx}): peak attributes"
                 f" and k-means classes", fontsize=10)
    return fig


def layers_figure(image: np.ndarray, contrast: np.ndarray, boundaries: np.ndarray,
                  stats: Mapping[str, Any], truth: np.ndarray | None, *, kind: str
                  ) -> plt.Figure:
    """Section 3.5: the section (with planted boundaries), the chosen attribute contrast, the
    detected boundaries and the pixel-to-pixel correlations against the surrogates (``stats``
    is ``layers.json``)."""
    chosen = stats["features"]
    lags = stats["lags"]
    corr = np.asarray(stats["correlation"])
    mean = np.asarray(stats["correlation_null_mean"])
    sd = np.asarray(stats["correlation_null_sd"])
    fig, axes = plt.subplots(2, 2, figsize=(13, 7.5), constrained_layout=True)
    v = np.percentile(np.abs(image), 99)
    axes[0, 0].imshow(image, cmap="gray", aspect="auto", vmin=-v, vmax=v)
    axes[0, 0].set_title("section" + (" with planted boundaries (red)" if truth is not None else ""))
    if truth is not None:
        axes[0, 0].contour(truth, [0.5], colors="r", linewidths=0.6)
    im = axes[0, 1].imshow(contrast, aspect="auto", cmap="magma")
    axes[0, 1].set_title(f"{chosen} attribute contrast E (null 95%: "
                         f"{stats['null_contrast_q95']:.2f})")
    fig.colorbar(im, ax=axes[0, 1], fraction=0.03, label="E (robust SDs of the attributes)")
    axes[1, 0].imshow(image, cmap="gray", aspect="auto", vmin=-v, vmax=v)
    yy, xx = np.nonzero(boundaries)
    # Thousands of dots over a raster image: rasterized in the SVG twin (one embedded image,
    # not an element a dot; F3: the figure saved in 1.25-1.37 CPU s against 1.82-1.94, its
    # SVG 1.1 MB against 3.3); the PNG is the same bytes (tests/seismic/test_figures.py).
    axes[1, 0].plot(xx, yy, ".", color="yellow", ms=1.5, rasterized=True)
    ttl = f"{chosen} boundaries (p <= {stats['alpha']})"
    if "scores" in stats:
        sc, by = stats["scores"], stats["scores_by_features"]
        ttl += (f": P={sc['precision']:.2f} R={sc['recall']:.2f} F1={sc['f1']:.2f}\n"
                f"F1 spectral {by['spectral']['f1']:.2f}, trace {by['trace']['f1']:.2f}, "
                f"combined {by['combined']['f1']:.2f}")
    axes[1, 0].set_title(ttl)
    for i, name in enumerate(stats["attributes"]):
        line = axes[1, 1].plot(lags, corr[i], "o-", label=name)[0]
        axes[1, 1].fill_between(lags, mean[i] - 2 * sd[i], mean[i] + 2 * sd[i],
                                color=line.get_color(), alpha=0.15)
    axes[1, 1].set(xscale="log", xlabel="lag (traces)", ylabel="correlation",
                   title="pixel-to-pixel correlation: data (lines) vs surrogates (+-2 sd)")
    axes[1, 1].legend(fontsize=7)
    for axj in axes.ravel()[:3]:
        axj.grid(False)
        axj.set(xlabel="trace", ylabel="sample (row)")
    scored = ("planted boundaries known" if truth is not None
              else "no boundary truth: not scored")
    fig.suptitle(f"Layer/edge detection (section 3.5, the chapter's issue 2) against "
                 f"{stats['n_surrogates']} phase-randomised surrogates ({kind}, {scored})",
                 fontsize=10)
    return fig


def sparse_figure(dominant: np.ndarray, stats: Mapping[str, Any], timing: Mapping[str, Any],
                  *, kind: str) -> plt.Figure:
    """Section 3.6: the dominant |k| of the full cube and of the band-limited voices and their
    difference in ky steps.  ``dominant`` is ``sparse_dominant.npy`` ``(5, Ny, Nx)``: full
    ``ky, kx``, band-limited ``ky, kx``, sign-free distance (cycles/sample); ``stats`` is
    ``sparse.json`` and ``timing`` its timing file (the speed-ups in the title)."""
    d_full, d_sparse, dk = dominant[:2], dominant[2:4], dominant[4]
    ny, nx = dk.shape
    step = stats["ky_step_cps"]
    fig, ax = plt.subplots(1, 3, figsize=(16, 3.4), constrained_layout=True)
    w_full = np.hypot(*d_full)
    for axj, arr, title in ((ax[0], w_full, "dominant |k|, full cube"),
                            (ax[1], np.hypot(*d_sparse), "dominant |k|, band-limited voices")):
        im = axj.imshow(arr, aspect="auto", vmin=0, vmax=np.percentile(w_full, 99.5))
        axj.set_title(title)
        axj.grid(False)
        fig.colorbar(im, ax=axj, fraction=0.03, label="cycles/sample")
    im = ax[2].imshow(dk / step, aspect="auto", cmap="magma", vmin=0, vmax=2)
    ax[2].set_title(f"difference (ky steps); agree <= 1 step: "
                    f"{stats['dominant_agreement_within_one_step']:.1%}")
    ax[2].grid(False)
    fig.colorbar(im, ax=ax[2], fraction=0.03, label="|k_full - k_sparse| / ky step")
    for axj in ax:
        axj.set(xlabel="trace", ylabel="sample (row)")
    fig.suptitle(f"Issue 3 (section 3.6): band-limited voices on coarse grids vs the full cube"
                 f" ({ny} x {nx}; {kind}): {timing['speedup_coarse']:.1f}x faster without and "
                 f"{timing['speedup_with_interpolation']:.1f}x with interpolation, "
                 f"{stats['redundancy_ratio']:.1f}x fewer samples", fontsize=10)
    return fig


def denoise_figure(image: np.ndarray, denoised: np.ndarray, table: pd.DataFrame,
                   stats: Mapping[str, Any], *, kind: str) -> plt.Figure:
    """Section 3.2's goal: the section and each denoiser's output (top), the SNR gains on
    planted noise with 95 % CIs and what each method removed (bottom).

    ``denoised`` (M, Ny, Nx) in ``stats["methods"]`` order (the denoising step's outputs).
    """
    methods = stats["methods"]
    sigma = stats["sigma_hat"]
    fig, ax = plt.subplots(2, len(methods) + 1, figsize=(21, 7), constrained_layout=True)
    v = np.percentile(np.abs(image), 99)
    ax[0, 0].imshow(image, cmap="gray", aspect="auto", vmin=-v, vmax=v)
    ax[0, 0].set_title(f"section (sigma_hat = {sigma:.3g})", fontsize=9)
    removed = image[None] - denoised
    # The removed parts on their own (shared) scale: on real sections they are far weaker than
    # the reflections and would be a flat grey at the section's scale.
    rv = float(np.percentile(np.abs(removed), 99))
    for j, m in enumerate(methods, start=1):
        ax[0, j].imshow(denoised[j - 1], cmap="gray", aspect="auto", vmin=-v, vmax=v)
        ax[0, j].set_title(METHOD_LABELS[m], fontsize=9)
        ax[1, j].imshow(removed[j - 1], cmap="gray", aspect="auto", vmin=-rv, vmax=rv)
        s = stats["section"][m]
        ax[1, j].set_title(f"removed (x{v / rv:.1f} the section's scale): rms "
                           f"{s['removed_rms_over_sigma']:.2f} sigma_hat,\ntrace corr "
                           f"{s['removed_lateral_correlation']:.2f}", fontsize=8)
    for m in methods:
        d = table[table["method"] == m]
        ax[1, 0].errorbar(d["snr_in_db"], d["gain_db"],
                          yerr=[d["gain_db"] - d["gain_db_ci_low"],
                                d["gain_db_ci_high"] - d["gain_db"]],
                          marker="o", capsize=3, label=METHOD_LABELS[m])
    shape = stats["shape"]
    ax[1, 0].set(xlabel="input SNR (dB)", ylabel="SNR gain (dB), 95% CI",
                 title=f"synthetic {shape[0]}x{shape[1]}, {len(stats['reported_seeds'])} seeds")
    ax[1, 0].legend(fontsize=7)
    for axj in list(ax[0]) + list(ax[1, 1:]):
        axj.grid(False)
    fig.suptitle(f"Denoising from local spectra (section 3.2's goal): top, the {kind} and each "
                 f"method's output; bottom, SNR gains on planted noise and what each removed\n"
                 + "\n".join(denoise_verdict(table)), fontsize=9)
    return fig


def comparison_region(spectra_meta: Mapping[str, Any]) -> tuple[str, tuple[int, int]]:
    """What the transform comparison ran on, in words, and the region's first (row, column)
    in the section: the whole synthetic section, or its central window (a section larger than
    ``seismic.transforms.max_shape``, :func:`~ipsw9.seismic.resources.central_window`)."""
    ny, nx = (int(v) for v in spectra_meta["shape"])
    full = [int(v) for v in spectra_meta.get("section_shape", (ny, nx))]
    (y0, y1), (x0, x1) = spectra_meta.get("window", ((0, ny), (0, nx)))
    if [ny, nx] == full:
        return f"synthetic {ny} x {nx} section", (0, 0)
    return (f"central {ny} x {nx} window (rows {y0}-{y1 - 1}, traces {x0}-{x1 - 1}) of the "
            f"synthetic {full[0]} x {full[1]} section", (int(y0), int(x0)))


def transform_comparison_figure(df: pd.DataFrame, spectra: np.ndarray,
                                spectra_meta: Mapping[str, Any]) -> plt.Figure:
    """Sections 3.5-3.6: each transform's local spectrum at one pixel (top) and the scores of
    the comparison table with its timing columns (bottom).

    ``spectra`` (T, nky, nkx) in ``spectra_meta["transforms"]`` order, at
    ``spectra_meta["pixel"]`` of the compared region of ``spectra_meta["shape"]``, the central
    ``spectra_meta["window"]`` (rows, columns: [start, stop)) of a section of
    ``spectra_meta["section_shape"]`` (:func:`comparison_region`; the pixel is titled in the
    section's coordinates).
    """
    names = spectra_meta["transforms"]
    ky, kx = np.asarray(spectra_meta["ky"]), np.asarray(spectra_meta["kx"])
    ny, nx = spectra_meta["shape"]
    region, (y0, x0) = comparison_region(spectra_meta)
    py, px = (int(v) + o for v, o in zip(spectra_meta["pixel"], (y0, x0), strict=True))
    fig, ax = plt.subplots(2, len(names), figsize=(18, 7), constrained_layout=True)
    ext = [kx[0] / nx, kx[-1] / nx, ky[-1] / ny, ky[0] / ny]
    for j, name in enumerate(names):
        ax[0, j].imshow(spectra[j], aspect="auto", extent=ext, cmap="viridis")
        ax[0, j].set(title=f"{TRANSFORM_LABELS[name]}: pixel ({py}, {px})",
                     xlabel="kx (cycles/sample)", ylabel="ky (cycles/sample)")
        ax[0, j].grid(False)
    labels = [TRANSFORM_LABELS[t] for t in df["transform"]]
    x = np.arange(len(df))
    for off, col, lab in ((-0.2, "dominant_found", "dominant found"),
                          (0.2, "secondary_recall", "secondary recall")):
        lo, hi = df[f"{col}_ci_low"], df[f"{col}_ci_high"]
        ax[1, 0].bar(x + off, df[col], 0.4, yerr=[df[col] - lo, hi - df[col]], capsize=3,
                     label=lab)
    ax[1, 0].set(title=f"peaks on {int(df['n_spectra'].iloc[0])} planted images (95% CI)",
                 ylim=(0, 1))
    ax[1, 0].legend(fontsize=7)
    ax[1, 1].bar(x, df["boundary_f1"], 0.6)
    ax[1, 1].set(title=f"layer-boundary F1 (planted, {int(df['n_surrogates'].iloc[0])} "
                 "surrogates)", ylim=(0, 1))
    ax[1, 2].bar(x - 0.2, df["storage_ratio"], 0.4, label="storage / S-transform")
    ax[1, 2].bar(x + 0.2, 1 / df["speedup_vs_stransform"], 0.4, label="time / S-transform")
    ax[1, 2].set(yscale="log", title="cost, measured in this run")
    ax[1, 2].legend(fontsize=7)
    ax[1, 3].bar(x - 0.2, df["spectrum_correlation"], 0.4, label="spectrum correlation")
    ax[1, 3].bar(x + 0.2, df["dominant_agreement"], 0.4, label="dominant peak agrees")
    ax[1, 3].set(title="issue 3: agreement with the full S-transform", ylim=(0, 1.05))
    ax[1, 3].legend(fontsize=7)
    for axj in ax[1, :4]:
        axj.set_xticks(x, labels, rotation=30, ha="right", fontsize=8)
    for axj in ax[1, 4:]:
        axj.axis("off")
    ax[1, -1].text(0, 0.5, "\n".join(
        f"{TRANSFORM_LABELS[r.transform]}: {r.values:,} values, {r.cube_seconds:.3f} s"
        for r in df.itertuples()), fontsize=8, va="center")
    fig.suptitle(f"Transforms of sections 3.5-3.6 on the same voice grid ({len(ky)} x {len(kx)}"
                 f" voices, {region}), same peak picker and layer detector\n"
                 f"{transform_verdict(df)}", fontsize=9)
    return fig
