"""Outputs from the integrator's compact record, in one pass.

The integrator stores only the relative mechanical state at each output time,
the branches at ``t = 0+`` and the switching events; the road at each output
time follows exactly from the schedule. This kernel rebuilds absolute
coordinates, road inputs, branches, element forces and accelerations.
"""

import numpy as np

from .jit import jit


@jit(entry=True)
def reconstruct(state, dt, offset, minv, elem_a, elem_b, br_k, br_c, br_f0,
                road_y0, road_slope0, sch_t, sch_axle, sch_height, sch_slope,
                branch_start, ev_t, ev_elem, ev_branch,
                q, qd, y, yd, branch, rate, damping_force, force, qdd):
    """Fill the output arrays (all shape (T, .), written in place).

    Parameters
    ----------
    state : ndarray, shape (T, 2 nq)
        ``[q - E y, q' - E y']`` at ``t_k = k dt``.
    dt : float
        Output step (s).
    offset : ndarray, shape (nq, nr)
        ``E``.
    minv, elem_a, elem_b, br_k, br_c, br_f0
        The assembly's tables (see :func:`halfcar.core.integrator.integrate`).
    road_y0, road_slope0, sch_t, sch_axle, sch_height, sch_slope
        The road schedule.
    branch_start : ndarray of int, shape (ne,)
    ev_t, ev_elem, ev_branch : ndarray, shape (E,)
        Switching events in time order.
    q, qd : ndarray, shape (T, nq)
        Coordinates (m) and rates (m/s).
    y, yd : ndarray, shape (T, nr)
        Road heights (m) and rates (m/s), after any jump at ``t_k``.
    branch : ndarray of int, shape (T, ne)
    rate : ndarray, shape (T, ne)
        Element relative velocity ``d'`` (m/s).
    damping_force : ndarray, shape (T, ne)
        ``c d' + f0`` of the active branch (N): a damper's force (its
        segments' offsets included).
    force : ndarray, shape (T, ne)
        Total element force ``k d + c d' + f0`` (N).
    qdd : ndarray, shape (T, nq)
        Accelerations (m/s^2).
    """
    n_out = state.shape[0]
    nq, nr = offset.shape
    ne = elem_a.shape[0]
    seg_t = np.zeros(nr)
    seg_y = road_y0.copy()
    seg_s = road_slope0.copy()
    current = branch_start.copy()
    # Generalised force of a unit element force: -M^-1 a_e, shape (nq, ne).
    unit = np.zeros((nq, ne))
    for i in range(nq):
        for e in range(ne):
            for j in range(nq):
                unit[i, e] -= minv[i, j] * elem_a[e, j]
    isch = 0
    iev = 0
    ns = sch_t.shape[0]
    n_ev = ev_t.shape[0]
    for k in range(n_out):
        t = k * dt
        # Same rule as the integrator: breakpoints and events at t apply.
        while isch < ns and sch_t[isch] <= t:
            a = sch_axle[isch]
            seg_t[a] = sch_t[isch]
            seg_y[a] = sch_height[isch]
            seg_s[a] = sch_slope[isch]
            isch += 1
        while iev < n_ev and ev_t[iev] <= t:
            current[ev_elem[iev]] = ev_branch[iev]
            iev += 1
        for j in range(nr):
            y[k, j] = seg_y[j] + seg_s[j] * (t - seg_t[j])
            yd[k, j] = seg_s[j]
        for i in range(nq):
            qi = state[k, i]
            vi = state[k, nq + i]
            for j in range(nr):
                qi += offset[i, j] * y[k, j]
                vi += offset[i, j] * yd[k, j]
            q[k, i] = qi
            qd[k, i] = vi
        for i in range(nq):
            qdd[k, i] = 0.0
        for e in range(ne):
            b = current[e]
            branch[k, e] = b
            d = 0.0
            dd = 0.0
            for i in range(nq):
                d += elem_a[e, i] * q[k, i]
                dd += elem_a[e, i] * qd[k, i]
            for j in range(nr):
                d += elem_b[e, j] * y[k, j]
                dd += elem_b[e, j] * yd[k, j]
            rate[k, e] = dd
            damping_force[k, e] = br_c[e, b] * dd + br_f0[e, b]
            f = br_k[e, b] * d + br_c[e, b] * dd + br_f0[e, b]
            force[k, e] = f
            for i in range(nq):
                qdd[k, i] += unit[i, e] * f
