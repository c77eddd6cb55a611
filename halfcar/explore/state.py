"""The explorer's design: every value the controls set, checked before a run.

A :class:`Design` is what the page shows, as plain numbers (the controls'
fields, :mod:`halfcar.explore.limits`, and the car's fixed body from the
starting scenario). :meth:`Design.check` validates every value (the
controls' ranges, then the model's own checks) and builds the
:class:`Model` that runs; a bad value is a :class:`DesignError` naming the
control, the value, its unit and the allowed range, and nothing simulates.

The car is built the way a scenario file's is (:mod:`halfcar.io.scenario`):
``k1 = m_f (2 pi f1)^2``, ``k2 = (k2/k1) k1``, each damper
``c_ext = zeta * 2 sqrt(k m)`` on its corner, ``c_comp = ratio * c_ext``
(ideal 0, linear 1, bilinear the compression ratio).
"""

import dataclasses
import math
from dataclasses import dataclass

from halfcar.analysis import chart
from halfcar.base import validate
from halfcar.explore.limits import BY_FIELD, DAMPER_KINDS, MAX_POINTS, ROAD_KINDS
from halfcar.model.damper import Damper
from halfcar.model.road import Bump, Ramp, Step, schedule
from halfcar.model.suspension import Suspension, critical_damping
from halfcar.model.vehicle import Vehicle, corner_masses
from halfcar.model.wheel import Wheel


class DesignError(ValueError):
    """A design value that cannot run.

    Attributes
    ----------
    field : str
        The design field (the control) at fault.
    """

    def __init__(self, field, message):
        super().__init__(message)
        self.field = field


@dataclass(frozen=True)
class Model:
    """A checked design, ready to run: the car, the road, the speed (m/s)."""

    vehicle: Vehicle
    road: object
    speed: float


@dataclass(frozen=True)
class Design:
    """Every value of the explorer's design (defaults: the reference sedan,
    an assumption, over a 5 cm step at 28 km/h with ideal dampers).

    Attributes
    ----------
    mass, a1, a2 : float
        Body mass (kg) and the centre of gravity behind the front and ahead
        of the rear axle (m): fixed by the starting scenario.
    speed_kmh : float
        Forward speed (km/h).
    stiffness_ratio : float
        ``k2 / k1`` (-).
    front_frequency : float
        Uncoupled front corner frequency ``f1`` (Hz).
    front_damping_ratio, rear_damping_ratio : float
        Extension damping ratios on the corner masses (-).
    damper_kind : str
        ``"ideal"`` (no compression damping), ``"bilinear"`` or ``"linear"``.
    compression_ratio : float
        ``c_comp / c_ext`` of a bilinear damper (-); unused otherwise.
    dynamic_index : float
        ``r^2 / (a1 a2)`` (-).
    wheels : bool
        The 4-DOF car: a wheel on a push-only tyre at each axle.
    wheel_mass : float
        Each wheel's mass (kg).
    tyre_stiffness, tyre_damping : float
        Each tyre's stiffness (N/m) and damping (N s/m).
    road_kind : str
        ``"step"``, ``"ramp"`` or ``"bump"`` (half-cosine).
    road_height : float
        Step or ramp rise, bump peak (m).
    road_length : float
        Ramp or bump length along the road (m); unused for a step.
    road_at : float
        Where the road's feature begins (m).
    bump_segments : int
        Linear pieces of the bump.
    duration, dt : float
        Run length and output step (s).
    residual_window, event_window : float
        Metric windows (s).
    peak_band : float
        Hysteresis of the peak count (fraction of the road height).
    name : str
        The name an exported scenario gets.
    """

    mass: float = 1500.0
    a1: float = 1.144
    a2: float = 1.456
    speed_kmh: float = 28.0
    stiffness_ratio: float = 1.2
    front_frequency: float = 1.0
    front_damping_ratio: float = 0.5
    rear_damping_ratio: float = 0.5
    damper_kind: str = "ideal"
    compression_ratio: float = 0.5
    dynamic_index: float = 1.0
    wheels: bool = False
    wheel_mass: float = 40.0
    tyre_stiffness: float = 200000.0
    tyre_damping: float = 0.0
    road_kind: str = "step"
    road_height: float = 0.05
    road_length: float = 1.0
    road_at: float = 0.0
    bump_segments: int = 256
    duration: float = 5.0
    dt: float = 0.001
    residual_window: float = 2.0
    event_window: float = 2.0
    peak_band: float = 0.0
    name: str = "explore"

    def replace(self, **changes):
        """A copy with some fields changed (unchecked: see :meth:`check`)."""
        unknown = set(changes) - {f.name for f in dataclasses.fields(self)}
        if unknown:
            raise DesignError(sorted(unknown)[0], f"unknown design field(s): "
                              f"{', '.join(sorted(unknown))}")
        return dataclasses.replace(self, **changes)

    # ---- validation ----

    def check(self):
        """Validate every value and build the :class:`Model` that runs.

        Raises
        ------
        DesignError
            The first bad value: its control, value, unit and allowed range.
        """
        for name, control in BY_FIELD.items():
            _real(name, getattr(self, name), control.unit, ge=control.low, le=control.high,
                  label=control.label)
        _choice("damper_kind", self.damper_kind, DAMPER_KINDS)
        _choice("road_kind", self.road_kind, ROAD_KINDS)
        if not isinstance(self.wheels, bool):
            raise DesignError("wheels", f"wheels = {validate.plain(self.wheels)}: must be "
                              "true or false")
        for name, unit, bounds in (("mass", "kg", {"gt": 0.0}), ("a1", "m", {"gt": 0.0}),
                                   ("a2", "m", {"gt": 0.0}),
                                   ("tyre_damping", "N s/m", {"ge": 0.0}),
                                   ("road_at", "m", {}), ("dt", "s", {"gt": 0.0}),
                                   ("residual_window", "s", {"gt": 0.0}),
                                   ("event_window", "s", {"gt": 0.0}),
                                   ("peak_band", "(fraction of h)", {"ge": 0.0})):
            _real(name, getattr(self, name), unit, **bounds)
        _guard("bump_segments", lambda: validate.integer("bump_segments", self.bump_segments,
                                                         ge=2))
        _guard("name", lambda: validate.name("name", self.name, "the exported scenario's name"))
        if self.road_height == 0.0:
            height = BY_FIELD["road_height"]
            raise DesignError("road_height", "road_height = 0.0 m: the road needs some height "
                              "(the flat-ride metrics are normalised by it); allowed: a "
                              f"non-zero height from {height.low:g} to {height.high:g} m")
        if self.dt > self.duration:
            raise DesignError("dt", f"dt = {validate.plain(self.dt)} s: must be <= duration "
                              f"= {validate.plain(self.duration)} s")
        steps = _guard("dt", lambda: validate.grid_steps(self.duration, self.dt))
        if steps + 1 > MAX_POINTS:
            raise DesignError("duration", f"duration = {validate.plain(self.duration)} s at "
                              f"dt = {validate.plain(self.dt)} s is {steps + 1} output points: "
                              f"allowed up to {MAX_POINTS} (a shorter run or a larger dt)")
        vehicle = _guard("vehicle", self._vehicle)
        road = _guard("road_kind", self._road)
        speed = self.speed_kmh / 3.6
        _guard("speed_kmh", lambda: schedule(road, speed, vehicle.wheelbase, self.duration))
        return Model(vehicle, road, speed)

    # ---- the model ----

    @property
    def corner_masses(self):
        """Front and rear corner masses ``m a2 / l``, ``m a1 / l`` (kg)."""
        return corner_masses(self.mass, self.a1, self.a2)

    @property
    def front_stiffness(self):
        """``k1 = m_f (2 pi f1)^2`` (N/m)."""
        return self.corner_masses[0] * (2.0 * math.pi * self.front_frequency) ** 2

    @property
    def rear_stiffness(self):
        """``k2 = (k2/k1) k1`` (N/m)."""
        return self.stiffness_ratio * self.front_stiffness

    @property
    def compression_factor(self):
        """``c_comp / c_ext`` of both dampers (-): 0 ideal, 1 linear."""
        return {"ideal": 0.0, "linear": 1.0}.get(self.damper_kind, self.compression_ratio)

    def dampers(self):
        """The front and rear :class:`~halfcar.Damper` (N s/m)."""
        mf, mr = self.corner_masses
        out = []
        for zeta, k, m in ((self.front_damping_ratio, self.front_stiffness, mf),
                           (self.rear_damping_ratio, self.rear_stiffness, mr)):
            c = zeta * critical_damping(k, m)
            out.append(Damper(c, self.compression_factor * c))
        return tuple(out)

    def _vehicle(self):
        front_damper, rear_damper = self.dampers()
        wheel = (Wheel(self.wheel_mass, self.tyre_stiffness, self.tyre_damping)
                 if self.wheels else None)
        return Vehicle(self.mass, self.a1, self.a2,
                       Suspension(self.front_stiffness, front_damper, wheel=wheel),
                       Suspension(self.rear_stiffness, rear_damper, wheel=wheel),
                       dynamic_index=self.dynamic_index)

    def _road(self):
        if self.road_kind == "step":
            return Step(self.road_height, at=self.road_at)
        if self.road_kind == "ramp":
            return Ramp(self.road_height, self.road_length, at=self.road_at)
        return Bump(self.road_height, self.road_length, at=self.road_at,
                    segments=self.bump_segments)

    # ---- the two buttons ----

    @property
    def epsilon(self):
        """``a1 / l`` (-)."""
        return self.a1 / (self.a1 + self.a2)

    @property
    def wheelbase_delay(self):
        """``tau = l / v`` (s)."""
        return (self.a1 + self.a2) / (self.speed_kmh / 3.6)

    def chart_ratio(self):
        """The chart's flat-ride ``k2/k1`` at this speed, epsilon, front
        damping ratio and front frequency (:func:`halfcar.chart.stiffness_ratio`).

        Raises
        ------
        DesignError
            Below the chart's minimum speed (no flat ride exists), or a ratio
            outside the stiffness-ratio control's range.
        """
        self._check_fields("speed_kmh", "front_frequency", "front_damping_ratio")
        k = float(chart.stiffness_ratio(self.wheelbase_delay, self.epsilon,
                                        self.front_damping_ratio, self.front_frequency))
        if not math.isfinite(k):
            v_min = float(chart.min_speed(self.a1 + self.a2, self.front_damping_ratio,
                                          self.front_frequency)) * 3.6
            raise DesignError("speed_kmh", f"speed_kmh = {validate.plain(self.speed_kmh)} km/h: "
                              f"no flat ride exists below the chart's minimum speed "
                              f"{v_min:.4g} km/h (for f1 = {self.front_frequency:g} Hz, "
                              f"zeta1 = {self.front_damping_ratio:g}); drive faster")
        return self._in_ratio_range(k, "the chart's")

    def olley_ratio(self):
        """``k2/k1`` for Olley's front/rear frequency ratio 0.8 on the
        uncoupled corners (:func:`halfcar.chart.olley_stiffness_ratio`)."""
        return self._in_ratio_range(float(chart.olley_stiffness_ratio(self.epsilon)), "Olley's")

    def _in_ratio_range(self, k, whose):
        control = BY_FIELD["stiffness_ratio"]
        if not control.low <= k <= control.high:
            raise DesignError("stiffness_ratio", f"{whose} k2/k1 = {k:.6g} is outside the "
                              f"control's range (allowed {control.low:g} to {control.high:g})")
        return k

    def _check_fields(self, *names):
        for name in names:
            control = BY_FIELD[name]
            _real(name, getattr(self, name), control.unit, ge=control.low, le=control.high,
                  label=control.label)
        _real("a1", self.a1, "m", gt=0.0)
        _real("a2", self.a2, "m", gt=0.0)


def _real(name, value, unit, label=None, **bounds):
    try:
        return validate.real(name, value, unit, **bounds)
    except ValueError as err:
        raise DesignError(name, f"{label}: {err}" if label else str(err)) from None


def _choice(name, value, allowed):
    if value not in allowed:
        raise DesignError(name, f"{name} = {validate.plain(value)}: allowed "
                          f"{', '.join(allowed)}")


def _guard(field, build):
    """``build()``, its ValueError (a model check) as a DesignError on ``field``."""
    try:
        return build()
    except ValueError as err:
        raise DesignError(field, str(err)) from None
