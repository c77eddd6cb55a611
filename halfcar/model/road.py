"""Road profiles in travelled distance, and their schedule in time per axle.

Every road is a piecewise-linear height ``h(s)`` over travelled distance
``s`` (m): linear between points, a jump where a distance repeats, constant
before the first point and after the last. The front wheel sees
``y1(t) = h(v t)``, the rear ``y2(t) = h(v t - l)``.
"""

import abc
import math
from dataclasses import dataclass, field

import numpy as np

from halfcar.base import validate


#: Steepest road slope allowed (m/m): steeper is a jump, and should be one
#: (repeat the distance), not a rise over a vanishing length.
MAX_SLOPE = 1e6


#: Largest road height (m): a road, not a mountain (products of heights with
#: stiffnesses must stay far inside float64).
MAX_HEIGHT = 1e4


def check_slopes(name, distance, height):
    """Refuse a profile higher than :data:`MAX_HEIGHT` or whose slopes leave
    float64 or exceed :data:`MAX_SLOPE`."""
    height = np.asarray(height, dtype=float)
    high = np.flatnonzero(np.abs(height) > MAX_HEIGHT)
    if high.size:
        i = int(high[0])
        raise ValueError(f"{name}: height {float(height[i]):.6g} m at distance "
                         f"{float(distance[i]):.6g} m: allowed within +-{MAX_HEIGHT:g} m")
    run = np.diff(distance)
    rise = np.diff(height)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        slope = np.where(run > 0.0, rise / np.where(run > 0.0, run, 1.0), 0.0)
    bad = np.flatnonzero(~np.isfinite(slope) | (np.abs(slope) > MAX_SLOPE))
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{name}: a rise of {float(rise[i]):.6g} m over {float(run[i]):.6g} m at distance "
            f"{float(distance[i]):.6g} m: steeper than {MAX_SLOPE:.0e} m/m (allowed: a "
            "finite slope up to that; a step is a jump, a distance given twice)")


class Road(abc.ABC):
    """Base of all road profiles: subclasses give :meth:`points`."""

    @abc.abstractmethod
    def points(self):
        """Profile points ``(distance (m), height (m))``, arrays of shape (P,)."""

    @property
    def reference_height(self):
        """The height (m) metrics are normalised by: the largest ``|h|``."""
        return float(np.max(np.abs(self.points()[1])))

    @property
    def final_height(self):
        """The height (m) the road ends at (and stays at after its last point):
        the level a step response settles to, about which peaks are counted."""
        return float(self.points()[1][-1])

    @property
    def start(self):
        """Distance (m) of the first change of the road (where it departs from its start height)."""
        s, h = self.points()
        changed = np.flatnonzero(h != h[0])
        return float(s[max(changed[0] - 1, 0)]) if changed.size else float(s[0])

    def height_at(self, distance):
        """Height (m) at ``distance`` (m, any shape), right-continuous at jumps."""
        s, h = self.points()
        x = np.asarray(distance, dtype=float)
        # Right-continuous: at a repeated distance take the last height.
        idx = np.searchsorted(s, x, side="right")
        out = np.interp(x, s, h)
        at_jump = (idx > 0) & (idx < len(s) + 1)
        last = np.clip(idx - 1, 0, len(s) - 1)
        exact = at_jump & (s[last] == x)
        return np.where(exact, h[last], out)


def profile_breakpoints(distance, height):
    """Unique breakpoints of a profile: distance, left height, right height,
    slope after (m/m), slope before (m/m)."""
    keys, first = np.unique(distance, return_index=True)
    last = np.r_[first[1:] - 1, len(distance) - 1]
    left = height[first]
    right = height[last]
    slope_after = np.zeros(len(keys))
    if len(keys) > 1:
        slope_after[:-1] = (left[1:] - right[:-1]) / np.diff(keys)
    slope_before = np.r_[0.0, slope_after[:-1]]
    return keys, left, right, slope_after, slope_before


@dataclass(frozen=True, eq=False)
class Profile(Road):
    """A measured or designed profile, linearly interpolated.

    Parameters
    ----------
    distance : array_like, shape (P,)
        Travelled distance of each point (m), nondecreasing; a distance given
        twice is a jump (left height first).
    height : array_like, shape (P,)
        Road height (m).
    """

    distance: np.ndarray
    height: np.ndarray

    def __post_init__(self):
        s = validate.real_array("Profile.distance", self.distance, "m")
        h = validate.real_array("Profile.height", self.height, "m")
        if s.size == 0:
            raise ValueError("Profile.distance: needs at least one point (m)")
        if s.shape != h.shape:
            raise ValueError(
                f"Profile: distance has {s.size} points but height has {h.size}")
        steps = np.diff(s)
        if np.any(steps < 0.0):
            i = int(np.flatnonzero(steps < 0.0)[0]) + 1
            raise ValueError(
                f"Profile.distance[{i}] = {float(s[i])!r} m: distances must be "
                f"nondecreasing (previous {float(s[i - 1])!r} m)")
        if s.size > 2 and np.any((steps[1:] == 0.0) & (steps[:-1] == 0.0)):
            i = int(np.flatnonzero((steps[1:] == 0.0) & (steps[:-1] == 0.0))[0]) + 2
            raise ValueError(
                f"Profile.distance[{i}] = {float(s[i])!r} m: a distance may repeat "
                "only once (one jump, left height then right height)")
        check_slopes("Profile", s, h)
        object.__setattr__(self, "distance", s)
        object.__setattr__(self, "height", h)

    def points(self):
        return self.distance, self.height

    def __eq__(self, other):
        return (type(other) is type(self)
                and np.array_equal(self.distance, other.distance)
                and np.array_equal(self.height, other.height))

    def __hash__(self):
        return hash((self.distance.tobytes(), self.height.tobytes()))


@dataclass(frozen=True)
class Step(Road):
    """An ideal step of ``height`` (m, up > 0) at distance ``at`` (m)."""

    height: float
    at: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "height", validate.real("Step.height", self.height, "m",
                                                      ge=-MAX_HEIGHT, le=MAX_HEIGHT))
        object.__setattr__(self, "at", validate.real("Step.at", self.at, "m"))

    def points(self):
        return np.array([self.at, self.at]), np.array([0.0, self.height])


@dataclass(frozen=True)
class Ramp(Road):
    """A linear rise of ``height`` (m) over ``length`` (m) from distance ``at`` (m)."""

    height: float
    length: float
    at: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "height", validate.real("Ramp.height", self.height, "m"))
        object.__setattr__(self, "length", validate.real(
            "Ramp.length", self.length, "m", gt=0.0))
        object.__setattr__(self, "at", validate.real("Ramp.at", self.at, "m"))
        check_slopes("Ramp", *self.points())

    def points(self):
        return (np.array([self.at, self.at + self.length]),
                np.array([0.0, self.height]))


@dataclass(frozen=True)
class Bump(Road):
    """A half-cosine bump ``h (1 - cos(2 pi x / L)) / 2`` over ``0 <= x <= L``.

    Rises from and returns to zero with zero slope at both ends (no impulse).
    Sampled at ``segments`` equal chords; the chord error is at most
    ``h (pi / segments)^2 / 2`` (about 7.5e-5 h at the default 256).

    Parameters
    ----------
    height : float
        Peak height (m).
    length : float
        Length along the road (m), > 0.
    at : float, optional
        Distance where the bump begins (m).
    segments : int, optional
        Number of linear pieces, >= 2.
    """

    height: float
    length: float
    at: float = 0.0
    segments: int = 256

    def __post_init__(self):
        object.__setattr__(self, "height", validate.real("Bump.height", self.height, "m"))
        object.__setattr__(self, "length", validate.real(
            "Bump.length", self.length, "m", gt=0.0))
        object.__setattr__(self, "at", validate.real("Bump.at", self.at, "m"))
        object.__setattr__(self, "segments", validate.integer(
            "Bump.segments", self.segments, ge=2))
        check_slopes("Bump", *self.points())

    def points(self):
        x = np.linspace(0.0, 1.0, self.segments + 1)
        h = 0.5 * self.height * (1.0 - np.cos(2.0 * math.pi * x))
        h[0] = h[-1] = 0.0
        return self.at + self.length * x, h


@dataclass(frozen=True)
class RoadSchedule:
    """A road as the integrator sees it: initial inputs and timed breakpoints.

    Attributes
    ----------
    initial_height, initial_rate : ndarray, shape (2,)
        Front and rear road height (m) and rate (m/s) at ``t = 0-``.
    time : ndarray, shape (S,)
        Breakpoint times (s), nondecreasing, in ``[0, duration]``.
    axle : ndarray of int, shape (S,)
        0 front, 1 rear.
    height, jump, rate : ndarray, shape (S,)
        Height after (m), jump (m), rate after (m/s).
    """

    initial_height: np.ndarray
    initial_rate: np.ndarray
    time: np.ndarray
    axle: np.ndarray
    height: np.ndarray
    jump: np.ndarray
    rate: np.ndarray = field(repr=False)

    def run_tables(self, q0):
        """A run from rest at coordinates ``q0`` (m) on this schedule, as the
        kernel takes it (:class:`halfcar.core.tables.RunTables`)."""
        from halfcar.core.tables import RunTables

        return RunTables(q0, np.zeros_like(q0), self.initial_height, self.initial_rate,
                         self.time, self.axle, self.height, self.jump, self.rate)


def schedule(road, speed, wheelbase, duration):
    """The breakpoints of both axles in time order (docs/method.md §8).

    Parameters
    ----------
    road : Road
    speed : float
        Forward speed (m/s), > 0.
    wheelbase : float
        ``l`` (m): the rear sees the road ``l / speed`` later.
    duration : float
        Last time of interest (s).
    """
    from halfcar.core.schedule import road_schedule

    keys, left, right, slope_after, _ = profile_breakpoints(*road.points())
    with np.errstate(over="ignore", invalid="ignore"):
        steepest = float(np.max(np.abs(slope_after)) * speed) if keys.size else 0.0
        last = float((keys[-1] + wheelbase) / speed) if keys.size else 0.0
    if not (math.isfinite(steepest) and math.isfinite(last)):
        raise ValueError(f"speed = {validate.plain(speed)} m/s: the road's rates or times at "
                         "this speed leave float64 (allowed: a speed that keeps them finite)")
    # Breakpoints closer in time than the integrator's resolution (1e-12 of the
    # run) cannot be told apart: the road would be crossed faster than time
    # itself is resolved.
    gaps = np.diff(keys)
    if gaps.size and duration > 0.0:
        shortest = float(np.min(gaps))
        if shortest / speed < 1e-12 * duration:
            raise ValueError(
                f"speed = {validate.plain(speed)} m/s: the road's shortest segment "
                f"({shortest:.3g} m) is crossed in {shortest / speed:.3g} s, below the time "
                f"resolution of a {duration:g} s run (1e-12 of it); allowed: a slower speed "
                "or a coarser road")
    init_h = np.empty(2)
    init_r = np.empty(2)
    size = 2 * keys.size
    cols = (np.empty(size), np.empty(size, dtype=np.int64), np.empty(size),
            np.empty(size), np.empty(size))
    n = road_schedule(keys, left, right, slope_after, speed, wheelbase, duration,
                      init_h, init_r, *cols)
    cols = [c[:n].copy() for c in cols]
    return RoadSchedule(init_h, init_r, *cols)
