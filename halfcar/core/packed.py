"""The integrator's inputs as a few flat buffers, not forty arrays.

Each array a numba kernel takes from Python costs the call a type check and
an unboxing (about 0.1 us; a tuple of arrays more), and the integrator
reads some forty, in its named tuples (:mod:`halfcar.core.tables`) with the
twenty of the regime cache. They travel instead in a few flat float64 and
int64 buffers, and :func:`halfcar.core.integrator.integrate` cuts the views
inside numba, where a view costs a reference count. :func:`pack_tables`
writes the buffers (from Python through :func:`pack_inputs`) and
:func:`unpack_inputs` cuts them: the layout is written here once, in these
two. The sweep's kernel packs each run's tables with :func:`pack_tables`
inside numba.

Buffer layouts (C-ordered arrays one after the other)::

    inputs, int64:   [nq, nr, ne, nb, no, ns], n_branch (ne),
                     has_guard (ne, nb, 2) as 0/1, nominal_branch (ne),
                     sch_axle (ns)
    inputs, float64: minv (nq, nq), elem_a (ne, nq), elem_b (ne, nr),
                     br_k, br_c, br_f0 (ne, nb), br_imp (ne, nb, 2),
                     br_guard_row (ne, nb, 2, N), obs_row, obs_value_row
                     (no, N), offset (nq, nr), q0, qd0 (nq), road_y0,
                     road_slope0 (nr), sch_t, sch_height, sch_jump,
                     sch_slope (ns)
    outputs:         float64 [fail_time, events (3, capacity)];
                     int64 [counts (3), branch_start (ne), event_ids (4, capacity)]

(``N = 2 nq + 2 nr + 1``; shapes and units as in
:func:`halfcar.core.integrator.integrate`.)
"""

import numpy as np

from .buffers import cut, cut2, cut3, cut4, view_as
from .jit import jit
from .tables import CarTables, RunTables

#: Entries of the integer input header: the dimensions.
INPUT_HEADER = 6
_NQ, _NR, _NE, _NB, _NO, _NS = range(INPUT_HEADER)
#: Where the number of elements is in the integer inputs.
INPUT_NE = _NE
#: Leading entries of the outputs before the event buffers.
OUT_REAL_HEAD, OUT_INT_HEAD = 1, 3

# The dtype of each field as the kernel takes it (one signature: every
# array C-contiguous, of these types).
_CAR_INT = ("n_branch", "nominal_branch")
_CAR_BOOL = ("br_has_guard",)
_RUN_INT = ("sch_axle",)


def _kernel_arrays(tables, int_fields, bool_fields):
    """The tables' arrays as C-contiguous float64 / int64 / bool arrays."""
    kind = {name: np.int64 for name in int_fields}
    kind.update({name: np.bool_ for name in bool_fields})
    return type(tables)(*(np.ascontiguousarray(a, dtype=kind.get(name, np.float64))
                          for name, a in zip(tables._fields, tables)))


def pack_inputs(car, run):
    """The float64 and int64 input buffers of
    :func:`halfcar.core.integrator.integrate` from a
    :class:`~halfcar.core.tables.CarTables` and a
    :class:`~halfcar.core.tables.RunTables` (called once per car and road)."""
    return pack_tables(_kernel_arrays(car, _CAR_INT, _CAR_BOOL),
                       _kernel_arrays(run, _RUN_INT, ()))


@jit
def _put(buf, at, flat):
    """``buf[at:at + len(flat)] = flat``; returns the next section's start."""
    for i in range(flat.shape[0]):
        buf[at + i] = flat[i]
    return at + flat.shape[0]


@jit(entry=True)
def pack_tables(car, run):
    """The buffers ``(real, ints)`` of a car's and a run's tables, in the
    order :func:`unpack_inputs` cuts them (module docstring)."""
    (minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp, br_has_guard,
     br_guard_row, obs_row, obs_value_row, offset, nominal_branch) = car
    q0, qd0, road_y0, road_slope0, sch_t, sch_axle, sch_height, sch_jump, sch_slope = run
    nq, nr = offset.shape
    ne, nb = br_k.shape
    ns = sch_t.shape[0]
    ints = np.empty(INPUT_HEADER + 2 * ne + 2 * ne * nb + ns, dtype=np.int64)
    ints[_NQ], ints[_NR], ints[_NE] = nq, nr, ne
    ints[_NB], ints[_NO], ints[_NS] = nb, obs_row.shape[0], ns
    at = _put(ints, INPUT_HEADER, n_branch)
    flags = view_as(br_has_guard, (br_has_guard.size,))
    for i in range(flags.shape[0]):
        ints[at + i] = 1 if flags[i] else 0
    at += flags.shape[0]
    at = _put(ints, at, nominal_branch)
    _put(ints, at, sch_axle)
    n_real = (minv.size + elem_a.size + elem_b.size + 3 * br_k.size + br_imp.size
              + br_guard_row.size + obs_row.size + obs_value_row.size + offset.size
              + 2 * nq + 2 * nr + 4 * ns)
    real = np.empty(n_real)
    at = _put(real, 0, view_as(minv, (minv.size,)))
    at = _put(real, at, view_as(elem_a, (elem_a.size,)))
    at = _put(real, at, view_as(elem_b, (elem_b.size,)))
    at = _put(real, at, view_as(br_k, (br_k.size,)))
    at = _put(real, at, view_as(br_c, (br_c.size,)))
    at = _put(real, at, view_as(br_f0, (br_f0.size,)))
    at = _put(real, at, view_as(br_imp, (br_imp.size,)))
    at = _put(real, at, view_as(br_guard_row, (br_guard_row.size,)))
    at = _put(real, at, view_as(obs_row, (obs_row.size,)))
    at = _put(real, at, view_as(obs_value_row, (obs_value_row.size,)))
    at = _put(real, at, view_as(offset, (offset.size,)))
    at = _put(real, at, q0)
    at = _put(real, at, qd0)
    at = _put(real, at, road_y0)
    at = _put(real, at, road_slope0)
    at = _put(real, at, sch_t)
    at = _put(real, at, sch_height)
    at = _put(real, at, sch_jump)
    _put(real, at, sch_slope)
    return real, ints


@jit
def unpack_inputs(real, ints):
    """The arrays of :func:`pack_tables`, as views of its buffers (the
    guard flags as a fresh bool array): ``(CarTables, RunTables)``."""
    nq, nr, ne = ints[_NQ], ints[_NR], ints[_NE]
    nb, no, ns = ints[_NB], ints[_NO], ints[_NS]
    size = 2 * nq + 2 * nr + 1
    at = INPUT_HEADER
    n_branch, at = cut(ints, at, ne, 1)
    flags, at = cut3(ints, at, ne, nb, 2, 1)
    has_guard = flags != 0
    nominal_branch, at = cut(ints, at, ne, 1)
    sch_axle, at = cut(ints, at, ns, 1)
    at = 0
    minv, at = cut2(real, at, nq, nq, 1)
    elem_a, at = cut2(real, at, ne, nq, 1)
    elem_b, at = cut2(real, at, ne, nr, 1)
    br_k, at = cut2(real, at, ne, nb, 1)
    br_c, at = cut2(real, at, ne, nb, 1)
    br_f0, at = cut2(real, at, ne, nb, 1)
    br_imp, at = cut3(real, at, ne, nb, 2, 1)
    br_guard_row, at = cut4(real, at, ne, nb, 2, size, 1)
    obs_row, at = cut2(real, at, no, size, 1)
    obs_value_row, at = cut2(real, at, no, size, 1)
    offset, at = cut2(real, at, nq, nr, 1)
    q0, at = cut(real, at, nq, 1)
    qd0, at = cut(real, at, nq, 1)
    road_y0, at = cut(real, at, nr, 1)
    road_slope0, at = cut(real, at, nr, 1)
    sch_t, at = cut(real, at, ns, 1)
    sch_height, at = cut(real, at, ns, 1)
    sch_jump, at = cut(real, at, ns, 1)
    sch_slope, at = cut(real, at, ns, 1)
    return (CarTables(minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp, has_guard,
                      br_guard_row, obs_row, obs_value_row, offset, nominal_branch),
            RunTables(q0, qd0, road_y0, road_slope0, sch_t, sch_axle, sch_height, sch_jump,
                      sch_slope))
