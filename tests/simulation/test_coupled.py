"""Coupled car (r^2 != a1 a2) with bilinear dampers against scipy.

Oracle: tests/oracles/scipy_reference.py, an independent solve_ivp (DOP853,
rtol 1e-12) integration restarted at every switch and road breakpoint.
Tolerance: 1e-8 of the road height on the heave, and the same switching
times to 1e-8 s.
"""

import numpy as np
import pytest

import halfcar as hc

from ..conftest import coupled_bilinear_car
from ..oracles.scipy_reference import simulate_reference


def road_in_time(road, speed, wheelbase):
    """Front and rear breakpoints of a road as functions of time."""
    s, h = road.points()
    return [s / speed, (s + wheelbase) / speed], [h, h]


def compare(car, road, speed, duration, height):
    res = hc.simulate(car, road, speed, duration, 1e-3)
    times, heights = road_in_time(road, speed, car.wheelbase)
    ref = simulate_reference(
        car.mass_matrix, [car.front.stiffness, car.rear.stiffness],
        [car.front.damper.extension, car.rear.damper.extension],
        [car.front.damper.compression, car.rear.damper.compression],
        times, heights, res.t)
    err = np.max(np.abs(np.column_stack([res.front, res.rear]) - ref["q"]))
    assert err <= 1e-8 * height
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


@pytest.mark.parametrize("dynamic_index", [0.8, 1.2])
def test_step(dynamic_index):
    car = coupled_bilinear_car(dynamic_index)
    compare(car, hc.Step(0.05, at=0.3), 28 / 3.6, 4.0, 0.05)


@pytest.mark.parametrize("dynamic_index", [0.8, 1.2])
def test_ramp(dynamic_index):
    car = coupled_bilinear_car(dynamic_index)
    compare(car, hc.Ramp(0.06, 0.4, at=0.5), 8.0, 4.0, 0.06)


def test_downward_step_and_ideal_dampers():
    front = hc.Suspension(28000.0, hc.Damper.ideal(2300.0))
    rear = hc.Suspension(34000.0, hc.Damper(2000.0, 400.0))
    car = hc.Vehicle(1400.0, 1.2, 1.4, front, rear, pitch_radius=1.1)
    compare(car, hc.Profile([0.0, 1.0, 1.0, 3.0], [0.0, 0.0, -0.04, -0.01]),
            6.0, 4.0, 0.04)
