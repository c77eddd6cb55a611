"""The road as the integrator sees it: timed breakpoints of both axles."""

import numpy as np

from .jit import jit


@jit(entry=True)
def road_schedule(keys, left, right, slope, speed, wheelbase, duration,
                  init_h, init_r, sch_t, sch_axle, sch_height, sch_jump, sch_rate):
    """Breakpoints of both axles in time order (as :func:`halfcar.road.schedule`).

    Parameters
    ----------
    keys, left, right, slope : ndarray, shape (P,)
        Unique profile distances (m), heights left/right of each (m), slope
        after each (m/m).
    speed : float
        m/s.
    wheelbase : float
        m; the rear sees the road ``wheelbase / speed`` later.
    duration : float
        Last time kept (s).
    init_h, init_r : ndarray, shape (2,)
        Written: heights (m) and rates (m/s) at ``t = 0-``.
    sch_t, sch_axle, sch_height, sch_jump, sch_rate : ndarray, shape (>= 2 P,)
        Written: the schedule.

    Returns
    -------
    int
        Number of breakpoints written.
    """
    p = keys.shape[0]
    first = np.zeros(2, dtype=np.int64)
    for axle in range(2):
        offset = wheelbase if axle == 1 else 0.0
        s0 = -offset
        i = np.searchsorted(keys, s0)
        if i == 0:
            init_h[axle] = left[0]
            init_r[axle] = 0.0
        else:
            init_h[axle] = right[i - 1] + slope[i - 1] * (s0 - keys[i - 1])
            init_r[axle] = slope[i - 1] * speed
        first[axle] = i
    # Merge the two axles' breakpoints (front first at equal times).
    i0 = first[0]
    i1 = first[1]
    n = 0
    while True:
        t0 = keys[i0] / speed if i0 < p else np.inf
        t1 = (keys[i1] + wheelbase) / speed if i1 < p else np.inf
        if t0 > duration and t1 > duration:
            break
        if t0 <= t1:
            j = i0
            sch_t[n] = t0
            sch_axle[n] = 0
            i0 += 1
        else:
            j = i1
            sch_t[n] = t1
            sch_axle[n] = 1
            i1 += 1
        sch_height[n] = right[j]
        sch_jump[n] = right[j] - left[j]
        sch_rate[n] = slope[j] * speed
        n += 1
    return n
