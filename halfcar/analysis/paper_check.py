"""The paper's claims and the questions it leaves open, checked by simulation.

One function per claim or question (issue 15 part 5). Each returns a small
frozen dataclass of numbers, with the arrays its figure needs, and a
``summary()`` of the headline numbers as plain floats; nothing here reads or
writes files (:mod:`halfcar.io.report` formats them into the report).

The car is the reference sedan of the shipped scenarios (an assumption: the
paper's vehicle table did not survive): ``m = 1500 kg``, ``a1 = 1.144 m``,
``a2 = 1.456 m`` (``eps = 0.44``), ``DI = 1``, front corner 1.0 Hz, ideal
dampers of damping ratio 0.5 on both axles. The road is a 5 cm step unless
said otherwise. Every metric is the simulator's exact one
(:mod:`halfcar.analysis.flat_ride`, docs/metrics.md): the sync height error
``|x1 - x2| / h`` at the front's third peak, the sync time error ``t3f -
t3r``, the residual pitch RMS over the 2 s after the front's third peak and
the event pitch RMS over the 2 s after the rear input (pitch per ``h / l``).

The simulated optimum is found without the chart: the stiffness ratio (or
speed) at which the simulated sync time error changes sign, located to
round-off by grid refinement in batches of parallel runs (:func:`roots`);
a residual-pitch minimum, by batched grid refinement (:func:`minima`).

Every function is deterministic: the same numbers, bit for bit, on every call.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from halfcar.analysis import chart
from halfcar.analysis.comfort import comfort
from halfcar.analysis.drive import drive
from halfcar.analysis.sweep import METRICS, design, run_designs, sweep
from halfcar.model.damper import Damper
from halfcar.model.road import Bump, Step
from halfcar.model.suspension import Suspension, critical_damping
from halfcar.model.vehicle import Vehicle, corner_masses
from halfcar.model.wheel import Wheel
from halfcar.simulation.simulator import simulate
from halfcar.standards.iso8608 import random_profile

#: The reference sedan (assumed; docs/model.md §8).
MASS, A1, A2 = 1500.0, 1.144, 1.456
#: Front corner frequency (Hz) and both damping ratios.
F1, ZETA = 1.0, 0.5
#: The step (m) and each run's length (s).
STEP_HEIGHT = 0.05
DURATION = 6.0
#: The speeds (km/h) of the tables.
SPEEDS_KMH = (15.0, 20.0, 28.0, 40.0, 50.0, 60.0, 80.0, 100.0, 120.0)
#: The paper's passive example speed (km/h).
EXAMPLE_KMH = 28.0
#: Wheels of the 4-DOF car (as ``scenarios/random-road.toml``): front, rear.
WHEELS = (Wheel(40.0, 200000.0), Wheel(45.0, 200000.0))
#: The drive of ``scenarios/smart-drive.toml``: (height m, length m, km/h).
DRIVE_BUMPS_KMH = ((0.07, 0.9, 15.0), (0.05, 0.5, 28.0), (0.03, 0.4, 50.0),
                   (0.04, 1.5, 80.0), (0.02, 0.6, 110.0))
DRIVE_DESIGN_KMH = 50.0
#: Metric columns of the kernel (:data:`halfcar.analysis.sweep.METRICS`).
_COL = {name: i for i, name in enumerate(METRICS)}


# ---------------------------------------------------------------- the car

def reference_sedan(stiffness_ratio: float = 1.0, damper: str = "ideal",
                    dynamic_index: float = 1.0, wheels: bool = False) -> Vehicle:
    """The reference sedan with rear stiffness ``stiffness_ratio * k1``.

    Parameters
    ----------
    stiffness_ratio : float
        ``k2 / k1`` (-); the rear damper keeps damping ratio :data:`ZETA`.
    damper : {"ideal", "linear"}
        Both axles: no compression damping, or the same coefficient both ways
        (the same extension coefficient either way).
    dynamic_index : float
        ``r^2 / (a1 a2)`` (-).
    wheels : bool
        The 4-DOF car with :data:`WHEELS`.
    """
    if damper not in ("ideal", "linear"):
        raise ValueError(f"damper = {damper!r}: allowed 'ideal', 'linear'")
    ratio = 0.0 if damper == "ideal" else 1.0
    mf, mr = corner_masses(MASS, A1, A2)
    # As a scenario file builds it (frequency and damping ratio on the
    # corner masses; the rear by stiffness_ratio), so that the shipped
    # scenarios' cars are these to the bit.
    k1 = mf * (2.0 * math.pi * F1) ** 2
    k2 = k1 * float(stiffness_ratio)
    c1 = ZETA * critical_damping(k1, mf)
    c2 = ZETA * critical_damping(k2, mr)
    front = Suspension(k1, Damper(c1, ratio * c1), wheel=WHEELS[0] if wheels else None)
    rear = Suspension(k2, Damper(c2, ratio * c2), wheel=WHEELS[1] if wheels else None)
    return Vehicle(MASS, A1, A2, front, rear, dynamic_index=dynamic_index)


def with_linear_dampers(vehicle: Vehicle) -> Vehicle:
    """The car with linear dampers of the same extension coefficients."""
    f, r = vehicle.front, vehicle.rear
    return vehicle.replace(
        front=dataclasses.replace(f, damper=Damper.linear(f.damper.extension)),
        rear=dataclasses.replace(r, damper=Damper.linear(r.damper.extension)))


def chart_ratio(vehicle: Vehicle, speed) -> np.ndarray:
    """The chart's ``k`` for ``vehicle`` (its eps, front frequency and damping
    ratio) at ``speed`` (m/s; array)."""
    return chart.stiffness_ratio(vehicle.wheelbase / np.asarray(speed, dtype=float),
                                 vehicle.epsilon, vehicle.front_damping_ratio,
                                 vehicle.front_frequency)


def _kmh(speeds_kmh):
    return np.asarray(speeds_kmh, dtype=float) / 3.6


# ---------------------------------------------------------------- running

def metric_grid(cars, road, speeds, duration=DURATION):
    """The flat-ride metrics of each car at each of its speeds.

    Parameters
    ----------
    cars : sequence of Vehicle, length D
    road : Road
    speeds : array_like, shape (D, S)
        m/s.

    Returns
    -------
    dict of str to ndarray, shape (D, S)
        One entry per name of :data:`halfcar.analysis.sweep.METRICS`.
    """
    speeds = np.asarray(speeds, dtype=float).reshape(len(cars), -1)
    out, status, _ = run_designs(list(cars), road, speeds, duration)
    out = np.where((status == 0)[..., None], out, np.nan)
    return {name: out[..., i] for name, i in _COL.items()}


def roots(evaluate, lo, hi, points=16, max_rounds=24, tol=1e-9):
    """Sign changes of P functions, located to round-off in batches.

    Each round evaluates every unfinished problem at ``points`` interior
    points of its bracket in one call and keeps the sub-interval where the
    sign changes: the bracket shrinks ``points + 1`` times a round, so about
    13 rounds reach round-off.

    Parameters
    ----------
    evaluate : callable
        ``evaluate(index, x)``: ``index`` (shape (Q,)) the problems asked,
        ``x`` (shape (Q, n)) the points; returns the values, shape (Q, n)
        (NaN where undefined).
    lo, hi : array_like, shape (P,)
        Brackets whose ends have opposite signs (or a zero at an end).
    tol : float
        The largest ``|f|`` accepted at the root: a sign change that stays
        a jump as the bracket shrinks is a discontinuity, not a root.

    Returns
    -------
    ndarray, shape (P,)
        The evaluated point of smallest ``|f|`` in the final bracket (NaN
        where the bracket held no sign change, met a NaN, or closed on a
        jump).
    """
    lo = np.array(lo, dtype=float)
    hi = np.array(hi, dtype=float)
    everyone = np.arange(lo.size)
    ends = evaluate(everyone, np.stack([lo, hi], axis=1))
    f_lo, f_hi = ends[:, 0].copy(), ends[:, 1].copy()
    ok = np.isfinite(f_lo) & np.isfinite(f_hi) & (np.sign(f_lo) * np.sign(f_hi) <= 0)
    best_x = np.where(np.abs(f_lo) <= np.abs(f_hi), lo, hi)
    best_f = np.minimum(np.abs(f_lo), np.abs(f_hi))
    active = ok & (best_f > 0)
    frac = np.arange(1, points + 1) / (points + 1)
    for _ in range(max_rounds):
        active &= (hi - lo) > 4 * np.spacing(np.maximum(np.abs(lo), np.abs(hi)))
        if not active.any():
            break
        idx = np.flatnonzero(active)
        x = lo[idx, None] + (hi - lo)[idx, None] * frac
        f = evaluate(idx, x)
        for row, p in enumerate(idx):
            xs = np.concatenate([[lo[p]], x[row], [hi[p]]])
            fs = np.concatenate([[f_lo[p]], f[row], [f_hi[p]]])
            if not np.all(np.isfinite(fs)):
                ok[p] = active[p] = False
                continue
            j = int(np.argmin(np.abs(fs)))
            if abs(fs[j]) < best_f[p]:
                best_x[p], best_f[p] = xs[j], abs(fs[j])
            change = np.flatnonzero(np.sign(fs[:-1]) * np.sign(fs[1:]) <= 0)
            if fs[j] == 0.0 or change.size == 0:
                ok[p] = ok[p] and fs[j] == 0.0
                active[p] = False
                continue
            c = int(change[0])
            lo[p], hi[p], f_lo[p], f_hi[p] = xs[c], xs[c + 1], fs[c], fs[c + 1]
    return np.where(ok & (best_f <= tol), best_x, np.nan)


def minima(evaluate, lo, hi, points=16, rel_tol=1e-13, max_rounds=40):
    """Minima of P one-dimensional functions by batched grid refinement.

    Each round evaluates every unfinished problem at ``points`` interior
    points of its bracket in one call and keeps the two grid intervals
    around the smallest value (a unimodal function keeps its minimum
    inside), until the bracket is ``rel_tol`` of its centre wide.

    Parameters
    ----------
    evaluate : callable
        As for :func:`roots`.
    lo, hi : array_like, shape (P,)

    Returns
    -------
    x, f : ndarray, shape (P,)
        The evaluated point of smallest value and that value (NaN where a
        value was NaN).
    """
    lo = np.array(lo, dtype=float)
    hi = np.array(hi, dtype=float)
    best_x = np.full(lo.size, np.nan)
    best_f = np.full(lo.size, np.inf)
    ok = np.ones(lo.size, dtype=bool)
    frac = np.arange(1, points + 1) / (points + 1)
    for _ in range(max_rounds):
        active = ok & ((hi - lo) > rel_tol * np.abs(hi + lo) / 2)
        if not active.any():
            break
        idx = np.flatnonzero(active)
        x = lo[idx, None] + (hi - lo)[idx, None] * frac
        f = evaluate(idx, x)
        for row, p in enumerate(idx):
            if not np.all(np.isfinite(f[row])):
                ok[p] = False
                continue
            j = int(np.argmin(f[row]))
            if f[row, j] < best_f[p]:
                best_x[p], best_f[p] = x[row, j], f[row, j]
            step = (hi[p] - lo[p]) / (points + 1)
            lo[p], hi[p] = x[row, j] - step, x[row, j] + step
    return np.where(ok, best_x, np.nan), np.where(ok, best_f, np.nan)


def _ratio_problem(bases, speeds, road, metric, duration=DURATION):
    """``evaluate(index, ks)`` for :func:`roots` / :func:`minima`: ``metric``
    of ``design(bases[i], k)`` at ``speeds[i]``."""

    def evaluate(index, ks):
        cars = [design(bases[i], float(k)) for i, row in zip(index, ks) for k in row]
        grid = np.repeat(np.asarray(speeds, dtype=float)[index], ks.shape[1]).reshape(-1, 1)
        return metric_grid(cars, road, grid, duration)[metric].reshape(ks.shape)

    return evaluate


def meeting_ratios(bases, speeds, road=None, duration=DURATION):
    """The ``k`` at which the third peaks come together in time, simulated.

    For each car and speed, a root of the simulated sync time error over the
    rear stiffness ratio (the rear damper keeping its damping ratio, as
    :func:`halfcar.analysis.sweep.design`), bracketed by equal frequencies
    (``k = eps / (1 - eps)``: the rear a whole ``tau`` late) and a rear four
    times as fast as the front. No chart is used.

    Parameters
    ----------
    bases : Vehicle or sequence of Vehicle
        One car for every speed, or one per speed.
    speeds : array_like, shape (S,)
        m/s.

    Returns
    -------
    ratio : ndarray, shape (S,)
        NaN where no sign change was found.
    metrics : dict of str to ndarray, shape (S,)
        The metrics of each car at its ratio and speed.
    """
    road = Step(STEP_HEIGHT) if road is None else road
    speeds = np.atleast_1d(np.asarray(speeds, dtype=float))
    bases = [bases] * speeds.size if isinstance(bases, Vehicle) else list(bases)
    lo = np.array([b.epsilon / (1.0 - b.epsilon) for b in bases])
    ratio = roots(_ratio_problem(bases, speeds, road, "sync_time_error", duration), lo, 16 * lo)
    return ratio, metrics_at(bases, ratio, speeds, road, duration)


def metrics_at(bases, ratios, speeds, road=None, duration=DURATION):
    """Metrics of ``design(bases[i], ratios[i])`` at ``speeds[i]`` (a NaN
    ratio gives NaN metrics); ``bases`` one car or one per entry."""
    road = Step(STEP_HEIGHT) if road is None else road
    ratios = np.atleast_1d(np.asarray(ratios, dtype=float))
    speeds = np.broadcast_to(np.asarray(speeds, dtype=float), ratios.shape)
    bases = [bases] * ratios.size if isinstance(bases, Vehicle) else list(bases)
    good = np.isfinite(ratios)
    out = {name: np.full(ratios.shape, np.nan) for name in METRICS}
    if good.any():
        cars = [design(b, float(k)) for b, k, g in zip(bases, ratios, good) if g]
        got = metric_grid(cars, road, speeds[good].reshape(-1, 1), duration)
        for name in METRICS:
            out[name][good] = got[name][:, 0]
    return out


def _speed_problem(cars, road, metric, duration=DURATION):
    """``evaluate(index, v)``: ``metric`` of ``cars[i]`` at the speeds ``v``."""

    def evaluate(index, v):
        return metric_grid([cars[i] for i in index], road, v, duration)[metric]

    return evaluate


def linear_chart_ratio(tau, epsilon, zeta, f1):
    """The chart's analogue for linear dampers (-): the ``k`` at which the
    third peaks of two linear corners of equal damping ratio meet.

    The step response of a linear corner (with the damper's impulse) peaks
    where ``tan(wd t) = -2 zeta s / (s^2 - zeta^2)``, ``s = sqrt(1 -
    zeta^2)``: the third peak at ``T3 / w`` with ``T3 = (3 pi - phi) / s``,
    ``phi = atan2(2 zeta s, s^2 - zeta^2)``, and at a height that depends on
    ``zeta`` alone. So ``k = eps / (1 - eps) / (1 - tau w1 / T3)^2`` (NaN
    where ``tau >= T3 / w1``).
    """
    z = np.asarray(zeta, dtype=float)
    s = np.sqrt(1.0 - z * z)
    t3 = (3.0 * np.pi - np.arctan2(2.0 * z * s, s * s - z * z)) / s
    lag = 1.0 - np.asarray(tau, dtype=float) * 2.0 * np.pi * np.asarray(f1) / t3
    eps = np.asarray(epsilon, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(lag > 0.0, eps / (1.0 - eps) / lag ** 2, np.nan)[()]


def _summary(values):
    return {k: (float(v) if np.ndim(v) == 0 else [float(x) for x in np.ravel(v)])
            for k, v in values.items()}


_KEPT = ("sync_height_error", "sync_time_error", "residual_pitch_rms", "event_pitch_rms",
         "event_pitch_peak", "third_peak_time")


# ---------------------------------------------------------------- claim 1

@dataclass(frozen=True, eq=False)
class LinearDampers:
    """Claim 1: linear against ideal dampers, meeting at the third peak.

    Attributes
    ----------
    speeds : ndarray, shape (S,)
        m/s.
    chart_ratio : ndarray, shape (S,)
        The chart's ``k`` (made for the ideal damper).
    linear_formula_ratio : ndarray, shape (S,)
        :func:`linear_chart_ratio`.
    meeting : dict of str to dict of str to ndarray, shape (S,)
        ``meeting[damper]`` for ``"ideal"`` and ``"linear"``: ``"ratio"``,
        the simulated ``k`` at which the sync time error vanishes
        (:func:`meeting_ratios`), and the metrics there.
    at_chart : dict
        ``at_chart[damper]``: the metrics at the chart's ``k``.
    scan_speed : float
        m/s, of the scan over ``k``.
    scan_ratios : ndarray, shape (K,)
    scan : dict
        ``scan[damper][metric]``, shape (K,): sync errors over ``k``.
    """

    speeds: np.ndarray
    chart_ratio: np.ndarray
    linear_formula_ratio: np.ndarray
    meeting: dict
    at_chart: dict
    scan_speed: float
    scan_ratios: np.ndarray
    scan: dict

    def best_sync_error(self, damper):
        """The largest over the speeds of the sync errors (height ``|dx|/h``
        and time ``|dt|`` in s) at each speed's best ``k``."""
        m = self.meeting[damper]
        return float(np.max(np.maximum(m["sync_height_error"], np.abs(m["sync_time_error"]))))

    def summary(self):
        return _summary({
            "speeds_kmh": self.speeds * 3.6,
            "best_sync_error_ideal": self.best_sync_error("ideal"),
            "best_sync_error_linear": self.best_sync_error("linear"),
            "meeting_ratio_ideal": self.meeting["ideal"]["ratio"],
            "meeting_ratio_linear": self.meeting["linear"]["ratio"],
            "linear_at_chart_sync_time_error": self.at_chart["linear"]["sync_time_error"],
            "linear_at_chart_sync_height_error": self.at_chart["linear"]["sync_height_error"],
            "residual_at_meeting_ideal": self.meeting["ideal"]["residual_pitch_rms"],
            "residual_at_meeting_linear": self.meeting["linear"]["residual_pitch_rms"],
        })


def linear_dampers(speeds_kmh=(15.0, 28.0, 50.0, 80.0, 120.0), scan_speed_kmh=EXAMPLE_KMH,
                   scan_ratios=None) -> LinearDampers:
    """Claim 1 (paper §4): no linear suspension gives a flat ride.

    For linear and ideal dampers (the same extension coefficients, the rear's
    damping ratio kept equal to the front's): the ``k`` at which the
    simulated third peaks meet, found over ``k`` at each speed, and the sync
    errors there and at the chart's ``k``; and a scan of the sync errors
    over ``k`` at one speed.
    """
    speeds = _kmh(speeds_kmh)
    ideal = reference_sedan()
    cars = {"ideal": ideal, "linear": with_linear_dampers(ideal)}
    k_chart = chart_ratio(ideal, speeds)
    meeting, at_chart, scan = {}, {}, {}
    ratios = (np.linspace(0.8, 2.0, 241) if scan_ratios is None
              else np.asarray(scan_ratios, dtype=float))
    v_scan = float(scan_speed_kmh) / 3.6
    for name, car in cars.items():
        k, m = meeting_ratios(car, speeds)
        meeting[name] = {"ratio": k, **{key: m[key] for key in _KEPT}}
        m = metrics_at(car, k_chart, speeds)
        at_chart[name] = {"ratio": k_chart, **{key: m[key] for key in _KEPT}}
        g = sweep(car, Step(STEP_HEIGHT), [v_scan], ratios, duration=DURATION, progress=False)
        scan[name] = {key: g.metrics[key][0, :, 0] for key in
                      ("sync_height_error", "sync_time_error")}
    lin = linear_chart_ratio(ideal.wheelbase / speeds, ideal.epsilon,
                             ideal.front_damping_ratio, ideal.front_frequency)
    return LinearDampers(speeds, k_chart, lin, meeting, at_chart, v_scan, ratios, scan)


# ---------------------------------------------------------------- claim 2

@dataclass(frozen=True, eq=False)
class ChartFlatRide:
    """Claim 2: the chart's ``k`` with ideal dampers, ``zeta2 = zeta1``.

    Attributes
    ----------
    speeds, tau, chart_ratio, rear_frequency : ndarray, shape (S,)
        m/s, s, -, Hz.
    sync_height_error, sync_time_error : ndarray, shape (S,)
        Simulated at the chart's ``k``.
    third_peak_time, closed_form_time : ndarray, shape (S,)
        The front's third peak, simulated and ``C(zeta) / w1`` (s).
    third_peak_height, closed_form_height : ndarray, shape (S,)
        The front's third peak per ``h``, simulated and ``1 + V^2``.
    response : dict of str to ndarray
        At ``response_speed``: ``t``, ``front``, ``rear``, ``road_front``,
        ``road_rear`` (m, s), and ``peaks``, shape (2, 3, 2): the first three
        peaks (time, height) of front and rear.
    response_speed : float
        m/s.
    """

    speeds: np.ndarray
    tau: np.ndarray
    chart_ratio: np.ndarray
    rear_frequency: np.ndarray
    sync_height_error: np.ndarray
    sync_time_error: np.ndarray
    third_peak_time: np.ndarray
    closed_form_time: np.ndarray
    third_peak_height: np.ndarray
    closed_form_height: np.ndarray
    response: dict
    response_speed: float

    def summary(self):
        return _summary({
            "speeds_kmh": self.speeds * 3.6, "chart_ratio": self.chart_ratio,
            "max_sync_height_error": np.max(self.sync_height_error),
            "max_abs_sync_time_error": np.max(np.abs(self.sync_time_error)),
        })


def chart_flat_ride(speeds_kmh=SPEEDS_KMH, response_kmh=EXAMPLE_KMH) -> ChartFlatRide:
    """Claim 2 (paper §6): with the ideal damper and ``zeta2 = zeta1`` the
    chart's ``k`` makes front and rear meet at the third peak, at any speed."""
    speeds = _kmh(speeds_kmh)
    base = reference_sedan()
    road = Step(STEP_HEIGHT)
    tau = base.wheelbase / speeds
    k = chart_ratio(base, speeds)
    rows = {"sync_height_error": [], "sync_time_error": [], "third_peak_time": [],
            "height": []}
    v_resp = float(response_kmh) / 3.6
    for v, kk in zip(speeds, k):
        res = simulate(design(base, float(kk)), road, float(v), DURATION, 1e-3)
        m = res.metrics()
        rows["sync_height_error"].append(m.sync_height_error)
        rows["sync_time_error"].append(m.sync_time_error)
        rows["third_peak_time"].append(m.third_peak_time)
        rows["height"].append(res.peak("front", 3)[1] / STEP_HEIGHT)
    car = design(base, float(chart_ratio(base, v_resp)))
    res = simulate(car, road, v_resp, 5.0, 1e-3)
    peaks = np.array([[res.peak(axle, n)[:2] for n in (1, 2, 3)] for axle in ("front", "rear")])
    response = {"t": res.t, "front": res.front, "rear": res.rear,
                "road_front": res.road_front, "road_rear": res.road_rear, "peaks": peaks}
    zeta, f1 = base.front_damping_ratio, base.front_frequency
    closed_t = np.full(speeds.shape, chart.peak_times(zeta, f1)[2])
    closed_h = np.full(speeds.shape, chart.peak_heights(zeta)[2])
    return ChartFlatRide(speeds, tau, k, chart.rear_frequency(tau, zeta, f1),
                         np.array(rows["sync_height_error"]), np.array(rows["sync_time_error"]),
                         np.array(rows["third_peak_time"]), closed_t, np.array(rows["height"]),
                         closed_h, response, v_resp)


# ---------------------------------------------------------------- claim 3

@dataclass(frozen=True, eq=False)
class StiffnessAgainstTau:
    """Claim 3: ``k`` rises with ``tau``; the chart against the simulated optimum.

    Attributes
    ----------
    taus, speeds : ndarray, shape (T,)
        s, m/s.
    chart_ratio : ndarray, shape (T,)
    grid_ratio : ndarray, shape (T,)
        The sweep grid's estimate of the meeting ``k``: the sign change of
        the sync time error, interpolated linearly between grid points.
    simulated_ratio : ndarray, shape (T,)
        The meeting ``k`` refined to round-off (:func:`meeting_ratios`).
    sweep_ratios : ndarray, shape (K,)
    sweep_sync_time : ndarray, shape (K, T)
        Simulated sync time error over the grid (s).
    curve_taus : ndarray, shape (N,)
    epsilons : ndarray, shape (E,)
    curves : ndarray, shape (E, N)
        The chart's ``k(tau)`` for each ``eps`` (zeta and f1 of the sedan).
    sedan_curve : ndarray, shape (N,)
        The chart's ``k(tau)`` of the sedan (its eps).
    """

    taus: np.ndarray
    speeds: np.ndarray
    chart_ratio: np.ndarray
    grid_ratio: np.ndarray
    simulated_ratio: np.ndarray
    sweep_ratios: np.ndarray
    sweep_sync_time: np.ndarray
    curve_taus: np.ndarray
    epsilons: np.ndarray
    curves: np.ndarray
    sedan_curve: np.ndarray

    @property
    def chart_increasing(self):
        """Whether every chart curve rises strictly with ``tau``."""
        return bool(np.all(np.diff(self.curves, axis=1) > 0))

    @property
    def simulated_increasing(self):
        return bool(np.all(np.diff(self.simulated_ratio) > 0))

    def summary(self):
        rel = np.abs(self.simulated_ratio / self.chart_ratio - 1.0)
        grid = np.abs(self.grid_ratio / self.chart_ratio - 1.0)
        return _summary({"taus": self.taus, "chart_ratio": self.chart_ratio,
                         "simulated_ratio": self.simulated_ratio,
                         "max_relative_gap": np.max(rel), "max_grid_relative_gap": np.max(grid),
                         "chart_increasing": float(self.chart_increasing),
                         "simulated_increasing": float(self.simulated_increasing)})


def stiffness_against_tau(taus=None, sweep_ratios=None,
                          epsilons=(0.40, 0.44, 0.48, 0.52, 0.56, 0.60)) -> StiffnessAgainstTau:
    """Claim 3 (paper §6, Figures 4-5): the flat-ride ``k`` rises with ``tau``.

    A sweep over ``tau`` (speed ``l / tau``) x ``k`` of the ideal-damper
    sedan; at each ``tau`` the ``k`` where the simulated third peaks meet,
    from the grid and refined, against the chart.
    """
    taus = np.linspace(0.1, 0.875, 12) if taus is None else np.asarray(taus, dtype=float)
    ratios = (np.linspace(0.7, 4.0, 133) if sweep_ratios is None
              else np.asarray(sweep_ratios, dtype=float))
    base = reference_sedan()
    speeds = base.wheelbase / taus
    g = sweep(base, Step(STEP_HEIGHT), speeds, ratios, duration=DURATION, progress=False)
    dt = g.metrics["sync_time_error"][0]          # (K, T)
    grid = np.full(taus.shape, np.nan)
    for j in range(taus.size):
        f = dt[:, j]
        change = np.flatnonzero((f[:-1] < 0) & (f[1:] >= 0))
        if change.size:
            i = int(change[0])
            grid[j] = ratios[i] - f[i] * (ratios[i + 1] - ratios[i]) / (f[i + 1] - f[i])
    simulated, _ = meeting_ratios(base, speeds)
    curve_taus = np.linspace(0.1, 0.875, 156)
    eps = np.asarray(epsilons, dtype=float)
    curves = chart.stiffness_ratio(curve_taus[None, :], eps[:, None], base.front_damping_ratio,
                                   base.front_frequency)
    sedan = chart_ratio(base, base.wheelbase / curve_taus)
    return StiffnessAgainstTau(taus, speeds, chart_ratio(base, speeds), grid, simulated, ratios,
                               dt, curve_taus, eps, curves, sedan)


# ---------------------------------------------------------------- claim 4

@dataclass(frozen=True, eq=False)
class PassiveOneSpeed:
    """Claim 4: a passive car is flat at one speed only.

    Attributes
    ----------
    design_speeds, ratios : ndarray, shape (P,)
        Each passive car's design speed (m/s) and fixed ``k`` (the chart's there).
    chart_flat_speed : ndarray, shape (P,)
        :func:`halfcar.analysis.chart.flat_speed` of each ``k`` (m/s).
    simulated_flat_speed : ndarray, shape (P,)
        The speed where the simulated sync time error vanishes (m/s).
    residual_min_speed, residual_min : ndarray, shape (P,)
        The speed minimising the residual pitch RMS, and that minimum.
    residual_at_flat : ndarray, shape (P,)
        The residual pitch RMS at the flat speed.
    speeds : ndarray, shape (S,)
        m/s, the curves' axis.
    curves : dict of str to ndarray, shape (P, S)
        ``sync_height_error``, ``sync_time_error``, ``residual_pitch_rms``.
    """

    design_speeds: np.ndarray
    ratios: np.ndarray
    chart_flat_speed: np.ndarray
    simulated_flat_speed: np.ndarray
    residual_min_speed: np.ndarray
    residual_min: np.ndarray
    residual_at_flat: np.ndarray
    speeds: np.ndarray
    curves: dict

    def summary(self):
        return _summary({"design_speeds_kmh": self.design_speeds * 3.6, "ratios": self.ratios,
                         "simulated_flat_speed_kmh": self.simulated_flat_speed * 3.6,
                         "residual_min_speed_kmh": self.residual_min_speed * 3.6})


def passive_one_speed(design_speeds_kmh=(28.0, 50.0, 80.0),
                      speeds_kmh=None) -> PassiveOneSpeed:
    """Claim 4 (paper §7): each passive ``k`` is flat at one speed.

    Passive cars with the chart's ``k`` for one design speed each, run at
    every speed of a grid: their sync errors and residual pitch against
    speed; the simulated flat speed (the root of the sync time error over
    speed) and the speed of least residual pitch.
    """
    design_speeds = _kmh(design_speeds_kmh)
    speeds = _kmh(np.arange(8.0, 151.0, 1.0) if speeds_kmh is None else speeds_kmh)
    base = reference_sedan()
    road = Step(STEP_HEIGHT)
    ratios = chart_ratio(base, design_speeds)
    cars = [design(base, float(k)) for k in ratios]
    grid = metric_grid(cars, road, np.broadcast_to(speeds, (len(cars), speeds.size)))
    curves = {k: grid[k] for k in ("sync_height_error", "sync_time_error", "residual_pitch_rms")}
    v_lo = 1.05 * chart.min_speed(base.wheelbase, base.front_damping_ratio, base.front_frequency)
    flat = roots(_speed_problem(cars, road, "sync_time_error"),
                 np.full(len(cars), v_lo), np.full(len(cars), 100.0))
    # The residual-pitch minimum: around the grid's best speed.
    r = np.where(np.isfinite(curves["residual_pitch_rms"]), curves["residual_pitch_rms"], np.inf)
    j = np.argmin(r, axis=1)
    step = speeds[1] - speeds[0]
    v_min, r_min = minima(_speed_problem(cars, road, "residual_pitch_rms"),
                          speeds[j] - step, speeds[j] + step, rel_tol=1e-9)
    at_flat = np.array([metric_grid([c], road, [[v]])["residual_pitch_rms"][0, 0]
                        for c, v in zip(cars, flat)])
    return PassiveOneSpeed(design_speeds, ratios,
                           chart.flat_speed(ratios, base.wheelbase, base.epsilon,
                                            base.front_damping_ratio, base.front_frequency),
                           flat, v_min, r_min, at_flat, speeds, curves)


# ---------------------------------------------------------------- claim 5

@dataclass(frozen=True, eq=False)
class SmartDrive:
    """Claim 5: the smart suspension against passive cars over a drive.

    Attributes
    ----------
    bumps : ndarray, shape (B, 3)
        Height (m), length (m), speed (m/s) of each bump.
    design_speed : float
        m/s, of the passive chart car.
    cars : tuple of str
        :data:`halfcar.analysis.drive.CARS`.
    ratios : dict of str to ndarray, shape (B,)
    bump : dict of str to dict of str to ndarray, shape (B,)
        ``bump[car][metric]`` over the drive's bumps (``residual_pitch_rms``,
        ``event_pitch_rms``, ``sync_height_error``).
    step : dict
        The same cars over a 5 cm step at each bump's speed (the road the
        chart is made for).
    """

    bumps: np.ndarray
    design_speed: float
    cars: tuple
    ratios: dict
    bump: dict
    step: dict

    def mean(self, road, car, metric):
        return float(np.mean(getattr(self, road)[car][metric]))

    def summary(self):
        out = {}
        for road in ("bump", "step"):
            for car in self.cars:
                for m in ("residual_pitch_rms", "event_pitch_rms"):
                    out[f"{road}_{car}_{m}_mean"] = self.mean(road, car, m)
        return _summary(out)


def smart_drive(bumps_kmh=DRIVE_BUMPS_KMH, design_speed_kmh=DRIVE_DESIGN_KMH) -> SmartDrive:
    """Claim 5 (paper §6-7): the smart suspension (rear stiffness from the
    chart at each speed) beats passive cars over a drive.

    The drive of ``scenarios/smart-drive.toml`` (:func:`halfcar.analysis.drive.drive`),
    and the same three cars over a step at each bump's speed.
    """
    base = reference_sedan()
    bumps = [(float(h), float(length), float(v) / 3.6) for h, length, v in bumps_kmh]
    v_design = float(design_speed_kmh) / 3.6
    result = drive(base, bumps, v_design, duration=DURATION)
    cars = tuple(result.metrics)
    keys = ("residual_pitch_rms", "event_pitch_rms", "sync_height_error")
    on_bumps = {car: {k: np.array([getattr(m, k) for m in result.metrics[car]]) for k in keys}
                for car in cars}
    speeds = np.array([b[2] for b in bumps])
    on_steps = {}
    for car in cars:
        m = metrics_at(base, result.ratios[car], speeds)
        on_steps[car] = {k: m[k] for k in keys}
    return SmartDrive(np.array(bumps), v_design, cars,
                      {car: np.asarray(result.ratios[car]) for car in cars}, on_bumps, on_steps)


# ---------------------------------------------------------------- open (a)

@dataclass(frozen=True, eq=False)
class ResidualMinimum:
    """Open question (a): is the residual pitch least at the chart's ``k``?

    Attributes
    ----------
    speeds, chart_ratio : ndarray, shape (S,)
    best_ratio, residual_at_best : ndarray, shape (S,)
        The ``k`` minimising the residual pitch RMS, and that minimum.
    residual_at_chart : ndarray, shape (S,)
    relative_ratios : ndarray, shape (R,)
        ``k / k_chart``, the curves' axis.
    curves : ndarray, shape (S, R)
        Residual pitch RMS over ``k / k_chart``.
    """

    speeds: np.ndarray
    chart_ratio: np.ndarray
    best_ratio: np.ndarray
    residual_at_best: np.ndarray
    residual_at_chart: np.ndarray
    relative_ratios: np.ndarray
    curves: np.ndarray

    @property
    def gap(self):
        """``k* - k_chart``."""
        return self.best_ratio - self.chart_ratio

    def summary(self):
        return _summary({"speeds_kmh": self.speeds * 3.6, "chart_ratio": self.chart_ratio,
                         "best_ratio": self.best_ratio, "gap": self.gap,
                         "residual_at_chart": self.residual_at_chart,
                         "residual_at_best": self.residual_at_best})


def residual_minimum(speeds_kmh=(15.0, 28.0, 50.0, 80.0, 120.0)) -> ResidualMinimum:
    """Open question (a): the residual pitch RMS (2 s after the front's third
    peak) against ``k``; where its minimum lies against the chart's ``k``."""
    speeds = _kmh(speeds_kmh)
    base = reference_sedan()
    road = Step(STEP_HEIGHT)
    k_chart = chart_ratio(base, speeds)
    rel = np.linspace(0.5, 1.5, 101)
    ks = k_chart[:, None] * rel[None, :]
    evaluate = _ratio_problem([base] * speeds.size, speeds, road, "residual_pitch_rms")
    curves = evaluate(np.arange(speeds.size), ks)
    j = np.argmin(np.where(np.isfinite(curves), curves, np.inf), axis=1)
    step = k_chart * (rel[1] - rel[0])
    centre = ks[np.arange(speeds.size), j]
    best, r_best = minima(evaluate, centre - step, centre + step, rel_tol=1e-9)
    at_chart = metrics_at(base, k_chart, speeds)["residual_pitch_rms"]
    return ResidualMinimum(speeds, k_chart, best, r_best, at_chart, rel, curves)


# ---------------------------------------------------------------- open (b)

@dataclass(frozen=True, eq=False)
class DynamicIndexCheck:
    """Open question (b): the chart on a coupled car (``DI != 1``).

    Attributes
    ----------
    dynamic_indices : ndarray, shape (N,)
    speeds, chart_ratio : ndarray, shape (S,)
    at_chart : dict of str to ndarray, shape (N, S)
        Metrics at the chart's ``k``.
    time_ratio : ndarray, shape (N, S)
        The ``k`` where the simulated sync time error vanishes (the third
        peaks simultaneous; :func:`meeting_ratios`).
    at_time_ratio : dict of str to ndarray, shape (N, S)
        The metrics there: how far apart the simultaneous peaks are.
    curve_speeds : ndarray, shape (C,)
    curves : dict of str to ndarray, shape (N, C)
        Sync errors at the chart's ``k`` over speed.
    """

    dynamic_indices: np.ndarray
    speeds: np.ndarray
    chart_ratio: np.ndarray
    at_chart: dict
    time_ratio: np.ndarray
    at_time_ratio: dict
    curve_speeds: np.ndarray
    curves: dict

    def summary(self):
        return _summary({"dynamic_indices": self.dynamic_indices,
                         "speeds_kmh": self.speeds * 3.6,
                         "sync_height_error": self.at_chart["sync_height_error"],
                         "sync_time_error": self.at_chart["sync_time_error"]})


def _coupled_study(bases, speeds):
    """Metrics at the chart's ``k`` and at the ``k`` of simultaneous third
    peaks, for ``bases`` (N cars) x ``speeds`` (S): arrays (N, S)."""
    n, s = len(bases), speeds.size
    cars = [b for b in bases for _ in range(s)]
    v = np.tile(speeds, n)
    k_chart = np.concatenate([chart_ratio(b, speeds) for b in bases])
    at_chart = metrics_at(cars, k_chart, v)
    k_time, at_time = meeting_ratios(cars, v)
    shape = lambda d: {k: d[k].reshape(n, s) for k in _KEPT}
    return shape(at_chart), k_time.reshape(n, s), shape(at_time)


def dynamic_index(dynamic_indices=(0.8, 1.0, 1.2), speeds_kmh=(15.0, 28.0, 50.0, 80.0, 120.0),
                  curve_speeds_kmh=None) -> DynamicIndexCheck:
    """Open question (b): how the chart degrades when ``DI != 1``.

    The chart's ``k`` (which assumes ``DI = 1``) on cars of other dynamic
    index: the sync errors there, and the best the coupled car can do in
    time alone or in height alone.
    """
    speeds = _kmh(speeds_kmh)
    dis = np.asarray(dynamic_indices, dtype=float)
    bases = [reference_sedan(dynamic_index=float(d)) for d in dis]
    at_chart, k_time, at_time = _coupled_study(bases, speeds)
    curve_speeds = _kmh(np.arange(10.0, 121.0, 5.0) if curve_speeds_kmh is None
                        else curve_speeds_kmh)
    cars = [b for b in bases for _ in curve_speeds]
    m = metrics_at(cars, np.concatenate([chart_ratio(b, curve_speeds) for b in bases]),
                   np.tile(curve_speeds, len(bases)))
    curves = {k: m[k].reshape(len(bases), -1) for k in ("sync_height_error", "sync_time_error",
                                                       "residual_pitch_rms")}
    return DynamicIndexCheck(dis, speeds, chart_ratio(bases[0], speeds), at_chart, k_time,
                             at_time, curve_speeds, curves)


# ---------------------------------------------------------------- open (c)

@dataclass(frozen=True, eq=False)
class WheelsCheck:
    """Open question (c): the chart on the 4-DOF car (wheels and tyres).

    Attributes
    ----------
    speeds, chart_ratio : ndarray, shape (S,)
    two, four : dict of str to ndarray, shape (S,)
        Metrics of the 2-DOF and the 4-DOF car at the chart's ``k``.
    time_ratio : ndarray, shape (S,)
        The 4-DOF car's ``k`` of zero sync time error (:func:`meeting_ratios`).
    at_time_ratio : dict of str to ndarray, shape (S,)
        The 4-DOF car's metrics there.
    response : dict of str to ndarray
        At ``response_speed``, the chart's ``k``: ``t`` and the heave
        ``front2``, ``rear2`` (2-DOF), ``front4``, ``rear4`` (4-DOF), m.
    response_speed : float
    """

    speeds: np.ndarray
    chart_ratio: np.ndarray
    two: dict
    four: dict
    time_ratio: np.ndarray
    at_time_ratio: dict
    response: dict
    response_speed: float

    def summary(self):
        return _summary({"speeds_kmh": self.speeds * 3.6,
                         "four_sync_time_error": self.four["sync_time_error"],
                         "four_sync_height_error": self.four["sync_height_error"],
                         "four_residual": self.four["residual_pitch_rms"],
                         "two_residual": self.two["residual_pitch_rms"]})


def wheels(speeds_kmh=(15.0, 28.0, 50.0, 80.0, 120.0), response_kmh=EXAMPLE_KMH) -> WheelsCheck:
    """Open question (c): what wheels and tyres (:data:`WHEELS`, no tyre
    damping) change at the chart's ``k``."""
    speeds = _kmh(speeds_kmh)
    two_car = reference_sedan()
    four_car = reference_sedan(wheels=True)
    k = chart_ratio(two_car, speeds)
    two = metrics_at(two_car, k, speeds)
    at_chart, k_time, at_time = _coupled_study([four_car], speeds)
    v = float(response_kmh) / 3.6
    kr = float(chart_ratio(two_car, v))
    r2 = simulate(design(two_car, kr), Step(STEP_HEIGHT), v, 5.0, 1e-3)
    r4 = simulate(design(four_car, kr), Step(STEP_HEIGHT), v, 5.0, 1e-3)
    response = {"t": r2.t, "front2": r2.front, "rear2": r2.rear, "front4": r4.front,
                "rear4": r4.rear, "third_peak_time2": r2.metrics().third_peak_time,
                "third_peak_time4": r4.metrics().third_peak_time}
    first = lambda d: {name: d[name][0] for name in d}
    return WheelsCheck(speeds, k, {n: two[n] for n in _KEPT}, first(at_chart), k_time[0],
                       first(at_time), response, v)


# ---------------------------------------------------------------- open (d)

@dataclass(frozen=True, eq=False)
class ComfortCheck:
    """Open question (d): linear against ideal dampers on ISO 2631-1 comfort.

    Attributes
    ----------
    roads : tuple of str
        Labels of the road-and-car settings.
    speeds, ratios : ndarray, shape (R,)
        m/s and the rear ``k`` of each setting (the same for both dampers).
    comfort : dict of str to dict of str to ndarray, shape (R,)
        ``comfort[damper][figure]`` for ``"ideal"``, ``"linear"``:
        ``vertical_rms`` (Wk, m/s^2), ``vertical_vdv`` (m/s^1.75),
        ``pitch_rms`` (We, rad/s^2).
    bands : dict of str to list of str
        ISO 2631-1 Annex C reactions to ``vertical_rms``.
    seat_position : float
        m behind the front axle.
    """

    roads: tuple
    speeds: np.ndarray
    ratios: np.ndarray
    comfort: dict
    bands: dict
    seat_position: float

    def summary(self):
        return _summary({f"{d}_{f}": self.comfort[d][f] for d in ("ideal", "linear")
                         for f in ("vertical_rms", "vertical_vdv", "pitch_rms")})


#: The driver's seat of open question (d), m behind the front axle.
COMFORT_SEAT = 0.9


def _comfort_settings():
    """The settings of open question (d): (label, wheels, road, km/h, k,
    duration s). The random road is ``scenarios/random-road.toml``'s (its k
    the chart's at 80 km/h to four digits); the bump,
    ``scenarios/paper-comfort-bump.toml``'s."""
    k28 = float(chart_ratio(reference_sedan(), EXAMPLE_KMH / 3.6))
    bump = Bump(0.07, 0.9, at=1.0)
    return (("the 7 cm bump (2-DOF)", False, bump, EXAMPLE_KMH, k28, 6.0),
            ("the 7 cm bump (4-DOF)", True, bump, EXAMPLE_KMH, k28, 6.0),
            ("the ISO 8608 class C road (4-DOF)", True,
             random_profile("C", 300.0, 8608, spacing=0.05),
             80.0, 0.9098, 12.0))


def comfort_dampers() -> ComfortCheck:
    """Open question (d): ISO 2631-1 comfort (Wk-weighted vertical
    acceleration at the driver's seat, 0.9 m behind the front axle, and
    We-weighted pitch) with ideal and linear dampers of the same extension
    coefficients, over a bump and an ISO 8608 class C road."""
    labels, speeds, ratios = [], [], []
    out = {d: {f: [] for f in ("vertical_rms", "vertical_vdv", "pitch_rms")}
           for d in ("ideal", "linear")}
    bands = {"ideal": [], "linear": []}
    for label, has_wheels, road, kmh, k, duration in _comfort_settings():
        labels.append(label)
        speeds.append(kmh / 3.6)
        ratios.append(k)
        for d in ("ideal", "linear"):
            car = reference_sedan(k, damper=d, wheels=has_wheels)
            c = comfort(simulate(car, road, kmh / 3.6, duration, 1e-3), COMFORT_SEAT)
            for f in out[d]:
                out[d][f].append(getattr(c, f))
            bands[d].append(c.band)
    comfort_arrays = {d: {f: np.array(v) for f, v in out[d].items()} for d in out}
    return ComfortCheck(tuple(labels), np.array(speeds), np.array(ratios), comfort_arrays,
                        bands, COMFORT_SEAT)
