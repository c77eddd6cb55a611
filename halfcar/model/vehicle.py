"""The pitch-plane car body on its two suspensions."""

import math
from dataclasses import dataclass
import numpy as np

from halfcar.base import validate
from halfcar.model.modes import modes
from halfcar.model.suspension import Suspension


#: Largest static tyre deflection (m): beyond, it is not a tyre (and the
#: contact test would cancel the motion against that offset in float64).
MAX_TYRE_DEFLECTION = 1.0


def corner_masses(mass: float, a1: float, a2: float) -> tuple[float, float]:
    """Front and rear corner masses ``(m a2 / l, m a1 / l)`` (kg)."""
    m = validate.real("mass", mass, "kg", gt=0.0)
    a1 = validate.real("a1", a1, "m", gt=0.0)
    a2 = validate.real("a2", a2, "m", gt=0.0)
    if not 1e-12 <= a1 / a2 <= 1e12:
        raise ValueError(f"a1 = {validate.plain(a1)} m, a2 = {validate.plain(a2)} m: out of "
                         "proportion (allowed a1 / a2 between 1e-12 and 1e12)")
    front, rear = m * a2 / (a1 + a2), m * a1 / (a1 + a2)
    if not (front > 1e-300 and rear > 1e-300 and math.isfinite(a1 + a2)):
        raise ValueError(f"mass = {validate.plain(m)} kg, a1 = {validate.plain(a1)} m, a2 = "
                         f"{validate.plain(a2)} m: the corner masses leave float64")
    return front, rear


@dataclass(frozen=True, init=False)
class Vehicle:
    """Rigid body of mass ``m`` and pitch inertia ``m r^2`` on two suspensions.

    Coordinates are the body heave at the front and rear axle (m, up),
    measured from static equilibrium.

    Parameters
    ----------
    mass : float
        Body (sprung) mass (kg), > 0.
    a1 : float
        Centre of gravity behind the front axle (m), > 0.
    a2 : float
        Centre of gravity ahead of the rear axle (m), > 0.
    front, rear : Suspension
        Front and rear suspension.
    pitch_radius : float, optional
        Pitch radius of gyration ``r`` (m), > 0.
    pitch_inertia : float, optional
        Pitch moment of inertia ``m r^2`` (kg m^2), > 0.
    dynamic_index : float, optional
        ``r^2 / (a1 a2)`` (-), > 0; 1 decouples front and rear.

    Exactly one of ``pitch_radius``, ``pitch_inertia``, ``dynamic_index``.
    """

    mass: float
    a1: float
    a2: float
    front: Suspension
    rear: Suspension
    # Stored as the dynamic index so that DI = 1 gives r^2 = a1 a2 exactly,
    # hence an exactly diagonal mass matrix (front and rear truly decoupled).
    dynamic_index: float

    def __init__(self, mass: float, a1: float, a2: float, front: Suspension,
                 rear: Suspension, pitch_radius: float | None = None,
                 pitch_inertia: float | None = None, dynamic_index: float | None = None):
        set_ = object.__setattr__
        set_(self, "mass", validate.real("Vehicle.mass", mass, "kg", gt=0.0))
        set_(self, "a1", validate.real("Vehicle.a1", a1, "m", gt=0.0))
        set_(self, "a2", validate.real("Vehicle.a2", a2, "m", gt=0.0))
        set_(self, "front", validate.instance("Vehicle.front", front, Suspension))
        set_(self, "rear", validate.instance("Vehicle.rear", rear, Suspension))
        given = [name for name, v in (("pitch_radius", pitch_radius),
                                      ("pitch_inertia", pitch_inertia),
                                      ("dynamic_index", dynamic_index))
                 if v is not None]
        if len(given) != 1:
            raise ValueError(
                "Vehicle: give exactly one of pitch_radius (m), pitch_inertia "
                f"(kg m^2), dynamic_index (-); got {len(given)}"
                + (f" ({', '.join(given)})" if given else ""))
        if pitch_radius is not None:
            r = validate.real("Vehicle.pitch_radius", pitch_radius, "m", gt=0.0)
            di = r * r / (self.a1 * self.a2)
        elif pitch_inertia is not None:
            inertia = validate.real("Vehicle.pitch_inertia", pitch_inertia,
                                 "kg m^2", gt=0.0)
            di = inertia / (self.mass * self.a1 * self.a2)
        else:
            di = validate.real("Vehicle.dynamic_index", dynamic_index, "", gt=0.0)
        set_(self, "dynamic_index", di)
        if (front.wheel is None) != (rear.wheel is None):
            raise ValueError("Vehicle: give a Wheel on both suspensions (the 4-DOF car) "
                             "or on neither (the 2-DOF car); got one on the "
                             + ("front" if front.wheel is not None else "rear") + " only")
        self._check_proportions()

    def _check_proportions(self):
        """Refuse a car whose numbers leave float64 (a mass matrix that is not
        finite or not positive definite to round-off), naming the inputs."""
        try:
            with np.errstate(all="ignore"):
                m = self.mass_matrix
                values = (np.linalg.eigvalsh(m) if np.all(np.isfinite(m))
                          else np.array([np.nan]))
                stiff = np.array([self.front.stiffness, self.rear.stiffness])
                rates = np.sqrt(stiff / np.diag(m))
            sound = (np.all(np.isfinite(values)) and values[0] > 1e-12 * values[-1]
                     and np.all(np.isfinite(rates)) and np.all(rates > 0.0))
        except (OverflowError, ZeroDivisionError, np.linalg.LinAlgError):
            sound = False
        if sound and self.has_wheels:
            from halfcar.model.wheel import STANDARD_GRAVITY

            masses = np.concatenate([values, [self.front.wheel.mass, self.rear.wheel.mass]])
            if not masses.min() > 1e-12 * masses.max():
                raise ValueError(
                    f"Vehicle: wheel masses {validate.plain(self.front.wheel.mass)} and "
                    f"{validate.plain(self.rear.wheel.mass)} kg against a body of "
                    f"{validate.plain(self.mass)} kg: out of proportion (allowed within 1e12)")
            for axle, s, corner in (("front", self.front, self.front_mass),
                                    ("rear", self.rear, self.rear_mass)):
                deflection = STANDARD_GRAVITY * (corner + s.wheel.mass) / s.wheel.tyre_stiffness
                if not deflection <= MAX_TYRE_DEFLECTION:
                    raise ValueError(
                        f"Vehicle: the {axle} tyre ({validate.plain(s.wheel.tyre_stiffness)} N/m) "
                        f"is compressed {deflection:.3g} m by its static load: allowed up to "
                        f"{MAX_TYRE_DEFLECTION:g} m (a stiffer tyre or lighter wheel)")
        if not sound:
            raise ValueError(
                f"Vehicle: mass = {validate.plain(self.mass)} kg, a1 = {validate.plain(self.a1)} m, "
                f"a2 = {validate.plain(self.a2)} m, dynamic index = {validate.plain(self.dynamic_index)}: "
                "the mass matrix is not finite and positive definite in float64 (the "
                "numbers are out of proportion); allowed: a car whose masses, lengths and "
                "pitch inertia are within 1e12 of one another")

    # --- geometry and inertia ---
    @property
    def wheelbase(self):
        """``l = a1 + a2`` (m)."""
        return self.a1 + self.a2

    @property
    def epsilon(self):
        """Mass distribution ``a1 / l`` (-)."""
        return self.a1 / self.wheelbase

    @property
    def pitch_radius_squared(self):
        """``r^2 = DI a1 a2`` (m^2)."""
        return self.dynamic_index * self.a1 * self.a2

    @property
    def pitch_radius(self):
        """Pitch radius of gyration ``r`` (m)."""
        return math.sqrt(self.pitch_radius_squared)

    @property
    def pitch_inertia(self):
        """``m r^2`` (kg m^2)."""
        return self.mass * self.pitch_radius_squared

    @property
    def front_mass(self):
        """Front corner mass ``m a2 / l = m (1 - eps)`` (kg)."""
        return self.mass * self.a2 / self.wheelbase

    @property
    def rear_mass(self):
        """Rear corner mass ``m a1 / l = m eps`` (kg)."""
        return self.mass * self.a1 / self.wheelbase

    # --- uncoupled corners ---
    @property
    def front_frequency(self):
        """Uncoupled front corner frequency ``sqrt(k1 / m_f) / 2 pi`` (Hz)."""
        return self.front.frequency(self.front_mass)

    @property
    def rear_frequency(self):
        """Uncoupled rear corner frequency ``sqrt(k2 / m_r) / 2 pi`` (Hz)."""
        return self.rear.frequency(self.rear_mass)

    @property
    def front_damping_ratio(self):
        """Front extension damping ratio on the corner mass (-)."""
        return self.front.damping_ratio(self.front_mass)

    @property
    def rear_damping_ratio(self):
        """Rear extension damping ratio on the corner mass (-)."""
        return self.rear.damping_ratio(self.rear_mass)

    @property
    def stiffness_ratio(self):
        """``k = k2 / k1`` (-)."""
        return self.rear.stiffness / self.front.stiffness

    # --- coupled car ---
    @property
    def mass_matrix(self):
        """Mass matrix in ``[x1, x2]`` (kg), shape (2, 2); diagonal iff DI = 1."""
        l2 = self.wheelbase ** 2
        r2 = self.pitch_radius_squared
        a1, a2, m = self.a1, self.a2, self.mass
        off = m * (a1 * a2 - r2) / l2
        return np.array([[m * (a2 ** 2 + r2) / l2, off],
                         [off, m * (a1 ** 2 + r2) / l2]])

    @property
    def stiffness_matrix(self):
        """``diag(k1, k2)`` (N/m), shape (2, 2)."""
        return np.diag([self.front.stiffness, self.rear.stiffness])

    @property
    def has_wheels(self):
        """Whether the car has wheels on tyres (the 4-DOF car)."""
        return self.front.wheel is not None

    @property
    def ride_rates(self):
        """Front and rear ride rates (N/m): the spring and the tyre in series,
        ``k kt / (k + kt)`` (the spring alone without wheels)."""
        out = []
        for s in (self.front, self.rear):
            k = s.stiffness
            out.append(k if s.wheel is None else
                       k * s.wheel.tyre_stiffness / (k + s.wheel.tyre_stiffness))
        return tuple(out)

    @property
    def front_ride_frequency(self):
        """``sqrt(ride rate / m_f) / 2 pi`` (Hz): the front corner on its ride rate."""
        return math.sqrt(self.ride_rates[0] / self.front_mass) / (2.0 * math.pi)

    @property
    def rear_ride_frequency(self):
        """``sqrt(ride rate / m_r) / 2 pi`` (Hz): the rear corner on its ride rate."""
        return math.sqrt(self.ride_rates[1] / self.rear_mass) / (2.0 * math.pi)

    @property
    def modes(self):
        """The normal modes, slowest first (tuple of :class:`Mode`): two of the
        body, and with wheels a wheel hop per axle (:mod:`halfcar.modes`)."""
        return modes(self)

    @property
    def body_modes(self):
        """The two modes of the body (no wheel hop), slowest first."""
        return tuple(m for m in self.modes if not m.kind.endswith("wheel hop"))

    @property
    def modal_frequencies(self):
        """Natural frequencies of the body modes (Hz), ascending, shape (2,)."""
        return np.array([mode.frequency for mode in self.body_modes])

    @property
    def nodes(self):
        """Oscillation centres of the body modes, behind the front axle (m), shape (2,)."""
        return np.array([mode.node for mode in self.body_modes])

    def _axle_summary(self, axle):
        susp, mass = ((self.front, self.front_mass) if axle == "front"
                      else (self.rear, self.rear_mass))
        text = (f"{susp.stiffness / 1e3:.4g} kN/m, {susp.frequency(mass):.3g} Hz, "
                f"{susp.damper.kind} damper")
        if susp.damper.kind != "multi-slope":
            text += f" (zeta {susp.damping_ratio(mass):.3g})"
        if susp.wheel is not None:
            text += f", wheel {susp.wheel.mass:g} kg on {susp.wheel.tyre_stiffness / 1e3:.4g} kN/m"
        if susp.bump_stop is not None:
            text += ", bump stop"
        return text

    def __repr__(self):
        return (f"<Vehicle: m = {self.mass:g} kg, a1 = {self.a1:g} m, a2 = {self.a2:g} m, "
                f"DI = {self.dynamic_index:.4g}, k2/k1 = {self.stiffness_ratio:.4g}; "
                f"front {self._axle_summary('front')}; rear {self._axle_summary('rear')}>")

    def _repr_html_(self):
        from halfcar.base.display import html_table

        return html_table("Vehicle", [
            ("mass", f"{self.mass:g} kg"), ("a1, a2", f"{self.a1:g} m, {self.a2:g} m"),
            ("dynamic index", f"{self.dynamic_index:.4g}"),
            ("stiffness ratio k2/k1", f"{self.stiffness_ratio:.4g}"),
            ("front", self._axle_summary("front")), ("rear", self._axle_summary("rear"))])

    def replace(self, **changes) -> "Vehicle":
        """A copy with some parameters changed (same keywords as the constructor).

        A new pitch parameter replaces the old one; without one the dynamic
        index is kept (so a change of ``a1`` or ``a2`` also changes ``r``).
        """
        args = dict(mass=self.mass, a1=self.a1, a2=self.a2, front=self.front,
                    rear=self.rear)
        pitch = {k: changes.pop(k) for k in ("pitch_radius", "pitch_inertia",
                                              "dynamic_index") if k in changes}
        args.update(changes)
        if not pitch:
            pitch = {"dynamic_index": self.dynamic_index}
        return Vehicle(**args, **pitch)
