"""Sections of flat buffers, cut one after another as C-ordered arrays.

The regime cache and the integrator's packed inputs cross from Python as
flat float64 and int64 buffers (two arrays cost a call less than forty);
these cut the arrays back out inside numba. Each returns the view and where
the next section starts; ``align`` rounds a section's length up to a
multiple of that many entries (1: sections back to back).
"""

from .jit import jit


@jit
def section_length(count, align):
    """``count`` rounded up to a multiple of ``align``."""
    return (count + align - 1) // align * align


@jit
def cut(buf, at, count, align):
    """``buf[at:at + count]`` and the next section's start."""
    return buf[at:at + count], at + section_length(count, align)


@jit
def cut2(buf, at, a, b, align):
    """A section of shape (a, b)."""
    flat, after = cut(buf, at, a * b, align)
    return flat.reshape((a, b)), after


@jit
def cut3(buf, at, a, b, c, align):
    """A section of shape (a, b, c)."""
    flat, after = cut(buf, at, a * b * c, align)
    return flat.reshape((a, b, c)), after


@jit
def cut4(buf, at, a, b, c, d, align):
    """A section of shape (a, b, c, d)."""
    flat, after = cut(buf, at, a * b * c * d, align)
    return flat.reshape((a, b, c, d)), after
