"""Stewart platform kinematics (section 2.3): exact inverses, analytic Jacobian, waypoints."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.footwear.path import heel_toe_path
from ipsw9.footwear.stewart import (
    StewartGeometry,
    StewartPlatform,
    kink_angles,
    origin_study,
    rotation,
    rotation_derivatives,
)

# the heel-toe model's parameters (those of the default config)
PATH = {"heel_toe_length": 0.2, "amplitude": 1.0}

#: the platform of the default config (footwear.stewart.geometry)
GEOM = StewartGeometry(base_radius=0.40, platform_radius=0.25, base_half_angle_deg=12.0,
                       platform_half_angle_deg=8.0, neutral_height=0.55)


def _random_poses(rng: np.random.Generator, m: int) -> np.ndarray:
    q = np.zeros((m, 6))
    q[:, :3] = rng.uniform(-0.06, 0.06, (m, 3))
    q[:, 3:] = np.deg2rad(rng.uniform(-15, 15, (m, 3)))
    return q


def test_rotation_is_orthonormal_and_matches_elementary_rotations():
    rng = np.random.default_rng(1)
    ang = rng.uniform(-1, 1, (50, 3))
    R = rotation(ang)
    np.testing.assert_allclose(R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape),
                               atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    a = 0.3  # pure yaw rotates e_x towards e_y
    np.testing.assert_allclose(rotation(np.array([0, 0, a])) @ [1, 0, 0],
                               [np.cos(a), np.sin(a), 0], atol=1e-15)


def test_rotation_derivatives_match_central_differences():
    ang = np.array([0.2, -0.4, 0.7])
    dR = rotation_derivatives(ang)
    eps = 1e-6
    for k in range(3):
        e = np.eye(3)[k] * eps
        num = (rotation(ang + e) - rotation(ang - e)) / (2 * eps)
        np.testing.assert_allclose(dR[k], num, atol=1e-9)


@pytest.mark.parametrize("origin", [(0.0, 0.0), (0.05, 0.0), (0.0, 0.05)])
def test_forward_and_inverse_kinematics_are_exact_inverses(origin):
    sp = StewartPlatform(GEOM, origin=origin)
    q = _random_poses(np.random.default_rng(7), 400)
    centre = sp.centre_pose(q)
    L = sp.inverse_kinematics(centre)
    back = sp.forward_kinematics(L)
    np.testing.assert_allclose(back, centre, atol=1e-10, rtol=0)
    np.testing.assert_allclose(sp.contact_pose(back), q, atol=1e-10, rtol=0)


def test_analytic_jacobian_matches_finite_differences():
    sp = StewartPlatform(GEOM)
    c = sp.centre_pose(_random_poses(np.random.default_rng(3), 5))
    eps = 1e-7
    num = np.stack([(sp.inverse_kinematics(c + eps * e) - sp.inverse_kinematics(c - eps * e))
                    / (2 * eps) for e in np.eye(6)], axis=-1)
    np.testing.assert_allclose(sp.jacobian(c), num, atol=1e-8)


def test_neutral_pose_has_equal_legs_by_symmetry():
    sp = StewartPlatform(GEOM)
    L = sp.inverse_kinematics(sp.centre_pose(np.zeros(6)))
    np.testing.assert_allclose(L, L[0], rtol=1e-14)


def test_waypoint_motion_is_linear_in_leg_space_and_hits_the_waypoints():
    sp = StewartPlatform(GEOM, origin=(0.05, 0.0))
    W = heel_toe_path(np.linspace(0, 1, 6), **PATH)
    s, path, legs = sp.execute_waypoints(W, steps=10)
    assert len(s) == 5 * 10 + 1
    np.testing.assert_allclose(path[::10], W, atol=1e-11)
    np.testing.assert_allclose(sp.inverse_kinematics(sp.centre_pose(path)), legs, atol=1e-11)
    # legs are exactly linear on each segment: vanishing second differences inside segments
    d2 = legs[2:] - 2 * legs[1:-1] + legs[:-2]
    inside = np.ones(len(d2), bool)
    inside[9::10] = False
    np.testing.assert_allclose(d2[inside], 0, atol=1e-13)


def test_pure_translation_parallel_to_legs_pattern_gives_no_kink():
    # a pure vertical translation of a symmetric platform scales every leg the same way: the
    # executed path stays on the straight line (no kinks)
    sp = StewartPlatform(GEOM)
    W = np.zeros((4, 6))
    W[:, 2] = [0.0, 0.01, 0.02, 0.03]
    s, path, _ = sp.execute_waypoints(W, steps=8)
    np.testing.assert_allclose(path[:, [0, 1, 3, 4, 5]], 0, atol=1e-12)
    assert np.all(kink_angles(s, path, 8) < 1e-6)


def test_origins_agree_at_waypoints_and_differ_slightly_between():
    W = heel_toe_path(np.linspace(0, 1, 11), **PATH)
    res = origin_study(W, [(0, 0), (0.05, 0), (0, 0.05)], GEOM, steps=10)
    p = res["paths"]
    np.testing.assert_allclose(p[:, ::10] - p[:1, ::10], 0, atol=1e-11)
    assert res["max_diff"][1:].max() > 1e-9          # paths differ between waypoints ...
    assert res["max_diff"][1:, :3].max() < 1e-4      # ... by well under 0.1 mm
    assert np.all(res["max_diff"][0] == 0)


def test_velocity_jumps_vanish_on_a_straight_line_and_not_on_a_polygon():
    from ipsw9.footwear.stewart import velocity_jumps

    t = np.linspace(0, 1, 21)
    line = np.outer(t, [1.0, 2.0, 0.0, 0.0, 0.0, 0.5])
    np.testing.assert_allclose(velocity_jumps(t, line, 5), 0, atol=1e-12)
    poly = line.copy()
    poly[10:, 0] = poly[10, 0] - (t[10:] - t[10])        # x reverses at the middle waypoint
    jumps = velocity_jumps(t, poly, 5)
    assert jumps[1, 0] == pytest.approx(2.0)              # from +1 to -1 per unit time
    np.testing.assert_allclose(np.delete(jumps, 1, axis=0), 0, atol=1e-12)
