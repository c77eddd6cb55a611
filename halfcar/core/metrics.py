"""In-kernel flat-ride metrics: windowed pitch RMS and peak, fed output by output.

A metrics-only run (a sweep) keeps no trajectory: the integrator hands the
normalised pitch ``p`` at each output time to :func:`accumulate`, which keeps
the sums of DESIGN.md §5 with the same rule as
:func:`halfcar.metrics.window_rms` (trapezoid over the output samples, the
window ends interpolated). The third-peak entries are written by the
integrator when it locates the extrema.
"""

import numpy as np

from .jit import jit

# Layout of the accumulator.
T3F, X1, X2, T3R = 0, 1, 2, 3
EV_SUM, EV_PEAK, RES_SUM = 4, 5, 6
N_FRONT, N_REAR, LAST_T, LAST_P, HAVE_LAST = 7, 8, 9, 10, 11
EV_COVER, RES_COVER = 12, 13
ACC_SIZE = 14

# Layout of the window parameters.
FRONT_INPUT, REAR_INPUT, EVENT_START, EVENT_STOP, RESIDUAL_LENGTH, ON = range(6)


@jit
def new_metric_acc():
    """A fresh accumulator: ``[t3f, x1(t3f), x2(t3f), t3r, event sum p^2,
    event peak |p|, residual sum p^2, front peaks, rear peaks, last t,
    last p, have last, event cover, residual cover]`` (times NaN, sums 0)."""
    acc = np.zeros(ACC_SIZE)
    acc[T3F] = np.nan
    acc[X1] = np.nan
    acc[X2] = np.nan
    acc[T3R] = np.nan
    return acc


@jit
def _window_part(t0, p0, t1, p1, w0, w1):
    """Trapezoid of ``p^2`` over ``[t0, t1]`` within the window ``[w0, w1]``,
    the ends interpolated: ``(sum, covered time, peak |p| at the ends)``."""
    a = max(t0, w0)
    b = min(t1, w1)
    if not b > a:
        return 0.0, 0.0, 0.0
    slope = (p1 - p0) / (t1 - t0)
    pa = p0 + slope * (a - t0)
    pb = p0 + slope * (b - t0)
    return 0.5 * (b - a) * (pa * pa + pb * pb), b - a, max(abs(pa), abs(pb))


@jit
def _span(params, acc):
    """First and last time (s) whose samples can still change the metrics."""
    t3f = acc[T3F]
    ev0, ev1 = params[EVENT_START], params[EVENT_STOP]
    if t3f == t3f:
        return min(ev0, t3f), max(ev1, t3f + params[RESIDUAL_LENGTH])
    # Until the front's third peak is known the residual window may start
    # anywhere after the event window opens.
    return ev0, np.inf if acc[N_FRONT] < 3.0 else ev1


@jit
def needed(k0, k1, dt, params, acc):
    """Whether any of the outputs ``k0 .. k1-1`` would change the metrics."""
    if k1 <= k0:
        return False
    t_first, t_last = _span(params, acc)
    if k1 * dt < t_first:
        return False  # the last one is more than dt before the span
    return not (k0 * dt > t_last and acc[LAST_T] > t_last)


@jit
def accumulate(k0, count, dt, pvals, params, acc):
    """Feed outputs ``k0 .. k0+count-1`` (``p = pvals[0 .. count-1]``).

    Samples more than ``dt`` before the span that matters, and samples past
    it once the last one fed is past it, are skipped: feeding them would not
    change the sums.
    """
    t3f = acc[T3F]
    have_t3f = t3f == t3f
    ev0, ev1 = params[EVENT_START], params[EVENT_STOP]
    res0 = t3f
    res1 = t3f + params[RESIDUAL_LENGTH]
    t_first, t_last = _span(params, acc)
    have = acc[HAVE_LAST] > 0.0
    t_prev = acc[LAST_T]
    p_prev = acc[LAST_P]
    # Sums in locals: a chain through acc[] would run at memory latency.
    ev_sum, ev_peak, ev_cover = acc[EV_SUM], acc[EV_PEAK], acc[EV_COVER]
    res_sum, res_cover = acc[RES_SUM], acc[RES_COVER]
    half_dt = 0.5 * dt
    for j in range(count):
        t = (k0 + j) * dt
        if t + dt < t_first or (t > t_last and t_prev > t_last):
            continue
        p = pvals[j]
        if have and t > t_prev:
            if ev0 <= t_prev and t <= ev1:
                ev_sum += half_dt * (p_prev * p_prev + p * p)
                ev_cover += t - t_prev
                ev_peak = max(ev_peak, abs(p))
            else:
                part, cover, peak = _window_part(t_prev, p_prev, t, p, ev0, ev1)
                if cover > 0.0:
                    ev_sum += part
                    ev_cover += cover
                    ev_peak = max(ev_peak, peak)
            if have_t3f:
                if res0 <= t_prev and t <= res1:
                    res_sum += half_dt * (p_prev * p_prev + p * p)
                    res_cover += t - t_prev
                else:
                    part, cover, _ = _window_part(t_prev, p_prev, t, p, res0, res1)
                    res_sum += part
                    res_cover += cover
        t_prev = t
        p_prev = p
        have = True
    acc[EV_SUM], acc[EV_PEAK], acc[EV_COVER] = ev_sum, ev_peak, ev_cover
    acc[RES_SUM], acc[RES_COVER] = res_sum, res_cover
    acc[LAST_T] = t_prev
    acc[LAST_P] = p_prev
    acc[HAVE_LAST] = 1.0 if have else 0.0


@jit
def third_peak(acc, params, observer, time, value):
    """Count an extremum of the front (observer 0) or rear (1) body heave
    after its axle's input; returns True when it is the front's third."""
    if observer == 0 and time >= params[FRONT_INPUT]:
        acc[N_FRONT] += 1.0
        if acc[N_FRONT] == 3.0:
            acc[T3F] = time
            acc[X1] = value
            return True
    elif observer == 1 and time >= params[REAR_INPUT]:
        acc[N_REAR] += 1.0
        if acc[N_REAR] == 3.0:
            acc[T3R] = time
    return False
