"""Frequency response against the time-domain simulator on sine roads."""


import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.frequency import frequency_response

from ..conftest import coupled_bilinear_car


def steady_amplitude(t, x, f, start):
    """Complex amplitude of x at frequency f by least squares over t >= start."""
    keep = t >= start
    w = 2 * np.pi * f
    A = np.column_stack([np.cos(w * t[keep]), np.sin(w * t[keep]), np.ones(keep.sum())])
    c, s, _ = np.linalg.lstsq(A, x[keep], rcond=None)[0]
    return c - 1j * s


@pytest.mark.parametrize("wheels", [False, True])
@pytest.mark.parametrize("f", [0.8, 1.7, 4.0])
def test_sine_road_matches_transmissibility(wheels, f):
    car = coupled_bilinear_car(1.2)
    lin = lambda s: hc.Suspension(s.stiffness, hc.Damper.linear(s.damper.extension),
                                  wheel=hc.Wheel(40.0, 2.2e5, 50.0) if wheels else None)
    car = car.replace(front=lin(car.front), rear=lin(car.rear))
    speed = 15.0
    wavelength = speed / f
    n_per = 400  # chords per wavelength: chord error (pi/400)^2/2 = 3e-5 of Y
    length = 60 * wavelength
    s = np.linspace(0.0, length, int(60 * n_per) + 1)
    Y = 0.01
    road = hc.Profile(s, Y * np.sin(2 * np.pi * s / wavelength))
    duration = length / speed
    # dt must divide the duration: the nearest step to 1 ms that does.
    res = hc.simulate(car, road, speed, duration, duration / round(duration / 1e-3))
    H = frequency_response(car, [f], speed)
    start = 0.5 * duration
    for name, series in (("front", res.front), ("rear", res.rear)):
        amp = steady_amplitude(res.t, series, f, start)
        # sin input: response amplitude = |H| Y, phase shifted by -pi/2.
        expected = H[name][0] * Y * (-1j)
        assert abs(amp - expected) <= 1e-3 * abs(expected) + 2e-7


def test_wheelbase_filter_on_a_symmetric_car():
    # Symmetric, decoupled car: at f = v / l both wheels move in phase (no
    # pitch), at f = v / (2 l) in antiphase (no bounce). Exact to round-off.
    s = hc.Suspension(30000.0, hc.Damper.linear(2000.0))
    car = hc.Vehicle(1500.0, 1.3, 1.3, s, s, dynamic_index=1.0)
    speed, l = 10.0, car.wheelbase
    in_phase = frequency_response(car, [speed / l], speed)
    antiphase = frequency_response(car, [speed / (2 * l)], speed)
    assert abs(in_phase["pitch"][0]) * l <= 1e-12 * abs(in_phase["front"][0])
    assert abs(antiphase["bounce"][0]) <= 1e-12 * abs(antiphase["front"][0])


def test_bad_input():
    car = coupled_bilinear_car()
    with pytest.raises(ValueError, match="frequency"):
        frequency_response(car, [0.0], 10.0)
    with pytest.raises(ValueError, match="damping"):
        frequency_response(car, [1.0], 10.0, damping="rms")
