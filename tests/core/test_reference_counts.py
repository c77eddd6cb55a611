"""The small kernels a sweep calls per interval keep no reference counting
on their arrays: each reads its arrays on every path, then decides on the
scalars (halfcar.core.metrics.complete says why). A read on one branch only
brings back two atomic updates per array and call; measured with a debugger
on the sweep benchmark's car: 1 320 such updates per run before, about a
fifth of a sweep's time."""

import numpy as np
import pytest

from halfcar.core import locator, metrics as mt
from halfcar.core.jit import jit

from .test_jit import _reference_counts

_ACC = np.zeros(mt.ACC_SIZE)
_PARAMS = np.zeros(mt.N_PARAMS)
_CASES = {
    "complete": (_ACC, _PARAMS, 1.0),
    "observer_needed": (_ACC, _PARAMS, mt.OBS_FRONT, 0.0, 1.0),
    "interval_in_windows": (_ACC, _PARAMS, 0.0, 1.0),
    "event_extremum": (_ACC, _PARAMS, 0.5, 1.0),
    "whole_interval": (_ACC, _PARAMS, 0.0, 1.0),
    "add_whole": (_ACC, _PARAMS, 0.0, 1.0, 2.0),
    "count_peak": (_ACC, _PARAMS, mt.OBS_FRONT, 0.5, 1.0, 1),
    "references": (_ACC, _PARAMS, 0.0, 1.0, 1.0),
    "interval_integrals": (_ACC, _PARAMS, 0.0, 0.1, np.ones(8), 5, 7, np.zeros(16)),
}


@pytest.mark.parametrize("name", sorted(_CASES))
def test_metric_helpers_keep_no_reference_counts(name):
    kernel = jit(cache=False)(getattr(mt, name).py_func)
    kernel(*[a.copy() if isinstance(a, np.ndarray) else a for a in _CASES[name]])
    assert _reference_counts(kernel) == 0


def test_the_root_finder_keeps_no_reference_counts():
    kernel = jit(cache=False)(locator.bracketed_root.py_func)
    c = np.array([-1.0, 2.0, 0.5])
    root = kernel(c, 2, 0.0, 1.0, -1.0, 1.5)
    assert -1.0 + 2.0 * root + 0.5 * root ** 2 >= 0.0 > -1.0 + 2.0 * np.nextafter(root, 0.0) \
        + 0.5 * np.nextafter(root, 0.0) ** 2
    assert _reference_counts(kernel) == 0
