"""The integrator's entry from Python: a few flat buffers, not forty arrays.

Each array a numba kernel takes from Python costs the call a type check and
an unboxing (about 0.1 us; a tuple of arrays more), and :func:`integrate`
takes some forty, in its named tuples (:mod:`halfcar.core.tables`) with the
twenty of the regime cache. From Python they
travel instead in a few flat float64 and int64 buffers, and
:func:`integrate_packed` cuts the views inside numba, where a view costs a
reference count. Kernels called inside numba (the sweep) call
:func:`integrate` itself.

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
    metric, float64: params (N_PARAMS), acc (ACC_SIZE)
    outputs:         float64 [fail_time, events (3, capacity)];
                     int64 [counts (3), branch_start (ne), event_ids (4, capacity)]

(``N = 2 nq + 2 nr + 1``; shapes and units as in :func:`integrate`.)
"""

import numpy as np

from .buffers import cut, cut2, cut3, cut4
from .integrator import integrate
from .jit import jit
from .metrics import ACC_SIZE, N_PARAMS
from .regime import cache_views
from .tables import CarTables, RunTables

#: Entries of the integer input header: the dimensions.
INPUT_HEADER = 6
_NQ, _NR, _NE, _NB, _NO, _NS = range(INPUT_HEADER)
#: Leading entries of the outputs before the event buffers.
OUT_REAL_HEAD, OUT_INT_HEAD = 1, 3


def pack_inputs(car, run):
    """The float64 and int64 input buffers of :func:`integrate_packed` from a
    :class:`~halfcar.core.tables.CarTables` and a
    :class:`~halfcar.core.tables.RunTables` (plain numpy, called once per car
    and road; the order is the one :func:`unpack_inputs` cuts)."""
    (minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp, br_has_guard,
     br_guard_row, obs_row, obs_value_row, offset, nominal_branch) = car
    q0, qd0, road_y0, road_slope0, sch_t, sch_axle, sch_height, sch_jump, sch_slope = run
    nq, nr = offset.shape
    ne, nb = br_k.shape
    header = np.array([nq, nr, ne, nb, obs_row.shape[0], sch_t.shape[0]],
                      dtype=np.int64)
    ints = np.concatenate([header, np.ravel(n_branch),
                           np.ravel(br_has_guard).astype(np.int64),
                           np.ravel(nominal_branch), np.ravel(sch_axle)]).astype(np.int64)
    real = np.concatenate([np.ravel(a).astype(np.float64) for a in (
        minv, elem_a, elem_b, br_k, br_c, br_f0, br_imp, br_guard_row, obs_row,
        obs_value_row, offset, q0, qd0, road_y0, road_slope0, sch_t, sch_height,
        sch_jump, sch_slope)])
    return real, ints


@jit(inline="always")
def unpack_inputs(real, ints):
    """The arrays of :func:`pack_inputs`, as views of its buffers (the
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


@jit
def integrate_packed(real_in, int_in, dt, n_out, bracket_fraction, max_cluster,
                     cache_real, cache_int, out_state, keep_trajectory, metric,
                     out_real, out_int):
    """:func:`integrate` on flat buffers (module docstring).

    Parameters
    ----------
    real_in, int_in : ndarray
        From :func:`pack_inputs`.
    dt, n_out, bracket_fraction, max_cluster, out_state, keep_trajectory
        As in :func:`integrate`.
    cache_real, cache_int : ndarray
        A regime cache (:func:`halfcar.core.regime.new_cache_buffers`).
    metric : ndarray, shape (N_PARAMS + ACC_SIZE,)
        Metric parameters and accumulator (written when on).
    out_real, out_int : ndarray, shapes (OUT_REAL_HEAD + 3 capacity,),
            (OUT_INT_HEAD + ne + 4 capacity,)
        Written: ``fail_time`` then the float event buffer; ``counts``,
        ``branch_start`` then the integer event buffer (rows as in
        :func:`integrate`, each ``capacity`` long).

    Returns
    -------
    int
        Status code.
    """
    car, run = unpack_inputs(real_in, int_in)
    cache = cache_views(cache_real, cache_int)
    ne = car.elem_a.shape[0]
    capacity = (out_real.shape[0] - OUT_REAL_HEAD) // 3
    fail_time = out_real[0:OUT_REAL_HEAD]
    events = out_real[OUT_REAL_HEAD:OUT_REAL_HEAD + 3 * capacity].reshape((3, capacity))
    counts = out_int[0:OUT_INT_HEAD]
    branch_start = out_int[OUT_INT_HEAD:OUT_INT_HEAD + ne]
    at = OUT_INT_HEAD + ne
    event_ids = out_int[at:at + 4 * capacity].reshape((4, capacity))
    params = metric[0:N_PARAMS]
    acc = metric[N_PARAMS:N_PARAMS + ACC_SIZE]
    return integrate(car, run, dt, n_out, bracket_fraction, max_cluster, cache,
                     out_state, keep_trajectory, params, acc, branch_start,
                     events, event_ids, counts, fail_time)
