"""Chapter 2's claims ledger (see :mod:`ipsw9.claims`), and two new readings of section 2.4.

* :func:`gauss_seidel_force_response`: the same finite-difference system of (2.2)-(2.4) solved
  by Gauss-Seidel sweeps from a zero start and stopped early.  None of the exact readings of
  the printed ``A`` comes within 40 %; an iteration stopped at about 600 sweeps on the chapter's
  50 x 50 grid reproduces it within about 4 % (cond about 148), so the printed numbers are
  consistent with an unconverged iterative solve.
* :func:`reference_point_conditioning` and :func:`equilibrated_cond`: ``cond(A)`` mixes forces
  and a moment (units N and N m), so it changes with the moment's reference point and the
  length unit; the row-and-column equilibrated condition number does not.

The ledger rows are built from the chapter's JSON outputs (elastic block, Stewart paths,
force control) and these readings; the model checks do not depend on the synthetic human
path's seed, so they keep their verdicts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ipsw9.claims import Claim, ledger, seeded_verdict
from ipsw9.footwear.elastic_block import (
    CHAPTER_A,
    CHAPTER_COND,
    BlockSolution,
    NavierFD,
    boundary_forces,
    cond2,
)
from ipsw9.footwear.verdict import verdicts

__all__ = ["CHAPTER_GRID", "LOCAL_SHARE", "LOCKING_FREE_ERROR", "REPRODUCTION_TOLERANCE",
           "chapter_claims", "equilibrated_cond", "figure_claims", "gauss_seidel_force_response",
           "incompressible_claim", "reference_point_conditioning"]

#: Figure 2.6: "reproduced reasonably well" = spline error below this share of each variable's
#: range over the contact.
REPRODUCTION_TOLERANCE = 0.05
#: Figure 2.7: a change of one control point counts as local when this share of it (squared
#: 2-norm over time) falls within the two knot intervals next to it (one either side).
LOCAL_SHARE = 0.9
#: a locking-free element keeps the closed-form check's error below this at every nu.
LOCKING_FREE_ERROR = 0.01
#: cond(A) "depends on the material" when it changes by more than this factor over nu.
MATERIAL_FACTOR = 1.5

#: the chapter's "50 x 50 grid" (intervals per side)
CHAPTER_GRID = 50


def _distance(A: np.ndarray) -> float:
    """Relative Frobenius distance to the printed A, best of the two sign conventions."""
    return float(min(np.linalg.norm(s * A - CHAPTER_A) for s in (1.0, -1.0))
                 / np.linalg.norm(CHAPTER_A))


def gauss_seidel_force_response(*, lam: float, mu: float, a: float, b: float, c: float,
                                n: int = CHAPTER_GRID,
                                sweeps: Sequence[int] = tuple(range(50, 2001, 10))
                                ) -> pd.DataFrame:
    """``A`` after k Gauss-Seidel sweeps of the finite-difference system, for each k.

    One sweep is ``x <- (D + L)^-1 (b - U x)`` on the assembled matrix (interleaved unknowns,
    natural order), started from ``x = 0``, for the three bottom cases at once; the forward
    substitution is a SuperLU solve of the triangular ``D + L`` (no Python loop over nodes).

    Returns one row per k: ``sweeps, rel_distance`` (to the printed A, best sign), ``cond``,
    ``residual`` (relative 2-norm of ``b - K x``, largest of the three cases).
    """
    op = NavierFD(n, lam, mu)
    K = op._assemble().tocsr()
    x, z = op.x, np.zeros(n + 1)
    B = np.column_stack([op.rhs((np.full_like(x, c), z)), op.rhs((z, np.full_like(x, a))),
                         op.rhs((z, b * x))])
    lower = spla.splu(sp.tril(K, 0).tocsc(), permc_spec="NATURAL", diag_pivot_thresh=0.0)
    upper = sp.triu(K, 1).tocsr()
    X = np.zeros_like(B)
    n1 = n + 1
    want = sorted({int(k) for k in sweeps})
    rows = []
    done = 0
    for k in want:
        for _ in range(k - done):
            X = lower.solve(B - upper @ X)
        done = k
        A = np.column_stack([boundary_forces(BlockSolution(X[0::2, j].reshape(n1, n1),
                                                           X[1::2, j].reshape(n1, n1), op.h),
                                             lam, mu) for j in range(3)])
        res = np.linalg.norm(B - K @ X, axis=0) / np.linalg.norm(B, axis=0)
        rows.append({"sweeps": k, "rel_distance": _distance(A), "cond": cond2(A),
                     "residual": float(res.max())})
    return pd.DataFrame(rows)


def reference_point_conditioning(A: np.ndarray, points: np.ndarray) -> np.ndarray:
    """cond of ``A`` with its moment row taken about ``x0`` instead of ``x = 0``, per point.

    ``M(x0) = int (x - x0) sigma_yy dx = M(0) - x0 F_y``: the row operation ``M - x0 F_y``.
    """
    out = []
    for x0 in np.asarray(points, float):
        T = np.eye(3)
        T[2, 0] = -x0
        out.append(cond2(T @ A))
    return np.array(out)


def equilibrated_cond(A: np.ndarray, iterations: int = 500) -> float:
    """cond of ``D_r A D_c`` scaled so every row and column has unit 2-norm (Sinkhorn-Knopp on
    the squared entries; unique for a matrix without zeros), so unit-free: any diagonal
    rescaling of A -- new force or length units -- gives the same value."""
    A = np.asarray(A, float)
    S = A * A
    r, c = np.ones(A.shape[0]), np.ones(A.shape[1])
    for _ in range(iterations):
        r = 1.0 / (S @ c)
        c = 1.0 / (S.T @ r)
    return cond2(np.sqrt(r)[:, None] * A * np.sqrt(c)[None, :])


def _status(s: str) -> str:
    return {"reproduced": "reproduced", "not reproduced": "contradicted",
            "partly": "conditional"}[s]


def _rel_change(runs: pd.DataFrame, quantity: str) -> float:
    q = runs[runs["quantity"] == quantity].pivot(index="index", columns="case", values="value")
    return float(np.linalg.norm(q["slip"] - q["no_slip"]) / np.linalg.norm(q["no_slip"]))


def chapter_claims(elastic: Mapping[str, Any], stewart: Mapping[str, Any],
                   force: Mapping[str, Any], force_table: pd.DataFrame,
                   gauss_seidel: pd.DataFrame, *, data: str) -> pd.DataFrame:
    """The ledger rows of chapter 2 (sections 2.2-2.6)."""
    rows: list[Claim] = []
    best = gauss_seidel.loc[gauss_seidel["rel_distance"].idxmin()]
    explained = bool(best["rel_distance"] < 0.1 and abs(best["cond"] / CHAPTER_COND - 1) < 0.1)
    ids = {"force-response matrix A (2.4)": "eq-2.4-A",
           "a reading of 2.4 that gives the printed A": "2.4-readings",
           "cond(A) (2.4)": "2.4-cond",
           "forces insensitive to the bottom condition": "2.4-insensitive",
           "paths from three origins differ little (2.3)": "2.3-origins",
           "kinks at waypoints (Fig. 2.3)": "fig-2.3-kinks",
           "0.1 mm moves and back change forces (2.2)": "2.2-irreversible",
           "Jacobian (2.1) singular because of slip": "eq-2.1-singular",
           "runs to fit a 34-parameter path (2.5)": "2.5-runs"}
    sections = {"eq-2.4-A": "2.4", "2.4-readings": "2.4", "2.4-cond": "2.4",
                "2.4-insensitive": "2.4", "2.3-origins": "2.3", "fig-2.3-kinks": "2.3",
                "2.2-irreversible": "2.2", "eq-2.1-singular": "2.2", "2.5-runs": "2.5"}
    for v in verdicts(dict(elastic), dict(stewart), dict(force)):
        cid = ids[v["claim"]]
        verdict = _status(v["status"])
        evidence = f"{v['measured']} (rule: {v['rule']})."
        value = None
        if cid in ("eq-2.4-A", "2.4-readings", "2.4-cond") and verdict == "contradicted" \
                and explained:
            verdict = "explained"
            evidence += (f" A Gauss-Seidel solve of the same system stopped at "
                         f"{int(best['sweeps'])} sweeps ({CHAPTER_GRID} x {CHAPTER_GRID} grid) "
                         f"gives A within {best['rel_distance']:.1%} and cond "
                         f"{best['cond']:.1f}: the printed numbers are an unconverged solve.")
            value = float(best["cond"] if cid == "2.4-cond" else best["rel_distance"])
        rows.append(Claim(cid, sections[cid], f"{v['claim']}: {v['chapter']}.", evidence,
                          verdict, data, value=value))

    # ---- unit-free conditioning of A
    A = np.asarray(elastic["grid_convergence"]["richardson_A"], float)
    ref = reference_point_conditioning(A, np.linspace(0.0, 1.0, 101))
    eq = equilibrated_cond(A)
    rows.append(Claim(
        "2.4-unit-free-cond", "2.4",
        f"cond(A) = {CHAPTER_COND} measures how hard the inverse problem is.",
        f"cond(A) mixes N and N m: moving the moment's reference point across the block gives "
        f"cond {ref.min():.1f}-{ref.max():.1f}; the row/column-equilibrated (unit-free) value "
        f"is {eq:.1f} (value).",
        "conditional", data, value=eq, n_trials=int(ref.size)))

    # ---- slip explains the normal / tangential mismatch
    runs = force_table[(force_table["study"] == "run")]
    dn = _rel_change(runs, "F_z")
    dt = [_rel_change(runs, q) for q in ("F_x", "F_y")]
    slip_explains = dn < 0.05 and min(dt) > 5 * dn
    rows.append(Claim(
        "2.1-slip-mismatch", "2.1, 2.2",
        "Replaying the human path on the AFTS gives similar normal but different tangential "
        "forces; slipping of the shoe is the suspected cause.",
        f"Contact model replayed with and without slip: normal force changes {dn:.1%}, "
        f"tangential {min(dt):.0%}-{max(dt):.0%}.",
        "explained" if slip_explains else "contradicted", data, value=dn,
        ci_low=min(dt), ci_high=max(dt)))

    # ---- closed-loop control found very difficult
    newton = [r for case in ("slip", "no_slip") for r in force["cases"][case]["newton"]]
    its = [r["iterations"] for r in newton]
    ok = all(r["converged"] for r in newton)
    rows.append(Claim(
        "2.6-closed-loop", "2.2, 2.6",
        "Closed-loop force control would be very difficult.",
        f"Broyden-updated Newton steps on the contact model converge at every probe point in "
        f"{min(its)}-{max(its)} iterations (with and without slip).",
        "contradicted" if ok else "reproduced", data, value=float(max(its)),
        n_trials=len(newton)))

    # ---- resurfacing the platform would help
    sweep = sorted(force.get("friction_sweep", []), key=lambda r: r["friction"])
    if len(sweep) >= 2:
        irr = np.array([r["max_irreversibility_percent"] for r in sweep])
        falls = bool(np.all(np.diff(irr) < 0))
        rows.append(Claim(
            "2.6-resurface", "2.6",
            "Simply resurfacing the platform (less slip) may lead to significant improvements.",
            "Largest irreversibility of 0.1 mm moves against platform friction "
            + ", ".join(f"mu={r['friction']:g}: {r['max_irreversibility_percent']:.2g}%"
                        for r in sweep)
            + (": it falls steadily with friction." if falls else
               ": it does not fall steadily with friction."),
            "reproduced" if falls else "contradicted", data, value=float(irr[-1]),
            n_trials=len(sweep)))

    rows += figure_claims(stewart, force, data=data)
    if "incompressible" in elastic:
        rows.append(incompressible_claim(elastic["incompressible"], data=data))

    # ---- what the chapter leaves open
    rows.append(Claim(
        "2.6-path-conditioning", "2.5, 2.6",
        "Open: the conditioning of the parametrised-path method is not known.",
        "The spline-path fit is run (runs to each error level recorded) but the conditioning "
        "of the AFTS's 34-parameter map is not measured: it needs the machine.",
        "open", data, n_trials=0))
    return ledger(rows)


def figure_claims(stewart: Mapping[str, Any], force: Mapping[str, Any], *, data: str
                  ) -> list[Claim]:
    """Rows of Figures 2.2, 2.6 and 2.7 from the Stewart and force-control documents.

    ``fig-2.2``: the three origins of Figure 2.2 give different executed trajectories --
    ``reproduced`` when the largest difference between origins exceeds a thousand times the
    kinematics' round-off (the forward/inverse kinematics' largest error), ``contradicted``
    otherwise.  ``fig-2.6``: 34 control points reproduce the position curves -- spline error
    below :data:`REPRODUCTION_TOLERANCE` of every variable's range (``not_testable`` on the
    synthetic path).  ``fig-2.7``: moving one control point changes the path locally -- at
    least :data:`LOCAL_SHARE` of the change within the two knot intervals next to it and no other
    variable moved (a property of the parametrisation, decided on any path).
    """
    rows = []
    md = float(stewart["max_origin_difference_mm"])
    floor = 1e3 * float(stewart["fk_ik_max_error"]) * 1e3  # m -> mm
    slope = stewart.get("waypoint_density_exponent")
    dens = (f"; it scales as (waypoints - 1)^{slope:.2f}, an effect of moving the legs "
            "linearly between waypoints" if slope is not None else "")
    rows.append(Claim(
        "fig-2.2", "2.3",
        "The platform follows a different trajectory depending on the origin of its "
        "coordinate system (Figure 2.2's three origins).",
        f"The same waypoints executed from the {len(stewart['origins'])} origins: executed paths "
        f"differ by up to {md:.2g} mm at {stewart['waypoints']} waypoints, against a "
        f"kinematics round-off of {floor / 1e3:.1g} mm{dens}.",
        "reproduced" if md > floor else "contradicted", data, value=md,
        n_trials=len(stewart["origins"]) - 1))

    err, rng = force["spline_reproduction_max_error"], force["path_range"]
    rel = {k: float(err[k]) / float(rng[k]) if float(rng[k]) > 0 else 0.0 for k in err}
    worst = max(rel, key=rel.get)
    ok = all(v < REPRODUCTION_TOLERANCE for v in rel.values())
    rows.append(Claim(
        "fig-2.6", "2.5",
        f"The six position variables of a heel-toe contact are reproduced reasonably well by "
        f"cubic splines through {force['n_params']} points.",
        f"Spline through {force['n_params']} control points against the {data} path: largest "
        f"error {100 * rel[worst]:.2g}% of the variable's range ({worst}); rule: below "
        f"{100 * REPRODUCTION_TOLERANCE:g}% for every variable.",
        seeded_verdict("reproduced" if ok else "contradicted", data), data,
        value=rel[worst], n_trials=len(rel)))

    loc = force["spline"]["locality"]
    unit = "mm" if loc["variable"] < 3 else "deg"
    local = loc["share_near"] >= LOCAL_SHARE and loc["other_variables_change"] == 0.0
    rows.append(Claim(
        "fig-2.7", "2.5",
        "Varying one control point varies the path (Figure 2.7): the path parameters act "
        "locally and independently.",
        f"Moving the middle {['x', 'y', 'z', 'roll', 'pitch', 'yaw'][loc['variable']]} point "
        f"by {loc['moved']:g} {unit} changes the path by up to {loc['max_change']:.2g} {unit}, "
        f"{100 * loc['share_near']:.1f}% of the change within the two knot intervals next to it; "
        f"other variables move {loc['other_variables_change']:.1g} (value: the share).",
        "reproduced" if local else "contradicted", data, value=float(loc["share_near"])))
    return rows


def incompressible_claim(inc: Mapping[str, Any], *, data: str) -> Claim:
    """Row ``2.4-incompressible``: does cond(A) depend on the unknown material, up to an
    incompressible sole?  From :func:`ipsw9.footwear.elastic_block.incompressible_study`.

    The locking-free (B-bar) values decide: ``reproduced`` when they change by more than
    ``MATERIAL_FACTOR`` over the Poisson's ratios studied, ``contradicted`` when not; ``open``
    when B-bar fails its closed-form check (no trustworthy value).  The locked Q1 values are
    shown beside them.  Value: B-bar cond at the largest nu; interval: B-bar's range.
    """
    nu = np.asarray(inc["nu"], float)
    bbar, q1 = np.asarray(inc["cond_bbar"], float), np.asarray(inc["cond_q1"], float)
    eb, eq = np.asarray(inc["error_bbar"], float), np.asarray(inc["error_q1"], float)
    k = int(np.argmax(nu))
    verified = bool(np.all(eb < LOCKING_FREE_ERROR))
    spread = float(bbar.max() / bbar.min())
    verdict = ("open" if not verified else
               "reproduced" if spread > MATERIAL_FACTOR else "contradicted")
    pairs = ", ".join(f"nu {v:g}: {b:.1f} vs {q:.1f}" for v, b, q in zip(nu, bbar, q1))
    return Claim(
        "2.4-incompressible", "2.4",
        "The results depend on the shoe's unknown Lamé constants; the nearly incompressible "
        "sole (nu -> 0.5) is where the fully integrated bilinear element cited before locks.",
        f"cond(A) by locking-free B-bar vs locked Q1 elements ({inc['n']} x {inc['n']}): "
        f"{pairs}.  B-bar verified on a divergence-free closed-form solution "
        f"({inc['check_n']} x {inc['check_n']}): error at most {100 * eb.max():.2g}% at every "
        f"nu, Q1 {100 * eq[k]:.2g}% at nu = {nu[k]:g}; B-bar cond changes by a factor "
        f"{spread:.2f} (rule: > {MATERIAL_FACTOR:g} = depends on the material).",
        verdict, data, value=float(bbar[k]), ci_low=float(bbar.min()),
        ci_high=float(bbar.max()), n_trials=len(nu))
