"""The one event locator: first crossing of an exact local polynomial.

Every event in halfcar (a damper switch, a knee, a tyre lift-off, an extremum
of an output) is the first sign change of ``g(tau) = sum_j c_j tau^j`` on a
sub-step ``(0, h]``, where ``c`` are the exact series coefficients of an affine
function of the state (:mod:`halfcar.core.series`). The sub-step is short
against the fastest period of the regime, so ``g`` has at most one extremum
in it: with opposite signs at the ends it crosses exactly once, and with the
same sign a possible double crossing is caught by locating that extremum.

Every function has one exit (see ``bracketed_root``): numba then keeps no
reference counts on the coefficient arrays across the calls, whose atomic
updates cost as much as a Newton step. The small polynomial evaluations are
inlined by LLVM; inlining them at numba level as well cost compile time and
measured no faster (``benchmarks/cold_start.py``).
"""

import numpy as np

from .jit import jit

_MAX_ITERATIONS = 200


@jit(always_inline=True)
def _chain_tops(c, order):
    """The top power ``top`` of the four chains in ``y = tau^4`` and their
    leading coefficients ``c[4 top + r]``; a chain without a coefficient at
    the top power starts from zero (exact: ``0 y + c = c``)."""
    top = order // 4
    rest = order - 4 * top
    p0 = c[4 * top]
    p1 = c[4 * top + 1] if rest >= 1 else 0.0
    p2 = c[4 * top + 2] if rest >= 2 else 0.0
    p3 = c[4 * top + 3] if rest >= 3 else 0.0
    return top, p0, p1, p2, p3


@jit(always_inline=True)
def poly_value(c, order, tau):
    """``sum_j c[j] tau^j`` by four interleaved Horner chains in
    ``y = tau^4`` (``P_r(y) = sum_i c[4 i + r] y^i``, then
    ``P_0 + tau P_1 + tau^2 (P_2 + tau P_3)``): the locator waits on each
    value, so the length of the chain is the cost, a quarter of plain
    Horner's."""
    if order < 4:
        acc = c[order]
        for j in range(order - 1, -1, -1):
            acc = acc * tau + c[j]
        return acc
    x2 = tau * tau
    y = x2 * x2
    top, p0, p1, p2, p3 = _chain_tops(c, order)
    for i in range(top - 1, -1, -1):
        b = 4 * i
        p0 = p0 * y + c[b]
        p1 = p1 * y + c[b + 1]
        p2 = p2 * y + c[b + 2]
        p3 = p3 * y + c[b + 3]
    return (p0 + tau * p1) + x2 * (p2 + tau * p3)


@jit(always_inline=True)
def poly_value_slope(c, order, tau):
    """Value and derivative of ``sum_j c[j] tau^j`` at ``tau``, by the four
    chains of :func:`poly_value` and their derivatives in ``y = tau^4``:
    ``p' = P_1 + 2 tau P_2 + 3 tau^2 P_3 + 4 tau^3 (P_0' + tau P_1' +
    tau^2 (P_2' + tau P_3'))``."""
    if order < 4:
        value = c[order]
        slope = 0.0
        for j in range(order - 1, -1, -1):
            slope = slope * tau + value
            value = value * tau + c[j]
        return value, slope
    x2 = tau * tau
    y = x2 * x2
    top, p0, p1, p2, p3 = _chain_tops(c, order)
    d0 = 0.0
    d1 = 0.0
    d2 = 0.0
    d3 = 0.0
    for i in range(top - 1, -1, -1):
        b = 4 * i
        d0 = d0 * y + p0
        d1 = d1 * y + p1
        d2 = d2 * y + p2
        d3 = d3 * y + p3
        p0 = p0 * y + c[b]
        p1 = p1 * y + c[b + 1]
        p2 = p2 * y + c[b + 2]
        p3 = p3 * y + c[b + 3]
    value = (p0 + tau * p1) + x2 * (p2 + tau * p3)
    slope = (p1 + 2.0 * tau * p2 + 3.0 * x2 * p3) + \
        4.0 * tau * x2 * ((d0 + tau * d1) + x2 * (d2 + tau * d3))
    return value, slope


@jit
def bracketed_root(c, order, lo, hi, f_lo, f_hi):
    """Root of the polynomial in ``[lo, hi]`` where ``f_lo``, ``f_hi`` differ in sign.

    Newton's method safeguarded by bisection (``rtsafe``), to one float.
    Returns the first float at or after the crossing (the side of ``f_hi``),
    so the state there is never before the event.
    """
    # One exit, while loops with flags: an early return (or a ``break``)
    # leaves numba reference-count updates on ``c`` that it cannot prune,
    # two atomic operations per call.
    hi_positive = f_hi > 0.0
    root = np.nan
    x = hi
    f = 0.0
    df = 0.0
    searching = f_hi != 0.0
    if searching:
        # Start from the secant point: Newton then converges in a few steps.
        x = lo - f_lo * (hi - lo) / (f_hi - f_lo)
        if not lo < x < hi:
            x = 0.5 * (lo + hi)
        f, df = poly_value_slope(c, order, x)
    else:
        root = hi
    dx_old = hi - lo
    dx = dx_old
    iteration = 0
    while searching and iteration < _MAX_ITERATIONS:
        iteration += 1
        if f == 0.0:
            root = x
            searching = False
            continue
        if (f > 0.0) == hi_positive:
            hi = x
        else:
            lo = x
        newton = df != 0.0
        if newton:
            x_new = x - f / df
            if x_new == x:
                # The step is below one float: converged (bisecting on
                # would only wander off and back). On the far side of the
                # crossing x is the answer; on the near side the closing
                # steps below start from the next float.
                if (f > 0.0) == hi_positive:
                    root = x
                else:
                    x = np.nextafter(x, hi)
                searching = False
                continue
            newton = lo < x_new < hi and abs(2.0 * f) <= abs(dx_old * df)
        dx_old = dx
        if newton:
            dx = x - x_new
            x = x_new
        else:
            dx = 0.5 * (hi - lo)
            x = lo + dx
        if x <= lo or x >= hi or dx == 0.0:
            searching = False
        else:
            f, df = poly_value_slope(c, order, x)
            searching = abs(dx) > 2.2e-16 * abs(x)
    # Close the bracket to adjacent floats: step towards hi until past the root.
    steps = 0
    while root != root and steps < 8 and lo < x < hi:
        f = poly_value(c, order, x)
        if f == 0.0 or (f > 0.0) == hi_positive:
            root = x
        else:
            x = np.nextafter(x, hi)
            steps += 1
    c.shape  # noqa: B018 -- c lives to the exit on every path (see above)
    return hi if root != root else root


@jit
def first_crossing(c, order, h, direction, zero_start, work):
    """Time of the first sign change of the polynomial on ``(0, h]``.

    Parameters
    ----------
    c : ndarray, shape (>= order + 1,)
        Series coefficients of ``g`` at the start of the sub-step; used as
        scratch (overwritten where ``g(0) = 0``).
    order : int
        Highest power.
    h : float
        Sub-step length (s).
    direction : int
        ``+1``: a switching guard, whose branch is the region ``g < 0``; only
        a crossing to ``g >= 0`` counts. ``0``: an observer; any sign change.
    zero_start : bool
        ``g(0)`` is zero by construction (an event just happened on it): the
        constant term is dropped and the side is read from the first
        non-zero derivative.
    work : ndarray, shape (>= order + 1,)
        Scratch space.

    Returns
    -------
    float
        ``tau`` in ``(0, h]``; ``0.0`` if a switching guard already points
        out of its branch at the start; ``-1.0`` if there is no crossing.
    """
    shift = 0
    if zero_start or c[0] == 0.0 or (direction > 0 and c[0] > 0.0):
        shift = 1
        # A tangency at the start: the side is that of the first non-zero
        # derivative (g = tau^shift * p, p(0) != 0).
        while shift < order and c[shift] == 0.0:
            shift += 1
    p_order = order - shift
    # Divide by tau^shift in place (``c`` is the caller's scratch): a view
    # c[shift:] passed on would cost atomic reference counting each call.
    if shift > 0:
        for j in range(p_order + 1):
            c[j] = c[j + shift]
    p0 = c[0]
    # One exit (see bracketed_root).
    tau = -1.0
    if p0 == 0.0:
        tau = -1.0
    elif direction > 0 and p0 > 0.0:
        tau = 0.0
    else:
        positive = p0 > 0.0
        p_h = poly_value(c, p_order, h)
        if (p_h > 0.0) != positive or p_h == 0.0:
            # Opposite signs at the ends: with at most one extremum inside,
            # exactly one crossing (no need to locate the extremum).
            tau = bracketed_root(c, p_order, 0.0, h, p0, p_h)
        elif p_order > 1:
            # The same sign at both ends: a double crossing is possible only
            # if the polynomial turns inside, at the extremum (a root of its
            # derivative) that must then lie across zero.
            for j in range(p_order):
                work[j] = (j + 1) * c[j + 1]
            d0 = work[0]
            d_h = poly_value(work, p_order - 1, h)
            if d0 * d_h < 0.0:
                t_ext = bracketed_root(work, p_order - 1, 0.0, h, d0, d_h)
                p_ext = poly_value(c, p_order, t_ext)
                if (p_ext > 0.0) != positive or p_ext == 0.0:
                    tau = bracketed_root(c, p_order, 0.0, t_ext, p0, p_ext)
    c.shape  # noqa: B018 -- both arrays live to the exit (see bracketed_root)
    work.shape  # noqa: B018
    return tau


@jit
def second_crossing(c, order, first, h, work):
    """The second sign change of the polynomial on ``(first, h]``.

    For an observer whose rate has the same sign at both ends of the
    sub-step but crossed zero at ``first``: it turned once in between (at
    most once on a sub-step) and crossed back. ``c`` holds the whole
    series (not shifted); ``work`` is scratch of ``order`` entries.

    Returns
    -------
    float
        ``tau`` in ``(first, h]``, or ``-1.0`` if the polynomial does not
        cross back (a tangency at the turn).
    """
    for j in range(order):
        work[j] = (j + 1) * c[j + 1]
    # Where it turns: the derivative's root after the first crossing.
    turn = first
    d_first = poly_value(work, order - 1, first)
    d_h = poly_value(work, order - 1, h)
    if d_first * d_h < 0.0:
        turn = bracketed_root(work, order - 1, first, h, d_first, d_h)
    p_turn = poly_value(c, order, turn)
    p_h = poly_value(c, order, h)
    tau = -1.0
    if p_turn != 0.0 and ((p_turn > 0.0) != (p_h > 0.0) or p_h == 0.0):
        tau = bracketed_root(c, order, turn, h, p_turn, p_h)
    c.shape  # noqa: B018 -- both arrays live to the exit (see bracketed_root)
    work.shape  # noqa: B018
    return tau
