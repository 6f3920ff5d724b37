"""Chapter 5's ledger: exact RBF interpolation, single-attribute baselines, detrended scores,
and verdicts that follow independent paired-difference intervals."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from ipsw9.io import validate_table
from ipsw9.reservoir.claims import chapter_claims, paired_difference
from ipsw9.reservoir.data import Dataset
from ipsw9.reservoir.evaluation import (
    detrended_scores,
    make_searches,
    single_attribute_baselines,
)
from ipsw9.reservoir.tables import SCORES_SCHEMA


def _dataset(small_wells):
    X, y, wells = small_wells
    t = np.tile(np.arange(30) * 2.0, 4)
    table = pd.DataFrame({"well": wells, "time_ms": t, "target": y,
                          **{f"a{j}": X[:, j] for j in range(3)}})
    return Dataset(table, ["a0", "a1", "a2"], "target")


def test_rbfn_exact_interpolates_the_training_targets(small_wells):
    X, y, _ = small_wells
    nested, _ = make_searches("rbfn_exact", {"sigma": [2.0]}, "correlation")
    assert nested.estimator.ridge == 0.0
    est = nested.estimator.set_params(sigma=2.0).fit(X[:40], y[:40])
    np.testing.assert_allclose(est.predict(X[:40]), y[:40], atol=1e-6)


def test_single_attribute_baselines_are_leave_one_well_out_lines(small_wells):
    ds = _dataset(small_wells)
    res = single_attribute_baselines(ds)
    X, y, wells = small_wells
    got = res.scores[(res.scores.method == "baseline:a0") & (res.scores.protocol == "nested")
                     ].set_index("well")["correlation"]
    for w in ("A", "B", "C", "D"):
        test = wells == w
        slope, icpt = np.polyfit(X[~test, 0], y[~test], 1)
        r = np.corrcoef(slope * X[test, 0] + icpt, y[test])[0, 1]
        assert got[w] == pytest.approx(r)
    validate_table(res.scores, SCORES_SCHEMA)  # baseline:<attribute> names are accepted
    assert set(res.scores.method) == {"baseline:a0", "baseline:a1", "baseline:a2"}


@pytest.mark.parametrize("bad", ["baseline:", "ridge", "rbfn_exactly"])
def test_scores_schema_rejects_unknown_methods(small_wells, bad):
    res = single_attribute_baselines(_dataset(small_wells))
    res.scores.loc[0, "method"] = bad
    with pytest.raises(ValueError, match="method"):
        validate_table(res.scores, SCORES_SCHEMA)


def test_detrended_scores_remove_each_wells_line_in_time():
    rng = np.random.default_rng(1)
    t = np.tile(np.arange(50.0), 2)
    wells = np.repeat(["A", "B"], 50)
    trend = 3.0 * t
    true = trend + rng.normal(size=100)
    pred = trend + rng.normal(size=100)  # shares only the trend with the truth
    df = pd.DataFrame({"method": "mlr", "protocol": "nested", "well": wells, "time_ms": t,
                       "true": true, "predicted": pred})
    out = detrended_scores(df).set_index("well")
    for w in ("A", "B"):
        m = wells == w
        ra = true[m] - np.polyval(np.polyfit(t[m], true[m], 1), t[m])
        rb = pred[m] - np.polyval(np.polyfit(t[m], pred[m], 1), t[m])
        assert out.loc[w, "correlation_detrended"] == pytest.approx(np.corrcoef(ra, rb)[0, 1])
        assert out.loc[w, "correlation"] == pytest.approx(np.corrcoef(true[m], pred[m])[0, 1])
        assert out.loc[w, "correlation"] > 0.99 and abs(out.loc[w, "correlation_detrended"]) < 0.4


def _scores(per_method):
    return pd.DataFrame([
        {"method": m, "protocol": protocol, "well": f"W{i}", "n": 10, "correlation": r,
         "l2_error_sigma": 1.0, "l1_error_sigma": 1.0}
        for m, rs in per_method.items() for i, r in enumerate(rs)
        for protocol in ("nested", "chapter")])


def test_verdicts_follow_paired_intervals():
    mlr = np.array([0.50, 0.62, 0.41, 0.70, 0.55, 0.66])
    jitter = np.array([0.01, -0.01, 0.02, -0.02, 0.0, 0.005])
    scores = _scores({"mlr": mlr, "gam": mlr + jitter,
                      "grnn": mlr + 0.08 + jitter,
                      "rbfn_exact": mlr - 0.3, "rbfn": mlr - 0.1, "spline": mlr + 0.02,
                      "baseline:bg_vel": mlr + 0.1, "baseline:amp": mlr - 0.4})
    det = pd.DataFrame({"method": "baseline:bg_vel", "protocol": "nested", "well": ["W0"],
                        "n": [10], "correlation": [0.6], "correlation_detrended": [0.1]})
    led = chapter_claims(scores, det, {}, data="real").set_index("claim_id")
    # independent paired t interval of GAM - MLR: contains 0, so "no improvement" holds
    d = (scores.query("method == 'gam' and protocol == 'nested'").correlation.to_numpy() - mlr)
    lo, hi = stats.t.interval(0.95, d.size - 1, d.mean(), stats.sem(d))
    assert led.loc["5.4.4-gam-vs-mlr", "ci_low"] == pytest.approx(lo)
    assert (lo <= 0 <= hi) and led.loc["5.4.4-gam-vs-mlr", "verdict"] == "reproduced"
    assert led.loc["5.3.3-grnn-best", "verdict"] == "reproduced"
    assert paired_difference(scores, "grnn", "mlr")[1] > 0
    # the best single attribute beats every method: the results are that attribute's
    assert led.loc["5.6-one-attribute", "value"] == pytest.approx((mlr + 0.1).mean()
                                                                  / (mlr + 0.08).mean(),
                                                                  rel=0.02)
    assert led.loc["5.6-one-attribute", "verdict"] == "reproduced"
    # spline is not the best (GRNN is): contradicted
    assert led.loc["5.6-spline-best", "verdict"] == "contradicted"
    # the published numbers come from wells we do not have
    assert (led.loc[led.index.str.startswith("5-published"), "verdict"] == "not_testable").all()
    # a science change that flips the comparison flips the verdict
    flipped = _scores({"mlr": mlr, "gam": mlr + 0.1 + jitter})
    led2 = chapter_claims(flipped, det.iloc[:0], {}, data="real").set_index("claim_id")
    assert led2.loc["5.4.4-gam-vs-mlr", "verdict"] == "contradicted"
    # synthetic data cannot decide these
    led3 = chapter_claims(scores, det, {}, data="synthetic").set_index("claim_id")
    assert led3.loc["5.4.4-gam-vs-mlr", "verdict"] == "not_testable"


def test_training_size_curve_uses_equal_sizes_and_learns_with_more_points(small_wells):
    from ipsw9.reservoir.evaluation import training_size_curve

    ds = _dataset(small_wells)
    curve = training_size_curve(ds, [8, 30, 1000], grnn_sigma=1.0, rbf_sigma=2.0, seeds=(0, 1))
    assert sorted(curve.n_train.unique()) == [8, 30, 90]      # capped at 3 wells x 30 rows
    assert len(curve) == 2 * 3 * 2 * 4                        # methods x sizes x seeds x wells
    mean = curve.groupby(["method", "n_train"])["correlation"].mean()
    assert mean["grnn", 90] > mean["grnn", 8]


def test_size_and_beta_rows_follow_their_numbers():
    mlr = np.array([0.5, 0.6, 0.55])
    scores = _scores({"mlr": mlr, "grnn": mlr})
    rows = []
    for n, gain in ((10, 0.1), (100, 0.01)):
        for i in range(3):
            rows += [{"method": "grnn", "n_train": n, "seed": 0, "well": f"W{i}",
                      "correlation": 0.5},
                     {"method": "rbfn_exact", "n_train": n, "seed": 0, "well": f"W{i}",
                      "correlation": 0.5 + gain}]
    curve = pd.DataFrame(rows)
    chosen = {"spline": {"chapter": {"best": {"alpha": 0.15, "beta": 0.0},
                                     "candidates": [{"beta": 0.0}, {"beta": 1.0}]},
                         "nested": {"W0": {"alpha": 0.15, "beta": 0.0},
                                    "W1": {"alpha": 0.15, "beta": 1.0}}}}
    det = pd.DataFrame(columns=["method", "protocol", "well", "n", "correlation",
                                "correlation_detrended"])
    led = chapter_claims(scores, det, chosen, data="real", size_curve=curve).set_index(
        "claim_id")
    assert led.loc["5.3.2-grnn-rbfn-size", "verdict"] == "reproduced"
    assert led.loc["5.3.2-grnn-rbfn-size", "value"] == pytest.approx(0.1)
    assert led.loc["5.5.3-beta", "verdict"] == "reproduced"
    assert led.loc["5.5.3-beta", "robustness"] == 0.5
    worse = curve.assign(correlation=np.where(curve.method == "rbfn_exact", 0.3, 0.5))
    chosen["spline"]["chapter"]["best"]["beta"] = 1.0
    led = chapter_claims(scores, det, chosen, data="real", size_curve=worse).set_index(
        "claim_id")
    assert led.loc["5.3.2-grnn-rbfn-size", "verdict"] == "contradicted"
    assert led.loc["5.5.3-beta", "verdict"] == "contradicted"


def _ledger_rows(best_alpha=0.15, detrended_gain=0.3, exact=True, data="real"):
    mlr = np.array([0.50, 0.62, 0.41, 0.70, 0.55, 0.66])
    per = {"mlr": mlr, "grnn": mlr + 0.05, "gam": mlr + 0.01, "spline": mlr + 0.02,
           "rbfn": mlr - 0.1, "rbfn_exact": mlr - 0.2 if exact else np.full(6, np.nan)}
    scores = _scores(per)
    det_r = detrended_gain + np.array([0.05, -0.05, 0.1, -0.1, 0.02, -0.02])
    det = pd.DataFrame({"method": "grnn", "protocol": "nested",
                        "well": [f"W{i}" for i in range(6)], "n": 10,
                        "correlation": mlr + 0.05, "correlation_detrended": det_r})
    chosen = {"spline": {"chapter": {"best": {"alpha": best_alpha}},
                         "nested": {f"W{i}": {"alpha": a}
                                    for i, a in enumerate([0.15, 0.15, 0.3, 0.15])}}}
    led = chapter_claims(scores, det, chosen, data=data).set_index("claim_id")
    return led, per, det_r


def test_published_and_figure_rows_are_our_wells_numbers_and_not_testable():
    led, per, _ = _ledger_rows()
    for m, cid in (("mlr", "5-published-mlr"), ("grnn", "5-published-grnn"),
                   ("gam", "5-published-gam"), ("spline", "5-published-spline")):
        row = led.loc[cid]
        lo, hi = stats.t.interval(0.95, 5, per[m].mean(), stats.sem(per[m]))
        assert row["verdict"] == "not_testable"  # the chapter's 12 wells are not public
        assert (row["value"], row["ci_low"], row["ci_high"]) == pytest.approx(
            (per[m].mean(), lo, hi))
    for fig, m in (("fig-5.5-5.6", "grnn"), ("fig-5.7-5.8", "gam"),
                   ("fig-5.11-5.12", "spline")):
        row = led.loc[fig]
        assert row["verdict"] == "not_testable"
        assert row["value"] == pytest.approx(per[m].max()) and row["n_trials"] == 6
    # the same on synthetic wells
    syn, _, _ = _ledger_rows(data="synthetic")
    assert syn.loc["5-published-mlr", "verdict"] == "not_testable"
    assert syn.loc["fig-5.5-5.6", "verdict"] == "not_testable"


@pytest.mark.parametrize("best_alpha, detrended_gain, exact",
                         [(0.15, 0.3, True), (0.3, -0.3, True), (0.15, 0.0, False)])
def test_alpha_detrended_and_exact_rbfn_rows_follow_their_numbers(best_alpha, detrended_gain,
                                                                  exact):
    led, per, det_r = _ledger_rows(best_alpha, detrended_gain, exact)
    row = led.loc["eq-5.16-alpha"]
    assert row["verdict"] == ("reproduced" if best_alpha == 0.15 else "contradicted")
    assert row["value"] == best_alpha and row["robustness"] == 0.75  # 3 of 4 folds chose 0.15
    # within-well skill of the best method (grnn here), by an independent t interval
    lo, hi = stats.t.interval(0.95, 5, det_r.mean(), stats.sem(det_r))
    row = led.loc["5.6-detrended"]
    assert row["verdict"] == ("reproduced" if lo > 0 else "contradicted")
    assert (row["value"], row["ci_low"], row["ci_high"]) == pytest.approx((det_r.mean(), lo, hi))
    row = led.loc["eq-5.8-rbfn-exact"]
    if exact:   # scored: the exact interpolant exists; value is ridge - exact, paired
        assert row["verdict"] == "reproduced"
        assert row["value"] == pytest.approx((per["rbfn"] - per["rbfn_exact"]).mean())
    else:       # never scored (every fold failed): the equation is not checked
        assert row["verdict"] == "open"
