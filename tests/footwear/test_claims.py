"""Chapter 2's ledger: the Gauss-Seidel reading of the printed A, unit-free conditioning, and
verdicts that follow the planted force-control outcomes."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from ipsw9.footwear.claims import (
    chapter_claims,
    equilibrated_cond,
    gauss_seidel_force_response,
    reference_point_conditioning,
)
from ipsw9.footwear.elastic_block import CHAPTER_A, CHAPTER_COND, cond2, force_response_matrix

#: the chapter's Lamé constants and bottom amplitudes (section 2.4)
CHAPTER = {"lam": 1.0, "mu": 0.5, "a": 0.5, "b": 0.5, "c": 0.5}


def test_gauss_seidel_converges_to_the_direct_solve():
    # on a small grid many sweeps reach the sparse-LU answer: the reading is of the same system
    gs = gauss_seidel_force_response(n=8, sweeps=[5000], **CHAPTER)
    _, c = force_response_matrix(8)
    assert gs["residual"].iloc[0] < 1e-10
    assert gs["cond"].iloc[0] == pytest.approx(c, rel=1e-6)


def test_about_600_sweeps_on_the_chapters_grid_give_the_printed_A():
    gs = gauss_seidel_force_response(sweeps=range(400, 801, 20), **CHAPTER)
    best = gs.loc[gs["rel_distance"].idxmin()]
    assert 500 <= best["sweeps"] <= 700
    assert best["rel_distance"] < 0.06
    assert best["cond"] == pytest.approx(CHAPTER_COND, rel=0.1)
    assert best["residual"] > 1e-3  # far from converged: that is the explanation


def test_conditioning_depends_on_units_but_the_equilibrated_one_does_not():
    A = CHAPTER_A
    assert reference_point_conditioning(A, np.array([0.0]))[0] == pytest.approx(cond2(A))
    spread = reference_point_conditioning(A, np.linspace(0, 1, 11))
    assert spread.max() / spread.min() > 1.15  # 122-147 for the printed A
    rng = np.random.default_rng(0)
    D1, D2 = np.diag(rng.uniform(0.1, 10, 3)), np.diag(rng.uniform(0.1, 10, 3))
    assert equilibrated_cond(D1 @ A @ D2) == pytest.approx(equilibrated_cond(A), rel=1e-6)
    assert equilibrated_cond(A) <= cond2(A)


def _inputs(iterations, friction_irr, dn, dt):
    el = {"grid_convergence": {"richardson_A": np.diag([0.7, 0.2, 0.1])},
          "readings": {"count": 1, "closest_A": [{"rel_distance": 0.4, "side": "standard",
                                                   "lame": "printed", "sign": 1.0}]},
          "figure_2_5": {"relative_force_change": 0.01, "relative_bc_change": 0.5}}
    st = {"max_origin_difference_mm": 0.001, "waypoints": 11, "max_kink_deg": 5.0,
          "waypoint_density": [], "origins": [[0, 0], [0.05, 0], [0, 0.05]],
          "fk_ik_max_error": 1e-15, "waypoint_density_exponent": -2.0}
    newton = [{"converged": True, "iterations": k} for k in iterations]
    case = {"probes": [{"irreversibility_max_percent": 1.0, "cond": 50.0}], "newton": newton,
            "optimisers": {}}
    fc = {"n_params": 34, "spline_reproduction_max_error": {"x": 0.01, "z": 0.2},
          "path_range": {"x": 8.0, "z": 60.0},
          "spline": {"locality": {"variable": 2, "knot": 14, "moved": 3.0, "max_change": 3.0,
                                  "share_near": 0.97, "other_variables_change": 0.0}},
          "cases": {"slip": case, "no_slip": {**case, "probes": [
        {"irreversibility_max_percent": 0.0, "cond": 40.0}]}},
          "friction_sweep": [{"friction": f, "max_irreversibility_percent": v}
                             for f, v in friction_irr]}
    idx = np.arange(5)
    base = 100 + 10 * idx
    runs = pd.concat([pd.DataFrame({"study": "run", "case": case_, "label": "human_path",
                                    "index": idx, "quantity": q, "value": v})
                      for q, scale in (("F_z", dn), ("F_x", dt), ("F_y", dt))
                      for case_, v in (("no_slip", base * 1.0), ("slip", base * (1 + scale)))],
                     ignore_index=True)
    return el, st, fc, runs


def test_verdicts_follow_the_model_outcomes():
    gs = pd.DataFrame({"sweeps": [590, 600], "rel_distance": [0.05, 0.04],
                       "cond": [150.0, 148.0], "residual": [0.1, 0.1]})
    el, st, fc, runs = _inputs([3, 7], [(0.1, 1.0), (0.6, 2.0)], 0.008, 0.4)
    led = chapter_claims(el, st, fc, runs, gs, data="synthetic").set_index("claim_id")
    assert led.loc["2.4-cond", "verdict"] == "explained"
    assert led.loc["2.4-cond", "value"] == 148.0
    assert led.loc["2.1-slip-mismatch", "verdict"] == "explained"
    assert led.loc["2.1-slip-mismatch", "value"] == pytest.approx(0.008)
    assert led.loc["2.6-closed-loop", "verdict"] == "contradicted"
    assert led.loc["2.6-resurface", "verdict"] == "contradicted"
    # the opposite world flips each verdict
    far = gs.assign(rel_distance=[0.3, 0.3])
    el, st, fc, runs = _inputs([3], [(0.1, 3.0), (0.6, 1.0)], 0.3, 0.3)
    fc["cases"]["slip"]["newton"][0]["converged"] = False
    led = chapter_claims(el, st, fc, runs, far, data="synthetic").set_index("claim_id")
    assert led.loc["2.4-cond", "verdict"] == "contradicted"
    assert led.loc["2.1-slip-mismatch", "verdict"] == "contradicted"
    assert led.loc["2.6-closed-loop", "verdict"] == "reproduced"
    assert led.loc["2.6-resurface", "verdict"] == "reproduced"


def _figure_rows(**changes):
    from ipsw9.footwear.claims import figure_claims

    _, st, fc, _ = _inputs([3], [(0.1, 1.0)], 0.0, 0.0)
    for key, value in changes.items():
        where, name = key.split("__")
        if where == "locality":
            fc["spline"]["locality"][name] = value
        elif where == "st":
            st[name] = value
        else:
            fc[where][name] = value
    return {c.claim_id: c for c in figure_claims(st, fc, data="real")}


def test_figure_2_2_verdict_follows_the_origin_difference():
    assert _figure_rows()["fig-2.2"].verdict == "reproduced"    # 1e-3 mm >> 1e-9 mm round-off
    # origins that change nothing beyond round-off: the figure's claim fails
    assert _figure_rows(st__max_origin_difference_mm=1e-10)["fig-2.2"].verdict == "contradicted"


def test_figure_2_6_verdict_follows_the_reproduction_error():
    row = _figure_rows()["fig-2.6"]
    assert row.verdict == "reproduced" and row.value == pytest.approx(0.2 / 60.0)
    bad = _figure_rows(spline_reproduction_max_error__x=1.0)["fig-2.6"]  # 12.5 % of 8 mm
    assert bad.verdict == "contradicted" and bad.value == pytest.approx(1 / 8)
    from ipsw9.footwear.claims import figure_claims

    _, st, fc, _ = _inputs([3], [(0.1, 1.0)], 0.0, 0.0)
    synthetic = {c.claim_id: c for c in figure_claims(st, fc, data="synthetic")}
    assert synthetic["fig-2.6"].verdict == "not_testable"  # not the chapter's human data


def test_figure_2_7_verdict_follows_the_locality():
    assert _figure_rows()["fig-2.7"].verdict == "reproduced"
    assert _figure_rows(locality__share_near=0.6)["fig-2.7"].verdict == "contradicted"
    assert _figure_rows(locality__other_variables_change=0.1)["fig-2.7"].verdict == \
        "contradicted"


def test_spline_locality_of_the_default_parametrisation():
    # independent: a not-a-knot cubic spline through the z knots with one value moved, its
    # change computed directly
    from scipy.interpolate import CubicSpline

    from ipsw9.footwear.path import DEFAULT_KNOTS, SplinePath, heel_toe_path, spline_locality


    sp = SplinePath.with_counts(DEFAULT_KNOTS)
    s = np.linspace(0, 1, 101)
    p = sp.fit(s, heel_toe_path(s, heel_toe_length=0.2, amplitude=1.0))
    loc = spline_locality(sp, p)
    k = sp.knots[2]
    bump = np.zeros(len(k))
    bump[len(k) // 2] = 3.0
    t = np.linspace(0, 1, 400)
    d = CubicSpline(k, bump)(t)
    near = (t >= k[len(k) // 2 - 1]) & (t <= k[len(k) // 2 + 1])
    assert loc["share_near"] == pytest.approx((d[near] ** 2).sum() / (d**2).sum())
    assert loc["max_change"] == pytest.approx(np.abs(d).max())
    assert loc["other_variables_change"] == 0.0
    assert loc["share_near"] > 0.9


def _inc(cond_bbar, error_bbar=(0.001, 0.001)):
    return {"nu": [0.3, 0.4999], "lam": [1.0, 2500.0], "n": 16, "check_n": 16,
            "cond_q1": [22.8, 18.2], "cond_bbar": list(cond_bbar), "error_q1": [0.002, 0.9],
            "error_bbar": list(error_bbar)}


def test_incompressible_verdict_follows_the_locking_free_values():
    from ipsw9.footwear.claims import incompressible_claim

    row = incompressible_claim(_inc([22.8, 25.8]), data="synthetic")
    # factor 1.13: barely depends on nu
    assert (row.claim_id, row.verdict) == ("2.4-incompressible", "contradicted")
    assert (row.value, row.ci_low, row.ci_high) == (25.8, 22.8, 25.8)
    assert "18.2" in row.evidence                 # the locked value is shown beside
    assert incompressible_claim(_inc([22.8, 60.0]), data="synthetic").verdict == "reproduced"
    # a B-bar that fails its closed-form check decides nothing
    assert incompressible_claim(_inc([22.8, 25.8], (0.001, 0.2)),
                                data="synthetic").verdict == "open"


def _world(chapter_like: bool):
    """Inputs where every verdicts() rule passes (the chapter's own A, 5 % irreversibility with
    slip, a singular Jacobian, 300 Nelder-Mead runs) or fails."""
    el, st, fc, runs = _inputs([3, 7], [(0.1, 1.0), (0.6, 2.0)], 0.008, 0.4)
    if chapter_like:
        el["grid_convergence"]["richardson_A"] = CHAPTER_A
        el["readings"]["closest_A"][0]["rel_distance"] = 0.02
        st["max_origin_difference_mm"] = 0.001
        fc["cases"]["slip"]["probes"] = [{"irreversibility_max_percent": 5.0, "cond": 2e6}]
        fc["cases"]["slip"]["optimisers"] = {"nelder-mead": {"runs": 2000,
                                                             "runs_to": {"0.05": 300}}}
    else:
        st["max_origin_difference_mm"], st["max_kink_deg"] = 0.02, 0.05
        fc["cases"]["slip"]["probes"] = [{"irreversibility_max_percent": 0.0, "cond": 30.0}]
        fc["cases"]["slip"]["optimisers"] = {"nelder-mead": {"runs": 2000,
                                                             "runs_to": {"0.05": None}}}
    return el, st, fc, runs


@pytest.mark.parametrize("chapter_like, gs_distance", [(True, 0.3), (False, 0.3), (False, 0.04)])
def test_every_verdict_table_row_follows_its_rule(chapter_like, gs_distance):
    el, st, fc, runs = _world(chapter_like)
    gs = pd.DataFrame({"sweeps": [600], "rel_distance": [gs_distance], "cond": [148.0],
                       "residual": [0.1]})
    led = chapter_claims(el, st, fc, runs, gs, data="synthetic").set_index("claim_id")
    A = np.asarray(el["grid_convergence"]["richardson_A"], float)
    # the rules of ipsw9.footwear.verdict, recomputed from the raw numbers
    d = min(np.linalg.norm(s * A - CHAPTER_A) for s in (1, -1)) / np.linalg.norm(CHAPTER_A)
    c = np.linalg.cond(A, 2)
    unconverged = gs_distance < 0.1 and abs(148.0 / CHAPTER_COND - 1) < 0.1

    def off(ok):  # a failed A check is explained by the unconverged Gauss-Seidel solve
        return "reproduced" if ok else ("explained" if unconverged else "contradicted")

    assert led.loc["eq-2.4-A", "verdict"] == off(d < 0.1)
    assert led.loc["2.4-readings", "verdict"] == off(
        el["readings"]["closest_A"][0]["rel_distance"] < 0.1)
    assert led.loc["2.4-cond", "verdict"] == off(abs(c / CHAPTER_COND - 1) < 0.1)
    f25 = el["figure_2_5"]
    assert led.loc["2.4-insensitive", "verdict"] == (
        "conditional" if c > 10 and f25["relative_force_change"]
        < 0.2 * f25["relative_bc_change"] else "contradicted")
    assert led.loc["2.3-origins", "verdict"] == (
        "reproduced" if st["max_origin_difference_mm"] < 0.002 else "contradicted")
    assert led.loc["fig-2.3-kinks", "verdict"] == (
        "reproduced" if st["max_kink_deg"] > 0.1 else "contradicted")
    slip, no_slip = fc["cases"]["slip"]["probes"][0], fc["cases"]["no_slip"]["probes"][0]
    irr, irr0 = slip["irreversibility_max_percent"], no_slip["irreversibility_max_percent"]
    assert led.loc["2.2-irreversible", "verdict"] == (
        "reproduced" if 0.5 <= irr <= 20 and irr0 < 1e-6 else
        "conditional" if irr > irr0 else "contradicted")
    assert led.loc["eq-2.1-singular", "verdict"] == (
        "reproduced" if slip["cond"] > 1e6 else
        "conditional" if slip["cond"] > no_slip["cond"] else "contradicted")
    r = fc["cases"]["slip"]["optimisers"]["nelder-mead"]["runs_to"]["0.05"]
    assert led.loc["2.5-runs", "verdict"] == (
        "reproduced" if r is not None and 100 <= r <= 1000 else "contradicted")


def test_unit_free_conditioning_and_the_open_row():
    el, st, fc, runs = _inputs([3], [(0.1, 1.0), (0.6, 2.0)], 0.008, 0.4)
    gs = pd.DataFrame({"sweeps": [600], "rel_distance": [0.3], "cond": [148.0],
                       "residual": [0.1]})
    led = chapter_claims(el, st, fc, runs, gs, data="synthetic").set_index("claim_id")
    # a diagonal A is equilibrated to the identity: unit-free cond 1, whatever its cond(A) = 7
    row = led.loc["2.4-unit-free-cond"]
    assert row["verdict"] == "conditional" and row["value"] == pytest.approx(1.0, abs=1e-9)
    assert np.linalg.cond(el["grid_convergence"]["richardson_A"]) == pytest.approx(7.0)
    row = led.loc["2.6-path-conditioning"]
    assert row["verdict"] == "open" and row["n_trials"] == 0
