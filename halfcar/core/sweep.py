"""Sweep driver: many designs x many speeds, metrics only.

Each design (one car) runs every one of its speeds in turn, sharing the
design's regime cache across speeds. The kernel runs a block of designs
without the GIL; the caller (:mod:`halfcar.analysis.sweep`) runs blocks on
as many Python threads as numba's thread count. Not numba's ``prange``: its
parallel lowering compiled the kernel, with the integrator inlined, in
28 s against 7 s for this serial one, and the blocks balance the load as
well (a design's cost varies with its switches). A metrics run keeps no trajectory and
needs no output grid: the metrics come from the exact series of each
interval (:mod:`halfcar.core.metrics`), so memory grows with the grid of
designs, not with the duration, and nothing depends on an output step. The
road schedule is built here per speed (rear delayed by l/v).
"""

import numpy as np

from .axle import N_COLUMNS, step_segments, third_peak
from .axle_pair import STACK_ROWS, heave_at, window_metrics
from .integrator import integrate
from .jit import jit
from . import metrics as mt
from .packed import OUT_INT_HEAD, OUT_REAL_HEAD, pack_tables
from .regime import new_cache_buffers
from .schedule import road_schedule
from .status import EVENT_BUFFER_FULL
from .tables import CarTables, RunTables

#: Columns of the sweep's metric output: those of :func:`halfcar.core.metrics.finish`.
N_METRICS = mt.N_FINISHED
_EVENT_RING = 256


@jit(nogil=True, entry=True, opt=3)
def sweep_designs(minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp,
                  br_has_guard, br_guard_row, obs_row, obs_value_row, offset,
                  nominal_branch, wheelbase, speeds, keys, left, right, slope,
                  road_start, height, level, band, duration, bracket_fraction, max_cluster,
                  event_window, residual_window, max_slots, ride_params, out, ride_out, flags,
                  status):
    """Flat-ride (and ride) metrics of every design at each of its speeds.

    Parameters
    ----------
    minv : ndarray, shape (D, nq, nq)
        Per design: inverse mass matrix.
    elem_a, elem_b, n_branch, br_f0, br_has_guard, br_guard_row
        Shared element tables (see :func:`halfcar.core.integrator.integrate`).
    obs_row, obs_value_row : ndarray, shape (D, no, N)
        Per design: the observers of a metrics run (:mod:`halfcar.core.metrics`),
        then those of its ride metrics (:mod:`halfcar.core.ride`).
    br_k, br_c : ndarray, shape (D, ne, B)
        Per design: branch stiffness and damping.
    br_imp : ndarray, shape (D, ne, B, 2)
        Per design: jump damping.
    offset : ndarray, shape (D, nq, nr)
        Per design: road offset ``E``.
    nominal_branch : ndarray of int, shape (ne,)
        Branches at static equilibrium (the initial guess).
    wheelbase : ndarray, shape (D,)
        m.
    speeds : ndarray, shape (D, S)
        Each design's speeds (m/s).
    keys, left, right, slope : ndarray, shape (P,)
        The road profile (see :func:`road_schedule`).
    road_start : float
        Distance (m) where the road first changes.
    height : float
        The road's reference height (m), for the normalisation.
    level, band : float
        The road's final height and the peak count's hysteresis (m)
        (:func:`halfcar.core.metrics.count_peak`).
    duration : float
        Run length (s).
    bracket_fraction : float
    max_cluster : int
    event_window, residual_window : float
        Metric windows (s).
    max_slots : int
        Regime cache size.
    ride_params : ndarray, shape (P,)
        The ride metrics' parameters after the flat ride's
        (:mod:`halfcar.core.ride`; empty: none), shared by the designs.
    out : ndarray, shape (D, S, N_METRICS)
        Written: the columns of :func:`halfcar.core.metrics.finish`; NaN
        where the run failed.
    ride_out : ndarray, shape (D, S, A)
        Written: the ride accumulator (:mod:`halfcar.core.ride`; ``A = 0``
        without ride metrics).
    flags : ndarray of int, shape (D, S)
        Written: what could not be evaluated (``halfcar.core.metrics`` flags).
    status : ndarray of int, shape (D, S)
        Written: the integrator's status per run.
    """
    n_designs = speeds.shape[0]
    n_speeds = speeds.shape[1]
    nq = minv.shape[1]
    nr = elem_b.shape[1]
    ne = elem_a.shape[0]
    n_obs = obs_row.shape[1]
    p = keys.shape[0]
    for d in range(n_designs):
        # Thread-local copies: views of shared arrays would make the threads
        # update the same reference counts (one cache line between cores).
        t_minv, t_br_k, t_br_c = minv[d].copy(), br_k[d].copy(), br_c[d].copy()
        t_br_imp, t_offset = br_imp[d].copy(), offset[d].copy()
        t_elem_a, t_elem_b, t_n_branch = elem_a.copy(), elem_b.copy(), n_branch.copy()
        t_br_f0, t_has_guard, t_guard_row = br_f0.copy(), br_has_guard.copy(), br_guard_row.copy()
        t_obs_row, t_obs_value_row = obs_row[d].copy(), obs_value_row[d].copy()
        t_keys, t_left, t_right, t_slope = keys.copy(), left.copy(), right.copy(), slope.copy()
        cache_real, cache_int = new_cache_buffers(t_n_branch, nq, nr, 2 * ne + n_obs, n_obs,
                                                  max_slots)
        no_trajectory = np.empty((0, 2 * nq))
        # Events and extrema in rings (a metrics run keeps only the newest).
        out_real = np.empty(OUT_REAL_HEAD + 3 * _EVENT_RING)
        out_int = np.empty(OUT_INT_HEAD + ne + 4 * _EVENT_RING, dtype=np.int64)
        init_h = np.zeros(2)
        init_r = np.zeros(2)
        sch_t = np.empty(2 * p)
        sch_axle = np.empty(2 * p, dtype=np.int64)
        sch_height = np.empty(2 * p)
        sch_jump = np.empty(2 * p)
        sch_rate = np.empty(2 * p)
        params = np.zeros(mt.N_PARAMS + ride_params.shape[0])
        n_ride_acc = ride_out.shape[2]
        macc = np.zeros(mt.ACC_SIZE + n_ride_acc)
        finished = np.zeros(mt.N_FINISHED)
        q0 = np.zeros(nq)
        qd0 = np.zeros(nq)
        car = CarTables(t_minv, t_elem_a, t_elem_b, t_n_branch, t_br_k, t_br_c, t_br_f0,
                        t_br_imp, t_has_guard, t_guard_row, t_obs_row, t_obs_value_row,
                        t_offset, nominal_branch.copy())
        l = wheelbase[d]
        for j in range(n_speeds):
            v = speeds[d, j]
            ns = road_schedule(t_keys, t_left, t_right, t_slope, v, l, duration,
                               init_h, init_r, sch_t, sch_axle, sch_height,
                               sch_jump, sch_rate)
            for i in range(nq):
                acc = 0.0
                for m in range(nr):
                    acc += t_offset[i, m] * init_h[m]
                q0[i] = acc
            mt.set_params(params, road_start / v, (road_start + l) / v, event_window,
                          residual_window, level, band)
            for c in range(ride_params.shape[0]):
                params[mt.N_PARAMS + c] = ride_params[c]
            mt.reset_metric_acc(macc)
            # No output grid: two outputs, at 0 and at the end.
            run = RunTables(q0, qd0, init_h, init_r, sch_t[:ns], sch_axle[:ns],
                            sch_height[:ns], sch_jump[:ns], sch_rate[:ns])
            real_in, int_in = pack_tables(car, run)
            code = integrate(real_in, int_in, duration, 2, bracket_fraction, max_cluster,
                             cache_real, cache_int, no_trajectory, False, params, macc,
                             out_real, out_int)
            status[d, j] = code
            flags[d, j] = mt.finish(macc, params, height, finished)
            for c in range(mt.N_FINISHED):
                out[d, j, c] = finished[c]
            for c in range(n_ride_acc):
                ride_out[d, j, c] = macc[mt.ACC_SIZE + c]
            if code != 0:
                for c in range(N_METRICS):
                    out[d, j, c] = np.nan


@jit(nogil=True, entry=True, opt=3)
def sweep_uncoupled(inv_mass, stiffness, c_ext, c_comp, wheelbase, speeds, road_start,
                    height, level, band, duration, event_window, residual_window, n_rows,
                    out, flags, status):
    """:func:`sweep_designs` for uncoupled cars on a road step, in closed form.

    Each design's axles are one-mass oscillators (a diagonal mass matrix);
    their step responses (:mod:`halfcar.core.axle`) do not depend on the
    speed, which only sets when each axle meets the step. So each axle's
    half-cycles are built once per design and every speed reads its metrics
    off them (:mod:`halfcar.core.axle_pair`): the same metrics, flags and
    normalisation as :func:`sweep_designs` (:func:`halfcar.core.metrics.finish`).

    Parameters
    ----------
    inv_mass, stiffness, c_ext, c_comp : ndarray, shape (D, 2)
        Per design and axle (front, rear): 1 / corner mass (1/kg), spring
        rate (N/m), damping in extension and compression (N s/m); every
        regime underdamped.
    wheelbase : ndarray, shape (D,)
        m.
    speeds : ndarray, shape (D, S)
        m/s.
    road_start : float
        Distance of the step (m), >= 0.
    height : float
        The road's reference height (m), the metrics' normalisation.
    level : float
        The step (m, up > 0): the road's final height.
    band : float
        The peak count's hysteresis (m).
    duration, event_window, residual_window : float
        s.
    n_rows : int
        Rows of each axle's table: enough for the half-cycles of
        ``duration`` (else the run's status is ``EVENT_BUFFER_FULL``).
    out : ndarray, shape (D, S, N_METRICS)
    flags, status : ndarray of int, shape (D, S)
        Written, as :func:`sweep_designs` writes them.
    """
    n_designs = speeds.shape[0]
    n_speeds = speeds.shape[1]
    params = np.zeros(mt.N_PARAMS)
    acc = np.zeros(mt.ACC_SIZE)
    finished = np.zeros(mt.N_FINISHED)
    stack = np.empty((STACK_ROWS, 9))
    t_front_rows = np.empty((n_rows, N_COLUMNS))
    t_rear_rows = np.empty((n_rows, N_COLUMNS))
    slack = 1e-12 * max(duration, 1.0)  # as finish() allows a window's end
    # The rows cover every local time a window can reach (the inputs are at
    # t >= 0, the windows end by duration + slack).
    horizon = duration + 2.0 * slack
    for d in range(n_designs):
        n_front = step_segments(inv_mass[d, 0], stiffness[d, 0], c_ext[d, 0], c_comp[d, 0],
                                level, horizon, t_front_rows)
        n_rear = step_segments(inv_mass[d, 1], stiffness[d, 1], c_ext[d, 1], c_comp[d, 1],
                               level, horizon, t_rear_rows)
        for j in range(n_speeds):
            v = speeds[d, j]
            t_front = road_start / v
            t_rear = (road_start + wheelbase[d]) / v
            mt.set_params(params, t_front, t_rear, event_window, residual_window, level, band)
            mt.reset_metric_acc(acc)
            code = 0
            if n_front < 0 or n_rear < 0:
                code = EVENT_BUFFER_FULL
            else:
                count_f, tau_f, heave_f = third_peak(t_front_rows, n_front, level, band,
                                                     duration - t_front)
                count_r, tau_r, _ = third_peak(t_rear_rows, n_rear, level, band,
                                               duration - t_rear)
                acc[mt.N_FRONT] = count_f
                acc[mt.N_REAR] = count_r
                acc[mt.T_END] = duration
                if count_f >= 3.0:
                    t3 = t_front + tau_f
                    acc[mt.T3F] = t3
                    acc[mt.X1] = heave_f
                    acc[mt.X2] = heave_at(t_rear_rows, n_rear, t_rear, level, t3)
                    if t3 + residual_window <= duration + slack:
                        acc[mt.RES_SUM] = window_metrics(
                            t_front_rows, n_front, t_front, t_rear_rows, n_rear, t_rear, t3,
                            t3 + residual_window, False, stack)[0]
                if count_r >= 3.0:
                    acc[mt.T3R] = t_rear + tau_r
                if t_rear + event_window <= duration + slack:
                    ev_sum, ev_peak = window_metrics(
                        t_front_rows, n_front, t_front, t_rear_rows, n_rear, t_rear, t_rear,
                        t_rear + event_window, True, stack)
                    acc[mt.EV_SUM] = ev_sum
                    acc[mt.EV_PEAK] = ev_peak
            status[d, j] = code
            flags[d, j] = mt.finish(acc, params, height, finished)
            for c in range(mt.N_FINISHED):
                out[d, j, c] = finished[c] if code == 0 else np.nan
