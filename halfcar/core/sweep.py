"""Parallel sweep driver: many designs x many speeds, metrics only.

Each design (one car) runs every one of its speeds on one thread, sharing the
design's regime cache across speeds; no trajectory is kept: the pitch at
each output feeds the in-kernel flat-ride metrics, so memory grows with the
grid, not with the duration. The road schedule is built here per speed
(rear delayed by l/v).
"""

import numpy as np
from numba import prange

from .integrator import integrate
from .metrics import new_metric_acc
from .jit import jit
from .regime import new_cache
from .schedule import road_schedule

#: Columns of the sweep's metric output.
SYNC_HEIGHT, SYNC_TIME, RESIDUAL_RMS, EVENT_RMS, EVENT_PEAK, THIRD_PEAK, SWITCHES = range(7)
N_METRICS = 7
_EVENT_RING = 256


@jit(parallel=True)
def sweep_designs(minv, elem_a, elem_b, n_branch, br_k, br_c, br_f0, br_imp,
                  br_has_guard, br_guard_row, obs_row, obs_value_row, offset,
                  nominal_branch, metric_row, wheelbase, speeds, keys, left, right, slope,
                  road_start, duration, dt, bracket_fraction, max_cluster,
                  event_window, residual_window, max_slots, out, status):
    """Flat-ride metrics of every design at each of its speeds.

    Parameters
    ----------
    minv : ndarray, shape (D, nq, nq)
        Per design: inverse mass matrix.
    elem_a, elem_b, n_branch, br_f0, br_has_guard, br_guard_row, obs_row, obs_value_row
        Shared element tables (see :func:`halfcar.core.integrator.integrate`).
    br_k, br_c : ndarray, shape (D, ne, B)
        Per design: branch stiffness and damping.
    br_imp : ndarray, shape (D, ne, B, 2)
        Per design: jump impulse coefficients.
    offset : ndarray, shape (D, nq, nr)
        Per design: road offset ``E``.
    nominal_branch : ndarray of int, shape (ne,)
        Branches at static equilibrium (the initial guess).
    metric_row : ndarray, shape (D, 2 nq + nr)
        Per design: the normalised pitch ``pitch / (h / l)`` on ``[q, q', y]``.
    wheelbase : ndarray, shape (D,)
        m.
    speeds : ndarray, shape (D, S)
        Each design's speeds (m/s).
    keys, left, right, slope : ndarray, shape (P,)
        The road profile (see :func:`road_schedule`).
    road_start : float
        Distance (m) where the road first changes.
    duration, dt : float
        Run length and output step (s).
    bracket_fraction : float
    max_cluster : int
    event_window, residual_window : float
        Metric windows (s).
    max_slots : int
        Regime cache size.
    out : ndarray, shape (D, S, N_METRICS)
        Written: sync height error (-), sync time error (s), residual pitch
        RMS, event pitch RMS and peak (-), front third peak time (s),
        number of switches.
    status : ndarray of int, shape (D, S)
        Written: the integrator's status per run.
    """
    n_designs = speeds.shape[0]
    n_speeds = speeds.shape[1]
    nq = minv.shape[1]
    nr = elem_b.shape[1]
    ne = elem_a.shape[0]
    n_obs = obs_row.shape[0]
    n_out = int(np.floor(duration / dt * (1.0 + 1e-12))) + 1
    p = keys.shape[0]
    for d in prange(n_designs):
        # Thread-local copies: views of shared arrays would make both threads
        # update the same reference counts (one cache line between cores).
        t_minv, t_br_k, t_br_c = minv[d].copy(), br_k[d].copy(), br_c[d].copy()
        t_br_imp, t_offset, t_metric = br_imp[d].copy(), offset[d].copy(), metric_row[d].copy()
        t_elem_a, t_elem_b, t_n_branch = elem_a.copy(), elem_b.copy(), n_branch.copy()
        t_br_f0, t_has_guard, t_guard_row = br_f0.copy(), br_has_guard.copy(), br_guard_row.copy()
        t_obs_row, t_obs_value_row = obs_row.copy(), obs_value_row.copy()
        t_keys, t_left, t_right, t_slope = keys.copy(), left.copy(), right.copy(), slope.copy()
        cache = new_cache(t_n_branch, nq, nr, 2 * ne + n_obs, n_obs, max_slots)
        no_trajectory = np.empty((0, 2 * nq))
        events = np.empty((3, _EVENT_RING))
        event_ids = np.empty((4, _EVENT_RING), dtype=np.int64)
        counts = np.zeros(3, dtype=np.int64)
        fail_time = np.zeros(1)
        branch_start = np.zeros(ne, dtype=np.int64)
        init_h = np.zeros(2)
        init_r = np.zeros(2)
        sch_t = np.empty(2 * p)
        sch_axle = np.empty(2 * p, dtype=np.int64)
        sch_height = np.empty(2 * p)
        sch_jump = np.empty(2 * p)
        sch_rate = np.empty(2 * p)
        params = np.zeros(6)
        q0 = np.zeros(nq)
        qd0 = np.zeros(nq)
        branch0 = nominal_branch.copy()
        l = wheelbase[d]
        for j in range(n_speeds):
            v = speeds[d, j]
            ns = road_schedule(t_keys, t_left, t_right, t_slope, v, l, (n_out - 1) * dt,
                               init_h, init_r, sch_t, sch_axle, sch_height,
                               sch_jump, sch_rate)
            for i in range(nq):
                acc = 0.0
                for m in range(nr):
                    acc += t_offset[i, m] * init_h[m]
                q0[i] = acc
            front_start = road_start / v
            rear_start = (road_start + l) / v
            params[0] = front_start
            params[1] = rear_start
            params[2] = rear_start
            params[3] = rear_start + event_window
            params[4] = residual_window
            params[5] = 1.0
            macc = new_metric_acc()
            code = integrate(
                t_minv, t_elem_a, t_elem_b, t_n_branch, t_br_k, t_br_c, t_br_f0,
                t_br_imp, t_has_guard, t_guard_row, t_obs_row, t_obs_value_row,
                t_offset, branch0, q0, qd0, init_h, init_r, sch_t[:ns],
                sch_axle[:ns], sch_height[:ns], sch_jump[:ns], sch_rate[:ns],
                dt, n_out, bracket_fraction, max_cluster, cache, no_trajectory,
                False, t_metric, params, macc, branch_start,
                events, event_ids,
                counts, fail_time)
            status[d, j] = code
            t_end = (n_out - 1) * dt
            out[d, j, SYNC_HEIGHT] = abs(macc[1] - macc[2])
            out[d, j, SYNC_TIME] = macc[0] - macc[3]
            out[d, j, THIRD_PEAK] = macc[0]
            # A window is defined only if the record covers it.
            if macc[0] == macc[0] and macc[0] + residual_window <= t_end * (1 + 1e-12):
                out[d, j, RESIDUAL_RMS] = np.sqrt(macc[6] / macc[13]) if macc[13] > 0 else np.nan
            else:
                out[d, j, RESIDUAL_RMS] = np.nan
            if rear_start + event_window <= t_end * (1 + 1e-12) and macc[12] > 0:
                out[d, j, EVENT_RMS] = np.sqrt(macc[4] / macc[12])
                out[d, j, EVENT_PEAK] = macc[5]
            else:
                out[d, j, EVENT_RMS] = np.nan
                out[d, j, EVENT_PEAK] = np.nan
            out[d, j, SWITCHES] = counts[0]
            if code != 0:
                for c in range(N_METRICS):
                    out[d, j, c] = np.nan
