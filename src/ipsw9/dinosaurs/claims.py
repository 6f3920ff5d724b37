"""Chapter 1's claims ledger (see :mod:`ipsw9.claims`), built from the chapter's outputs.

Rows read the upstream tables (verbal claims, tests, invariants, synchrony, convergence) and
the hip/bone sweep of :func:`ipsw9.dinosaurs.tail.synchrony_sweep`; nothing is refitted here.
Statements about the measurements are ``not_testable`` on synthetic data, which are generated
from the chapter's own exponents (1.2) and tail/leg ratios.  Arithmetic and model checks
(equation rows) do not depend on the data and keep their verdict.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ipsw9.claims import Claim, ledger, seeded_verdict
from ipsw9.dinosaurs.scaling import BEAM_PENDULUM, PUBLISHED_EXPONENTS
from ipsw9.dinosaurs.tail import mode_nodes

__all__ = ["LINEAR_TOLERANCE", "chapter_claims", "driven_tail_claim", "frequency_ratio_claim",
           "mode_shape_claim", "swapped_factor", "synchrony_crossings"]

#: the factors the chapter states for "doubling the tail" (section 1.2): halved, one-eighth.
STATED_FACTORS = {"biped": 0.5, "quadruped": 1 / 8}
#: a stated round number matches a computed factor within this ratio.
ROUND_TOLERANCE = 1.25
#: the driven tail's small-yaw steady swing must match linear theory within this share.
LINEAR_TOLERANCE = 0.02


def swapped_factor(a: float, b: float) -> float:
    """Factor on L_tail when R_tail doubles at fixed L_leg under (1.2): ``2^(-b/a)``.

    The chapter's "halved" / "one-eighth" are this factor (0.548, 0.125), not the radius
    factor ``2^(-a/b)`` (0.449, 0.794) that its sentence describes.
    """
    return float(2.0 ** (-b / a))


def _close(x: float, target: float) -> bool:
    return bool(abs(np.log(x / target)) <= np.log(ROUND_TOLERANCE))


def _test(tests: pd.DataFrame, group: str, name: str) -> float:
    sel = tests[(tests["group"] == group) & (tests["test"] == name)]
    return float(sel["p_value"].iloc[0]) if len(sel) else float("nan")


def _stat(sync: pd.DataFrame, group: str, name: str) -> pd.Series | None:
    sel = sync[(sync["group"] == group) & (sync["statistic"] == name)]
    return sel.iloc[0] if len(sel) else None


def chapter_claims(verbal: pd.DataFrame, tests: pd.DataFrame, scaling: pd.DataFrame,
                   invariants: pd.DataFrame,
                   synchrony: pd.DataFrame, sweep: pd.DataFrame, convergence: pd.DataFrame,
                   shapes: pd.DataFrame, *, data: str, alpha: float,
                   simulation: pd.DataFrame | None = None) -> pd.DataFrame:
    """The ledger rows of chapter 1 (sections 1.2-1.5, Figures 1.4-1.5, open questions).

    Parameters
    ----------
    verbal : :func:`ipsw9.dinosaurs.scaling.verbal_claims` table.
    tests : the chapter's tests table (``group, test, statistic, p_value``).
    scaling : the chapter's fits (``optimal_exponents`` rows with t intervals).
    invariants : per-taxon ``log10_invariant_1_1`` and ``log10_optimal_1_2``.
    synchrony : :func:`ipsw9.dinosaurs.tail.synchrony_tests` (+ requirements) table.
    sweep : :func:`ipsw9.dinosaurs.tail.synchrony_sweep` table.
    convergence : block model against beta_n^2 / the FE beam.
    shapes : mode shapes of the representative taxa
        (:func:`ipsw9.dinosaurs.tail.mode_shape_table`, the tail-modes figure's data).
    data : ``synthetic`` or ``real``.
    simulation : the driven tail (:func:`ipsw9.dinosaurs.tail.drive_cases`, the driven-tail
        figure's data); without it that figure has no row.
    """
    rows: list[Claim] = []
    groups = [g for g in ("biped", "quadruped") if g in set(verbal["group"])]

    # ---- 1.2, tail / leg ratios ("twice", "an additional 40 %")
    ratio = verbal[verbal["claim"] == "geometric-mean L_tail / L_leg"].set_index("group")
    for g, word in (("biped", "twice"), ("quadruped", "40 % longer than bipeds' (2.8)")):
        if g not in ratio.index:
            continue
        r = ratio.loc[g]
        ok = bool(r["data_agrees"]) if pd.notna(r["data_agrees"]) else False
        rows.append(Claim(
            f"1.2-tail-to-leg-{g}", "1.2",
            f"{g.capitalize()}s' tails are {word} their leg length (stated {r['stated']:g}).",
            f"Geometric mean of L_tail/L_leg over the {g}s with a t interval; the stated "
            f"ratio is {'inside' if ok else 'outside'} the 95 % interval.",
            seeded_verdict("reproduced" if ok else "contradicted", data), data,
            value=r["estimate"], ci_low=r["ci_low"], ci_high=r["ci_high"],
            n_trials=1))

    # ---- 1.2 / Figure 1.4: one slope, two elevations (tail ~ leg, ratio 2 vs 2.8)
    p_slope = _test(tests, "all", "sma_common_slope")
    p_elev = _test(tests, "all", "sma_common_elevation")
    fig14 = p_slope > alpha and p_elev < alpha
    rows.append(Claim(
        "fig-1.4", "1.2",
        "Figure 1.4: tail length grows with leg length, quadrupeds' tails longer at equal leg.",
        f"SMA lines of log tail on log leg: common-slope LR test (smatr weights n - 2.5) "
        f"p = {p_slope:.3g}, common-elevation test p = {p_elev:.3g}; value is the slope p.",
        seeded_verdict("reproduced" if fig14 else "contradicted", data), data,
        value=p_slope))

    # ---- (1.1) arithmetic: at fixed leg, a longer tail needs a thicker one
    a11, b11 = BEAM_PENDULUM
    factor_11 = float(2.0 ** (-a11 / b11))
    rows.append(Claim(
        "eq-1.1-radius-grows", "1.2",
        "Under (1.1), at fixed leg length a longer tail must be thicker.",
        "L_tail^4 / (L_leg R_tail^2) = const: doubling L_tail multiplies R_tail by "
        "2^(4/2) = 4 (> 1).",
        "reproduced" if factor_11 > 1 else "contradicted", data, value=factor_11, n_trials=1))

    # ---- Figure 1.5: (1.1) not reflected in the sample; (1.2) drastically reduces variance
    p_bp = [_test(tests, g, "F_beam_pendulum_1_1") for g in groups]
    var_11 = float(invariants.groupby("group")["log10_invariant_1_1"].var(ddof=1).max())
    var_12 = float(invariants.groupby("group")["log10_optimal_1_2"].var(ddof=1).max())
    rejected = bool(np.all(np.array(p_bp) < alpha))
    rows.append(Claim(
        "fig-1.5", "1.2",
        "Figure 1.5: the beam/pendulum invariant (1.1) is not reflected in the sample; the "
        "variance-minimising exponents reduce the variance drastically.",
        f"F tests of (1.1)'s exponents against the fitted (1.2) per group: largest p = "
        f"{max(p_bp):.2g}; largest within-group variance of log10 invariant {var_11:.3g} "
        f"for (1.1) vs {var_12:.3g} for (1.2); value is the variance ratio.",
        seeded_verdict("reproduced" if rejected and var_12 < var_11 else "contradicted", data),
        data, value=var_11 / var_12))

    # ---- (1.2) the published exponents against the data's
    for g in groups:
        a_p, b_p = PUBLISHED_EXPONENTS[g]
        fit = scaling[(scaling["group"] == g) & (scaling["fit"] == "optimal_exponents")
                      ].set_index("parameter")
        if not {"a", "b"} <= set(fit.index):
            continue
        inside = all(fit.loc[k, "ci_low"] <= v <= fit.loc[k, "ci_high"]
                     for k, v in (("a", a_p), ("b", b_p)))
        rows.append(Claim(
            f"eq-1.2-{g}", "1.2",
            f"(1.2) for {g}s: L_tail^{a_p:g} R_tail^{b_p:g} / L_leg = const.",
            f"Variance-minimising exponents refitted (a = {fit.loc['a', 'estimate']:.3g}, "
            f"b = {fit.loc['b', 'estimate']:.3g}); the published pair is "
            f"{'inside' if inside else 'outside'} their 95 % intervals (value and interval: a).",
            seeded_verdict("reproduced" if inside else "contradicted", data), data,
            value=fit.loc["a", "estimate"], ci_low=fit.loc["a", "ci_low"],
            ci_high=fit.loc["a", "ci_high"]))

    # ---- "halved" / "one-eighth": the chapter swapped tail length and radius
    implied_r = {g: float(2.0 ** (-PUBLISHED_EXPONENTS[g][0] / PUBLISHED_EXPONENTS[g][1]))
                 for g in STATED_FACTORS}
    implied_l = {g: swapped_factor(*PUBLISHED_EXPONENTS[g]) for g in STATED_FACTORS}
    swapped = all(_close(implied_l[g], STATED_FACTORS[g]) for g in STATED_FACTORS)
    direct = all(_close(implied_r[g], STATED_FACTORS[g]) for g in STATED_FACTORS)
    for g, word in (("biped", "halved"), ("quadruped", "reduced to one-eighth")):
        verdict = "reproduced" if direct else ("explained" if swapped else "contradicted")
        rows.append(Claim(
            f"1.2-doubling-{g}", "1.2",
            f"Doubling the tail at fixed leg: a {g}'s tail radius is {word}.",
            f"(1.2) gives R factor 2^(-a/b) = {implied_r[g]:.3f}; the stated number is "
            f"2^(-b/a) = {implied_l[g]:.3f}, the factor on L_tail when R_tail doubles: the "
            "sentence swaps tail length and radius.",
            verdict, data, value=implied_l[g], n_trials=1))

    # ---- "bipeds have much thicker tails than correspondingly sized quadrupeds"
    thick = verbal[verbal["claim"].str.startswith("R_tail(biped)")]
    if len(thick):
        t = thick.iloc[0]
        ok = bool(t["ci_low"] > 1.0)
        rows.append(Claim(
            "1.2-thicker-biped-tails", "1.2",
            "Bipeds have much thicker tails than correspondingly sized quadrupeds.",
            "ANCOVA of log R_tail on log L_leg with a group shift: biped/quadruped radius "
            f"ratio at equal leg length, 95 % interval {'above' if ok else 'not above'} 1.",
            seeded_verdict("reproduced" if ok else "contradicted", data), data,
            value=t["estimate"], ci_low=t["ci_low"], ci_high=t["ci_high"]))

    # ---- the cantilever balance reproduces a (1.2)-like law for bipeds
    p_cant = _test(tests, "biped", "LR_cantilever")
    rows.append(Claim(
        "1.2-cantilever-bipeds", "1.2",
        "For bipeds the cantilever balance L_tail^(2/3) R_tail^(1/3) / L_leg = const is "
        "similar to (1.2).",
        f"LR test of the cantilever exponents against the fitted (1.2) for bipeds: "
        f"p = {p_cant:.3g}.",
        seeded_verdict("reproduced" if p_cant > alpha else "contradicted", data), data,
        value=p_cant))

    # ---- block model: the Euler-Bernoulli beam recovered (section 1.4, eq. 1.10)
    top = convergence[convergence["n_blocks"] == convergence["n_blocks"].max()]
    worst = float(top["relative_error"].abs().max())
    rows.append(Claim(
        "eq-1.10-block-model", "1.4",
        "The discrete block model recovers the Euler-Bernoulli beam (1.10).",
        f"Block-model frequencies against beta_n^2 (uniform) and a Hermite FE beam (tapered) "
        f"at {int(top['n_blocks'].iloc[0])} blocks: worst relative error {worst:.2g}.",
        "reproduced" if worst < 0.01 else "contradicted", data, value=worst,
        n_trials=len(convergence)))

    # ---- the tail-modes figure: cantilever modes (mode k has k - 1 interior nodes)
    rows.append(mode_shape_claim(shapes, data))
    # ---- the frequency-ratio figure (default hip) and the driven-tail figure
    if synchrony["statistic"].str.startswith("share_with_mode_within_").any():
        rows.append(frequency_ratio_claim(synchrony, data))
    if simulation is not None:
        rows.append(driven_tail_claim(simulation, data))

    # ---- 1.2 / 1.5: tails tuned for balance, not locomotion (depends on the hip condition)
    rows.append(_synchrony_claim(synchrony, sweep, data))

    # ---- open questions
    rows.append(Claim(
        "1.3-continuous-model", "1.5",
        "Open: a solution of the strongly coupled continuous PDEs with a dinosaur's mass "
        "distribution.",
        "Not attempted: the pipeline solves the block model and the linear FE beam only.",
        "open", data, n_trials=0))
    rows.append(Claim(
        "1.5-living-animal", "1.5",
        "Open: simulate the block model for a living animal to estimate its predictive power.",
        "The driven nonlinear simulation runs, but no measured tail motion of a living animal "
        "is in the data to compare with.",
        "open", data, n_trials=0))
    return ledger(rows)


def mode_shape_claim(shapes: pd.DataFrame, data: str) -> Claim:
    """Row ``fig-tail-modes``: the block model's modes are a cantilever's (section 1.4).

    Value: the share of the drawn (taxon, mode) shapes whose interior node count is
    ``mode - 1`` (:func:`ipsw9.dinosaurs.tail.mode_nodes`); ``reproduced`` when all are,
    ``contradicted`` otherwise.  A property of the model, so synthetic data decide it too.
    """
    nodes = mode_nodes(shapes)
    ok = nodes["nodes"] == nodes["mode"] - 1
    share = float(ok.mean())
    bad = nodes[~ok]
    detail = ("every shape has mode - 1 nodes" if ok.all() else
              "; ".join(f"{r.taxon} mode {r.mode}: {r.nodes} nodes" for r in bad.itertuples()))
    return Claim(
        "fig-tail-modes", "1.4",
        "The discrete block model behaves as the Euler-Bernoulli beam it discretises: its "
        "natural modes are those of a beam clamped at the hip and free at the tip.",
        f"Interior nodes of the {len(nodes)} drawn mode shapes "
        f"({nodes['taxon'].nunique()} taxa, modes 1-{int(nodes['mode'].max())}) against the "
        f"cantilever's k - 1: {detail}.  Value is the share that match.",
        "reproduced" if ok.all() else "contradicted", data, value=share,
        n_trials=len(nodes))


def frequency_ratio_claim(synchrony: pd.DataFrame, data: str) -> Claim:
    """Row ``fig-frequency-ratio``: at the default hip no taxon's tail has a natural mode near
    its legs' pendulum frequency (the synchrony the beam/pendulum argument behind (1.1) needs).

    From the synchrony table's ``share_with_mode_within_<band>`` (share of taxa with any mode
    within the band of the leg frequency) and ``geomean_ratio_mode1`` per group: ``reproduced``
    when every share is 0, ``contradicted`` otherwise -- on synthetic taxa, whose proportions
    are the chapter's own, ``not_testable``.  Value: the largest share.
    """
    share = synchrony[synchrony["statistic"].str.startswith("share_with_mode_within_")]
    ratio = synchrony[synchrony["statistic"] == "geomean_ratio_mode1"].set_index("group")
    band = float(share["statistic"].iloc[0].rsplit("_", 1)[1])
    worst = float(share["estimate"].max())
    text = "; ".join(
        f"{g}s {ratio.loc[g, 'estimate']:.2f} [{ratio.loc[g, 'ci_low']:.2f}, "
        f"{ratio.loc[g, 'ci_high']:.2f}], {100 * e:.0f} % of taxa with a mode within "
        f"{100 * band:.0f} %" for g, e in zip(share["group"], share["estimate"]))
    return Claim(
        "fig-frequency-ratio", "1.2, 1.4",
        "Frequency-ratio figure: the tails are not tuned to the stride -- no natural frequency "
        "of a tail (block model, default hip) is near its legs' pendulum frequency.",
        f"First tail mode over the leg-pendulum frequency, geometric mean by group: {text}.  "
        "Value is the largest share (0 = no taxon near synchrony).",
        seeded_verdict("reproduced" if worst == 0 else "contradicted", data), data,
        value=worst, n_trials=int(share["n"].sum()))


def driven_tail_claim(simulation: pd.DataFrame, data: str) -> Claim:
    """Row ``fig-tail-simulation``: section 1.5's next step, the block model (1.11) driven by
    the hip, checked where theory is known: with a small yaw at the stride frequency its
    steady swing (largest tip displacement over the last drive period) must be the linear
    steady state's within :data:`LINEAR_TOLERANCE`.  ``reproduced`` when it is for every
    representative taxon, ``contradicted`` otherwise (a property of the integrator and the
    model, so synthetic data decide it).  The large resonant drive's swing against linear
    theory (the chain's geometric nonlinearity) is in the evidence.  Value: the largest
    relative difference of the small drive.
    """
    def swing(case: str) -> pd.DataFrame:
        part = simulation[simulation["case"] == case]
        last = part[part["t_over_period"] >= part.groupby("taxon")["t_over_period"]
                    .transform("max") - 1.0]
        out = last.groupby(["group", "taxon"])[["tip_y_m", "tip_y_linear_m"]].agg(
            lambda v: float(np.abs(v).max()))
        return out["tip_y_m"] / out["tip_y_linear_m"]

    small = swing("stride_small")
    diff = float((small - 1).abs().max())
    big = swing("resonant_large")
    return Claim(
        "fig-tail-simulation", "1.5",
        "Driven-tail figure (section 1.5's next step, simulate the block model): the nonlinear "
        "block chain driven by the hip follows linear theory at small yaw.",
        "Steady tip swing over the last drive period / the linear steady state: small yaw at "
        "the stride frequency " + ", ".join(f"{g} {v:.4f}" for (g, _), v in small.items())
        + f" (rule: within {100 * LINEAR_TOLERANCE:g} %); large yaw at the first tail mode "
        + ", ".join(f"{g} {v:.2f}" for (g, _), v in big.items())
        + " (the geometric nonlinearity holds the resonant swing below linear theory).  No "
          "measured tail motion to compare with (row 1.5-living-animal).",
        "reproduced" if diff < LINEAR_TOLERANCE else "contradicted", data, value=diff,
        n_trials=int(small.size))


def _synchrony_claim(synchrony: pd.DataFrame, sweep: pd.DataFrame, data: str) -> Claim:
    default = [(g, _stat(synchrony, g, "geomean_ratio_mode1")) for g in ("biped", "quadruped")]
    default_txt = ", ".join(f"{g} {r['estimate']:.2f}" for g, r in default if r is not None)
    # the conclusion holds at a sweep point when every group's tail is off the legs' beat
    holds = sweep.groupby(["hip_factor", "column_fraction"])["asynchronous"].all()
    frac = float(holds.mean())
    failing = holds[~holds].reset_index()
    if frac == 1.0:
        verdict = seeded_verdict("reproduced", data)
        where = "at every hip stiffness and column fraction swept"
    else:
        verdict = "conditional"
        soft = ", ".join(f"{h:g}" for h in sorted(failing["hip_factor"].unique()))
        where = (f"at {len(holds) - len(failing)} of {len(holds)} sweep points; a tail/leg "
                 f"ratio within the synchrony band occurs at hip-spring factors {soft} of the "
                 "default (1 = clamped-like, 0 = hinged)")
    crossings = synchrony_crossings(sweep)
    if crossings.size:
        where += (f"; between the swept points the ratio passes 1 at hip-spring factors "
                  f"{crossings.min():.1e}-{crossings.max():.1e} of the default for some group "
                  "and column fraction")
    return Claim(
        "1.5-balance-not-locomotion", "1.2, 1.5",
        "Tail proportions are chosen for balance rather than to aid locomotion (no synchrony "
        "of tail and leg pendulum).",
        f"Geometric-mean f_tail,1 / f_leg at the default hip: {default_txt}; swept over hip "
        f"stiffness (clamped to hinged) and bone-column fraction, the tail is asynchronous "
        f"{where}.  Value is the share of sweep points where it holds.",
        verdict, data, value=frac, robustness=frac, n_trials=len(holds))


def synchrony_crossings(sweep: pd.DataFrame) -> np.ndarray:
    """Hip-spring factors where a group's tail/leg ratio passes 1, by log-log interpolation
    between adjacent positive factors of the sweep (one value per crossing)."""
    out = []
    pos = sweep[sweep["hip_factor"] > 0]
    for _, g in pos.groupby(["group", "column_fraction"]):
        g = g.sort_values("hip_factor")
        lh, lr = np.log(g["hip_factor"].to_numpy()), np.log(g["geomean_ratio"].to_numpy())
        for i in np.flatnonzero(np.sign(lr[:-1]) != np.sign(lr[1:])):
            t = lr[i] / (lr[i] - lr[i + 1])
            out.append(float(np.exp(lh[i] + t * (lh[i + 1] - lh[i]))))
    return np.array(sorted(out))
