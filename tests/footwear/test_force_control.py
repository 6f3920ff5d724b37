"""Contact model and force control (sections 2.2, 2.5) against hand-computed mechanics."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.footwear.force_control import (
    RunCounter,
    SoleContact,
    newton_force_control,
    optimise_path,
    probe_jacobian,
)
from ipsw9.footwear.path import DEFAULT_KNOTS, SplinePath, heel_toe_path

# the heel-toe model's parameters (those of the default config)
PATH = {"heel_toe_length": 0.2, "amplitude": 1.0}
#: the sole of the default config (footwear.force)
SOLE = {"nx": 10, "ny": 4, "k_normal": 2.0e5}


def _flat(z: float, x: float = 0.0, y: float = 0.0) -> np.ndarray:
    return np.array([x, y, z, 0.0, 0.0, 0.0])


def test_uniform_compression_gives_the_total_stiffness_and_no_moment():
    m = SoleContact(**SOLE)
    F = m.step(_flat(0.004))
    assert F[2] == pytest.approx(m.k_normal * 0.004)
    # sole centroid lies under the load cell: no moment from a uniform pressure
    np.testing.assert_allclose(F[[0, 1, 3, 4, 5]], 0, atol=1e-9)


def test_stick_then_gross_sliding_follows_coulomb():
    m = SoleContact(**SOLE, friction=0.3)
    m.step(_flat(0.004))
    dx = 1e-4                                    # small: every point sticks
    F = m.step(_flat(0.004, x=dx))
    assert F[0] == pytest.approx(m.shear_ratio * m.k_normal * dx)
    F = m.step(_flat(0.004, x=0.05))             # large: every point slides
    assert F[0] == pytest.approx(0.3 * F[2])
    assert m.slipping.all()


def test_no_slip_contact_is_path_independent_and_slip_is_not():
    # while the contact set does not change, a stuck sole is elastic: any wander that comes
    # back gives back the same forces; with Coulomb slip it does not
    rng = np.random.default_rng(4)
    wander = np.array([1.5e-2, 1.5e-2, 1e-3, 0.01, 0.01, 0.02]) * rng.uniform(-1, 1, (30, 6))
    wander[:, 2] += 0.006
    home = _flat(0.006)
    out = []
    for friction in (np.inf, 0.3):
        m = SoleContact(**SOLE, friction=friction)
        F0 = m.step(home)
        for q in wander:
            m.step(q)
        out.append(np.abs(m.step(home) - F0).max())
    assert out[0] < 1e-9
    assert out[1] > 1.0


def test_probe_jacobian_equals_contact_stiffness_without_slip():
    m = SoleContact(**SOLE, friction=np.inf)
    m.step(_flat(0.004))
    pr = probe_jacobian(m, _flat(0.004))
    assert pr.J[2, 2] == pytest.approx(m.k_normal, rel=1e-9)
    assert pr.J[0, 0] == pytest.approx(m.shear_ratio * m.k_normal, rel=1e-9)
    assert np.nanmax(np.abs(pr.returned - pr.F0)) < 1e-8


def test_gross_sliding_makes_the_jacobian_singular():
    m = SoleContact(**SOLE, friction=0.3)
    m.step(_flat(0.004))
    pose = _flat(0.004, x=0.05)
    m.step(pose)                                   # sliding in +x
    pr = probe_jacobian(m, pose)
    assert abs(pr.J[0, 0]) < 1e-6 * m.k_normal    # pushing further in x changes nothing
    ref = SoleContact(**SOLE, friction=np.inf)
    ref.step(_flat(0.004))
    assert pr.cond > 10 * probe_jacobian(ref, _flat(0.004)).cond
    assert np.nanmax(pr.irreversibility()) > 0.01


def test_newton_reaches_a_planted_pose_without_slip():
    # the sole sticks where it landed, so the planted target is read from the same state
    m = SoleContact(**SOLE, friction=np.inf)
    truth = np.array([1e-3, -5e-4, 0.005, 0.01, -0.01, 0.005])
    start = truth + np.array([1e-3, 1e-3, -5e-4, 5e-3, 5e-3, -5e-3])
    m.step(start)
    twin = SoleContact(**SOLE, friction=np.inf)
    twin.set_state(m.get_state())
    target = twin.step(truth)
    res = newton_force_control(m, start, target, tol=1e-8)
    assert res.converged
    np.testing.assert_allclose(res.poses[-1], truth, atol=1e-7)


def test_spline_path_has_34_parameters_and_reproduces_cubics():
    sp = SplinePath.with_counts(DEFAULT_KNOTS)
    assert sp.n_params == 34
    s = np.linspace(0, 1, 101)
    cubic = np.stack([0.001 * (1 + k) * (s**3 - s) for k in range(6)], axis=1)
    np.testing.assert_allclose(sp.evaluate(sp.fit(s, cubic), s), cubic, atol=1e-6 * 1e-3)
    assert len(sp.labels()) == 34


def test_runs_to_counts_the_first_run_at_a_level():
    c = RunCounter(SoleContact(**SOLE), lambda p: p, np.ones((2, 6)))
    c.history = [0.5, 0.3, 0.4, 0.05, 0.01]
    assert c.runs_to(0.3) == 2
    assert c.runs_to(0.05) == 4
    assert c.runs_to(0.001) is None


def test_gradient_free_optimisers_reduce_the_force_error():
    s = np.linspace(0, 1, 21)
    sp = SplinePath.with_counts((3, 3, 4, 3, 4, 3))
    truth = sp.fit(s, heel_toe_path(s, **PATH))
    m = SoleContact(**SOLE, friction=np.inf)
    target = m.run(sp.evaluate(truth, s))
    p0 = truth + np.random.default_rng(0).normal(0, 1.0, truth.size)
    for method in ("nelder-mead", "powell"):
        c = RunCounter(m, lambda p: sp.evaluate(p, s), target)
        optimise_path(c, p0, method, 300)
        assert len(c.history) <= 330
        assert min(c.history) < 0.5 * c.history[0]
    with pytest.raises(ValueError):
        optimise_path(c, p0, "bfgs", 10)
