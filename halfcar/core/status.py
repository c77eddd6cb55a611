"""Integer status codes returned by the kernels.

The API turns each non-zero code into an exception with a message
(:mod:`halfcar.errors`); the kernels only return the number.
"""

OK = 0
#: More switching events without the integrator completing an interval than
#: the cluster limit allows. Kept for a future element whose force law is
#: discontinuous (chattering, sliding): every element halfcar has now is
#: continuous across its branch boundaries, so the settling
#: (:mod:`halfcar.core.settle`) gives one motion and never ping-pongs.
EVENT_CLUSTER = 1
#: Branch selection did not settle: kept for a future discontinuous element
#: (a sliding mode); unreachable for the continuous ones
#: (:func:`halfcar.core.settle.select_branches` always settles).
BRANCH_UNSETTLED = 2
#: The switching-event buffer is full (the caller may retry with a larger one).
EVENT_BUFFER_FULL = 3
#: The extremum buffer is full (the caller may retry with a larger one).
EXTREMA_BUFFER_FULL = 4
#: The regime needs a longer local series than the kernel holds.
SERIES_TOO_LONG = 5
