"""Invariants of the exact solution: dt independence, energy, homogeneity,
time shift, the degenerate dampers (critical, zero), Newton's law with the
test's own inertia, and the outputs as derivatives of one another.

Energies, forces and road inputs are computed here from the plain numbers of
each car (tests/oracles/first_principles.py: the mass matrix by the
rigid-body transformation, the road from its points with the rear
(a1 + a2) / v late, the bilinear damper law), never from halfcar's Vehicle
or its force outputs.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import halfcar as hc

from ..conftest import SEDAN_A1, SEDAN_A2, SEDAN_MASS, coupled_bilinear_car, corner_car
from ..oracles import first_principles as fp

# The coupled bilinear car of conftest.coupled_bilinear_car, as plain numbers.
BILINEAR_K, BILINEAR_EXT, BILINEAR_COMP = (30000.0, 36000.0), (2400.0, 2100.0), (800.0, 700.0)


def energy(res, mass, a1, a2, r2, k, road):
    """Kinetic + spring energy (J) relative to static equilibrium, shape (T,).

    From first principles: the mass matrix by the rigid-body transformation
    with ``I = m r2``, the springs ``k`` (N/m, front and rear) on ``x - y``,
    ``road`` the road heights (m) written by the test, shape (2,) or (T, 2).
    Nothing is read from halfcar's Vehicle, so a wrong inertia in halfcar
    shows as energy that is not conserved.
    """
    qd = np.column_stack([res.front_velocity, res.rear_velocity])
    kinetic = 0.5 * np.einsum("ti,ij,tj->t", qd, fp.body_mass_matrix(mass, a1, a2, r2), qd)
    d = np.column_stack([res.front, res.rear]) - np.asarray(road, float)
    return kinetic + 0.5 * (d ** 2 * np.asarray(k, float)).sum(axis=1)


def newton_residual(res, mass, a1, a2, r2, k, c_ext, c_comp, profile):
    """``M x'' + k (x - y) + D(x' - y')`` (N) at every output, shape (T, 2),
    and the force scale (N).

    Every ingredient from the test: ``M`` by the rigid-body transformation,
    the road ``y`` and its rate from the profile's own points (the rear
    ``(a1 + a2) / v`` late), the bilinear damper law ``D``. halfcar supplies
    only its outputs x, x', x''.
    """
    y, yd = fp.road_heights(*profile, res.speed, a1, a2, res.t)
    x = np.column_stack([res.front, res.rear])
    xd = np.column_stack([res.front_velocity, res.rear_velocity])
    xdd = np.column_stack([res.front_acceleration, res.rear_acceleration])
    force = np.column_stack([
        k[i] * (x[:, i] - y[:, i])
        + fp.bilinear_damper_force(xd[:, i] - yd[:, i], c_ext[i], c_comp[i])
        for i in range(2)])
    inertia = xdd @ fp.body_mass_matrix(mass, a1, a2, r2).T
    return inertia + force, np.abs(force).max()


def assert_derivative(f, fprime, dt, smooth, what):
    """Central differences of ``f`` against ``fprime`` where ``smooth``.

    Tolerance: the truncation error of the central difference,
    ``dt^2 / 6 max|f'''|``, with ``max|f'''|`` taken as twice the largest
    second difference of ``fprime`` over the same samples (its own O(dt^2)
    estimate), plus round-off, 1e-12 of ``max|fprime|``. Returns the error
    relative to ``max|fprime|``.
    """
    inner = smooth[1:-1]
    fd = fp.central_difference(f, dt)[inner]
    ref = np.asarray(fprime, float)[1:-1][inner]
    jerk = np.max(np.abs(fp.second_difference(fprime, dt)[inner]))
    scale = np.max(np.abs(ref))
    tol = dt ** 2 / 6.0 * 2.0 * jerk + 1e-12 * scale
    err = np.max(np.abs(fd - ref))
    assert err <= tol, f"{what}: {err:.3g} > {tol:.3g}"
    return err / scale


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
    after = res.t >= (SEDAN_A1 + SEDAN_A2) / 10.0
    e = energy(res, SEDAN_MASS, SEDAN_A1, SEDAN_A2, 0.8 * SEDAN_A1 * SEDAN_A2,
               (30000.0, 41000.0), (0.05, 0.05))[after]
    # Round-off of the exact map only: ~1e-16 per step over 20 000 steps.
    assert np.ptp(e) <= 1e-11 * e.mean()


def test_dissipated_energy_equals_damper_work():
    import scipy.integrate as scipy_integrate
    car = coupled_bilinear_car(0.9)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 4.0, 1e-4)
    # After the last jump the road is still (y = h, y' = 0): dE/dt = -sum D(x') x',
    # the energy and the damper law both from the test's own numbers.
    after = res.t >= (SEDAN_A1 + SEDAN_A2) / 10.0
    e = energy(res, SEDAN_MASS, SEDAN_A1, SEDAN_A2, 0.9 * SEDAN_A1 * SEDAN_A2, BILINEAR_K,
               (0.05, 0.05))[after]
    w = np.column_stack([res.front_velocity, res.rear_velocity])
    power = sum(fp.bilinear_damper_force(w[:, i], BILINEAR_EXT[i], BILINEAR_COMP[i]) * w[:, i]
                for i in range(2))[after]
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


@pytest.mark.parametrize("stiff, duration", [(1e3, 4.0), (1e8, 0.5)])
def test_very_soft_and_very_stiff_springs(stiff, duration):
    """First peak of the decoupled ideal-damper corner at pi / wd (1e-10
    relative; each run lasts past it), and Newton's law with the test's own
    mass matrix and forces at every output (1e-12 of the largest force:
    round-off, observed ~1e-15)."""
    c = 0.1 * math.sqrt(stiff * 800)
    s = hc.Suspension(stiff, hc.Damper(c, 0.0))
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, s, s, dynamic_index=1.0)
    res = hc.simulate(car, hc.Step(0.05), 10.0, duration, 1e-3)
    m_f, _ = fp.corner_masses(SEDAN_MASS, SEDAN_A1, SEDAN_A2)
    w = math.sqrt(stiff / m_f)
    zeta = c / (2.0 * math.sqrt(stiff * m_f))
    t1 = math.pi / (w * math.sqrt(1 - zeta ** 2))
    assert t1 < 0.8 * duration  # the peak is inside the run: asserted, never skipped
    assert res.extrema["front"].time[0] == pytest.approx(t1, rel=1e-10)
    residual, scale = newton_residual(res, SEDAN_MASS, SEDAN_A1, SEDAN_A2, SEDAN_A1 * SEDAN_A2,
                                      (stiff, stiff), (c, c), (0.0, 0.0),
                                      fp.step_profile(0.05))
    assert np.max(np.abs(residual)) <= 1e-12 * scale


# A ramp up and a step down later: smooth pieces, kinks, a jump, switches.
DERIVATIVE_PROFILE = ([0.0, 0.3, 0.8, 2.0, 2.0, 6.0], [0.0, 0.0, 0.05, 0.05, 0.02, 0.02])


@pytest.mark.parametrize("dynamic_index", [0.8, 1.0, 1.25])
def test_outputs_satisfy_newton_with_first_principles_inertia(dynamic_index):
    """Newton and Euler for the body with the test's own mass matrix (the
    rigid-body transformation, I = m DI a1 a2), road (the rear (a1 + a2) / v
    late) and damper law: ``M x'' + k (x - y) + D(x' - y') = 0`` at every
    output, to 1e-12 of the largest force (round-off of an exact solution,
    observed ~1e-15).
    A wrong pitch inertia, wheelbase delay or damper law in halfcar breaks it."""
    res = hc.simulate(coupled_bilinear_car(dynamic_index), hc.Profile(*DERIVATIVE_PROFILE),
                      7.0, 3.0, 1e-3)
    residual, scale = newton_residual(res, SEDAN_MASS, SEDAN_A1, SEDAN_A2,
                                      dynamic_index * SEDAN_A1 * SEDAN_A2, BILINEAR_K,
                                      BILINEAR_EXT, BILINEAR_COMP, DERIVATIVE_PROFILE)
    assert np.max(np.abs(residual)) <= 1e-12 * scale


def test_outputs_are_derivatives_of_one_another():
    """Velocities are the rates of the heaves and accelerations the rates of
    the velocities, by central differences of the outputs themselves (dt =
    1e-4 s), away from switches and road breakpoints (where a derivative
    jumps); the tolerance is the difference's own truncation error
    (:func:`assert_derivative`), below 1e-6 of each rate's scale here. The
    same for the derived pitch and bounce: ``pitch`` against the pitch rate
    ``(x2' - x1') / l`` and that against ``pitch_acceleration`` (so a wrong
    sign of either shows), and likewise at the centre of gravity."""
    dt = 1e-4
    res = hc.simulate(coupled_bilinear_car(0.8), hc.Profile(*DERIVATIVE_PROFILE), 7.0, 3.0, dt)
    times, _ = fp.road_in_time(*DERIVATIVE_PROFILE, 7.0, SEDAN_A1, SEDAN_A2)
    smooth = fp.away_from(res.t, [e.time for e in res.events] + list(np.concatenate(times)), dt)
    assert smooth.mean() > 0.95
    l = SEDAN_A1 + SEDAN_A2
    rate = lambda a, b: (b - a) / l                        # noqa: E731
    at_cg = lambda a, b: (SEDAN_A2 * a + SEDAN_A1 * b) / l  # noqa: E731
    pitch_rate = rate(res.front_velocity, res.rear_velocity)
    bounce_rate = at_cg(res.front_velocity, res.rear_velocity)
    errors = [
        assert_derivative(res.front, res.front_velocity, dt, smooth, "front x -> x'"),
        assert_derivative(res.rear, res.rear_velocity, dt, smooth, "rear x -> x'"),
        assert_derivative(res.front_velocity, res.front_acceleration, dt, smooth,
                          "front x' -> x''"),
        assert_derivative(res.rear_velocity, res.rear_acceleration, dt, smooth,
                          "rear x' -> x''"),
        assert_derivative(res.pitch, pitch_rate, dt, smooth, "pitch -> pitch rate"),
        assert_derivative(pitch_rate, res.pitch_acceleration, dt, smooth,
                          "pitch rate -> pitch_acceleration"),
        assert_derivative(res.bounce, bounce_rate, dt, smooth, "bounce -> bounce rate"),
        assert_derivative(bounce_rate, res.bounce_acceleration, dt, smooth,
                          "bounce rate -> bounce_acceleration"),
    ]
    assert max(errors) <= 1e-6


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
