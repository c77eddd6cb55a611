"""Sections of flat buffers, cut one after another as C-ordered arrays.

The regime cache and the integrator's packed inputs cross from Python as
flat float64 and int64 buffers (two arrays cost a call less than forty);
these cut the arrays back out inside numba. Each returns the view and where
the next section starts; ``align`` rounds a section's length up to a
multiple of that many entries (1: sections back to back).

The views are made by :func:`view_as`, not ``reshape``: numba's reshape
formats the shapes into its error message, and that string machinery (a
dozen unicode kernels) was compiled into every kernel that cut a buffer.
"""

from numba.core import cgutils, types
from numba.core.imputils import impl_ret_borrowed
from numba.extending import intrinsic
from numba.np.arrayobj import make_array, populate_array

from .jit import jit


@intrinsic
def view_as(typingctx, array, shape):
    """``array`` (C-contiguous, any number of dimensions) seen as a
    C-contiguous array of ``shape`` (a tuple of ints), without a copy.

    The caller guarantees that ``shape`` holds exactly ``array.size``
    entries (:func:`cut2` and the others check it); nothing else is
    checked. The view keeps the array's memory alive, as a reshape does.
    """
    if not (isinstance(array, types.Array) and array.layout == "C"
            and isinstance(shape, types.UniTuple) and isinstance(shape.dtype, types.Integer)):
        return None
    view = array.copy(ndim=shape.count, layout="C")

    def codegen(context, builder, signature, args):
        source = make_array(signature.args[0])(context, builder, args[0])
        intp = context.get_value_type(types.intp)
        dims = [builder.sext(d, intp) if d.type.width < intp.width else d
                for d in cgutils.unpack_tuple(builder, args[1])]
        strides = []
        stride = source.itemsize
        for d in reversed(dims):
            strides.insert(0, stride)
            stride = builder.mul(stride, d)
        out = make_array(view)(context, builder)
        populate_array(out, data=source.data, shape=dims, strides=strides,
                       itemsize=source.itemsize, meminfo=source.meminfo,
                       parent=source.parent)
        return impl_ret_borrowed(context, builder, view, out._getvalue())

    return view(array, shape), codegen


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
    if flat.shape[0] != a * b:
        raise ValueError("buffer shorter than its sections")
    return view_as(flat, (a, b)), after


@jit
def cut3(buf, at, a, b, c, align):
    """A section of shape (a, b, c)."""
    flat, after = cut(buf, at, a * b * c, align)
    if flat.shape[0] != a * b * c:
        raise ValueError("buffer shorter than its sections")
    return view_as(flat, (a, b, c)), after


@jit
def cut4(buf, at, a, b, c, d, align):
    """A section of shape (a, b, c, d)."""
    flat, after = cut(buf, at, a * b * c * d, align)
    if flat.shape[0] != a * b * c * d:
        raise ValueError("buffer shorter than its sections")
    return view_as(flat, (a, b, c, d)), after
