"""Exact window metrics of the difference of two uncoupled axles.

The front and rear heave of an uncoupled car (:mod:`halfcar.core.axle`) are
chains of half-cycles ``u(tau) = Re(C e^(z tau))`` about the step's level,
the rear's shifted by the wheelbase delay. Their difference
``d = x2 - x1 = u2 - u1`` (m) over a window is cut at every switch of
either axle into *pieces* on which both are single exponentials,
``d(s) = Re(p e^(z2 s)) - Re(q e^(z1 s))`` (``s`` from the piece's start),
and on each piece:

* ``int d^2 ds`` is a sum of six integrals ``int e^(w s) ds`` (``w`` the
  sums of ``z1, z2`` and their conjugates), in closed form
  (:func:`_exp_integral`; a series of ``(e^x - 1) / x`` where ``|w L|`` is
  small, so no digits cancel);
* the largest ``|d|`` is at the piece's ends or at a zero of ``d'``,
  found by bisection with certified exclusion and then Newton
  (:func:`_piece_peak`): ``|d''|`` and ``|d'''|`` are bounded on the
  piece (``|e^(z s)| <= 1``), so a part where ``d'`` keeps its sign by more
  than the bound allows, or where ``|d|`` cannot exceed the best value yet,
  is dropped, and a part where ``d'`` is monotone has at most one zero.

The coefficients are carried from piece to piece by the exponentials the
integrals need anyway (two complex exponentials per piece).
"""

import cmath
import math

import numpy as np

from .axle import C_IM, C_RE, START, Z_IM, Z_RE
from .jit import jit

_SERIES_BELOW = 0.5   # |w L| under which (e^x - 1) / x is summed as a series
_SERIES_TERMS = 15    # 0.5^15 / 16! < 2e-18
# 1 / (k + 1) for the series' Horner steps (a product, not a complex division).
_RECIPROCALS = np.array([1.0 / (k + 1) for k in range(_SERIES_TERMS + 1)])
_MAX_DEPTH = 48       # bisections of a piece before its ends must do
_MAX_SPLITS = 4096    # parts of a piece bisected, at most
_NEWTON_STEPS = 60


@jit(always_inline=True)
def _locate(seg, n, offset, t):
    """The row of ``seg`` (``n`` rows, shifted by ``offset`` s) holding time
    ``t`` (s): the last one starting at or before it, 0 (rest) before all."""
    lo = 0
    hi = n - 1
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if offset + seg[mid, START] <= t:
            lo = mid
        else:
            hi = mid - 1
    seg.shape  # noqa: B018
    return lo


@jit(always_inline=True)
def _coefficient(seg, row, offset, t):
    """``(C e^(z (t - start)), z)`` of ``row`` at time ``t``: the piece's
    coefficient there (the rest row is constant)."""
    c = complex(seg[row, C_RE], seg[row, C_IM])
    z = complex(seg[row, Z_RE], seg[row, Z_IM])
    if row > 0:
        c = c * cmath.exp(z * (t - (offset + seg[row, START])))
    seg.shape  # noqa: B018
    return c, z


@jit(always_inline=True)
def _exp_integral(w, ew, length):
    """``int_0^L e^(w s) ds`` given ``ew = e^(w L)``."""
    x = w * length
    out = 0j
    if x.real * x.real + x.imag * x.imag < _SERIES_BELOW * _SERIES_BELOW:
        # L (e^x - 1) / x = L sum x^k / (k + 1)!, by Horner.
        acc = 1.0 + 0j
        for k in range(_SERIES_TERMS, 0, -1):
            acc = 1.0 + acc * (x * _RECIPROCALS[k])
        out = length * acc
    else:
        out = (ew - 1.0) * w.conjugate() / (w.real * w.real + w.imag * w.imag)
    return out


@jit(always_inline=True)
def _real_exp_integral(w, length):
    """``int_0^L e^(w s) ds`` for a real ``w`` (``expm1``: no cancellation)."""
    x = w * length
    out = length * (1.0 + 0.5 * x)  # to round-off while |x| < 1e-8 (and no
    if abs(x) >= 1e-8:              # division by a subnormal w)
        out = math.expm1(x) / w
    return out


@jit(always_inline=True)
def _square_integral(p, z2, e2, q, z1, e1, length):
    """``int_0^L (Re(p e^(z2 s)) - Re(q e^(z1 s)))^2 ds``, ``e_i = e^(z_i L)``.

    With ``D = P - Q``: ``(Re D)^2 = (|D|^2 + Re D^2) / 2``.
    """
    pp = (p.real * p.real + p.imag * p.imag) * _real_exp_integral(2.0 * z2.real, length)
    qq = (q.real * q.real + q.imag * q.imag) * _real_exp_integral(2.0 * z1.real, length)
    pq = (p * q.conjugate() * _exp_integral(z2 + z1.conjugate(), e2 * e1.conjugate(),
                                            length)).real
    sq = (p * p * _exp_integral(2.0 * z2, e2 * e2, length)
          - 2.0 * p * q * _exp_integral(z1 + z2, e1 * e2, length)
          + q * q * _exp_integral(2.0 * z1, e1 * e1, length)).real
    return 0.5 * (pp + qq - 2.0 * pq) + 0.5 * sq


@jit(always_inline=True)
def _difference(p, z2, q, z1, s):
    """``(d, d', d'')`` at ``s`` on a piece."""
    a = p * cmath.exp(z2 * s)
    b = q * cmath.exp(z1 * s)
    return ((a - b).real, (a * z2 - b * z1).real, (a * z2 * z2 - b * z1 * z1).real)


@jit(always_inline=True)
def _root(p, z2, q, z1, lo, g_lo, hi):
    """The zero of ``d'`` in ``[lo, hi]`` where it is monotone and changes
    sign (``g_lo = d'(lo)``): Newton kept inside the bracket, bisection where
    it leaves it. Returns ``d`` there."""
    x = 0.5 * (lo + hi)
    value = 0.0
    steps = 0
    going = True
    while going:
        value, g, dg = _difference(p, z2, q, z1, x)
        if g == 0.0:
            going = False
        else:
            if (g > 0.0) == (g_lo > 0.0):
                lo = x
                g_lo = g
            else:
                hi = x
            nxt = x - g / dg if dg != 0.0 else 0.5 * (lo + hi)
            if not (lo < nxt < hi):
                nxt = 0.5 * (lo + hi)
            steps += 1
            # d is flat at its extremum: a time good to 1e-10 of the piece
            # gives d to round-off.
            if abs(nxt - x) <= 1e-12 * (hi - lo + abs(x)) or steps >= _NEWTON_STEPS:
                going = False
                value = _difference(p, z2, q, z1, nxt)[0]
            x = nxt
    return value


@jit(always_inline=True)
def _piece_peak(p, z2, q, z1, length, best, stack):
    """The largest of ``best`` and ``|d|`` at the zeros of ``d'`` inside a
    piece of length ``length`` (s) (and at the points it samples on the way,
    none of which can exceed the true largest ``|d|``). ``stack``: scratch,
    shape (_MAX_DEPTH + 2, 9)."""
    ap = abs(p)
    aq = abs(q)
    m1 = abs(z1)
    m2 = abs(z2)
    bound2 = ap * m2 * m2 + aq * m1 * m1            # bounds |d''| on the piece
    bound3 = ap * m2 * m2 * m2 + aq * m1 * m1 * m1  # and |d'''|
    d_a, g_a, h_a = _difference(p, z2, q, z1, 0.0)
    d_b, g_b, h_b = _difference(p, z2, q, z1, length)
    best = max(best, abs(d_a), abs(d_b))
    # An excess below the round-off of d's values cannot be told from them.
    noise = 4e-16 * (ap + aq)
    splits = 0
    # A part per row: s, d, d', d'' at both ends, and its depth.
    stack[0, 0] = 0.0
    stack[0, 1] = d_a
    stack[0, 2] = g_a
    stack[0, 3] = h_a
    stack[0, 4] = length
    stack[0, 5] = d_b
    stack[0, 6] = g_b
    stack[0, 7] = h_b
    stack[0, 8] = 0.0
    top = 1
    while top > 0:
        top -= 1
        s_a = stack[top, 0]
        d_a = stack[top, 1]
        g_a = stack[top, 2]
        h_a = stack[top, 3]
        s_b = stack[top, 4]
        d_b = stack[top, 5]
        g_b = stack[top, 6]
        h_b = stack[top, 7]
        depth = stack[top, 8]
        width = s_b - s_a
        split = False
        excess = 0.125 * bound2 * width * width
        if max(abs(d_a), abs(d_b)) + excess <= best or excess <= noise:
            pass  # |d| inside exceeds its ends by at most bound2 width^2 / 8
        elif g_a * g_b > 0.0 and abs(g_a) + abs(g_b) > bound2 * width:
            pass  # d' keeps its sign
        elif h_a * h_b > 0.0 and abs(h_a) + abs(h_b) > bound3 * width:
            # d' monotone: one zero where it changes sign, none otherwise.
            if g_a * g_b <= 0.0:
                best = max(best, abs(_root(p, z2, q, z1, s_a, g_a, s_b)))
        elif depth < _MAX_DEPTH and splits < _MAX_SPLITS:
            split = True
            splits += 1
        # (past the limits -- a part some 1e-14 of the piece, or a d flat to
        # round-off over it, which only identical axles give -- the values
        # sampled stand for it)
        if split:
            mid = 0.5 * (s_a + s_b)
            d_m, g_m, h_m = _difference(p, z2, q, z1, mid)
            best = max(best, abs(d_m))
            stack[top, 4] = mid
            stack[top, 5] = d_m
            stack[top, 6] = g_m
            stack[top, 7] = h_m
            stack[top, 8] = depth + 1.0
            stack[top + 1, 0] = mid
            stack[top + 1, 1] = d_m
            stack[top + 1, 2] = g_m
            stack[top + 1, 3] = h_m
            stack[top + 1, 4] = s_b
            stack[top + 1, 5] = d_b
            stack[top + 1, 6] = g_b
            stack[top + 1, 7] = h_b
            stack[top + 1, 8] = depth + 1.0
            top += 2
    stack.shape  # noqa: B018
    return best


@jit(always_inline=True)
def heave_at(seg, n, offset, height, t):
    """One axle's heave (m) at time ``t`` (s): rows ``seg`` (``n`` of them)
    from its input at ``offset`` (s), a step of ``height`` (m)."""
    row = _locate(seg, n, offset, t)
    c, _ = _coefficient(seg, row, offset, t)
    return height + c.real


@jit(entry=True)
def window_metrics(front, n_front, t_front, rear, n_rear, t_rear, a, b, want_peak, stack):
    """``int_a^b d^2 dt`` (m^2 s) and, with ``want_peak``, the largest
    ``|d|`` (m) over ``[a, b]`` (s), ``d = x2 - x1``.

    Parameters
    ----------
    front, rear : ndarray, shape (n_max, N_COLUMNS)
        Each axle's rows (:func:`halfcar.core.axle.step_segments`).
    n_front, n_rear : int
        Rows used.
    t_front, t_rear : float
        Each axle's input (s): its rows' local time 0.
    a, b : float
        The window (s), ``a <= b``, inside both tables' horizons.
    want_peak : bool
    stack : ndarray, shape (_MAX_DEPTH + 2, 9)
        Scratch.

    Returns
    -------
    (float, float)
        The integral, and the peak (0 without ``want_peak``).
    """
    i = _locate(front, n_front, t_front, a)
    j = _locate(rear, n_rear, t_rear, a)
    q, z1 = _coefficient(front, i, t_front, a)
    p, z2 = _coefficient(rear, j, t_rear, a)
    s0 = a
    total = 0.0
    best = 0.0
    while s0 < b:
        f_next = t_front + front[i + 1, START] if i + 1 < n_front else math.inf
        r_next = t_rear + rear[j + 1, START] if j + 1 < n_rear else math.inf
        s1 = min(f_next, r_next, b)
        length = s1 - s0
        e1 = 1.0 + 0j
        e2 = 1.0 + 0j
        if length > 0.0:
            e1 = cmath.exp(z1 * length)
            e2 = cmath.exp(z2 * length)
            total += _square_integral(p, z2, e2, q, z1, e1, length)
            if want_peak:
                best = _piece_peak(p, z2, q, z1, length, best, stack)
        # A new row starts from its own coefficient, exactly; a row going on
        # carries its coefficient by the piece's exponential.
        if s1 == f_next:
            i += 1
            q = complex(front[i, C_RE], front[i, C_IM])
            z1 = complex(front[i, Z_RE], front[i, Z_IM])
        else:
            q = q * e1
        if s1 == r_next:
            j += 1
            p = complex(rear[j, C_RE], rear[j, C_IM])
            z2 = complex(rear[j, Z_RE], rear[j, Z_IM])
        else:
            p = p * e2
        s0 = s1
    front.shape  # noqa: B018
    rear.shape  # noqa: B018
    stack.shape  # noqa: B018
    return total, best


#: Rows of :func:`window_metrics`'s scratch.
STACK_ROWS = _MAX_DEPTH + 2
