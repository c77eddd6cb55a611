"""Output points inside a bracket: powers of the one-step map, applied at once.

Within a bracket the road is affine in time, so the augmented state obeys
``z' = Z z`` and output ``j`` of the bracket is ``Phi^j z0`` with
``Phi = exp(Z dt)``. The regime cache holds the powers' mechanical rows for
``j = 1 .. mb - 1``, transposed and side by side (``steps[c, n (j-1) + i] =
(Phi^j)[i, c]``), so the outputs of a bracket are one product of that block
with ``z0``. Every output then depends on ``z0`` alone, not on the output
before it: no chain of dependent sums, and the loop over the block's columns
vectorises (``apply_columns``), about twice as fast as stepping output by
output. Rounding stays that of ``j`` products, as with stepping.
"""

from .jit import jit


@jit
def step_powers(phi, n, count, out):
    """Fill ``out[c, n (j-1) + i] = (phi^j)[i, c]`` for ``j = 1 .. count``.

    Parameters
    ----------
    phi : ndarray, shape (N, N)
        One-step map of the augmented state.
    n : int
        Mechanical rows kept (``2 nq``).
    count : int
        Number of powers.
    out : ndarray, shape (N, >= n count)
        Written in place.
    """
    size = phi.shape[0]
    for i in range(n):
        for c in range(size):
            out[c, i] = phi[i, c]
    for j in range(1, count):
        prev = n * (j - 1)
        base = n * j
        # Row i of phi^(j+1) = (row i of phi^j) phi.
        for i in range(n):
            for c in range(size):
                acc = 0.0
                for m in range(size):
                    acc += out[m, prev + i] * phi[m, c]
                out[c, base + i] = acc


@jit
def used_columns(mat, rows):
    """One past the last column of ``mat[:rows]`` with a non-zero entry (at
    least 3): the entries of ``z`` a product with those rows needs. In
    relative coordinates the road drops out of the mechanical rows (every
    element sees ``a E + b = 0``), so for the generator, the maps and the
    step powers (``block.T``) this is usually ``2 nq``."""
    used = mat.shape[1]
    while used > 3:
        for i in range(rows):
            if mat[i, used - 1] != 0.0:
                return used
        used -= 1
    return used


@jit
def apply_columns(blocks, slot, z, n_cols, col0, width, out, out0):
    """``out[out0 + r] = sum_c block[c, col0 + r] z[c]`` for ``r < width``,
    ``block = blocks[slot]`` (a regime cache's block), over the first
    ``n_cols >= 3`` columns (the rest of ``block`` is zero: :func:`used_columns`
    of ``block.T``; skipping them changes no bit).

    The slot is indexed here rather than by the caller: an array view made
    in the integrator's loop costs two atomic reference-count updates, one
    made in this leaf function is optimised away.

    Columns are taken three at a time in a fixed order (results do not
    depend on ``width`` or on where the slice starts), and the inner loop
    runs over ``r``, independent sums that the compiler vectorises. The
    slices keep the indices provably non-negative (no wraparound test,
    which would stop the vectorisation).
    """
    size = n_cols
    block = blocks[slot]
    dst = out[out0:out0 + width]
    p0 = block[0, col0:col0 + width]
    p1 = block[1, col0:col0 + width]
    p2 = block[2, col0:col0 + width]
    a = z[0]
    b = z[1]
    d = z[2]
    for r in range(width):
        dst[r] = p0[r] * a + p1[r] * b + p2[r] * d
    c = 3
    while c + 3 <= size:
        p0 = block[c, col0:col0 + width]
        p1 = block[c + 1, col0:col0 + width]
        p2 = block[c + 2, col0:col0 + width]
        a = z[c]
        b = z[c + 1]
        d = z[c + 2]
        for r in range(width):
            dst[r] += p0[r] * a + p1[r] * b + p2[r] * d
        c += 3
    while c < size:
        p0 = block[c, col0:col0 + width]
        a = z[c]
        for r in range(width):
            dst[r] += p0[r] * a
        c += 1


@jit
def apply_four_columns(blocks, slot, z, col0, width, out, out0):
    """:func:`apply_columns` for ``n_cols = 4`` (the mechanical state of a
    2-DOF car), in one pass instead of two: the same sums in the same
    order, ``((c0 + c1) + c2) + c3``, so the same bits. A separate kernel
    (the caller picks it): a branch inside :func:`apply_columns` would
    cost it reference counts on its views."""
    block = blocks[slot]
    dst = out[out0:out0 + width]
    p0 = block[0, col0:col0 + width]
    p1 = block[1, col0:col0 + width]
    p2 = block[2, col0:col0 + width]
    p3 = block[3, col0:col0 + width]
    a = z[0]
    b = z[1]
    d = z[2]
    e = z[3]
    for r in range(width):
        dst[r] = p0[r] * a + p1[r] * b + p2[r] * d + p3[r] * e
