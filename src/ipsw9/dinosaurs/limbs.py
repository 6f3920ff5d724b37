"""Real limb data: body mass on femoral circumference by gait (Campione & Evans), a check of the
chapter's scaling machinery on published dinosaur measurements.

No public machine-readable table gives dinosaur tail lengths, leg lengths and tail radii (see
``data/sources.yaml`` and the mirror's PROVENANCE.md), so the tail laws of section 1.2 cannot be
fitted on real data.  What the MASSTIMATE table (Campione & Evans 2020) *can* support honestly is
the same question asked of a quantity it does hold: do bipeds and quadrupeds share one
log-log scaling law (the chapter's Figure 1.4 question), here of reconstructed body mass on
femoral minimum shaft circumference, and is its slope the 2.749 of Campione & Evans (2012)?
The same OLS/SMA fits, exact and BCa intervals and common-slope/elevation tests as the tail
analysis (:func:`ipsw9.dinosaurs.scaling.fit_groups`) are used.

The table lists one row per published reconstruction, so a taxon can appear several times; as
the data's provenance advises, rows are reduced to one per (taxon, gait) by the median mass and
circumference before fitting (so no taxon is weighted by how often it was reconstructed).
"""

from __future__ import annotations

import os
from pathlib import Path

import pandas as pd

from ipsw9.dinosaurs.lines import fit_groups
from ipsw9.io import Column, TableSchema, read_table

#: Campione & Evans (2012, BMC Biology 10:60): body mass ~ circumference^2.749 in quadrupeds.
PUBLISHED_SLOPE = 2.749

#: The original ``dino_comparisons.csv`` of MASSTIMATE 2.0-1 (mass in g, circumferences in mm).
MASSTIMATE_SCHEMA = TableSchema(columns=(
    Column("Clade", "str"),
    Column("Taxon", "str"),
    Column("Recon.Method", "str"),
    Column("Recon.BM", "float", check=lambda v: (v > 0) & (v < 1e9),
           check_doc="> 0 and < 1e9 g (1,000 t)"),
    Column("Gait", "str", allowed=frozenset({"bip", "quad"})),
    Column("HCFC", "float", nullable=True),
    Column("HC", "float", nullable=True),
    Column("FC", "float", check=lambda v: (v > 0) & (v < 5000), check_doc="> 0 and < 5000 mm"),
), allow_extra=True)

GAIT_NAMES = {"bip": "biped", "quad": "quadruped"}


def read_masstimate(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read and validate MASSTIMATE's ``dino_comparisons.csv``; one row per (taxon, gait).

    Returns
    -------
    DataFrame ``taxon, group (biped | quadruped), femur_circumference_mm, body_mass_kg,
    n_reconstructions`` (medians over a taxon's published reconstructions), sorted by taxon.

    Raises
    ------
    ValueError naming the file, row and column of a bad value (via :func:`ipsw9.io.read_table`).
    """
    raw = read_table(Path(path), MASSTIMATE_SCHEMA)
    raw = raw.assign(Taxon=raw["Taxon"].str.strip())
    out = (raw.groupby(["Taxon", "Gait"], as_index=False)
           .agg(femur_circumference_mm=("FC", "median"), body_mass_g=("Recon.BM", "median"),
                n_reconstructions=("FC", "size")))
    return pd.DataFrame({
        "taxon": out["Taxon"],
        "group": out["Gait"].map(GAIT_NAMES),
        "femur_circumference_mm": out["femur_circumference_mm"].astype(float),
        "body_mass_kg": out["body_mass_g"].astype(float) / 1000.0,
        "n_reconstructions": out["n_reconstructions"].astype(int),
    }).sort_values(["taxon", "group"], ignore_index=True)


def limb_scaling(taxa: pd.DataFrame, *, alpha: float, n_boot: int,
                 random_state: int | None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Log-log OLS and SMA lines of body mass on femoral circumference per gait and pooled.

    Parameters
    ----------
    taxa : output of :func:`read_masstimate` (one row per taxon and gait).

    Returns
    -------
    (fits, tests) as :func:`ipsw9.dinosaurs.lines.fit_groups` (``fit`` =
    ``<ols|sma>_mass_on_femur``; group ``pooled``: both gaits in one line; group ``all``: the
    between-gait tests), the tests adding
    ``<method>_slope_eq_published`` (slope = 2.749) beside isometry (slope = 3) and the
    common-slope / common-elevation tests between the gaits.
    """
    fits, tests = fit_groups(taxa, "femur_circumference_mm", "body_mass_kg", "group",
                             alpha=alpha, n_boot=n_boot, random_state=random_state,
                             isometry=3.0, name="mass_on_femur")
    pooled = taxa.assign(group="pooled")
    pf, pt = fit_groups(pooled, "femur_circumference_mm", "body_mass_kg", "group", alpha=alpha,
                        n_boot=n_boot, random_state=random_state, isometry=3.0,
                        name="mass_on_femur")
    _, pub = fit_groups(taxa, "femur_circumference_mm", "body_mass_kg", "group", alpha=alpha,
                        n_boot=0, random_state=None, isometry=PUBLISHED_SLOPE,
                        name="mass_on_femur")
    _, pub_all = fit_groups(pooled, "femur_circumference_mm", "body_mass_kg", "group",
                            alpha=alpha, n_boot=0, random_state=None,
                            isometry=PUBLISHED_SLOPE, name="mass_on_femur")
    published = pd.concat([pub, pub_all], ignore_index=True)
    published = published[published["test"].str.contains("isometry")].assign(
        test=lambda d: d["test"].str.replace(r"isometry_slope_eq_.*", "slope_eq_published",
                                             regex=True))
    # group "pooled" holds the one-line fit's isometry test; the between-gait tests (group "all")
    # come from the per-gait call only, so no row is duplicated.
    tests = pd.concat([tests, pt, published], ignore_index=True)
    fits = pd.concat([fits, pf], ignore_index=True)
    return fits, tests.sort_values(["group", "test"], ignore_index=True)


def limb_headline(fits: pd.DataFrame, tests: pd.DataFrame) -> dict:
    """Headline numbers: per gait and pooled OLS (t) and SMA (exact) slopes with their 95 % CIs,
    and the test p-values (the BCa rows stay in the table)."""
    out: dict = {"published_slope_campione_evans_2012": PUBLISHED_SLOPE}
    exact = fits[(fits["parameter"] == "slope") & ~fits["ci_method"].str.startswith("bca")]
    for r in exact.itertuples():
        out.setdefault(r.group, {})[r.fit] = {
            "slope": float(r.estimate), "ci_low": float(r.ci_low), "ci_high": float(r.ci_high),
            "n_taxa": int(r.n),
            "contains_published": bool(r.ci_low <= PUBLISHED_SLOPE <= r.ci_high)}
    for r in tests.itertuples():
        out.setdefault(r.group, {}).setdefault("tests", {})[r.test] = float(r.p_value)
    return out

