"""The event locator: polynomial evaluation and the first crossing.

Oracles: ``numpy.polyval`` (evaluation, to a few ulps of ``sum |c_j tau^j|``)
and closed-form roots (a truncated cosine series, a product of known
factors), to 1e-14 relative.
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from halfcar.core.locator import first_crossing, poly_value, poly_value_slope


@settings(max_examples=200, deadline=None)
@given(order=st.integers(0, 30), seed=st.integers(0, 2**31), tau=st.floats(0.0, 2.0))
def test_value_and_slope_equal_polyval(order, seed, tau):
    c = np.random.default_rng(seed).normal(size=order + 1) * 0.6 ** np.arange(order + 1)
    value, slope = poly_value_slope(c, order, tau)
    ref = np.polyval(c[::-1], tau)
    scale = np.polyval(np.abs(c[::-1]), tau)
    assert abs(poly_value(c, order, tau) - ref) <= 4e-16 * (order + 1) * scale
    assert abs(value - ref) <= 4e-16 * (order + 1) * scale
    if order > 0:
        d = np.polyder(c[::-1])
        assert abs(slope - np.polyval(d, tau)) <= 4e-16 * (order + 1) * np.polyval(np.abs(d), tau)
    else:
        assert slope == 0.0


def _cosine_series(omega, level, order):
    """Taylor coefficients of ``cos(omega tau) - level``."""
    c = np.array([(-1) ** (j // 2) * omega ** j / math.factorial(j) if j % 2 == 0 else 0.0
                  for j in range(order + 1)])
    c[0] -= level
    return c


@settings(deadline=None)
@given(omega=st.floats(1.0, 60.0), level=st.floats(-0.9, 0.9))
def test_first_crossing_of_a_cosine(omega, level):
    # cos(omega tau) = level first at arccos(level) / omega; the sub-step is
    # 1/16 of a period past it, as in the integrator, so the series is exact.
    root = math.acos(level) / omega
    h = min(root + 2 * math.pi / omega / 16, math.pi / omega)
    order = 40
    c = -_cosine_series(omega, level, order)  # a guard: negative, then crosses up
    tau = first_crossing(c, order, h, 1, False, np.zeros(order + 1))
    assert abs(tau - root) <= 1e-14 * root


def test_double_crossing_inside_one_sub_step():
    # g = (tau - 0.3)(tau - 0.7): positive, dips below zero, back up. The end
    # values have the same sign; the extremum test must still find 0.3.
    c = np.array([0.21, -1.0, 1.0])
    tau = first_crossing(c, 2, 1.0, 0, False, np.zeros(3))
    assert abs(tau - 0.3) <= 1e-15


def test_no_crossing_and_already_outside():
    work = np.zeros(3)
    assert first_crossing(np.array([-1.0, 0.1, 0.0]), 2, 1.0, 1, False, work) == -1.0
    # A switching guard already positive at the start points out at once.
    assert first_crossing(np.array([0.5, 0.1, 0.0]), 2, 1.0, 1, False, work) == 0.0
