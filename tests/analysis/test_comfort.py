"""ISO 2631-1 comfort of a run against the frequency response and the Wk weighting."""

import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.comfort import comfort
from halfcar.analysis.frequency import frequency_response
from halfcar.standards.iso2631 import weighting_response

from ..conftest import coupled_bilinear_car


def test_sine_road_weighted_rms_matches_transmissibility_times_wk():
    car = coupled_bilinear_car(1.1)
    lin = lambda s: hc.Suspension(s.stiffness, hc.Damper.linear(s.damper.extension))
    car = car.replace(front=lin(car.front), rear=lin(car.rear))
    f, speed, Y = 1.5, 15.0, 0.005
    wavelength = speed / f
    s = np.linspace(0.0, 60 * wavelength, 60 * 400 + 1)
    res = hc.simulate(car, hc.Profile(s, Y * np.sin(2 * np.pi * s / wavelength)),
                      speed, s[-1] / speed, 1e-3)
    c = comfort(res, seat_position=0.9, skip=20.0)
    H = frequency_response(car, [f], speed, seat_position=0.9)["seat_acceleration"][0]
    expected = abs(H) * Y * abs(weighting_response("Wk", f)) / np.sqrt(2)
    # Digital filter within 1 % of the analog weighting at f << fs; steady state.
    assert c.vertical_rms == pytest.approx(expected, rel=0.01)
    # 0.315 m/s^2 and below is ISO 2631-1's "not uncomfortable".
    assert (c.band == "not uncomfortable") == (c.vertical_rms < 0.315)
