"""The chapter's thin scripts chained by hand, and the Snakemake target on a user's CSV."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

from ipsw9.io import read_table

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "dinosaurs.schema.yaml").read_text())


def _defaults(section: str) -> dict:
    """The schema's defaults of a config section (what a rule would pass)."""
    return {k: v["default"] for k, v in SCHEMA["properties"][section]["properties"].items()}


SMALL_TAIL = {**_defaults("tail"), "n_blocks": 12, "convergence_blocks": [10, 80],
              "fe_elements": 40, "sim_blocks": 4, "n_strides": 2, "resonant_periods": 2}
SCALING = {**_defaults("scaling"), "n_boot": 200}


@pytest.fixture(scope="module")
def chain(tmp_path_factory, run_script):
    d = tmp_path_factory.mktemp("dino")
    p = lambda obj: ["--params", json.dumps(obj)]  # noqa: E731
    assert run_script("dinosaurs/simulate.py", *[*p({"seed": 3, "n_biped": 10, "n_quadruped": 10, "models": {}}),
                               "--table", str(d / "m.parquet"), "--truth", str(d / "t.json")]) == 0
    assert run_script("dinosaurs/validate.py", *[*p({"drop_bad_rows": False}), "--measurements",
                               str(d / "m.parquet"), "--valid", str(d / "v.parquet"),
                               "--dropped", str(d / "drop.parquet")]) == 0
    assert run_script("dinosaurs/scaling.py", *[*p(SCALING), "--measurements", str(d / "v.parquet"),
                              "--scaling", str(d / "scaling.parquet"),
                              "--tests", str(d / "tests.parquet"),
                              "--invariants", str(d / "inv.parquet"),
                              "--verbal", str(d / "claims.parquet"),
                              "--bands", str(d / "bands.parquet")]) == 0
    assert run_script("dinosaurs/tail_modes.py", *[*p(SMALL_TAIL), "--measurements", str(d / "v.parquet"),
                                 "--modes", str(d / "modes.parquet"),
                                 "--shapes", str(d / "shapes.parquet"),
                                 "--convergence", str(d / "conv.parquet"),
                                 "--synchrony", str(d / "sync.parquet"),
                                 "--simulation", str(d / "sim.parquet")]) == 0
    assert run_script("dinosaurs/summary.py", *[*p({"k": 1}), "--scaling", str(d / "scaling.parquet"),
                              "--tests", str(d / "tests.parquet"),
                              "--verbal", str(d / "claims.parquet"),
                              "--synchrony", str(d / "sync.parquet"),
                              "--convergence", str(d / "conv.parquet"),
                              "--truth", str(d / "t.json"), "--inputs", str(d / "m.parquet"),
                              "--summary", str(d / "summary.json")]) == 0
    return d


def test_scaling_table_has_the_issue_layout(chain):
    s = read_table(chain / "scaling.parquet")
    assert list(s.columns[:7]) == ["group", "fit", "parameter", "estimate", "ci_low",
                                   "ci_high", "n"]
    assert set(s.fit) == {"ols_tail_on_leg", "sma_tail_on_leg", "optimal_exponents"}
    exps = s[s.fit == "optimal_exponents"]
    assert set(exps.parameter) == {"a", "b", "log_const"}
    assert (s.ci_low <= s.estimate).all() and (s.estimate <= s.ci_high).all()
    t = read_table(chain / "tests.parquet")
    assert list(t.columns) == ["group", "test", "statistic", "p_value"]
    assert {"F_beam_pendulum_1_1", "LR_cantilever", "sma_common_slope",
            "sma_common_elevation", "sma_isometry_slope_eq_1"} <= set(t.test)
    assert t.p_value.between(0, 1).all()


def test_summary_reports_truth_frequencies_and_convergence(chain):
    doc = json.loads((chain / "summary.json").read_text())
    assert doc["data"] == "synthetic"
    h = doc["headline"]
    assert set(h["exponents_1_2"]) == {"biped", "quadruped"}
    assert h["block_model_convergence"]["within_0_5_percent"] is True
    assert h["frequency_ratio"]["biped"]["geomean_ratio_mode1"]["estimate"] > 0
    checks = [v for g in h["planted_truth_inside_95ci"].values() for v in g.values()]
    assert len(checks) == 10  # coverage itself is tested over many seeds in test_scaling
    assert all(c["inside"] == (c["ci"][0] <= c["planted"] <= c["ci"][1]) for c in checks)
    assert "p_value" in h["tests_p_value"]["biped"]["F_beam_pendulum_1_1"]


FIGURES = ("fig_1_4", "fig_1_5", "fig_tail_modes", "fig_frequency_ratio", "fig_tail_simulation")


def test_figures_are_written(chain, run_script):
    out = chain / "figs"
    flags = [a for name in FIGURES for a in (f"--{name.replace('_', '-')}",
                                              str(out / f"{name}.png"))]
    assert run_script("dinosaurs/figures.py", *["--params", json.dumps({"data": "synthetic"}),
                              "--measurements", str(chain / "v.parquet"),
                              "--scaling", str(chain / "scaling.parquet"),
                              "--bands", str(chain / "bands.parquet"),
                              "--invariants", str(chain / "inv.parquet"),
                              "--modes", str(chain / "modes.parquet"),
                              "--shapes", str(chain / "shapes.parquet"),
                              "--simulation", str(chain / "sim.parquet"), *flags]) == 0
    assert {p.name for p in out.glob("*.png")} == {f"{n}.png" for n in FIGURES}
    assert not list(out.glob(".*tmp*"))


def test_figure_1_4_draws_the_scaling_steps_lines(chain):
    # the figure step refits nothing: its lines are the bands table, whose slope is the
    # scaling table's and whose SMA band is the t band of W06 computed independently here
    from scipy import stats

    from ipsw9.dinosaurs import figures as fg

    v, sc_ = read_table(chain / "v.parquet"), read_table(chain / "scaling.parquet")
    bands = read_table(chain / "bands.parquet")
    b = bands[(bands.group == "biped") & (bands.fit == "sma_tail_on_leg")]
    slope = sc_[(sc_.group == "biped") & (sc_.fit == "sma_tail_on_leg")
                & (sc_.parameter == "slope") & (sc_.ci_method == "exact")].estimate.iloc[0]
    assert np.polyfit(b.log10_x, b.log10_y, 1)[0] == pytest.approx(slope, rel=1e-10)
    bip = v[v.group == "biped"]
    lx, ly = np.log10(bip.leg_length_m.to_numpy()), np.log10(bip.tail_length_m.to_numpy())
    n = lx.size
    resid = ly - (ly.mean() + slope * (lx - lx.mean()))
    s2 = resid @ resid / (n - 2)
    r2 = np.corrcoef(lx, ly)[0, 1] ** 2
    var_b = slope**2 * (1 - r2) / (n - 2)
    x0 = b.log10_x.to_numpy()
    half = stats.t.ppf(0.975, n - 2) * np.sqrt(s2 / n + (x0 - lx.mean()) ** 2 * var_b)
    np.testing.assert_allclose(b.log10_y_high - b.log10_y, half, rtol=1e-8)
    fig = fg.fig_1_4(v, sc_, bands, "synthetic")
    line = fig.axes[0].get_lines()[0]
    np.testing.assert_allclose(line.get_xdata(), 10 ** b.log10_x.to_numpy())
    fg.plt.close(fig)


def test_bad_input_fails_clearly_and_writes_nothing(chain, tmp_path, run_script):
    df = read_table(chain / "m.parquet")
    df.loc[4, "leg_length_m"] = -2.0
    csv = tmp_path / "bad.csv"
    df.to_csv(csv, index=False)
    with pytest.raises(ValueError, match=r"bad\.csv: column 'leg_length_m', row 5"):
        run_script("dinosaurs/validate.py", *["--params", '{"drop_bad_rows": false}', "--measurements", str(csv),
                            "--valid", str(tmp_path / "v.parquet"),
                            "--dropped", str(tmp_path / "d.parquet")])
    assert not list(tmp_path.glob("*.parquet")) and not list(tmp_path.glob(".*"))
    # with the switch the row is dropped and reported
    assert run_script("dinosaurs/validate.py", *["--params", '{"drop_bad_rows": true}', "--measurements",
                               str(csv), "--valid", str(tmp_path / "v.parquet"),
                               "--dropped", str(tmp_path / "d.parquet")]) == 0
    dropped = read_table(tmp_path / "d.parquet")
    assert dropped.row.tolist() == [5] and "leg_length_m" in dropped.reason[0]
    assert len(read_table(tmp_path / "v.parquet")) == len(df) - 1


def test_claims_ledger_verdicts_match_independent_computations(chain, run_script):
    from scipy import stats

    from ipsw9.claims import CLAIMS_SCHEMA
    d = chain
    sweep = {**SMALL_TAIL, "hip_factors": [1.0, 1e-3, 0.0], "sweep_column_fractions": [0.35]}
    assert run_script("dinosaurs/claims.py", *["--params", json.dumps({"tail": sweep, "alpha": 0.05}),
                             "--measurements", str(d / "v.parquet"),
                             "--verbal", str(d / "claims.parquet"),
                             "--tests", str(d / "tests.parquet"),
                             "--scaling", str(d / "scaling.parquet"),
                             "--invariants", str(d / "inv.parquet"),
                             "--synchrony", str(d / "sync.parquet"),
                             "--convergence", str(d / "conv.parquet"),
                             "--shapes", str(d / "shapes.parquet"), "--data", "synthetic",
                             "--simulation", str(d / "sim.parquet"),
                             "--sweep", str(d / "sweep.parquet"),
                             "--claims", str(d / "ledger.parquet")]) == 0
    led = read_table(d / "ledger.parquet", CLAIMS_SCHEMA).set_index("claim_id")
    # data seeded with the chapter's numbers never "reproduce" them
    assert not (led["verdict"] == "reproduced").any() or set(
        led.index[led["verdict"] == "reproduced"]) <= {"eq-1.1-radius-grows",
                                                       "eq-1.10-block-model", "fig-tail-modes"}
    # tail/leg ratio: independent t interval of the log ratio
    v = read_table(d / "v.parquet")
    b = v[v.group == "biped"]
    lr = np.log(b.tail_length_m / b.leg_length_m)
    half = stats.t.ppf(0.975, lr.size - 1) * lr.std(ddof=1) / np.sqrt(lr.size)
    row = led.loc["1.2-tail-to-leg-biped"]
    assert row["ci_low"] == pytest.approx(np.exp(lr.mean() - half))
    assert row["verdict"] == "not_testable"
    # one-eighth: 2^(-b/a) of the published quadruped exponents, and 2^(-a/b) is not it
    assert led.loc["1.2-doubling-quadruped", "value"] == pytest.approx(2 ** (-0.69 / 0.23))
    assert abs(np.log(2 ** (-0.23 / 0.69) * 8)) > np.log(1.25)
    assert led.loc["1.2-doubling-quadruped", "verdict"] == "explained"
    # synchrony: the 1e-3 hip spring puts some group's tail within 20 % of the legs' beat
    sw = read_table(d / "sweep.parquet")
    soft = sw[sw.hip_factor == 1e-3]
    near = (np.abs(np.log(soft.geomean_ratio)) <= np.log(1.2)).any()
    row = led.loc["1.5-balance-not-locomotion"]
    assert row["verdict"] == ("conditional" if near else "not_testable")
    assert row["robustness"] == pytest.approx(
        sw.groupby("hip_factor")["asynchronous"].all().mean())
    # Figure 1.4: the slope p-value is the tests table's
    t = read_table(d / "tests.parquet").set_index("test")
    assert led.loc["fig-1.4", "value"] == pytest.approx(t.loc["sma_common_slope", "p_value"])
    assert (led.loc[["1.3-continuous-model", "1.5-living-animal"], "verdict"] == "open").all()
    # the mode-shape figure's row: sign changes of each drawn shape, counted here directly
    shapes = read_table(d / "shapes.parquet")
    nodes = shapes.groupby(["taxon", "mode"])["deflection"].apply(
        lambda y: int((np.diff(np.sign(y.to_numpy())) != 0).sum()))
    expect = nodes.index.get_level_values("mode") - 1
    assert led.loc["fig-tail-modes", "value"] == pytest.approx(np.mean(nodes == expect))
    assert led.loc["fig-tail-modes", "verdict"] == (
        "reproduced" if (nodes == expect).all() else "contradicted")
