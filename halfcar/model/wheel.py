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
    tyre_stiffness : float
        Tyre radial stiffness (N/m), > 0.
    tyre_damping : float, optional
        Tyre damping (N s/m), >= 0.
    """

    mass: float
    tyre_stiffness: float
    tyre_damping: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "mass", validate.real("Wheel.mass", self.mass, "kg", gt=0.0))
        object.__setattr__(self, "tyre_stiffness", validate.real(
            "Wheel.tyre_stiffness", self.tyre_stiffness, "N/m", gt=0.0))
        object.__setattr__(self, "tyre_damping", validate.real(
            "Wheel.tyre_damping", self.tyre_damping, "N s/m", ge=0.0))

    def hop_frequency(self, suspension_stiffness):
        """Wheel-hop frequency ``sqrt((k + kt) / mu) / 2 pi`` (Hz)."""
        return math.sqrt((suspension_stiffness + self.tyre_stiffness) / self.mass) / (2 * math.pi)
