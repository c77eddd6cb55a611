"""What the explorer's views show, computed from a design.

:func:`compute` checks a design (:meth:`Design.check`), runs it exactly
(:func:`halfcar.simulate`; the car's compiled :class:`~halfcar.Simulator`
is kept, so a change costs the kernel), takes its flat-ride metrics
(:func:`halfcar.analysis.flat_ride.flat_ride_metrics`), the chart's
prediction (:mod:`halfcar.explore.prediction`), the design chart ``k(tau)``
for the car's epsilon, zeta1 and f1 with the design's point and its flat
speed, and the residual pitch against speed of the same car (a sweep over
the speed control's range, :func:`halfcar.analysis.sweep.sweep`, the
design's own speed among its points). It is plain numpy: no Bokeh.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from halfcar.analysis import chart
from halfcar.analysis.flat_ride import flat_ride_metrics
from halfcar.analysis.sweep import sweep
from halfcar.explore.limits import BY_FIELD, CURVE_SPEEDS
from halfcar.explore.prediction import predict
from halfcar.simulation.simulator import simulate

#: Points of the chart's curve k(tau).
CHART_POINTS = 400
#: The chart's curve is drawn up to this k2/k1 (it rises without bound).
CHART_K_MAX = 6.0


@dataclass(frozen=True)
class Frame:
    """Everything the views show for one design.

    Attributes
    ----------
    design : Design
    model : halfcar.explore.state.Model
    result : SimulationResult
    metrics : FlatRideMetrics
    prediction : halfcar.explore.prediction.Prediction
    series : dict of str to ndarray
        ``t`` (s), ``front``, ``rear``, ``road_front``, ``road_rear`` (m),
        ``pitch`` (pitch / (h/l), -), all shape (T,).
    peaks : dict of str to tuple
        ``"front"``, ``"rear"``: the third peak ``(time s, heave m)`` (NaN
        if none); ``"rear_at_front"``: the rear heave at the front's third
        peak (interpolated on the output grid, for the marker).
    chart : dict
        ``tau`` (s) and ``k`` (-) of the chart's curve; ``point`` (tau, k)
        of the design; ``flat`` (tau, k) where its k is flat (NaN if never).
    curve : dict
        ``speed_kmh`` (km/h) and ``residual`` (-) of the residual pitch
        RMS against speed; ``note``: why it is empty, if it is.
    seconds : dict of str to float
        Wall time of each stage (s): ``run`` (simulate and metrics),
        ``curve`` (the sweep), ``chart`` (curve and prediction).
    """

    design: object
    model: object
    result: object
    metrics: object
    prediction: object
    series: dict
    peaks: dict
    chart: dict
    curve: dict
    seconds: dict = field(default_factory=dict)


def _third_peak(result, axle, time_):
    """``(time, heave)`` of the located extremum at ``time_`` (s) of ``axle``."""
    if not math.isfinite(time_):
        return (math.nan, math.nan)
    ex = result.extrema[axle]
    if len(ex) == 0:
        return (math.nan, math.nan)
    i = int(np.argmin(np.abs(ex.time - time_)))
    return (float(ex.time[i]), float(ex.value[i]))


def _series(design, result):
    h = result.road.reference_height
    return {"t": result.t, "front": result.front, "rear": result.rear,
            "road_front": result.road_front, "road_rear": result.road_rear,
            "pitch": (result.rear - result.front) / h}


def chart_view(design, vehicle):
    """The chart's curve ``k(tau)`` for the car's epsilon, zeta1 and f1, the
    design's point and the point of its flat speed (see :class:`Frame`)."""
    z1, f1 = design.front_damping_ratio, vehicle.front_frequency
    tau_max = float(chart.third_peak_constant(z1)) / (2.0 * math.pi * f1)
    tau = np.linspace(0.0, tau_max, CHART_POINTS, endpoint=False)
    k = np.asarray(chart.stiffness_ratio(tau, vehicle.epsilon, z1, f1), dtype=float)
    k = np.where(k <= CHART_K_MAX, k, np.nan)
    l = vehicle.wheelbase
    flat = float(chart.flat_speed(design.stiffness_ratio, l, vehicle.epsilon, z1, f1))
    return {"tau": tau, "k": k, "point": (l / (design.speed_kmh / 3.6), design.stiffness_ratio),
            "flat": (l / flat if math.isfinite(flat) else math.nan,
                     design.stiffness_ratio if math.isfinite(flat) else math.nan)}


def curve_speeds(design):
    """The speeds of the residual-pitch curve (km/h): :data:`CURVE_SPEEDS`
    across the speed control's range, and the design's own."""
    control = BY_FIELD["speed_kmh"]
    grid = np.linspace(control.low, control.high, CURVE_SPEEDS)
    return np.unique(np.append(grid, design.speed_kmh))


def speed_curve(design, model):
    """The residual pitch RMS against speed of the design's car (see
    :class:`Frame`). The sweep keeps the rear spring and damper as they are
    (the rear stiffness ``(k2/k1) k1`` is the design's, bit for bit), so its
    point at the design's speed is the design's residual pitch (both in
    the integrator: a closed-form sweep would agree to round-off only)."""
    speeds = curve_speeds(design)
    try:
        result = sweep(model.vehicle, model.road, speeds / 3.6, [design.stiffness_ratio],
                       duration=design.duration, event_window=design.event_window,
                       residual_window=design.residual_window, peak_band=design.peak_band,
                       keep_damping_ratio=False, progress=False, method="integrator")
    except ValueError as err:  # the road at the range's ends (a schedule check)
        return {"speed_kmh": np.array([]), "residual": np.array([]), "note": str(err)}
    return {"speed_kmh": speeds, "residual": result.metrics["residual_pitch_rms"][0, 0],
            "note": ""}


def compute(design):
    """Check and run a design; everything its views show (:class:`Frame`).

    Raises
    ------
    DesignError
        A bad value (nothing is run).
    """
    t0 = time.perf_counter()
    model = design.check()
    result = simulate(model.vehicle, model.road, model.speed, design.duration, design.dt)
    metrics = flat_ride_metrics(result, design.residual_window, design.event_window,
                                design.peak_band)
    series = _series(design, result)
    t3f = metrics.third_peak_time
    rear_at = (float(np.interp(t3f, result.t, result.rear)) if math.isfinite(t3f)
               else math.nan)
    peaks = {"front": _third_peak(result, "front", t3f),
             "rear": _third_peak(result, "rear", metrics.rear_third_peak_time),
             "rear_at_front": (t3f, rear_at)}
    t1 = time.perf_counter()
    curve = speed_curve(design, model)
    t2 = time.perf_counter()
    view = chart_view(design, model.vehicle)
    prediction = predict(design, model.vehicle)
    t3 = time.perf_counter()
    return Frame(design, model, result, metrics, prediction, series, peaks, view, curve,
                 {"run": t1 - t0, "curve": t2 - t1, "chart": t3 - t2})


def warm(design):
    """Compile (or load from numba's cache) every kernel the explorer runs,
    by computing ``design`` once; returns the seconds it took."""
    t0 = time.perf_counter()
    compute(design)
    return time.perf_counter() - t0
