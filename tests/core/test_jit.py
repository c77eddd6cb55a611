"""halfcar's jit wrapper: one signature per kernel, whatever constants its
callers pass (numba alone compiles a specialisation per literal argument:
``integrate`` twice, 20 s each, before the wrapper typed them plainly)."""

import numpy as np

from halfcar.core.jit import Kernel, jit
from halfcar.core.locator import poly_value_slope


@jit(cache=False)
def _scaled(x, twice):
    return 2.0 * x if twice else x


@jit(cache=False)
def _with_constants():
    # Literal ints and bools at two call sites.
    return _scaled(3.0, True) + _scaled(4.0, False) + _scaled(5, True)


@jit(cache=False)
def _with_variables(x, twice):
    return _scaled(x, twice)


def test_constants_and_variables_share_one_signature():
    assert _with_constants() == 6.0 + 4.0 + 10.0
    assert _with_variables(5.0, True) == 10.0
    # 5 (an int) is not unified with 5.0: a plain int64 signature of its own,
    # but no literal ones.
    sigs = {tuple(str(t) for t in sig) for sig in _scaled.signatures}
    assert sigs == {("float64", "bool"), ("int64", "bool")}, sigs


def test_the_options_are_halfcars():
    assert isinstance(_scaled, Kernel)
    options = _scaled.targetoptions
    assert options["nopython"] and not options["fastmath"]
    assert options["error_model"] == "numpy"
    # error_model numpy: a division by zero is inf, not an exception.
    assert _div(1.0, 0.0) == np.inf


@jit(cache=False)
def _div(a, b):
    return a / b


# ---- always_inline: no reference counting on a small kernel's arrays ----
# numba increments and decrements the reference count of each array argument
# of a kernel (atomic operations), and prunes the pair only where no call
# lies between them. A small kernel marked ``always_inline`` is inlined by
# LLVM before that pruning, so its caller has no call left and no count.

# A kernel the size of the locator's polynomial evaluation: numba's first,
# cheap inlining pass leaves a call to it unless it is marked.
_value_slope_inlined = poly_value_slope
_value_slope_called = jit(cache=False)(poly_value_slope.py_func)


def _summing(value_slope):
    """A kernel summing ``value_slope`` at the positive coefficients."""
    @jit(cache=False)
    def total(c, n):
        s = 0.0
        for i in range(n):
            if c[i] > 0.0:
                value, slope = value_slope(c, n - 1, c[i])
                s += value + slope
        return s
    return total


_sum_inlined = _summing(_value_slope_inlined)
_sum_called = _summing(_value_slope_called)


def _reference_counts(kernel):
    """Calls to numba's reference counting in the kernel's own optimised IR."""
    (ir,) = kernel.inspect_llvm().values()
    start = ir.index("define")
    body = ir[start:ir.index("\n}\n", start)]
    return body.count("@NRT_incref") + body.count("@NRT_decref")


def test_always_inline_leaves_no_reference_counting():
    c = np.array([1.0, -2.0, 3.0])
    # 1 - 2 x + 3 x^2 and its slope -2 + 6 x, at x = 1 and x = 3.
    assert _sum_inlined(c, 3) == _sum_called(c, 3) == (2.0 + 4.0) + (22.0 + 16.0)
    assert _reference_counts(_sum_inlined) == 0
    # The control: the same kernel calling an unmarked twin keeps the counts
    # (if numba ever prunes them itself, the mark is no longer needed).
    assert _reference_counts(_sum_called) > 0


def test_the_mark_goes_with_the_code_linked_by_callers():
    _sum_inlined(np.ones(2), 2)
    (cres,) = _value_slope_inlined.overloads.values()
    fn = cres.library._get_module_for_linking().get_function(cres.fndesc.llvm_func_name)
    assert any(b"alwaysinline" in a for a in fn.attributes)
