"""Section 2.3: the heel-toe path executed through waypoints from three platform origins."""

from __future__ import annotations

import argparse

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

from ipsw9.cli import configure_logging, params_arg
from ipsw9.footwear.stewart import (
    POSE,
    StewartGeometry,
    StewartPlatform,
    kink_angles,
    origin_study,
    velocity_jumps,
)
from ipsw9.footwear.tables import STEWART_SCHEMA, read_path
from ipsw9.io import write_json, write_table


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    params_arg(ap)
    ap.add_argument("--path", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--json", required=True)
    args = ap.parse_args(argv)
    log = configure_logging()
    p = args.params
    geom = StewartGeometry(**p["geometry"])
    human = read_path(args.path)
    t = human["t"].to_numpy()
    smooth = CubicSpline(t, human[list(POSE)].to_numpy(), axis=0)
    tw = np.linspace(t[0], t[-1], int(p["waypoints"]))
    W = smooth(tw)
    steps = int(p["steps_per_segment"])
    origins = [tuple(o) for o in p["origins"]]
    res = origin_study(W, origins, geom, steps)
    s = res["s"]
    tt = np.interp(s, np.arange(len(tw)), tw)
    intended = smooth(tt)

    frames = []
    for k, o in enumerate(origins):
        name = "central" if k == 0 else f"origin_{k}"
        d = {"origin": name, "origin_x": o[0], "origin_y": o[1], "t": tt, "s": s}
        d |= {v: res["paths"][k][:, j] for j, v in enumerate(POSE)}
        d |= {f"{v}_intended": intended[:, j] for j, v in enumerate(POSE)}
        d |= {f"L{i + 1}": res["legs"][k][:, i] for i in range(6)}
        frames.append(pd.DataFrame(d))
    write_table(pd.concat(frames, ignore_index=True), args.out, STEWART_SCHEMA)

    # exact-inverse check over random reachable poses
    rng = np.random.default_rng(p["seed"])
    q = np.zeros((int(p["inverse_check_poses"]), 6))
    q[:, :3] = rng.uniform(-0.05, 0.05, (len(q), 3))
    q[:, 3:] = np.deg2rad(rng.uniform(-15, 15, (len(q), 3)))
    sp = StewartPlatform(geom, origins[0])
    c = sp.centre_pose(q)
    fk_err = float(np.abs(sp.forward_kinematics(sp.inverse_kinematics(c)) - c).max())

    dev = np.abs(res["paths"] - intended[None])           # executed vs smooth intended
    scale = np.array([1e3, 1e3, 1e3, 180 / np.pi, 180 / np.pi, 180 / np.pi])
    kinks = np.stack([kink_angles(s, res["paths"][k], steps, scale)
                      for k in range(len(origins))])
    jumps = velocity_jumps(tt, res["paths"][0], steps) * scale
    # how the origin effect shrinks as waypoints get denser (segment length squared)
    density = []
    for nw in p["waypoint_sweep"]:
        r = origin_study(smooth(np.linspace(t[0], t[-1], int(nw))), origins, geom, steps)
        density.append({"waypoints": int(nw),
                        "max_origin_difference_mm": float(r["max_diff"][1:, :3].max() * 1e3),
                        "max_origin_difference_deg": float(
                            np.rad2deg(r["max_diff"][1:, 3:].max()))})
    log.info("origin difference against waypoint count: %s", density)
    dens_slope = float(np.polyfit(np.log([d["waypoints"] - 1 for d in density]),
                                  np.log([d["max_origin_difference_mm"] for d in density]), 1)[0]
                       ) if len(density) >= 2 else None
    doc = {
        "geometry": geom.to_dict(), "origins": origins, "waypoints": len(tw),
        "steps_per_segment": steps,
        "max_origin_difference": {v: float(res["max_diff"][1:, j].max() * scale[j])
                                  for j, v in enumerate(POSE)},
        "max_origin_difference_mm": float(res["max_diff"][1:, :3].max() * 1e3),
        "max_origin_difference_deg": float(np.rad2deg(res["max_diff"][1:, 3:].max())),
        "chapter_bound_mm": 0.002,
        "max_deviation_from_intended": {v: float(dev[:, :, j].max() * scale[j])
                                        for j, v in enumerate(POSE)},
        "max_kink_deg": float(np.rad2deg(kinks.max())),
        "median_kink_deg": float(np.rad2deg(np.median(kinks))),
        "kink_space": "tangent angle in (x, y, z [mm], roll, pitch, yaw [deg])",
        "max_rate_jump": {v: float(jumps[:, j].max()) for j, v in enumerate(POSE)},
        "rate_jump_units": "mm/s for x, y, z; deg/s for the angles",
        "waypoint_density": density,
        "waypoint_density_exponent": dens_slope,
        "units": "mm for x, y, z; degrees for roll, pitch, yaw",
        "fk_ik_max_error": fk_err, "fk_ik_poses": len(q),
    }
    write_json(doc, args.json)
    log.info("max origin difference %.3g mm, %.3g deg; max kink %.3g deg; FK/IK error %.1e",
             doc["max_origin_difference_mm"], doc["max_origin_difference_deg"],
             doc["max_kink_deg"], fk_err)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
