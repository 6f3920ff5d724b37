"""Elastic block of section 2.4: FD scheme against analytic, variational and FE results."""

from __future__ import annotations

import numpy as np
import pytest

from ipsw9.footwear.elastic_block import (
    CHAPTER_A,
    CHAPTER_COND,
    NavierFD,
    chapter_readings,
    cond2,
    fe_force_response_matrix,
    force_response_matrix,
    grid_convergence,
    lame_from_poisson,
    poisson_sweep,
    reciprocity_matrix,
)

LAM, MU = 1.0, 0.5


def _manufactured(n: int) -> float:
    """Max-norm error of the FD solution for u* = sin(1.3x + 0.7y) + 0.2, v* = cos(0.9x - 1.1y)
    with its body force, Dirichlet top/bottom data and side tractions."""
    op = NavierFD(n, LAM, MU)
    x = np.linspace(0, 1, n + 1)
    X, Y = np.meshgrid(x, x)
    a1, b1, a2, b2 = 1.3, 0.7, 0.9, -1.1
    su, cu = np.sin(a1 * X + b1 * Y), np.cos(a1 * X + b1 * Y)
    cv, sv = np.cos(a2 * X + b2 * Y), np.sin(a2 * X + b2 * Y)
    u, v = su + 0.2, cv
    ux, uy, vx, vy = a1 * cu, b1 * cu, -a2 * sv, -b2 * sv
    uxx, uyy, uxy = -a1 * a1 * su, -b1 * b1 * su, -a1 * b1 * su
    vxx, vyy, vxy = -a2 * a2 * cv, -b2 * b2 * cv, -a2 * b2 * cv
    fx = -((LAM + 2 * MU) * uxx + MU * uyy + (LAM + MU) * vxy)
    fy = -(MU * vxx + (LAM + 2 * MU) * vyy + (LAM + MU) * uxy)
    sxx = (LAM + 2 * MU) * ux + LAM * vy
    sxy = MU * (uy + vx)
    left = -np.stack([sxx[:, 0], sxy[:, 0]], axis=1)      # outward normal (-1, 0)
    right = np.stack([sxx[:, -1], sxy[:, -1]], axis=1)
    b = op.rhs((u[0], v[0]), (u[-1], v[-1]), (fx, fy), {"left": left, "right": right})
    sol = op.solve(b)
    return float(max(np.abs(sol.u - u).max(), np.abs(sol.v - v).max()))


def test_manufactured_solution_converges_at_design_order():
    e = [_manufactured(n) for n in (16, 32, 64)]
    orders = np.log2(np.array(e[:-1]) / np.array(e[1:]))
    assert np.all((orders > 1.8) & (orders < 2.3)), orders


def test_printed_condition_number_is_the_two_norm_ratio():
    # the chapter's own A, rounded to 4 decimals, gives 146.3 against its printed 147.7
    assert cond2(CHAPTER_A) == pytest.approx(CHAPTER_COND, rel=0.015)
    assert cond2(CHAPTER_A) == pytest.approx(np.linalg.cond(CHAPTER_A, 2))


def test_mirror_symmetry_of_the_cases():
    A, _ = force_response_matrix(20)
    # compression is symmetric under x -> 1 - x: no shear force, moment = F_y / 2 about x = 0
    assert A[1, 1] == pytest.approx(0.0, abs=1e-12)
    assert A[2, 1] == pytest.approx(A[0, 1] / 2, abs=1e-12)
    # shear is antisymmetric: no net normal force
    assert A[0, 0] == pytest.approx(0.0, abs=1e-12)


def test_fe_reactions_satisfy_betti_reciprocity_exactly():
    A, _ = fe_force_response_matrix(24)
    K = reciprocity_matrix(A)
    np.testing.assert_allclose(K, K.T, atol=1e-12)
    assert np.all(np.linalg.eigvalsh((K + K.T) / 2) > 0)


def test_fd_reciprocity_defect_shrinks_with_the_grid():
    defects = []
    for n in (16, 32, 64):
        K = reciprocity_matrix(force_response_matrix(n)[0])
        defects.append(np.abs(K - K.T).max())
    assert defects[2] < defects[1] < defects[0]


def test_variational_bounds_on_compression_and_shear():
    a = c = 0.5
    e_plane = 4 * MU * (LAM + MU) / (LAM + 2 * MU)  # uniaxial-stress modulus (frictionless ends)
    for A in (fe_force_response_matrix(32)[0], grid_convergence([32, 64, 128]).richardson):
        # clamped ends stiffen the block between uniaxial stress and uniaxial strain
        assert e_plane * a <= -A[0, 1] <= (LAM + 2 * MU) * a
        # pure shear of c over unit height: tangential force of order mu c, never above it
        assert 0.5 * MU * c < -A[1, 0] <= MU * c
    # the chapter's compression entry lies below the rigorous lower bound
    assert abs(CHAPTER_A[0, 1]) < e_plane * a


def test_grid_convergence_and_richardson_meet_the_fe_solution():
    res = grid_convergence([32, 64, 128])
    fe = fe_force_response_matrix(128)[0]
    big = np.abs(fe) > 0.05
    assert np.all(np.isnan(res.order[~big]) | (np.abs(res.A[-1][~big]) < 1e-10))
    assert np.all((res.order[big] > 0.4) & (res.order[big] < 2.5))
    err_fine = np.abs(res.A[-1] - fe)[big]
    err_rich = np.abs(res.richardson - fe)[big]
    assert np.all(err_rich < err_fine)
    np.testing.assert_allclose(res.richardson[big], fe[big], rtol=0.02)


def test_response_is_linear_in_the_bottom_amplitudes():
    A1, c1 = force_response_matrix(16, a=0.5, b=0.5, c=0.5)
    A2, c2 = force_response_matrix(16, a=1.0, b=1.0, c=1.0)
    np.testing.assert_allclose(A2, 2 * A1, rtol=1e-10, atol=1e-14)
    assert c1 == pytest.approx(c2)


def test_literal_side_condition_is_an_option_and_differs():
    A_std, _ = force_response_matrix(16)
    A_lit, _ = force_response_matrix(16, side="literal")
    assert np.abs(A_lit - A_std).max() > 1e-3


def test_condition_number_depends_only_on_poisson_ratio():
    _, c1 = force_response_matrix(16, lam=1.0, mu=0.5)
    _, c2 = force_response_matrix(16, lam=3.0, mu=1.5)
    assert c1 == pytest.approx(c2, rel=1e-10)
    sw = poisson_sweep(np.array([0.1, 1 / 3]), n=16, mu=0.5, a=0.5, b=0.5, c=0.5)
    assert sw["lam"][1] == pytest.approx(1.0)       # nu = 1/3 with mu = 1/2 is the chapter's
    assert sw["cond"][1] == pytest.approx(force_response_matrix(16)[1])
    with pytest.raises(ValueError):
        lame_from_poisson(np.array([0.5]), 1.0)


def test_readings_contain_the_standard_reading_and_are_sorted():
    recs = chapter_readings(n=16)
    assert len(recs) == 2 * 2 * 3 * 2 * 2 * 2 * 2 * 2 * 2
    d = [r["rel_distance"] for r in recs]
    assert d == sorted(d)
    A_std = force_response_matrix(16)[0]
    std = [r for r in recs if r["side"] == "standard" and r["grid"] == "intervals"
           and r["lame"] == "printed" and r["boundary"] == "top" and r["one_sided_order"] == 2
           and r["divide_by_h"] and r["quadrature"] == "trapezoid" and r["sign"] == 1.0
           and not r["rows_swapped"]]
    assert len(std) == 1
    np.testing.assert_allclose(std[0]["A"], A_std)


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError, match="n must be"):
        NavierFD(2)
    with pytest.raises(ValueError, match="Lamé"):
        NavierFD(8, 1.0, -1.0)
    with pytest.raises(ValueError, match="twice"):
        grid_convergence([10, 15, 30])


def test_chapter_condition_number_is_not_reproduced_by_two_independent_solvers():
    # at the chapter's parameters FD (Richardson) and Q1 finite elements agree on cond(A) ~ 23;
    # the printed 147.7 comes from a shear column ~12x smaller than both solvers give
    rich = grid_convergence([32, 64, 128]).richardson
    fe, cond_fe = fe_force_response_matrix(64)
    assert cond2(rich) == pytest.approx(cond_fe, rel=0.05)  # 23.5 vs 23.0 from these grids
    assert 20 < cond_fe < 26
    assert abs(fe[1, 0]) > 10 * abs(CHAPTER_A[1, 0])
    assert cond_fe < CHAPTER_COND / 5


# -- the incompressible limit: B-bar (selective reduced integration) against full Q1 --------
def _lam(nu, mu=0.5):
    return float(lame_from_poisson(np.array(nu), mu))


def test_bbar_does_not_lock_on_the_divergence_free_closed_form():
    from ipsw9.footwear.elastic_block import fe_locking_error

    err = {(el, nu): fe_locking_error(16, _lam(nu), 0.5, el)
           for el in ("q1", "bbar") for nu in (0.3, 0.4999)}
    assert err[("q1", 0.4999)] > 0.5                       # locked: the field barely moves
    assert err[("q1", 0.4999)] > 100 * err[("q1", 0.3)]
    assert err[("bbar", 0.4999)] < 0.01
    assert err[("bbar", 0.4999)] == pytest.approx(err[("bbar", 0.3)], rel=0.05)  # lam-free
    # and converges at second order, whatever the Poisson's ratio
    fine = fe_locking_error(32, _lam(0.4999), 0.5, "bbar")
    assert 3.0 < err[("bbar", 0.4999)] / fine < 5.0


def test_the_closed_form_is_a_solution_of_the_navier_equations():
    # independent of the FE code, by finite differences: the field is divergence free (so the
    # lam terms of (2.2)-(2.3) vanish for any lam) and mu lap(u) + f = 0
    from ipsw9.footwear.elastic_block import divergence_free_solution

    h, mu = 1e-3, 0.5
    rng = np.random.default_rng(0)
    for x0, y0 in rng.uniform(0.05, 0.95, (5, 2)):
        def field(x, y):
            return np.array(divergence_free_solution(x, y, mu)[:2])
        div = ((field(x0 + h, y0) - field(x0 - h, y0))[0]
               + (field(x0, y0 + h) - field(x0, y0 - h))[1]) / (2 * h)
        lap = (field(x0 + h, y0) + field(x0 - h, y0) + field(x0, y0 + h) + field(x0, y0 - h)
               - 4 * field(x0, y0)) / h**2
        f = np.array(divergence_free_solution(x0, y0, mu)[2:])
        assert abs(div) < 1e-4
        np.testing.assert_allclose(mu * lap + f, 0.0, atol=1e-3)


@pytest.mark.parametrize("element", ["q1", "bbar"])
def test_both_elements_pass_the_patch_test_near_incompressibility(element):
    # a linear displacement on the boundary gives the same linear field inside, exactly
    import scipy.sparse.linalg as spla

    from ipsw9.footwear.elastic_block import fe_stiffness

    n, lam = 6, _lam(0.4999)
    K = fe_stiffness(n, lam, 0.5, element)
    X, Y = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    x, y = X.ravel(), Y.ravel()
    exact = np.empty(2 * x.size)
    exact[0::2], exact[1::2] = 0.01 + 0.2 * x - 0.1 * y, -0.03 + 0.05 * x + 0.3 * y
    edge = np.repeat((x == 0) | (x == 1) | (y == 0) | (y == 1), 2)
    free = np.flatnonzero(~edge)
    u = exact.copy()
    u[free] = spla.spsolve(K[free][:, free].tocsc(),
                           -(K[free][:, np.flatnonzero(edge)] @ exact[edge]))
    np.testing.assert_allclose(u, exact, atol=1e-9)


def test_bbar_equals_q1_without_a_volumetric_part_and_its_cond_converges_as_nu_to_half():
    A_q1, _ = fe_force_response_matrix(12, 0.0, 0.5, element="q1")
    A_bb, _ = fe_force_response_matrix(12, 0.0, 0.5, element="bbar")
    np.testing.assert_allclose(A_bb, A_q1, rtol=1e-12)
    from ipsw9.footwear.elastic_block import incompressible_study

    coarse = incompressible_study([0.4999], 16, 0.5, 0.5, 0.5, 0.5, check_n=8)
    fine = incompressible_study([0.4999], 48, 0.5, 0.5, 0.5, 0.5, check_n=8)
    # B-bar's cond is grid-converged to a few per cent; the locked Q1 value is far off it
    assert coarse["cond_bbar"][0] == pytest.approx(fine["cond_bbar"][0], rel=0.05)
    assert abs(coarse["cond_q1"][0] / fine["cond_bbar"][0] - 1) > 0.15


def test_convergence_summary_frame_holds_the_richardson_estimate():
    res = grid_convergence([8, 16, 32])
    sf = res.summary_frame()
    np.testing.assert_allclose(sf["richardson"].to_numpy().reshape(3, 3), res.richardson)
    assert sf.loc[("F_y", "compression"), "A_finest"] == res.A[-1][0, 1]
