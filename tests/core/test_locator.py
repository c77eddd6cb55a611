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


@settings(max_examples=100, deadline=None)
@given(order=st.integers(0, 30), seed=st.integers(0, 2**31), tau=st.floats(-1.0, 1.0))
def test_value_and_slope_against_exact_rational_sums(order, seed, tau):
    # Oracle: the polynomial summed exactly in rationals (fractions), the
    # float coefficients and tau taken as exact. Four Horner chains in tau^4
    # stay within 1e-15 of sum |c_j tau^j| (value) and of the slope's sum.
    from fractions import Fraction
    rng = np.random.default_rng(seed)
    c = np.full(order + 4, 1e300)  # entries past the order must not be read
    c[:order + 1] = rng.normal(size=order + 1) / np.array(
        [float(math.factorial(j)) for j in range(order + 1)])
    exact = sum(Fraction(float(c[j])) * Fraction(tau) ** j for j in range(order + 1))
    exact_slope = sum(j * Fraction(float(c[j])) * Fraction(tau) ** (j - 1)
                      for j in range(1, order + 1))
    scale = sum(abs(c[j]) * abs(tau) ** j for j in range(order + 1))
    slope_scale = sum(j * abs(c[j]) * abs(tau) ** (j - 1) for j in range(1, order + 1))
    value, slope = poly_value_slope(c, order, tau)
    assert abs(poly_value(c, order, tau) - float(exact)) <= 1e-15 * scale
    assert abs(value - float(exact)) <= 1e-15 * scale
    assert abs(slope - float(exact_slope)) <= 1e-15 * slope_scale


@settings(max_examples=300, deadline=None)
@given(fraction=st.floats(0.02, 0.98), omega=st.floats(1.0, 60.0))
def test_first_crossing_is_the_first_float_past_the_root(fraction, omega):
    # g = sin(omega tau + phi), phi < 0: one crossing at -phi / omega inside a
    # bracket of 1/16 period, as in the integrator (order 19, the bracket's).
    # The answer is within 1e-15 relative of the closed-form root (the
    # float polynomial's values near its root carry noise of ~eps sum
    # |c_j tau^j|, i.e. ~4e-16 of the root here; 6.2e-16 is the worst of
    # 20 000 samples) and on the far side of it (g(tau) >= 0). This also
    # covers a Newton step below one float, which once sent the search
    # bisecting back across the bracket.
    h = 2 * math.pi / omega / 16
    phi = -fraction * omega * h
    order = 19
    c = np.array([math.sin(phi + j * math.pi / 2) * omega ** j / math.factorial(j)
                  for j in range(order + 1)])
    root = -phi / omega
    tau = first_crossing(c.copy(), order, h, 1, False, np.zeros(order + 1))
    assert abs(tau - root) <= 1e-15 * root
    assert poly_value(c, order, tau) >= 0.0
