"""The closed-form step response of one uncoupled axle (halfcar.core.axle).

Oracle: the scipy solve_ivp reference (tests/oracles/scipy_reference.py,
DOP853 rtol 1e-12, restarted at every damper switch it locates), run on a
diagonal mass matrix written from the corner masses. Tolerances: switch
(extremum) times 1e-9 s, heave along the whole run 1e-10 m (the oracle's own
accuracy), for steps up and down, linear, ideal and bilinear dampers,
undamped and heavily damped (zeta 0.9) regimes.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from halfcar.core import axle
from halfcar.core.axle import C_IM, C_RE, DIRECTION, START, Z_IM, Z_RE

from ..oracles.scipy_reference import simulate_reference

MASS = 650.0       # kg, a corner
STIFFNESS = 2.6e4  # N/m: 1.005 Hz


def rows(inv_mass, k, c_ext, c_comp, h, horizon, n_max=64):
    seg = np.zeros((n_max, axle.N_COLUMNS))
    n = axle.step_segments(inv_mass, k, c_ext, c_comp, h, horizon, seg)
    return seg, n


def heave(seg, n, h, t):
    """The rows' heave at local times ``t`` (from the columns, by the
    documented form u = Re(C e^(z tau)))."""
    out = np.empty_like(t)
    for i, ti in enumerate(t):
        row = 0 if ti < 0 else max(r for r in range(1, n) if seg[r, START] <= ti)
        c = complex(seg[row, C_RE], seg[row, C_IM])
        z = complex(seg[row, Z_RE], seg[row, Z_IM])
        tau = 0.0 if row == 0 else ti - seg[row, START]
        out[i] = h + (c * np.exp(z * tau)).real
    return out


def oracle(k, c_ext, c_comp, h, t_eval):
    """The front axle of the reference car (a second, identical corner on
    the rear, never excited: the mass matrix is diagonal)."""
    road_t = [np.array([0.0, 0.0]), np.array([1e3, 1e3])]
    road_h = [np.array([0.0, h]), np.array([0.0, 0.0])]
    return simulate_reference(np.diag([MASS, MASS]), [k, k], [c_ext, c_ext], [c_comp, c_comp],
                              road_t, road_h, t_eval)


CASES = {
    # name: (zeta_ext, zeta_comp, h)
    "ideal up": (0.5, 0.0, 0.05),
    "ideal down": (0.5, 0.0, -0.05),
    "linear up": (0.3, 0.3, 0.05),
    "bilinear down": (0.4, 0.15, -0.03),
    "undamped": (0.0, 0.0, 0.05),
    "heavily damped": (0.9, 0.0, 0.05),
}


@pytest.mark.parametrize("name", sorted(CASES))
def test_against_the_solve_ivp_oracle(name):
    zeta_e, zeta_c, h = CASES[name]
    critical = 2.0 * math.sqrt(STIFFNESS * MASS)
    c_ext, c_comp = zeta_e * critical, zeta_c * critical
    duration = 6.0
    seg, n = rows(1.0 / MASS, STIFFNESS, c_ext, c_comp, h, duration)
    assert n > 1
    t = np.linspace(0.0, duration, 1201)
    ref = oracle(STIFFNESS, c_ext, c_comp, h, t)
    assert np.max(np.abs(heave(seg, n, h, t) - ref["q"][:, 0])) < 1e-10
    # Each switch of the damper is an extremum of the heave: the rows' starts.
    starts = seg[2:n, START]
    starts = starts[starts <= duration]
    switches = ref["switch_times"][ref["switch_axle"] == 0]
    if c_ext == c_comp:
        # A linear damper never switches: its extrema are the oracle's zeros of x'.
        v = ref["qdot"][1:, 0]  # (x' = 0 at t = 0 without an impulse)
        flips = t[2:][np.sign(v[1:]) != np.sign(v[:-1])]
        assert len(flips) == len(starts)
        assert np.max(np.abs(flips - starts)) < t[1] - t[0]
    else:
        # The oracle locates a switch to its atol (1e-14 m) over the heave's
        # acceleration: to 1e-9 s while the extremum is above some 1e-5 m.
        big = np.abs(seg[2:2 + len(starts), C_RE]) > 1e-5
        assert len(switches) >= big.sum() and big.sum() >= 2
        assert np.max(np.abs(switches[:big.sum()] - starts[big])) < 1e-9


def test_the_jump_is_the_compression_impulse():
    # A step up through c_comp: x'(0+) = c_comp h / m; the ideal damper none.
    h = 0.05
    for c_comp in (0.0, 900.0):
        seg, n = rows(1.0 / MASS, STIFFNESS, 2000.0, c_comp, h, 1.0)
        c, z = complex(seg[1, C_RE], seg[1, C_IM]), complex(seg[1, Z_RE], seg[1, Z_IM])
        assert (c * z).real == pytest.approx(c_comp * h / MASS, rel=1e-14, abs=1e-18)
        assert seg[1, DIRECTION] == 1.0  # rising: the extension regime
        assert seg[1, Z_RE] == pytest.approx(-0.5 * 2000.0 / MASS, rel=1e-15)


def test_half_cycles_after_the_first_last_half_a_damped_period():
    seg, n = rows(1.0 / MASS, STIFFNESS, 2000.0, 0.0, 0.05, 8.0)
    omega = math.sqrt(STIFFNESS / MASS)
    for r in range(2, n - 1):
        sigma = -seg[r, Z_RE]
        omega_d = math.sqrt(omega ** 2 - sigma ** 2)
        assert seg[r + 1, START] - seg[r, START] == pytest.approx(math.pi / omega_d, rel=1e-13)
        # ... and end at rest: u' = Re(C z e^(z tau)) = 0 there.
        c, z = complex(seg[r, C_RE], seg[r, C_IM]), complex(seg[r, Z_RE], seg[r, Z_IM])
        rate = (c * z * np.exp(z * (seg[r + 1, START] - seg[r, START]))).real
        assert abs(rate) < 1e-14 * abs(c * z)


def test_a_short_table_is_reported():
    seg, n = rows(1.0 / MASS, STIFFNESS, 2000.0, 0.0, 0.05, 50.0, n_max=8)
    assert n == -1


def test_third_peak_by_the_lobe_rule():
    h = 0.05
    seg, n = rows(1.0 / MASS, STIFFNESS, 2000.0, 0.0, h, 10.0)
    # The extrema alternate about the level; the third is the third peak.
    values = h + seg[2:n, C_RE]
    count, time, value = axle.third_peak.python_twin(seg, n, h, 0.0, 10.0)
    assert count == 4.0
    assert time == seg[4, START] and value == values[2]
    # Before its time it is not seen; a band wider than the third overshoot
    # leaves the later extrema within it.
    assert axle.third_peak.python_twin(seg, n, h, 0.0, seg[4, START] * (1 - 1e-15))[0] == 2.0
    band = abs(values[2] - h) * 1.0001
    count, time, _ = axle.third_peak.python_twin(seg, n, h, band, 10.0)
    assert count == 2.0 and math.isnan(time)


@settings(max_examples=40, deadline=None)
@given(zeta_e=st.floats(0.0, 0.97), ratio=st.floats(0.0, 1.0),
       h=st.floats(0.005, 0.2) | st.floats(-0.2, -0.005), f=st.floats(0.5, 3.0))
def test_random_axles_end_each_half_cycle_at_an_extremum(zeta_e, ratio, h, f):
    # Invariants of any valid axle: rows start where u' = 0 (after the
    # first), directions alternate, extrema alternate about the level and
    # shrink, the heave is continuous across rows.
    k = MASS * (2 * math.pi * f) ** 2
    c_ext = zeta_e * 2 * math.sqrt(k * MASS)
    seg, n = rows(1.0 / MASS, k, c_ext, ratio * c_ext, h, 5.0, n_max=128)
    assert n > 2
    for r in range(1, n - 1):
        c, z = complex(seg[r, C_RE], seg[r, C_IM]), complex(seg[r, Z_RE], seg[r, Z_IM])
        tau = seg[r + 1, START] - seg[r, START]
        assert tau > 0.0
        end = c * np.exp(z * tau)
        assert abs((end * z).real) <= 1e-12 * abs(c * z) + 1e-300
        assert end.real == pytest.approx(seg[r + 1, C_RE], rel=1e-12, abs=1e-15)
        assert seg[r + 1, DIRECTION] == -seg[r, DIRECTION]
    u = seg[2:n, C_RE]
    assert np.all(np.sign(u[1:]) == -np.sign(u[:-1]))
    assert np.all(np.abs(u[1:]) <= np.abs(u[:-1]) * (1 + 1e-15))
