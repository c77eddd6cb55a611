"""Oracle inputs from first principles: the car's inertia, its road inputs
and its force laws, written from the physics and never taken from halfcar.

A *test oracle* helper only: it never imports halfcar, so that a test which
builds the oracle's inputs here and the car's from the same plain numbers
compares two independent derivations (a wrong pitch inertia, a wrong
wheelbase delay or a wrong damper law in halfcar cannot be handed to the
oracle as well).

Conventions (those of halfcar's documentation: ``halfcar/model/vehicle.py``,
``halfcar/simulation/result.py``): SI, z up, displacements from static
equilibrium. The body of mass ``m`` has its centre of gravity ``a1`` behind
the front axle and ``a2`` ahead of the rear one (``l = a1 + a2``), pitch
inertia ``I = m r^2`` with ``r^2 = DI a1 a2`` (DI the dynamic index). With
``z`` the heave of the centre of gravity and ``theta`` the pitch, positive
nose down, the body heaves ``x1 = z - a1 theta`` at the front axle and
``x2 = z + a2 theta`` at the rear, so ``theta = (x2 - x1) / l``.
"""

import math

import numpy as np

GRAVITY = 9.80665


# ---- inertia ------------------------------------------------------------
def axle_transform(a1, a2):
    """``T`` with ``[x1, x2] = T [z, theta]`` (theta positive nose down)."""
    return np.array([[1.0, -a1], [1.0, a2]])


def body_mass_matrix(m, a1, a2, r2):
    """Mass matrix (kg) in ``q = [x1, x2]``, by the coordinate transformation.

    The kinetic energy ``(m z'^2 + m r2 theta'^2) / 2`` with
    ``[z, theta] = T^-1 q`` is ``q'^T M q' / 2``, so ``M = T^-T diag(m, m r2)
    T^-1`` (computed numerically here, not from a closed form: the closed
    form is what halfcar codes).
    """
    ti = np.linalg.inv(axle_transform(a1, a2))
    return ti.T @ np.diag([m, m * r2]) @ ti


def corner_masses(m, a1, a2):
    """Static shares of the body mass on the front and rear axle (kg):
    moments about each axle, ``m a2 / l`` and ``m a1 / l``."""
    l = a1 + a2
    return m * a2 / l, m * a1 / l


def rigid_body_accelerations(m, a1, a2, r2, force_front, force_rear):
    """Axle accelerations ``[x1'', x2'']`` of the body under upward forces at
    the axles, from Newton and Euler about the centre of gravity:
    ``m z'' = P1 + P2``, ``m r2 theta'' = -a1 P1 + a2 P2`` (theta nose down)."""
    p1 = np.asarray(force_front, float)
    p2 = np.asarray(force_rear, float)
    zdd = (p1 + p2) / m
    thdd = (-a1 * p1 + a2 * p2) / (m * r2)
    return zdd - a1 * thdd, zdd + a2 * thdd


# ---- suspensions ------------------------------------------------------------
def corner_from_ride(frequency, zeta, corner_mass, compression_ratio=1.0):
    """``(k, c_ext, c_comp)`` of a corner with undamped frequency ``frequency``
    (Hz) and extension damping ratio ``zeta`` on ``corner_mass`` (kg):
    ``k = m (2 pi f)^2``, ``c = 2 zeta sqrt(k m)``, ``c_comp = ratio c``."""
    k = corner_mass * (2.0 * math.pi * frequency) ** 2
    c = 2.0 * zeta * math.sqrt(k * corner_mass)
    return k, c, compression_ratio * c


def bilinear_damper_force(w, c_ext, c_comp):
    """Damper force (N, > 0 in extension) at velocity ``w = x' - y'`` (m/s)."""
    w = np.asarray(w, float)
    return np.where(w > 0.0, c_ext * w, c_comp * w)


# ---- roads --------------------------------------------------------------------
def step_profile(height, at=0.0):
    """A step of ``height`` (m) at distance ``at`` (m): a repeated distance."""
    return np.array([at, at]), np.array([0.0, height])


def ramp_profile(height, length, at=0.0):
    """A linear rise of ``height`` (m) over ``length`` (m) from ``at`` (m)."""
    return np.array([at, at + length]), np.array([0.0, height])


def bump_profile(height, length, at=0.0, segments=256):
    """The half-cosine bump ``h (1 - cos(2 pi x / L)) / 2`` sampled at
    ``segments`` equal chords (as halfcar documents its Bump)."""
    x = np.arange(segments + 1) / segments
    h = 0.5 * height * (1.0 - np.cos(2.0 * math.pi * x))
    h[0] = h[-1] = 0.0
    return at + length * x, h


def road_in_time(distance, height, speed, a1, a2):
    """Breakpoints in time of the front and rear road inputs of a profile:
    the front wheel is at distance ``v t``, the rear one ``l = a1 + a2``
    behind it, so the rear sees every point ``l / v`` later."""
    s = np.asarray(distance, float)
    h = np.asarray(height, float)
    return [s / speed, (s + (a1 + a2)) / speed], [h, h]


def road_heights(distance, height, speed, a1, a2, t):
    """Front and rear road height (m) and rate (m/s) at times ``t`` (right
    limits at a jump), shape (T, 2) each, from the profile itself."""
    s = np.asarray(distance, float)
    h = np.asarray(height, float)
    t = np.asarray(t, float)
    out_h, out_r = np.empty((t.size, 2)), np.empty((t.size, 2))
    for axle, offset in enumerate((0.0, a1 + a2)):
        x = speed * t - offset
        # Right limits: the last point at or before x, then the segment after it.
        j = np.searchsorted(s, x, side="right") - 1
        inside = (j >= 0) & (j < s.size - 1)
        jj = np.clip(j, 0, s.size - 2) if s.size > 1 else np.zeros_like(j)
        if s.size > 1:
            run = s[jj + 1] - s[jj]
            slope = np.where(run > 0.0, (h[jj + 1] - h[jj]) / np.where(run > 0, run, 1.0), 0.0)
        else:
            slope = np.zeros_like(x)
        value = np.where(j < 0, h[0], np.where(j >= s.size - 1, h[-1],
                                                h[jj] + slope * (x - s[jj])))
        out_h[:, axle] = value
        out_r[:, axle] = np.where(inside, slope * speed, 0.0)
    return out_h, out_r


# ---- checks on sampled outputs ---------------------------------------------------
def away_from(t, times, reach):
    """Mask of the samples ``t`` farther than ``reach`` (s) from every one of
    ``times`` (switches, road breakpoints): where a central difference of
    half-width ``reach`` spans only smooth motion."""
    t = np.asarray(t, float)
    times = np.asarray(sorted(times), float)
    if times.size == 0:
        return np.ones(t.size, dtype=bool)
    j = np.searchsorted(times, t)
    left = np.abs(t - times[np.clip(j - 1, 0, times.size - 1)])
    right = np.abs(times[np.clip(j, 0, times.size - 1)] - t)
    return np.minimum(left, right) > reach * (1.0 + 1e-9)


def central_difference(values, dt):
    """``(f[i+1] - f[i-1]) / (2 dt)`` at the interior samples, shape (T - 2, ...)."""
    values = np.asarray(values, float)
    return (values[2:] - values[:-2]) / (2.0 * dt)


def second_difference(values, dt):
    """``(f[i+1] - 2 f[i] + f[i-1]) / dt^2`` at the interior samples."""
    values = np.asarray(values, float)
    return (values[2:] - 2.0 * values[1:-1] + values[:-2]) / dt ** 2
