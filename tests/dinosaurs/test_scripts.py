"""The chapter's thin scripts chained by hand, and the Snakemake target on a user's CSV."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from ipsw9.io import read_table

ROOT = Path(__file__).resolve().parents[2]
SCRIPTS = ROOT / "scripts" / "dinosaurs"
SMALL_TAIL = {"n_blocks": 12, "convergence_blocks": [10, 80], "fe_elements": 40,
              "sim_blocks": 4, "n_strides": 2, "resonant_periods": 2}


def script(name: str):
    spec = importlib.util.spec_from_file_location(f"dino_{name}", SCRIPTS / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.main


@pytest.fixture(scope="module")
def chain(tmp_path_factory):
    d = tmp_path_factory.mktemp("dino")
    p = lambda obj: ["--params", json.dumps(obj)]  # noqa: E731
    assert script("simulate")([*p({"seed": 3, "n_biped": 10, "n_quadruped": 10}),
                               "--out", str(d / "m.parquet"), "--truth", str(d / "t.json")]) == 0
    assert script("validate")([*p({}), "--input", str(d / "m.parquet"), "--out",
                               str(d / "v.parquet"), "--dropped", str(d / "drop.parquet")]) == 0
    assert script("scaling")([*p({"n_boot": 200}), "--table", str(d / "v.parquet"),
                              "--scaling", str(d / "scaling.parquet"),
                              "--tests", str(d / "tests.parquet"),
                              "--invariants", str(d / "inv.parquet"),
                              "--claims", str(d / "claims.parquet")]) == 0
    assert script("tail_modes")([*p(SMALL_TAIL), "--table", str(d / "v.parquet"),
                                 "--modes", str(d / "modes.parquet"),
                                 "--shapes", str(d / "shapes.parquet"),
                                 "--convergence", str(d / "conv.parquet"),
                                 "--synchrony", str(d / "sync.parquet"),
                                 "--simulation", str(d / "sim.parquet")]) == 0
    assert script("summary")([*p({"k": 1}), "--scaling", str(d / "scaling.parquet"),
                              "--tests", str(d / "tests.parquet"),
                              "--claims", str(d / "claims.parquet"),
                              "--synchrony", str(d / "sync.parquet"),
                              "--convergence", str(d / "conv.parquet"),
                              "--truth", str(d / "t.json"), "--inputs", str(d / "m.parquet"),
                              "--out", str(d / "summary.json")]) == 0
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


def test_figures_are_written(chain):
    out = chain / "figs"
    assert script("figures")(["--params", json.dumps({"synthetic": True}),
                              "--table", str(chain / "v.parquet"),
                              "--invariants", str(chain / "inv.parquet"),
                              "--modes", str(chain / "modes.parquet"),
                              "--shapes", str(chain / "shapes.parquet"),
                              "--simulation", str(chain / "sim.parquet"),
                              "--outdir", str(out)]) == 0
    names = {p.name for p in out.glob("*.png")}
    assert names == {"fig_1_4.png", "fig_1_5.png", "fig_tail_modes.png",
                     "fig_frequency_ratio.png", "fig_tail_simulation.png"}
    assert not list(out.glob(".*tmp*"))


def test_every_figure_title_states_the_data_kind(chain):
    spec = importlib.util.spec_from_file_location("dino_figures", SCRIPTS / "figures.py")
    figs = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(figs)
    modes = read_table(chain / "modes.parquet")
    made = {
        "1.4": figs.fig_1_4(read_table(chain / "v.parquet"), "real", 0.05),
        "1.5": figs.fig_1_5(read_table(chain / "inv.parquet"), "real"),
        "modes": figs.fig_modes(read_table(chain / "shapes.parquet"), modes, "real"),
        "ratio": figs.fig_ratio(modes, "real"),
        "sim": figs.fig_simulation(read_table(chain / "sim.parquet"), "real"),
    }
    for name, fig in made.items():
        titles = [fig._suptitle.get_text() if fig._suptitle else ""]
        titles += [ax.get_title() for ax in fig.axes]
        assert any("(real data)" in t for t in titles), (name, titles)
        figs.plt.close(fig)
    assert "Figure 1.4" in made["1.4"].axes[0].get_title()


def test_bad_input_fails_clearly_and_writes_nothing(chain, tmp_path):
    df = read_table(chain / "m.parquet")
    df.loc[4, "leg_length_m"] = -2.0
    csv = tmp_path / "bad.csv"
    df.to_csv(csv, index=False)
    with pytest.raises(ValueError, match=r"bad\.csv: column 'leg_length_m', row 5"):
        script("validate")(["--input", str(csv), "--out", str(tmp_path / "v.parquet"),
                            "--dropped", str(tmp_path / "d.parquet")])
    assert not list(tmp_path.glob("*.parquet")) and not list(tmp_path.glob(".*"))
    # with the switch the row is dropped and reported
    assert script("validate")(["--params", '{"drop_bad_rows": true}', "--input", str(csv),
                               "--out", str(tmp_path / "v.parquet"),
                               "--dropped", str(tmp_path / "d.parquet")]) == 0
    dropped = read_table(tmp_path / "d.parquet")
    assert dropped.row.tolist() == [5] and "leg_length_m" in dropped.reason[0]
    assert len(read_table(tmp_path / "v.parquet")) == len(df) - 1


@pytest.mark.slow
def test_snakemake_target_on_a_users_csv_with_bad_rows(chain, tmp_path):
    df = read_table(chain / "m.parquet").drop(columns=["source"])
    df.loc[2, "group"] = "unknown"
    csv = tmp_path / "mine.csv"
    df.to_csv(csv, index=False)
    cfg = {"dinosaurs": {"measurements": str(csv), "drop_bad_rows": True,
                         "scaling": {"n_boot": 100}, "tail": SMALL_TAIL}}
    (tmp_path / "my.yaml").write_text(yaml.safe_dump(cfg))
    wd = tmp_path / "wd"
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"),
                           "--directory", str(wd), "--configfile", str(tmp_path / "my.yaml"),
                           "--cores", "2", "dinosaurs"], capture_output=True, text=True,
                          timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    doc = json.loads((wd / "results" / "dinosaurs" / "summary.json").read_text())
    assert doc["data"] == "real"
    assert str(csv) in doc["provenance"]["inputs"]
    assert not (wd / "results" / "dinosaurs" / "measurements.parquet").exists()
    log = (wd / "results" / "logs" / "dinosaurs" / "validate_dinosaurs.log").read_text()
    assert "dropped row 3" in log
    modes = pd.read_parquet(wd / "results" / "dinosaurs" / "tail_modes.parquet")
    assert modes.taxon.nunique() == len(df) - 1
    assert np.isfinite(modes.ratio).all()


def test_claims_ledger_verdicts_match_independent_computations(chain):
    from scipy import stats

    from ipsw9.claims import CLAIMS_SCHEMA
    d = chain
    sweep = {"hip_factors": [1.0, 1e-3, 0.0], "sweep_column_fractions": [0.35],
             **SMALL_TAIL}
    assert script("claims")(["--params", json.dumps({"tail": sweep}),
                             "--table", str(d / "v.parquet"), "--verbal", str(d / "claims.parquet"),
                             "--tests", str(d / "tests.parquet"),
                             "--scaling", str(d / "scaling.parquet"),
                             "--invariants", str(d / "inv.parquet"),
                             "--synchrony", str(d / "sync.parquet"),
                             "--convergence", str(d / "conv.parquet"), "--data", "synthetic",
                             "--sweep", str(d / "sweep.parquet"),
                             "--out", str(d / "ledger.parquet")]) == 0
    led = read_table(d / "ledger.parquet", CLAIMS_SCHEMA).set_index("claim_id")
    # data seeded with the chapter's numbers never "reproduce" them
    assert not (led["verdict"] == "reproduced").any() or set(
        led.index[led["verdict"] == "reproduced"]) <= {"eq-1.1-radius-grows",
                                                       "eq-1.10-block-model"}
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
