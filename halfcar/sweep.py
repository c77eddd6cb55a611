"""Sweeps over speed x stiffness ratio (x one more parameter), metrics only.

Every design runs in the parallel kernel :func:`halfcar.core.sweep.sweep_designs`
with in-kernel flat-ride metrics (DESIGN.md §5) and no trajectory: memory
grows with the grid, not with the duration.
"""

import dataclasses
import math
import sys
import time
from dataclasses import dataclass, field

import numba
import numpy as np

from . import _validate as check
from .assembly import assemble_half_car
from .core import sweep as kernel
from .damper import Damper
from .metrics import EVENT_WINDOW, RESIDUAL_WINDOW
from .road import Road, _segments
from .simulation import BRACKET_FRACTION, MAX_CLUSTER, MAX_SLOTS
from .vehicle import Vehicle

#: Names of the sweep metrics, in the kernel's column order.
METRICS = ("sync_height_error", "sync_time_error", "residual_pitch_rms",
           "event_pitch_rms", "event_pitch_peak", "third_peak_time", "switches")
#: Parameters a sweep's third axis can vary.
THIRD_AXES = ("dynamic_index", "zeta", "epsilon")


def _scale_damper(damper, factor):
    return Damper(damper.extension * factor, damper.compression * factor)


def with_damping_ratio(suspension, corner_mass, zeta):
    """The suspension with its damper rescaled to extension ratio ``zeta``
    (the compression/extension ratio kept)."""
    d = suspension.damper
    if d.kind == "multi-slope":
        raise ValueError("a multi-slope damper has no single damping ratio to keep; "
                         "sweep it with keep_damping_ratio=False")
    c = 2.0 * zeta * math.sqrt(suspension.stiffness * corner_mass)
    ratio = d.compression / d.extension if d.extension > 0 else (1.0 if d.is_linear else 0.0)
    return dataclasses.replace(suspension, damper=Damper(c, ratio * c))


def design(vehicle, ratio, third=None, value=None, keep_damping_ratio=True):
    """The car of one grid point: rear stiffness ``ratio * k1``.

    With ``keep_damping_ratio`` the rear damper keeps its damping ratio as
    the stiffness changes (the paper's zeta2 = zeta1). The third axis:
    ``dynamic_index``; ``zeta`` (both dampers set to that extension ratio);
    ``epsilon`` (a1 = eps l, wheelbase, front frequency, damping ratios and
    dynamic index kept).
    """
    v = vehicle
    if third == "epsilon":
        l = v.wheelbase
        f1, z1, z2 = v.front_frequency, v.front_damping_ratio, v.rear_damping_ratio
        v = v.replace(a1=value * l, a2=(1.0 - value) * l)
        front = dataclasses.replace(v.front, stiffness=v.front_mass * (2 * math.pi * f1) ** 2)
        front = with_damping_ratio(front, v.front_mass, z1)
        rear = with_damping_ratio(v.rear, v.rear_mass, z2)
        v = v.replace(front=front, rear=rear)
    elif third == "dynamic_index":
        v = v.replace(dynamic_index=value)
    elif third == "zeta":
        v = v.replace(front=with_damping_ratio(v.front, v.front_mass, value),
                      rear=with_damping_ratio(v.rear, v.rear_mass, value))
    zeta2 = v.rear_damping_ratio
    rear = dataclasses.replace(v.rear, stiffness=ratio * v.front.stiffness)
    if keep_damping_ratio:
        rear = with_damping_ratio(rear, v.rear_mass, zeta2)
    return v.replace(rear=rear)


def run_designs(vehicles, road, speeds, duration, dt, event_window=EVENT_WINDOW,
                residual_window=RESIDUAL_WINDOW, progress=False):
    """Metrics of each car at each of its speeds (the parallel kernel).

    Parameters
    ----------
    vehicles : sequence of Vehicle, length D
    road : Road
    speeds : ndarray, shape (D, S)
        m/s.
    duration, dt : float
        s.

    Returns
    -------
    metrics : ndarray, shape (D, S, 7)
        Columns as :data:`METRICS`; the sync height error is ``|x1 - x2| / h``.
    status : ndarray of int, shape (D, S)
    """
    speeds = np.ascontiguousarray(speeds, dtype=float)
    h = road.reference_height
    if h == 0.0:
        raise ValueError("road: reference height is 0 m; the metrics are normalised by it")
    asms = [assemble_half_car(v) for v in vehicles]
    out = np.empty(speeds.shape + (kernel.N_METRICS,))
    status = np.empty(speeds.shape, dtype=np.int64)
    # Designs share one kernel call only if their elements switch alike
    # (same branches and guards); the per-design tables are stacked.
    groups = {}
    for i, a in enumerate(asms):
        key = (a.n_branch.tobytes(), a.br_has_guard.tobytes(), a.br_guard_row.tobytes(),
               a.br_f0.tobytes(), a.elem_a.tobytes(), a.elem_b.tobytes())
        groups.setdefault(key, []).append(i)
    start = time.perf_counter()
    done = 0
    for members in groups.values():
        idx = np.array(members)
        sub_out = np.empty((idx.size,) + out.shape[1:])
        sub_status = np.empty((idx.size, speeds.shape[1]), dtype=np.int64)
        for lo, hi in _run_group([asms[i] for i in members], [vehicles[i] for i in members],
                                 road, speeds[idx], duration, dt, event_window,
                                 residual_window, sub_out, sub_status):
            done += hi - lo
            if progress:
                frac = done / len(asms)
                eta = (time.perf_counter() - start) * (1 / frac - 1)
                print(f"\rsweep [{'#' * int(30 * frac):<30}] {100 * frac:5.1f} %  "
                      f"{done * speeds.shape[1]} designs, {eta:5.0f} s left", end="",
                      file=sys.stderr, flush=True)
        out[idx] = sub_out
        status[idx] = sub_status
    if progress:
        print(file=sys.stderr)
    out[..., 0] /= h
    return out, status


def _run_group(asms, vehicles, road, speeds, duration, dt, event_window,
               residual_window, out, status):
    """Run designs of one element structure in chunks; yields each chunk's range."""
    a0 = asms[0]
    h = road.reference_height
    stack = lambda name: np.ascontiguousarray(np.stack([getattr(a, name) for a in asms]))
    metric_row = np.zeros((len(asms), 2 * a0.n_coordinates + 2))
    metric_row[:, 0] = -1.0 / h
    metric_row[:, 1] = 1.0 / h
    keys, left, right, slope, _ = _segments(*road.points())
    wheelbase = np.array([v.wheelbase for v in vehicles])
    tables = {name: stack(name) for name in ("minv", "br_k", "br_c", "br_imp", "offset")}
    chunk = 64
    for lo in range(0, len(asms), chunk):
        hi = min(lo + chunk, len(asms))
        # Designs differ in cost (a stiffer rear switches more often): the
        # threads take them one at a time, not in two fixed halves.
        previous = numba.set_parallel_chunksize(1)
        try:
            kernel.sweep_designs(
                tables["minv"][lo:hi], a0.elem_a, a0.elem_b, a0.n_branch,
                tables["br_k"][lo:hi], tables["br_c"][lo:hi], a0.br_f0,
                tables["br_imp"][lo:hi], a0.br_has_guard, a0.br_guard_row, a0.obs_row,
                a0.obs_value_row, tables["offset"][lo:hi], a0.nominal_branch,
                metric_row[lo:hi], wheelbase[lo:hi], np.ascontiguousarray(speeds[lo:hi]),
                keys, left, right, slope, road.start, duration, dt, BRACKET_FRACTION,
                MAX_CLUSTER, event_window, residual_window, MAX_SLOTS, out[lo:hi],
                status[lo:hi])
        finally:
            numba.set_parallel_chunksize(previous)
        yield lo, hi


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Metric grids of a sweep and their axes.

    Attributes
    ----------
    speeds : ndarray, shape (S,)
        m/s.
    stiffness_ratios : ndarray, shape (K,)
        ``k2 / k1`` (-).
    third_name : str or None
    third_values : ndarray, shape (N3,)
        (one NaN entry when there is no third axis).
    metrics : dict of str to ndarray, shape (N3, K, S)
        See :data:`METRICS`.
    status : ndarray of int, shape (N3, K, S)
    vehicle : Vehicle
        The base car.
    road : Road
    duration, dt, event_window, residual_window : float
    seconds : float
        Wall time of the sweep (s).
    """

    speeds: np.ndarray
    stiffness_ratios: np.ndarray
    third_name: object
    third_values: np.ndarray
    metrics: dict
    status: np.ndarray
    vehicle: Vehicle
    road: Road
    duration: float
    dt: float
    event_window: float
    residual_window: float
    keep_damping_ratio: bool = True
    seconds: float = field(default=math.nan)

    @property
    def designs(self):
        return int(self.status.size)


def sweep(vehicle, road, speeds, stiffness_ratios, third=None, duration=5.0, dt=1e-3,
          event_window=EVENT_WINDOW, residual_window=RESIDUAL_WINDOW,
          keep_damping_ratio=True, progress=None):
    """Run every design of speed x stiffness ratio (x a third parameter).

    Parameters
    ----------
    vehicle : Vehicle
        The base car; its rear stiffness is replaced by ``k * k1``.
    road : Road
    speeds : array_like, shape (S,)
        Forward speeds (m/s), > 0.
    stiffness_ratios : array_like, shape (K,)
        ``k = k2 / k1`` (-), > 0.
    third : (str, array_like) or None
        A third axis: ``("dynamic_index" | "zeta" | "epsilon", values)``.
    duration, dt : float
        Each run's length and output step (s).
    event_window, residual_window : float
        Metric windows (s), DESIGN.md §5.
    keep_damping_ratio : bool
        Rescale the rear damper with the stiffness to keep its damping ratio.
    progress : bool or None
        Show a progress bar on stderr (default: for more than 20 000 designs).

    Returns
    -------
    SweepResult
    """
    check.instance("vehicle", vehicle, Vehicle)
    check.instance("road", road, Road)
    speeds = check.real_array("speeds", speeds, "m/s")
    ratios = check.real_array("stiffness_ratios", stiffness_ratios, "")
    for name, arr, unit in (("speeds", speeds, "m/s"), ("stiffness_ratios", ratios, "")):
        if arr.size == 0 or np.any(arr <= 0.0):
            raise ValueError(f"{name}: must be a non-empty array of numbers > 0 ({unit or '-'})")
    duration = check.real("duration", duration, "s", gt=0.0)
    dt = check.real("dt", dt, "s", gt=0.0)
    if dt > duration:
        raise ValueError(f"dt = {dt!r} s: must be <= duration ({duration!r} s)")
    name, values = None, np.array([math.nan])
    if third is not None:
        name, values = third
        if name not in THIRD_AXES:
            raise ValueError(f"third axis = {name!r}: allowed {', '.join(THIRD_AXES)}")
        values = check.real_array(f"third axis {name}", values, "")
        if values.size == 0:
            raise ValueError(f"third axis {name}: needs at least one value")
    cars = [design(vehicle, k, name, value, keep_damping_ratio)
            for value in values for k in ratios]
    grid = np.broadcast_to(speeds, (len(cars), speeds.size))
    if progress is None:
        progress = len(cars) * speeds.size > 20000
    t0 = time.perf_counter()
    out, status = run_designs(cars, road, grid, duration, dt, event_window,
                              residual_window, progress)
    seconds = time.perf_counter() - t0
    shape = (values.size, ratios.size, speeds.size)
    metrics = {m: out[..., i].reshape(shape) for i, m in enumerate(METRICS)}
    return SweepResult(speeds, ratios, name, values, metrics, status.reshape(shape),
                       vehicle, road, duration, dt, event_window, residual_window,
                       keep_damping_ratio, seconds)
