"""The block model (1.11) against the continuous beam, an FE solution and mechanics identities."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from scipy import linalg

from ipsw9.dinosaurs import tail as tl

# the material of the default config (the schema's defaults: written once, there)
_SCHEMA = yaml.safe_load((Path(__file__).resolve().parents[2] / "workflow" / "schemas"
                          / "dinosaurs.schema.yaml").read_text())
MATERIAL = tl.tail_material({k: v["default"] for k, v in
                             _SCHEMA["properties"]["tail"]["properties"].items()})


def tail_of(*args, **kw):
    """``TaperedTail`` of the default material with ``length``, ``base_radius`` and overrides."""
    return replace(MATERIAL, **dict(zip(("length", "base_radius"), args)), **kw)


def uniform(rotary: bool = False) -> tl.TaperedTail:
    return tail_of(length=1.0, base_radius=1.0, tip_fraction=1.0, rotary_inertia=rotary)


def omega_scale(t: tl.TaperedTail) -> float:
    """sqrt(EI / (rho A L^4)) at the hip: the unit of the beam's nondimensional frequency."""
    return float(np.sqrt(t.bending_stiffness(0.0) / t.mass_per_length(0.0)) / t.length**2)


def test_cantilever_roots_match_the_tabulated_values():
    np.testing.assert_allclose(tl.cantilever_beta(3), tl.CANTILEVER_BETA, atol=5e-6)
    b = tl.cantilever_beta(5)
    np.testing.assert_allclose(np.cos(b) * np.cosh(b), -1.0, atol=1e-8)


def test_block_model_converges_to_beta_n_squared_within_half_a_percent_at_n80():
    t = uniform()
    beta2 = np.array(tl.CANTILEVER_BETA) ** 2
    err = {n: tl.block_modes(t.blocks(n), 3)[0] / omega_scale(t) / beta2 - 1 for n in (40, 80)}
    assert np.all(np.abs(err[80]) < 0.005)
    # the method of lines is second order: halving the block length quarters the error
    np.testing.assert_allclose(np.log2(err[40] / err[80]), 2.0, atol=0.1)


def test_fe_beam_reproduces_the_analytic_cantilever():
    t = uniform()
    om = tl.fe_beam_modes(t, 40, 3) / omega_scale(t)
    np.testing.assert_allclose(om, tl.cantilever_beta(3) ** 2, rtol=2e-6)


@pytest.mark.parametrize("rotary", [False, True])
def test_tapered_block_model_agrees_with_the_independent_fe_beam(rotary):
    t = tail_of(length=4.0, base_radius=0.3, tip_fraction=0.1, rotary_inertia=rotary)
    fe = tl.fe_beam_modes(t, 200, 4)
    block = tl.block_modes(t.blocks(160), 4)[0]
    np.testing.assert_allclose(block, fe, rtol=5e-3)
    # taper stiffens the first mode relative to a uniform beam of the base section
    assert fe[0] / omega_scale(t) > tl.CANTILEVER_BETA[0] ** 2


def test_static_tip_load_gives_the_beam_deflection():
    # discrete Euler-Bernoulli (1.10): tip force P -> generalised forces P L_i; PL^3 / 3EI
    t = uniform()
    b = t.blocks(80)
    phi = np.linalg.solve(b.stiffness_matrix(), b.tip_lever() * 1.0)
    tip = b.tip_lever() @ phi
    assert tip == pytest.approx(1.0 / (3 * t.bending_stiffness(0.0)), rel=1e-3)


def test_single_block_is_a_torsion_pendulum():
    b = tl.BlockTail(length=np.array([2.0]), mass=np.array([3.0]), inertia=np.array([1.0]),
                     stiffness=np.array([50.0]))
    om, _ = tl.block_modes(b, 1)
    # inertia about the hinge: J + m (L/2)^2
    assert om[0] == pytest.approx(np.sqrt(50.0 / (1.0 + 3.0 * 1.0)))


def test_batched_modes_equal_one_by_one_and_are_mass_orthogonal():
    lengths, radii = np.array([0.5, 3.0, 9.0]), np.array([0.02, 0.2, 0.4])
    many = tail_of(length=lengths, base_radius=radii)
    om, shapes = tl.block_modes(many.blocks(30), 3)
    for k in range(3):
        one = tail_of(length=lengths[k], base_radius=radii[k]).blocks(30)
        om1, sh1 = tl.block_modes(one, 3)
        np.testing.assert_allclose(om[k], om1, rtol=1e-9)
        np.testing.assert_allclose(shapes[k], sh1, rtol=1e-6, atol=1e-9)
        # angle vectors of distinct modes are M-orthogonal
        v = linalg.solve(one.lever(), sh1)
        gram = v.T @ one.mass_matrix() @ v
        off = gram - np.diag(np.diag(gram))
        assert np.abs(off).max() < 1e-8 * np.abs(np.diag(gram)).max()


def test_frequency_follows_the_dimensional_analysis_of_section_1_2():
    # T_tail ~ (rho/E)^(1/2) L^2 / R exactly when the epsilon term of (1.8e) is dropped
    def om(length, radius, rotary=False):
        tail = tail_of(length=length, base_radius=radius, rotary_inertia=rotary)
        return tl.block_modes(tail.blocks(40), 2)[0]

    np.testing.assert_allclose(om(4.0, 0.1) / om(2.0, 0.1), 0.25, rtol=1e-9)
    np.testing.assert_allclose(om(2.0, 0.2) / om(2.0, 0.1), 2.0, rtol=1e-9)
    # rotary inertia (epsilon = (R0 / 2L)^2) only lowers the frequencies, by O(epsilon)
    eps = (0.2 / (2 * 2.0)) ** 2
    drop = 1 - om(2.0, 0.2, rotary=True) / om(2.0, 0.2)
    assert np.all(drop > 0) and np.all(drop < 20 * eps)


def test_free_nonlinear_vibration_conserves_energy():
    b = tail_of(length=1.0, base_radius=0.05).blocks(6)
    phi0 = np.linspace(0.05, 0.5, 6)  # large angles: the nonlinear terms matter
    res = tl.simulate_driven(b, tl.HipDrive(frequency_hz=5.0, yaw_amplitude=0.0),
                             damping_ratio=0.0, n_periods=3, phi0=phi0, rtol=1e-10,
                             atol=1e-12, method="DOP853")
    e = tl.chain_energy(b, res.phi, res.dphi)
    assert e[0] > 0
    assert np.abs(e / e[0] - 1).max() < 1e-6


def test_small_drive_reaches_the_linear_steady_state():
    b = tail_of(length=2.0, base_radius=0.12).blocks(8)
    f1 = tl.block_modes(b, 1)[0][0] / (2 * np.pi)
    drive = tl.HipDrive(frequency_hz=0.7 * f1, yaw_amplitude=1e-4, sway_amplitude=1e-4)
    res = tl.simulate_driven(b, drive, damping_ratio=0.2, n_periods=30, samples_per_period=80)
    lin = abs(tl.linear_tip_response(b, drive, damping_ratio=0.2))
    assert res.steady_amplitude(2, drive.frequency_hz) == pytest.approx(lin, rel=5e-3)


def test_large_drive_near_resonance_departs_from_linear_theory():
    b = tail_of(length=2.0, base_radius=0.12).blocks(6)
    f1 = tl.block_modes(b, 1)[0][0] / (2 * np.pi)
    drive = tl.HipDrive(frequency_hz=f1, yaw_amplitude=0.3)
    res = tl.simulate_driven(b, drive, damping_ratio=0.05, n_periods=15, method="DOP853")
    lin = abs(tl.linear_tip_response(b, drive, damping_ratio=0.05))
    # the inextensible tail cannot swing further than its length
    assert res.steady_amplitude(2, f1) < min(lin, 2.0)
    assert res.steady_amplitude(2, f1) < 0.9 * lin


def test_taxon_modes_and_synchrony_table():
    table = pd.DataFrame({"taxon": ["a", "b", "c", "d"], "group": ["biped"] * 2 + ["quadruped"] * 2,
                          "tail_length_m": [1.0, 2.0, 5.0, 8.0], "leg_length_m": [0.5, 1.0, 2.0, 3.0],
                          "tail_radius_m": [0.05, 0.1, 0.2, 0.3]})
    modes, shapes = tl.taxon_modes(table, tail_of(1.0, 1.0), n_blocks=20, n_modes=2)
    assert shapes.shape == (4, 20, 2)
    first = modes[modes["mode"] == 1].set_index("taxon")
    single = tl.block_modes(tail_of(length=5.0, base_radius=0.2).blocks(20), 1)[0][0]
    assert first.loc["c", "frequency_hz"] == pytest.approx(single / (2 * np.pi))
    assert first.loc["c", "leg_frequency_hz"] == pytest.approx(np.sqrt(tl.G / 2.0) / (2 * np.pi))
    sync = tl.synchrony_tests(modes, band=0.2).set_index(["group", "statistic"])
    geo = np.exp(np.log(first.loc[["a", "b"], "ratio"]).mean())
    assert sync.loc[("biped", "geomean_ratio_mode1"), "estimate"] == pytest.approx(geo)
    assert ("all", "welch_log_ratio_biped_vs_quadruped") in sync.index


def test_synchrony_requirements_make_the_first_mode_beat_with_the_legs():
    table = pd.DataFrame({"taxon": ["a", "b", "c"], "group": ["biped"] * 3,
                          "tail_length_m": [1.0, 2.0, 4.0], "leg_length_m": [0.5, 1.0, 2.0],
                          "tail_radius_m": [0.05, 0.1, 0.25]})
    template = tail_of(1.0, 1.0)
    modes, _ = tl.taxon_modes(table, template, n_blocks=16, n_modes=1)
    req = tl.synchrony_requirements(modes, template).set_index("statistic")["estimate"]

    for changed in (replace(template, column_fraction=req["column_fraction_for_synchrony"]),
                    replace(template, e_bone=req["e_effective_pa_for_synchrony"],
                            e_collagen=req["e_effective_pa_for_synchrony"])):
        again, _ = tl.taxon_modes(table, changed, n_blocks=16, n_modes=1)
        assert np.exp(np.log(again["ratio"]).mean()) == pytest.approx(1.0, rel=1e-9)


def test_representative_taxon_has_the_median_leg_of_its_group():
    legs = {"biped": [0.5, 1.0, 4.0], "quadruped": [1.0, 2.0, 3.0, 10.0]}
    table = pd.DataFrame({"taxon": [f"t{i}" for i in range(7)],
                          "group": ["biped"] * 3 + ["quadruped"] * 4,
                          "leg_length_m": legs["biped"] + legs["quadruped"]})
    reps = tl.representative_taxa(table)
    # biped median 1.0; quadruped median 2.5: 3.0 is nearer in log (0.18) than 2.0 (0.22)
    assert table.loc[reps, "leg_length_m"].tolist() == [1.0, 3.0]
