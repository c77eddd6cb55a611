"""Window metrics of two uncoupled axles (halfcar.core.axle_pair).

The rows here are written by hand (any damped exponentials, not only step
responses), so the integral and the peak are tested as what they are: of
the function the rows define. Oracles: scipy ``quad`` (to 1e-15 of the scale below) of
``d^2`` on each smooth piece, and the largest ``|d|`` by a dense grid
refined with ``minimize_scalar`` (xatol 1e-13). Tolerances: integrals
1e-13 of ``int (|u1| + |u2|)^2``, peaks 1e-13 m (against a 1e-12 m refined
oracle).
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import quad
from scipy.optimize import minimize_scalar

from halfcar.core import axle_pair
from halfcar.core.axle import N_COLUMNS

STACK = np.empty((axle_pair.STACK_ROWS, 9))


def table(h, pieces):
    """Rows: the rest (u = -h), then ``pieces`` = [(start, C, z), ...]."""
    seg = np.zeros((len(pieces) + 1, N_COLUMNS))
    seg[0] = (-np.inf, -h, 0.0, 0.0, 0.0, 0.0)
    for r, (start, c, z) in enumerate(pieces, 1):
        seg[r] = (start, c.real, c.imag, z.real, z.imag, 1.0)
    return seg


def u_of(seg, offset, side="right"):
    """``u(t)`` of a table shifted by ``offset`` (s), from its columns (at a
    row's start: that row, or with ``side="left"`` the limit from before:
    hand-written rows need not join)."""
    def u(t):
        starts = offset + seg[1:, 0]
        row = int(np.searchsorted(starts, t, side=side))  # 0: the rest
        c = complex(seg[row, 1], seg[row, 2])
        z = complex(seg[row, 3], seg[row, 4])
        return (c * np.exp(z * (t - starts[row - 1]))).real if row else c.real
    return u


def oracle(front, t_front, rear, t_rear, a, b):
    uf, ur = u_of(front, t_front), u_of(rear, t_rear)
    d = lambda t: ur(t) - uf(t)
    cuts = sorted({a, b} | {t for t in np.concatenate([t_front + front[1:, 0],
                                                       t_rear + rear[1:, 0]]) if a < t < b})
    scale = sum(quad(lambda t: (abs(ur(t)) + abs(uf(t))) ** 2, lo, hi, limit=200)[0]
                for lo, hi in zip(cuts[:-1], cuts[1:]))
    # To 1e-15 of the scale (a hundredth of the test's tolerance): an
    # integral near zero has no relative accuracy to ask for.
    total = sum(quad(lambda t: d(t) ** 2, lo, hi, epsabs=1e-15 * scale / len(cuts),
                     epsrel=1e-13, limit=200)[0]
                for lo, hi in zip(cuts[:-1], cuts[1:]))
    grid = np.linspace(a, b, 4001)
    values = np.abs([d(t) for t in grid])
    best = values.max()
    uf_left, ur_left = u_of(front, t_front, "left"), u_of(rear, t_rear, "left")
    best = max([best] + [abs(ur_left(t) - uf_left(t)) for t in cuts[1:]]
               + [d(t) for t in cuts[:-1]] + [-d(t) for t in cuts[:-1]])
    for i in np.flatnonzero((values[1:-1] >= values[:-2]) & (values[1:-1] >= values[2:])) + 1:
        r = minimize_scalar(lambda t: -abs(d(t)), bounds=(grid[i - 1], grid[i + 1]),
                            method="bounded", options={"xatol": 1e-13})
        best = max(best, -r.fun)
    return total, scale, best


def metrics(front, t_front, rear, t_rear, a, b):
    return axle_pair.window_metrics(front, len(front), t_front, rear, len(rear), t_rear, a, b,
                                    True, STACK)


def osc(f, zeta):
    w = 2 * math.pi * f
    return complex(-zeta * w, w * math.sqrt(1 - zeta ** 2))


NAMED = {
    # Front and rear the same frequency, undamped: z2 + conj(z1) = 0 (the
    # series branch at w = 0 exactly).
    "equal undamped": (table(0.05, [(0.0, 0.04 - 0.01j, osc(1.0, 0.0))]), 0.1,
                       table(0.05, [(0.0, -0.05 + 0.0j, osc(1.0, 0.0))]), 0.5, 0.3, 3.0),
    # Nearly equal damped frequencies, switches on both sides.
    "near equal": (table(0.05, [(0.0, -0.05 - 0.02j, osc(1.0, 0.4)),
                                (0.6, 0.02 + 0.001j, osc(1.0, 0.0)),
                                (1.1, -0.015 + 0.004j, osc(1.0, 0.4))]), 0.0,
                   table(0.05, [(0.0, -0.05 - 0.01j, osc(1.001, 0.4)),
                                (0.55, 0.021 + 0.0j, osc(1.001, 0.0))]), 0.2, 0.0, 2.5),
    # A window reaching back before the rear's input (its rest row) and
    # switches of both at the same instant.
    "rest and coincident": (table(0.05, [(0.0, -0.05 + 0.03j, osc(1.2, 0.5)),
                                         (0.7, 0.01 - 0.002j, osc(1.2, 0.0))]), 0.0,
                            table(0.05, [(0.0, -0.05 - 0.0j, osc(0.9, 0.5)),
                                         (0.3, 0.03 + 0.01j, osc(0.9, 0.0))]), 0.4, 0.1, 2.0),
    # A grazing extremum: d' touches zero (d = -u1 before the rear input,
    # u1 a slow decay with a small ripple).
    "stiff against soft": (table(0.05, [(0.0, -0.05 - 0.0j, osc(8.0, 0.2))]), 0.0,
                           table(0.05, [(0.0, -0.05 + 0.0j, osc(0.6, 0.9))]), 0.9, 0.0, 3.0),
}


@pytest.mark.parametrize("name", sorted(NAMED))
def test_named_windows_against_quadrature(name):
    front, t_front, rear, t_rear, a, b = NAMED[name]
    total, peak = metrics(front, t_front, rear, t_rear, a, b)
    ref, scale, ref_peak = oracle(front, t_front, rear, t_rear, a, b)
    assert abs(total - ref) <= 1e-13 * scale
    assert peak == pytest.approx(ref_peak, abs=1e-13)
    assert peak >= ref_peak - 1e-15  # never below a value d takes


def test_the_window_is_additive():
    front, t_front, rear, t_rear, a, b = NAMED["near equal"]
    whole = metrics(front, t_front, rear, t_rear, a, b)
    cut = 0.5 * (a + b) + 0.0123
    left = metrics(front, t_front, rear, t_rear, a, cut)
    right = metrics(front, t_front, rear, t_rear, cut, b)
    assert left[0] + right[0] == pytest.approx(whole[0], rel=1e-13)
    assert max(left[1], right[1]) == whole[1]


def test_without_the_peak_the_integral_is_the_same():
    front, t_front, rear, t_rear, a, b = NAMED["rest and coincident"]
    with_peak = metrics(front, t_front, rear, t_rear, a, b)
    alone = axle_pair.window_metrics(front, len(front), t_front, rear, len(rear), t_rear, a, b,
                                     False, STACK)
    assert alone == (with_peak[0], 0.0)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(0.3, 3.0), st.floats(0.0, 0.95),
                          st.floats(-0.06, 0.06), st.floats(-0.06, 0.06),
                          st.floats(0.05, 0.8)), min_size=2, max_size=6),
       st.floats(0.0, 1.0), st.floats(0.0, 1.5))
def test_random_tables_against_quadrature(spec, delay, a):
    # Any chain of damped exponentials (front: the first half, rear: the
    # rest), any delay and window.
    half = max(1, len(spec) // 2)
    tables = []
    for part in (spec[:half], spec[half:] or spec[:1]):
        t, pieces = 0.0, []
        for f, zeta, cr, ci, length in part:
            pieces.append((t, complex(cr, ci), osc(f, zeta)))
            t += length
        tables.append(table(0.05, pieces))
    front, rear = tables
    b = a + 1.7
    total, peak = metrics(front, 0.0, rear, delay, a, b)
    ref, scale, ref_peak = oracle(front, 0.0, rear, delay, a, b)
    assert abs(total - ref) <= 1e-13 * scale
    assert peak == pytest.approx(ref_peak, abs=1e-13)


def test_identical_axles_in_phase_end():
    # d = 0 on a moving piece (the same rows, no delay): nothing bounds the
    # slope away from zero, and the search must still end (its part cap),
    # with the peak at round-off.
    rows = table(0.05, [(0.0, -0.05 - 0.02j, osc(1.0, 0.3)), (0.6, 0.03 + 0.0j, osc(1.0, 0.0))])
    total, peak = metrics(rows, 0.0, rows.copy(), 0.0, 0.0, 2.0)
    assert abs(total) < 1e-18 and peak == 0.0  # (the six terms cancel to 1e-19)
