"""Section 2.4: force-response matrix A of the elastic block, its verification and the
comparison with the chapter's printed A and cond(A) = 147.7."""

from __future__ import annotations

import argparse
import time

import numpy as np

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear import elastic_block as eb
from ipsw9.io import write_json


def _fig25_paths(A_unit: np.ndarray, q0: np.ndarray, count: int = 41) -> dict[str, object]:
    """Figure 2.5: two families of bottom conditions whose forces barely differ.

    Along ``s in [0, 1]`` one family keeps ``q0 = (c, a, b)``; the other moves by ``s`` times the
    right singular vector of ``A`` with the smallest singular value, scaled so the change in the
    bottom condition is half of ``|q0|`` at ``s = 1``.
    """
    _, sv, Vt = np.linalg.svd(A_unit)
    v = Vt[-1] * np.sign(Vt[-1][np.argmax(np.abs(Vt[-1]))])
    s = np.linspace(0.0, 1.0, count)
    step = 0.5 * np.linalg.norm(q0)
    q1 = np.tile(q0, (count, 1))
    q2 = q0 + np.outer(s * step, v)
    F1, F2 = q1 @ A_unit.T, q2 @ A_unit.T
    dq = np.linalg.norm(q2 - q1, axis=1)
    dF = np.linalg.norm(F2 - F1, axis=1)
    return {"s": s, "q_base": q1, "q_varied": q2, "F_base": F1, "F_varied": F2,
            "relative_bc_change": float(dq[-1] / np.linalg.norm(q0)),
            "relative_force_change": float(dF[-1] / np.linalg.norm(F1[-1])),
            "direction_cab": v, "singular_values_unit": sv}


def _fields(lam: float, mu: float, a: float, b: float, c: float, n: int = 20
            ) -> dict[str, object]:
    """Coarse displacement fields of the three cases (Figure 2.4), ``u[j][i]``, ``v[j][i]``."""
    sols = eb.NavierFD(n, lam, mu).solve_cases(a, b, c)
    return {"n": n, "cases": list(eb.CASES), "u": [s.u for s in sols], "v": [s.v for s in sols]}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    p = args.params
    lam, mu, a, b, c, n = p["lam"], p["mu"], p["a"], p["b"], p["c"], p["n"]

    t0 = time.perf_counter()
    A, cond = eb.force_response_matrix(n, lam, mu, a, b, c)
    A_lit, cond_lit = eb.force_response_matrix(n, lam, mu, a, b, c, side="literal")
    conv = eb.grid_convergence(p["convergence_grids"], lam, mu, a, b, c)
    log.info("grids %s: cond %s, seconds %s", conv.ns, np.round(conv.cond, 3),
             np.round(conv.seconds, 2))
    fe = {}
    for k in p["fe_grids"]:
        Af, cf = eb.fe_force_response_matrix(k, lam, mu, a, b, c)
        K = eb.reciprocity_matrix(Af)
        fe[str(k)] = {"A": Af, "cond": cf, "reciprocity_defect": float(np.abs(K - K.T).max())}
    fe_fine = fe[str(max(p["fe_grids"]))]["A"]
    readings = eb.chapter_readings(p["readings_n"], lam, mu, a, b, c)
    by_cond = sorted(readings, key=lambda r: abs(np.log(r["cond"] / eb.CHAPTER_COND)))

    K_rich = eb.reciprocity_matrix(conv.richardson)
    amp = np.array([c, a, b])
    doc = {
        "parameters": p,
        "rows": list(eb.FORCES), "columns": list(eb.CASES),
        "chapter": {"A": eb.CHAPTER_A, "cond_printed": eb.CHAPTER_COND,
                    "cond_of_printed_A": eb.cond2(eb.CHAPTER_A)},
        "standard": {"n": n, "A": A, "cond": cond},
        "literal_side_condition": {"n": n, "A": A_lit, "cond": cond_lit},
        "grid_convergence": {
            "n": conv.ns, "A": conv.A, "cond": conv.cond, "seconds": conv.seconds,
            "observed_order": conv.order, "richardson_A": conv.richardson,
            "richardson_cond": conv.richardson_cond,
            "finest_grid_error_estimate": conv.error_estimate,
            "observed_order_spread": conv.order_spread,
        },
        "finite_elements": fe,
        "chapter_vs_richardson": {
            "ratio": eb.CHAPTER_A / np.where(np.abs(conv.richardson) > 1e-9, conv.richardson,
                                             np.nan),
            "rel_distance": float(np.linalg.norm(conv.richardson - eb.CHAPTER_A)
                                  / np.linalg.norm(eb.CHAPTER_A)),
            "rel_distance_best_sign": float(min(
                np.linalg.norm(s * conv.richardson - eb.CHAPTER_A) for s in (1, -1))
                / np.linalg.norm(eb.CHAPTER_A)),
        },
        "fd_richardson_vs_fe_max_rel_diff": float(
            np.max(np.abs(conv.richardson - fe_fine)[np.abs(fe_fine) > 0.05]
                   / np.abs(fe_fine)[np.abs(fe_fine) > 0.05])),
        "checks": {
            "mirror_F_x_compression": float(A[1, 1]),
            "mirror_F_y_shear": float(A[0, 0]),
            "mirror_M_minus_half_F_y_compression": float(A[2, 1] - A[0, 1] / 2),
            "reciprocity_defect_fd_n": float(np.abs(eb.reciprocity_matrix(A)
                                                    - eb.reciprocity_matrix(A).T).max()),
            "reciprocity_defect_fd_richardson": float(np.abs(K_rich - K_rich.T).max()),
            "shear_force_over_mu_c": float(-conv.richardson[1, 0] / (mu * c)),
            "compression_force_bounds": [4 * mu * (lam + mu) / (lam + 2 * mu) * a,
                                         (lam + 2 * mu) * a],
            "compression_force": float(-conv.richardson[0, 1]),
            "chapter_compression_force": float(eb.CHAPTER_A[0, 1]),
        },
        "shear_to_compression_stiffness": float(
            eb.reciprocity_matrix(fe_fine)[0, 0] / eb.reciprocity_matrix(fe_fine)[1, 1]
            * (a / c)),
        "readings": {
            "count": len(readings),
            "closest_A": [{k: v for k, v in r.items()} for r in readings[:8]],
            "closest_cond": [{k: v for k, v in r.items()} for r in by_cond[:5]],
        },
        "figure_2_5": _fig25_paths(conv.richardson / amp[None, :], amp),
        "figure_2_4_fields": _fields(lam, mu, a, b, c),
        "seconds_total": time.perf_counter() - t0,
    }
    write_json(doc, args.out)
    log.info("A(n=%d) cond %.2f; Richardson cond %.2f; chapter 147.7", n, cond,
             conv.richardson_cond)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
