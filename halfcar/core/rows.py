"""Affine functions of the augmented state as rows: values, their round-off
scale, and the tolerances that say when one is zero.

Every guard, observer and metric of the kernel is a row ``r`` with value
``r . z``. Its round-off lives on the scale ``sum |r_i z_i|``, not on the
value, so the tests below compare with that.
"""

from .jit import jit

#: Relative size (of the terms of a sum) below which a value counts as zero.
ZERO_TOL = 1e-12
#: Time resolution, as a fraction of the run's length: a guard that would
#: reach zero within it counts as at zero (events are located to round-off
#: of the time, so the state at an event holds ``g ~ g' ulp(t)``, not 0).
TIME_TOL = 1e-12


@jit(always_inline=True)
def dot_scale(row, z):
    """``row . z`` and ``sum |row_i z_i|`` (the scale its round-off lives on)."""
    acc = 0.0
    scale = 0.0
    for i in range(z.shape[0]):
        term = row[i] * z[i]
        acc += term
        scale += abs(term)
    return acc, scale


@jit(always_inline=True)
def dot_scale_slot(rows, slot, g, z, n_cols):
    """:func:`dot_scale` of the cached row ``rows[slot, g]`` over its first
    ``n_cols`` entries (it is zero beyond them).

    Cached rows are indexed in place throughout the loop: an array view
    made there costs two atomic reference-count updates each time.
    """
    acc = 0.0
    scale = 0.0
    for i in range(n_cols):
        term = rows[slot, g, i] * z[i]
        acc += term
        scale += abs(term)
    return acc, scale


@jit(always_inline=True)
def row_dot(rows, r, z):
    """``rows[r] . z`` without a view of the row."""
    acc = 0.0
    for i in range(z.shape[0]):
        acc += rows[r, i] * z[i]
    return acc


@jit(always_inline=True)
def at_zero(g, scale, rate, time_scale):
    """Whether a guard value ``g`` is zero up to round-off: within the
    relative tolerance of its terms, or reached within the time resolution
    at its ``rate``."""
    return abs(g) <= ZERO_TOL * scale + abs(rate) * TIME_TOL * time_scale


@jit(always_inline=True)
def matvec(mat, vec, out):
    """``out = mat @ vec``."""
    for i in range(mat.shape[0]):
        acc = 0.0
        for j in range(vec.shape[0]):
            acc += mat[i, j] * vec[j]
        out[i] = acc


@jit(always_inline=True)
def abs_matvec(mat, vec, out):
    """``out = |mat| @ |vec|``: the size of the terms of ``mat @ vec``, which
    its round-off is relative to (carried along a chain of products, it
    bounds the round-off of ``Z^j z``)."""
    for i in range(mat.shape[0]):
        acc = 0.0
        for j in range(vec.shape[0]):
            acc += abs(mat[i, j]) * abs(vec[j])
        out[i] = acc
