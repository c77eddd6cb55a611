"""Bump stops: extra stiffness beyond a suspension travel."""

from dataclasses import dataclass

from halfcar.base import validate


@dataclass(frozen=True)
class BumpStop:
    """Extra stiffness beyond a suspension travel (a piecewise-linear spring).

    Acts on the suspension deflection ``d`` (m, > 0 extended from static):
    in compression past ``-compression_travel`` it adds
    ``stiffness (d + compression_travel)``; in extension past
    ``extension_travel`` (if given) ``extension_stiffness (d - extension_travel)``.

    Parameters
    ----------
    compression_travel : float
        Free travel in compression from static (m), > 0.
    stiffness : float
        Bump-stop rate (N/m), > 0.
    extension_travel : float, optional
        Free travel in extension from static (m), > 0 (None: no rebound stop).
    extension_stiffness : float, optional
        Rebound-stop rate (N/m), > 0 (default: ``stiffness``).
    """

    compression_travel: float
    stiffness: float
    extension_travel: float = None
    extension_stiffness: float = None

    def __post_init__(self):
        object.__setattr__(self, "compression_travel", validate.real(
            "BumpStop.compression_travel", self.compression_travel, "m", gt=0.0))
        object.__setattr__(self, "stiffness", validate.real(
            "BumpStop.stiffness", self.stiffness, "N/m", gt=0.0))
        if self.extension_travel is not None:
            object.__setattr__(self, "extension_travel", validate.real(
                "BumpStop.extension_travel", self.extension_travel, "m", gt=0.0))
            rate = self.stiffness if self.extension_stiffness is None else self.extension_stiffness
            object.__setattr__(self, "extension_stiffness", validate.real(
                "BumpStop.extension_stiffness", rate, "N/m", gt=0.0))
