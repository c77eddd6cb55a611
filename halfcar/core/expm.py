"""Matrix exponential of a small dense matrix, as a numba kernel.

Higham's 2005 scaling and squaring with Padé approximants of degree 3, 5, 7,
9 or 13 (N. J. Higham, "The scaling and squaring method for the matrix
exponential revisited", SIAM J. Matrix Anal. Appl. 26(4), 2005).

Why not an eigendecomposition: the state matrices of a half-car can be
defective (a critically damped mode has a repeated eigenvalue with a single
eigenvector), where ``V diag(exp(l)) V^-1`` loses all accuracy. Padé with
scaling and squaring needs no eigenvectors and is backward stable to about
unit roundoff for every matrix.

Products and the one linear solve are written as loops rather than calls to
BLAS and LAPACK: the matrices are small (the mechanical state, the road and
the filters: up to a few dozen), the loops give the same bits on every CPU
(BLAS chooses its kernels by CPU), and they compile to a fraction of the code
numba generates for ``@`` and ``np.linalg.solve``, which every kernel that
fills a regime would otherwise carry.
"""

import numpy as np

from .jit import jit

# Largest 1-norm for which the degree-m Padé approximant reaches unit roundoff
# (Higham 2005, Table 2.3); above theta_13 the matrix is scaled by 2^-s first.
_THETA_3 = 1.495585217958292e-2
_THETA_5 = 2.539398330063230e-1
_THETA_7 = 9.504178996162932e-1
_THETA_9 = 2.097847961257068
_THETA_13 = 5.371920351148152

# Padé coefficients b_0..b_m of each degree.
_B3 = np.array([120.0, 60.0, 12.0, 1.0])
_B5 = np.array([30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0])
_B7 = np.array([17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0])
_B9 = np.array(
    [
        17643225600.0, 8821612800.0, 2075673600.0, 302702400.0, 30270240.0,
        2162160.0, 110880.0, 3960.0, 90.0, 1.0,
    ]
)
_B13 = np.array(
    [
        64764752532480000.0, 32382376266240000.0, 7771770303897600.0,
        1187353796428800.0, 129060195264000.0, 10559470521600.0,
        670442572800.0, 33522128640.0, 1323241920.0, 40840800.0, 960960.0,
        16380.0, 182.0, 1.0,
    ]
)


@jit
def norm1(a):
    """Matrix 1-norm: the largest absolute column sum.

    Parameters
    ----------
    a : ndarray of float64, shape (n, n)

    Returns
    -------
    float
    """
    n = a.shape[0]
    best = 0.0
    for j in range(n):
        col = 0.0
        for i in range(n):
            col += abs(a[i, j])
        if col > best:
            best = col
    return best


@jit
def _product(a, b):
    """``a b`` of two square matrices, each entry summed over ``k`` in
    order. Loops, not BLAS: BLAS picks its kernels (and its use of fused
    multiply-adds) by CPU, so its last bits differ between machines; these
    are the same on every one, and compile to far less code."""
    n = a.shape[0]
    out = np.empty((n, n))
    for i in range(n):
        for j in range(n):
            acc = 0.0
            for k in range(n):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc
    return out


@jit
def _add_scaled(out, c, x):
    """``out += c x`` in place."""
    n = out.shape[0]
    for i in range(n):
        for j in range(n):
            out[i, j] += c * x[i, j]


@jit
def _scaled_identity(n, c):
    """``c I``, shape (n, n)."""
    out = np.zeros((n, n))
    for i in range(n):
        out[i, i] = c
    return out


@jit
def _pade_low(a, b):
    """``U`` and ``V`` of the Padé approximant of odd degree ``m`` = 3..9.

    ``U = A sum_odd b_j A^(j-1)`` and ``V = sum_even b_j A^j``, built from
    the even powers of ``A`` in ``(m + 1) / 2`` products; ``b`` holds
    b_0..b_m, ``m`` odd.
    """
    n = a.shape[0]
    a2 = _product(a, a)
    power = a2
    u_poly = _scaled_identity(n, b[1])
    _add_scaled(u_poly, b[3], a2)
    v = _scaled_identity(n, b[0])
    _add_scaled(v, b[2], a2)
    for k in range(2, (b.shape[0] - 1) // 2 + 1):
        power = _product(power, a2)
        _add_scaled(u_poly, b[2 * k + 1], power)
        _add_scaled(v, b[2 * k], power)
    return _product(a, u_poly), v


@jit
def _pade13_half(a2, a4, a6, b, top):
    """``A6 (b[top] A6 + b[top-2] A4 + b[top-4] A2) + b[top-6] A6 + b[top-8] A4
    + b[top-10] A2 + b[top-12] I``: ``U / A`` for ``top = 13``, ``V`` for 12."""
    n = a2.shape[0]
    inner = np.zeros((n, n))
    _add_scaled(inner, b[top], a6)
    _add_scaled(inner, b[top - 2], a4)
    _add_scaled(inner, b[top - 4], a2)
    out = _product(a6, inner)
    _add_scaled(out, b[top - 6], a6)
    _add_scaled(out, b[top - 8], a4)
    _add_scaled(out, b[top - 10], a2)
    for i in range(n):
        out[i, i] += b[top - 12]
    return out


@jit
def _pade13(a, b):
    """``U`` and ``V`` of the degree-13 Padé approximant, in 6 products."""
    a2 = _product(a, a)
    a4 = _product(a2, a2)
    a6 = _product(a4, a2)
    return _product(a, _pade13_half(a2, a4, a6, b, 13)), _pade13_half(a2, a4, a6, b, 12)


@jit
def _solve_in_place(a, b):
    """Overwrite ``b`` with ``a^-1 b`` (``a`` with its LU factors): Gaussian
    elimination with partial pivoting, as LAPACK's ``dgesv``, in loops (the
    same bits on every CPU). A zero pivot leaves infinities and NaNs, which
    the callers see as a non-finite map."""
    n = a.shape[0]
    m = b.shape[1]
    for col in range(n):
        pivot = col
        largest = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > largest:
                largest = abs(a[r, col])
                pivot = r
        if pivot != col:
            for c in range(n):
                a[col, c], a[pivot, c] = a[pivot, c], a[col, c]
            for c in range(m):
                b[col, c], b[pivot, c] = b[pivot, c], b[col, c]
        d = a[col, col]
        for r in range(col + 1, n):
            f = a[r, col] / d
            a[r, col] = f
            for c in range(col + 1, n):
                a[r, c] -= f * a[col, c]
            for c in range(m):
                b[r, c] -= f * b[col, c]
    for col in range(n - 1, -1, -1):
        for c in range(m):
            acc = b[col, c]
            for k in range(col + 1, n):
                acc -= a[col, k] * b[k, c]
            b[col, c] = acc / a[col, col]


@jit
def expm(a):
    """Matrix exponential ``exp(A)`` by scaling and squaring (Higham 2005).

    Parameters
    ----------
    a : ndarray of float64, shape (n, n)
        Square matrix, any ``n`` (written for ``n`` of 2..50). Not modified.

    Returns
    -------
    ndarray of float64, shape (n, n)
        ``exp(A)``, C-contiguous. All NaN if ``A`` has a non-finite entry.

    Notes
    -----
    The Padé degree is the lowest ``m`` in (3, 5, 7, 9) with
    ``||A||_1 <= theta_m``; otherwise ``A`` is scaled by ``2^-s``,
    ``s = max(0, ceil(log2(||A||_1 / theta_13)))``, the degree-13 approximant
    ``r = (V - U)^-1 (V + U)`` is formed and squared ``s`` times. Every
    product and the solve are plain loops in a fixed order (no BLAS or
    LAPACK): the result is the same to the last bit on every CPU.
    """
    n = a.shape[0]
    finite = True
    for i in range(n):
        for j in range(n):
            if not np.isfinite(a[i, j]):
                finite = False
    if not finite:
        # Guard: an inf or nan has no squaring count s.
        return np.full((n, n), np.nan)
    norm = norm1(a)
    s = 0
    if norm <= _THETA_9:
        # One call site, the coefficients chosen first: LLVM inlines it,
        # and four sites would be four copies.
        b = _B9
        if norm <= _THETA_3:
            b = _B3
        elif norm <= _THETA_5:
            b = _B5
        elif norm <= _THETA_7:
            b = _B7
        u, v = _pade_low(a, b)
    else:
        s = max(0, int(np.ceil(np.log2(norm / _THETA_13))))
        # 2^-s is exact, so the scaling adds no rounding error.
        scale = 2.0 ** (-s)
        scaled = np.empty((n, n))
        for i in range(n):
            for j in range(n):
                scaled[i, j] = a[i, j] * scale
        u, v = _pade13(scaled, _B13)
    # r = (V - U)^-1 (V + U)
    lhs = v - u
    x = v + u
    _solve_in_place(lhs, x)
    for _ in range(s):
        x = _product(x, x)
    return x
