"""Invariants of the exact solution: dt independence, energy, homogeneity,
time shift, and the degenerate dampers (critical, zero)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import halfcar as hc

from ..conftest import SEDAN_A1, SEDAN_A2, SEDAN_MASS, coupled_bilinear_car, corner_car


def energy(res):
    """Kinetic + spring energy (J) relative to static equilibrium, shape (T,)."""
    car = res.vehicle
    qd = np.column_stack([res.front_velocity, res.rear_velocity])
    kinetic = 0.5 * np.einsum("ti,ij,tj->t", qd, car.mass_matrix, qd)
    k = np.array([car.front.stiffness, car.rear.stiffness])
    return kinetic + 0.5 * (res.suspension_deflection ** 2 * k).sum(axis=1)


@pytest.mark.parametrize("road", [hc.Step(0.05, at=0.2), hc.Ramp(0.05, 0.3, at=0.1),
                                  hc.Bump(0.05, 0.6, at=0.4)],
                         ids=["step", "ramp", "bump"])
def test_results_do_not_depend_on_output_step(road):
    car = coupled_bilinear_car(1.2)
    coarse = hc.simulate(car, road, 9.0, 3.0, 0.01)
    fine = hc.simulate(car, road, 9.0, 3.0, 0.00025)
    # 0.1 s is longer than 1/16 of the shortest period: sub-stepped brackets.
    sparse = hc.simulate(car, road, 9.0, 3.0, 0.1)
    for other, stride in ((fine, 40), (sparse, None)):
        if stride is None:
            a, b = coarse.front[::10], other.front
            ar, br = coarse.rear[::10], other.rear
        else:
            a, b = coarse.front, other.front[::stride]
            ar, br = coarse.rear, other.rear[::stride]
        assert np.max(np.abs(a - b)) <= 1e-12 * 0.05
        assert np.max(np.abs(ar - br)) <= 1e-12 * 0.05
        assert len(coarse.events) == len(other.events)
        np.testing.assert_allclose([e.time for e in coarse.events],
                                   [e.time for e in other.events], rtol=0, atol=1e-12)
        np.testing.assert_allclose(coarse.extrema["front"].time,
                                   other.extrema["front"].time, rtol=0, atol=1e-12)


def test_undamped_energy_is_conserved():
    s1 = hc.Suspension(30000.0, hc.Damper.linear(0.0))
    s2 = hc.Suspension(41000.0, hc.Damper.linear(0.0))
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, s1, s2, dynamic_index=0.8)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 20.0, 1e-3)
    after = res.t >= car.wheelbase / 10.0
    e = energy(res)[after]
    # Round-off of the exact map only: ~1e-16 per step over 20 000 steps.
    assert np.ptp(e) <= 1e-11 * e.mean()


def test_dissipated_energy_equals_damper_work():
    import scipy.integrate as scipy_integrate
    car = coupled_bilinear_car(0.9)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 4.0, 1e-4)
    # After the last jump the road is still: dE/dt = -sum(F_damper w).
    after = res.t >= car.wheelbase / 10.0
    e = energy(res)[after]
    power = (res.damper_force * res.damper_velocity).sum(axis=1)[after]
    work = scipy_integrate.simpson(power, x=res.t[after])
    # Simpson on a 0.1 ms grid of a smooth (C1 at switches) integrand: 1e-8.
    assert e[0] - e[-1] == pytest.approx(work, rel=1e-8)


@settings(max_examples=25, deadline=None)
@given(height=st.floats(1e-4, 0.5), c_ext=st.floats(200.0, 4000.0),
       ratio=st.floats(0.0, 1.0), di=st.floats(0.6, 1.4))
def test_response_scales_with_step_height(height, c_ext, ratio, di):
    # Positive homogeneity of a bilinear system: x(t; a h) = a x(t; h), a > 0.
    d = hc.Damper(c_ext, ratio * c_ext)
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, hc.Suspension(30000.0, d),
                     hc.Suspension(35000.0, d), dynamic_index=di)
    unit = hc.simulate(car, hc.Step(1.0), 9.0, 2.0, 2e-3)
    scaled = hc.simulate(car, hc.Step(height), 9.0, 2.0, 2e-3)
    assert np.max(np.abs(scaled.front - height * unit.front)) <= 1e-12 * height
    assert np.max(np.abs(scaled.rear - height * unit.rear)) <= 1e-12 * height
    np.testing.assert_allclose([e.time for e in scaled.events],
                               [e.time for e in unit.events], rtol=0, atol=1e-11)


def test_time_shift_invariance():
    car = coupled_bilinear_car(1.1)
    speed = 10.0
    base = hc.simulate(car, hc.Step(0.05), speed, 3.0, 1e-3)
    shifted = hc.simulate(car, hc.Step(0.05, at=0.5), speed, 3.05, 1e-3)
    lag = 50  # 0.5 m at 10 m/s = 0.05 s = 50 steps
    assert np.max(np.abs(shifted.front[lag:] - base.front[:len(shifted.t) - lag])) <= 1e-13
    np.testing.assert_allclose([e.time - 0.05 for e in shifted.events],
                               [e.time for e in base.events], rtol=0, atol=1e-12)


def test_critical_damping_defective_matrix():
    # zeta = 1: a double eigenvalue; x = h [1 - e^{-wt} (1 - w t)] with the
    # impulse 2 w h included.
    car = corner_car(1.0, 1.2, 1.0, 1.0, compression_ratio=1.0)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 3.0, 1e-3)
    w = 2 * math.pi
    exact = 0.05 * (1 - np.exp(-w * res.t) * (1 - w * res.t))
    assert np.max(np.abs(res.front - exact)) <= 1e-12


def test_critical_ideal_damper_has_no_peaks_before_switch():
    car = corner_car(1.0, 1.2, 1.0, 1.0, compression_ratio=0.0)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 3.0, 1e-3)
    w = 2 * math.pi
    # From rest, critically damped: x = h [1 - e^{-wt}(1 + w t)], never overshoots.
    exact = 0.05 * (1 - np.exp(-w * res.t) * (1 + w * res.t))
    assert np.max(np.abs(res.front - exact)) <= 1e-12
    assert len(res.extrema["front"]) == 0


def test_zero_damping():
    car = corner_car(1.0, 1.2, 0.0, 0.0, compression_ratio=1.0)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 5.0, 1e-3)
    exact = 0.05 * (1 - np.cos(2 * math.pi * res.t))
    assert np.max(np.abs(res.front - exact)) <= 1e-13
    np.testing.assert_allclose(res.extrema["front"].time[:4], [0.5, 1.0, 1.5, 2.0],
                               rtol=1e-13)


@pytest.mark.parametrize("stiff", [1e3, 1e8])
def test_very_soft_and_very_stiff_springs(stiff):
    s = hc.Suspension(stiff, hc.Damper(0.1 * math.sqrt(stiff * 800), 0.0))
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, s, s, dynamic_index=1.0)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 1.0, 1e-3)
    m_f = car.front_mass
    w = math.sqrt(stiff / m_f)
    zeta = car.front_damping_ratio
    t1 = math.pi / (w * math.sqrt(1 - zeta ** 2))
    if t1 < 1.0:
        assert res.extrema["front"].time[0] == pytest.approx(t1, rel=1e-10)
    # Equation of motion holds at every output point.
    check_equation_of_motion(res)


def check_equation_of_motion(res):
    car = res.vehicle
    qdd = np.column_stack([res.front_acceleration, res.rear_acceleration])
    k = np.array([car.front.stiffness, car.rear.stiffness])
    force = res.damper_force + res.suspension_deflection * k
    residual = qdd @ car.mass_matrix.T + force
    scale = np.abs(force).max() + 1e-300
    assert np.max(np.abs(residual)) <= 1e-10 * scale


def test_outputs_satisfy_equation_of_motion():
    res = hc.simulate(coupled_bilinear_car(0.8), hc.Bump(0.05, 0.5), 7.0, 3.0, 1e-3)
    check_equation_of_motion(res)
    np.testing.assert_allclose(res.pitch, (res.rear - res.front) / res.vehicle.wheelbase)
    np.testing.assert_allclose(res.bounce, res.heave_at(res.vehicle.a1), rtol=0, atol=1e-17)


@settings(max_examples=15, deadline=None)
@given(di=st.floats(0.6, 1.4), c_ext=st.floats(500.0, 5000.0), ratio=st.floats(0.0, 1.0),
       k_ratio=st.floats(0.6, 2.0), speed=st.floats(3.0, 40.0))
def test_dt_independence_on_random_designs(di, c_ext, ratio, k_ratio, speed):
    # Exact propagation: results at common times agree to round-off for any
    # design and output step (here 1 ms against 4 ms).
    d = hc.Damper(c_ext, ratio * c_ext)
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, hc.Suspension(30000.0, d),
                     hc.Suspension(30000.0 * k_ratio, d), dynamic_index=di)
    fine = hc.simulate(car, hc.Step(0.05, at=0.3), speed, 2.0, 1e-3)
    coarse = hc.simulate(car, hc.Step(0.05, at=0.3), speed, 2.0, 4e-3)
    assert np.max(np.abs(fine.front[::4] - coarse.front)) <= 1e-12 * 0.05
    assert np.max(np.abs(fine.rear[::4] - coarse.rear)) <= 1e-12 * 0.05
    assert len(fine.events) == len(coarse.events)
