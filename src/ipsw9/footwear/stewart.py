"""6-6 Stewart platform of the AFTS (section 2.3): kinematics and waypoint motion.

Poses are ``(x, y, z, roll, pitch, yaw)`` in metres and radians; the rotation is
``R = Rz(yaw) Ry(pitch) Rx(roll)`` (roll ``alpha``, pitch ``beta``, yaw ``gamma`` of the
chapter).  A *centre pose* places the platform's centre in the base frame; a *contact pose* is the
motion of the platform coordinate system whose origin is the first point of contact with the
shoe (platform-local offset ``o``), as the AFTS software specifies paths:

    X_i = c + d + R (p_i - o)       (platform joint i in base coordinates)

where ``c`` is the fixed location of the shoe's contact point over the base, ``d`` the
contact-pose translation and ``p_i`` the platform joints.  Changing ``o`` (Figure 2.2) changes the
leg lengths along the same contact path, and so the motion the controller produces between
waypoints, where all actuators start and stop together (linear in leg-length space).
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd
from scipy.interpolate import CubicSpline

POSE = ("x", "y", "z", "roll", "pitch", "yaw")

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class StewartGeometry:
    """Joint layout of a 6-6 platform: joints in pairs, 120 degrees apart.

    Base joints sit at ``120 k +- base_half_angle`` on ``base_radius``; platform joints at
    ``120 k + 60 -+ platform_half_angle`` on ``platform_radius`` (m, degrees).  ``neutral_height``
    is the height of the platform centre above the base at the neutral pose.  No defaults: the
    values are the ``footwear.stewart.geometry`` config section's.
    """

    base_radius: float
    platform_radius: float
    base_half_angle_deg: float
    platform_half_angle_deg: float
    neutral_height: float

    def joints(self) -> tuple[np.ndarray, np.ndarray]:
        """Base joints ``b`` and platform joints ``p`` (platform frame), each ``(6, 3)`` m."""
        k = np.repeat(np.arange(3) * 120.0, 2)
        sgn = np.tile([-1.0, 1.0], 3)
        tb = np.deg2rad(k + sgn * self.base_half_angle_deg)
        # leg from base joint at 120k - th_b goes to the platform pair at 120k - 60, and the one
        # at 120k + th_b to the pair at 120k + 60: the usual zig-zag of the 6-6 platform
        tp = np.deg2rad(k + sgn * (60.0 - self.platform_half_angle_deg))
        b = np.stack([self.base_radius * np.cos(tb), self.base_radius * np.sin(tb),
                      np.zeros(6)], axis=1)
        p = np.stack([self.platform_radius * np.cos(tp), self.platform_radius * np.sin(tp),
                      np.zeros(6)], axis=1)
        return b, p

    def to_dict(self) -> dict[str, float]:
        return asdict(self)


def rotation(angles: np.ndarray) -> np.ndarray:
    """``R = Rz(yaw) Ry(pitch) Rx(roll)`` for angles ``(..., 3)`` -> ``(..., 3, 3)``."""
    a, b, g = np.moveaxis(np.asarray(angles, dtype=float), -1, 0)
    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    R = np.empty((*a.shape, 3, 3))
    R[..., 0, 0] = cg * cb
    R[..., 0, 1] = cg * sb * sa - sg * ca
    R[..., 0, 2] = cg * sb * ca + sg * sa
    R[..., 1, 0] = sg * cb
    R[..., 1, 1] = sg * sb * sa + cg * ca
    R[..., 1, 2] = sg * sb * ca - cg * sa
    R[..., 2, 0] = -sb
    R[..., 2, 1] = cb * sa
    R[..., 2, 2] = cb * ca
    return R


def rotation_derivatives(angles: np.ndarray) -> np.ndarray:
    """``dR/droll, dR/dpitch, dR/dyaw`` for angles ``(..., 3)`` -> ``(..., 3, 3, 3)``."""
    a, b, g = np.moveaxis(np.asarray(angles, dtype=float), -1, 0)
    z, o = np.zeros_like(a), np.ones_like(a)

    def mat(rows: list[list[np.ndarray]]) -> np.ndarray:
        return np.stack([np.stack(r, axis=-1) for r in rows], axis=-2)

    ca, sa, cb, sb, cg, sg = np.cos(a), np.sin(a), np.cos(b), np.sin(b), np.cos(g), np.sin(g)
    Rx = mat([[o, z, z], [z, ca, -sa], [z, sa, ca]])
    Ry = mat([[cb, z, sb], [z, o, z], [-sb, z, cb]])
    Rz = mat([[cg, -sg, z], [sg, cg, z], [z, z, o]])
    dRx = mat([[z, z, z], [z, -sa, -ca], [z, ca, -sa]])
    dRy = mat([[-sb, z, cb], [z, z, z], [-cb, z, -sb]])
    dRz = mat([[-sg, -cg, z], [cg, -sg, z], [z, z, z]])
    return np.stack([Rz @ Ry @ dRx, Rz @ dRy @ Rx, dRz @ Ry @ Rx], axis=-3)


class StewartPlatform:
    """Inverse and forward kinematics of a 6-6 Stewart platform.

    Parameters
    ----------
    geometry : joint layout.
    origin : platform-local offset ``o = (o_x, o_y)`` of the platform coordinate system (m).
    """

    def __init__(self, geometry: StewartGeometry,
                 origin: tuple[float, float] = (0.0, 0.0)) -> None:
        self.geometry = geometry
        self.b, self.p = self.geometry.joints()
        self.origin = np.array([origin[0], origin[1], 0.0])
        self.contact_point = np.array([0.0, 0.0, self.geometry.neutral_height])

    # centre <-> contact poses
    def centre_pose(self, contact: np.ndarray) -> np.ndarray:
        """Contact pose ``(..., 6)`` -> centre pose ``(..., 6)``: ``t = c + d - R o``."""
        q = np.asarray(contact, dtype=float)
        t = self.contact_point + q[..., :3] - rotation(q[..., 3:]) @ self.origin
        return np.concatenate([t, q[..., 3:]], axis=-1)

    def contact_pose(self, centre: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`centre_pose`: ``d = t + R o - c``."""
        q = np.asarray(centre, dtype=float)
        d = q[..., :3] + rotation(q[..., 3:]) @ self.origin - self.contact_point
        return np.concatenate([d, q[..., 3:]], axis=-1)

    # kinematics on centre poses
    def legs(self, centre: np.ndarray) -> np.ndarray:
        """Leg vectors ``l_i = t + R p_i - b_i``: ``(..., 6)`` -> ``(..., 6, 3)``."""
        q = np.asarray(centre, dtype=float)
        R = rotation(q[..., 3:])
        return q[..., None, :3] + np.einsum("...jk,ik->...ij", R, self.p) - self.b

    def inverse_kinematics(self, centre: np.ndarray) -> np.ndarray:
        """Leg lengths ``|l_i|`` for centre poses ``(..., 6)`` -> ``(..., 6)`` (m)."""
        return np.linalg.norm(self.legs(centre), axis=-1)

    def jacobian(self, centre: np.ndarray) -> np.ndarray:
        """Analytic ``dL_i / dq_k``, ``(..., 6, 6)``: ``[l_hat_i, l_hat_i . (dR/dtheta_k p_i)]``."""
        q = np.asarray(centre, dtype=float)
        lv = self.legs(q)
        lhat = lv / np.linalg.norm(lv, axis=-1, keepdims=True)
        dR = rotation_derivatives(q[..., 3:])                     # (..., 3, 3, 3)
        dRp = np.einsum("...kab,ib->...kia", dR, self.p)          # (..., 3 angles, 6, 3)
        ang = np.einsum("...ia,...kia->...ik", lhat, dRp)
        return np.concatenate([lhat, ang], axis=-1)

    def forward_kinematics(self, lengths: np.ndarray, guess: np.ndarray | None = None, *,
                           tol: float = 1e-13, max_iter: int = 50) -> np.ndarray:
        """Centre poses for leg lengths ``(..., 6)`` by batched Newton with the analytic
        Jacobian, started from ``guess`` (default: the neutral pose).

        Raises ``RuntimeError`` if some pose fails to reach ``max |L(q) - L| < tol`` (m).
        """
        L = np.asarray(lengths, dtype=float)
        q = (np.broadcast_to(self.centre_pose(np.zeros(6)), L.shape).copy() if guess is None
             else np.array(guess, dtype=float, copy=True))
        for _ in range(max_iter):
            r = self.inverse_kinematics(q) - L
            if np.max(np.abs(r), initial=0.0) < tol:
                return q
            q -= np.linalg.solve(self.jacobian(q), r[..., None])[..., 0]
        r = np.max(np.abs(self.inverse_kinematics(q) - L), initial=0.0)
        if r < 1e3 * tol:
            return q
        raise RuntimeError(f"forward kinematics did not converge: max leg residual {r:.3g} m")

    # waypoint motion
    def execute_waypoints(self, waypoints: np.ndarray, steps: int = 20
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Motion through contact-pose ``waypoints (W, 6)`` with legs linear between them.

        Every actuator starts and stops together, so on segment ``k`` the legs are
        ``L(tau) = (1 - tau) L_k + tau L_{k+1}``, ``tau in [0, 1]``; the poses are recovered by
        forward kinematics.  Returns ``(s, contact_poses, legs)``: the waypoint parameter
        ``s = k + tau`` ``((W-1) steps + 1,)``, the executed contact poses ``(M, 6)`` and the
        leg lengths ``(M, 6)``.
        """
        W = np.asarray(waypoints, dtype=float)
        centre = self.centre_pose(W)
        Lw = self.inverse_kinematics(centre)
        tau = np.arange(steps) / steps
        seg = np.repeat(np.arange(len(W) - 1), steps)
        tt = np.tile(tau, len(W) - 1)
        s = np.append(seg + tt, len(W) - 1.0)
        legs = np.vstack([Lw[seg] * (1 - tt)[:, None] + Lw[seg + 1] * tt[:, None], Lw[-1:]])
        guess = np.vstack([centre[seg] * (1 - tt)[:, None] + centre[seg + 1] * tt[:, None],
                           centre[-1:]])
        return s, self.contact_pose(self.forward_kinematics(legs, guess)), legs


def kink_angles(s: np.ndarray, path: np.ndarray, steps: int,
                weights: np.ndarray | None = None) -> np.ndarray:
    """Angle (rad) between the one-sided tangents of an executed path at interior waypoints.

    ``path (M, 6)`` is sampled ``steps`` per segment; tangents use second-order one-sided
    differences of the translational part ``(x, y, z)`` or, with ``weights (6,)``, of all six
    variables scaled by ``weights`` (e.g. to mm and degrees).  Returns ``(W - 2,)``.
    """
    P = np.asarray(path)[:, :3] if weights is None else np.asarray(path) * weights
    k = np.arange(steps, len(P) - 1, steps)
    left = 1.5 * P[k] - 2.0 * P[k - 1] + 0.5 * P[k - 2]
    right = -1.5 * P[k] + 2.0 * P[k + 1] - 0.5 * P[k + 2]
    cosang = np.sum(left * right, axis=1) / (np.linalg.norm(left, axis=1)
                                             * np.linalg.norm(right, axis=1))
    return np.arccos(np.clip(cosang, -1.0, 1.0))


def velocity_jumps(t: np.ndarray, path: np.ndarray, steps: int) -> np.ndarray:
    """Jump ``|v(t_k+) - v(t_k-)|`` of each pose rate at interior waypoints, ``(W - 2, 6)``
    (m/s and rad/s for ``t`` in s): the kinks of Figure 2.3 as the load cell feels them."""
    P, t = np.asarray(path), np.asarray(t)
    k = np.arange(steps, len(P) - 1, steps)
    dt = t[k + 1] - t[k]
    left = (1.5 * P[k] - 2.0 * P[k - 1] + 0.5 * P[k - 2]) / dt[:, None]
    right = (-1.5 * P[k] + 2.0 * P[k + 1] - 0.5 * P[k + 2]) / dt[:, None]
    return np.abs(right - left)


def origin_study(waypoints: np.ndarray, origins: list[tuple[float, float]],
                 geometry: StewartGeometry, steps: int = 20
                 ) -> dict[str, np.ndarray]:
    """Execute the same contact-pose waypoints from several platform origins (Figure 2.2).

    Returns ``s (M,)``, ``paths (n_origins, M, 6)``, ``legs (n_origins, M, 6)`` and
    ``max_diff (n_origins, 6)``: the largest ``|path_o - path_0|`` per pose variable against the
    first (central) origin.
    """
    out = [StewartPlatform(geometry, o).execute_waypoints(waypoints, steps) for o in origins]
    paths = np.stack([p for _, p, _ in out])
    legs = np.stack([L for _, _, L in out])
    return {"s": out[0][0], "paths": paths, "legs": legs,
            "max_diff": np.max(np.abs(paths - paths[:1]), axis=1)}


def stewart_study(human: pd.DataFrame, *, geometry: Mapping[str, float],
                  origins: Sequence[Sequence[float]], waypoints: int, steps_per_segment: int,
                  waypoint_sweep: Sequence[int], inverse_check_poses: int, seed: int
                  ) -> tuple[pd.DataFrame, dict[str, object]]:
    """Section 2.3: the movement path ``human`` executed through ``waypoints`` waypoints with
    legs linear in between (``steps_per_segment`` steps), from each platform origin.

    Returns ``(table, doc)``: per origin and step the executed and intended pose and the leg
    lengths (:data:`ipsw9.footwear.tables.STEWART_SCHEMA`), and the JSON document: origin
    differences, kinks at waypoints, rate jumps, the origin effect against ``waypoint_sweep``
    and an exact-inverse check over ``inverse_check_poses`` seeded random poses.
    """
    p = {"geometry": dict(geometry), "origins": [list(o) for o in origins],
         "waypoints": waypoints, "steps_per_segment": steps_per_segment,
         "waypoint_sweep": list(waypoint_sweep), "inverse_check_poses": inverse_check_poses,
         "seed": seed}
    geom = StewartGeometry(**p["geometry"])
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
    return pd.concat(frames, ignore_index=True), doc
