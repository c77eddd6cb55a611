"""The check of the analytic chart by simulation (docs/metrics.md §7, issue: the
tool's reason to exist).

For each speed (and each value of a sweep's third axis): the chart's ``k``;
the simulated sync error at that ``k`` (round-off when the chart is right);
the ``k`` of the sweep grid that minimises residual and event pitch, refined
by a parabola through its neighbours, and its distance from the chart; and
the residual and event pitch of the chart design against (a) Olley's 0.8
front/rear frequency ratio, (b) equal frequencies, (c) the chart design with
linear dampers.
"""

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from halfcar.analysis.chart import olley_stiffness_ratio
from halfcar.analysis.chart import stiffness_ratio as chart_ratio
from halfcar.model.damper import Damper
from halfcar.analysis.sweep import design, run_designs

#: Designs compared with the chart at each speed.
DESIGNS = ("chart", "olley", "equal", "chart_linear")


@dataclass(frozen=True, eq=False)
class ChartCheck:
    """The check's figures per third-axis value and speed (arrays (N3, S)).

    Attributes
    ----------
    speeds : ndarray, shape (S,)
    third_name : str or None
    third_values : ndarray, shape (N3,)
    chart_ratio : ndarray
        The analytic ``k`` (NaN where no flat ride exists).
    best_residual_ratio, best_event_ratio : ndarray
        The ``k`` minimising residual / event pitch on the sweep grid
        (parabola-refined; NaN at a grid edge or where undefined).
    designs : dict of str to dict of str to ndarray
        ``designs[name][metric]`` for ``name`` in :data:`DESIGNS`, metrics
        ``sync_height_error``, ``sync_time_error``, ``residual_pitch_rms``,
        ``event_pitch_rms``, ``event_pitch_peak``, and ``ratio`` (its k).
    """

    speeds: np.ndarray
    third_name: object
    third_values: np.ndarray
    chart_ratio: np.ndarray
    best_residual_ratio: np.ndarray
    best_event_ratio: np.ndarray
    designs: dict


def _parabola_min(x, y):
    """Minimum of a sampled curve: grid argmin refined by a parabola."""
    y = np.where(np.isfinite(y), y, np.inf)
    i = int(np.argmin(y))
    if not np.isfinite(y[i]) or i == 0 or i == len(y) - 1:
        return math.nan
    x0, x1, x2 = x[i - 1:i + 2]
    y0, y1, y2 = y[i - 1:i + 2]
    den = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
    b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
    return float(-b / (2 * a)) if a > 0 else float(x1)


def _linear(vehicle):
    """The same car with linear dampers of the same extension coefficient."""
    f, r = vehicle.front, vehicle.rear
    return vehicle.replace(front=dataclasses.replace(f, damper=Damper.linear(f.damper.extension)),
                           rear=dataclasses.replace(r, damper=Damper.linear(r.damper.extension)))


def check_chart(result: "SweepResult") -> "ChartCheck":
    """Check the chart against a :class:`~halfcar.sweep.SweepResult`."""
    base = result.vehicle
    speeds = result.speeds
    n3, ns = result.third_values.size, speeds.size
    chart_k = np.full((n3, ns), np.nan)
    best_res = np.full((n3, ns), np.nan)
    best_ev = np.full((n3, ns), np.nan)
    cars, car_speeds, where = [], [], []
    for a, value in enumerate(result.third_values):
        name = result.third_name
        ref = design(base, base.stiffness_ratio, name, value, result.keep_damping_ratio)
        eps, zeta, f1 = ref.epsilon, ref.front_damping_ratio, ref.front_frequency
        k_chart = chart_ratio(ref.wheelbase / speeds, eps, zeta, f1)
        chart_k[a] = k_chart
        ratios = {
            "chart": k_chart,
            "olley": np.full(ns, olley_stiffness_ratio(eps)),
            "equal": np.full(ns, eps / (1 - eps)),
            "chart_linear": k_chart,
        }
        for j in range(ns):
            best_res[a, j] = _parabola_min(result.stiffness_ratios,
                                           result.metrics["residual_pitch_rms"][a, :, j])
            best_ev[a, j] = _parabola_min(result.stiffness_ratios,
                                          result.metrics["event_pitch_rms"][a, :, j])
            for d in DESIGNS:
                k = ratios[d][j]
                if not math.isfinite(k):
                    continue
                car = design(base, k, name, value, result.keep_damping_ratio)
                cars.append(_linear(car) if d == "chart_linear" else car)
                car_speeds.append([speeds[j]])
                where.append((d, a, j, k))
    keys = ("sync_height_error", "sync_time_error", "residual_pitch_rms",
            "event_pitch_rms", "event_pitch_peak")
    designs = {d: {m: np.full((n3, ns), np.nan) for m in keys + ("ratio",)} for d in DESIGNS}
    if cars:
        out, _, _ = run_designs(cars, result.road, np.array(car_speeds), result.duration,
                                result.event_window, result.residual_window,
                                result.peak_band)
        for (d, a, j, k), row in zip(where, out[:, 0, :]):
            for i, m in enumerate(keys):
                designs[d][m][a, j] = row[i]
            designs[d]["ratio"][a, j] = k
    return ChartCheck(speeds, result.third_name, result.third_values, chart_k,
                      best_res, best_ev, designs)


def check_table(check, third_index=0):
    """The check as text, one row per speed."""
    lines = []
    if check.third_name:
        lines.append(f"{check.third_name} = {check.third_values[third_index]:g}")
    head = (f"{'km/h':>6} {'k chart':>8} {'sync |dx|/h':>11} {'sync dt s':>10} "
            f"{'k*resid':>8} {'dk':>7} {'k*event':>8} {'dk':>7} "
            f"{'resid chart':>11} {'olley':>8} {'equal':>8} {'linear':>8} "
            f"{'event chart':>11} {'olley':>8} {'equal':>8} {'linear':>8}")
    lines += [head, "-" * len(head)]
    f = lambda x, spec=".4f": "nan" if not math.isfinite(x) else format(x, spec)
    d = check.designs
    a = third_index
    for j, v in enumerate(check.speeds):
        k = check.chart_ratio[a, j]
        lines.append(
            f"{v * 3.6:6.1f} {f(k):>8} {f(d['chart']['sync_height_error'][a, j], '.1e'):>11} "
            f"{f(d['chart']['sync_time_error'][a, j], '.1e'):>10} "
            f"{f(check.best_residual_ratio[a, j]):>8} {f(check.best_residual_ratio[a, j] - k, '+.3f'):>7} "
            f"{f(check.best_event_ratio[a, j]):>8} {f(check.best_event_ratio[a, j] - k, '+.3f'):>7} "
            f"{f(d['chart']['residual_pitch_rms'][a, j], '.5f'):>11} "
            f"{f(d['olley']['residual_pitch_rms'][a, j], '.5f'):>8} "
            f"{f(d['equal']['residual_pitch_rms'][a, j], '.5f'):>8} "
            f"{f(d['chart_linear']['residual_pitch_rms'][a, j], '.5f'):>8} "
            f"{f(d['chart']['event_pitch_rms'][a, j], '.4f'):>11} "
            f"{f(d['olley']['event_pitch_rms'][a, j], '.4f'):>8} "
            f"{f(d['equal']['event_pitch_rms'][a, j], '.4f'):>8} "
            f"{f(d['chart_linear']['event_pitch_rms'][a, j], '.4f'):>8}")
    lines.append("pitch normalised by h/l; k*: the grid's minimiser (parabola-refined), "
                 "dk = k* - k chart; olley: f1/f2 = 0.8; equal: f1 = f2; linear: the chart "
                 "design with linear dampers")
    return "\n".join(lines)
