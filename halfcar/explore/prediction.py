"""What the analytic chart predicts for a design, beside what it does.

The chart (:mod:`halfcar.analysis.chart`, docs/metrics.md §5) is built on a
closed-form model: each corner decoupled (DI = 1), no wheels, an ideal
damper (damped in extension, undamped in compression), a step from rest.
The step response of such a corner, per unit step and about the final
level, runs in half-cycles between extrema of zero velocity: damped ones
(``y = y0 e^{-zeta w s} (cos wd s + zeta w / wd sin wd s)``, lasting
``pi / wd``, ending at ``-V y0``) and undamped ones (``y = y0 cos w s``,
lasting ``pi / w``, ending at ``-y0``), alternately, from ``y0 = -1``.

From these responses this module predicts the flat-ride metrics of a
design: the third-peak times and the sync errors in closed form, the
residual and event pitch RMS by quadrature of the closed forms (Simpson's
rule on :data:`QUADRATURE_INTERVALS` intervals per window, about 1e-8
relative), the event peak as the largest sample. With the chart's
assumptions met they are what the exact simulation gives (to the
quadrature's accuracy); where the design departs from them
(:attr:`Prediction.departures`) they are what the chart would have it give.
"""

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import simpson

from halfcar.analysis import chart

#: Simpson intervals over each metric window (even).
QUADRATURE_INTERVALS = 4000


def corner_step_response(t, zeta, frequency):
    """Heave per unit step (-) of a decoupled ideal-damper corner, a step at
    ``t = 0`` from rest: 0 before, ``1 + y(t)`` after (module docstring).

    Parameters
    ----------
    t : ndarray
        Times (s), any shape.
    zeta : float
        Extension damping ratio (-), 0 < zeta < 1.
    frequency : float
        Undamped corner frequency (Hz), > 0.
    """
    t = np.asarray(t, dtype=float)
    w = 2.0 * math.pi * frequency
    root = math.sqrt(1.0 - zeta * zeta)
    wd = w * root
    v = math.exp(-math.pi * zeta / root)
    out = np.where(t < 0.0, 0.0, np.nan)
    start, y0, damped = 0.0, -1.0, True
    end = float(np.max(t, initial=0.0))
    while start <= end:
        length = math.pi / wd if damped else math.pi / w
        s = t - start
        inside = (s >= 0.0) & (s < length)
        s = s[inside]
        if damped:
            y = y0 * np.exp(-zeta * w * s) * (np.cos(wd * s) + zeta / root * np.sin(wd * s))
        else:
            y = y0 * np.cos(w * s)
        out[inside] = 1.0 + y
        start, y0, damped = start + length, (-v * y0 if damped else -y0), not damped
    return out


@dataclass(frozen=True)
class Prediction:
    """The chart's figures for a design (NaN where it has none).

    Attributes
    ----------
    chart_ratio : float
        The chart's flat-ride ``k2/k1`` at the design's speed (-).
    flat_speed_kmh : float
        The speed at which the design's ``k2/k1`` is flat (km/h).
    min_speed_kmh : float
        Below it no flat ride exists (km/h).
    third_peak_time, rear_third_peak_time : float
        Front and rear third peaks (s, absolute).
    sync_height_error : float
        ``|x1 - x2| / h`` at the front's third peak (-).
    sync_time_error : float
        Front minus rear third-peak time (s).
    residual_pitch_rms, event_pitch_rms, event_pitch_peak : float
        Pitch / (h/l) over the metric windows (-).
    departures : tuple of str
        How the design departs from the chart's assumptions (empty: none).
    """

    chart_ratio: float
    flat_speed_kmh: float
    min_speed_kmh: float
    third_peak_time: float
    rear_third_peak_time: float
    sync_height_error: float
    sync_time_error: float
    residual_pitch_rms: float
    event_pitch_rms: float
    event_pitch_peak: float
    departures: tuple


def departures(design):
    """How ``design`` departs from the chart's assumptions (tuple of str)."""
    out = []
    if design.damper_kind != "ideal":
        out.append(f"{design.damper_kind} dampers (the chart's are ideal)")
    if design.dynamic_index != 1.0:
        out.append(f"DI = {design.dynamic_index:g} (the chart's car is decoupled, DI = 1)")
    if design.wheels:
        out.append("wheels and tyres (the chart's car has none)")
    if design.rear_damping_ratio != design.front_damping_ratio:
        out.append("zeta2 != zeta1 (the chart takes the front's for both)")
    if design.road_kind != "step":
        out.append(f"a {design.road_kind} (the chart's road is a step: no time "
                   "predictions)")
    return tuple(out)


def _rms(f, lo, hi):
    t = np.linspace(lo, hi, QUADRATURE_INTERVALS + 1)
    y = f(t)
    return math.sqrt(simpson(y * y, x=t) / (hi - lo)), float(np.max(np.abs(y)))


def predict(design, vehicle):
    """The chart's :class:`Prediction` for a checked design and its car.

    Parameters
    ----------
    design : Design
    vehicle : Vehicle
        ``design.check().vehicle``.
    """
    speed = design.speed_kmh / 3.6
    l, eps = vehicle.wheelbase, vehicle.epsilon
    z1, z2 = design.front_damping_ratio, design.rear_damping_ratio
    f1, f2 = vehicle.front_frequency, vehicle.rear_frequency
    k_chart = float(chart.stiffness_ratio(l / speed, eps, z1, f1))
    flat = float(chart.flat_speed(design.stiffness_ratio, l, eps, z1, f1)) * 3.6
    v_min = float(chart.min_speed(l, z1, f1)) * 3.6
    nan = math.nan
    gone = departures(design)
    if design.road_kind != "step":
        return Prediction(k_chart, flat, v_min, *(nan,) * 7, gone)
    t_front = design.road_at / speed
    t_rear = (design.road_at + l) / speed
    t3f = t_front + float(chart.peak_times(z1, f1)[2])
    t3r = t_rear + float(chart.peak_times(z2, f2)[2])

    def pitch(t):  # (x2 - x1) / h
        return (corner_step_response(t - t_rear, z2, f2)
                - corner_step_response(t - t_front, z1, f1))

    sync = abs(float(pitch(np.array([t3f]))[0]))
    residual, _ = _rms(pitch, t3f, t3f + design.residual_window)
    event, peak = _rms(pitch, t_rear, t_rear + design.event_window)
    return Prediction(k_chart, flat, v_min, t3f, t3r, sync, t3f - t3r, residual, event,
                      peak, gone)
