"""Wheels: an unsprung mass on a push-only tyre."""

import math
from dataclasses import dataclass

from halfcar.base import validate

#: Standard gravity (m/s^2), for the static tyre loads.
STANDARD_GRAVITY = 9.80665


@dataclass(frozen=True)
class Wheel:
    """An unsprung mass on a tyre that pushes only.

    Parameters
    ----------
    mass : float
        Unsprung mass (kg), > 0.
    tire_stiffness : float
        Tyre radial stiffness (N/m), > 0.
    tire_damping : float, optional
        Tyre damping (N s/m), >= 0.
    """

    mass: float
    tire_stiffness: float
    tire_damping: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "mass", validate.real("Wheel.mass", self.mass, "kg", gt=0.0))
        object.__setattr__(self, "tire_stiffness", validate.real(
            "Wheel.tire_stiffness", self.tire_stiffness, "N/m", gt=0.0))
        object.__setattr__(self, "tire_damping", validate.real(
            "Wheel.tire_damping", self.tire_damping, "N s/m", ge=0.0))

    def hop_frequency(self, suspension_stiffness):
        """Wheel-hop frequency ``sqrt((k + kt) / mu) / 2 pi`` (Hz)."""
        return math.sqrt((suspension_stiffness + self.tire_stiffness) / self.mass) / (2 * math.pi)
