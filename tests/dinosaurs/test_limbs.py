"""Real limb data (MASSTIMATE): reader, fits against an independent computation, headline."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from ipsw9.dinosaurs.limbs import (
    PUBLISHED_SLOPE,
    limb_headline,
    limb_scaling,
    read_masstimate,
)

HEADER = "Clade,Taxon,Recon.Method,Recon.BM,Gait,HCFC,HC,FC\n"


def _planted(tmp_path, n=40, slope=2.75, seed=0):
    """A MASSTIMATE-shaped file with a planted mass ~ FC^slope law and duplicate taxa."""
    rng = np.random.default_rng(seed)
    rows = []
    for i in range(n):
        gait = "bip" if i % 2 else "quad"
        fc = float(np.exp(rng.uniform(np.log(30), np.log(700))))
        mass_g = 10 ** (-3.7 + slope * np.log10(fc) + rng.normal(0, 0.1)) * 1000
        rows.extend(f"Theropoda,Taxon {i} ,Scan,{mass_g * (1 + 0.01 * rep):.3f},{gait},,,{fc:.3f}"
                    for rep in range(1 + (i % 3 == 0)))  # some taxa reconstructed twice
    path = tmp_path / "dino_comparisons.csv"
    path.write_text(HEADER + "\n".join(rows) + "\n")
    return path


def test_reader_one_row_per_taxon_and_si_units(tmp_path):
    taxa = read_masstimate(_planted(tmp_path))
    assert len(taxa) == 40 and taxa["taxon"].is_unique  # duplicates reduced by the median
    assert set(taxa["group"]) == {"biped", "quadruped"}
    assert (taxa.loc[taxa["n_reconstructions"] == 2, "taxon"].str.strip() == taxa.loc[
        taxa["n_reconstructions"] == 2, "taxon"]).all()
    raw = pd.read_csv(tmp_path / "dino_comparisons.csv")
    first = raw[raw["Taxon"].str.strip() == "Taxon 1"]
    assert taxa.set_index("taxon").loc["Taxon 1", "body_mass_kg"] == pytest.approx(
        first["Recon.BM"].median() / 1000)


def test_ols_slope_matches_scipy_and_recovers_planted(tmp_path):
    taxa = read_masstimate(_planted(tmp_path, n=200, slope=2.75, seed=3))
    fits, tests = limb_scaling(taxa, alpha=0.05, n_boot=0, random_state=None)
    for g, d in [*taxa.groupby("group"), ("pooled", taxa)]:
        ref = stats.linregress(np.log10(d["femur_circumference_mm"]), np.log10(d["body_mass_kg"]))
        row = fits[(fits.group == g) & (fits.fit == "ols_mass_on_femur")
                   & (fits.parameter == "slope") & (fits.ci_method == "t")].iloc[0]
        assert row.estimate == pytest.approx(ref.slope, rel=1e-12)
        assert row.ci_low < 2.75 < row.ci_high
    t = tests.set_index(["group", "test"])["p_value"]
    assert t[("all", "ols_common_slope")] > 0.01       # one law planted for both gaits
    assert t[("pooled", "ols_isometry_slope_eq_3")] < 1e-3  # 2.75 is not isometry
    head = limb_headline(fits, tests)
    assert head["pooled"]["ols_mass_on_femur"]["n_taxa"] == 200
    assert head["published_slope_campione_evans_2012"] == PUBLISHED_SLOPE


def test_bad_gait_names_file_row_and_column(tmp_path):
    path = tmp_path / "bad.csv"
    path.write_text(HEADER + "Theropoda,A,Scan,1000,bip,,,50\nTheropoda,B,Scan,2000,walker,,,60\n")
    with pytest.raises(ValueError, match=r"bad\.csv.*Gait.*row 2"):
        read_masstimate(path)


def test_real_masstimate_one_law_near_published(real_dataset):
    taxa = read_masstimate(real_dataset("masstimate_limbs"))
    assert len(taxa) == 133
    fits, tests = limb_scaling(taxa, alpha=0.05, n_boot=0, random_state=None)
    head = limb_headline(fits, tests)
    for g in ("biped", "quadruped", "pooled"):
        assert head[g]["ols_mass_on_femur"]["contains_published"]
    assert head["all"]["tests"]["ols_common_slope"] > 0.05
