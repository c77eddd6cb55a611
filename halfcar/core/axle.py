"""The exact step response of one uncoupled axle, in closed form.

When the 2-DOF car's mass matrix is diagonal (``r^2 = a1 a2``, a dynamic
index of 1), each axle's body heave is a one-mass oscillator on its own
spring and damper: ``m x'' + c(w) w + k (x - y) = 0`` with ``w = x' - y'``.
After a road step of height ``h`` the road stands still, so ``w = x'`` and
the bilinear damper switches exactly where the heave has an extremum. The
motion is then a chain of *half-cycles*, each a damped oscillation of one
regime (extension while rising, compression while falling):

* the step itself is an impulse: ``x'(0+) = c h / m`` with the compression
  coefficient for a step up (the ideal damper passes none), the extension
  one for a step down;
* the first half-cycle, from ``u = x - h = -h`` at that velocity, ends at
  the first zero of ``x'`` (an ``atan2``);
* every later one starts at rest at an extremum ``u_k`` and lasts exactly
  half a damped period, ``pi / omega_d``, ending at
  ``u_{k+1} = -u_k exp(-sigma pi / omega_d)``.

So the switch times and the peaks follow from closed forms, with no root
finding and no series. Each half-cycle is stored as ``u(tau) = Re(C e^(z tau))``
(``z = -sigma + i omega_d``, ``tau`` from its start), the form
:mod:`halfcar.core.axle_pair` integrates exactly. Only underdamped regimes
(``zeta < 1`` in both directions) are held here; the caller sends any
other car to the general integrator.

Table layout (``seg``, shape (n_max, N_COLUMNS)): row 0 is the rest before
the input (``u = -h``, ``z = 0``; its start is never used); row ``k >= 1``
is the ``k``-th half-cycle, from local time ``seg[k, START]`` (s, from the
axle's input) to the next row's start; the last row runs on for ever. The
``k``-th extremum of the heave (``k >= 1``) ends row ``k``: at
``seg[k + 1, START]``, heave ``h + seg[k + 1, C_RE]``, a maximum when
``seg[k, DIRECTION] > 0``.
"""

import math

import numpy as np

from .jit import jit
from .metrics import _lobe, _start_side

START, C_RE, C_IM, Z_RE, Z_IM, DIRECTION = range(6)
N_COLUMNS = 6


@jit(always_inline=True)
def _regime(inv_mass, stiffness, damping):
    """``(sigma, omega_d)`` (1/s, rad/s) of a regime of damping ``damping`` (N s/m)."""
    omega2 = stiffness * inv_mass
    sigma = 0.5 * damping * inv_mass
    omega = math.sqrt(omega2)
    # (omega - sigma)(omega + sigma): no cancellation in omega^2 - sigma^2.
    return sigma, math.sqrt((omega - sigma) * (omega + sigma))


@jit(entry=True)
def step_segments(inv_mass, stiffness, c_ext, c_comp, height, horizon, seg):
    """Fill ``seg`` with the half-cycles of one axle's response to a road
    step of ``height`` (m, != 0) until local time ``horizon`` (s) is covered.

    Parameters
    ----------
    inv_mass : float
        1 / corner mass (1/kg).
    stiffness : float
        Spring rate (N/m).
    c_ext, c_comp : float
        Damping in extension and compression (N s/m); both regimes
        underdamped (``c < 2 sqrt(k m)``).
    height : float
        The step (m).
    horizon : float
        Local time (s) the rows must cover.
    seg : ndarray, shape (n_max, N_COLUMNS)
        Written: the rows (module docstring).

    Returns
    -------
    int
        Rows written (the rest row included), or -1 if ``seg`` is too short.
    """
    n_max = seg.shape[0]
    seg[0, START] = -np.inf
    seg[0, C_RE] = -height
    seg[0, C_IM] = 0.0
    seg[0, Z_RE] = 0.0
    seg[0, Z_IM] = 0.0
    seg[0, DIRECTION] = 0.0
    # The jump: the damper passes c h in the direction the step compresses it.
    jump = c_comp * height if height > 0.0 else c_ext * height
    u0 = -height
    v0 = jump * inv_mass
    t = 0.0
    n = 1
    first = True
    going = True
    while going:
        if n >= n_max:
            n = -1
            going = False
        else:
            direction = 1.0 if v0 > 0.0 or (v0 == 0.0 and u0 < 0.0) else -1.0
            sigma, omega_d = _regime(inv_mass, stiffness, c_ext if direction > 0.0 else c_comp)
            b = (v0 + sigma * u0) / omega_d
            seg[n, START] = t
            seg[n, C_RE] = u0
            seg[n, C_IM] = -b
            seg[n, Z_RE] = -sigma
            seg[n, Z_IM] = omega_d
            seg[n, DIRECTION] = direction
            n += 1
            if first:
                # x' = e^(-sigma tau) (v0 cos - K sin)(omega_d tau): its first zero.
                k = (sigma * v0 + stiffness * inv_mass * u0) / omega_d
                theta = 0.5 * math.pi - math.atan2(direction * k, direction * v0)
                u_end = math.exp(-sigma * theta / omega_d) * (u0 * math.cos(theta)
                                                               + b * math.sin(theta))
                first = False
            else:
                # From rest at an extremum: half a damped period, exactly.
                theta = math.pi
                u_end = -u0 * math.exp(-sigma * math.pi / omega_d)
            t_end = t + theta / omega_d
            if t_end > horizon:
                going = False  # this row covers the horizon
            elif u_end == 0.0:
                # The amplitude underflowed: at rest on the new level for good.
                going = False
                if n >= n_max:
                    n = -1
                else:
                    seg[n, START] = t_end
                    seg[n, C_RE] = 0.0
                    seg[n, C_IM] = 0.0
                    seg[n, Z_RE] = 0.0
                    seg[n, Z_IM] = 0.0
                    seg[n, DIRECTION] = 0.0
                    n += 1
            else:
                t = t_end
                u0 = u_end
                v0 = 0.0
    return n


@jit(always_inline=True)
def third_peak(seg, n, height, band, horizon):
    """The third peak of one axle's heave among its extrema up to local time
    ``horizon`` (s), by the lobe rule of :func:`halfcar.core.metrics.count_peak`
    about the final level ``height`` (m) with hysteresis ``band`` (m).

    Returns ``(count, time, heave)``: the lobes counted (up to 4; the
    count a metrics run keeps), and the local time (s) and heave (m) of the
    third peak (NaN when ``count < 3``).
    """
    count = 0.0
    last = 0.0
    side = _start_side(0.0, height, band)  # at rest on the old level at the input
    time = np.nan
    heave = np.nan
    k = 1
    while k + 1 < n and count < 4.0 and seg[k + 1, START] <= horizon:
        value = height + seg[k + 1, C_RE]
        kind = 1 if seg[k, DIRECTION] > 0.0 else -1
        count, last, side, counted = _lobe(count, last, side, value, kind, height, band)
        if counted > 0 and count == 3.0:
            time = seg[k + 1, START]
            heave = value
        k += 1
    seg.shape  # noqa: B018 -- seg lives to the exit (see metrics.complete)
    return count, time, heave
