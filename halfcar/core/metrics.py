"""In-kernel flat-ride metrics, on the exact solution.

A metrics run needs three observers, in this order: the body heave at the
front axle, at the rear axle, and their difference ``d = x2 - x1`` (m; the
pitch times the wheelbase). Everything is computed from the exact local
polynomials the integrator already has over each interval it crosses, so no
metric depends on an output grid:

* peaks are the located extrema of the heave observers, counted by the
  lobe rule of :func:`count_peak`;
* the rear heave at the front's third peak comes from the rear observer's
  exact series at that instant (the integrator evaluates it);
* ``int d^2 dt`` over a window is the integral of the square of ``d``'s
  series over each interval inside it (:func:`interval_integrals`), exact
  to round-off;
* the peak of ``|d|`` over the event window is the largest of ``|d|`` at
  the window's ends and at the located extrema of ``d`` inside it.

The caller normalises: ``pitch / (h / l) = d / h``.
"""

import numpy as np

from .jit import jit
from .locator import poly_value

# Layout of the accumulator.
T3F, X1, X2, T3R = 0, 1, 2, 3            # front third peak: time, heave, rear heave; rear third peak time
EV_SUM, EV_PEAK, RES_SUM = 4, 5, 6       # int d^2 over the event window, peak |d| there; residual int d^2
N_FRONT, N_REAR = 7, 8                   # peaks counted after each input
F_LAST, F_SIDE, R_LAST, R_SIDE = 9, 10, 11, 12   # current lobe: extreme (m), side (+1 above, -1 below, 0 none)
F_REF, R_REF = 13, 14                    # heave at each axle's input (NaN until reached)
T_END = 15                               # time reached (s): the run's end, or where every metric was final
ACC_SIZE = 16

# Layout of the parameters.
FRONT_INPUT, REAR_INPUT, EVENT_START, EVENT_STOP, RESIDUAL_LENGTH, ON, LEVEL, BAND = range(8)
N_PARAMS = 8

#: Observers of a metrics run.
OBS_FRONT, OBS_REAR, OBS_DIFFERENCE = 0, 1, 2
N_METRIC_OBSERVERS = 3

# Flags of what could not be evaluated (:func:`finish`).
NO_FRONT_THIRD_PEAK = 1
NO_REAR_THIRD_PEAK = 2
RESIDUAL_PAST_END = 4
EVENT_PAST_END = 8
REAR_INPUT_PAST_END = 16

# Columns of :func:`finish`'s output.
SYNC_HEIGHT, SYNC_TIME, RESIDUAL_RMS, EVENT_RMS, EVENT_PEAK, THIRD_PEAK = range(6)
N_FINISHED = 6


@jit(entry=True)
def set_params(params, front_input, rear_input, event_window, residual_window, level, band):
    """Fill ``params`` (shape (N_PARAMS,)) for a run whose road reaches the
    front at ``front_input`` and the rear at ``rear_input`` (s); the event
    window opens at the rear input (windows in s). ``level`` (m): the road's
    final height, about which the peaks are counted; ``band`` (m): the
    hysteresis of that count (:func:`count_peak`)."""
    params[FRONT_INPUT] = front_input
    params[REAR_INPUT] = rear_input
    params[EVENT_START] = rear_input
    params[EVENT_STOP] = rear_input + event_window
    params[RESIDUAL_LENGTH] = residual_window
    params[ON] = 1.0
    params[LEVEL] = level
    params[BAND] = band


@jit
def new_metric_acc():
    """A fresh accumulator (times and references NaN, sums and counts 0)."""
    acc = np.zeros(ACC_SIZE)
    reset_metric_acc(acc)
    return acc


@jit(entry=True)
def reset_metric_acc(acc):
    """Set ``acc`` to the fresh state of :func:`new_metric_acc`."""
    acc[:] = 0.0
    acc[T3F] = np.nan
    acc[X1] = np.nan
    acc[X2] = np.nan
    acc[T3R] = np.nan
    acc[F_REF] = np.nan
    acc[R_REF] = np.nan


@jit(always_inline=True)
def _start_side(ref, level, band):
    """The side of the level the heave starts on (0 within the band)."""
    side = 0.0
    if ref - level > band:
        side = 1.0
    elif ref - level < -band:
        side = -1.0
    return side


@jit(always_inline=True)
def references(acc, params, t, front, rear):
    """Record each axle's heave the first time the run reaches its input,
    and the side of the final level it starts on."""
    front_input = params[FRONT_INPUT]
    rear_input = params[REAR_INPUT]
    level = params[LEVEL]
    band = params[BAND]
    if acc[F_REF] != acc[F_REF] and t >= front_input:
        acc[F_REF] = front
        acc[F_SIDE] = _start_side(front, level, band)
    if acc[R_REF] != acc[R_REF] and t >= rear_input:
        acc[R_REF] = rear
        acc[R_SIDE] = _start_side(rear, level, band)
    acc.shape  # noqa: B018 -- acc lives to the exit on every path (see complete)


@jit(always_inline=True)
def _lobe(count, last, side, value, kind, level, band):
    """One extremum into the lobe count: ``(count, last, side, counted)``.

    ``counted`` is 1 when the extremum starts a new lobe (a new peak), 2
    when it is further out in the current lobe (the peak moves), 0 when it
    is not a peak (within the band, on the wrong side for its kind, or in
    the lobe the heave started in).
    """
    counted = 0
    lobe = 0.0
    if kind > 0 and value - level > band:
        lobe = 1.0   # a crest above the level
    elif kind < 0 and value - level < -band:
        lobe = -1.0  # a trough below it
    if lobe != 0.0:
        if lobe != side:
            counted = 1
            count += 1.0
            side = lobe
            last = value
        elif count > 0.0 and lobe * value > lobe * last:
            counted = 2
            last = value
    return count, last, side, counted


@jit(always_inline=True)
def count_peak(acc, params, observer, time, value, kind):
    """Count an extremum of the front (observer 0) or rear (1) heave.

    The paper's peaks are the overshoots of a step response about its final
    level, so a peak is the extreme of a *lobe* of the heave about the road's
    final height ``params[LEVEL]``: lobes alternate above and below it; the
    lobe the heave starts in (at its axle's input) is not a peak; within a
    lobe the peak is its crest (a maximum above the level) or trough (a
    minimum below), the furthest out. An extremum that does not cross the
    level -- a wheel-hop ripple on the body, an impact wiggle before the
    body reaches the level -- starts no lobe. ``params[BAND]`` (m, >= 0) is
    a hysteresis: an extremum counts only beyond it.

    Returns True when the front's third peak was set or moved (the caller
    then records the rear heave at ``time`` in ``acc[X2]``).
    """
    third = False
    level = params[LEVEL]
    band = params[BAND]
    front_input = params[FRONT_INPUT]
    rear_input = params[REAR_INPUT]
    front_ref = acc[F_REF]
    rear_ref = acc[R_REF]
    if observer == OBS_FRONT and time >= front_input and front_ref == front_ref:
        count, last, side, counted = _lobe(acc[N_FRONT], acc[F_LAST], acc[F_SIDE], value,
                                           kind, level, band)
        acc[N_FRONT] = count
        acc[F_LAST] = last
        acc[F_SIDE] = side
        if counted > 0 and count == 3.0:
            acc[T3F] = time
            acc[X1] = value
            acc[RES_SUM] = 0.0  # the residual window starts again here
            third = True
    elif observer == OBS_REAR and time >= rear_input and rear_ref == rear_ref:
        count, last, side, counted = _lobe(acc[N_REAR], acc[R_LAST], acc[R_SIDE], value,
                                           kind, level, band)
        acc[N_REAR] = count
        acc[R_LAST] = last
        acc[R_SIDE] = side
        if counted > 0 and count == 3.0:
            acc[T3R] = time
    acc.shape  # noqa: B018 -- acc lives to the exit on every path (see complete)
    return third


@jit(always_inline=True)
def complete(acc, params, t):
    """Whether every metric is final at ``t``: both third peaks (a fourth lobe
    begun at each axle), the event window and the residual window passed.
    A metrics run stops there: nothing after can change them."""
    # The small helpers here read their arrays first, on every path, and
    # decide on the scalars: numba can then prune the reference counting of
    # the array arguments (a read only on some branches keeps two atomic
    # updates per array and call, a fifth of a sweep's time before).
    n_front = acc[N_FRONT]
    n_rear = acc[N_REAR]
    residual_end = acc[T3F] + params[RESIDUAL_LENGTH]
    event_stop = params[EVENT_STOP]
    return n_front >= 4.0 and n_rear >= 4.0 and t >= event_stop and t >= residual_end


#: What a metrics run needs of an observer over an interval.
NEVER, LATER, NEEDED = 0, 1, 2


@jit(always_inline=True)
def observer_needed(acc, params, observer, t0, t1):
    """Whether a metrics run needs the extrema of ``observer`` over
    ``[t0, t1]`` (:data:`NEEDED`), will only later (:data:`LATER`) or never
    again (:data:`NEVER`): a heave from its axle's input until its third
    peak is final (the fourth lobe has begun), ``d`` inside the event window."""
    final = 4.0
    n_front = acc[N_FRONT]
    n_rear = acc[N_REAR]
    front_input = params[FRONT_INPUT]
    rear_input = params[REAR_INPUT]
    event_start = params[EVENT_START]
    event_stop = params[EVENT_STOP]
    need = NEEDED
    if observer == OBS_FRONT:
        if n_front >= final:
            need = NEVER
        elif t1 < front_input:
            need = LATER  # extrema before the input are no peaks
    elif observer == OBS_REAR:
        if n_rear >= final:
            need = NEVER
        elif t1 < rear_input:
            need = LATER
    elif t0 > event_stop:
        need = NEVER
    elif t1 < event_start:
        need = LATER
    return need


@jit(always_inline=True)
def interval_in_windows(acc, params, t0, t1):
    """Whether ``[t0, t1]`` touches the event window or the residual window."""
    t3f = acc[T3F]
    event_start = params[EVENT_START]
    event_stop = params[EVENT_STOP]
    residual_end = t3f + params[RESIDUAL_LENGTH]
    return (t1 >= event_start and t0 <= event_stop) or \
        (t3f == t3f and t1 > t3f and t0 < residual_end)


@jit(always_inline=True)
def event_extremum(acc, params, time, value):
    """An extremum of ``d`` at ``time``: the event peak if in its window."""
    peak = acc[EV_PEAK]
    event_start = params[EVENT_START]
    event_stop = params[EVENT_STOP]
    if event_start <= time <= event_stop:
        peak = max(peak, abs(value))
    acc[EV_PEAK] = peak


@jit(always_inline=True)
def whole_interval(acc, params, t0, t1):
    """Whether ``[t0, t1]`` lies strictly inside each window it touches (no
    window end, no window start, within it): then its ``int d^2`` counts
    whole, from the cached Gram matrix (:func:`add_whole`)."""
    ev0 = params[EVENT_START]
    ev1 = params[EVENT_STOP]
    t3f = acc[T3F]
    res1 = t3f + params[RESIDUAL_LENGTH]
    event_ok = t1 < ev0 or t0 > ev1 or (t0 > ev0 and t1 < ev1)
    residual_ok = t3f != t3f or t1 < t3f or t0 > res1 or (t0 > t3f and t1 < res1)
    return event_ok and residual_ok


@jit(always_inline=True)
def add_whole(acc, params, t0, t1, integral):
    """Add ``integral = int d^2`` over ``[t0, t1]`` (a whole interval, see
    :func:`whole_interval`) to the windows it lies in."""
    event_sum = acc[EV_SUM]
    residual_sum = acc[RES_SUM]
    t3f = acc[T3F]
    event_start = params[EVENT_START]
    event_stop = params[EVENT_STOP]
    residual_end = t3f + params[RESIDUAL_LENGTH]
    if t0 > event_start and t1 < event_stop:
        event_sum += integral
    if t3f == t3f and t0 > t3f and t1 < residual_end:
        residual_sum += integral
    acc[EV_SUM] = event_sum
    acc[RES_SUM] = residual_sum


@jit(always_inline=True)
def _square_integral(coef, order, top, square):
    """Coefficients of ``int_0^tau p(s)^2 ds / tau`` to power ``top`` into
    ``square`` (its ``k``-th entry multiplies ``tau^k``), ``p = sum coef[j]
    tau^j``: the convolution, each pair once (it is symmetric)."""
    for k in range(top + 1):
        lo = max(0, k - order)
        hi = (k - 1) // 2  # pairs i < k - i
        acc = 0.0
        for i in range(lo, hi + 1):
            acc += coef[i] * coef[k - i]
        acc *= 2.0
        if k % 2 == 0 and k // 2 <= order:
            acc += coef[k // 2] * coef[k // 2]
        square[k] = acc / (k + 1)


@jit
def interval_integrals(acc, params, t, h, coef, order, top, square):
    """Add the interval ``[t, t + h]`` of ``d(t + tau) = sum coef[j] tau^j``
    to the windows: ``int d^2`` over its parts inside the event window and
    the residual window (from the front's third peak, once set), and ``|d|``
    at the event window's ends where they fall inside it.

    The square is kept to power ``top``: its coefficients fall off as those
    of ``d`` at twice the rate, so the caller gives the series order of
    twice the interval's spectral length (at most ``2 order``). ``square``
    is scratch of at least ``top + 1`` entries.
    """
    t1 = t + h
    ev0 = params[EVENT_START]
    ev1 = params[EVENT_STOP]
    t3f = acc[T3F]
    res1 = t3f + params[RESIDUAL_LENGTH]
    in_event = t1 > ev0 and t < ev1
    in_residual = t3f == t3f and t1 > t3f and t < res1
    if in_event or in_residual:
        _square_integral(coef, order, top, square)
        # F(tau) = tau sum square[k] tau^k; the ends of both windows are
        # mostly the interval's own ends: F(0) = 0, and F(h) once.
        f_end = h * poly_value(square, top, h)
        if in_event:
            a = max(t, ev0) - t
            b = min(t1, ev1) - t
            fb = f_end if b == h else b * poly_value(square, top, b)
            fa = 0.0 if a == 0.0 else a * poly_value(square, top, a)
            acc[EV_SUM] += fb - fa
        if in_residual:
            a = max(t, t3f) - t
            b = min(t1, res1) - t
            fb = f_end if b == h else b * poly_value(square, top, b)
            fa = 0.0 if a == 0.0 else a * poly_value(square, top, a)
            acc[RES_SUM] += fb - fa
    # |d| at the event window's ends (an end on the boundary of two
    # intervals is seen by both: the same value).
    if t <= ev0 <= t1:
        acc[EV_PEAK] = max(acc[EV_PEAK], abs(poly_value(coef, order, ev0 - t)))
    if t <= ev1 <= t1:
        acc[EV_PEAK] = max(acc[EV_PEAK], abs(poly_value(coef, order, ev1 - t)))
    # The arrays live to the exit on every path (see complete).
    acc.shape  # noqa: B018
    coef.shape  # noqa: B018
    square.shape  # noqa: B018


@jit(entry=True)
def finish(acc, params, height, out):
    """The metrics of a finished run into ``out`` (columns ``SYNC_HEIGHT ..
    THIRD_PEAK``); returns the flags of what could not be evaluated.

    ``height`` (m) normalises: sync error ``|x1 - x2| / h``, pitch RMS and
    peak of ``d / h`` (the pitch over ``h / l``). Undefined metrics are NaN.
    """
    flags = 0
    t_end = acc[T_END]
    # A window counts as inside the run up to round-off of its end time.
    slack = 1e-12 * max(abs(t_end), 1.0)
    for c in range(N_FINISHED):
        out[c] = np.nan
    if acc[N_FRONT] >= 3.0:
        out[THIRD_PEAK] = acc[T3F]
        out[SYNC_HEIGHT] = abs(acc[X1] - acc[X2]) / height
        if acc[T3F] + params[RESIDUAL_LENGTH] <= t_end + slack:
            out[RESIDUAL_RMS] = np.sqrt(max(acc[RES_SUM], 0.0) / params[RESIDUAL_LENGTH]) / height
        else:
            flags |= RESIDUAL_PAST_END
    else:
        flags |= NO_FRONT_THIRD_PEAK
    if acc[N_REAR] >= 3.0:
        if acc[N_FRONT] >= 3.0:
            out[SYNC_TIME] = acc[T3F] - acc[T3R]
    else:
        flags |= NO_REAR_THIRD_PEAK
    if params[REAR_INPUT] > t_end + slack:
        flags |= REAR_INPUT_PAST_END
    if params[EVENT_STOP] <= t_end + slack:
        length = params[EVENT_STOP] - params[EVENT_START]
        out[EVENT_RMS] = np.sqrt(max(acc[EV_SUM], 0.0) / length) / height
        out[EVENT_PEAK] = acc[EV_PEAK] / height
    else:
        flags |= EVENT_PAST_END
    return flags
