"""Coupled car (r^2 != a1 a2) with bilinear dampers against scipy.

Oracle: tests/oracles/scipy_reference.py, an independent solve_ivp (DOP853,
rtol 1e-12) integration restarted at every switch and road breakpoint. Its
inputs are built from the plain numbers of each case, never from halfcar:
the mass matrix by the rigid-body transformation
(tests/oracles/first_principles.py, ``I = m DI a1 a2``), both road inputs
with the delay ``(a1 + a2) / v`` from the profile's own points, and the
damper coefficients as given.
Tolerance: 1e-8 of the road height on the heave (and 1e-8 h times 2 pi 10 Hz,
the velocity of that heave at 10 Hz, on its rate), and the same switching
times to 1e-8 s.
"""

import numpy as np
import pytest

import halfcar as hc

from ..oracles import first_principles as fp
from ..oracles.scipy_reference import simulate_reference

# The coupled bilinear car (1:3 compression:extension), plain numbers.
MASS, A1, A2 = 1500.0, 1.144, 1.456
K = (30000.0, 36000.0)
EXT = (2400.0, 2100.0)
COMP = (800.0, 700.0)


def road_in_time(distance, height, speed, a1=A1, a2=A2):
    """Front and rear breakpoints in time, the rear (a1 + a2) / v later."""
    return fp.road_in_time(distance, height, speed, a1, a2)


def compare(car, road, profile, speed, duration, height, *, r2, k=K, ext=EXT, comp=COMP,
            mass=MASS, a1=A1, a2=A2):
    """Run halfcar's ``car`` on ``road`` and the oracle on the same car given by
    its numbers (``profile`` the road's points, written by the test)."""
    res = hc.simulate(car, road, speed, duration, 1e-3)
    times, heights = road_in_time(*profile, speed, a1, a2)
    ref = simulate_reference(fp.body_mass_matrix(mass, a1, a2, r2), k, ext, comp,
                             times, heights, res.t)
    err = np.max(np.abs(np.column_stack([res.front, res.rear]) - ref["q"]))
    assert err <= 1e-8 * height
    err_v = np.max(np.abs(np.column_stack([res.front_velocity, res.rear_velocity])
                          - ref["qdot"]))
    assert err_v <= 1e-8 * height * 2 * np.pi * 10  # 1e-8 h at 10 Hz: the velocity scale
    ours = sorted((e.time, e.axle, e.branch) for e in res.events)
    theirs = sorted(
        [(t, ("front", "rear")[a], b) for t, a, b in zip(
            ref["switch_times"], ref["switch_axle"], ref["switch_branch"])]
        + [(t, ("front", "rear")[a], b) for t, a, b in zip(
            ref["breakpoint_switch_times"], ref["breakpoint_switch_axle"],
            ref["breakpoint_switch_branch"])])
    assert len(ours) == len(theirs) > 0
    assert [o[1:] for o in ours] == [t[1:] for t in theirs]
    np.testing.assert_allclose([o[0] for o in ours], [t[0] for t in theirs],
                               rtol=0, atol=1e-8)
    return res


def bilinear_car(dynamic_index):
    return hc.Vehicle(MASS, A1, A2, hc.Suspension(K[0], hc.Damper(EXT[0], COMP[0])),
                      hc.Suspension(K[1], hc.Damper(EXT[1], COMP[1])),
                      dynamic_index=dynamic_index)


@pytest.mark.parametrize("dynamic_index", [0.8, 1.0, 1.2])
def test_step(dynamic_index):
    compare(bilinear_car(dynamic_index), hc.Step(0.05, at=0.3), fp.step_profile(0.05, 0.3),
            28 / 3.6, 4.0, 0.05, r2=dynamic_index * A1 * A2)


@pytest.mark.parametrize("dynamic_index", [0.8, 1.2])
def test_ramp(dynamic_index):
    compare(bilinear_car(dynamic_index), hc.Ramp(0.06, 0.4, at=0.5),
            fp.ramp_profile(0.06, 0.4, 0.5), 8.0, 4.0, 0.06, r2=dynamic_index * A1 * A2)


def test_downward_step_and_ideal_dampers():
    front = hc.Suspension(28000.0, hc.Damper.ideal(2300.0))
    rear = hc.Suspension(34000.0, hc.Damper(2000.0, 400.0))
    car = hc.Vehicle(1400.0, 1.2, 1.4, front, rear, pitch_radius=1.1)
    profile = ([0.0, 1.0, 1.0, 3.0], [0.0, 0.0, -0.04, -0.01])
    compare(car, hc.Profile(*profile), profile, 6.0, 4.0, 0.04, r2=1.1 ** 2,
            k=(28000.0, 34000.0), ext=(2300.0, 2000.0), comp=(0.0, 400.0),
            mass=1400.0, a1=1.2, a2=1.4)


def test_pitch_inertia_given_three_ways_moves_the_car_alike():
    """pitch_radius, pitch_inertia and dynamic_index of one inertia: the oracle
    with I = m r^2 from the numbers, 1e-8 of the step (as above)."""
    r = 1.25
    for pitch in (dict(pitch_radius=r), dict(pitch_inertia=MASS * r * r),
                  dict(dynamic_index=r * r / (A1 * A2))):
        car = hc.Vehicle(MASS, A1, A2, hc.Suspension(K[0], hc.Damper(EXT[0], COMP[0])),
                         hc.Suspension(K[1], hc.Damper(EXT[1], COMP[1])), **pitch)
        compare(car, hc.Step(0.05, at=0.3), fp.step_profile(0.05, 0.3), 10.0, 2.5, 0.05,
                r2=r * r)
