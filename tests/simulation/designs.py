"""Random valid designs: plain numbers first, then the halfcar objects and the
oracle's inputs built from them separately (the oracle never sees halfcar's).

Every kind of car halfcar accepts: 2-DOF and 4-DOF, the dynamic index exactly
1 (decoupled, the rear at rest until its input) and not, every damper kind
(linear, bilinear, ideal, multi-slope), zero damping, bump stops with and
without a rebound stop, tyre damping; roads: steps up and down, ramps,
bumps, ISO 8608 random roads and profiles with jumps.
"""

import math
from dataclasses import dataclass

import numpy as np

import halfcar as hc
from halfcar.standards.iso8608 import random_profile

from ..oracles.pitch_plane import Corner, DamperLaw


@dataclass
class Design:
    """One random design: the numbers, and what each side is built from them."""

    m: float
    a1: float
    a2: float
    di: float
    corners: list       # per axle: dict(k, knees, slopes, wheel, stop)
    road_kind: str
    road: object        # the halfcar Road
    points: tuple       # the oracle's (distance, height), built independently
    speed: float
    duration: float
    steps: int

    @property
    def dt(self):
        return self.duration / self.steps

    @property
    def height(self):
        return float(np.max(np.abs(self.points[1])))

    def vehicle(self):
        return hc.Vehicle(self.m, self.a1, self.a2, *(_suspension(c) for c in self.corners),
                          dynamic_index=self.di)

    def oracle_corners(self):
        return [Corner(c["k"], DamperLaw(c["knees"], c["slopes"]), c["wheel"], c["stop"])
                for c in self.corners]


def _suspension(c):
    knees, slopes = c["knees"], c["slopes"]
    if len(slopes) == 1:
        damper = hc.Damper.linear(slopes[0])
    elif knees == (0.0,):
        damper = hc.Damper(slopes[1], slopes[0])
    else:
        i0 = knees.index(0.0)
        damper = hc.MultiSlopeDamper(
            extension_slopes=slopes[i0 + 1:], extension_knees=knees[i0 + 1:],
            compression_slopes=tuple(reversed(slopes[:i0 + 1])),
            compression_knees=tuple(-k for k in reversed(knees[:i0])))
    wheel = hc.Wheel(*c["wheel"]) if c["wheel"] else None
    stop = hc.BumpStop(*c["stop"]) if c["stop"] else None
    return hc.Suspension(c["k"], damper, wheel=wheel, bump_stop=stop)


def _damper(rng, c):
    """Knees (m/s, with 0 where the law bends at rest) and slopes (N s/m),
    most compressive first."""
    kind = rng.choice(["linear", "bilinear", "ideal", "multi-slope"])
    if kind == "linear":
        return (), (c,)
    if kind == "ideal":
        return (0.0,), (0.0, c)
    if kind == "bilinear":
        return (0.0,), (c * rng.uniform(0.05, 0.95), c)
    n_ext, n_comp = rng.integers(1, 4), rng.integers(1, 4)
    ext_knees = tuple(np.sort(rng.uniform(0.02, 0.6, n_ext - 1)))
    comp_knees = tuple(np.sort(rng.uniform(0.02, 0.6, n_comp - 1)))
    ext = tuple(c * rng.uniform(0.0, 1.5, n_ext))
    comp = tuple(c * rng.uniform(0.0, 1.0, n_comp))
    knees = tuple(-k for k in reversed(comp_knees)) + (0.0,) + ext_knees
    return knees, tuple(reversed(comp)) + ext


def _road(rng, kind):
    height = rng.choice([-1.0, 1.0]) * rng.uniform(0.005, 0.12)
    at = rng.uniform(0.0, 2.0)
    if kind == "step":
        return hc.Step(height, at=at), (np.array([at, at]), np.array([0.0, height]))
    if kind == "ramp":
        length = rng.uniform(0.05, 3.0)
        return (hc.Ramp(height, length, at=at),
                (np.array([at, at + length]), np.array([0.0, height])))
    if kind == "bump":
        length, n = rng.uniform(0.1, 3.0), int(rng.integers(4, 64))
        x = np.linspace(0.0, 1.0, n + 1)
        h = 0.5 * height * (1.0 - np.cos(2.0 * math.pi * x))
        h[0] = h[-1] = 0.0
        return hc.Bump(height, length, at=at, segments=n), (at + length * x, h)
    if kind == "iso8608":
        spacing = rng.uniform(0.1, 0.5)
        # The band stays below the spacing's Nyquist wavenumber.
        road = random_profile(rng.choice(list("ABCDE")), rng.uniform(5.0, 40.0),
                              int(rng.integers(0, 2**31)), spacing=spacing,
                              band=(0.011, min(2.83, 0.45 / spacing)))
        return road, road.points()
    # A profile with random points, some of them jumps.
    n = int(rng.integers(2, 10))
    s = np.sort(rng.uniform(0.0, 6.0, n))
    jumps = rng.random(n) < 0.3
    s = np.repeat(s, np.where(jumps, 2, 1))
    h = rng.uniform(-0.08, 0.08, s.size)
    return hc.Profile(s, h), (s, h)


def random_design(seed, kind=None, wheels=None, max_duration=4.0):
    """A random valid design from ``seed`` (optionally of one road kind,
    with or without wheels)."""
    rng = np.random.default_rng(seed)
    m = rng.uniform(600.0, 3000.0)
    a1, a2 = rng.uniform(0.8, 2.0, 2)
    di = 1.0 if rng.random() < 0.4 else rng.uniform(0.5, 1.6)
    if wheels is None:
        wheels = rng.random() < 0.5
    l = a1 + a2
    corners = []
    for corner_mass in (m * a2 / l, m * a1 / l):
        k = corner_mass * (2.0 * math.pi * rng.uniform(0.6, 2.5)) ** 2
        zeta = 0.0 if rng.random() < 0.1 else rng.uniform(0.0, 0.95)
        knees, slopes = _damper(rng, 2.0 * zeta * math.sqrt(k * corner_mass))
        wheel = None
        if wheels:
            ct = 0.0 if rng.random() < 0.4 else rng.uniform(0.0, 800.0)
            wheel = (rng.uniform(15.0, 80.0), rng.uniform(8e4, 6e5), ct)
        stop = None
        if rng.random() < 0.3:
            rebound = rng.random() < 0.5
            stop = (rng.uniform(0.005, 0.1), k * rng.uniform(0.5, 20.0),
                    rng.uniform(0.01, 0.15) if rebound else None,
                    k * rng.uniform(0.5, 20.0) if rebound else None)
        corners.append(dict(k=k, knees=knees, slopes=slopes, wheel=wheel, stop=stop))
    if kind is None:
        kind = rng.choice(["step", "ramp", "bump", "iso8608", "profile"])
    road, points = _road(rng, kind)
    duration = rng.uniform(0.5, max_duration)
    steps = int(rng.integers(10, 4000))
    return Design(m, a1, a2, di, corners, kind, road, points, rng.uniform(1.0, 40.0),
                  duration, steps)
