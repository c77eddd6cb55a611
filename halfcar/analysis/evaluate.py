"""The batch evaluator: metrics of many designs, exactly, in parallel.

:func:`evaluate` takes a base car, a road and arrays of design variables
named by scenario keys (:mod:`halfcar.analysis.variables`), builds every
design, and runs them all in the parallel metrics kernel
(:func:`halfcar.analysis.sweep.run_assembled`) with the metrics asked for:
the flat-ride metrics (:data:`halfcar.analysis.sweep.METRICS`) and the ride
metrics (:data:`halfcar.simulation.ride.RIDE_METRICS`), all from the exact
solution (no output grid, no sampling). A design that cannot be built or
run comes back as a status and NaNs, never as an exception.
"""

import math
import time
from dataclasses import dataclass, field

import numpy as np

from halfcar.analysis import variables as design_variables
from halfcar.analysis.flat_ride import EVENT_WINDOW, PEAK_BAND, RESIDUAL_WINDOW
from halfcar.analysis.sweep import METRICS as FLAT_RIDE_METRICS, run_assembled
from halfcar.base import validate
from halfcar.model.road import Road, schedule
from halfcar.model.vehicle import Vehicle
from halfcar.simulation.assembly import assemble, metric_observers
from halfcar.simulation.ride import RIDE_METRICS, ride_setup, ride_values
from halfcar.standards.iso2631 import weighting_state_space

#: Units of every metric :func:`evaluate` knows.
UNITS = {"sync_height_error": "-", "sync_time_error": "s", "residual_pitch_rms": "-",
         "event_pitch_rms": "-", "event_pitch_peak": "-", "third_peak_time": "s",
         **{k: u for k, (u, _) in RIDE_METRICS.items()}}
#: Every metric name, flat ride first.
METRICS = tuple(UNITS)
#: Status of a design that could not be built (its message in
#: :attr:`Evaluation.messages`); other non-zero values are the integrator's
#: (:mod:`halfcar.core.status`).
INVALID_DESIGN = -1


@dataclass(frozen=True, eq=False)
class Evaluation:
    """Metrics of a batch of designs.

    Attributes
    ----------
    values : ndarray, shape (N, M)
        Metric ``j`` of design ``i`` in the unit of :data:`UNITS`; NaN where
        it is undefined or the design did not run.
    status : ndarray of int, shape (N,)
        0: ran; :data:`INVALID_DESIGN`: could not be built; else the
        integrator's status.
    metrics : tuple of str, length M
    variables : dict of str to ndarray, shape (N,)
    messages : dict of int to str
        Why each design with :data:`INVALID_DESIGN` could not be built.
    seconds : float
        Wall time (s).
    """

    values: np.ndarray
    status: np.ndarray
    metrics: tuple
    variables: dict
    messages: dict = field(default_factory=dict)
    seconds: float = math.nan

    def __len__(self):
        return int(self.status.size)

    def __getitem__(self, metric):
        """The column of one metric, shape (N,)."""
        try:
            return self.values[:, self.metrics.index(metric)]
        except ValueError:
            raise KeyError(f"{metric!r}: not evaluated (metrics: "
                           f"{', '.join(self.metrics)})") from None

    def to_pandas(self):
        """A DataFrame: one row per design, the variables then the metrics
        (needs pandas, the ``data`` extra)."""
        from halfcar.io.frames import evaluation_to_pandas

        return evaluation_to_pandas(self)

    def __repr__(self):
        ok = int((self.status == 0).sum())
        return (f"<Evaluation: {len(self)} designs ({ok} ran), variables "
                f"{', '.join(self.variables) or '-'}, metrics {', '.join(self.metrics)}>")


def _variables(variables):
    """The variables as float arrays of one length N (scalars broadcast)."""
    if variables is None:
        variables = {}
    if not hasattr(variables, "items"):
        raise ValueError(f"variables: must be a mapping of dotted keys to arrays, got "
                         f"{type(variables).__name__}")
    design_variables.check_keys(variables)
    arrays = {k: validate.real_array(f"variables[{k!r}]", v, design_variables.UNITS[k])
              for k, v in variables.items()}
    sizes = {a.size for a in arrays.values() if a.ndim > 0}
    if len(sizes) > 1:
        raise ValueError("variables: arrays of different lengths "
                         f"({', '.join(f'{k}: {a.size}' for k, a in arrays.items())})")
    n = sizes.pop() if sizes else 1
    return {k: np.broadcast_to(a.ravel() if a.ndim else a, (n,)).astype(float)
            for k, a in arrays.items()}, n


def evaluate(vehicle: Vehicle, road: Road, speed=None, variables=None,
             metrics=("sync_height_error", "residual_pitch_rms"), duration: float = 5.0,
             seat_position=None, skip: float = 0.0, event_window: float = EVENT_WINDOW,
             residual_window: float = RESIDUAL_WINDOW, peak_band: float = PEAK_BAND,
             keep_damping_ratio: bool = True, progress=False, client=None,
             chunk_size=None) -> Evaluation:
    """Metrics of every design of a batch, exactly and in parallel.

    Parameters
    ----------
    vehicle : Vehicle
        The base car.
    road : Road
    speed : float, optional
        Forward speed (m/s), > 0; required unless ``run.speed`` or
        ``run.speed_kmh`` is a variable.
    variables : mapping of str to array_like, shape (N,) each
        Dotted scenario keys (:data:`halfcar.analysis.variables.KEYS`) to
        values in their units; scalars broadcast. Empty: the base car alone.
    metrics : sequence of str
        Names from :data:`METRICS`: the flat-ride metrics (normalised by the
        road's reference height, which must not be 0) and the ride metrics
        (:data:`halfcar.simulation.ride.RIDE_METRICS`).
    duration : float
        Each run's length (s).
    seat_position : float, optional
        Seat behind the front axle (m) for ``seat_wk_*``; default each
        design's centre of gravity.
    skip : float
        The ride metrics are over ``[skip, duration]`` (s), 0 <= skip < duration.
    event_window, residual_window : float
        Flat-ride metric windows (s).
    peak_band : float
        Hysteresis of the peak count (fraction of ``h``).
    keep_damping_ratio : bool
        A suspension whose stiffness or corner mass changes keeps its damping
        ratio unless its damper is a variable (:mod:`halfcar.analysis.variables`).
    progress : bool or callable
        As for :func:`halfcar.analysis.sweep.sweep`.
    client : dask.distributed.Client, optional
        Run the batch on that Dask cluster (the ``dask`` extra): tasks are
        index ranges of the batch, each worker rebuilds its designs from the
        base car and its slice of the variables
        (:func:`halfcar.analysis.distributed.map_chunks`); the result equals
        the local one bit for bit (each design runs alone in the kernel).
    chunk_size : int, optional
        With ``client``: designs per task (default
        :func:`~halfcar.analysis.distributed.default_chunk_size`).

    Returns
    -------
    Evaluation
        ``values`` (N, M) and ``status`` (N,).

    Raises
    ------
    ValueError
        For a malformed request (unknown key or metric, a missing speed);
        never for a design that cannot be built or run.
    """
    start = time.perf_counter()
    validate.instance("vehicle", vehicle, Vehicle)
    validate.instance("road", road, Road)
    values, n = _variables(variables)
    metrics = tuple(metrics)
    if not metrics:
        raise ValueError("metrics: give at least one metric")
    for m in metrics:
        if m not in UNITS:
            raise ValueError(f"metrics: unknown metric {m!r}; allowed: {', '.join(METRICS)}")
    if len(set(metrics)) != len(metrics):
        raise ValueError("metrics: a metric is named twice")
    has_speed = "run.speed" in values or "run.speed_kmh" in values
    if speed is None and not has_speed:
        raise ValueError("speed: give a speed (m/s) or make run.speed / run.speed_kmh a variable")
    if speed is not None:
        speed = validate.real("speed", speed, "m/s", gt=0.0)
    duration = validate.real("duration", duration, "s", gt=0.0)
    skip = validate.real("skip", skip, "s", ge=0.0)
    if skip >= duration:
        raise ValueError(f"skip = {skip!r} s: must be below the duration {duration!r} s")
    if seat_position is not None:
        seat_position = validate.real("seat_position", seat_position, "m")
    event_window = validate.real("event_window", event_window, "s", gt=0.0)
    residual_window = validate.real("residual_window", residual_window, "s", gt=0.0)
    peak_band = validate.real("peak_band", peak_band, "(fraction of h)", ge=0.0)
    if client is not None and n > 0:
        return _on_cluster(client, chunk_size, progress, start, vehicle, road, speed, values,
                           metrics, dict(duration=duration, seat_position=seat_position,
                                         skip=skip, event_window=event_window,
                                         residual_window=residual_window,
                                         peak_band=peak_band,
                                         keep_damping_ratio=keep_damping_ratio))
    flat = [m for m in metrics if m in FLAT_RIDE_METRICS]
    ride = [m for m in metrics if m in RIDE_METRICS]
    wheel_metrics = [m for m in ride if m.startswith(("tyre_", "airborne_"))]
    if wheel_metrics and not vehicle.has_wheels:
        raise ValueError(f"metrics: {', '.join(wheel_metrics)} need the car with wheels "
                         "(4-DOF); the base car has none")
    h = road.reference_height
    if flat and h == 0.0:
        raise ValueError(f"metrics: {', '.join(flat)} are normalised by the road's reference "
                         "height, which is 0 m for this road")

    weightings = {name: weighting_state_space(name) for name in ("Wk", "We")}
    status = np.zeros(n, dtype=np.int64)
    messages = {}
    asms, observers, setups, wheelbase, speeds, built = [], [], [], [], [], []
    scheduled = set()
    for i in range(n):
        assignment = {k: a[i] for k, a in values.items()}
        try:
            v = design_variables.apply(vehicle, assignment, keep_damping_ratio)
            s = design_variables.speed_of(assignment, speed)
            if not (s > 0.0 and math.isfinite(s)):
                raise ValueError(f"speed = {s!r} m/s: must be > 0")
            if seat_position is not None and not (-v.wheelbase <= seat_position
                                                  <= 2.0 * v.wheelbase):
                raise ValueError(f"seat_position = {seat_position!r} m: must be within "
                                 f"[-l, 2 l] of the front axle (l = {v.wheelbase!r} m)")
            if (s, v.wheelbase) not in scheduled:  # times and rates finite, once per pair
                schedule(road, s, v.wheelbase, duration)
                scheduled.add((s, v.wheelbase))
            asm = assemble(v)
            if ride:
                setup = ride_setup(asm, v, ride, weightings, seat_position, skip)
                asm, obs = setup.assembly, setup.observers
            else:
                setup, obs = None, metric_observers(asm)
        except (ValueError, ArithmeticError) as exc:
            status[i] = INVALID_DESIGN
            messages[i] = str(exc)
            continue
        asms.append(asm)
        observers.append(obs)
        setups.append(setup)
        wheelbase.append(v.wheelbase)
        speeds.append(s)
        built.append(i)
    out = np.full((n, len(metrics)), np.nan)
    # Designs whose ride parameters differ (their elements are numbered
    # differently) run apart; most batches are one group.
    groups = {}
    for j, setup in enumerate(setups):
        groups.setdefault(b"" if setup is None else setup.params.tobytes(), []).append(j)
    for members in groups.values():
        setup0 = setups[members[0]]
        flat_out, ride_acc, run_status, _ = run_assembled(
            [asms[j] for j in members], [observers[j] for j in members],
            np.array([wheelbase[j] for j in members]), road,
            np.array([speeds[j] for j in members])[:, None], duration, event_window,
            residual_window, peak_band * h, progress,
            None if setup0 is None else setup0.params, 0 if setup0 is None else setup0.n_acc)
        rows = np.array([built[j] for j in members])
        status[rows] = run_status[:, 0]
        for c, m in enumerate(metrics):
            if m in FLAT_RIDE_METRICS:
                out[rows, c] = flat_out[:, 0, FLAT_RIDE_METRICS.index(m)]
        if setup0 is not None:
            loads = np.array([[col[3] for col in setups[j].columns] for j in members])
            ride_cols = ride_values(setup0, ride_acc[:, 0], duration, skip, loads)
            for c, (name, *_) in enumerate(setup0.columns):
                out[rows, metrics.index(name)] = ride_cols[:, c]
        out[rows[run_status[:, 0] != 0]] = np.nan
    return Evaluation(out, status, metrics, {k: np.array(a) for k, a in values.items()},
                      messages, time.perf_counter() - start)


@dataclass(frozen=True, eq=False)
class _Chunks:
    """One batch as tasks of index ranges: each rebuilds its designs from the
    base car and its slice of the variables (small to send, no cars pickled)."""

    vehicle: Vehicle
    road: Road
    speed: object
    variables: dict
    metrics: tuple
    settings: dict

    def __call__(self, lo, hi):
        part = {k: a[lo:hi] for k, a in self.variables.items()}
        ev = evaluate(self.vehicle, self.road, self.speed, part, self.metrics, **self.settings)
        return {"values": ev.values, "status": ev.status}


def _on_cluster(client, chunk_size, progress, start, vehicle, road, speed, values, metrics,
                settings):
    """:func:`evaluate` of the batch on a Dask cluster."""
    from halfcar.analysis import distributed

    distributed.require_dask("evaluate(client=...)")
    n = next(iter(values.values())).size
    if chunk_size is None:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        chunk_size = distributed.default_chunk_size(n, workers, per_worker=4, smallest=1,
                                                    largest=4096, per_worker_floor=1)
    chunk_size = int(validate.real("chunk_size", chunk_size, "designs", ge=1.0))
    task = _Chunks(vehicle, road, speed, values, metrics, settings)
    key = distributed.fingerprint((vehicle, road, speed, values, metrics, settings))
    merged = distributed.map_chunks(client, task, n, chunk_size, None, key,
                                    progress=progress if callable(progress) else None,
                                    what="designs")
    status = merged["status"]
    messages = {}
    for i in np.flatnonzero(status == INVALID_DESIGN):
        # The reason, rebuilt here: building a design costs no simulation.
        try:
            design_variables.apply(vehicle, {k: a[i] for k, a in values.items()},
                                   settings["keep_damping_ratio"])
        except (ValueError, ArithmeticError) as exc:
            messages[int(i)] = str(exc)
        else:
            messages[int(i)] = "the design could not be built or scheduled on this road"
    return Evaluation(merged["values"], status, metrics,
                      {k: np.array(a) for k, a in values.items()}, messages,
                      time.perf_counter() - start)
