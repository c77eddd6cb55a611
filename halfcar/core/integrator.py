"""The event-driven integrator: one kernel for every assembled car.

It advances by *brackets*: intervals no longer than a fixed fraction of the
regime's shortest period, over which the state moves by a cached exact map
``exp(Z h)``. At the ends of a bracket every guard (branch boundaries of the
switching elements, extrema of outputs) is tested for a sign change of itself
or of its derivative; only then is the exact local polynomial of the guard
built and its first crossing located (:mod:`halfcar.core.locator`). The
output points inside a bracket come from the cached powers of the one-step
map (:mod:`halfcar.core.steps`). So the
bracket, and with it what events are found, does not depend on the output
step ``dt``. Road breakpoints are scheduled events at known times; a road
jump passes an impulse through each element's damping
(:mod:`halfcar.core.jumps`); after every event the elements are settled on
their branches (:mod:`halfcar.core.settle`). With the in-kernel metrics on,
each interval also feeds :mod:`halfcar.core.metrics` from its exact series.

Everything is plain arrays, in the named tuples of :mod:`halfcar.core.tables`
(which also states the kernel rules): the model reaches the kernel only
through the element tables built by :mod:`halfcar.simulation.assembly`.
"""

import numpy as np

from .buffers import cut2, view_as
from .jit import jit
from .jumps import jump_damping
from .locator import first_crossing, poly_value, poly_value_slope, second_crossing
from . import metrics as mt
from .packed import INPUT_NE, OUT_INT_HEAD, OUT_REAL_HEAD, unpack_inputs
from .pool import STATE_SIZE, index_size, ring_capacity, ring_drop, ring_find, ring_put, ring_reset
from . import ride as rd
from .regime import (COLS_GENERATOR, COLS_GUARD0, COLS_MAPS, COLS_STEPS, MAX_ORDER,
                     ORDER_BRACKET, ORDER_SHORT, cache_views, fill_slot, regime_index)
from .rows import TIME_TOL, row_dot
from .series import ROW_STRIDE, propagate_series, series_coefficients, series_order
from .settle import MAX_DERIVATIVE, drop_round_off, guard_state, select_branches
from .steps import apply_columns, apply_four_columns
from . import status as st
from .tables import N_EVENTS, N_EXTREMA, N_WRITTEN, NO_REGIME, NO_SLOT


@jit(always_inline=True)
def _shift_road(z, offset, nq, nr, sign):
    """Coordinates relative to the road in place: ``q - E y, q' - E y'``
    (``sign = -1``, ``z~ = T z``) or back to absolute (``sign = +1``)."""
    for i in range(nq):
        a = 0.0
        b = 0.0
        for j in range(nr):
            a += offset[i, j] * z[2 * nq + j]
            b += offset[i, j] * z[2 * nq + nr + j]
        z[i] += sign * a
        z[nq + i] += sign * b


@jit
def _relative_rows(rows, offset, nq, nr, out):
    """Affine functions ``r . z`` as rows on ``z~``: ``out = r T^-1``, i.e.
    ``r`` plus ``r_q E`` on the road heights and ``r_q' E`` on the road
    rates. ``rows`` and ``out``: shape (m, N)."""
    for m in range(rows.shape[0]):
        for c in range(rows.shape[1]):
            out[m, c] = rows[m, c]
        for j in range(nr):
            a = 0.0
            b = 0.0
            for i in range(nq):
                a += rows[m, i] * offset[i, j]
                b += rows[m, nq + i] * offset[i, j]
            out[m, 2 * nq + j] += a
            out[m, 2 * nq + nr + j] += b


@jit(always_inline=True)
def _road_state(t, seg_t, seg_y, seg_s, z, nq, nr):
    """Exact road heights and rates at ``t`` from the current road segments."""
    for i in range(nr):
        z[2 * nq + i] = seg_y[i] + seg_s[i] * (t - seg_t[i])
        z[2 * nq + nr + i] = seg_s[i]


@jit(always_inline=True)
def _apply_map(maps, slot, z, out, n, n_cols):
    """``out[:n] = phi z`` with ``phi = maps[slot]``, the rest of ``z``
    carried (road set separately); ``phi`` is zero beyond column ``n_cols``."""
    size = z.shape[0]
    for i in range(n):
        acc = 0.0
        for j in range(n_cols):
            acc += maps[slot, i, j] * z[j]
        out[i] = acc
    for i in range(n, size):
        out[i] = z[i]


@jit(always_inline=True)
def _record_events(t, branch, old_branch, events, event_ids, n_ev, ring):
    """Append the branch changes at ``t``; returns the new count, -1 if full
    (a ring never is: it overwrites the oldest)."""
    capacity = events.shape[1]
    for e in range(branch.shape[0]):
        if branch[e] != old_branch[e]:
            if n_ev >= capacity and not ring:
                return -1
            i = n_ev % capacity
            events[SWITCH_TIME, i] = t
            event_ids[SWITCH_ELEMENT, i] = e
            event_ids[SWITCH_BRANCH, i] = branch[e]
            n_ev += 1
    return n_ev


# Rows of the event buffers (``events``, ``event_ids``).
SWITCH_TIME, EXTREMUM_TIME, EXTREMUM_VALUE = 0, 1, 2
SWITCH_ELEMENT, SWITCH_BRANCH, EXTREMUM_OBSERVER, EXTREMUM_KIND = 0, 1, 2, 3

# ``slot`` after a change of branches: look the regime's slot up (or fill one).
_LOOKUP = -2

# Ways to cross an interval.
_BRACKET = 0   # cached map over a whole bracket of output steps
_ONE_STEP = 1  # cached map over one output step
_SERIES = 2    # local series (off the grid, or dt longer than a bracket)
_SUB_STEP = 3  # cached map over a whole sub-step (dt longer than a bracket)
_POOLED = 4    # a map of the run's interval pool (a length seen before in this regime)

# The run's pool of maps for interval lengths that recur (halfcar.core.pool):
# a length seen twice in one regime gets its map, built from the same series
# rows at the same length; later intervals of exactly that length are one
# product with it.


@jit(always_inline=True)
def _series_map(rows, slot, row0, tau, order, n_mech, n_cols, out, p):
    """``out[p, :n_mech, :n_cols] = exp(Z tau)`` (mechanical rows) from the
    series rows of :func:`halfcar.core.series.propagate_series`: entry
    ``(i, c)`` is the polynomial ``sum_j rows[slot, row0 + i, c, j] tau^j``.

    Each entry by Horner's rule, as on its own, but a row's entries step
    together, power by power: their chains of multiply-adds no longer wait
    on each other."""
    for i in range(n_mech):
        r = row0 + i
        for c in range(n_cols):
            out[p, i, c] = rows[slot, r, c, order]
        for step in range(order):
            j = max(order - 1 - step, 0)  # provably non-negative: no wraparound test
            for c in range(n_cols):
                out[p, i, c] = out[p, i, c] * tau + rows[slot, r, c, j]



@jit
def _gram_form(gram, slot, z, size, rows):
    """Half the quadratic form ``z^T W z`` of the cached Gram matrix ``W =
    gram[slot]`` (symmetric: its diagonal halved and the upper triangle).

    Row ``i`` of the triangle is summed in the order ``j = i + 1, i + 2, ..``
    as a loop per row would, but the rows advance together, column by
    column: their sums no longer wait on each other's additions (the
    per-row loop was a chain of dependent additions). ``rows``: scratch of
    ``size`` entries."""
    for i in range(size):
        rows[i] = 0.5 * gram[slot, i, i] * z[i]
    for j in range(1, size):
        zj = z[j]
        for i in range(j):
            rows[i] += gram[slot, i, j] * zj
    integral = 0.0
    for i in range(size):
        integral += z[i] * rows[i]
    return integral


@jit(always_inline=True)
def _plan_interval(t, k, dt, n_out, t_sched, mb, h_max):
    """How to cross the next interval from ``t`` (the next output is ``k``):
    ``(mode, t_end, m_steps)``. On the grid, a bracket of as many output
    steps as the regime's bracket (``mb``), the record and the next road
    breakpoint ``t_sched`` allow (``_BRACKET``, or ``_ONE_STEP`` for one);
    otherwise a local series up to the next output, breakpoint or the
    regime's longest step ``h_max`` (``_SERIES``)."""
    t_grid = k * dt
    mode = _SERIES
    t_end = min(t_grid, t_sched, t + h_max)
    m_steps = 0
    if mb > 0 and t == (k - 1) * dt:
        m_steps = min(mb, n_out - k)
        if (k - 1 + m_steps) * dt > t_sched:
            m_steps = min(m_steps, max(int(t_sched / dt) - (k - 1), 0) + 1)
            while m_steps > 0 and (k - 1 + m_steps) * dt > t_sched:
                m_steps -= 1
        if m_steps > 1:
            mode = _BRACKET
            t_end = (k - 1 + m_steps) * dt
        elif m_steps == 1:
            mode = _ONE_STEP
            t_end = t_grid
    return mode, t_end, m_steps


# The Python entry and, inlined by numba, the body of the sweep's kernel:
# each command compiles it once (halfcar.core's kernel rules).
@jit(entry=True, inline="always")
def integrate(real_in, int_in, dt, n_out, bracket_fraction, max_cluster, cache_real,
              cache_int, out_state, keep_trajectory, metric_params, metric_acc, out_real,
              out_int):
    """Integrate an assembled car exactly over ``n_out`` output points.

    The one integrator, for every caller: from Python (:mod:`halfcar.simulation`)
    and inside numba (the sweep's kernel). It takes the car's and the run's
    tables in a few flat buffers (:mod:`halfcar.core.packed`), a dozen
    arrays to unbox from Python instead of sixty, and cuts its named tables
    (:mod:`halfcar.core.tables`) from them.

    Parameters
    ----------
    real_in, int_in : ndarray
        The car's and the run's tables, from
        :func:`halfcar.core.packed.pack_inputs` (``pack_tables`` inside
        numba): the fields below.
    cache_real, cache_int : ndarray
        A regime cache, from :func:`halfcar.core.regime.new_cache_buffers`,
        for this assembly and its observers, ``dt`` and
        ``bracket_fraction``; filled as regimes are met and reusable across
        runs.
    out_real, out_int : ndarray, shapes (OUT_REAL_HEAD + 3 capacity,),
            (OUT_INT_HEAD + ne + 4 capacity,)
        Written: ``fail_time`` then the float event buffer ``events``;
        ``counts``, ``branch_start`` then the integer event buffer
        ``event_ids`` (rows below, each ``capacity`` long).

    Fields of the car's tables (:class:`halfcar.core.tables.CarTables`):

    minv : ndarray, shape (nq, nq)
        Inverse mass matrix.
    elem_a, elem_b : ndarray, shapes (ne, nq), (ne, nr)
        Each element's relative coordinate ``d = a . q + b . y``.
    n_branch : ndarray of int, shape (ne,)
        Number of branches per element.
    br_k, br_c, br_f0 : ndarray, shape (ne, B)
        Branch force law ``f = k d + c d' + f0`` (N/m, N s/m, N).
    br_imp : ndarray, shape (ne, B, 2)
        Damping (N s/m) the branch passes over a road jump driving ``d``
        down (index 0) or up (index 1) (:mod:`halfcar.core.jumps`).
    br_has_guard : ndarray of bool, shape (ne, B, 2)
        Whether the branch has a lower (0) / upper (1) boundary.
    br_guard_row : ndarray, shape (ne, B, 2, N)
        Boundary as an affine function of ``z``, negative inside the branch.
    obs_row, obs_value_row : ndarray, shape (no, N)
        Observers: the rate whose zeros are the extrema, and the value. A
        metrics run needs the three of :mod:`halfcar.core.metrics`.
    offset : ndarray, shape (nq, nr)
        ``E``: static coordinates per unit road height; the kernel works in
        ``q - E y`` so round-off scales with the motion, not the road.
    nominal_branch : ndarray of int, shape (ne,)
        Initial guess of each branch (settled at ``t = 0``).

    Fields of the run's tables (:class:`halfcar.core.tables.RunTables`):

    q0, qd0 : ndarray, shape (nq,)
        State at ``t = 0-`` (m, m/s).
    road_y0, road_slope0 : ndarray, shape (nr,)
        Road height (m) and rate (m/s) at ``t = 0-``.
    sch_t, sch_axle, sch_height, sch_jump, sch_slope : ndarray, shape (ns,)
        Road breakpoints in time order: time (s, >= 0), input index, height
        after (m), jump (m), rate after (m/s).

    Settings, cache and outputs:

    dt : float
        Output step (s).
    n_out : int
        Number of output points (``t = 0 .. (n_out - 1) dt``); the run ends
        at the last. A metrics run needs no grid: ``n_out = 2`` and ``dt``
        the run's length.
    bracket_fraction : float
        Longest bracket as a fraction of the regime's shortest period.
    max_cluster : int
        Cluster limit: most switching events before the integrator completes
        one interval without a switch (a guard against a future element
        whose force law is discontinuous; continuous ones never reach it).
    out_state : ndarray, shape (n_out, 2 nq), C-contiguous
        Written when ``keep_trajectory``: ``[q - E y, q' - E y']`` at each
        output time (after any jump); the caller adds back the road, known
        exactly. Otherwise untouched (may have no rows).
    keep_trajectory : bool
        False for a metrics run: no trajectory, the event and extremum
        buffers are rings (the newest entries kept), and the run stops once
        every metric is final (:func:`halfcar.core.metrics.complete`).
    metric_params : ndarray, shape (N_PARAMS,)
        :mod:`halfcar.core.metrics` parameters; ``metric_params[ON] = 0``
        turns the metrics off.
    metric_acc : ndarray, shape (ACC_SIZE,)
        Written when on, from :func:`halfcar.core.metrics.new_metric_acc`'s
        state.

    The sections of ``out_real`` and ``out_int``:

    branch_start : ndarray of int, shape (ne,)
        Written: the branches at ``t = 0+``; later ones follow from the
        switching events.
    events : ndarray, shape (3, capacity)
        Written, by row (``SWITCH_TIME``, ``EXTREMUM_TIME``,
        ``EXTREMUM_VALUE``): switching event times (s), extremum times (s)
        and values. Two buffers instead of seven arrays: each array passed
        costs the call a little (unboxing, reference counts).
    event_ids : ndarray of int, shape (4, capacity)
        Written, by row (``SWITCH_ELEMENT``, ``SWITCH_BRANCH``,
        ``EXTREMUM_OBSERVER``, ``EXTREMUM_KIND``): the element switched and
        its new branch; the observer of an extremum and its kind (+1 max,
        -1 min).
    counts : ndarray of int, shape (3,)
        Written: number of events, of extrema, of outputs written.
    fail_time : ndarray, shape (1,)
        Written: the time at which a non-zero status arose.

    Returns
    -------
    int
        Status code (:mod:`halfcar.core.status`).
    """
    car, run = unpack_inputs(real_in, int_in)
    cache = cache_views(cache_real, cache_int)
    capacity = (out_real.shape[0] - OUT_REAL_HEAD) // 3
    fail_time = out_real[0:OUT_REAL_HEAD]
    events, at = cut2(out_real, OUT_REAL_HEAD, 3, capacity, 1)
    counts = out_int[0:OUT_INT_HEAD]
    branch_start = out_int[OUT_INT_HEAD:OUT_INT_HEAD + int_in[INPUT_NE]]
    event_ids, at = cut2(out_int, OUT_INT_HEAD + int_in[INPUT_NE], 4, capacity, 1)
    (minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp, br_has_guard,
     br_guard_row, obs_row, obs_value_row, offset, branch0) = car
    q0, qd0, road_y0, road_slope0, sch_t, sch_axle, sch_height, sch_jump, sch_slope = run
    nq = minv.shape[0]
    n = 2 * nq
    nr = elem_b.shape[1]
    ne = elem_a.shape[0]
    n_obs = obs_row.shape[0]
    size = n + 2 * nr + 1
    ns = sch_t.shape[0]
    n_guard_max = 2 * ne + n_obs

    (slot_of, slot_regime, next_slot_box, slot_z, slot_phi_dt, slot_phi_br,
     slot_mb, slot_hmax, slot_order, slot_ng, slot_gelem, slot_gtarget,
     slot_grow, slot_gdrow, slot_gdabs, slot_gser, slot_vser, slot_steps, slot_gram,
     slot_cols) = cache
    n_slots = slot_regime.shape[0]

    # Work arrays.
    z = np.zeros(size)
    z1 = np.zeros(size)
    zs = np.zeros(size)
    zmat = np.zeros((size, size))
    powers = np.zeros((MAX_DERIVATIVE, size))
    abs_powers = np.zeros((MAX_DERIVATIVE, size))
    taylor = np.zeros((ne, MAX_DERIVATIVE + 1))
    taylor_scale = np.zeros((ne, MAX_DERIVATIVE + 1))
    at_side = np.zeros(ne, dtype=np.int64)
    settle_order = np.zeros(ne, dtype=np.int64)
    coef = np.zeros(MAX_ORDER + 1)
    vcoef = np.zeros(MAX_ORDER + 1)
    square = np.zeros(2 * MAX_ORDER + 1)
    # Each observer's rate coefficients, kept from its location for the
    # kind of its extremum (the locator overwrites ``coef``).
    obs_coef = np.zeros((n_guard_max, MAX_ORDER + 1))
    work = np.zeros(MAX_ORDER + 1)
    series_tmp = np.zeros(ROW_STRIDE * n)
    g_val = np.zeros(n_guard_max)
    g_der = np.zeros(n_guard_max)
    g1_val = np.zeros(n_guard_max)
    g1_der = np.zeros(n_guard_max)
    gram_rows = np.zeros(size)
    zero_mark = np.zeros(n_guard_max, dtype=np.bool_)
    g_side = np.zeros(n_guard_max)
    obs_tau = np.zeros(n_guard_max)
    obs_tau2 = np.zeros(n_guard_max)
    old_branch = np.zeros(ne, dtype=np.int64)
    # Two rings of keys (length, regime): the lengths with a map, the
    # lengths seen once; larger for a long schedule (halfcar.core.pool).
    # A map is written before it is read (its key is put with it): no zeroing.
    capacity = ring_capacity(ns)
    pool_h = np.empty(capacity)
    pool_regime = np.empty(capacity, dtype=np.int64)
    pool_index = np.empty(index_size(capacity), dtype=np.int64)
    pool_state = np.empty(STATE_SIZE, dtype=np.int64)
    ring_reset(pool_h, pool_regime, pool_index, pool_state)
    pool_phi = np.empty((capacity, n, size))
    seen_h = np.empty(capacity)
    seen_regime = np.empty(capacity, dtype=np.int64)
    seen_index = np.empty(index_size(capacity), dtype=np.int64)
    seen_state = np.empty(STATE_SIZE, dtype=np.int64)
    ring_reset(seen_h, seen_regime, seen_index, seen_state)
    # Each observer's side just before a switch (+1 / -1; 0 unknown): an
    # extremum that falls on the switch to round-off is found after it, from
    # the side it then moves to (see "extremum at the switch" below).
    obs_side = np.zeros(n_obs)
    after_switch = False
    dy = np.zeros(nr)
    impulse = np.zeros(nq)
    seg_t = np.zeros(nr)
    seg_y = road_y0.copy()
    seg_s = road_slope0.copy()
    branch = branch0.copy()

    ring = not keep_trajectory
    flat_out = view_as(out_state, (out_state.size,))
    metrics_on = metric_params[mt.ON] > 0.0
    # Ride metrics (halfcar.core.ride) ride on a metrics run, to its end.
    ride_on = metrics_on and rd.is_on(metric_params)
    n_ride = rd.n_outputs(metric_params) if metrics_on else 0
    fourth = np.zeros(4 * MAX_ORDER + 1)
    counts[N_EVENTS] = 0
    counts[N_EXTREMA] = 0
    counts[N_WRITTEN] = 0
    fail_time[0] = 0.0
    n_ev = 0
    n_ex = 0
    # Tolerances scale with the run's length, not with t or dt: the same
    # decisions in every run of one car, whatever its output grid.
    time_scale = (n_out - 1) * dt

    # Relative coordinates z~ = T z; rows of affine functions as r T^-1.
    n_rows = br_guard_row.shape[0] * br_guard_row.shape[1] * 2
    guard_rows = np.zeros(br_guard_row.shape)
    _relative_rows(view_as(br_guard_row, (n_rows, size)), offset, nq, nr,
                   view_as(guard_rows, (n_rows, size)))
    rate_rows = np.zeros(obs_row.shape)
    value_rows = np.zeros(obs_value_row.shape)
    _relative_rows(obs_row, offset, nq, nr, rate_rows)
    _relative_rows(obs_value_row, offset, nq, nr, value_rows)

    for i in range(nq):
        z[i] = q0[i]
        z[nq + i] = qd0[i]
    z[size - 1] = 1.0
    _road_state(0.0, seg_t, seg_y, seg_s, z, nq, nr)
    _shift_road(z, offset, nq, nr, -1.0)

    t = 0.0
    isch = 0
    slot = NO_SLOT
    status = st.OK
    k = 0
    events_this_step = 0
    first = True
    # The guards of the regime ahead are already evaluated at z (by the
    # settling shortcut): the regime lookup need not repeat it.
    guards_known = False
    # The heave at each axle's input, for the peak rule (until both known).
    need_refs = metrics_on

    while True:
        # ---- scheduled road events at the current time (and the start) ----
        if first or (isch < ns and sch_t[isch] <= t):
            for e in range(ne):
                old_branch[e] = branch[e]
            # Road changes are applied in absolute coordinates.
            _shift_road(z, offset, nq, nr, 1.0)
            for i in range(nr):
                dy[i] = 0.0
            while isch < ns and sch_t[isch] <= t:
                a = sch_axle[isch]
                dy[a] += sch_jump[isch]
                seg_t[a] = sch_t[isch]
                seg_y[a] = sch_height[isch]
                seg_s[a] = sch_slope[isch]
                isch += 1
            jumped = False
            for i in range(nr):
                if dy[i] != 0.0:
                    jumped = True
            if jumped:
                # A jump makes y' a Dirac pulse: each element's damping
                # passes the impulse -a c (b . dy) (halfcar.core.jumps).
                for i in range(nq):
                    impulse[i] = 0.0
                for e in range(ne):
                    dw = 0.0
                    for i in range(nr):
                        dw += elem_b[e, i] * dy[i]
                    if dw == 0.0:
                        continue
                    c_imp, b_end = jump_damping(e, branch[e], dy, z, elem_b, n_branch,
                                                br_imp, br_has_guard, br_guard_row, nq, nr)
                    # The branch at the jump's end starts the settling.
                    branch[e] = b_end
                    for i in range(nq):
                        impulse[i] -= elem_a[e, i] * c_imp * dw
                for i in range(nq):
                    acc = 0.0
                    for j in range(nq):
                        acc += minv[i, j] * impulse[j]
                    z[nq + i] += acc
            _road_state(t, seg_t, seg_y, seg_s, z, nq, nr)
            _shift_road(z, offset, nq, nr, -1.0)
            # As after a switch: a cached regime whose guards clearly keep
            # the flow in needs no full test (most breakpoints move no branch).
            target = slot_of[regime_index(branch, n_branch)]
            guards_known = target != NO_SLOT and guard_state(
                slot_grow, slot_gdrow, slot_gdabs, slot_gtarget, slot_gelem, slot_ng, slot_cols, target,
                z, time_scale, g_val, g_der, zero_mark, g_side, settle_order, True)
            if not guards_known:
                select_branches(z, branch, minv, elem_a, elem_b, offset, br_k, br_c, br_f0,
                                br_has_guard, guard_rows, zmat, powers, abs_powers, taylor,
                                taylor_scale, at_side, settle_order, time_scale,
                                n_branch, slot_of, slot_z)
            if first:
                for e in range(ne):
                    branch_start[e] = branch[e]
            else:
                n_ev = _record_events(t, branch, old_branch, events, event_ids, n_ev,
                                      ring)
                if n_ev < 0:
                    status = st.EVENT_BUFFER_FULL
                    break
            slot = _LOOKUP

        if need_refs:
            mt.references(metric_acc, metric_params, t, row_dot(value_rows, mt.OBS_FRONT, z),
                          row_dot(value_rows, mt.OBS_REAR, z))
            need_refs = (metric_acc[mt.F_REF] != metric_acc[mt.F_REF]
                         or metric_acc[mt.R_REF] != metric_acc[mt.R_REF])

        # ---- regime lookup (after any change of branches) ----
        if slot == _LOOKUP:
            rid = regime_index(branch, n_branch)
            slot = slot_of[rid]
            if slot == NO_SLOT:
                slot = next_slot_box[0]
                next_slot_box[0] = (slot + 1) % n_slots
                if slot_regime[slot] != NO_REGIME:
                    slot_of[slot_regime[slot]] = NO_SLOT
                status = fill_slot(slot, branch, minv, elem_a, elem_b, offset,
                                   br_k, br_c, br_f0, br_has_guard, guard_rows,
                                   rate_rows, value_rows, dt, bracket_fraction,
                                   mt.OBS_DIFFERENCE if metrics_on else -1, cache)
                if status != st.OK:
                    break
                slot_of[rid] = slot
                slot_regime[slot] = rid
            if not guards_known:
                guard_state(slot_grow, slot_gdrow, slot_gdabs, slot_gtarget, slot_gelem, slot_ng,
                            slot_cols, slot, z, time_scale, g_val, g_der, zero_mark, g_side,
                            settle_order, False)
            guards_known = False
            if after_switch:
                # ---- extremum at the switch ----
                # An observer now at zero that moves to the other side than
                # before the switch had its extremum at the switch itself (its
                # root fell on the switch to round-off, on either side of it).
                for gi in range(slot_ng[slot]):
                    if slot_gtarget[slot, gi] >= 0 or not zero_mark[gi]:
                        continue
                    o = -1 - slot_gelem[slot, gi]
                    before = obs_side[o]
                    if before == 0.0 or g_side[gi] == 0.0 or g_side[gi] == before:
                        continue
                    if n_ex >= events.shape[1] and not ring:
                        status = st.EXTREMA_BUFFER_FULL
                        break
                    slot_ex = n_ex % events.shape[1]
                    value = row_dot(value_rows, o, z)
                    kind = 1 if before > 0.0 else -1
                    events[EXTREMUM_TIME, slot_ex] = t
                    events[EXTREMUM_VALUE, slot_ex] = value
                    event_ids[EXTREMUM_OBSERVER, slot_ex] = o
                    event_ids[EXTREMUM_KIND, slot_ex] = kind
                    n_ex += 1
                    if metrics_on:
                        if o >= mt.N_METRIC_OBSERVERS:
                            rd.extremum(metric_acc, metric_params, o, t, value)
                        elif o == mt.OBS_DIFFERENCE:
                            mt.event_extremum(metric_acc, metric_params, t, value)
                        elif mt.count_peak(metric_acc, metric_params, o, t, value, kind):
                            metric_acc[mt.X2] = row_dot(value_rows, mt.OBS_REAR, z)
                if status != st.OK:
                    break
                after_switch = False
        first = False

        # ---- output at t when t is on the grid (after events at t) ----
        if t == k * dt:
            if keep_trajectory:
                for i in range(n):
                    out_state[k, i] = z[i]
            k += 1
            counts[N_WRITTEN] = k
            if k >= n_out:
                break

        # ---- the next interval ----
        t_sched = sch_t[isch] if isch < ns else np.inf
        mb = slot_mb[slot]
        mode, t_end, m_steps = _plan_interval(t, k, dt, n_out, t_sched, mb, slot_hmax[slot])
        h = t_end - t
        if h <= 0.0:
            # A breakpoint exactly here: handled at the top of the loop.
            t = t_end
            continue

        if mode == _BRACKET:
            if m_steps == mb:
                _apply_map(slot_phi_br, slot, z, z1, n, slot_cols[slot, COLS_MAPS])
            else:
                # A shorter bracket (before a breakpoint, at the record's end).
                apply_columns(slot_steps, slot, z, slot_cols[slot, COLS_STEPS],
                              n * (m_steps - 1), n, z1, 0)
                for i in range(n, size):
                    z1[i] = z[i]
            order = slot_order[slot, ORDER_BRACKET]
        elif mode == _ONE_STEP:
            _apply_map(slot_phi_dt, slot, z, z1, n, slot_cols[slot, COLS_MAPS])
            order = slot_order[slot, ORDER_BRACKET]
        else:
            # At most one output step (or a sub-step where mb = 0).
            order = slot_order[slot, ORDER_SHORT]
            if mb == 0 and t_end == t + slot_hmax[slot]:
                # A whole sub-step (nothing cut it short): its cached map.
                mode = _SUB_STEP
                _apply_map(slot_phi_br, slot, z, z1, n, slot_cols[slot, COLS_MAPS])
            else:
                n_gen = slot_cols[slot, COLS_GENERATOR]
                # The order this interval needs (most are far shorter than
                # the regime's longest step, which sets `order`).
                rho_h = bracket_fraction * 2.0 * np.pi * h / slot_hmax[slot]
                p_order = min(series_order(rho_h), order)
                reg = slot_regime[slot]
                hit = ring_find(pool_h, pool_regime, pool_index, h, reg)
                if hit < 0:
                    seen = ring_find(seen_h, seen_regime, seen_index, h, reg)
                    if seen >= 0:
                        # Seen once before: worth a map of its own.
                        hit = ring_put(pool_h, pool_regime, pool_index, pool_state, h, reg)
                        _series_map(slot_vser, slot, n_obs, h, p_order, n, n_gen,
                                    pool_phi, hit)
                        ring_drop(seen_h, seen_regime, seen_index, seen_state, seen)
                if hit >= 0:
                    mode = _POOLED
                    _apply_map(pool_phi, hit, z, z1, n, n_gen)
                else:
                    ring_put(seen_h, seen_regime, seen_index, seen_state, h, reg)
                    propagate_series(slot_vser, slot, n_obs, z, h, p_order, n, n_gen, z1,
                                     series_tmp)
        _road_state(t_end, seg_t, seg_y, seg_s, z1, nq, nr)
        cached = mode != _SERIES

        # ---- guards: cheap sign tests, exact location where needed ----
        ng = slot_ng[slot]
        tau_switch = np.inf
        fired = -1
        any_obs = False
        for gi in range(ng):
            switching = slot_gtarget[slot, gi] >= 0
            obs_tau[gi] = -1.0
            obs_tau2[gi] = -1.0
            # A metrics run skips the extrema it does not need: those it never
            # will again entirely, those it will later after the sign tests
            # (their sides must stay known).
            need = mt.NEEDED
            if metrics_on and not switching:
                o = -1 - slot_gelem[slot, gi]
                if o >= mt.N_METRIC_OBSERVERS:
                    need = mt.NEEDED if rd.wants_peak(metric_params, o) else mt.NEVER
                else:
                    need = mt.observer_needed(metric_acc, metric_params, o, t, t_end)
                if need == mt.NEVER:
                    continue
            g_cols = slot_cols[slot, COLS_GUARD0 + gi]
            g1 = 0.0
            d1 = 0.0
            for j in range(g_cols):
                g1 += slot_grow[slot, gi, j] * z1[j]
                d1 += slot_gdrow[slot, gi, j] * z1[j]
            g1_val[gi] = g1
            g1_der[gi] = d1
            if need == mt.LATER:
                continue
            g0 = g_val[gi]
            d0 = g_der[gi]
            crossed = g1 != 0.0 and g_side[gi] != 0.0 and \
                (g1 > 0.0) != (g_side[gi] > 0.0)
            if zero_mark[gi] and abs(d0 * h) <= 1e-9 * abs(g1):
                candidate = True  # a tangency at the start: only the series can tell
            elif switching:
                candidate = g1 > 0.0 or (g1 == 0.0 and g0 != 0.0) or \
                    (d0 > 0.0 and d1 < 0.0)
            else:
                candidate = crossed or (g0 * d0 < 0.0 and d0 * d1 < 0.0)
            if not candidate:
                continue
            series_coefficients(slot_gser, slot, gi, z, order, g_cols, coef, 0)
            if zero_mark[gi]:
                coef[0] = 0.0
                if switching:
                    drop_round_off(coef, order, settle_order[slot_gelem[slot, gi]])
            if not switching:
                for j in range(order + 1):
                    obs_coef[gi, j] = coef[j]
            tau = first_crossing(coef, order, h, 1 if switching else 0,
                                 zero_mark[gi], work)
            if switching:
                if tau < 0.0 and g1 > 0.0:
                    tau = h  # round-off: the end state is already outside
                if tau >= 0.0 and tau < tau_switch:
                    tau_switch = tau
                    fired = gi
            else:
                if tau < 0.0 and cached and crossed:
                    # Round-off: the root sits on an end of the interval.
                    tau = h if abs(g1) <= abs(g0) else 0.0
                if tau >= 0.0:
                    obs_tau[gi] = tau
                    any_obs = True
                    if not crossed and tau < h:
                        # Back to the starting side by the end: the rate
                        # turned and crossed again (two extrema in one
                        # interval, at most: it turns at most once).
                        for j in range(order + 1):
                            coef[j] = obs_coef[gi, j]
                        obs_tau2[gi] = second_crossing(coef, order, tau, h, work)

        # ---- observers: exact extrema up to the first switch ----
        if any_obs:
            for gi in range(ng):
                for which in range(2):
                    tau = obs_tau[gi] if which == 0 else obs_tau2[gi]
                    # An extremum tied with the switch (to round-off) is taken
                    # now: after the switch its guard starts at zero and it
                    # would be lost. "Tied" is what will count as zero there
                    # (rows.at_zero): within the time resolution of the run.
                    if tau < 0.0 or tau > tau_switch * (1.0 + 1e-12) + TIME_TOL * time_scale:
                        continue
                    o = -1 - slot_gelem[slot, gi]
                    if n_ex >= events.shape[1] and not ring:
                        status = st.EXTREMA_BUFFER_FULL
                        break
                    slot_ex = n_ex % events.shape[1]
                    series_coefficients(slot_vser, slot, o, z, order, size, vcoef, 0)
                    value = poly_value(vcoef, order, tau)
                    # The rate's series, as kept before the locator (a copy
                    # costs less than computing it again).
                    for j in range(order + 1):
                        coef[j] = obs_coef[gi, j]
                    rate, slope = poly_value_slope(coef, order, tau)
                    if slope == 0.0:
                        # The kind from the rate before the root.
                        before = 0.0 if which == 0 else obs_tau[gi]
                        slope = -poly_value(coef, order, 0.5 * (before + tau))
                    kind = 1 if slope < 0.0 else -1
                    events[EXTREMUM_TIME, slot_ex] = t + tau
                    events[EXTREMUM_VALUE, slot_ex] = value
                    event_ids[EXTREMUM_OBSERVER, slot_ex] = o
                    event_ids[EXTREMUM_KIND, slot_ex] = kind
                    n_ex += 1
                    # Past the extremum the rate has the other sign.
                    g_side[gi] = -1.0 if kind > 0 else 1.0
                    if metrics_on:
                        if o >= mt.N_METRIC_OBSERVERS:
                            rd.extremum(metric_acc, metric_params, o, t + tau, value)
                        elif o == mt.OBS_DIFFERENCE:
                            mt.event_extremum(metric_acc, metric_params, t + tau, value)
                        elif mt.count_peak(metric_acc, metric_params, o, t + tau, value,
                                           kind):
                            # The rear heave at the front's third peak, exactly.
                            series_coefficients(slot_vser, slot, mt.OBS_REAR, z, order,
                                                size, vcoef, 0)
                            metric_acc[mt.X2] = poly_value(vcoef, order, tau)
                if status != st.OK:
                    break
            if status != st.OK:
                break

        # ---- metrics: exact window integrals over the interval crossed ----
        if metrics_on:
            h_run = tau_switch if fired >= 0 else h
            if mt.interval_in_windows(metric_acc, metric_params, t, t + h_run):
                whole = fired < 0 and ((mode == _BRACKET and m_steps == mb)
                                       or mode == _SUB_STEP)
                if whole and mt.whole_interval(metric_acc, metric_params, t, t + h):
                    # The cached Gram matrix: int d^2 = z^T W z.
                    integral = _gram_form(slot_gram, slot, z, size, gram_rows)
                    mt.add_whole(metric_acc, metric_params, t, t + h, 2.0 * integral)
                else:
                    # The series to the order this interval's length needs
                    # (an interval ended by a switch is shorter than a bracket).
                    rho_h = bracket_fraction * 2.0 * np.pi * h_run / slot_hmax[slot]
                    m_order = min(series_order(rho_h), order)
                    series_coefficients(slot_vser, slot, mt.OBS_DIFFERENCE, z, m_order, size,
                                        vcoef, 0)
                    mt.interval_integrals(metric_acc, metric_params, t, h_run, vcoef, m_order,
                                          min(series_order(2.0 * rho_h), 2 * m_order),
                                          square)
            if ride_on:
                # Each ride output's exact series over the interval crossed.
                rho_h = bracket_fraction * 2.0 * np.pi * h_run / slot_hmax[slot]
                r_order = min(series_order(rho_h), order)
                top2 = min(series_order(2.0 * rho_h), 2 * r_order)
                top4 = min(series_order(4.0 * rho_h), 4 * r_order)
                for r in range(n_ride):
                    series_coefficients(slot_vser, slot, mt.N_METRIC_OBSERVERS + r, z, r_order,
                                        size, vcoef, 0)
                    rd.add_interval(metric_acc, metric_params, t, h_run, branch, r, vcoef,
                                    r_order, top2, top4, square, fourth)
                rd.add_gated_time(metric_acc, metric_params, t, h_run, branch)

        # ---- output points inside a bracket, before any switch ----
        k_bracket = k
        if mode == _BRACKET:
            # Output j of the bracket (time (k_bracket - 1 + j) dt) is
            # steps_j z; the last one is the bracket's end, written above.
            if fired >= 0:
                # The first output at or after the switch: estimated, then
                # settled by the same comparison (k dt grows with k).
                t_stop_out = t + tau_switch
                k_end = max(k, min(int(t_stop_out / dt), k + m_steps))
                while k_end > k and (k_end - 1) * dt >= t_stop_out:
                    k_end -= 1
                while k_end * dt < t_stop_out:
                    k_end += 1
            else:
                k_end = k - 1 + m_steps  # t_end is that output
            m_out = k_end - k
            if keep_trajectory and m_out > 0:
                if slot_cols[slot, COLS_STEPS] == 4:
                    apply_four_columns(slot_steps, slot, z, 0, m_out * n, flat_out, k * n)
                else:
                    apply_columns(slot_steps, slot, z, slot_cols[slot, COLS_STEPS], 0,
                                  m_out * n, flat_out, k * n)
            k = k_end
            counts[N_WRITTEN] = k

        if fired >= 0:
            # ---- a switching event inside the interval ----
            t_event = t + tau_switch
            if tau_switch == h:
                for i in range(size):
                    z[i] = z1[i]
            elif mode == _BRACKET and k > k_bracket:
                # From the last output before the event (at most dt back): a
                # short series instead of one over the whole bracket.
                t_last = (k - 1) * dt
                apply_columns(slot_steps, slot, z, slot_cols[slot, COLS_STEPS],
                              n * (k - k_bracket - 1), n, zs, 0)
                for i in range(n, size):
                    zs[i] = z[i]
                _road_state(t_last, seg_t, seg_y, seg_s, zs, nq, nr)
                tau_last = t_event - t_last
                propagate_series(slot_vser, slot, n_obs, zs, tau_last,
                                 slot_order[slot, ORDER_SHORT], n,
                                 slot_cols[slot, COLS_GENERATOR], z1, series_tmp)
                for i in range(size):
                    z[i] = z1[i]
            else:
                propagate_series(slot_vser, slot, n_obs, z, tau_switch, order, n,
                                 slot_cols[slot, COLS_GENERATOR], z1, series_tmp)
                for i in range(size):
                    z[i] = z1[i]
            t = t_event
            _road_state(t, seg_t, seg_y, seg_s, z, nq, nr)
            for e in range(ne):
                old_branch[e] = branch[e]
            branch[slot_gelem[slot, fired]] = slot_gtarget[slot, fired]
            for i in range(n_obs):
                obs_side[i] = 0.0
            for gi in range(ng):
                if slot_gtarget[slot, gi] < 0:
                    obs_side[-1 - slot_gelem[slot, gi]] = g_side[gi]
            after_switch = True
            # Usually the new regime is cached and the flow clearly stays in
            # it: then its guard rows settle it; otherwise the full test.
            target = slot_of[regime_index(branch, n_branch)]
            guards_known = target != NO_SLOT and guard_state(
                slot_grow, slot_gdrow, slot_gdabs, slot_gtarget, slot_gelem, slot_ng, slot_cols, target,
                z, time_scale, g_val, g_der, zero_mark, g_side, settle_order, True)
            if not guards_known:
                select_branches(z, branch, minv, elem_a, elem_b, offset, br_k, br_c, br_f0,
                                br_has_guard, guard_rows, zmat, powers, abs_powers, taylor,
                                taylor_scale, at_side, settle_order, time_scale,
                                n_branch, slot_of, slot_z)
            n_ev = _record_events(t, branch, old_branch, events, event_ids, n_ev, ring)
            if n_ev < 0:
                status = st.EVENT_BUFFER_FULL
                break
            # Counted even if the branches came back: a ping-pong at one
            # instant is a cluster too.
            events_this_step += 1
            if events_this_step > max_cluster:
                status = st.EVENT_CLUSTER
                break
            slot = _LOOKUP
            continue

        # ---- no switch: accept the interval ----
        for i in range(size):
            z[i] = z1[i]
        for gi in range(ng):
            g_val[gi] = g1_val[gi]
            g_der[gi] = g1_der[gi]
            zero_mark[gi] = False
            if g1_val[gi] != 0.0:
                g_side[gi] = 1.0 if g1_val[gi] > 0.0 else -1.0
        t = t_end
        events_this_step = 0
        if ring and metrics_on and not ride_on and mt.complete(metric_acc, metric_params, t):
            break  # a metrics run is done once nothing can change its metrics

    if n_ev < 0:
        n_ev = 0
    counts[N_EVENTS] = n_ev
    counts[N_EXTREMA] = n_ex
    if metrics_on:
        metric_acc[mt.T_END] = t
    if status != st.OK:
        fail_time[0] = t
    return status
