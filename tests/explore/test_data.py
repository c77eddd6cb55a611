"""What the views show, against direct runs and the chart's closed form."""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.flat_ride import flat_ride_metrics
from halfcar.explore.data import chart_view, compute, curve_speeds
from halfcar.explore.limits import CURVE_SPEEDS
from halfcar.explore.state import Design, DesignError

DESIGN = Design(speed_kmh=37.5, stiffness_ratio=1.31, damper_kind="bilinear",
                compression_ratio=0.3, dynamic_index=1.1)


@pytest.fixture(scope="module")
def frame():
    return compute(DESIGN)


def test_the_motion_and_metrics_are_a_direct_runs(frame):
    model = DESIGN.check()
    res = hc.simulate(model.vehicle, model.road, model.speed, DESIGN.duration, DESIGN.dt)
    for name in ("t", "front", "rear", "road_front", "road_rear"):
        np.testing.assert_array_equal(frame.series[name], getattr(res, name))
    np.testing.assert_array_equal(frame.series["pitch"], (res.rear - res.front) / 0.05)
    assert frame.metrics == flat_ride_metrics(res)


def test_the_third_peaks_marked_are_the_metrics_third_peaks(frame):
    m = frame.metrics
    (tf, xf), (tr, xr) = frame.peaks["front"], frame.peaks["rear"]
    assert tf == pytest.approx(m.third_peak_time, abs=1e-9)
    assert tr == pytest.approx(m.rear_third_peak_time, abs=1e-9)
    # third crest of each heave: the largest value near it on the output grid
    for t_peak, x_peak, series in ((tf, xf, frame.series["front"]),
                                   (tr, xr, frame.series["rear"])):
        near = np.abs(frame.series["t"] - t_peak) < 0.05
        assert x_peak >= series[near].max() - 1e-12
        assert x_peak > 0.05  # a crest above the step's level
    ta, xa = frame.peaks["rear_at_front"]
    assert ta == m.third_peak_time
    assert abs(xf - xa) / 0.05 == pytest.approx(m.sync_height_error, abs=1e-5)


def test_the_speed_curve_is_the_cars_residual_pitch_at_each_speed(frame):
    speeds = frame.curve["speed_kmh"]
    assert speeds.size == CURVE_SPEEDS + 1 and DESIGN.speed_kmh in speeds
    np.testing.assert_array_equal(speeds, curve_speeds(DESIGN))
    here = frame.curve["residual"][speeds == DESIGN.speed_kmh]
    assert here[0] == frame.metrics.residual_pitch_rms  # sweep and simulate: bit-identical
    model = DESIGN.check()
    for i in (3, 17, 30):
        res = hc.simulate(model.vehicle, model.road, speeds[i] / 3.6, DESIGN.duration, 0.01)
        expected = res.metrics().residual_pitch_rms
        got = frame.curve["residual"][i]
        assert got == expected or (math.isnan(got) and math.isnan(expected))


def test_the_chart_view_is_the_closed_form_with_the_design_on_it(frame):
    view = frame.chart
    v = frame.model.vehicle
    c = math.pi * (1.0 + 2.0 / math.sqrt(1.0 - 0.25))
    tau = view["tau"]
    closed = v.epsilon / (1.0 - v.epsilon) / (1.0 - tau * 2.0 * math.pi / c) ** 2
    shown = np.isfinite(view["k"])
    np.testing.assert_allclose(view["k"][shown], closed[shown], rtol=1e-13)
    assert tau[0] == 0.0 and tau[-1] < c / (2.0 * math.pi)
    assert view["point"] == (pytest.approx(2.6 / (37.5 / 3.6), rel=1e-15), 1.31)
    tau_flat, k_flat = view["flat"]
    assert k_flat == 1.31
    # the flat speed's tau lies on the chart at k = 1.31
    k_at = v.epsilon / (1.0 - v.epsilon) / (1.0 - tau_flat * 2.0 * math.pi / c) ** 2
    assert k_at == pytest.approx(1.31, rel=1e-12)


def test_a_ratio_flat_at_no_speed_has_no_flat_point():
    view = chart_view(Design(stiffness_ratio=0.5), Design(stiffness_ratio=0.5).check().vehicle)
    assert all(math.isnan(x) for x in view["flat"])


def test_a_bad_design_computes_nothing():
    with pytest.raises(DesignError):
        compute(Design(front_damping_ratio=2.0))


def test_stage_times_are_reported(frame):
    assert set(frame.seconds) == {"run", "curve", "chart"}
    assert all(s > 0 for s in frame.seconds.values())
