"""The chart's prediction beside the metrics: its closed forms against the
paper's peak formulas, and against the exact simulation where the chart's
assumptions hold."""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.explore.prediction import corner_step_response, departures, predict
from halfcar.explore.state import Design

from ..conftest import ideal_peaks


@pytest.mark.parametrize("zeta, f", [(0.5, 1.0), (0.2, 1.3), (0.8, 0.7)])
def test_the_corner_response_peaks_where_the_paper_says(zeta, f):
    times, heights = ideal_peaks(zeta, 2.0 * math.pi * f)
    np.testing.assert_allclose(corner_step_response(times, zeta, f), heights, rtol=1e-13)
    # zero velocity at each peak; rising from 0 at the step, nothing before
    eps = 1e-6
    slope = (corner_step_response(times + eps, zeta, f)
             - corner_step_response(times - eps, zeta, f)) / (2 * eps)
    np.testing.assert_allclose(slope, 0.0, atol=1e-6)
    assert corner_step_response(np.array([-1.0, 0.0]), zeta, f).tolist() == [0.0, 0.0]


def test_the_corner_response_is_the_simulated_corner():
    # DI = 1, ideal dampers, a step: each axle is the chart's corner.
    d = Design(speed_kmh=33.0, stiffness_ratio=1.37, front_damping_ratio=0.3,
               rear_damping_ratio=0.45)
    model = d.check()
    res = hc.simulate(model.vehicle, model.road, model.speed, 5.0, 1e-3)
    tau = model.vehicle.wheelbase / model.speed
    f2 = model.vehicle.rear_frequency
    np.testing.assert_allclose(corner_step_response(res.t, 0.3, 1.0) * 0.05, res.front,
                               atol=1e-12 * 0.05)
    np.testing.assert_allclose(corner_step_response(res.t - tau, 0.45, f2) * 0.05, res.rear,
                               atol=1e-12 * 0.05)


DESIGNS = [Design(), Design(stiffness_ratio=0.9), Design(speed_kmh=75.0, stiffness_ratio=1.6),
           Design(front_damping_ratio=0.3, rear_damping_ratio=0.3, front_frequency=1.2),
           Design(rear_damping_ratio=0.4, road_at=2.0)]


@pytest.mark.parametrize("design", DESIGNS)
def test_with_the_charts_assumptions_the_prediction_is_the_simulation(design):
    model = design.check()
    m = hc.simulate(model.vehicle, model.road, model.speed, design.duration,
                    design.dt).metrics()
    p = predict(design, model.vehicle)
    for name in ("third_peak_time", "rear_third_peak_time", "sync_time_error"):
        assert getattr(p, name) == pytest.approx(getattr(m, name), abs=1e-12), name
    assert p.sync_height_error == pytest.approx(m.sync_height_error, abs=1e-12)
    for name in ("residual_pitch_rms", "event_pitch_rms"):
        assert getattr(p, name) == pytest.approx(getattr(m, name), rel=1e-8), name
    assert p.event_pitch_peak == pytest.approx(m.event_pitch_peak, rel=1e-5)


def test_at_the_charts_k_the_prediction_is_a_flat_ride_at_this_speed():
    d = Design(speed_kmh=45.0)
    d = d.replace(stiffness_ratio=d.chart_ratio())
    p = predict(d, d.check().vehicle)
    assert p.chart_ratio == d.stiffness_ratio
    assert p.sync_height_error < 1e-13 and abs(p.sync_time_error) < 1e-13
    assert p.flat_speed_kmh == pytest.approx(45.0, rel=1e-12)
    assert p.departures == ()


def test_the_departures_from_the_charts_assumptions_are_listed():
    d = Design(damper_kind="linear", dynamic_index=1.2, wheels=True, rear_damping_ratio=0.4,
               road_kind="bump")
    text = " | ".join(departures(d))
    for word in ("linear dampers", "DI = 1.2", "wheels", "zeta2 != zeta1", "bump"):
        assert word in text
    p = predict(d, d.check().vehicle)
    assert math.isnan(p.third_peak_time) and math.isnan(p.residual_pitch_rms)
    assert math.isfinite(p.chart_ratio)
