"""halfcar's jit wrapper: one signature per kernel, whatever constants its
callers pass (numba alone compiles a specialisation per literal argument:
``integrate`` twice, 20 s each, before the wrapper typed them plainly)."""

import numpy as np

from halfcar.core.jit import Kernel, jit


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
