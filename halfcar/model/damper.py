"""Suspension dampers: piecewise-linear force laws in relative velocity."""

from dataclasses import dataclass

import numpy as np

from halfcar.base import validate


@dataclass(frozen=True)
class Damper:
    """A bilinear damper: force ``c w`` with ``c`` set by the direction of ``w``.

    ``w = x' - y'`` is the damper's relative velocity (m/s): ``w > 0`` is
    extension (rebound), ``w < 0`` compression (bump).

    Parameters
    ----------
    extension : float
        Damping coefficient in extension (N s/m), >= 0.
    compression : float
        Damping coefficient in compression (N s/m), >= 0.
    """

    extension: float
    compression: float

    def __post_init__(self):
        object.__setattr__(self, "extension", validate.real(
            "Damper.extension", self.extension, "N s/m", ge=0.0))
        object.__setattr__(self, "compression", validate.real(
            "Damper.compression", self.compression, "N s/m", ge=0.0))

    @classmethod
    def linear(cls, c: float) -> "Damper":
        """The same coefficient ``c`` (N s/m) in both directions."""
        c = validate.real("Damper.linear(c)", c, "N s/m", ge=0.0)
        return cls(c, c)

    @classmethod
    def ideal(cls, c: float) -> "Damper":
        """The paper's ideal nonlinear damper: ``c`` (N s/m) in extension only."""
        return cls(validate.real("Damper.ideal(c)", c, "N s/m", ge=0.0), 0.0)

    @classmethod
    def bilinear(cls, extension: float, compression: float) -> "Damper":
        """Different coefficients (N s/m) in extension and compression."""
        return cls(extension, compression)

    @property
    def is_linear(self):
        """True when both directions have the same coefficient (no switching)."""
        return self.extension == self.compression

    @property
    def kind(self):
        """``"linear"``, ``"ideal"`` (no compression damping) or ``"bilinear"``."""
        if self.is_linear:
            return "linear"
        if self.compression == 0.0:
            return "ideal"
        return "bilinear"

    def force(self, velocity):
        """Damper force (N, resisting: positive in extension) at ``velocity`` (m/s).

        Parameters
        ----------
        velocity : float or ndarray
            Relative velocity ``w`` (m/s), any shape.
        """
        w = np.asarray(velocity, dtype=float)
        return np.where(w > 0.0, self.extension, self.compression) * w

    def segments(self):
        """The force law as segments ``F = c_b w + f_b`` between knees.

        Returns ``(knees, slopes, offsets)``: knee velocities (m/s, increasing,
        ``len(slopes) - 1`` of them) and per segment the slope (N s/m) and
        offset (N), from the most compressive segment to the most extensive.
        """
        if self.is_linear:
            return (), (self.extension,), (0.0,)
        return (0.0,), (self.compression, self.extension), (0.0, 0.0)


@dataclass(frozen=True)
class MultiSlopeDamper:
    """A damper whose force is piecewise linear in velocity, with knees.

    Digressive dampers (as used in industry) have a steep low-speed slope and
    a shallower one past a knee (the blow-off). The force is continuous and
    zero at rest; each direction has its own slopes and knees.

    Parameters
    ----------
    extension_slopes : sequence of float
        N s/m, from ``w = 0`` outwards; each >= 0.
    extension_knees : sequence of float
        m/s, increasing, > 0; one fewer than the slopes.
    compression_slopes : sequence of float
        N s/m, from ``w = 0`` outwards (towards more compression); each >= 0.
    compression_knees : sequence of float
        Speeds (m/s, > 0, increasing) of the knees in compression, i.e. at
        ``w = -knee``; one fewer than the slopes.
    """

    extension_slopes: tuple
    extension_knees: tuple
    compression_slopes: tuple
    compression_knees: tuple

    def __post_init__(self):
        for side in ("extension", "compression"):
            slopes = tuple(validate.real(f"MultiSlopeDamper.{side}_slopes[{i}]", c, "N s/m", ge=0.0)
                           for i, c in enumerate(getattr(self, f"{side}_slopes")))
            knees = tuple(validate.real(f"MultiSlopeDamper.{side}_knees[{i}]", v, "m/s", gt=0.0)
                          for i, v in enumerate(getattr(self, f"{side}_knees")))
            if not slopes:
                raise ValueError(f"MultiSlopeDamper.{side}_slopes: needs at least one slope (N s/m)")
            if len(knees) != len(slopes) - 1:
                raise ValueError(
                    f"MultiSlopeDamper.{side}_knees: {len(knees)} knees for {len(slopes)} "
                    f"slopes; give one fewer knee (m/s) than slopes")
            if any(b <= a for a, b in zip(knees, knees[1:])):
                raise ValueError(f"MultiSlopeDamper.{side}_knees = {knees}: must increase (m/s)")
            object.__setattr__(self, f"{side}_slopes", slopes)
            object.__setattr__(self, f"{side}_knees", knees)

    @property
    def extension(self):
        """Low-speed extension coefficient (N s/m) (for damping ratios)."""
        return self.extension_slopes[0]

    @property
    def compression(self):
        """Low-speed compression coefficient (N s/m)."""
        return self.compression_slopes[0]

    is_linear = False
    kind = "multi-slope"

    def segments(self):
        """As :meth:`Damper.segments`."""
        knees, slopes, offsets = [], [], []
        # Compression, outermost first: F continuous, F(0) = 0.
        comp_knees = [-k for k in self.compression_knees]          # decreasing
        f_at, w_at = 0.0, 0.0
        comp = []
        for i, c in enumerate(self.compression_slopes):
            comp.append((c, f_at - c * w_at))
            if i < len(comp_knees):
                f_at += c * (comp_knees[i] - w_at)
                w_at = comp_knees[i]
        for c, f in reversed(comp):
            slopes.append(c)
            offsets.append(f)
        knees.extend(reversed(comp_knees))
        knees.append(0.0)
        f_at, w_at = 0.0, 0.0
        for i, c in enumerate(self.extension_slopes):
            slopes.append(c)
            offsets.append(f_at - c * w_at)
            if i < len(self.extension_knees):
                f_at += c * (self.extension_knees[i] - w_at)
                w_at = self.extension_knees[i]
        knees.extend(self.extension_knees)
        return tuple(knees), tuple(slopes), tuple(offsets)

    def force(self, velocity):
        """Damper force (N) at relative velocity ``velocity`` (m/s, any shape)."""
        w = np.asarray(velocity, dtype=float)
        knees, slopes, offsets = self.segments()
        i = np.searchsorted(np.asarray(knees), w, side="right")
        return np.asarray(slopes)[i] * w + np.asarray(offsets)[i]
