"""An extremum that falls on a damper switch is found whatever the last bit.

With ideal dampers on a step, every heave extremum of the 2-DOF car is also
a damper switch (the damper velocity is the heave rate once the road is
level), so the observer's root and the switch coincide to round-off. The
metrics run once lost such an extremum when the root came out a hair after
the switch: the rear's first trough went missing and the "third peak" was
the fifth extremum (k2/k1 = 1.6600000000000001: sync time error -0.56 s
instead of +0.18 s). Oracle: the same car's extrema on the output grid of a
trajectory run at two output steps (the extrema must be the same), and the
lobe rule applied by hand to them.
"""

import math

import numpy as np
import pytest

import halfcar as hc

MASS, A1, A2 = 1500.0, 1.144, 1.456


def sedan(k):
    l = A1 + A2
    mf, mr = MASS * A2 / l, MASS * A1 / l
    k1 = mf * (2.0 * math.pi) ** 2
    k2 = k1 * k
    c1, c2 = 0.5 * 2.0 * math.sqrt(k1 * mf), 0.5 * 2.0 * math.sqrt(k2 * mr)
    return hc.Vehicle(MASS, A1, A2, hc.Suspension(k1, hc.Damper(c1, 0.0)),
                      hc.Suspension(k2, hc.Damper(c2, 0.0)), dynamic_index=1.0)


def third_lobe_peak(times, values, kinds, start, level=0.05):
    """The lobe rule by hand: overshoots about the final level after the
    axle's input, the starting lobe not counted."""
    side, count = -1.0, 0
    for t, v, kind in zip(times, values, kinds):
        if t < start:
            continue
        lobe = 1.0 if (kind > 0 and v > level) else (-1.0 if (kind < 0 and v < level) else 0.0)
        if lobe and lobe != side:
            side, count = lobe, count + 1
            if count == 3:
                return t
    return math.nan


@pytest.mark.parametrize("k", [1.6600000000000001, 1.8800000000000001] +
                         list(np.linspace(1.0, 2.2, 25)))
def test_every_extremum_on_a_switch_is_counted(k):
    car = sedan(k)
    road, speed = hc.Step(0.05), 28 / 3.6
    fine = hc.simulate(car, road, speed, 6.0, 1e-3)
    coarse = hc.simulate(car, road, speed, 6.0, 1e-2)
    for axle in ("front", "rear"):
        a, b = fine.extrema[axle], coarse.extrema[axle]
        assert len(a) == len(b), axle
        np.testing.assert_allclose(a.time, b.time, rtol=0, atol=1e-12)
    rear = fine.extrema["rear"]
    expected = third_lobe_peak(rear.time, rear.value, rear.kind, (A1 + A2) / speed)
    m = fine.metrics()
    assert m.rear_third_peak_time == pytest.approx(expected, abs=1e-12)
    swept = hc.sweep(car, road, np.array([speed]), np.array([k]), duration=6.0,
                     keep_damping_ratio=True, progress=False)
    assert swept.metrics["sync_time_error"][0, 0, 0] == pytest.approx(m.sync_time_error, abs=1e-9)
