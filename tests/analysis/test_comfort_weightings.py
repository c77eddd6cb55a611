"""Which ISO 2631-1 weighting each comfort figure uses.

The pitch acceleration is rotational vibration: ISO 2631-1 weights it with
We (Table 4), not with the horizontal Wd nor the vertical Wk (Table 3). A
pure pitch sinusoid of amplitude A at a one-third-octave centre frequency f,
with the body heaving nowhere at the centre of gravity, must give a weighted
r.m.s. ``|We(f)| A / sqrt(2)``, with ``|We(f)|`` the factor printed in the
standard's Table 4 (coded here; the Wd and Wk factors of Table 3 beside it
to show the test tells them apart). Tolerance 1.5 %: the table's three
figures round by up to 0.2 %, the weighting's definition matches the table
to 1 % (tests/standards/test_iso2631.py), and the digital filter at 1 kHz is
within 0.1 % of the analog one at these frequencies; the filter transient
(0.4 Hz band limit) has died out to 1e-7 after the 10 s skipped.
"""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.comfort import comfort
from halfcar.simulation.result import SimulationResult

# ISO 2631-1:1997 one-third-octave weighting factors (x 1000).
TABLE_4_WE = {1.0: 880, 4.0: 253, 8.0: 125}
TABLE_3_WD = {1.0: 1011, 4.0: 512, 8.0: 253}
TABLE_3_WK = {1.0: 482, 4.0: 967, 8.0: 1036}

MASS, A1, A2 = 1500.0, 1.144, 1.456
OUTPUTS = ("t", "front", "rear", "front_velocity", "rear_velocity", "front_acceleration",
           "rear_acceleration", "road_front", "road_rear", "road_front_rate", "road_rear_rate",
           "damper_velocity", "damper_force", "damper_branch", "events", "extrema")


@pytest.fixture(scope="module")
def base_run():
    car = hc.Vehicle(MASS, A1, A2, hc.Suspension(30000.0, hc.Damper.linear(2000.0)),
                     hc.Suspension(36000.0, hc.Damper.linear(2000.0)), dynamic_index=1.0)
    return hc.simulate(car, hc.Step(0.0), 10.0, 30.0, 1e-3)


def with_accelerations(res, front, rear):
    """The run with its axle accelerations replaced (everything else kept)."""
    outputs = {k: getattr(res, k) for k in OUTPUTS}
    outputs.update(front_acceleration=front, rear_acceleration=rear)
    return SimulationResult(vehicle=res.vehicle, road=res.road, speed=res.speed,
                            duration=res.duration, dt=res.dt, branch_names=res.branch_names,
                            **outputs)


@pytest.mark.parametrize("frequency", sorted(TABLE_4_WE))
def test_pitch_acceleration_is_weighted_with_we(base_run, frequency):
    amplitude = 0.8  # rad/s^2
    theta = amplitude * np.sin(2 * math.pi * frequency * base_run.t)
    # Pure pitch about the centre of gravity: x1'' = -a1 theta'', x2'' = a2 theta''.
    res = with_accelerations(base_run, -A1 * theta, A2 * theta)
    np.testing.assert_allclose(res.pitch_acceleration, theta, rtol=1e-12, atol=1e-15)
    c = comfort(res, skip=10.0)
    expected = TABLE_4_WE[frequency] / 1000 * amplitude / math.sqrt(2)
    assert c.pitch_rms == pytest.approx(expected, rel=0.015)
    # The other weightings give figures the tolerance cannot mistake for it.
    for table in (TABLE_3_WD, TABLE_3_WK):
        assert abs(table[frequency] / TABLE_4_WE[frequency] - 1) > 0.1
    # No heave at the centre of gravity (the default seat): nothing vertical.
    assert c.vertical_rms <= 1e-12 * amplitude


@pytest.mark.parametrize("frequency", sorted(TABLE_3_WK))
def test_vertical_acceleration_is_weighted_with_wk(base_run, frequency):
    """The complement: pure heave at the seat (the centre of gravity), no
    pitch, weighted by Wk of Table 3 (same tolerance)."""
    amplitude = 0.5  # m/s^2
    heave = amplitude * np.sin(2 * math.pi * frequency * base_run.t)
    res = with_accelerations(base_run, heave, heave)
    c = comfort(res, skip=10.0)
    assert c.vertical_rms == pytest.approx(TABLE_3_WK[frequency] / 1000 * amplitude
                                           / math.sqrt(2), rel=0.015)
    assert c.pitch_rms == 0.0
