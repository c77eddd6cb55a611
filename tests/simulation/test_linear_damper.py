"""Linear dampers: the step's damper impulse, and python-control on a ramp."""

import math

import numpy as np
import pytest

import halfcar as hc

from ..conftest import corner_car


def linear_step_response(t, h, omega, zeta):
    """Step response of m x'' + c x' + k x = c y' + k y, with the impulse.

    x(0+) = 0, x'(0+) = c h / m = 2 zeta omega h.
    """
    wd = omega * math.sqrt(1 - zeta ** 2)
    return h * (1 - np.exp(-zeta * omega * t)
                * (np.cos(wd * t) - zeta * omega / wd * np.sin(wd * t)))


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.5, 0.9])
def test_step_with_damper_impulse(zeta):
    h = 0.05
    car = corner_car(1.0, 1.25, zeta, zeta, compression_ratio=1.0)
    speed = 12.0
    tau = car.wheelbase / speed
    res = hc.simulate(car, hc.Step(h), speed, 4.0, 1e-3)
    # The impulse c h / m_f at t = 0 (DESIGN.md §2).
    assert res.front_velocity[0] == pytest.approx(
        car.front.damper.extension * h / car.front_mass, rel=1e-14)
    front = linear_step_response(res.t, h, 2 * math.pi, zeta)
    assert np.max(np.abs(res.front - front)) <= 1e-10 * h
    after = res.t >= tau
    rear = linear_step_response(res.t[after] - tau, h, 2 * math.pi * 1.25, zeta)
    assert np.max(np.abs(res.rear[after] - rear)) <= 1e-10 * h
    assert np.all(res.rear[~after] == 0.0)


def test_downward_step_uses_extension_coefficient():
    # A downward step extends the damper: impulse -c_ext h / m_f.
    car = corner_car(compression_ratio=0.25)
    res = hc.simulate(car, hc.Step(-0.05), 10.0, 0.5, 1e-3)
    assert res.front_velocity[0] == pytest.approx(
        -car.front.damper.extension * 0.05 / car.front_mass, rel=1e-14)
    up = hc.simulate(car, hc.Step(0.05), 10.0, 0.5, 1e-3)
    assert up.front_velocity[0] == pytest.approx(
        car.front.damper.compression * 0.05 / car.front_mass, rel=1e-14)


@pytest.mark.parametrize("dynamic_index", [1.0, 0.8, 1.25])
def test_ramp_against_python_control(dynamic_index):
    import control  # the test extra installs python-control: an oracle must not be skipped
    car = corner_car(1.1, 1.3, 0.35, 0.4, compression_ratio=1.0,
                     dynamic_index=dynamic_index)
    dt = 1e-3
    speed = 10.0          # tau = 0.26 s: every breakpoint on the time grid
    road = hc.Ramp(0.04, 1.0, at=0.5)
    res = hc.simulate(car, road, speed, 3.0, dt)
    # State [q, p] with p = M q' - C y has no y' input:
    #   q' = M^-1 (p + C y),  p' = -K q + K y - C q'.
    M = car.mass_matrix
    Mi = np.linalg.inv(M)
    K = car.stiffness_matrix
    C = np.diag([car.front.damper.extension, car.rear.damper.extension])
    A = np.block([[np.zeros((2, 2)), Mi], [-K, -C @ Mi]])
    B = np.block([[Mi @ C], [K - C @ Mi @ C]])
    Cout = np.block([[np.eye(2), np.zeros((2, 2))]])
    sys = control.ss(A, B, Cout, np.zeros((2, 2)))
    y = np.vstack([res.road_front, res.road_rear])
    out = control.forced_response(sys, T=res.t, U=y)
    q = np.asarray(out.outputs)
    assert np.max(np.abs(res.front - q[0])) <= 1e-9 * 0.04
    assert np.max(np.abs(res.rear - q[1])) <= 1e-9 * 0.04
