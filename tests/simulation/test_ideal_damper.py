"""Ideal nonlinear damper on the decoupled car: the paper's three peaks.

Oracle: DESIGN.md §3 closed form (each half-cycle is linear: damped in
extension, undamped in compression). Tolerance 1e-10 relative.
"""

import math

import numpy as np
import pytest

import halfcar as hc

from ..conftest import corner_car, ideal_peaks

ZETAS = [0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95]


@pytest.mark.parametrize("zeta", ZETAS)
def test_three_peaks_of_each_corner(zeta):
    car = corner_car(front_frequency=1.0, rear_frequency=1.3, front_zeta=zeta,
                     rear_zeta=zeta, compression_ratio=0.0)
    speed = 28.0 / 3.6
    tau = car.wheelbase / speed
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
    # The spring is compressed by h: acceleration k h / m_f upward.
    assert res.front_acceleration[0] == pytest.approx(
        sedan.front.stiffness * 0.05 / sedan.front_mass, rel=1e-14)


def test_decoupled_rear_untouched_until_its_step(sedan):
    speed = 10.0
    res = hc.simulate(sedan, hc.Step(0.05), speed, 1.0, 1e-3)
    before = res.t < sedan.wheelbase / speed
    assert np.all(res.rear[before] == 0.0)
