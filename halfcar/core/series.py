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


from .jit import jit

# Terms are added until the next one is below this fraction of the first:
# well under one unit in the last place of float64 (2**-52 = 2.2e-16).
_TRUNCATION = 1e-18
# Extra terms beyond the scalar estimate: the state mixes units (m, m/s), and
# a non-normal generator's powers may exceed rho**j for small j.
_SAFETY_TERMS = 4


@jit
def series_order(rho_tau):
    """Number of series terms for an interval of spectral length ``rho_tau``.

    Parameters
    ----------
    rho_tau : float
        Spectral radius of the generator (1/s) times the interval (s).

    Returns
    -------
    int
        Highest power ``J`` to keep.
    """
    term = 1.0
    j = 0
    while term > _TRUNCATION and j < 200:
        j += 1
        term *= rho_tau / j
    return j + _SAFETY_TERMS


@jit
def row_series(row, generator, order, out):
    """Coefficient rows ``out[j] = row Z^j / j!`` for ``j = 0 .. order``.

    Parameters
    ----------
    row : ndarray, shape (N,)
        Affine function of the augmented state.
    generator : ndarray, shape (N, N)
        Augmented generator ``Z``.
    order : int
        Highest power.
    out : ndarray, shape (>= order + 1, N)
        Written in place.
    """
    size = row.shape[0]
    for i in range(size):
        out[0, i] = row[i]
    for j in range(1, order + 1):
        for col in range(size):
            acc = 0.0
            for i in range(size):
                acc += out[j - 1, i] * generator[i, col]
            out[j, col] = acc / j


@jit
def series_coefficients(rows, state, order, n_cols, out):
    """Polynomial coefficients ``out[j] = rows[j] . z`` for ``j = 0 .. order``,
    over the first ``n_cols`` entries (the rows are zero beyond them)."""
    for j in range(order + 1):
        acc = 0.0
        for i in range(n_cols):
            acc += rows[j, i] * state[i]
        out[j] = acc


@jit
def propagate_series(generator, state, tau, order, n_mech, n_cols, out, tmp):
    """The exact state ``out = exp(Z tau) z`` by the series (Horner form).

    Only for ``rho tau`` within a bracket, where the series is truncated
    below round-off. Only the first ``n_mech`` (mechanical) rows are summed:
    the rows below are road kinematics (``y' = rate``, ``rate' = 0``,
    ``1' = 0``) whose flow is exactly ``z_i + tau Z[i] . z``. ``tmp`` is
    scratch of at least ``n_mech`` entries. The mechanical rows of ``Z`` are
    zero beyond column ``n_cols`` (in relative coordinates the road drops
    out of them): those columns are skipped, which changes no bit.
    """
    size = state.shape[0]
    for i in range(size):
        out[i] = state[i]
    for j in range(order, 0, -1):
        scale = tau / j
        for i in range(n_mech):
            # Three partial sums: each Horner step waits on the one before,
            # so the length of this chain of adds is the cost.
            a0 = 0.0
            a1 = 0.0
            a2 = 0.0
            col = 0
            while col + 3 <= n_cols:
                a0 += generator[i, col] * out[col]
                a1 += generator[i, col + 1] * out[col + 1]
                a2 += generator[i, col + 2] * out[col + 2]
                col += 3
            while col < n_cols:
                a0 += generator[i, col] * out[col]
                col += 1
            tmp[i] = (a0 + a1) + a2
        for i in range(n_mech):
            out[i] = state[i] + scale * tmp[i]
    for i in range(n_mech, size):
        acc = 0.0
        for col in range(size):
            acc += generator[i, col] * state[col]
        out[i] = state[i] + tau * acc
