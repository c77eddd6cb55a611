"""The simulator: one car's compiled form (:class:`Simulator`) and ``simulate()``."""

from functools import lru_cache

import numpy as np

from halfcar.base import validate
from halfcar.simulation.assembly import assemble, metric_observers
from halfcar.simulation.elements import TYRE_CONTACT
from halfcar.simulation.kernel_settings import BRACKET_FRACTION, MAX_CLUSTER, MAX_SLOTS
from halfcar.core import status as st
from halfcar.core import metrics as mt
from halfcar.core.outputs import reconstruct
from halfcar.core.integrator import integrate
from halfcar.core.packed import OUT_INT_HEAD, OUT_REAL_HEAD, pack_inputs
from halfcar.core.regime import new_cache_buffers
from halfcar.core.tables import N_EVENTS, N_EXTREMA
from halfcar.base.errors import SimulationError
from halfcar.simulation.result import Extrema, SimulationResult, SwitchEvent
from halfcar.model.road import Road, schedule
from halfcar.model.vehicle import Vehicle

# simulate() keeps the whole trajectory: the in-kernel metrics stay off.
_NO_METRICS = np.zeros(mt.N_PARAMS)
_NO_ACC = np.zeros(mt.ACC_SIZE)

_MESSAGES = {
    st.EVENT_CLUSTER: (
        "more than {limit} switches at t = {time:.12g} s without the integrator "
        "advancing (internal: every element halfcar has is continuous, so this "
        "should not happen; please report it)"),
    st.BRANCH_UNSETTLED: (
        "the branches could not be settled at t = {time:.12g} s (internal: "
        "unreachable for continuous elements; please report it)"),
    st.SERIES_TOO_LONG: (
        "a regime at t = {time:.12g} s needs a longer local series than the "
        "kernel holds (internal limit)"),
}

#: Most road schedules (with their packed inputs) and regime caches one
#: Simulator keeps.
_MAX_SCHEDULES, _MAX_CACHES = 64, 8


def _raise(code, out_real, where="simulate"):
    message = _MESSAGES.get(code, "integrator status {code}")
    fail_time = float(out_real[0])
    raise SimulationError(
        f"{where}: " + message.format(limit=MAX_CLUSTER, time=fail_time, code=code),
        code, fail_time)


class Simulator:
    """One car in its compiled form: the owner of everything a run reuses.

    Holds the car's :class:`~halfcar.simulation.assembly.Assembly` (the
    kernel's tables), the road schedules of the runs asked of it with their
    packed kernel inputs, and one regime cache per output step (the matrix
    exponentials and series of the regimes met so far). Reusing a Simulator
    makes a repeated run cost only the kernel; :meth:`of` gives the shared
    one of a vehicle, which :func:`simulate` uses.

    Parameters
    ----------
    vehicle : Vehicle
    """

    def __init__(self, vehicle: Vehicle):
        validate.instance("vehicle", vehicle, Vehicle)
        self.vehicle = vehicle
        self.assembly = assemble(vehicle)
        self._caches = {}     # dt (s), or "metrics" -> regime cache buffers
        self._schedules = {}  # (road, speed, duration) -> [schedule, inputs, metric inputs]

    @classmethod
    @lru_cache(maxsize=64)
    def of(cls, vehicle: Vehicle) -> "Simulator":
        """The shared Simulator of ``vehicle`` (the 64 most recent cars are
        kept; vehicles are frozen, so equal cars share one)."""
        return cls(vehicle)

    # ---- what a run reuses ----

    def regime_cache(self, dt):
        """The regime cache of runs with output step ``dt`` (s), or of metrics
        runs for ``dt = "metrics"``: its float64 and int64 buffers."""
        cache = self._caches.get(dt)
        if cache is None:
            if len(self._caches) >= _MAX_CACHES:
                self._caches.clear()
            cache = self.new_regime_cache(metrics=dt == "metrics")
            self._caches[dt] = cache
        return cache

    def new_regime_cache(self, metrics=False):
        """An empty regime cache for this car (of a metrics run if ``metrics``),
        not kept: its float64 and int64 buffers."""
        asm = self.assembly
        n_obs = mt.N_METRIC_OBSERVERS if metrics else len(asm.observer_names)
        return new_cache_buffers(asm.n_branch, asm.n_coordinates, asm.offset.shape[1],
                                 2 * asm.n_elements + n_obs, n_obs, MAX_SLOTS)

    def _entry(self, road, speed, duration):
        key = (road, speed, duration)
        entry = self._schedules.get(key)
        if entry is None:
            if len(self._schedules) >= _MAX_SCHEDULES:
                self._schedules.clear()
            entry = [schedule(road, speed, self.vehicle.wheelbase, duration), None, None]
            self._schedules[key] = entry
        return entry

    def schedule(self, road, speed, duration):
        """The road schedule of a run (:func:`halfcar.model.road.schedule`)."""
        return self._entry(road, speed, duration)[0]

    def inputs(self, road, speed, duration, metrics=False):
        """``(real, ints, n_elements, n_breakpoints, 2 nq)``: the kernel's
        packed inputs of a run (element tables, road schedule, the start
        state: at rest in static equilibrium, ``q = E y(0-)``), with the
        observers of a metrics run if ``metrics``."""
        entry = self._entry(road, speed, duration)
        slot = 2 if metrics else 1
        if entry[slot] is None:
            asm, sched = self.assembly, entry[0]
            car = asm.kernel_tables(metric_observers(asm) if metrics else None)
            packed = pack_inputs(car, sched.run_tables(asm.equilibrium(sched.initial_height)))
            entry[slot] = (*packed, asm.n_elements, sched.time.shape[0],
                           2 * asm.n_coordinates)
        return entry[slot]

    # ---- runs ----

    def run_kernel(self, road, speed, duration, dt, cache=None):
        """Run the integrator over ``duration`` (s) with output step ``dt`` (s).

        Returns ``(state, branch_start, events, extrema)`` as kernel arrays:
        ``state`` (n_out, 2 nq) relative to ``E y``; ``events`` = (time,
        element, branch); ``extrema`` = (time, observer, value, kind).
        Raises :class:`SimulationError` for a non-zero status. ``cache``: a
        regime cache for ``dt`` (default: this Simulator's own,
        :meth:`regime_cache`).
        """
        if cache is None:
            cache = self.regime_cache(dt)
        n_out = int(round(duration / dt)) + 1
        real_in, int_in, ne, n_breaks, n_state = self.inputs(road, speed, duration)
        state = np.empty((n_out, n_state))
        capacity = 64 + 8 * n_breaks + int(n_out * dt * 16)
        while True:
            out_real = np.empty(OUT_REAL_HEAD + 3 * capacity)
            out_int = np.empty(OUT_INT_HEAD + ne + 4 * capacity, dtype=np.int64)
            code = integrate(real_in, int_in, dt, n_out, BRACKET_FRACTION, MAX_CLUSTER,
                             cache[0], cache[1], state, True, _NO_METRICS, _NO_ACC,
                             out_real, out_int)
            if code == st.OK:
                break
            if code not in (st.EVENT_BUFFER_FULL, st.EXTREMA_BUFFER_FULL):
                _raise(code, out_real)
            capacity *= 4
        n_ev, n_ex = out_int.item(N_EVENTS), out_int.item(N_EXTREMA)
        # Row r of an event buffer starts at head + r capacity (flat slices: a
        # reshape first would cost as much again). Rows: SWITCH_TIME,
        # EXTREMUM_TIME, EXTREMUM_VALUE; SWITCH_ELEMENT, SWITCH_BRANCH,
        # EXTREMUM_OBSERVER, EXTREMUM_KIND (halfcar.core.integrator).
        r, i = OUT_REAL_HEAD, OUT_INT_HEAD + ne
        c = capacity
        return (state, out_int[OUT_INT_HEAD:OUT_INT_HEAD + ne],
                (out_real[r:r + n_ev], out_int[i:i + n_ev], out_int[i + c:i + c + n_ev]),
                (out_real[r + c:r + c + n_ex], out_int[i + 2 * c:i + 2 * c + n_ex],
                 out_real[r + 2 * c:r + 2 * c + n_ex], out_int[i + 3 * c:i + 3 * c + n_ex]))

    def metrics(self, road, speed, duration, residual_window, event_window, band):
        """The in-kernel flat-ride metrics of one run (no output grid).

        Parameters
        ----------
        road : Road
        speed, duration : float
            m/s, s (validated by the caller).
        residual_window, event_window : float
            Window lengths (s).
        band : float
            Hysteresis of the peak count (m) (:func:`halfcar.core.metrics.count_peak`).

        Returns
        -------
        params, acc : ndarray
            The metric parameters and accumulator (:mod:`halfcar.core.metrics`).
            The run stops once every metric is final (``acc[T_END]``).
        """
        real_in, int_in, ne, _, n_state = self.inputs(road, speed, duration, metrics=True)
        cache = self.regime_cache("metrics")
        wheelbase = self.vehicle.wheelbase
        params, acc = np.empty(mt.N_PARAMS), np.empty(mt.ACC_SIZE)
        mt.set_params(params, road.start / speed, (road.start + wheelbase) / speed,
                      event_window, residual_window, road.final_height, band)
        mt.reset_metric_acc(acc)
        capacity = 64  # rings: a metrics run keeps only the newest events
        out_real = np.empty(OUT_REAL_HEAD + 3 * capacity)
        out_int = np.empty(OUT_INT_HEAD + ne + 4 * capacity, dtype=np.int64)
        code = integrate(real_in, int_in, duration, 2, BRACKET_FRACTION, MAX_CLUSTER,
                         cache[0], cache[1], np.empty((0, n_state)), False, params, acc,
                         out_real, out_int)
        if code != st.OK:
            _raise(code, out_real, "metrics")
        return params.copy(), acc.copy()

    def simulate(self, road: Road, speed: float, duration: float, dt: float) -> SimulationResult:
        """:func:`simulate` for this Simulator's vehicle (same parameters)."""
        validate.instance("road", road, Road)
        speed = validate.real("speed", speed, "m/s", gt=0.0)
        duration = validate.real("duration", duration, "s", gt=0.0)
        dt = validate.real("dt", dt, "s", gt=0.0)
        if dt > duration:
            raise ValueError(f"dt = {dt!r} s: must be <= duration ({duration!r} s)")
        n_out = validate.grid_steps(duration, dt) + 1
        duration_grid = (n_out - 1) * dt
        sched = self.schedule(road, speed, duration_grid)
        state, branch_start, (ev_t, ev_elem, ev_branch), ex = self.run_kernel(
            road, speed, duration_grid, dt)
        return self._result(road, speed, duration, dt, sched, state, branch_start,
                            ev_t, ev_elem, ev_branch, ex)

    def _result(self, road, speed, duration, dt, sched, state, branch_start,
                ev_t, ev_elem, ev_branch, ex):
        asm = self.assembly
        dampers = asm.dampers

        def events():
            names, branches, kinds = asm.element_names, asm.branch_names, asm.element_kinds
            switches = tuple(
                SwitchEvent(float(ev_t[i]), names[ev_elem[i]], branches[ev_elem[i]][ev_branch[i]],
                            kinds[ev_elem[i]])
                for i in range(ev_t.size))
            ex_t, ex_obs, ex_value, ex_kind = ex
            extrema = {}
            for o, name in enumerate(asm.observer_names):
                keep = np.flatnonzero(ex_obs == o)
                order = keep[np.argsort(ex_t[keep], kind="stable")]
                extrema[name] = Extrema(ex_t[order], ex_value[order], ex_kind[order])
            return {"events": switches, "extrema": extrema}

        def arrays():
            return self._arrays(sched, state, dt, branch_start, ev_t, ev_elem, ev_branch)

        return SimulationResult.from_record(
            self.vehicle, road, speed, duration, dt,
            tuple(asm.branch_names[e] for e in dampers), arrays, events)

    def _arrays(self, sched, state, dt, branch_start, ev_t, ev_elem, ev_branch):
        """Every array output of a run from its kernel record, in one pass."""
        asm = self.assembly
        n_out = state.shape[0]
        nq, nr = asm.offset.shape
        ne = asm.n_elements
        x, xd, qdd = (np.empty((n_out, nq)) for _ in range(3))
        y, yd = np.empty((n_out, nr)), np.empty((n_out, nr))
        branch = np.empty((n_out, ne), dtype=np.int64)
        w, damper_force, force = (np.empty((n_out, ne)) for _ in range(3))
        reconstruct(state, dt, asm.offset, asm.minv, asm.elem_a, asm.elem_b,
                    asm.br_k, asm.br_c, asm.br_f0, sched.initial_height,
                    sched.initial_rate, sched.time, sched.axle, sched.height,
                    sched.rate, branch_start, ev_t, ev_elem, ev_branch,
                    x, xd, y, yd, branch, w, damper_force, force, qdd)
        dampers = asm.dampers
        out = dict(
            t=np.arange(n_out) * dt, front=x[:, 0], rear=x[:, 1],
            front_velocity=xd[:, 0], rear_velocity=xd[:, 1],
            front_acceleration=qdd[:, 0], rear_acceleration=qdd[:, 1],
            road_front=y[:, 0], road_rear=y[:, 1],
            road_front_rate=yd[:, 0], road_rear_rate=yd[:, 1],
            damper_velocity=w[:, dampers], damper_force=damper_force[:, dampers],
            damper_branch=branch[:, dampers], wheel=None, wheel_velocity=None,
            tyre_force=None, contact=None, bump_stop_force=None)
        if asm.has_wheels:
            tyres = asm.tyres
            out.update(wheel=x[:, 2:4], wheel_velocity=xd[:, 2:4],
                       tyre_force=asm.tyre_loads - force[:, tyres],
                       contact=branch[:, tyres] == TYRE_CONTACT)
        stops = asm.bump_stops
        if any(s is not None for s in stops):
            out["bump_stop_force"] = np.column_stack(
                [np.zeros(n_out) if s is None else force[:, s] for s in stops])
        return out


def run_metrics(vehicle, road, speed, duration, residual_window, event_window, band):
    """:meth:`Simulator.metrics` of the shared Simulator of ``vehicle``."""
    return Simulator.of(vehicle).metrics(road, speed, duration, residual_window,
                                         event_window, band)


def simulate(vehicle: Vehicle, road: Road, speed: float, duration: float,
             dt: float) -> SimulationResult:
    """Simulate ``vehicle`` driving over ``road`` at constant ``speed``.

    Exact event-driven propagation (docs/method.md): between events the
    motion is an exact matrix exponential; damper switches and extrema of
    the body heave are located exactly; road jumps pass damper impulses.
    The car starts at rest in static equilibrium on the road heights under
    its wheels at ``t = 0-``.

    Parameters
    ----------
    vehicle : Vehicle
    road : Road
        Profile in travelled distance; the rear sees it ``l / speed`` later.
    speed : float
        Forward speed (m/s), > 0.
    duration : float
        Simulated time (s), > 0.
    dt : float
        Output step (s), ``0 < dt <= duration``, dividing ``duration`` (the
        grid ends at the run's end). Results do not depend on it (beyond
        round-off): events are located on the exact solution.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError
        Bad input, naming the parameter, value, unit and allowed range.
    SimulationError
        The integrator stopped (an internal limit; a valid car never does).
    """
    validate.instance("vehicle", vehicle, Vehicle)
    return Simulator.of(vehicle).simulate(road, speed, duration, dt)
