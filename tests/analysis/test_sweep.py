"""Sweeps: in-kernel metrics against simulate(), duration independence, the check."""

import math
import sys

import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.chart_check import check_chart, check_table
from halfcar.analysis.drive import drive
from halfcar.analysis.sweep import design, sweep

from ..conftest import SEDAN_A1, SEDAN_A2, SEDAN_MASS, corner_car

SPEEDS = np.array([20.0, 28.0, 60.0]) / 3.6
RATIOS = np.array([0.9, 1.2, 1.6])


def test_sweep_metrics_equal_simulate():
    car = corner_car()
    road = hc.Step(0.05, at=0.5)
    r = sweep(car, road, SPEEDS, RATIOS, duration=6.0)
    for ik, k in enumerate(RATIOS):
        for js, v in enumerate(SPEEDS):
            m = hc.simulate(design(car, k), road, v, 6.0, 1e-3).metrics()
            # Same outputs, same trapezoid rule: equal to round-off.
            for key in ("residual_pitch_rms", "event_pitch_rms", "event_pitch_peak",
                        "third_peak_time", "sync_time_error"):
                assert r.metrics[key][0, ik, js] == pytest.approx(getattr(m, key),
                                                                  rel=1e-9, abs=1e-13), key
            # The sweep evaluates x2(t3f) exactly; simulate() interpolates it
            # linearly between outputs unless the rear peaks there: error at
            # most dt^2 max|x2''| / (8 h) ~ (1e-3)^2 (2 pi 1.25)^2 / 8 = 8e-6.
            assert r.metrics["sync_height_error"][0, ik, js] == pytest.approx(
                m.sync_height_error, abs=1e-5)


def test_metrics_do_not_depend_on_duration():
    # The kernel keeps a ring of outputs, not the trajectory: a ten times
    # longer run gives the same metrics, bit for bit.
    car = corner_car()
    short = sweep(car, hc.Step(0.05), SPEEDS, RATIOS, duration=6.0)
    long = sweep(car, hc.Step(0.05), SPEEDS, RATIOS, duration=60.0)
    for key in ("residual_pitch_rms", "event_pitch_rms", "sync_height_error"):
        np.testing.assert_array_equal(short.metrics[key], long.metrics[key])


def test_threads_and_blocks_do_not_change_a_bit():
    # Blocks of designs run on parallel threads in the order they come
    # free; every design has its own regime cache, so one thread, two
    # threads and the blocks' order give the same bits. The grid is large
    # enough for many blocks per thread (the block is at most n / (8 threads)).
    import numba

    car = corner_car()
    road = hc.Bump(0.05, 0.5, at=0.5)
    speeds = np.linspace(15.0, 100.0, 5) / 3.6
    ratios = np.linspace(0.8, 2.0, 40)
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = sweep(car, road, speeds, ratios, duration=4.0)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two = sweep(car, road, speeds, ratios, duration=4.0)
    finally:
        numba.set_num_threads(before)
    for key in one.metrics:
        np.testing.assert_array_equal(one.metrics[key], two.metrics[key], err_msg=key)
    np.testing.assert_array_equal(one.status, two.status)
    np.testing.assert_array_equal(one.flags, two.flags)
    assert np.isfinite(one.metrics["residual_pitch_rms"]).all()


def test_third_axis_dynamic_index():
    car = corner_car()
    plain = sweep(car, hc.Step(0.05), SPEEDS, RATIOS, duration=6.0)
    third = sweep(car, hc.Step(0.05), SPEEDS, RATIOS, third=("dynamic_index", [0.8, 1.0]),
                  duration=6.0)
    assert third.metrics["residual_pitch_rms"].shape == (2, 3, 3)
    np.testing.assert_array_equal(third.metrics["residual_pitch_rms"][1],
                                  plain.metrics["residual_pitch_rms"][0])
    assert np.all(third.metrics["residual_pitch_rms"][0] != plain.metrics["residual_pitch_rms"][0])


@pytest.mark.parametrize("axis, value, check", [
    ("zeta", 0.3, lambda v: (v.front_damping_ratio, v.rear_damping_ratio) == pytest.approx((0.3, 0.3))),
    ("epsilon", 0.5, lambda v: v.epsilon == pytest.approx(0.5) and v.front_frequency == pytest.approx(1.0)),
])
def test_design_axes(axis, value, check):
    v = design(corner_car(), 1.3, axis, value)
    assert check(v)
    assert v.stiffness_ratio == pytest.approx(1.3)
    assert v.rear_damping_ratio == pytest.approx(v.front_damping_ratio)


def test_rear_damper_keeps_its_damping_ratio():
    car = corner_car()
    for k in (0.8, 2.0):
        v = design(car, k)
        assert v.rear_damping_ratio == pytest.approx(0.5, rel=1e-14)
        assert v.rear.damper.kind == "ideal"


def test_chart_check_sync_error_at_round_off():
    car = corner_car()
    r = sweep(car, hc.Step(0.05), np.array([15, 28, 50, 90]) / 3.6,
              np.linspace(0.7, 2.5, 37), duration=6.0)
    c = check_chart(r)
    chart = c.designs["chart"]
    assert np.all(chart["sync_height_error"] <= 1e-12)
    assert np.all(np.abs(chart["sync_time_error"]) <= 1e-12)
    # The numerical optimum of residual pitch lies below the chart, closer at speed.
    dk = c.best_residual_ratio[0] - c.chart_ratio[0]
    assert np.all(dk < 0) and abs(dk[-1]) < abs(dk[0])
    text = check_table(c)
    assert "k chart" in text and len(text.splitlines()) == 4 + 3


def test_chart_check_compares_olley_and_equal_frequency_designs():
    """The check's 'olley' design is the car whose front ride frequency is 0.8
    of the rear's and 'equal' the car of equal frequencies: read back from the
    ratio k it stored, f1 / f2 = sqrt(eps / ((1 - eps) k)) by hand (corner
    masses m (1 - eps), m eps), 1e-14; and the olley figures are those of
    that car built by hand (rear k2 = k k1, its ideal damper at zeta 0.5) and
    simulated (the sweep's metrics equal simulate()'s to 1e-9, as above)."""
    car = corner_car()
    eps = SEDAN_A1 / (SEDAN_A1 + SEDAN_A2)
    speeds = np.array([28.0, 60.0]) / 3.6
    r = sweep(car, hc.Step(0.05), speeds, np.linspace(0.7, 2.5, 7), duration=6.0)
    c = check_chart(r)
    olley = c.designs["olley"]["ratio"][0]
    equal = c.designs["equal"]["ratio"][0]
    np.testing.assert_allclose(np.sqrt(eps / ((1 - eps) * olley)), 0.8, rtol=1e-14)
    np.testing.assert_allclose(np.sqrt(eps / ((1 - eps) * equal)), 1.0, rtol=1e-14)
    m_front, m_rear = SEDAN_MASS * (1 - eps), SEDAN_MASS * eps
    k1 = m_front * (2 * math.pi * 1.0) ** 2
    k2 = olley[1] * k1
    hand = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2,
                      hc.Suspension(k1, hc.Damper.ideal(2 * 0.5 * math.sqrt(k1 * m_front))),
                      hc.Suspension(k2, hc.Damper.ideal(2 * 0.5 * math.sqrt(k2 * m_rear))),
                      dynamic_index=1.0)
    m = hc.simulate(hand, hc.Step(0.05), speeds[1], 6.0, 1e-3).metrics()
    for key in ("residual_pitch_rms", "event_pitch_rms", "event_pitch_peak", "sync_time_error"):
        assert c.designs["olley"][key][0, 1] == pytest.approx(getattr(m, key), rel=1e-9,
                                                              abs=1e-13), key


class _Stream:
    """A stderr stand-in that says whether it is a terminal."""

    def __init__(self, terminal):
        self.terminal, self.text = terminal, []

    def isatty(self):
        return self.terminal

    def write(self, text):
        self.text.append(text)

    def flush(self):
        pass


@pytest.mark.parametrize("terminal", [False, True])
def test_default_progress_bar_only_on_a_terminal(monkeypatch, terminal):
    # 21 x 1000 = 21 000 designs, just over the bar's threshold; 0.3 s runs
    # before the rear input (the metrics are not the point here).
    stream = _Stream(terminal)
    monkeypatch.setattr(sys, "stderr", stream)
    sweep(corner_car(), hc.Step(0.05), np.linspace(20.0, 30.0, 1000),
          np.linspace(1.0, 1.4, 21), duration=0.3)
    written = "".join(stream.text)
    if terminal:
        assert "\rsweep [" in written and "21000 designs" in written
        assert written.endswith("\n")
    else:
        assert written == ""


def test_bad_sweep_input():
    car = corner_car()
    with pytest.raises(ValueError, match="speeds"):
        sweep(car, hc.Step(0.05), [0.0, 10.0], RATIOS)
    with pytest.raises(ValueError, match="third axis"):
        sweep(car, hc.Step(0.05), SPEEDS, RATIOS, third=("mass", [1.0]))


def test_smart_drive_uses_the_chart_per_bump():
    car = corner_car()
    bumps = [(0.05, 0.5, 20 / 3.6), (0.03, 0.4, 60 / 3.6)]
    r = drive(car, bumps, design_speed=60 / 3.6, duration=6.0)
    k = hc.chart.stiffness_ratio(car.wheelbase / np.array([20, 60]) * 3.6, car.epsilon, 0.5, 1.0)
    np.testing.assert_allclose(r.ratios["smart"], k, rtol=1e-14)
    # At the design speed the smart and the passive chart car are the same car.
    assert r.metrics["smart"][1] == r.metrics["passive-chart"][1]
    assert all(math.isfinite(r.overall(c, "residual_pitch_rms")) for c in r.metrics)
    with pytest.raises(ValueError, match="minimum speed"):
        drive(car, [(0.05, 0.5, 2 / 3.6)], design_speed=60 / 3.6)
