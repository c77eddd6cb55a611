"""Linear dampers: the step's damper impulse, and python-control on a ramp.

Every expected value comes from the plain numbers of the car (mass, a1, a2,
dynamic index, corner frequencies and damping ratios) through
tests/oracles/first_principles.py: the corner masses by statics, the
stiffness and damping from the ride frequency, the mass matrix by the
rigid-body transformation and the road inputs with the delay (a1 + a2) / v;
nothing is read back from halfcar's Vehicle or from its road outputs.
"""

import math

import numpy as np
import pytest

import halfcar as hc

from ..conftest import SEDAN_A1 as A1, SEDAN_A2 as A2, SEDAN_MASS as MASS, corner_car
from ..oracles import first_principles as fp

MF, MR = fp.corner_masses(MASS, A1, A2)


def linear_step_response(t, h, omega, zeta):
    """Step response of m x'' + c x' + k x = c y' + k y, with the impulse.

    x(0+) = 0, x'(0+) = c h / m = 2 zeta omega h.
    """
    wd = omega * math.sqrt(1 - zeta ** 2)
    return h * (1 - np.exp(-zeta * omega * t)
                * (np.cos(wd * t) - zeta * omega / wd * np.sin(wd * t)))


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.5, 0.9])
def test_step_with_damper_impulse(zeta):
    """Decoupled car (DI = 1): each corner is the closed form; 1e-10 h. The
    rear starts (a1 + a2) / v after the front and not a sample earlier."""
    h = 0.05
    car = corner_car(1.0, 1.25, zeta, zeta, compression_ratio=1.0)
    _, c_front, _ = fp.corner_from_ride(1.0, zeta, MF)
    speed = 12.0
    tau = (A1 + A2) / speed
    res = hc.simulate(car, hc.Step(h), speed, 4.0, 1e-3)
    # The impulse c h / m_f at t = 0 (docs/model.md §5).
    assert res.front_velocity[0] == pytest.approx(c_front * h / MF, rel=1e-14)
    front = linear_step_response(res.t, h, 2 * math.pi, zeta)
    assert np.max(np.abs(res.front - front)) <= 1e-10 * h
    after = res.t >= tau
    rear = linear_step_response(res.t[after] - tau, h, 2 * math.pi * 1.25, zeta)
    assert np.max(np.abs(res.rear[after] - rear)) <= 1e-10 * h
    assert np.all(res.rear[~after] == 0.0)


def test_downward_step_uses_extension_coefficient():
    # A downward step extends the damper: impulse -c_ext h / m_f (to 1e-14).
    car = corner_car(compression_ratio=0.25)
    _, c_ext, c_comp = fp.corner_from_ride(1.0, 0.5, MF, compression_ratio=0.25)
    res = hc.simulate(car, hc.Step(-0.05), 10.0, 0.5, 1e-3)
    assert res.front_velocity[0] == pytest.approx(-c_ext * 0.05 / MF, rel=1e-14)
    up = hc.simulate(car, hc.Step(0.05), 10.0, 0.5, 1e-3)
    assert up.front_velocity[0] == pytest.approx(c_comp * 0.05 / MF, rel=1e-14)


@pytest.mark.parametrize("dynamic_index", [1.0, 0.8, 1.25])
def test_ramp_against_python_control(dynamic_index):
    """The coupled linear car is an LTI system: python-control's exact
    discretisation of it (first-order hold on inputs linear between the
    samples) matches to 1e-9 of the ramp height."""
    import control  # the test extra installs python-control: an oracle must not be skipped
    f1, f2, z1, z2 = 1.1, 1.3, 0.35, 0.4
    car = corner_car(f1, f2, z1, z2, compression_ratio=1.0, dynamic_index=dynamic_index)
    dt = 1e-3
    speed = 10.0          # tau = 0.26 s: every breakpoint on the time grid
    height, length, at = 0.04, 1.0, 0.5
    res = hc.simulate(car, hc.Ramp(height, length, at=at), speed, 3.0, dt)
    # State [q, p] with p = M q' - C y has no y' input:
    #   q' = M^-1 (p + C y),  p' = -K q + K y - C q'.
    M = fp.body_mass_matrix(MASS, A1, A2, dynamic_index * A1 * A2)
    Mi = np.linalg.inv(M)
    (k1, c1, _), (k2, c2, _) = fp.corner_from_ride(f1, z1, MF), fp.corner_from_ride(f2, z2, MR)
    K = np.diag([k1, k2])
    C = np.diag([c1, c2])
    A = np.block([[np.zeros((2, 2)), Mi], [-K, -C @ Mi]])
    B = np.block([[Mi @ C], [K - C @ Mi @ C]])
    Cout = np.block([[np.eye(2), np.zeros((2, 2))]])
    sys = control.ss(A, B, Cout, np.zeros((2, 2)))
    y, _ = fp.road_heights(*fp.ramp_profile(height, length, at), speed, A1, A2, res.t)
    out = control.forced_response(sys, T=res.t, U=y.T)
    q = np.asarray(out.outputs)
    assert np.max(np.abs(res.front - q[0])) <= 1e-9 * height
    assert np.max(np.abs(res.rear - q[1])) <= 1e-9 * height
