"""Sections 2.2 and 2.5 on the simulated robot: Jacobian (2.1) with and without slip,
irreversibility, Newton/Broyden force control and path optimisation with counted runs."""

from __future__ import annotations

import argparse
import json

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.elastic_block import fe_force_response_matrix, reciprocity_matrix
from ipsw9.footwear.force_control import (
    FORCE,
    RunCounter,
    SoleContact,
    newton_force_control,
    optimise_path,
    probe_jacobian,
)
from ipsw9.footwear.path import UNIT_SCALE, SplinePath
from ipsw9.footwear.stewart import POSE
from ipsw9.footwear.tables import FORCE_SCHEMA, read_path
from ipsw9.io import write_json, write_table


def _rows(study: str, case: str, label: str, quantity: str, values: np.ndarray) -> pd.DataFrame:
    v = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    return pd.DataFrame({"study": study, "case": case, "label": label,
                         "index": np.arange(len(v)), "quantity": quantity, "value": v})


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--path", required=True)
    ap.add_argument("--elastic", required=True, type=json.loads,
                    help="the elastic section of the config (JSON): the sole's material")
    ap.add_argument("--out", required=True)
    ap.add_argument("--json", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    p = args.params
    e = args.elastic
    # k_t / k_n of the sole = shear / compression stiffness of the section 2.4 block (FE
    # reactions converge fast, so the chapter's n x n grid is enough here)
    K = reciprocity_matrix(fe_force_response_matrix(e["n"], e["lam"], e["mu"], e["a"],
                                                    e["b"], e["c"])[0])
    ratio = float(K[0, 0] / K[1, 1] * e["a"] / e["c"])

    human = read_path(args.path)
    t = human["t"].to_numpy()
    s = np.linspace(0.0, 1.0, int(p["samples"]))
    path = CubicSpline((t - t[0]) / (t[-1] - t[0]), human[list(POSE)].to_numpy(), axis=0)(s)
    spline = SplinePath.with_counts(tuple(p["knots"]))
    truth = spline.fit(s, path)
    rng = np.random.default_rng(p["seed"])
    p0 = truth + rng.normal(0.0, p["start_sigma"], truth.size)
    offset = np.asarray(p["newton_offset"], dtype=float) * UNIT_SCALE

    frames: list[pd.DataFrame] = []
    doc: dict[str, object] = {"shear_ratio_from_elastic_block": ratio, "parameters": p,
                              "n_params": spline.n_params,
                              "spline_reproduction_max_error": dict(zip(
                                  POSE, np.abs(spline.evaluate(truth, s) - path).max(axis=0)
                                  / UNIT_SCALE)),
                              "cases": {}}
    for case, friction in (("slip", float(p["friction"])), ("no_slip", np.inf)):
        def model(friction: float = friction) -> SoleContact:
            return SoleContact(nx=p["nx"], ny=p["ny"], k_normal=p["k_normal"],
                               shear_ratio=ratio, friction=friction)

        m = model()
        F_ref = m.run(path)
        for j, f in enumerate(FORCE):
            frames.append(_rows("run", case, "human_path", f, F_ref[:, j]))
        res: dict[str, object] = {"friction": friction, "peak_F_z": float(F_ref[:, 2].max())}

        probes, newtons = [], []
        for frac in p["probe_points"]:
            k = round(frac * (len(s) - 1))
            label = f"s={frac:g}"
            m.reset()
            for q in path[: k + 1]:
                m.step(q)
            slipping = float(m.slipping.sum() / max(m.in_contact.sum(), 1))
            pr = probe_jacobian(m, path[k], p["probe_step_mm"] * 1e-3)
            irr = pr.irreversibility()
            frames += [_rows("probe", case, label, "singular_value", pr.singular_values),
                       _rows("probe", case, label, "irreversibility_max_by_variable",
                             np.nanmax(np.nan_to_num(irr, nan=0.0), axis=1))]
            probes.append({"s": frac, "cond": pr.cond, "slipping_fraction": slipping,
                           "singular_values_N_per_mm": pr.singular_values / 1e3,
                           "irreversibility_max_percent": float(np.nanmax(irr) * 100)})
            # Newton/Broyden: arrive at a perturbed pose along the path, drive to the forces
            # the human path gives there
            start = path[k] + offset
            rec: dict[str, object] = {"s": frac}
            for broyden in (True, False):
                m.reset()
                for q in path[:k]:
                    m.step(q)
                m.move(path[k - 1], start, 4)
                nr = newton_force_control(m, start, F_ref[k], tol=p["newton_tol"],
                                          max_iter=p["newton_max_iter"], broyden=broyden)
                if broyden:
                    frames.append(_rows("newton", case, label, "relative_residual",
                                        nr.rel_residual))
                    rec |= {"converged": nr.converged, "iterations": len(nr.rel_residual) - 1,
                            "moves": nr.moves,
                            "final_relative_residual": float(nr.rel_residual[-1]),
                            "pose_error_mm_deg": (nr.poses[-1] - path[k]) / UNIT_SCALE}
                else:
                    rec["full_newton"] = {"converged": nr.converged,
                                          "iterations": len(nr.rel_residual) - 1,
                                          "moves": nr.moves,
                                          "final_relative_residual": float(nr.rel_residual[-1])}
            newtons.append(rec)
        res["probes"], res["newton"] = probes, newtons

        m = model()
        target = m.run(spline.evaluate(truth, s))
        opt = {}
        for method in p["optimisers"]:
            counter = RunCounter(m, lambda q: spline.evaluate(q, s), target)
            optimise_path(counter, p0, method, int(p["max_runs"]), scale=p["start_sigma"])
            best = np.minimum.accumulate(np.asarray(counter.history))
            frames.append(_rows("optimiser", case, method, "best_relative_error", best))
            opt[method] = {"runs": len(counter.history), "start_error": counter.history[0],
                           "best_error": float(best[-1]),
                           "runs_to": {f"{lv:g}": counter.runs_to(lv)
                                       for lv in p["error_levels"]}}
            log.info("%s %s: %d runs, error %.3g -> %.3g, runs to levels %s", case, method,
                     len(counter.history), counter.history[0], best[-1],
                     opt[method]["runs_to"])
        res["optimisers"] = opt
        doc["cases"][case] = res  # type: ignore[index]

    # the chapter's remedy, a new platform surface: irreversibility and conditioning against
    # the friction coefficient, probed at the same path points
    sweep = []
    for mu_f in p["friction_sweep"]:
        m = SoleContact(nx=p["nx"], ny=p["ny"], k_normal=p["k_normal"], shear_ratio=ratio,
                        friction=float(mu_f))
        irr, conds, slips = [], [], []
        for frac in p["probe_points"]:
            k = round(frac * (len(s) - 1))
            m.reset()
            for q in path[: k + 1]:
                m.step(q)
            slips.append(float(m.slipping.sum() / max(m.in_contact.sum(), 1)))
            pr = probe_jacobian(m, path[k], p["probe_step_mm"] * 1e-3)
            irr.append(float(np.nanmax(pr.irreversibility()) * 100))
            conds.append(pr.cond)
        sweep.append({"friction": float(mu_f), "max_irreversibility_percent": max(irr),
                      "max_cond": max(conds), "mean_slipping_fraction": float(np.mean(slips))})
        for q_name, val in (("max_irreversibility_percent", max(irr)),
                            ("max_cond", max(conds)),
                            ("mean_slipping_fraction", float(np.mean(slips)))):
            frames.append(_rows("friction_sweep", "slip", f"mu={mu_f:g}", q_name,
                                np.array([val])))
    doc["friction_sweep"] = sweep
    log.info("friction sweep: %s", sweep)

    write_table(pd.concat(frames, ignore_index=True), args.out, FORCE_SCHEMA)
    write_json(doc, args.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
