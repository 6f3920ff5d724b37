"""Tail dynamics of sections 1.3-1.4: block-model modes per taxon, convergence, driven motion."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd

from ipsw9.cli import configure_logging, params_arg
from ipsw9.dinosaurs import tail as tl
from ipsw9.dinosaurs.data import MEASUREMENTS
from ipsw9.dinosaurs.tables import CONVERGENCE, MODE_SHAPES, SIMULATION, SYNCHRONY, TAIL_MODES
from ipsw9.io import read_table, write_table


def material(p: dict) -> tl.TaperedTail:
    return tl.TaperedTail(
        length=1.0, base_radius=1.0, tip_fraction=p.get("tip_fraction", 0.1),
        density=p.get("density_kg_m3", 1050.0), e_bone=p.get("e_bone_pa", 20e9),
        e_collagen=p.get("e_collagen_pa", 1e9), joint_fraction=p.get("joint_fraction", 0.1),
        column_fraction=p.get("column_fraction", 0.35),
        rotary_inertia=p.get("rotary_inertia", True))


def convergence(template: tl.TaperedTail, ns: list[int], n_modes: int, fe_elements: int
                ) -> pd.DataFrame:
    """Block-model frequencies against beta_n^2 (uniform) and the FE beam (tapered)."""
    rows = []
    beta2 = tl.cantilever_beta(n_modes) ** 2
    uniform = tl.TaperedTail(length=1.0, base_radius=1.0, tip_fraction=1.0,
                             rotary_inertia=False)
    scale = np.sqrt(uniform.bending_stiffness(0.0) / uniform.mass_per_length(0.0))
    tapered = tl.TaperedTail(**{**template.__dict__, "length": 1.0, "base_radius": 0.05})
    fe = tl.fe_beam_modes(tapered, fe_elements, n_modes)
    fe_scale = np.sqrt(tapered.bending_stiffness(0.0) / tapered.mass_per_length(0.0))
    for n in ns:
        om_u = tl.block_modes(uniform.blocks(n), n_modes)[0] / scale
        om_t = tl.block_modes(tapered.blocks(n), n_modes)[0] / fe_scale
        for k in range(n_modes):
            rows.append({"case": "uniform", "n_blocks": n, "mode": k + 1,
                         "block_value": om_u[k], "reference_value": beta2[k],
                         "reference": "beta_n^2, cos(b)cosh(b) = -1"})
            rows.append({"case": "tapered", "n_blocks": n, "mode": k + 1,
                         "block_value": om_t[k], "reference_value": fe[k] / fe_scale,
                         "reference": f"Hermite FE beam, {fe_elements} elements"})
    out = pd.DataFrame(rows)
    out["relative_error"] = out["block_value"] / out["reference_value"] - 1
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    params_arg(parser)
    parser.add_argument("--table", required=True)
    parser.add_argument("--modes", required=True)
    parser.add_argument("--shapes", required=True)
    parser.add_argument("--convergence", required=True)
    parser.add_argument("--synchrony", required=True)
    parser.add_argument("--simulation", required=True)
    args = parser.parse_args(argv)
    log = configure_logging()
    p = args.params
    df = read_table(args.table, MEASUREMENTS)
    template = material(p)
    n_blocks, n_modes = int(p.get("n_blocks", 40)), int(p.get("n_modes", 3))
    log.info("effective modulus of the column %.3g Pa", template.e_effective)

    modes, shapes = tl.taxon_modes(df, template, n_blocks=n_blocks, n_modes=n_modes)
    write_table(modes, args.modes, TAIL_MODES)
    sync = pd.concat([tl.synchrony_tests(modes, band=float(p.get("synchrony_band", 0.2))),
                      tl.synchrony_requirements(modes, template)], ignore_index=True)
    write_table(sync, args.synchrony, SYNCHRONY)
    for r in sync.itertuples():
        log.info("%s %s: %.3g (p = %s)", r.group, r.statistic, r.estimate, r.p_value)

    conv = convergence(template, list(p.get("convergence_blocks", [10, 20, 40, 80])),
                       n_modes, int(p.get("fe_elements", 200)))
    write_table(conv, args.convergence, CONVERGENCE)
    worst = conv[conv["n_blocks"] == conv["n_blocks"].max()]["relative_error"].abs().max()
    log.info("largest relative error at N = %d: %.2e", conv["n_blocks"].max(), worst)

    # representative taxon per group: leg length nearest the group's median
    reps = []
    for _, sub in df.groupby("group", sort=True):
        leg = sub["leg_length_m"].to_numpy()
        reps.append(sub.index[np.argmin(np.abs(np.log(leg / np.median(leg))))])
    s_centres = (np.arange(n_blocks) + 0.5) / n_blocks
    shape_rows = [pd.DataFrame({"taxon": df.loc[i, "taxon"], "group": df.loc[i, "group"],
                                "mode": k + 1, "s_over_length": s_centres,
                                "deflection": shapes[df.index.get_loc(i), :, k]})
                  for i in reps for k in range(n_modes)]
    write_table(pd.concat(shape_rows, ignore_index=True), args.shapes, MODE_SHAPES)

    sims = []
    sim_blocks = int(p.get("sim_blocks", 10))
    for i in reps:
        row = df.loc[i]
        tail = tl.TaperedTail(**{**template.__dict__, "length": float(row["tail_length_m"]),
                                 "base_radius": float(row["tail_radius_m"])}).blocks(sim_blocks)
        f_leg = float(tl.leg_pendulum_frequency(row["leg_length_m"]))
        f_tail = float(tl.block_modes(tail, 1)[0][0] / (2 * np.pi))
        zeta = float(p.get("damping_ratio", 0.05))
        # at the stride (leg-pendulum) frequency, small and large; and, for contrast, at the
        # tail's own first frequency, where the linear theory fails (DOP853: see simulate_driven)
        # a tiny drive traces the linear response, transient included
        n_str, n_res = float(p.get("n_strides", 8)), float(p.get("resonant_periods", 12))
        cases = (("stride_small", f_leg, 1e-3, "BDF", n_str),
                 ("stride_large", f_leg, float(p.get("yaw_amplitude_rad", 0.2)), "BDF", n_str),
                 ("resonant_small", f_tail, 1e-4, "DOP853", n_res),
                 ("resonant_large", f_tail, float(p.get("resonant_yaw_amplitude_rad", 0.05)),
                  "DOP853", n_res))
        for label, f_drive, amp, method, periods in cases:
            drive = tl.HipDrive(frequency_hz=f_drive, yaw_amplitude=amp)
            res = tl.simulate_driven(tail, drive, damping_ratio=zeta, method=method,
                                     n_periods=periods)
            lin = tl.linear_tip_response(tail, drive, zeta)
            om = 2 * np.pi * f_drive
            sims.append(pd.DataFrame({
                "taxon": row["taxon"], "group": row["group"], "case": label,
                "drive_hz": f_drive, "t_s": res.t, "t_over_period": res.t * f_drive,
                "hip_yaw_rad": res.hip_yaw, "tip_y_m": res.tip_y,
                "tip_y_linear_m": np.imag(lin * np.exp(1j * om * res.t)),
            }))
            log.info("%s (%s) %s: driven at %.3g Hz, yaw %.3g rad: steady tip amplitude %.4g m "
                     "(linear %.4g m), %d RHS evaluations", row["taxon"], row["group"], label,
                     f_drive, amp, res.steady_amplitude(1, f_drive), abs(lin), res.nfev)
    write_table(pd.concat(sims, ignore_index=True), args.simulation, SIMULATION)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
