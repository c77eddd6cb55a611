"""Multi-slope dampers and bump stops: exact piecewise-linear elements.

Expected values from the test's own numbers: the corner mass m a2 / l by
statics, the bump stop's law and energy, the wheelbase delay (a1 + a2) / v
(tests/oracles/first_principles.py); never from halfcar's Vehicle.
"""


import numpy as np
import pytest
from scipy.integrate import solve_ivp

import halfcar as hc

from ..oracles import first_principles as fp
from .test_invariants import energy

MASS, A1, A2 = 1500.0, 1.144, 1.456
MF, MR = fp.corner_masses(MASS, A1, A2)


def decoupled(front, rear):
    return hc.Vehicle(MASS, A1, A2, front, rear, dynamic_index=1.0)


def corner_reference(m, k, force, ramp_height, ramp_time, t_eval, knees):
    """solve_ivp (DOP853, rtol 1e-12) of m x'' + F(x' - y') + k (x - y) = 0 on
    a ramp y = h min(t / T, 1), restarted at the ramp's end and at every knee."""
    def y(t):
        return ramp_height * min(t / ramp_time, 1.0), (ramp_height / ramp_time if t < ramp_time else 0.0)

    def rhs(t, s):
        yy, yd = y(t)
        return [s[1], -(force(s[1] - yd) + k * (s[0] - yy)) / m]

    def make(knee):
        ev = lambda t, s: s[1] - y(t)[1] - knee
        ev.terminal = True
        return ev

    t, state, out = 0.0, [0.0, 0.0], []
    t_end = t_eval[-1]
    stops = [ramp_time, t_end]
    while t < t_end:
        stop = min(x for x in stops if x > t + 1e-15)
        events = [make(kn) for kn in knees]
        sol = solve_ivp(rhs, (t, stop), state, method="DOP853", rtol=1e-12, atol=1e-15,
                        events=events, dense_output=True)
        t_new = sol.t[-1]
        if sol.status == 1:   # a knee: step past it a hair so it does not refire
            t_new = min(t_new + 1e-12, stop)
        mask = (t_eval >= t) & (t_eval <= t_new)
        out.append((t_eval[mask], sol.sol(t_eval[mask])[0]))
        state = sol.sol(t_new)
        t = t_new
    times = np.concatenate([o[0] for o in out])
    values = np.concatenate([o[1] for o in out])
    _, first = np.unique(times, return_index=True)
    return values[first]


def multi_slope_force(w):
    """The test's own law of MultiSlopeDamper((4000, 1200), (0.08,), (1800, 600),
    (0.05,)): extension 4000 N s/m up to 0.08 m/s, 1200 beyond; compression
    1800 down to -0.05 m/s, 600 beyond; continuous, zero at rest."""
    w = np.asarray(w, float)
    ext = np.where(w <= 0.08, 4000.0 * w, 4000.0 * 0.08 + 1200.0 * (w - 0.08))
    comp = np.where(w >= -0.05, 1800.0 * w, -1800.0 * 0.05 + 600.0 * (w + 0.05))
    return np.where(w > 0.0, ext, comp)


def test_multi_slope_damper_against_solve_ivp():
    """The decoupled front corner against solve_ivp with the law coded here:
    1e-8 of the ramp height; the output force follows that law (1e-12)."""
    damper = hc.MultiSlopeDamper((4000.0, 1200.0), (0.08,), (1800.0, 600.0), (0.05,))
    k = 33000.0
    car = decoupled(hc.Suspension(k, damper), hc.Suspension(k, damper))
    speed, h, length = 10.0, 0.08, 0.6        # ramp: 0.06 s, w reaches past both knees
    res = hc.simulate(car, hc.Ramp(h, length), speed, 3.0, 1e-3)
    ref = corner_reference(MF, k, multi_slope_force, h, length / speed, res.t,
                           (-0.05, 0.0, 0.08))
    assert np.max(np.abs(res.front - ref)) <= 1e-8 * h
    branches = {e.branch for e in res.events if e.axle == "front"}
    assert {"compression 2", "extension 2"} <= branches   # both knees crossed
    # Force continuity through the knees: the output force follows the law,
    # at the damper velocity x' - y' from the test's own road.
    _, yd = fp.road_heights(*fp.ramp_profile(h, length), speed, A1, A2, res.t)
    w = res.front_velocity - yd[:, 0]
    np.testing.assert_allclose(res.damper_velocity[:, 0], w, rtol=0, atol=1e-15)
    np.testing.assert_allclose(res.damper_force[:, 0], multi_slope_force(w),
                               rtol=1e-12, atol=1e-9)


def test_multi_slope_reduces_to_bilinear():
    bil = hc.Damper(3000.0, 1000.0)
    multi = hc.MultiSlopeDamper((3000.0, 3000.0), (0.1,), (1000.0, 1000.0), (0.1,))
    k = 30000.0
    a = hc.simulate(decoupled(hc.Suspension(k, bil), hc.Suspension(k, bil)),
                    hc.Bump(0.05, 0.5), 8.0, 3.0, 1e-3)
    b = hc.simulate(decoupled(hc.Suspension(k, multi), hc.Suspension(k, multi)),
                    hc.Bump(0.05, 0.5), 8.0, 3.0, 1e-3)
    assert np.max(np.abs(a.front - b.front)) <= 1e-13


def test_bump_stop_conserves_energy_and_engages_past_its_travel():
    stop = hc.BumpStop(compression_travel=0.02, stiffness=2.0e5, extension_travel=0.03)
    s = hc.Suspension(30000.0, hc.Damper.linear(0.0), bump_stop=stop)
    car = decoupled(s, s)
    res = hc.simulate(car, hc.Step(0.06), 10.0, 4.0, 1e-4)
    y, _ = fp.road_heights(*fp.step_profile(0.06), 10.0, A1, A2, res.t)
    d = np.column_stack([res.front, res.rear]) - y
    np.testing.assert_allclose(res.suspension_deflection, d, rtol=0, atol=1e-17)
    engaged = res.bump_stop_force != 0.0
    # Engaged exactly outside the free travel (the branch at each output).
    assert np.all(engaged[:, 0] == ((d[:, 0] < -0.02) | (d[:, 0] > 0.03)))
    np.testing.assert_allclose(res.bump_stop_force[:, 0],
                               np.where(d[:, 0] < -0.02, 2e5 * (d[:, 0] + 0.02),
                                        np.where(d[:, 0] > 0.03, 2e5 * (d[:, 0] - 0.03), 0.0)),
                               rtol=1e-12, atol=1e-9)
    assert any(e.element == "bump stop" for e in res.events)
    # A piecewise-linear spring is conservative: energy including the stop.
    after = res.t >= (A1 + A2) / 10.0
    stop_energy = 0.5 * 2e5 * (np.minimum(d + 0.02, 0.0) ** 2 + np.maximum(d - 0.03, 0.0) ** 2)
    e = energy(res, MASS, A1, A2, A1 * A2, (30000.0, 30000.0), (0.06, 0.06)) \
        + stop_energy.sum(axis=1)
    assert np.ptp(e[after]) <= 1e-10 * e[after].mean()


@pytest.mark.parametrize("make, words", [
    (lambda: hc.MultiSlopeDamper((1.0,), (0.1,), (1.0,), ()), ["extension_knees", "one fewer"]),
    (lambda: hc.MultiSlopeDamper((1.0, 2.0), (0.2, 0.1), (1.0,), ()), ["knees"]),
    (lambda: hc.MultiSlopeDamper((-1.0,), (), (1.0,), ()), ["extension_slopes[0]", "-1.0"]),
    (lambda: hc.BumpStop(0.0, 1e5), ["BumpStop.compression_travel", "> 0"]),
    (lambda: hc.Wheel(40.0, 0.0), ["Wheel.tyre_stiffness", "N/m"]),
])
def test_bad_elements(make, words):
    with pytest.raises(ValueError) as err:
        make()
    for w in words:
        assert w in str(err.value)


def test_wheel_on_one_axle_only_is_an_error():
    w = hc.Suspension(30000.0, hc.Damper.linear(1000.0), wheel=hc.Wheel(40.0, 2e5))
    s = hc.Suspension(30000.0, hc.Damper.linear(1000.0))
    with pytest.raises(ValueError, match="both suspensions"):
        hc.simulate(decoupled(w, s), hc.Step(0.05), 10.0, 1.0, 1e-3)
