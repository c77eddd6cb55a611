"""The analytic chart against its closed forms and the simulator."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import halfcar as hc
from halfcar.analysis import chart
from halfcar.analysis.flat_ride import flat_ride_metrics

from ..conftest import ideal_peaks


def test_design_example():
    # docs/metrics.md §5: eps 0.44, f1 1 Hz, zeta 0.5, l 2.6 m, 28 km/h -> k = 1.234.
    tau = 2.6 / (28 / 3.6)
    assert tau == pytest.approx(0.334, abs=5e-4)
    assert chart.stiffness_ratio(tau, 0.44, 0.5, 1.0) == pytest.approx(1.234, abs=5e-4)
    assert chart.rear_frequency(tau, 0.5, 1.0) == pytest.approx(1.253, abs=5e-4)


def test_no_flat_ride_below_min_speed():
    v_min = chart.min_speed(2.6, 0.5, 1.0)
    assert math.isnan(chart.stiffness_ratio(2.6 / (0.99 * v_min), 0.44, 0.5, 1.0))
    assert math.isfinite(chart.stiffness_ratio(2.6 / (1.01 * v_min), 0.44, 0.5, 1.0))


def test_broadcast_and_inverse():
    tau = np.linspace(0.1, 0.875, 9)
    k = chart.stiffness_ratio(tau[:, None], np.array([0.4, 0.5, 0.6]), 0.5, 1.0)
    assert k.shape == (9, 3)
    v = chart.flat_speed(k, 2.6, np.array([0.4, 0.5, 0.6]), 0.5, 1.0)
    np.testing.assert_allclose(2.6 / v, np.broadcast_to(tau[:, None], (9, 3)), rtol=1e-12)


@pytest.mark.parametrize("zeta", [0.0, 1.0, -0.2, float("nan")])
def test_bad_zeta(zeta):
    with pytest.raises(ValueError, match="zeta"):
        chart.stiffness_ratio(0.3, 0.44, zeta, 1.0)


@settings(max_examples=20, deadline=None)
@given(zeta=st.floats(0.05, 0.95))
def test_closed_form_peaks_match_helpers(zeta):
    times, heights = ideal_peaks(zeta, 2 * math.pi * 1.3)
    np.testing.assert_allclose(chart.peak_times(zeta, 1.3), times, rtol=1e-15)
    np.testing.assert_allclose(chart.peak_heights(zeta), heights, rtol=1e-15)


@pytest.mark.parametrize("speed_kmh, zeta, eps", [(28, 0.5, 0.44), (50, 0.3, 0.5), (90, 0.2, 0.58)])
def test_simulated_sync_error_at_chart_ratio_is_round_off(speed_kmh, zeta, eps):
    # The simulator, independently, confirms the analysis: ~1e-12.
    l, mass = 2.6, 1500.0
    a1 = eps * l
    mf, mr = hc.corner_masses(mass, a1, l - a1)
    speed = speed_kmh / 3.6
    k = chart.stiffness_ratio(l / speed, eps, zeta, 1.0)
    front = hc.Suspension.from_ride(1.0, zeta, mf, compression_ratio=0.0)
    k2 = k * front.stiffness
    rear = hc.Suspension(k2, hc.Damper.ideal(2 * zeta * math.sqrt(k2 * mr)))
    car = hc.Vehicle(mass, a1, l - a1, front, rear, dynamic_index=1.0)
    res = hc.simulate(car, hc.Step(0.05), speed, 6.0, 1e-3)
    m = flat_ride_metrics(res)
    assert m.sync_height_error <= 1e-11
    assert abs(m.sync_time_error) <= 1e-11


@pytest.mark.parametrize("eps", [0.3, 0.44, 0.5, 0.62])
def test_olley_ratio_is_the_squared_frequency_rule(eps):
    """Olley: front frequency 0.8 of the rear's. Corner masses m (1 - eps)
    and m eps (statics), so k2 / k1 = eps / (1 - eps) / 0.8^2, by hand; and a
    car built with it has f1 / f2 = 0.8 (1e-14)."""
    by_hand = eps / (1.0 - eps) / 0.8 ** 2
    assert chart.olley_stiffness_ratio(eps) == pytest.approx(by_hand, rel=1e-15)
    assert chart.olley_stiffness_ratio(eps, 0.9) == pytest.approx(
        eps / (1.0 - eps) / 0.81, rel=1e-15)
    np.testing.assert_allclose(chart.olley_stiffness_ratio(np.array([eps, 0.5])),
                               [by_hand, 1.0 / 0.64], rtol=1e-15)
    mass, l, k1 = 1500.0, 2.6, 30000.0
    m_front, m_rear = mass * (1.0 - eps), mass * eps
    k2 = chart.olley_stiffness_ratio(eps) * k1
    assert math.sqrt(k1 / m_front) / math.sqrt(k2 / m_rear) == pytest.approx(0.8, rel=1e-14)
    car = hc.Vehicle(mass, eps * l, (1 - eps) * l, hc.Suspension(k1, hc.Damper.ideal(1000.0)),
                     hc.Suspension(k2, hc.Damper.ideal(1000.0)), dynamic_index=1.0)
    assert car.front_frequency / car.rear_frequency == pytest.approx(0.8, rel=1e-14)
