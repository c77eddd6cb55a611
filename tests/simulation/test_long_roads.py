"""Long random roads: the pool of maps at its larger capacities, against the oracle.

A schedule of more than 2048 road breakpoints gives the integrator's rings
of recurring interval lengths more entries (64 up to 256,
:func:`halfcar.core.pool.ring_capacity`), so that most intervals between a
breakpoint and the output grid cross by a pooled map instead of a series.
The motion must still match the independent oracle
(tests/oracles/pitch_plane.py: solve_ivp DOP853 at rtol 1e-12, restarted at
every breakpoint and switch, the model written from first principles) to
1e-8 of the road's height at every output, as every random design does
(tests/simulation/test_random_designs.py). The cars are written as numbers,
not built by halfcar's helpers.
"""

import numpy as np
import pytest

import halfcar as hc
from halfcar.core.pool import ring_capacity
from halfcar.simulation.simulator import Simulator
from halfcar.standards.iso8608 import random_profile

from ..oracles.pitch_plane import Corner, DamperLaw, simulate_oracle

MASS, A1, A2 = 1500.0, 1.144, 1.456
SPRINGS = (35_000.0, 38_000.0)            # N/m
EXTENSION, COMPRESSION = (2_600.0, 2_900.0), (870.0, 960.0)   # N s/m, 1:3
WHEEL = (40.0, 2.0e5, 0.0)                 # kg, N/m, N s/m
SPEED = 80 / 3.6


def check_long_road(duration, wheels, capacity, max_step_rad=0.05):
    road = random_profile("C", SPEED * duration + 10.0, seed=8608, spacing=0.05)
    suspensions = [hc.Suspension(k, hc.Damper(ce, cc), wheel=hc.Wheel(*WHEEL) if wheels else None)
                   for k, ce, cc in zip(SPRINGS, EXTENSION, COMPRESSION)]
    car = hc.Vehicle(MASS, A1, A2, *suspensions, dynamic_index=1.0)
    schedule = Simulator.of(car).schedule(road, SPEED, duration)
    assert ring_capacity(len(schedule.time)) == capacity
    res = hc.simulate(car, road, SPEED, duration, 1e-3)
    corners = [Corner(k, DamperLaw.bilinear(ce, cc), WHEEL if wheels else None)
               for k, ce, cc in zip(SPRINGS, EXTENSION, COMPRESSION)]
    s, h = road.points()
    ref = simulate_oracle(MASS, A1, A2, A1 * A2, *corners, s, h, SPEED, res.t,
                          max_restarts=10**6, max_step_rad=max_step_rad)
    height = np.max(np.abs(h))
    assert np.max(np.abs(np.column_stack([res.front, res.rear]) - ref["x"])) <= 1e-8 * height
    if wheels:
        assert np.max(np.abs(res.wheel - ref["u"])) <= 1e-8 * height
    assert len(res.events) > 50  # the dampers switch all along


def test_a_2dof_car_on_a_long_random_road_matches_the_oracle():
    # 2 616 breakpoints in 3 s: rings of 64.
    check_long_road(3.0, wheels=False, capacity=64)


@pytest.mark.slow
def test_a_4dof_car_on_a_long_class_c_road_matches_the_oracle():
    # 8 400 breakpoints in 9.5 s: rings of 256, as on the benchmark's 60 s road.
    # The oracle at a quarter of its default step (0.16 ms): at its default
    # (0.65 ms, 1/20 rad of the wheel hop) it misses a damper going into
    # compression and back out within one of its steps. So on a 12 s road
    # it did at t = 6.0831 s (0.49 ms), differing by 6e-9 m from then on; at
    # 1/8 of its step it found both switches, 1.4e-12 s from halfcar's, and
    # the motion agreed to 1e-14 m.
    check_long_road(9.5, wheels=True, capacity=256, max_step_rad=0.05 / 4)
