"""Ideal nonlinear damper on the decoupled car: the paper's three peaks.

Oracle: docs/metrics.md §5 closed form (each half-cycle is linear: damped in
extension, undamped in compression). Tolerance 1e-10 relative. The car's
numbers (corner masses, stiffnesses, the wheelbase delay (a1 + a2) / v, the
pitch inertia m DI a1 a2) come from tests/oracles/first_principles.py, never
from halfcar's Vehicle.
"""

import math

import numpy as np
import pytest

import halfcar as hc

from ..conftest import SEDAN_A1 as A1, SEDAN_A2 as A2, SEDAN_MASS as MASS
from ..conftest import corner_car, ideal_peaks
from ..oracles import first_principles as fp

MF, MR = fp.corner_masses(MASS, A1, A2)

ZETAS = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95]


@pytest.mark.parametrize("zeta", ZETAS)
def test_three_peaks_of_each_corner(zeta):
    car = corner_car(front_frequency=1.0, rear_frequency=1.3, front_zeta=zeta,
                     rear_zeta=zeta, compression_ratio=0.0)
    speed = 28.0 / 3.6
    tau = (A1 + A2) / speed
    res = hc.simulate(car, hc.Step(1.0), speed, 6.0, 1e-3)
    for name, freq, delay in (("front", 1.0, 0.0), ("rear", 1.3, tau)):
        times, heights = ideal_peaks(zeta, 2 * math.pi * freq)
        ex = res.extrema[name]
        np.testing.assert_allclose(ex.time[:3], times + delay, rtol=1e-10)
        np.testing.assert_allclose(ex.value[:3], heights, rtol=1e-10)
        np.testing.assert_array_equal(ex.kind[:3], [1, -1, 1])


def test_switches_sit_on_the_peaks(sedan):
    # With y' = 0 after the step, w = x': each switch is an extremum.
    res = hc.simulate(sedan, hc.Step(0.05), 10.0, 4.0, 1e-3)
    front = [e for e in res.events if e.axle == "front"]
    times, _ = ideal_peaks(0.5, 2 * math.pi)
    np.testing.assert_allclose([e.time for e in front[:3]], times, rtol=1e-12)
    assert [e.branch for e in front[:3]] == ["compression", "extension", "compression"]
    np.testing.assert_allclose([e.time for e in front],
                               res.extrema["front"].time[:len(front)], rtol=1e-13)


def test_no_impulse_motion_starts_at_rest(sedan):
    res = hc.simulate(sedan, hc.Step(0.05), 10.0, 1.0, 1e-3)
    assert res.front_velocity[0] == 0.0
    assert res.front[0] == 0.0
    # The spring is compressed by h: acceleration k h / m_f upward (1e-14).
    k1, _, _ = fp.corner_from_ride(1.0, 0.5, MF)
    assert res.front_acceleration[0] == pytest.approx(k1 * 0.05 / MF, rel=1e-14)


def test_decoupled_rear_untouched_until_its_step(sedan):
    speed = 10.0
    res = hc.simulate(sedan, hc.Step(0.05), speed, 1.0, 1e-3)
    before = res.t < (A1 + A2) / speed
    assert np.all(res.rear[before] == 0.0)
    assert np.any(res.rear[~before] != 0.0)


@pytest.mark.parametrize("dynamic_index", [0.8, 1.0, 1.25])
def test_front_step_pitches_the_nose_up(dynamic_index):
    """Physical sign of pitch (positive nose down, ``(x2 - x1) / l``, as
    halfcar/simulation/result.py documents) and its acceleration.

    An upward step under the front wheel with an ideal damper passes no
    impulse: at t = 0+ the car is at rest and only the front spring pushes,
    ``P1 = k1 h`` up at the front axle. Newton and Euler about the centre of
    gravity: ``z'' = P1 / m``, ``theta'' = -a1 P1 / (m r^2)`` with
    ``r^2 = DI a1 a2``: the nose is thrown up (theta'' < 0). To 1e-12
    relative; and while only the front has climbed, the pitch is negative.
    """
    k1, c1, _ = fp.corner_from_ride(1.0, 0.5, MF)
    k2, c2, _ = fp.corner_from_ride(1.2, 0.5, MR)
    car = hc.Vehicle(MASS, A1, A2, hc.Suspension(k1, hc.Damper.ideal(c1)),
                     hc.Suspension(k2, hc.Damper.ideal(c2)), dynamic_index=dynamic_index)
    h, speed = 0.05, 10.0
    res = hc.simulate(car, hc.Step(h), speed, 0.4, 1e-3)
    r2 = dynamic_index * A1 * A2
    p1 = k1 * h
    assert res.pitch_acceleration[0] == pytest.approx(-A1 * p1 / (MASS * r2), rel=1e-12)
    assert res.bounce_acceleration[0] == pytest.approx(p1 / MASS, rel=1e-12)
    a_front, a_rear = fp.rigid_body_accelerations(MASS, A1, A2, r2, p1, 0.0)
    assert res.front_acceleration[0] == pytest.approx(a_front, rel=1e-12)
    assert res.rear_acceleration[0] == pytest.approx(a_rear, rel=1e-12, abs=1e-12 * a_front)
    # Before the rear wheel reaches the step (l / v = 0.26 s) the front is
    # up more than the rear: nose up, pitch < 0, by its definition.
    early = (res.t > 0.0) & (res.t < 0.2)
    assert np.all(res.front[early] > res.rear[early])
    np.testing.assert_allclose(res.pitch, (res.rear - res.front) / (A1 + A2), rtol=1e-15,
                               atol=1e-18)
    assert np.all(res.pitch[early] < 0.0)
    np.testing.assert_allclose(res.bounce, (A2 * res.front + A1 * res.rear) / (A1 + A2),
                               rtol=1e-15, atol=1e-18)
