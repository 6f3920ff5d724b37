"""Chapter 1's ledger pieces: smatr's common-slope weighting, and the hip/bone sweep."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import stats

from ipsw9.dinosaurs import lines as ln
from ipsw9.dinosaurs import tail as tl
from ipsw9.dinosaurs.claims import swapped_factor

# the material of the default config (the schema's defaults: written once, there)
_SCHEMA = yaml.safe_load((Path(__file__).resolve().parents[2] / "workflow" / "schemas"
                          / "dinosaurs.schema.yaml").read_text())
MATERIAL = tl.tail_material({k: v["default"] for k, v in
                             _SCHEMA["properties"]["tail"]["properties"].items()})


def tail_of(*args, **kw):
    """``TaperedTail`` of the default material with ``length``, ``base_radius`` and overrides."""
    return replace(MATERIAL, **dict(zip(("length", "base_radius"), args)), **kw)


def _pair(n, seed, r=0.7):
    z = np.random.default_rng(seed).multivariate_normal([0, 0], [[1, r], [r, 1]], size=2 * n)
    return z[:, 0], z[:, 1], np.repeat(["a", "b"], n)


def test_common_slope_statistic_uses_smatr_weights():
    # independent: profile the (n-1)-weighted likelihood on a fine grid for the common slope,
    # then weigh each group's log ratio by n_i - 2.5 as smatr's slope.com does
    x, y, g = _pair(9, 4)
    res = ln.common_slope_test(x, y, g, "sma")
    parts = [(x[g == k], y[g == k]) for k in ("a", "b")]
    mom = np.array([[np.var(u, ddof=1), np.var(w, ddof=1), np.cov(u, w)[0, 1]]
                    for u, w in parts])
    vx, vy, cxy = mom.T
    n = np.full(2, 9.0)

    def terms(b):
        l1 = (b**2 * vx + 2 * b * cxy + vy) / (2 * abs(b))
        l2 = (b**2 * vx - 2 * b * cxy + vy) / (2 * abs(b))
        bi = np.sign(cxy) * np.sqrt(vy / vx)
        l10 = (bi**2 * vx + 2 * bi * cxy + vy) / (2 * abs(bi))
        l20 = (bi**2 * vx - 2 * bi * cxy + vy) / (2 * abs(bi))
        return np.log(l1 * l2 / (l10 * l20))

    grid = np.exp(np.linspace(-1.5, 1.5, 200001)) * np.sign(cxy.sum())
    prof = np.array([(n - 1) @ terms(b) for b in grid[::100]])
    b_hat = grid[::100][prof.argmin()]
    assert res.estimate == pytest.approx(b_hat, rel=5e-3)
    assert res.statistic == pytest.approx((n - 2.5) @ terms(res.estimate), rel=1e-9)
    assert res.p_value == pytest.approx(stats.chi2.sf(res.statistic, 1))


@pytest.mark.slow
@pytest.mark.parametrize("n", [8, 12, 20])
def test_common_slope_test_holds_its_size_tightly(n):
    # 2000 null simulations: the rejection rate's standard error is 0.5 %; with n - 1
    # weights the rate at n = 8 was 8.4 %
    rejections = np.mean([ln.common_slope_test(*_pair(n, 10_000 * n + s), "sma").p_value < 0.05
                          for s in range(2000)])
    assert 0.035 <= rejections <= 0.065


def test_swapped_factor_gives_the_chapters_round_numbers():
    assert swapped_factor(0.23, 0.69) == pytest.approx(1 / 8)
    assert swapped_factor(0.45, 0.39) == pytest.approx(0.548, abs=1e-3)


def _table(n=6):
    rng = np.random.default_rng(0)
    leg = rng.uniform(0.5, 3.0, 2 * n)
    return pd.DataFrame({"taxon": [f"t{i}" for i in range(2 * n)],
                         "group": np.repeat(["biped", "quadruped"], n),
                         "leg_length_m": leg, "tail_length_m": 2.2 * leg,
                         "tail_radius_m": 0.05 * leg})


def test_sweep_at_the_default_hip_is_the_chapters_modes():
    table, template = _table(), tail_of(length=1.0, base_radius=1.0)
    sw = tl.synchrony_sweep(table, template, [1.0], [template.column_fraction], n_blocks=16, band=0.2)
    modes, _ = tl.taxon_modes(table, template, n_blocks=16, n_modes=1)
    ref = np.exp(np.log(modes["ratio"]).groupby(modes["group"]).mean())
    got = sw.set_index("group")["geomean_ratio"]
    np.testing.assert_allclose(got[ref.index], ref, rtol=1e-10)
    # EI ~ c^4 while mass does not depend on c: frequencies scale as c^2
    sw2 = tl.synchrony_sweep(table, template, [1.0], [0.5], n_blocks=16, band=0.2)
    np.testing.assert_allclose(sw2["geomean_ratio"] / sw["geomean_ratio"], (0.5 / 0.35) ** 2,
                               rtol=1e-9)


def test_hinged_hip_gives_the_pinned_free_beam():
    # uniform Euler-Bernoulli beam: first flexible mode of pinned-free (beta L = 3.9266)
    # over the clamped-free first mode (1.8751), squared
    table = _table(2)
    uniform = tail_of(length=1.0, base_radius=1.0, tip_fraction=1.0,
                             rotary_inertia=False)
    sw = tl.synchrony_sweep(table, uniform, [1.0, 0.0], [0.35], n_blocks=120, band=0.2)
    r = sw.pivot_table(index="group", columns="hip_factor", values="geomean_ratio")
    np.testing.assert_allclose(r[0.0] / r[1.0], (3.9266 / 1.8751) ** 2, rtol=0.01)


def test_synchrony_crossings_interpolate_where_the_ratio_is_one():
    from ipsw9.dinosaurs.claims import synchrony_crossings

    # ratio = (h / 1e-3)^0.5: equals 1 at h = 1e-3 exactly, in log-log it is a straight line
    h = np.array([1e-5, 1e-4, 1e-2, 1.0, 0.0])
    sweep = pd.DataFrame({"group": "biped", "hip_factor": h, "column_fraction": 0.35,
                          "geomean_ratio": np.where(h > 0, np.sqrt(np.maximum(h, 1e-300) / 1e-3),
                                                    5.0)})
    np.testing.assert_allclose(synchrony_crossings(sweep), [1e-3], rtol=1e-12)


def _shapes(nodes_of_mode):
    s = (np.arange(20) + 0.5) / 20
    rows = [pd.DataFrame({"taxon": "t", "group": "biped", "mode": k, "s_over_length": s,
                          "deflection": np.cos(np.pi * (nodes_of_mode(k) + 0.5) * s)})
            for k in (1, 2, 3)]
    return pd.concat(rows, ignore_index=True)


def test_mode_shape_verdict_follows_the_node_count():
    from ipsw9.dinosaurs.claims import mode_shape_claim

    # cos(pi (m + 1/2) s) has m sign changes on (0, 1): a cantilever's k - 1 nodes
    good = mode_shape_claim(_shapes(lambda k: k - 1), "synthetic")
    assert (good.verdict, good.value) == ("reproduced", 1.0)
    bad = mode_shape_claim(_shapes(lambda k: 0), "synthetic")  # modes 2, 3 without nodes
    assert bad.verdict == "contradicted" and bad.value == pytest.approx(1 / 3)


def test_the_block_model_modes_have_k_minus_1_nodes():
    # tapered tails of the default material: the oscillation property of the chain
    table = _table(3)
    template = tail_of(length=1.0, base_radius=1.0)
    _, shapes = tl.taxon_modes(table, template, n_blocks=40, n_modes=4)
    long = tl.mode_shape_table(table, shapes, list(table.index))
    nodes = tl.mode_nodes(long)
    assert (nodes["nodes"] == nodes["mode"] - 1).all()


# ---- chapter_claims on small hand-made tables: each measurement row's verdict by its rule


def _ledger_inputs(*, agrees=(True, False), p=None, a_ci=(0.3, 0.6), thick_low=1.2,
                   inv_var=(0.5, 0.05)):
    from ipsw9.dinosaurs.scaling import PUBLISHED_EXPONENTS

    p = {"sma_common_slope": 0.4, "sma_common_elevation": 0.01, "F_beam_pendulum_1_1": 0.001,
         "LR_cantilever": 0.3, **(p or {})}
    verbal = pd.DataFrame([
        {"group": g, "claim": "geometric-mean L_tail / L_leg", "stated": s, "estimate": s,
         "ci_low": s - 0.2, "ci_high": s + 0.2, "data_agrees": ok}
        for g, s, ok in (("biped", 2.0, agrees[0]), ("quadruped", 2.8, agrees[1]))]
        + [{"group": "all", "claim": "R_tail(biped) / R_tail(quadruped) at equal L_leg",
            "stated": np.nan, "estimate": thick_low + 0.3, "ci_low": thick_low,
            "ci_high": thick_low + 0.6, "data_agrees": np.nan}])
    tests = pd.DataFrame([{"group": g, "test": t, "statistic": 1.0, "p_value": p[t]}
                          for g, t in (("all", "sma_common_slope"),
                                       ("all", "sma_common_elevation"),
                                       ("biped", "F_beam_pendulum_1_1"),
                                       ("quadruped", "F_beam_pendulum_1_1"),
                                       ("biped", "LR_cantilever"))])
    scaling = pd.DataFrame([
        {"group": g, "fit": "optimal_exponents", "parameter": k, "estimate": v,
         "ci_low": v + a_ci[0] - 0.45, "ci_high": v + a_ci[1] - 0.45}
        for g, (a, b) in PUBLISHED_EXPONENTS.items() for k, v in (("a", a), ("b", b))])
    rng = np.random.default_rng(0)
    invariants = pd.DataFrame({"group": np.repeat(["biped", "quadruped"], 6),
                               "log10_invariant_1_1": rng.normal(0, np.sqrt(inv_var[0]), 12),
                               "log10_optimal_1_2": rng.normal(0, np.sqrt(inv_var[1]), 12)})
    synchrony = pd.DataFrame([{"group": g, "statistic": "geomean_ratio_mode1", "estimate": 9.4,
                               "ci_low": 8.0, "ci_high": 11.0, "p_value": np.nan, "n": 6}
                              for g in ("biped", "quadruped")])
    sweep = pd.DataFrame([{"group": g, "hip_factor": h, "column_fraction": 0.35,
                           "geomean_ratio": 5.0, "asynchronous": True}
                          for g in ("biped", "quadruped") for h in (1.0, 0.0)])
    convergence = pd.DataFrame({"n_blocks": [10, 40], "relative_error": [0.02, 0.001]})
    shapes = _shapes(lambda k: k - 1)
    return verbal, tests, scaling, invariants, synchrony, sweep, convergence, shapes


def _led(data="real", **kw):
    from ipsw9.dinosaurs.claims import chapter_claims

    return chapter_claims(*_ledger_inputs(**kw), data=data, alpha=0.05).set_index("claim_id")


@pytest.mark.parametrize("kw", [
    {},
    {"agrees": (False, True), "p": {"sma_common_slope": 0.01, "F_beam_pendulum_1_1": 0.2,
                                    "LR_cantilever": 0.01},
     "a_ci": (0.5, 0.6), "thick_low": 0.9, "inv_var": (0.05, 0.5)},
])
def test_measurement_rows_follow_their_rules_on_real_data(kw):
    from ipsw9.dinosaurs.scaling import PUBLISHED_EXPONENTS

    led = _led(**kw)
    inputs = _ledger_inputs(**kw)
    verbal, tests, scaling, invariants = inputs[:4]
    p = tests.set_index(["group", "test"])["p_value"]
    ratio = verbal.set_index("group")["data_agrees"]
    assert led.loc["1.2-tail-to-leg-biped", "verdict"] == (
        "reproduced" if ratio["biped"] else "contradicted")
    assert led.loc["1.2-tail-to-leg-quadruped", "verdict"] == (
        "reproduced" if ratio["quadruped"] else "contradicted")
    # Figure 1.4: one common slope (not rejected), two elevations (rejected)
    assert led.loc["fig-1.4", "verdict"] == (
        "reproduced" if p["all", "sma_common_slope"] > 0.05
        and p["all", "sma_common_elevation"] < 0.05 else "contradicted")
    # Figure 1.5: (1.1) rejected in both groups and (1.2)'s invariant less variable
    v11 = invariants.groupby("group")["log10_invariant_1_1"].var().max()
    v12 = invariants.groupby("group")["log10_optimal_1_2"].var().max()
    rejected = p["biped", "F_beam_pendulum_1_1"] < 0.05 > p["quadruped", "F_beam_pendulum_1_1"]
    assert led.loc["fig-1.5", "verdict"] == (
        "reproduced" if rejected and v12 < v11 else "contradicted")
    assert led.loc["fig-1.5", "value"] == pytest.approx(v11 / v12)
    fit = scaling.set_index(["group", "parameter"])
    for g, cid in (("biped", "eq-1.2-biped"), ("quadruped", "eq-1.2-quadruped")):
        inside = all(fit.loc[(g, k), "ci_low"] <= v <= fit.loc[(g, k), "ci_high"]
                     for k, v in zip("ab", PUBLISHED_EXPONENTS[g]))
        assert led.loc[cid, "verdict"] == ("reproduced" if inside else "contradicted")
    thick = verbal[verbal.claim.str.startswith("R_tail(biped)")].iloc[0]
    assert led.loc["1.2-thicker-biped-tails", "verdict"] == (
        "reproduced" if thick["ci_low"] > 1 else "contradicted")
    assert led.loc["1.2-cantilever-bipeds", "verdict"] == (
        "reproduced" if p["biped", "LR_cantilever"] > 0.05 else "contradicted")
    # the arithmetic rows do not depend on the data: 2^(-b/a) is 0.548 and 1/8
    for g, cid in (("biped", "1.2-doubling-biped"), ("quadruped", "1.2-doubling-quadruped")):
        a, b = PUBLISHED_EXPONENTS[g]
        assert led.loc[cid, "verdict"] == "explained"
        assert led.loc[cid, "value"] == pytest.approx(2 ** (-b / a))
    assert led.loc["eq-1.1-radius-grows", "verdict"] == "reproduced"  # 2^(4/2) = 4 > 1
    assert led.loc["eq-1.1-radius-grows", "value"] == 4.0
    assert led.loc["eq-1.10-block-model", "verdict"] == "reproduced"  # 0.1 % < 1 %
    # seeded with the chapter's own numbers, none of the measurement rows is decided
    syn = _led(data="synthetic", **kw)
    for cid in ("1.2-tail-to-leg-biped", "1.2-tail-to-leg-quadruped", "fig-1.4", "fig-1.5",
                "eq-1.2-biped", "eq-1.2-quadruped", "1.2-thicker-biped-tails",
                "1.2-cantilever-bipeds"):
        assert syn.loc[cid, "verdict"] == "not_testable"


def test_block_model_row_fails_when_the_beam_is_not_recovered():
    inputs = list(_ledger_inputs())
    inputs[6] = pd.DataFrame({"n_blocks": [10, 40], "relative_error": [0.2, 0.05]})
    from ipsw9.dinosaurs.claims import chapter_claims

    led = chapter_claims(*inputs, data="real", alpha=0.05).set_index("claim_id")
    assert led.loc["eq-1.10-block-model", "verdict"] == "contradicted"
    assert led.loc["eq-1.10-block-model", "value"] == 0.05


def _synchrony(shares):
    rows = []
    for g, share in zip(("biped", "quadruped"), shares):
        rows += [{"group": g, "statistic": "geomean_ratio_mode1", "estimate": 9.0,
                  "ci_low": 8.0, "ci_high": 10.0, "p_value": np.nan, "n": 10},
                 {"group": g, "statistic": "share_with_mode_within_0.2", "estimate": share,
                  "ci_low": np.nan, "ci_high": np.nan, "p_value": np.nan, "n": 10}]
    return pd.DataFrame(rows)


@pytest.mark.parametrize("shares", [(0.0, 0.0), (0.0, 0.1)])
def test_frequency_ratio_row_follows_the_share_near_synchrony(shares):
    from ipsw9.dinosaurs.claims import frequency_ratio_claim

    real = frequency_ratio_claim(_synchrony(shares), "real")
    assert (real.claim_id, real.verdict) == (
        "fig-frequency-ratio", "reproduced" if max(shares) == 0 else "contradicted")
    assert real.value == max(shares) and real.n_trials == 20
    assert "within 20 %" in real.evidence
    # synthetic taxa carry the chapter's own proportions: they cannot decide it
    syn = frequency_ratio_claim(_synchrony(shares), "synthetic")
    assert syn.verdict == "not_testable"
    # and the ledger carries the row
    inputs = list(_ledger_inputs())
    inputs[4] = pd.concat([inputs[4], _synchrony(shares)]).drop_duplicates(
        ["group", "statistic"], keep="last")
    from ipsw9.dinosaurs.claims import chapter_claims

    led = chapter_claims(*inputs, data="real", alpha=0.05).set_index("claim_id")
    assert led.loc["fig-frequency-ratio", "verdict"] == real.verdict


def _driven(small_gain, big_gain=0.57, periods=3.0):
    """Tip swings A sin(2 pi t) against a linear steady state of amplitude 1 (per case)."""
    t = np.linspace(0, periods, 241)
    rows = []
    for g, taxon in (("biped", "b1"), ("quadruped", "q1")):
        for case, gain in (("stride_small", small_gain), ("stride_large", 1.0),
                           ("resonant_small", 0.7), ("resonant_large", big_gain)):
            lin = np.sin(2 * np.pi * t)
            # a decaying start-up transient: only the last period counts
            tip = gain * lin + 0.5 * np.exp(-5 * t) * np.cos(2 * np.pi * t)
            rows.append(pd.DataFrame({"taxon": taxon, "group": g, "case": case,
                                      "drive_hz": 1.0, "t_s": t, "t_over_period": t,
                                      "hip_yaw_rad": 1e-3 * lin, "tip_y_m": tip,
                                      "tip_y_linear_m": lin}))
    return pd.concat(rows, ignore_index=True)


@pytest.mark.parametrize("small_gain", [1.004, 1.05])
def test_driven_tail_row_follows_the_small_drive_against_linear_theory(small_gain):
    from ipsw9.dinosaurs.claims import LINEAR_TOLERANCE, driven_tail_claim

    row = driven_tail_claim(_driven(small_gain), "synthetic")
    # last period: the transient is down to 0.5 e^-10 ~ 2e-5, so the swing ratio is the gain
    assert row.value == pytest.approx(small_gain - 1, abs=1e-4)
    assert (row.claim_id, row.verdict) == (
        "fig-tail-simulation",
        "reproduced" if small_gain - 1 < LINEAR_TOLERANCE else "contradicted")
    assert "biped 0.57" in row.evidence and row.n_trials == 2
