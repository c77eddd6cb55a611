"""In-kernel ride metrics on the exact solution: integrals and peaks of outputs.

A ride metrics run is a metrics run (:mod:`halfcar.core.metrics`) whose
parameter and accumulator arrays go on past the flat-ride layout. It names
``R`` *ride outputs*, observers from index 3 on (after the three of the
flat ride), each affine in the state, and ``G`` *time gates*. Over every
interval the integrator crosses after ``skip``:

* ``int y^2 dt`` and ``int y^4 dt`` of each output ``y`` from the square and
  the fourth power of its exact series over the interval (exact to
  round-off), optionally only while one element is on one branch (the tyre
  load while in contact);
* ``max |y|`` of an output that asks for its peak: ``|y|`` at every interval
  end and at its located extrema;
* the time during which an element is *not* on a branch (a tyre without
  load).

The weighted accelerations of ISO 2631-1 are such outputs once the
weighting filters' states are coordinates of the car
(:mod:`halfcar.simulation.ride`): the exact propagation then filters exactly.

Parameters after ``metrics.N_PARAMS``::

    [R, skip, G, (powers, gate element, gate branch, wants peak) x R,
     (element, branch) x G]

where ``powers`` is 0 (no integral: a peak only), 2 (``int y^2``) or 4
(``int y^2`` and ``int y^4``)

(the observer of output ``r`` is ``3 + r``).

Accumulator after ``metrics.ACC_SIZE``: ``(int y^2, int y^4, max |y|) x R``,
then the ``G`` gated times.
"""

from .jit import jit
from .locator import poly_value
from . import metrics as mt

N_OUT, SKIP, N_GATES, HEADER = mt.N_PARAMS, mt.N_PARAMS + 1, mt.N_PARAMS + 2, mt.N_PARAMS + 3
OUTPUT_FIELDS, GATE_FIELDS = 4, 2
#: Accumulator entries per output: the square integral, the fourth-power
#: integral, the peak magnitude.
SQUARE, FOURTH, PEAK = 0, 1, 2
ACC_FIELDS = 3


@jit(always_inline=True)
def n_outputs(params):
    """Ride outputs of a run (0 for a run without ride metrics)."""
    return int(params[N_OUT]) if params.shape[0] > HEADER else 0


@jit(always_inline=True)
def n_gates(params):
    """Time gates of a run (0 for a run without ride metrics)."""
    return int(params[N_GATES]) if params.shape[0] > HEADER else 0


@jit(always_inline=True)
def is_on(params):
    """Whether the run has ride metrics (then it runs to its end)."""
    return n_outputs(params) + n_gates(params) > 0


@jit(always_inline=True)
def output_index(params, observer):
    """The ride output of ``observer``, or -1."""
    r = observer - mt.N_METRIC_OBSERVERS
    if r < 0 or r >= n_outputs(params):
        return -1
    return r


@jit(always_inline=True)
def wants_peak(params, observer):
    """Whether the run locates the extrema of ``observer`` (a ride output
    that asks for its peak)."""
    r = output_index(params, observer)
    return r >= 0 and params[HEADER + OUTPUT_FIELDS * r + 3] > 0.0


@jit(always_inline=True)
def extremum(acc, params, observer, time, value):
    """A located extremum of a ride output: its peak magnitude."""
    r = output_index(params, observer)
    if r >= 0 and time >= params[SKIP]:
        i = mt.ACC_SIZE + ACC_FIELDS * r + PEAK
        acc[i] = max(acc[i], abs(value))


@jit
def _power_integrals(coef, order, top2, top4, square, fourth, a, b):
    """``(int_a^b p^2, int_a^b p^4)`` of ``p(tau) = sum coef[j] tau^j``.

    ``square`` (at least ``top2 + 1`` entries) and ``fourth`` (``top4 + 1``)
    are scratch: the products kept to powers ``top2`` and ``top4``.
    """
    for k in range(top2 + 1):
        acc = 0.0
        for i in range(max(0, k - order), min(k, order) + 1):
            acc += coef[i] * coef[k - i]
        square[k] = acc
    for k in range(top4 + 1):
        acc = 0.0
        for i in range(max(0, k - top2), min(k, top2) + 1):
            acc += square[i] * square[k - i]
        fourth[k] = acc
    s_b = 0.0
    s_a = 0.0
    for k in range(top2, -1, -1):
        s_b = s_b * b + square[k] / (k + 1)
        s_a = s_a * a + square[k] / (k + 1)
    f_b = 0.0
    f_a = 0.0
    for k in range(top4, -1, -1):
        f_b = f_b * b + fourth[k] / (k + 1)
        f_a = f_a * a + fourth[k] / (k + 1)
    return b * s_b - a * s_a, b * f_b - a * f_a


@jit
def add_interval(acc, params, t, h, branch, output, coef, order, top2, top4,
                 square, fourth):
    """Add ``[t, t + h]`` of ride output ``output`` (its exact series
    ``coef`` to ``order``) to its integrals and its peak.

    ``top2``, ``top4``: the powers the square and the fourth power are kept
    to (the caller's series orders for twice and four times the interval's
    spectral length); ``square``, ``fourth``: scratch.
    """
    base = HEADER + OUTPUT_FIELDS * output
    skip = params[SKIP]
    t1 = t + h
    if t1 <= skip:
        return
    a = max(t, skip) - t
    gate_e = int(params[base + 1])
    i = mt.ACC_SIZE + ACC_FIELDS * output
    powers = params[base]
    if powers > 0.0 and (gate_e < 0 or branch[gate_e] == int(params[base + 2])):
        if powers < 4.0:
            top4 = -1  # no fourth power asked: its convolution is most of the cost
        sq, qu = _power_integrals(coef, order, top2, top4, square, fourth, a, h)
        acc[i + SQUARE] += sq
        acc[i + FOURTH] += qu
    if params[base + 3] > 0.0:
        acc[i + PEAK] = max(acc[i + PEAK], abs(poly_value(coef, order, a)),
                            abs(poly_value(coef, order, h)))


@jit
def add_gated_time(acc, params, t, h, branch):
    """Add ``[t, t + h]`` (its part after ``skip``) to each time gate whose
    element is off its branch."""
    r = n_outputs(params)
    base = HEADER + OUTPUT_FIELDS * r
    skip = params[SKIP]
    length = t + h - max(t, skip)
    if length <= 0.0:
        return
    for g in range(n_gates(params)):
        e = int(params[base + GATE_FIELDS * g])
        if branch[e] != int(params[base + GATE_FIELDS * g + 1]):
            acc[mt.ACC_SIZE + ACC_FIELDS * r + g] += length
