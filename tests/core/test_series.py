"""The local series: order choice and the short state steps.

Oracle: ``scipy.linalg.expm`` of the augmented generator (Padé, an
independent method). On a sub-step within a bracket the series must agree
to round-off: 1e-14 of the state's size.
"""

import numpy as np
import scipy.linalg
from hypothesis import given, settings
from hypothesis import strategies as st

from halfcar.core.series import (ORDER_THRESHOLDS, ROW_STRIDE, propagate_series, row_series,
                                 series_coefficients, series_order)


def _generator(rng, n_mech, n_road):
    """A damped mechanical block (mechanical rows use only mechanical
    columns, as in relative coordinates) and road kinematics y' = rate."""
    nq = n_mech // 2
    size = n_mech + 2 * n_road + 1
    z = np.zeros((size, size))
    z[:nq, nq:n_mech] = np.eye(nq)
    k = rng.uniform(20.0, 400.0, size=(nq, nq))
    c = rng.uniform(0.5, 15.0, size=(nq, nq))
    z[nq:n_mech, :nq] = -(k + k.T) / 2
    z[nq:n_mech, nq:n_mech] = -(c + c.T) / 2
    z[n_mech:n_mech + n_road, n_mech + n_road:n_mech + 2 * n_road] = np.eye(n_road)
    return z


def _state_rows(z, order, n_mech):
    size = z.shape[0]
    rows = np.zeros((1, n_mech, size, 41))
    for i in range(n_mech):
        unit = np.zeros(size)
        unit[i] = 1.0
        row_series(unit, z, order, rows[0, i])
    return rows


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**31), n_mech=st.sampled_from([2, 4, 6, 8]),
       fraction=st.floats(0.0, 1.0))
def test_short_step_equals_expm(seed, n_mech, fraction):
    rng = np.random.default_rng(seed)
    n_road = 2
    z_mat = _generator(rng, n_mech, n_road)
    rho = np.max(np.abs(np.linalg.eigvals(z_mat[:n_mech, :n_mech])))
    h_max = 2 * np.pi / 16 / rho           # one bracket
    tau = fraction * h_max
    order = series_order(rho * h_max)
    state = rng.normal(size=z_mat.shape[0])
    state[-1] = 1.0
    out = np.zeros_like(state)
    propagate_series(_state_rows(z_mat, order, n_mech), 0, 0, state, tau, order, n_mech,
                     n_mech, out, np.zeros(ROW_STRIDE * n_mech))
    ref = scipy.linalg.expm(z_mat * tau) @ state
    scale = np.max(np.abs(state))
    assert np.max(np.abs(out[:n_mech] - ref[:n_mech])) <= 1e-14 * scale
    # The road entries are copied: the integrator sets them exactly in time.
    assert np.array_equal(out[n_mech:], state[n_mech:])


def test_series_rows_give_the_guard_polynomial():
    """``rows[j] . z`` are the Taylor coefficients of ``row . exp(Z t) z``."""
    rng = np.random.default_rng(3)
    z_mat = _generator(rng, 4, 2)
    row = rng.normal(size=z_mat.shape[0])
    order = 18
    table = np.zeros((2, 1, z_mat.shape[0], 41))
    row_series(row, z_mat, order, table[1, 0])
    state = rng.normal(size=z_mat.shape[0])
    coef = np.zeros(41)
    series_coefficients(table, 1, 0, state, order, z_mat.shape[0], coef, 0)
    for tau in (0.0, 1e-3, 0.02):
        ref = row @ scipy.linalg.expm(z_mat * tau) @ state
        value = np.polyval(coef[:order + 1][::-1], tau)
        assert abs(value - ref) <= 1e-13 * np.sum(np.abs(row)) * np.max(np.abs(state))


def test_series_order_truncates_below_round_off():
    for rho_tau in (0.0, 1e-3, 0.1, 0.39, 1.0):
        order = series_order(rho_tau)
        # The first dropped term, relative to the first: far below 2^-52.
        dropped = rho_tau ** (order + 1) / float(np.prod(np.arange(1, order + 2)))
        assert dropped <= 1e-18


def _order_by_the_rule(rho_tau):
    """The order rule multiplied out, one division per term (the reference
    for the kernel's table of steps): terms while the next exceeds 1e-18 of
    the first, at most 200, plus four safety terms."""
    term = 1.0
    j = 0
    while term > 1e-18 and j < 200:
        j += 1
        term *= rho_tau / j
    return j + 4


def test_series_order_is_the_rule_at_every_step_and_around_it():
    # Exact, not close: the table must give the loop's answer for every
    # float, so it is checked where it could go wrong, at its steps (each
    # threshold and the floats either side) and at the ends.
    points = [0.0, -0.0, -1.0, np.nan, np.inf, -np.inf, 5e-324, 1e-300, 1e300, 1.7e308]
    for t in ORDER_THRESHOLDS:
        points += [np.nextafter(t, 0.0), t, np.nextafter(t, np.inf)]
    for x in points:
        assert series_order(x) == _order_by_the_rule(x), x


@settings(max_examples=300, deadline=None)
@given(st.floats(min_value=0.0, max_value=1e4, allow_nan=False))
def test_series_order_is_the_rule_for_any_length(rho_tau):
    assert series_order(rho_tau) == _order_by_the_rule(rho_tau)
