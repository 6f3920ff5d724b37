"""Gather: layer/edge detection against the surrogate tiles' null; scores against planted truth."""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.io import save_npy, write_json
from ipsw9.plotting import plt, save_figure
from ipsw9.seismic.layers import (
    EDGE_ATTRIBUTES,
    boundary_scores,
    contrast_map,
    correlation_test,
    detect_boundaries,
    neighbour_correlation,
    peak_attributes_from_table,
    robust_scale,
    trace_attributes,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--image", required=True)
    ap.add_argument("--peaks", required=True)
    ap.add_argument("--nulls", nargs="+", required=True,
                    help="surrogate attribute maps (n, 6, Ny, Nx) from layers_null.py")
    ap.add_argument("--truth", default=None, help="planted boundaries (.npy), if synthetic")
    ap.add_argument("--out", required=True)
    ap.add_argument("--stats", required=True)
    ap.add_argument("--fig", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    img = np.load(a.image).astype(float)
    w, lags = p.get("half_window", 4), p.get("lags", [1, 2, 4, 8, 16])
    lags = [lag for lag in lags if lag < img.shape[1]]
    spec_raw = peak_attributes_from_table(a.peaks, img.shape)  # the columns it needs only
    centre, scale = robust_scale(spec_raw)
    feats = (spec_raw - centre) / scale
    corr = neighbour_correlation(feats, lags)
    trace_raw = trace_attributes(img)
    tc, ts = robust_scale(trace_raw)
    sel = list(EDGE_ATTRIBUTES)
    lat = p.get("lateral", 16)

    def edge_features(spec_std: np.ndarray, trace: np.ndarray) -> dict[str, np.ndarray]:
        # Three detectors on the same test: local-spectrum peak attributes, plain trace
        # attributes (the baseline), and both together.
        t = (trace - tc) / ts
        return {"spectral": spec_std[sel], "trace": t,
                "combined": np.concatenate([spec_std[sel], t])}

    data_f = edge_features(feats, trace_raw)
    parts = {k: contrast_map(v, w, lat, return_parts=True) for k, v in data_f.items()}
    nulls: dict[str, list[np.ndarray]] = {k: [] for k in data_f}
    null_corr = []
    for path in a.nulls:  # each surrogate's maps came from a whole transform + peaks
        maps = np.load(path, mmap_mode="r")
        for m in maps:
            sf = (np.asarray(m[:4], dtype=float) - centre) / scale
            null_corr.append(neighbour_correlation(sf, lags))
            for k, v in edge_features(sf, np.asarray(m[4:], dtype=float)).items():
                nulls[k].append(contrast_map(v, w, lat))
        del maps
    log.info("%d surrogates from %d tiles", len(null_corr), len(a.nulls))
    edges = {}
    for k, (e, d_v, d_h) in parts.items():
        edges[k] = detect_boundaries(
            e, nulls[k], alpha=p.get("alpha", 0.05), half_window=w,
            vertical=np.nan_to_num(d_v, nan=-1) >= np.nan_to_num(d_h, nan=-1),
            correction=p.get("correction", "none"))
    chosen = p.get("features", "combined")
    main_edges = edges[chosen]
    contrast = parts[chosen][0]
    save_npy(main_edges.boundaries, a.out)
    test = correlation_test(corr, null_corr)
    names = ["wavenumber_1", "dip_deg_1", "log_amplitude_1", "amplitude_ratio_2_1"]
    stats = {
        "n_surrogates": len(null_corr), "half_window": w, "alpha": p.get("alpha", 0.05),
        "lateral": lat, "correction": p.get("correction", "none"), "features": chosen,
        "edge_attributes": {"spectral": [names[i] for i in sel],
                            "trace": ["log_envelope", "instantaneous_frequency"]},
        "boundary_fraction": float(main_edges.boundaries.mean()),
        "null_contrast_q95": main_edges.null_q95,
        "data_contrast_q95": float(np.nanquantile(contrast, 0.95)),
        "lags": lags, "attributes": names,
        "correlation": corr.tolist(), "correlation_null_mean": test["null_mean"].tolist(),
        "correlation_null_sd": test["null_sd"].tolist(), "correlation_z": test["z"].tolist(),
        "correlation_pvalue": test["pvalue"].tolist(),
    }
    truth = None
    if a.truth:
        truth = np.load(a.truth)
        tol = p.get("tolerance", 4.0)
        stats["scores_by_features"] = {k: boundary_scores(v.boundaries, truth, tol, margin=w)
                                       for k, v in edges.items()}
        stats["scores"] = stats["scores_by_features"][chosen]
        stats["scores_tolerance_px"] = tol
        log.info("boundary scores: %s", stats["scores_by_features"])
    write_json(stats, a.stats)

    fig, axes = plt.subplots(2, 2, figsize=(13, 7.5), constrained_layout=True)
    v = np.percentile(np.abs(img), 99)
    axes[0, 0].imshow(img, cmap="gray", aspect="auto", vmin=-v, vmax=v)
    axes[0, 0].set_title("section" + (" with planted boundaries (red)" if truth is not None else ""))
    if truth is not None:
        axes[0, 0].contour(truth, [0.5], colors="r", linewidths=0.6)
    im = axes[0, 1].imshow(contrast, aspect="auto", cmap="magma")
    axes[0, 1].set_title(f"{chosen} attribute contrast E (null 95%: {main_edges.null_q95:.2f})")
    fig.colorbar(im, ax=axes[0, 1], fraction=0.03, label="E (robust SDs of the attributes)")
    axes[1, 0].imshow(img, cmap="gray", aspect="auto", vmin=-v, vmax=v)
    yy, xx = np.nonzero(main_edges.boundaries)
    axes[1, 0].plot(xx, yy, ".", color="yellow", ms=1.5)
    ttl = f"{chosen} boundaries (p <= {p.get('alpha', 0.05)})"
    if truth is not None:
        sc = stats["scores"]
        by = stats["scores_by_features"]
        ttl += (f": P={sc['precision']:.2f} R={sc['recall']:.2f} F1={sc['f1']:.2f}\n"
                f"F1 spectral {by['spectral']['f1']:.2f}, trace {by['trace']['f1']:.2f}, "
                f"combined {by['combined']['f1']:.2f}")
    axes[1, 0].set_title(ttl)
    for i, name in enumerate(names):
        line = axes[1, 1].plot(lags, corr[i], "o-", label=name)[0]
        axes[1, 1].fill_between(lags, test["null_mean"][i] - 2 * test["null_sd"][i],
                                test["null_mean"][i] + 2 * test["null_sd"][i],
                                color=line.get_color(), alpha=0.15)
    axes[1, 1].set(xscale="log", xlabel="lag (traces)", ylabel="correlation",
                   title="pixel-to-pixel correlation: data (lines) vs surrogates (+-2 sd)")
    axes[1, 1].legend(fontsize=7)
    for axj in axes.ravel()[:3]:
        axj.grid(False)
        axj.set(xlabel="trace", ylabel="sample (row)")
    kind = ("synthetic section, planted boundaries known" if truth is not None
            else "real section, no boundary truth: not scored")
    fig.suptitle(f"Layer/edge detection (section 3.5, the chapter's issue 2) against "
                 f"{len(null_corr)} phase-randomised surrogates ({kind})", fontsize=10)
    save_figure(fig, a.fig)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
