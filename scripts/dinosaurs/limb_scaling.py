"""Real limb data (MASSTIMATE): body mass on femoral circumference by gait, fits and tests.

Writes ``limb_scaling.parquet`` (OLS/SMA lines per gait and pooled, exact and BCa intervals),
``limb_tests.parquet`` (isometry, slope = 2.749, common slope/elevation), ``limbs.json``
(headline) and the figure.
"""

from __future__ import annotations

import argparse

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs.limbs import PUBLISHED_SLOPE, limb_headline, limb_scaling, read_masstimate
from ipsw9.dinosaurs.tables import SCALING, TESTS
from ipsw9.io import write_json, write_table
from ipsw9.plotting import plt, save_figure

COLOURS = {"biped": "tab:red", "quadruped": "tab:blue", "pooled": "0.3"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--limbs", required=True, help="MASSTIMATE dino_comparisons.csv")
    ap.add_argument("--fits", required=True)
    ap.add_argument("--tests", required=True)
    ap.add_argument("--headline", required=True)
    ap.add_argument("--figure", required=True)
    a = ap.parse_args(argv)
    log = configure_logging()
    p = a.params
    taxa = read_masstimate(a.limbs)
    log.info("%s: %d taxa (%s)", a.limbs, len(taxa), taxa["group"].value_counts().to_dict())
    fits, tests = limb_scaling(taxa, alpha=p["alpha"], n_boot=p["n_boot"],
                               random_state=p["boot_seed"])
    write_table(fits, a.fits, SCALING)
    write_table(tests, a.tests, TESTS)
    head = limb_headline(fits, tests)
    write_json(head, a.headline)

    fig, ax = plt.subplots(figsize=(6.4, 4.8), constrained_layout=True)
    ols = fits[(fits["parameter"] == "slope") & (fits["ci_method"] == "t")].set_index("group")
    icpt = fits[(fits["parameter"] == "intercept") & (fits["ci_method"] == "t")].set_index("group")
    for g, d in taxa.groupby("group"):
        ax.scatter(d["femur_circumference_mm"], d["body_mass_kg"], s=14, alpha=0.7,
                   color=COLOURS[g], label=f"{g} (n = {len(d)})")
    xs = np.geomspace(taxa["femur_circumference_mm"].min(), taxa["femur_circumference_mm"].max())
    for g in ("biped", "quadruped", "pooled"):
        b, c = ols.loc[g, "estimate"], icpt.loc[g, "estimate"]
        ax.plot(xs, 10 ** (c + b * np.log10(xs)), color=COLOURS[g], lw=1.5,
                ls="--" if g == "pooled" else "-",
                label=f"OLS {g}: slope {b:.2f} [{ols.loc[g, 'ci_low']:.2f}, "
                      f"{ols.loc[g, 'ci_high']:.2f}]")
    ax.set(xscale="log", yscale="log", xlabel="femoral minimum circumference (mm)",
           ylabel="reconstructed body mass (kg)",
           title=f"Real data (MASSTIMATE, Campione & Evans 2020): mass on femur circumference;"
                 f"\npublished slope {PUBLISHED_SLOPE} (Campione & Evans 2012)")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7, loc="upper left")
    save_figure(fig, a.figure)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
