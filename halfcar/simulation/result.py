"""The one result object of a simulation."""

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


class SwitchEvent(NamedTuple):
    """A switching element changed branch.

    Attributes
    ----------
    time : float
        Exact event time (s).
    axle : str
        ``"front"`` or ``"rear"``.
    branch : str
        The branch entered (``"extension"``, ``"compression"``; ``"airborne"``,
        ``"contact"`` for a tyre; ...).
    element : str
        ``"damper"``, ``"tyre"`` or ``"bump stop"``.
    """

    time: float
    axle: str
    branch: str
    element: str = "damper"


@dataclass(frozen=True)
class Extrema:
    """Exact extrema of one output, in time order.

    Attributes
    ----------
    time : ndarray, shape (E,)
        Extremum times (s).
    value : ndarray, shape (E,)
        Values there (m).
    kind : ndarray of int, shape (E,)
        +1 maximum, -1 minimum.
    """

    time: np.ndarray
    value: np.ndarray
    kind: np.ndarray

    def __len__(self):
        return len(self.time)

    @property
    def maxima(self):
        """The maxima only (an :class:`Extrema`)."""
        keep = self.kind > 0
        return Extrema(self.time[keep], self.value[keep], self.kind[keep])

    @property
    def minima(self):
        """The minima only (an :class:`Extrema`)."""
        keep = self.kind < 0
        return Extrema(self.time[keep], self.value[keep], self.kind[keep])


_MISSING = object()
#: The outputs built in one pass from the kernel's record (None where a car
#: has no such part), and those built from its events.
_ARRAY_OUTPUTS = (
    "t", "front", "rear", "front_velocity", "rear_velocity", "front_acceleration",
    "rear_acceleration", "road_front", "road_rear", "road_front_rate", "road_rear_rate",
    "damper_velocity", "damper_force", "damper_branch", "wheel", "wheel_velocity",
    "tyre_force", "contact", "bump_stop_force")
_EVENT_OUTPUTS = ("events", "extrema")
_OPTIONAL = ("wheel", "wheel_velocity", "tyre_force", "contact", "bump_stop_force")
_INPUTS = ("vehicle", "road", "speed", "duration", "dt", "branch_names")


def _output(name, group):
    def get(self):
        values = self._values
        value = values.get(name, _MISSING)
        if value is _MISSING:
            build = self._builders.get(group)
            if build is None:
                return None  # an optional output this car does not have
            values.update(build())
            del self._builders[group]
            value = values.get(name)
        return value
    get.__name__ = name
    return property(get)


class SimulationResult:
    """Everything a run produced, as named arrays in SI units.

    Arrays are sampled at ``t`` (shape (T,)); at a road jump the value after
    the jump. Pairs (shape (T, 2)) are ``[front, rear]``. Read-only.

    A result of :func:`halfcar.simulate` holds the kernel's compact record
    (the state at each output, the branches at the start and the exact
    events) and builds the named arrays from it on first access, all of
    them in one pass (and the events and extrema in another): a run costs
    what its kernel costs until an output is read, and every output is the
    same, bit for bit, whenever it is read. A result read from a file has
    its arrays already.

    Attributes
    ----------
    t : ndarray, shape (T,)
        Output times (s).
    front, rear : ndarray, shape (T,)
        Body heave at the front and rear axle (m, up, from static equilibrium).
    front_velocity, rear_velocity : ndarray, shape (T,)
        Their rates (m/s).
    front_acceleration, rear_acceleration : ndarray, shape (T,)
        Their accelerations (m/s^2).
    road_front, road_rear : ndarray, shape (T,)
        Road height under the front and rear wheel (m).
    road_front_rate, road_rear_rate : ndarray, shape (T,)
        Their rates (m/s); at a jump the rate after it.
    damper_velocity : ndarray, shape (T, 2)
        ``w = x' - y'`` (m/s), > 0 in extension.
    damper_force : ndarray, shape (T, 2)
        Damper force (N), > 0 in extension.
    damper_branch : ndarray of int, shape (T, 2)
        Active branch index per damper (see ``branch_names``).
    events : tuple of SwitchEvent
        Every damper switch, exact, in time order.
    extrema : dict of str to Extrema
        Exact extrema of ``"front"`` and ``"rear"``.
    vehicle, road, speed, duration, dt
        The inputs (speed m/s, duration s, dt s).
    branch_names : tuple of tuple of str
        Per damper, its branch names by index.
    wheel, wheel_velocity : ndarray, shape (T, 2), or None
        The 4-DOF car: wheel heave (m) and rate (m/s), [front, rear].
    tyre_force : ndarray, shape (T, 2), or None
        Total tyre force (N, compressive > 0, including the static load; 0
        airborne).
    contact : ndarray of bool, shape (T, 2), or None
        Whether each tyre touches the road.
    bump_stop_force : ndarray, shape (T, 2), or None
        Bump-stop force (N, along the deflection), where fitted.
    """

    __slots__ = ("_values", "_builders") + _INPUTS

    def __init__(self, *, vehicle, road, speed, duration, dt, branch_names, **outputs):
        unknown = set(outputs) - set(_ARRAY_OUTPUTS) - set(_EVENT_OUTPUTS)
        if unknown:
            raise TypeError(f"SimulationResult: unknown outputs {sorted(unknown)}")
        missing = [k for k in _ARRAY_OUTPUTS + _EVENT_OUTPUTS
                   if k not in outputs and k not in _OPTIONAL]
        if missing:
            raise TypeError(f"SimulationResult: missing outputs {missing}")
        self._init(vehicle, road, speed, duration, dt, branch_names, outputs, {})

    def _init(self, vehicle, road, speed, duration, dt, branch_names, values, builders):
        for key, value in zip(_INPUTS, (vehicle, road, speed, duration, dt, branch_names)):
            object.__setattr__(self, key, value)
        object.__setattr__(self, "_values", values)
        object.__setattr__(self, "_builders", builders)

    @classmethod
    def from_record(cls, vehicle, road, speed, duration, dt, branch_names, arrays, events):
        """A result whose outputs are built on first access: ``arrays()``
        returns the dict of every name in the array outputs, ``events()``
        that of ``events`` and ``extrema`` (each called at most once)."""
        self = cls.__new__(cls)
        self._init(vehicle, road, speed, duration, dt, branch_names, {},
                   {"arrays": arrays, "events": events})
        return self

    def __setattr__(self, name, value):
        raise AttributeError(f"SimulationResult is read-only (cannot set {name!r})")

    def _repr_html_(self):
        from halfcar.base.display import html_table

        v = self.vehicle
        pitch = self.pitch
        return html_table("SimulationResult", [
            ("road", type(self.road).__name__), ("speed", f"{self.speed:g} m/s"),
            ("duration, dt", f"{self.duration:g} s, {self.dt:g} s ({len(self.t)} outputs)"),
            ("car", f"m = {v.mass:g} kg, l = {v.wheelbase:g} m, DI = {v.dynamic_index:.4g}"
                    + (", with wheels" if v.has_wheels else "")),
            ("switches", len(self.events)),
            ("largest |pitch|", f"{float(abs(pitch).max()):.4g} rad")])

    def __repr__(self):
        v = self.vehicle
        return (f"<SimulationResult: {type(self.road).__name__} at {self.speed:g} m/s, "
                f"{self.duration:g} s at dt = {self.dt:g} s; car m = {v.mass:g} kg, "
                f"l = {v.wheelbase:g} m{', with wheels' if v.has_wheels else ''}>")

    # --- derived body motion ---
    def _at_cg(self, x1, x2):
        v = self.vehicle
        return (v.a2 * x1 + v.a1 * x2) / v.wheelbase

    @property
    def wheelbase_delay(self):
        """``tau = l / v`` (s): the rear input lags the front by this."""
        return self.vehicle.wheelbase / self.speed

    @property
    def bounce(self):
        """Heave at the centre of gravity ``(a2 x1 + a1 x2) / l`` (m), shape (T,)."""
        return self._at_cg(self.front, self.rear)

    @property
    def pitch(self):
        """Pitch ``(x2 - x1) / l`` (rad, positive nose down), shape (T,)."""
        return (self.rear - self.front) / self.vehicle.wheelbase

    @property
    def bounce_acceleration(self):
        """Heave acceleration at the centre of gravity (m/s^2), shape (T,)."""
        return self._at_cg(self.front_acceleration, self.rear_acceleration)

    @property
    def pitch_acceleration(self):
        """Pitch acceleration (rad/s^2), shape (T,)."""
        return (self.rear_acceleration - self.front_acceleration) / self.vehicle.wheelbase

    @property
    def suspension_deflection(self):
        """Body minus wheel (or road, without wheels) per axle (m, > 0
        extended from static), shape (T, 2)."""
        below = (self.wheel if self.wheel is not None
                 else np.column_stack([self.road_front, self.road_rear]))
        return np.column_stack([self.front, self.rear]) - below

    @property
    def spring_force(self):
        """Spring force change from static ``k (x - y)`` (N), shape (T, 2)."""
        k = np.array([self.vehicle.front.stiffness, self.vehicle.rear.stiffness])
        return self.suspension_deflection * k

    def heave_at(self, position):
        """Body heave (m) at ``position`` behind the front axle (m), shape (T,)."""
        p = float(position) / self.vehicle.wheelbase
        return self.front + p * (self.rear - self.front)

    def peak(self, output, number):
        """The ``number``-th extremum (1-based) of ``"front"`` or ``"rear"``.

        Returns ``(time (s), value (m), kind)``; for a step the first three
        are the paper's max, min, max.
        """
        ex = self.extrema[output]
        if not 1 <= number <= len(ex):
            raise ValueError(
                f"peak number = {number}: {output} has {len(ex)} extrema in "
                f"{self.duration:g} s (allowed 1 .. {len(ex)})")
        i = number - 1
        return float(ex.time[i]), float(ex.value[i]), int(ex.kind[i])

    def metrics(self, residual_window=2.0, event_window=2.0, peak_band=0.0):
        """The flat-ride metrics of this run, exact and independent of ``dt``
        (:func:`halfcar.metrics.flat_ride_metrics`)."""
        from halfcar.analysis.flat_ride import flat_ride_metrics

        return flat_ride_metrics(self, residual_window, event_window, peak_band)

    def plot(self, path=None, title="", fig=None):
        """Heave, road and pitch (:func:`halfcar.io.plots.response_figure`).

        Returns the matplotlib Figure (drawn into ``fig``, an empty Figure or
        SubFigure, if given; the backend is never touched); with ``path``,
        also writes it as PNG.
        """
        from halfcar.io.plots import save_figure, response_figure

        fig = response_figure({"run": self}, {"run": self.metrics()}, title, fig=fig)
        if path is not None:
            save_figure(fig, path)
        return fig

    def to_pandas(self):
        """A pandas DataFrame of every output, index ``t`` (s), SI columns, units
        in ``attrs["units"]`` (:func:`halfcar.io.frames.result_to_pandas`; needs
        the ``data`` extra)."""
        from halfcar.io.frames import result_to_pandas

        return result_to_pandas(self)

    def to_xarray(self):
        """An xarray Dataset with dims ``t`` and ``axle``, units as attributes
        (:func:`halfcar.io.frames.result_to_xarray`; needs the ``data`` extra)."""
        from halfcar.io.frames import result_to_xarray

        return result_to_xarray(self)

    def to_hdf5(self, path, force=False, name="run"):
        """Write this run alone to an HDF5 results file (:mod:`halfcar.results`)."""
        from halfcar.io.hdf5 import write_results

        return write_results(path, "", name, [(name, self, self.metrics())],
                             force=force)


for _name in _ARRAY_OUTPUTS:
    setattr(SimulationResult, _name, _output(_name, "arrays"))
for _name in _EVENT_OUTPUTS:
    setattr(SimulationResult, _name, _output(_name, "events"))
del _name
