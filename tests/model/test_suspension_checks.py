"""Dampers and suspensions keep floats and name what they refuse; the road
schedule refuses a speed whose road rates overflow, without a warning first.
Expected messages follow halfcar/base/validate.py's contract: parameter,
value, unit, allowed range."""

import math
import warnings

import numpy as np
import pytest

import halfcar as hc
from halfcar.model import road as rd


def test_damper_and_suspension_hold_floats():
    d = hc.Damper(np.int64(3), 2)
    assert type(d.extension) is float and type(d.compression) is float
    assert (d.extension, d.compression) == (3.0, 2.0)
    s = hc.Suspension(30000, d)
    assert type(s.stiffness) is float and s.stiffness == 30000.0
    # A corner mass below 1 kg is still a mass.
    s = hc.Suspension.from_ride(1.0, 0.5, 0.5)
    assert s.frequency(0.5) == pytest.approx(1.0, rel=1e-14)


@pytest.mark.parametrize("make, text", [
    (lambda: hc.Damper(-1.0, 0.0), "Damper.extension = -1.0 N s/m: must be a finite number >= 0 (N s/m)"),
    (lambda: hc.Suspension(0.0, hc.Damper.linear(1.0)),
     "Suspension.stiffness = 0.0 N/m: must be a finite number > 0 (N/m)"),
    (lambda: hc.Suspension.from_ride(0.0, 0.5, 600.0), "frequency = 0.0 Hz: must be a finite number > 0 (Hz)"),
    (lambda: hc.Suspension.from_ride(1.0, -0.5, 600.0), "damping_ratio = -0.5: must be a finite number >= 0"),
    (lambda: hc.Suspension.from_ride(1.0, 0.5, 0.0), "corner_mass = 0.0 kg: must be a finite number > 0 (kg)"),
    (lambda: hc.Suspension.from_ride(1.0, 0.5, 600.0, -1.0),
     "compression_ratio = -1.0: must be a finite number >= 0"),
])
def test_refusals_name_parameter_value_unit_and_range(make, text):
    with pytest.raises(ValueError) as e:
        make()
    assert str(e.value) == text


def test_schedule_refuses_road_rates_that_overflow_quietly():
    # Slope 1e6 m/m at 1e303 m/s: a road rate of 1e309 m/s, past float64.
    road = hc.Ramp(1.0, 1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError) as e:
            rd.schedule(road, 1e303, 2.6, 1.0)
    assert str(e.value).startswith("speed = 1e+303 m/s: the road's rates or times at this "
                                   "speed leave float64")
