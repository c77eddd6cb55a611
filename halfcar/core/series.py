"""The local Taylor series of the exact solution between events.

Between events the augmented state ``z = [q, q', y, y', 1]`` obeys the constant
linear ODE ``z' = Z z``; so ``z(t0 + tau) = sum_j Z^j z(t0) tau^j / j!``
exactly, and any affine function ``g = row . z`` of the state is, along the
solution, the power series ``sum_j (row Z^j / j!) . z(t0) tau^j``. On a
bracketing sub-step (``rho tau <= 2 pi / 16``, ``rho`` the spectral radius)
the series is truncated far below round-off, so these polynomials are the exact
solution to the last bit that float64 holds, and cost a few multiply-adds to
evaluate: that is what makes exact event location cheap.
"""

import numpy as np

from .jit import jit

# Terms are added until the next one is below this fraction of the first:
# well under one unit in the last place of float64 (2**-52 = 2.2e-16).
_TRUNCATION = 1e-18
# Extra terms beyond the scalar estimate: the state mixes units (m, m/s), and
# a non-normal generator's powers may exceed rho**j for small j.
_SAFETY_TERMS = 4
_MAX_TERMS = 200


def terms_needed(rho_tau):
    """The rule of :func:`series_order` without its safety terms, on an
    array: the first ``j`` (at most 200) where ``prod_k (rho_tau / k)``,
    multiplied out in float64 in that order, falls to ``_TRUNCATION``."""
    rho_tau = np.asarray(rho_tau, dtype=np.float64)
    term = np.ones_like(rho_tau)
    j = np.zeros(rho_tau.shape, dtype=np.int64)
    with np.errstate(over="ignore"):  # rho_tau near inf: the loop's inf too
        for k in range(1, _MAX_TERMS + 1):
            going = term > _TRUNCATION
            j[going] = k
            term[going] = term[going] * (rho_tau[going] / np.float64(k))
    return j


def _order_thresholds():
    """``T[k - 1]``: the least float64 ``rho_tau >= 0`` whose count of terms
    (:func:`terms_needed`) exceeds ``k``, for ``k = 1 .. 199``.

    Each product of the rule only grows with ``rho_tau`` (a correctly
    rounded multiply or divide of non-negative numbers is monotone), so the
    count is a step function of ``rho_tau`` and these are its steps, found
    by bisection on the ordered bit patterns of the non-negative floats."""
    k = np.arange(1, _MAX_TERMS, dtype=np.int64)
    lo = np.zeros(k.size, dtype=np.int64)  # bits of 0.0: one term
    hi = np.full(k.size, np.array(np.inf).view(np.int64))  # 200 terms
    while np.any(hi - lo > 1):
        mid = lo + (hi - lo) // 2
        above = terms_needed(mid.view(np.float64)) > k
        hi = np.where(above, mid, hi)
        lo = np.where(above, lo, mid)
    return hi.view(np.float64)


#: Where :func:`series_order` steps up: its rule's loop of divisions,
#: solved once for every answer (at import, some 20 ms).
ORDER_THRESHOLDS = _order_thresholds()


@jit(always_inline=True)
def series_order(rho_tau):
    """Number of series terms for an interval of spectral length ``rho_tau``.

    The first ``j`` where ``prod_{k <= j} rho_tau / k`` falls below
    ``1e-18``, plus four safety terms. Read off the steps of that rule
    (:data:`ORDER_THRESHOLDS`): the same answer, bit for bit, as multiplying
    it out, without a chain of a dozen divisions on every interval.

    Parameters
    ----------
    rho_tau : float
        Spectral radius of the generator (1/s) times the interval (s).

    Returns
    -------
    int
        Highest power ``J`` to keep.
    """
    j = 1
    # NaN and rho_tau <= 0 stop at once (one term), as the rule's loop does.
    while j < _MAX_TERMS and ORDER_THRESHOLDS[j - 1] <= rho_tau:
        j += 1
    return j + _SAFETY_TERMS


@jit
def row_series(row, generator, order, out):
    """Coefficient rows ``out[:, j] = row Z^j / j!`` for ``j = 0 .. order``,
    stored by column (``out[c, j]``): the coefficients of one state entry
    are then contiguous, and :func:`series_coefficients` vectorises over
    the order.

    Parameters
    ----------
    row : ndarray, shape (N,)
        Affine function of the augmented state.
    generator : ndarray, shape (N, N)
        Augmented generator ``Z``.
    order : int
        Highest power.
    out : ndarray, shape (N, >= order + 1)
        Written in place.
    """
    size = row.shape[0]
    for i in range(size):
        out[i, 0] = row[i]
    for j in range(1, order + 1):
        for col in range(size):
            acc = 0.0
            for i in range(size):
                acc += out[i, j - 1] * generator[i, col]
            out[col, j] = acc / j


@jit(always_inline=True)
def series_coefficients(table, slot, row, state, order, n_cols, out, out0):
    """Polynomial coefficients ``out[out0 + j] = rows[j] . z`` for
    ``j = 0 .. order``, ``rows = table[slot, row]`` (a regime cache's series
    rows), over the first ``n_cols`` entries (the rows are zero beyond them).

    Indexed in place, no views: a view passed between kernels costs two
    atomic reference-count updates (see :func:`halfcar.core.steps.apply_columns`).
    """
    # Column by column, each over all orders: independent sums that
    # vectorise, added in the same order (c = 0, 1, ...) as a dot product.
    base = max(out0, 0)  # provably non-negative: no wraparound test
    a = state[0]
    for j in range(order + 1):
        out[base + j] = table[slot, row, 0, j] * a
    for c in range(1, n_cols):
        a = state[c]
        for j in range(order + 1):
            out[base + j] += table[slot, row, c, j] * a


#: Scratch entries :func:`propagate_series` needs per mechanical row.
ROW_STRIDE = 48


@jit
def propagate_series(rows, slot, row0, state, tau, order, n_mech, n_cols, out, tmp):
    """The mechanical state ``out[:n_mech] = (exp(Z tau) z)[:n_mech]`` by the
    series, the rest of ``z`` copied (the caller sets the road entries, known
    exactly in time).

    ``rows[slot, row0 + i]`` holds the series rows ``e_i Z^j / j!`` of
    mechanical entry ``i`` (:func:`row_series`), so each entry is a
    polynomial in ``tau`` whose coefficients are independent dot products
    (they vectorise); the polynomials are then summed by Horner's rule side
    by side, four at a time. Stepping ``z`` itself by Horner's rule on the
    matrix instead chains every step on the one before, and costs about
    twice as much. Only for ``rho tau`` within a bracket, where the series
    is truncated below round-off. The rows are zero beyond column
    ``n_cols`` (in relative coordinates the road drops out of the
    mechanical rows): those columns are skipped, which changes no bit.
    ``tmp`` is scratch of ``ROW_STRIDE * n_mech`` entries.
    """
    size = state.shape[0]
    # The coefficients: series_coefficients written out (a call from this
    # loop keeps a reference-count pair per row that numba cannot prune).
    for i in range(n_mech):
        base = i * ROW_STRIDE
        r = row0 + i
        a = state[0]
        for j in range(order + 1):
            tmp[base + j] = rows[slot, r, 0, j] * a
        for c in range(1, n_cols):
            a = state[c]
            for j in range(order + 1):
                tmp[base + j] += rows[slot, r, c, j] * a
    i = 0
    while i + 4 <= n_mech:
        b0 = i * ROW_STRIDE  # offsets into tmp, not views (no reference counts)
        b1, b2, b3 = b0 + ROW_STRIDE, b0 + 2 * ROW_STRIDE, b0 + 3 * ROW_STRIDE
        a0, a1, a2, a3 = tmp[b0 + order], tmp[b1 + order], tmp[b2 + order], tmp[b3 + order]
        for j in range(order - 1, -1, -1):
            a0 = a0 * tau + tmp[b0 + j]
            a1 = a1 * tau + tmp[b1 + j]
            a2 = a2 * tau + tmp[b2 + j]
            a3 = a3 * tau + tmp[b3 + j]
        out[i], out[i + 1], out[i + 2], out[i + 3] = a0, a1, a2, a3
        i += 4
    while i < n_mech:
        b0 = i * ROW_STRIDE
        a0 = tmp[b0 + order]
        for j in range(order - 1, -1, -1):
            a0 = a0 * tau + tmp[b0 + j]
        out[i] = a0
        i += 1
    for i in range(n_mech, size):
        out[i] = state[i]
