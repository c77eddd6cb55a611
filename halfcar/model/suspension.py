"""A suspension corner: spring and damper between body and road."""

import math
from dataclasses import dataclass

from halfcar.base import validate
from halfcar.model.damper import Damper, MultiSlopeDamper
from halfcar.model.bump_stop import BumpStop
from halfcar.model.wheel import Wheel


def critical_damping(stiffness: float, mass: float) -> float:
    """``2 sqrt(k m)`` (N s/m): the damping coefficient of ratio 1 for a
    spring ``stiffness`` (N/m) carrying ``mass`` (kg). A damping ratio
    ``zeta`` is ``c = zeta * critical_damping(k, m)``.
    """
    return 2.0 * math.sqrt(stiffness * mass)


@dataclass(frozen=True)
class Suspension:
    """Spring and damper of one axle.

    Parameters
    ----------
    stiffness : float
        Spring rate (N/m), > 0.
    damper : Damper or MultiSlopeDamper
        The damper's force law.
    wheel : Wheel, optional
        An unsprung mass on a tyre (the 4-DOF car); without one the
        suspension acts on the road directly (the paper's 2-DOF car).
    bump_stop : BumpStop, optional
        Extra stiffness beyond a travel.
    """

    stiffness: float
    damper: Damper
    wheel: Wheel = None
    bump_stop: BumpStop = None

    def __post_init__(self):
        object.__setattr__(self, "stiffness", validate.real(
            "Suspension.stiffness", self.stiffness, "N/m", gt=0.0))
        validate.instance("Suspension.damper", self.damper, (Damper, MultiSlopeDamper))
        if self.wheel is not None:
            validate.instance("Suspension.wheel", self.wheel, Wheel)
        if self.bump_stop is not None:
            validate.instance("Suspension.bump_stop", self.bump_stop, BumpStop)

    @classmethod
    def from_ride(cls, frequency: float, damping_ratio: float, corner_mass: float,
                  compression_ratio: float = 1.0) -> "Suspension":
        """A suspension from its ride frequency and damping ratio on a corner mass.

        Parameters
        ----------
        frequency : float
            Undamped corner frequency ``sqrt(k / m) / 2 pi`` (Hz), > 0.
        damping_ratio : float
            ``c_ext / (2 sqrt(k m))`` (-), >= 0.
        corner_mass : float
            The sprung mass the corner carries (kg), > 0; for a vehicle,
            ``Vehicle.front_mass`` or ``Vehicle.rear_mass`` (or
            :func:`halfcar.corner_masses` before the vehicle exists).
        compression_ratio : float, optional
            ``c_comp / c_ext`` (-), >= 0: 1 a linear damper (default),
            0 the ideal nonlinear damper.
        """
        f = validate.real("frequency", frequency, "Hz", gt=0.0)
        zeta = validate.real("damping_ratio", damping_ratio, "", ge=0.0)
        m = validate.real("corner_mass", corner_mass, "kg", gt=0.0)
        ratio = validate.real("compression_ratio", compression_ratio, "", ge=0.0)
        k = m * (2.0 * math.pi * f) ** 2
        c = zeta * critical_damping(k, m)
        return cls(k, Damper(c, ratio * c))

    def frequency(self, corner_mass: float) -> float:
        """Undamped frequency (Hz) of this suspension carrying ``corner_mass`` (kg)."""
        return math.sqrt(self.stiffness / corner_mass) / (2.0 * math.pi)

    def damping_ratio(self, corner_mass: float) -> float:
        """Extension damping ratio (-) on ``corner_mass`` (kg)."""
        return self.damper.extension / critical_damping(self.stiffness, corner_mass)
