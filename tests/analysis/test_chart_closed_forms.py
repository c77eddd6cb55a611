"""halfcar.analysis.chart at hand-worked points, edges and refusals.

zeta = 0.6 makes every closed form exact in decimals: sqrt(1 - zeta^2) = 0.8,
so C(0.6) = pi (1 + 2 / 0.8) = 3.5 pi, and at f1 = 1 Hz (w1 = 2 pi) the
third peak is at C / w1 = 1.75 s.
"""

import math
import re

import numpy as np
import pytest

from halfcar.analysis import chart


def test_third_peak_constant_by_hand():
    assert chart.third_peak_constant(0.6) == pytest.approx(3.5 * math.pi, rel=1e-15)
    # zeta -> 0: pi (1 + 2) = 3 pi, the undamped third peak.
    assert chart.third_peak_constant(1e-9) == pytest.approx(3.0 * math.pi, rel=1e-15)


def test_peak_times_and_heights_by_hand():
    # w = 2 pi, wd = 1.6 pi: pi / wd = 0.625 s, pi / w = 0.5 s.
    np.testing.assert_allclose(chart.peak_times(0.6, 1.0), [0.625, 1.125, 1.75], rtol=1e-15)
    np.testing.assert_allclose(chart.peak_times(0.6, 2.0), [0.3125, 0.5625, 0.875], rtol=1e-15)
    v = math.exp(-0.75 * math.pi)  # exp(-pi 0.6 / 0.8)
    np.testing.assert_allclose(chart.peak_heights(0.6), [1 + v, 1 - v, 1 + v * v], rtol=1e-15)
    # Broadcasting: peaks on the last axis.
    assert chart.peak_times(np.array([0.6, 0.3]), 1.0).shape == (2, 3)
    assert chart.peak_heights(np.array([[0.6], [0.3]])).shape == (2, 1, 3)
    # The third peak of peak_times is C / w.
    assert chart.peak_times(0.3, 1.4)[2] == pytest.approx(
        chart.third_peak_constant(0.3) / (2 * math.pi * 1.4), rel=1e-15)


def test_stiffness_ratio_at_zero_delay_is_the_mass_ratio():
    # tau = 0: both corners at the same frequency, k2/k1 = m2/m1 = eps/(1 - eps).
    assert chart.stiffness_ratio(0.0, 0.44, 0.6, 1.0) == pytest.approx(0.44 / 0.56, rel=1e-15)
    # Half the third-peak time: lag 1/2, k = 4 eps / (1 - eps).
    assert chart.stiffness_ratio(0.875, 0.5, 0.6, 1.0) == pytest.approx(4.0, rel=1e-14)
    assert chart.stiffness_ratio(0.4375, 0.5, 0.6, 2.0) == pytest.approx(4.0, rel=1e-14)


def test_no_flat_ride_at_or_past_the_third_peak_delay():
    # tau = C / w1 = 1.75 s exactly: lag 0, no flat ride (nor past it).
    for tau in (1.75, 2.0, 100.0):
        assert math.isnan(chart.stiffness_ratio(tau, 0.5, 0.6, 1.0))
        assert math.isnan(chart.rear_frequency(tau, 0.6, 1.0))
    assert math.isfinite(chart.stiffness_ratio(1.74, 0.5, 0.6, 1.0))
    assert math.isfinite(chart.rear_frequency(1.74, 0.6, 1.0))


def test_rear_frequency_by_hand():
    assert chart.rear_frequency(0.0, 0.6, 1.3) == pytest.approx(1.3, rel=1e-15)
    # 1 / (1/w1 - tau / C) = 1 / (1/(2 pi) - 0.875 / (3.5 pi)) = 4 pi: 2 Hz.
    assert chart.rear_frequency(0.875, 0.6, 1.0) == pytest.approx(2.0, rel=1e-14)
    # Consistent with the stiffness ratio: k = eps/(1-eps) (f2/f1)^2.
    k = chart.stiffness_ratio(0.5, 0.44, 0.6, 1.0)
    f2 = chart.rear_frequency(0.5, 0.6, 1.0)
    assert k == pytest.approx(0.44 / 0.56 * f2 ** 2, rel=1e-14)


def test_min_speed_by_hand():
    # l w1 / C = 2.6 * 2 pi / (3.5 pi) = 5.2 / 3.5 m/s.
    assert chart.min_speed(2.6, 0.6, 1.0) == pytest.approx(5.2 / 3.5, rel=1e-15)
    assert chart.min_speed(2.6, 0.6, 2.0) == pytest.approx(10.4 / 3.5, rel=1e-15)
    # Below it the stiffness ratio is NaN; tau = l / v.
    assert math.isnan(chart.stiffness_ratio(2.6 / (5.2 / 3.5), 0.5, 0.6, 1.0))


def test_flat_speed_by_hand_and_its_edge():
    # k = 4 at eps 0.5: sqrt(1/4) = 1/2, tau = C/(2 w1) = 0.875 s, v = l / tau.
    assert chart.flat_speed(4.0, 2.6, 0.5, 0.6, 1.0) == pytest.approx(2.6 / 0.875, rel=1e-14)
    assert chart.flat_speed(4.0, 2.6, 0.5, 0.6, 2.0) == pytest.approx(2.6 / 0.4375, rel=1e-14)
    # k = eps / (1 - eps): tau = 0, flat only at infinite speed; below, never.
    assert math.isnan(chart.flat_speed(1.0, 2.6, 0.5, 0.6, 1.0))
    assert math.isnan(chart.flat_speed(0.5, 2.6, 0.5, 0.6, 1.0))
    assert math.isfinite(chart.flat_speed(1.01, 2.6, 0.5, 0.6, 1.0))


def test_olley_ratio_by_hand():
    assert chart.OLLEY_FREQUENCY_RATIO == 0.8
    assert chart.olley_stiffness_ratio(0.5) == pytest.approx(1 / 0.64, rel=1e-15)
    assert chart.olley_stiffness_ratio(0.44, 1.0) == pytest.approx(0.44 / 0.56, rel=1e-15)
    assert chart.olley_stiffness_ratio(0.6, 0.5) == pytest.approx(6.0, rel=1e-15)
    np.testing.assert_allclose(chart.olley_stiffness_ratio(np.array([0.5, 0.6]), 1.0),
                               [1.0, 1.5], rtol=1e-15)


def test_scalars_in_scalars_out():
    for value in (chart.stiffness_ratio(0.3, 0.44, 0.5, 1.0), chart.olley_stiffness_ratio(0.44),
                  chart.rear_frequency(0.3, 0.5, 1.0), chart.min_speed(2.6, 0.5, 1.0),
                  chart.flat_speed(1.5, 2.6, 0.44, 0.5, 1.0),
                  chart.stiffness_ratio(5.0, 0.44, 0.5, 1.0), chart.rear_frequency(5.0, 0.5, 1.0),
                  chart.flat_speed(0.5, 2.6, 0.44, 0.5, 1.0)):
        assert np.ndim(value) == 0 and not isinstance(value, np.ndarray)


@pytest.mark.parametrize("zeta", [0.0, 1.0, -0.2, 1.5, math.nan, math.inf])
def test_bad_zeta_is_named_with_its_value(zeta):
    for call in (lambda: chart.third_peak_constant(zeta), lambda: chart.peak_heights(zeta),
                 lambda: chart.peak_times(zeta, 1.0)):
        with pytest.raises(ValueError) as e:
            call()
        assert str(e.value).startswith(f"zeta = {zeta!r}: ")
        assert "0 < zeta < 1" in str(e.value)


def test_bad_zeta_in_an_array_names_the_first_bad_one():
    with pytest.raises(ValueError) as e:
        chart.third_peak_constant(np.array([0.5, 0.5, 1.2, 0.0]))
    assert str(e.value).startswith("zeta = 1.2: ")


@pytest.mark.parametrize("bad", [0.0, -1.0, math.inf, math.nan])
def test_bad_positive_parameters_are_named(bad):
    cases = [("frequency", "Hz", lambda: chart.peak_times(0.5, bad)),
             ("f1", "Hz", lambda: chart.stiffness_ratio(0.3, 0.44, 0.5, bad)),
             ("f1", "Hz", lambda: chart.rear_frequency(0.3, 0.5, bad)),
             ("f1", "Hz", lambda: chart.min_speed(2.6, 0.5, bad)),
             ("wheelbase", "m", lambda: chart.min_speed(bad, 0.5, 1.0)),
             ("wheelbase", "m", lambda: chart.flat_speed(2.0, bad, 0.44, 0.5, 1.0)),
             ("k", "", lambda: chart.flat_speed(bad, 2.6, 0.44, 0.5, 1.0)),
             ("f1", "Hz", lambda: chart.flat_speed(2.0, 2.6, 0.44, 0.5, bad)),
             ("frequency_ratio", "-", lambda: chart.olley_stiffness_ratio(0.44, bad))]
    for name, unit, call in cases:
        with pytest.raises(ValueError) as e:
            call()
        assert str(e.value) == f"{name} = {bad!r} {unit}: must be a finite number > 0 ({unit})"


def test_bad_positive_in_an_array_names_the_first_bad_one():
    with pytest.raises(ValueError) as e:
        chart.peak_times(0.5, np.array([1.0, -2.0, 0.0]))
    assert str(e.value).startswith("frequency = -2.0 Hz")


@pytest.mark.parametrize("tau", [-1e-9, -1.0, math.inf, math.nan])
def test_bad_delay(tau):
    pattern = rf"^tau = {re.escape(repr(tau))} s: must be a finite number >= 0 \(s\)$"
    with pytest.raises(ValueError, match=pattern):
        chart.stiffness_ratio(tau, 0.44, 0.5, 1.0)
    with pytest.raises(ValueError, match=pattern):
        chart.rear_frequency(tau, 0.5, 1.0)


@pytest.mark.parametrize("eps", [0.0, 1.0, -0.1, 1.1, math.nan])
def test_bad_mass_distribution(eps):
    pattern = rf"^epsilon = {re.escape(repr(eps))}: must be in \(0, 1\) \(a1 / l, -\)$"
    with pytest.raises(ValueError, match=pattern):
        chart.stiffness_ratio(0.3, eps, 0.5, 1.0)
    with pytest.raises(ValueError, match=pattern):
        chart.olley_stiffness_ratio(eps)
    with pytest.raises(ValueError, match=pattern):
        chart.flat_speed(1.5, 2.6, eps, 0.5, 1.0)


def test_edges_of_the_allowed_inputs_are_accepted():
    assert math.isfinite(chart.stiffness_ratio(0.0, 1e-9, 1e-9, 1e-9))
    assert math.isfinite(chart.stiffness_ratio(0.0, 1 - 1e-9, 1 - 1e-9, 1e9))
    assert math.isfinite(chart.olley_stiffness_ratio(1e-9, 1e-9))


def test_no_flat_ride_is_a_quiet_nan():
    # At the edge itself (tau = C / w1: 1.75 s at zeta 0.6, f1 1 Hz; a
    # passive ratio k = eps / (1 - eps): tau = 0) the answer is NaN, with
    # no division warning on the way.
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert math.isnan(chart.rear_frequency(1.75, 0.6, 1.0))
        assert np.isnan(chart.rear_frequency(np.array([1.75, 2.0]), 0.6, 1.0)).all()
        assert math.isnan(chart.flat_speed(1.0, 2.6, 0.5, 0.6, 1.0))
        assert math.isnan(chart.stiffness_ratio(1.75, 0.5, 0.6, 1.0))
