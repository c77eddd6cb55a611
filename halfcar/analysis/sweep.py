"""Sweeps over speed x stiffness ratio (x one more parameter), metrics only.

Every design runs in the kernel :func:`halfcar.core.sweep.sweep_designs`, blocks
of designs on parallel threads (one per numba thread), with in-kernel flat-ride
metrics (docs/metrics.md §3) and no trajectory: memory
grows with the grid, not with the duration. An uncoupled car on a road step
(the design chart's case) runs in closed form instead
(:mod:`halfcar.analysis.uncoupled`), unless ``method="integrator"``.
"""

import dataclasses
import math
import sys
import time
from dataclasses import dataclass, field

import numpy as np

from halfcar.base import validate
from halfcar.base.display import is_terminal
from halfcar.simulation.assembly import assemble, metric_observers
from halfcar.core import metrics as core_metrics
from halfcar.core import sweep as kernel
from halfcar.model.damper import Damper
from halfcar.model.suspension import critical_damping
from halfcar.analysis.blocks import block_ranges, run_blocks, thread_count
from halfcar.analysis.uncoupled import METHODS, closed_form_reason, run_closed_form
from halfcar.analysis.flat_ride import EVENT_WINDOW, PEAK_BAND, RESIDUAL_WINDOW
from halfcar.model.road import Road, profile_breakpoints, schedule
from halfcar.simulation.kernel_settings import BRACKET_FRACTION, MAX_CLUSTER, MAX_SLOTS
from halfcar.model.vehicle import Vehicle

#: Names of the sweep metrics, in the kernel's column order.
METRICS = ("sync_height_error", "sync_time_error", "residual_pitch_rms",
           "event_pitch_rms", "event_pitch_peak", "third_peak_time")
#: Parameters a sweep's third axis can vary.
THIRD_AXES = ("dynamic_index", "zeta", "epsilon")


def with_damping_ratio(suspension, corner_mass, zeta):
    """The suspension with its damper rescaled to extension ratio ``zeta``
    (the compression/extension ratio kept)."""
    d = suspension.damper
    if d.kind == "multi-slope":
        raise ValueError("a multi-slope damper has no single damping ratio to keep; "
                         "sweep it with keep_damping_ratio=False")
    c = zeta * critical_damping(suspension.stiffness, corner_mass)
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


def run_designs(vehicles, road, speeds, duration, event_window=EVENT_WINDOW,
                residual_window=RESIDUAL_WINDOW, peak_band=PEAK_BAND, progress=False,
                method="auto"):
    """Metrics of each car at each of its speeds: in closed form where a
    design allows (:mod:`halfcar.analysis.uncoupled`), else in the sweep
    kernel; blocks of designs on parallel threads.

    Parameters
    ----------
    vehicles : sequence of Vehicle, length D
    road : Road
    speeds : ndarray, shape (D, S)
        m/s.
    duration : float
        s. No output step: the metrics come from the exact solution.
    event_window, residual_window : float
        s.
    peak_band : float, optional
        Hysteresis of the peak count as a fraction of ``h`` (:mod:`halfcar.metrics`).
    progress : bool or callable
        True: a bar on stderr; a callable: ``progress(done, total, "sweep")``
        (designs x speeds).
    method : {"auto", "integrator", "closed-form"}
        "auto": each design in closed form if it qualifies
        (:func:`~halfcar.analysis.uncoupled.closed_form_reason`), else in the
        integrator; "integrator": all in the integrator; "closed-form": all
        in closed form (ValueError naming a design that does not qualify).

    Returns
    -------
    metrics : ndarray, shape (D, S, 6)
        Columns as :data:`METRICS`; the sync height error is ``|x1 - x2| / h``.
    status : ndarray of int, shape (D, S)
    flags : ndarray of int, shape (D, S)
        What could not be evaluated (:mod:`halfcar.core.metrics` flags).
    """
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: allowed {', '.join(map(repr, METHODS))}")
    speeds = np.ascontiguousarray(speeds, dtype=float)
    h = road.reference_height
    if h == 0.0:
        raise ValueError("road: reference height is 0 m; the metrics are normalised by it")
    closed = []
    if method != "integrator":
        for i, v in enumerate(vehicles):
            reason = closed_form_reason(v, road)
            if reason is None:
                closed.append(i)
            elif method == "closed-form":
                raise ValueError(f"method = 'closed-form': design {i} cannot run in closed "
                                 f"form: {reason}")
    general = sorted(set(range(len(vehicles))) - set(closed))
    out = np.empty(speeds.shape + (kernel.N_METRICS,))
    status = np.empty(speeds.shape, dtype=np.int64)
    flags = np.empty(speeds.shape, dtype=np.int64)
    total = len(vehicles) * speeds.shape[1]
    report = _progress_reporter(progress, total)
    if closed:
        idx = np.array(closed)
        sub = (np.empty((idx.size,) + out.shape[1:]),
               np.empty((idx.size, speeds.shape[1]), dtype=np.int64),
               np.empty((idx.size, speeds.shape[1]), dtype=np.int64))
        run_closed_form([vehicles[i] for i in closed], road, speeds[idx], duration,
                        event_window, residual_window, peak_band * h, *sub,
                        progress=None if report is None else
                        lambda done: report(done * speeds.shape[1]))
        out[idx], status[idx], flags[idx] = sub
    if general:
        idx = np.array(general)
        asms = [assemble(vehicles[i]) for i in general]
        offset = len(closed) * speeds.shape[1]
        o, _, st, fl = run_assembled(
            asms, [metric_observers(a) for a in asms],
            np.array([vehicles[i].wheelbase for i in general]), road, speeds[idx], duration,
            event_window, residual_window, peak_band * h,
            False if report is None else lambda done, _total, _label: report(offset + done))
        out[idx], status[idx], flags[idx] = o, st, fl
    if progress is True:
        print(file=sys.stderr)
    return out, status, flags


def _progress_reporter(progress, total):
    """``report(done)`` for :func:`run_designs`'s ``progress``, or None."""
    if callable(progress):
        return lambda done: progress(done, total, "sweep")
    if not progress:
        return None
    start = time.perf_counter()

    def bar(done):
        frac = done / total
        eta = (time.perf_counter() - start) * (1 / frac - 1)
        print(f"\rsweep [{'#' * int(30 * frac):<30}] {100 * frac:5.1f} %  "
              f"{done} designs, {eta:5.0f} s left", end="", file=sys.stderr, flush=True)

    return bar


def run_assembled(asms, observers, wheelbase, road, speeds, duration, event_window,
                  residual_window, band, progress=False, ride_params=None, n_ride_acc=0):
    """Run assembled designs in the sweep kernel (:func:`run_designs`'s engine).

    Parameters
    ----------
    asms : sequence of Assembly, length D
    observers : sequence of (ndarray, ndarray)
        Per design, the observers' (rate rows, value rows), the three of a
        metrics run first (:func:`~halfcar.simulation.assembly.metric_observers`).
    wheelbase : ndarray, shape (D,)
        m.
    road : Road
    speeds : ndarray, shape (D, S)
        m/s.
    duration, event_window, residual_window : float
        s.
    band : float
        Hysteresis of the peak count (m).
    progress : bool or callable
    ride_params : ndarray, shape (P,), optional
        Ride metrics' parameters (:mod:`halfcar.core.ride`), the same for
        every design; none by default.
    n_ride_acc : int
        Length of the ride accumulator.

    Returns
    -------
    metrics : ndarray, shape (D, S, 6)
    ride : ndarray, shape (D, S, n_ride_acc)
    status, flags : ndarray of int, shape (D, S)
    """
    speeds = np.ascontiguousarray(speeds, dtype=float)
    ride_params = np.zeros(0) if ride_params is None else np.ascontiguousarray(ride_params,
                                                                                dtype=float)
    out = np.empty(speeds.shape + (kernel.N_METRICS,))
    ride = np.zeros(speeds.shape + (n_ride_acc,))
    status = np.empty(speeds.shape, dtype=np.int64)
    flags = np.empty(speeds.shape, dtype=np.int64)
    # Designs share one kernel call only if their elements switch alike
    # (same branches and guards) and they observe alike; the per-design
    # tables are stacked.
    groups = {}
    for i, a in enumerate(asms):
        key = (a.n_branch.tobytes(), a.br_has_guard.tobytes(), a.br_guard_row.tobytes(),
               a.br_f0.tobytes(), a.elem_a.tobytes(), a.elem_b.tobytes(),
               observers[i][0].shape)
        groups.setdefault(key, []).append(i)
    done = 0
    report = _progress_reporter(progress, len(asms) * speeds.shape[1])
    for members in groups.values():
        idx = np.array(members)
        sub = (np.empty((idx.size,) + out.shape[1:]), np.zeros((idx.size,) + ride.shape[1:]),
               np.empty((idx.size, speeds.shape[1]), dtype=np.int64),
               np.empty((idx.size, speeds.shape[1]), dtype=np.int64))
        for lo, hi in _run_group([asms[i] for i in members], [observers[i] for i in members],
                                 wheelbase[idx], road, speeds[idx], duration, event_window,
                                 residual_window, band, ride_params, *sub):
            done += hi - lo
            if report is not None:
                report(done * speeds.shape[1])
        out[idx], ride[idx], status[idx], flags[idx] = sub
    if progress is True:
        print(file=sys.stderr)
    return out, ride, status, flags


def _run_group(asms, observers, wheelbase, road, speeds, duration, event_window,
               residual_window, band, ride_params, out, ride, status, flags):
    """Run designs of one element structure in blocks on parallel threads;
    yields each finished block's range (in the order they finish)."""
    a0 = asms[0]
    h = road.reference_height
    stack = lambda name: np.ascontiguousarray(np.stack([getattr(a, name) for a in asms]))
    obs_row = np.ascontiguousarray(np.stack([o[0] for o in observers]))
    obs_value_row = np.ascontiguousarray(np.stack([o[1] for o in observers]))
    keys, left, right, slope, _ = profile_breakpoints(*road.points())
    tables = {name: stack(name) for name in ("minv", "br_k", "br_c", "br_imp", "offset")}
    speeds = np.ascontiguousarray(speeds)

    def run_block(lo, hi):
        kernel.sweep_designs(
            tables["minv"][lo:hi], a0.elem_a, a0.elem_b, a0.n_branch,
            tables["br_k"][lo:hi], tables["br_c"][lo:hi], a0.br_f0,
            tables["br_imp"][lo:hi], a0.br_has_guard, a0.br_guard_row, obs_row[lo:hi],
            obs_value_row[lo:hi], tables["offset"][lo:hi], a0.nominal_branch,
            wheelbase[lo:hi], speeds[lo:hi],
            keys, left, right, slope, road.start, h if h != 0.0 else 1.0,
            road.final_height, band, duration,
            BRACKET_FRACTION, MAX_CLUSTER, event_window, residual_window, MAX_SLOTS,
            ride_params, out[lo:hi], ride[lo:hi], flags[lo:hi], status[lo:hi])
        return lo, hi

    n = len(asms)
    n_threads = thread_count(n)
    # A block call costs some 20 us; a design's runs cost 50 us each (a
    # stiffer rear switches more often).
    block = max(1, min(64, n // (8 * n_threads), 4096 // speeds.shape[1]))
    yield from run_blocks(run_block, block_ranges(n, block), n_threads)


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
        The integrator's status (0: ran).
    flags : ndarray of int, shape (N3, K, S)
        What could not be evaluated per design (:meth:`reasons`).
    vehicle : Vehicle
        The base car.
    road : Road
    duration, event_window, residual_window : float
        s.
    peak_band : float
        Hysteresis of the peak count (fraction of ``h``).
    keep_damping_ratio : bool
    seconds : float
        Wall time of the sweep (s).
    """

    speeds: np.ndarray
    stiffness_ratios: np.ndarray
    third_name: object
    third_values: np.ndarray
    metrics: dict
    status: np.ndarray
    flags: np.ndarray
    vehicle: Vehicle
    road: Road
    duration: float
    event_window: float
    residual_window: float
    peak_band: float
    keep_damping_ratio: bool = True
    seconds: float = field(default=math.nan)

    @property
    def designs(self):
        return int(self.status.size)

    def _summary_rows(self):
        v = self.speeds
        k = self.stiffness_ratios
        third = (f", {self.third_name} x {len(self.third_values)}" if self.third_name else "")
        failed = int((self.status != 0).sum())
        return [("designs", f"{self.designs} ({len(v)} speeds x {len(k)} ratios{third})"),
                ("speeds", f"{v.min() * 3.6:.4g} .. {v.max() * 3.6:.4g} km/h"),
                ("stiffness ratio k2/k1", f"{k.min():.4g} .. {k.max():.4g}"),
                ("road", type(self.road).__name__), ("duration", f"{self.duration:g} s"),
                ("stopped designs", failed),
                ("seconds", f"{self.seconds:.3g}")]

    def to_xarray(self):
        """An xarray Dataset of the metric grids over (third axis, stiffness
        ratio, speed) (:func:`halfcar.io.frames.sweep_to_xarray`; needs the
        ``data`` extra)."""
        from halfcar.io.frames import sweep_to_xarray

        return sweep_to_xarray(self)

    def __repr__(self):
        rows = dict(self._summary_rows())
        return (f"<SweepResult: {rows['designs']}, {rows['speeds']}, k2/k1 "
                f"{rows['stiffness ratio k2/k1']}, {rows['road']} road>")

    def _repr_html_(self):
        from halfcar.base.display import html_table

        return html_table("SweepResult", self._summary_rows())

    def reasons(self, index):
        """Why the NaN metrics of the design at ``index`` (a (third, k,
        speed) tuple) are undefined: dict of metric name to text."""
        flags = int(self.flags[index])
        out = {}
        for bit, names, text in _FLAG_TEXT:
            if flags & bit:
                for name in names:
                    out.setdefault(name, text)
        if self.status[index] != 0:
            for name in METRICS:
                out.setdefault(name, f"the integrator stopped (status {int(self.status[index])})")
        return out

    def plot(self, third_index=0, check=None, title="", ax=None, path=None):
        """The sweep's main figure: log10 residual pitch RMS over speed x
        stiffness ratio, with the analytic chart's curve and the simulated
        optimum (:func:`halfcar.io.plots.heatmap_figure`).

        Parameters
        ----------
        third_index : int
            Which value of the third axis (0 without one).
        check : ChartCheck, None or False
            The chart check to draw (None: :func:`~halfcar.analysis.chart_check.check_chart`
            of this sweep, a few more runs; False: the grid alone).
        title : str
        ax : matplotlib Axes, optional
            Drawn into; default a new Figure (matplotlib's backend and
            pyplot are left alone).
        path : path-like, optional
            Also write the figure there as PNG.

        Returns
        -------
        matplotlib.figure.Figure
        """
        from halfcar.io.plots import heatmap_figure, save_figure

        if check is None:
            from halfcar.analysis.chart_check import check_chart

            check = check_chart(self)
        fig = heatmap_figure(self, check if check is not False else None, third_index, title,
                             ax=ax)
        if path is not None:
            save_figure(fig, path)
        return fig


_FLAG_TEXT = (
    (core_metrics.REAR_INPUT_PAST_END, ("sync_time_error", "event_pitch_rms", "event_pitch_peak"),
     "the rear input comes after the end of the run"),
    (core_metrics.NO_FRONT_THIRD_PEAK, ("third_peak_time", "sync_height_error", "sync_time_error",
                                     "residual_pitch_rms"),
     "no third peak of the front heave before the end of the run"),
    (core_metrics.NO_REAR_THIRD_PEAK, ("sync_time_error",),
     "no third peak of the rear heave before the end of the run"),
    (core_metrics.RESIDUAL_PAST_END, ("residual_pitch_rms",),
     "the residual window ends after the run"),
    (core_metrics.EVENT_PAST_END, ("event_pitch_rms", "event_pitch_peak"),
     "the event window ends after the run"),
)


def _cars(vehicle, ratios, third_name, third_values, keep_damping_ratio):
    """The sweep's designs, third axis outermost."""
    return [design(vehicle, k, third_name, value, keep_damping_ratio)
            for value in third_values for k in ratios]


def sweep_kernels(vehicle, road, stiffness_ratios, third=None, keep_damping_ratio=True,
                  method="auto"):
    """The kernel sets (:mod:`halfcar.simulation.jit_cache`) a :func:`sweep`
    with these arguments runs: ``"closed-form sweep"``, ``"sweep"`` or both."""
    name, values = (None, [math.nan]) if third is None else third
    cars = _cars(vehicle, np.atleast_1d(stiffness_ratios), name, np.atleast_1d(values),
                 keep_damping_ratio)
    closed = method != "integrator" and [closed_form_reason(c, road) is None for c in cars]
    out = []
    if closed and any(closed):
        out.append("closed-form sweep")
    if not closed or not all(closed):
        out.append("sweep")
    return tuple(out)


def sweep(vehicle: Vehicle, road: Road, speeds, stiffness_ratios, third=None,
          duration: float = 5.0, event_window: float = EVENT_WINDOW,
          residual_window: float = RESIDUAL_WINDOW, peak_band: float = PEAK_BAND,
          keep_damping_ratio: bool = True, progress=None, client=None, store=None,
          resume: bool = False, chunk_size=None, method: str = "auto") -> "SweepResult":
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
    duration : float
        Each run's length (s). There is no output step: the metrics are
        those of the exact motion (:mod:`halfcar.metrics`).
    event_window, residual_window : float
        Metric windows (s).
    peak_band : float, optional
        Hysteresis of the peak count as a fraction of ``h`` (:mod:`halfcar.metrics`).
    keep_damping_ratio : bool
        Rescale the rear damper with the stiffness to keep its damping ratio.
    progress : bool, callable or None
        True: a progress bar on stderr; a callable: called as
        ``progress(designs done, designs in all, "sweep")`` as chunks finish
        (the command line's :class:`halfcar.cli.progress.Progress`); None
        (default): the bar for more than 20 000 designs when stderr is a
        terminal (a log file or a pipe gets no stream of carriage
        returns); False: nothing.
    client : dask.distributed.Client, optional
        Run on that Dask cluster instead (:mod:`halfcar.analysis.cluster_sweep`;
        the ``dask`` extra): the same result, bit for bit, its designs in
        index-range tasks written to a chunk store (docs/cluster.md).
    store : path-like or ChunkStore, optional
        With ``client``: the chunk store folder, seen by every worker
        (:class:`halfcar.analysis.distributed.ChunkStore`); default a
        temporary one (no resume). Removed after a successful merge.
    resume : bool
        With ``client``: take up the complete chunks of an existing store of
        this same sweep instead of refusing it.
    chunk_size : int, optional
        With ``client``: designs per task (default about 32 tasks per worker,
        whole rows of speeds).
    method : {"auto", "integrator", "closed-form"}
        How the designs run (:func:`run_designs`): "auto" (default) each
        uncoupled car on a step in closed form
        (:mod:`halfcar.analysis.uncoupled`, the same metrics to round-off,
        many times faster), every other in the integrator. A sweep on a
        cluster runs "auto".

    Returns
    -------
    SweepResult
    """
    validate.instance("vehicle", vehicle, Vehicle)
    validate.instance("road", road, Road)
    if method not in METHODS:
        raise ValueError(f"method = {method!r}: allowed {', '.join(map(repr, METHODS))}")
    speeds = validate.real_array("speeds", speeds, "m/s")
    ratios = validate.real_array("stiffness_ratios", stiffness_ratios, "")
    for name, arr, unit in (("speeds", speeds, "m/s"), ("stiffness_ratios", ratios, "")):
        if arr.size == 0 or np.any(arr <= 0.0):
            raise ValueError(f"{name}: must be a non-empty array of numbers > 0 ({unit or '-'})")
    duration = validate.real("duration", duration, "s", gt=0.0)
    for v in (float(speeds.min()), float(speeds.max())):
        schedule(road, v, vehicle.wheelbase, duration)  # rates and times finite at every speed
    event_window = validate.real("event_window", event_window, "s", gt=0.0)
    residual_window = validate.real("residual_window", residual_window, "s", gt=0.0)
    peak_band = validate.real("peak_band", peak_band, "(fraction of h)", ge=0.0)
    name, values = None, np.array([math.nan])
    if third is not None:
        name, values = third
        if name not in THIRD_AXES:
            raise ValueError(f"third axis = {name!r}: allowed {', '.join(THIRD_AXES)}")
        values = validate.real_array(f"third axis {name}", values, "")
        if values.size == 0:
            raise ValueError(f"third axis {name}: needs at least one value")
    if client is not None:
        from halfcar.analysis.cluster_sweep import sweep_on_cluster

        if method != "auto":
            raise ValueError(f"method = {method!r}: a sweep on a cluster runs 'auto'")
        return sweep_on_cluster(client, vehicle, road, speeds, ratios, name, values, duration,
                                event_window, residual_window, peak_band, keep_damping_ratio,
                                progress, store, resume, chunk_size)
    if store is not None or resume or chunk_size is not None:
        raise ValueError("store, resume and chunk_size apply to a sweep on a Dask cluster: "
                         "pass client= too")
    cars = _cars(vehicle, ratios, name, values, keep_damping_ratio)
    grid = np.broadcast_to(speeds, (len(cars), speeds.size))
    if progress is None:
        progress = len(cars) * speeds.size > 20000 and is_terminal(sys.stderr)
    t0 = time.perf_counter()
    out, status, flags = run_designs(cars, road, grid, duration, event_window,
                                     residual_window, peak_band, progress, method)
    seconds = time.perf_counter() - t0
    shape = (values.size, ratios.size, speeds.size)
    metrics = {m: out[..., i].reshape(shape) for i, m in enumerate(METRICS)}
    return SweepResult(speeds, ratios, name, values, metrics, status.reshape(shape),
                       flags.reshape(shape), vehicle, road, duration, event_window,
                       residual_window, peak_band, keep_damping_ratio, seconds)
