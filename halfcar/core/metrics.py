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


@jit(inline="always")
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
def relevant(k0, k1, dt, last_t, have_last, event_start, event_stop, t3f,
             residual_length):
    """Whether the pairs of samples ending at outputs ``k0 .. k1-1`` (the
    first one from the last sample seen) reach into a window.

    Scalars only (``acc[LAST_T]``, ``acc[HAVE_LAST]``, the event window,
    ``acc[T3F]``, the residual window's length): the integrator asks this
    at every bracket, and array arguments would cost atomic reference
    counts on each call.

    Until the front's third peak is found the residual window is unknown,
    but it starts after every output the integrator has passed, so no pair
    seen so far reaches it; the pair across its start is formed later, from
    the last sample seen (kept even when a batch is skipped).
    """
    lo = last_t if have_last > 0.0 else k0 * dt
    hi = (k1 - 1) * dt
    if hi > event_start and lo < event_stop:
        return True
    return t3f == t3f and hi > t3f and lo < t3f + residual_length


@jit
def relevant_batch(k0, k1, dt, params, acc):
    """:func:`relevant` with the window parameters and accumulator arrays."""
    return relevant(k0, k1, dt, acc[LAST_T], acc[HAVE_LAST], params[EVENT_START],
                    params[EVENT_STOP], acc[T3F], params[RESIDUAL_LENGTH])


@jit(inline="always")
def skip(k, dt, p, acc):
    """Take output ``k`` (``p``) as the last sample seen without summing."""
    acc[LAST_T] = k * dt
    acc[LAST_P] = p
    acc[HAVE_LAST] = 1.0


@jit(inline="always")
def _pair(t0, p0, t1, p1, w0, w1, half_dt):
    """One trapezoid of ``p^2`` in the window ``[w0, w1]``: ``(sum, covered
    time, peak)``; the peak of a pair inside the window is ``|p1|`` (its left
    end was counted with the pair before, unless the window opens there)."""
    if w0 <= t0 and t1 <= w1:
        # A window opening exactly at t0: no earlier pair reaches into it.
        peak = max(abs(p1), abs(p0)) if t0 == w0 else abs(p1)
        return half_dt * (p0 * p0 + p1 * p1), t1 - t0, peak
    return _window_part(t0, p0, t1, p1, w0, w1)


@jit(inline="always")
def _window_run(pvals, lo, hi, k0, dt, w0, w1):
    """The pairs ``(j-1, j)``, ``lo <= j <= hi``, of consecutive outputs
    (output ``j`` at ``(k0 + j) dt``) in the window ``[w0, w1]``:
    ``(sum, covered time, peak)``.

    The pairs wholly inside form one run, summed with four partial sums (a
    single sum would run at the latency of one add per output); only the
    two pairs across the window's ends need :func:`_window_part`.
    """
    total, cover, peak = 0.0, 0.0, 0.0
    if hi < lo:
        return total, cover, peak
    t_lo = (k0 + lo - 1) * dt
    t_hi = (k0 + hi) * dt
    if t_hi <= w0 or t_lo >= w1:
        return total, cover, peak  # no pair reaches into the window
    # ja: first pair whose left end is in (t >= w0); jb: last whose right
    # end is (t <= w1). Estimated, then settled by the exact comparisons.
    if t_lo >= w0:
        ja = lo
    else:
        ja = int(min(max(w0 / dt - k0 + 1.0, lo - 1.0), hi + 1.0))
        while ja > lo and (k0 + ja - 2) * dt >= w0:
            ja -= 1
        while ja <= hi and (k0 + ja - 1) * dt < w0:
            ja += 1
        ja = max(ja, lo)
    if t_hi <= w1:
        jb = hi
    else:
        jb = int(min(max(w1 / dt - k0, lo - 1.0), hi + 1.0))
        while jb < hi and (k0 + jb + 1) * dt <= w1:
            jb += 1
        while jb >= lo and (k0 + jb) * dt > w1:
            jb -= 1
        jb = min(jb, hi)
    if ja <= jb:
        # Indices from max(., 0) are provably non-negative (no wraparound
        # test in the loop); no view either (a view costs atomic reference
        # counts on every call).
        base = max(ja, 0)
        n_run = max(jb - base, 0)
        s0, s1, s2, s3 = 0.0, 0.0, 0.0, 0.0
        m0, m1, m2, m3 = 0.0, 0.0, 0.0, 0.0
        n4 = n_run // 4
        for q in range(n4):
            a = pvals[base + 4 * q]
            b = pvals[base + 4 * q + 1]
            c = pvals[base + 4 * q + 2]
            d = pvals[base + 4 * q + 3]
            a2, b2, c2, d2 = a * a, b * b, c * c, d * d
            s0 += a2
            s1 += b2
            s2 += c2
            s3 += d2
            m0 = a2 if a2 > m0 else m0
            m1 = b2 if b2 > m1 else m1
            m2 = c2 if c2 > m2 else m2
            m3 = d2 if d2 > m3 else m3
        for i in range(base + 4 * n4, base + n_run):
            a2 = pvals[i] * pvals[i]
            s0 += a2
            m0 = a2 if a2 > m0 else m0
        first, last = pvals[ja - 1], pvals[jb]
        inner = (s0 + s1) + (s2 + s3)
        total = 0.5 * dt * (first * first + last * last + 2.0 * inner)
        cover = (k0 + jb) * dt - (k0 + ja - 1) * dt
        peak = max(np.sqrt(max(max(m0, m1), max(m2, m3))), abs(last))
        if (k0 + ja - 1) * dt == w0:
            peak = max(peak, abs(first))  # see _pair
    # The pairs across the ends (one pair if the window lies inside it).
    for side in range(2):
        j = ja - 1 if side == 0 else jb + 1
        if j < lo or j > hi or (side == 1 and j == ja - 1):
            continue
        part, part_cover, part_peak = _window_part(
            (k0 + j - 1) * dt, pvals[j - 1], (k0 + j) * dt, pvals[j], w0, w1)
        if part_cover > 0.0:
            total += part
            cover += part_cover
            peak = max(peak, part_peak)
    return total, cover, peak


@jit
def accumulate(k0, count, dt, pvals, event_start, event_stop, residual_length, acc):
    """Feed outputs ``k0 .. k0+count-1`` (``p = pvals[0 .. count-1]``): the
    pairs of consecutive samples, from the last one seen, in each window
    (the event window ``[event_start, event_stop]`` and the residual window
    of ``residual_length`` from the front's third peak, s)."""
    t3f = acc[T3F]
    have_t3f = t3f == t3f
    ev0, ev1 = event_start, event_stop
    res0 = t3f
    res1 = t3f + residual_length
    if acc[HAVE_LAST] > 0.0:
        t_prev, p_prev = acc[LAST_T], acc[LAST_P]
        t, p = k0 * dt, pvals[0]
        half_dt = 0.5 * dt
        part, cover, peak = _pair(t_prev, p_prev, t, p, ev0, ev1, half_dt)
        if cover > 0.0:
            acc[EV_SUM] += part
            acc[EV_COVER] += cover
            acc[EV_PEAK] = max(acc[EV_PEAK], peak)
        if have_t3f:
            part, cover, _ = _pair(t_prev, p_prev, t, p, res0, res1, half_dt)
            acc[RES_SUM] += part
            acc[RES_COVER] += cover
    if count > 1:
        part, cover, peak = _window_run(pvals, 1, count - 1, k0, dt, ev0, ev1)
        acc[EV_SUM] += part
        acc[EV_COVER] += cover
        acc[EV_PEAK] = max(acc[EV_PEAK], peak)
        if have_t3f:
            part, cover, _ = _window_run(pvals, 1, count - 1, k0, dt, res0, res1)
            acc[RES_SUM] += part
            acc[RES_COVER] += cover
    skip(k0 + count - 1, dt, pvals[count - 1], acc)


@jit
def feed(k0, count, dt, pvals, params, acc):
    """:func:`accumulate` where :func:`relevant`, else :func:`skip` to the last."""
    if relevant_batch(k0, k0 + count, dt, params, acc):
        accumulate(k0, count, dt, pvals, params[EVENT_START], params[EVENT_STOP],
                   params[RESIDUAL_LENGTH], acc)
    else:
        skip(k0 + count - 1, dt, pvals[count - 1], acc)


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
