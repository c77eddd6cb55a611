"""The paper's analytic flat-ride design chart (docs/metrics.md §5, paper §6).

Decoupled corner (``r^2 = a1 a2``), ideal nonlinear damper (no damping in
compression), unit step from rest. Each half-cycle is linear: extension
damped (``zeta``, ``wd = w sqrt(1 - zeta^2)``), compression undamped. The
flat ride makes front and rear reach their third peak together with equal
heights: ``zeta2 = zeta1`` and ``C(zeta)/w1 = tau + C(zeta)/w2``, with
``C(zeta) = pi (1 + 2 / sqrt(1 - zeta^2))``.

All functions broadcast over numpy arrays.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike


#: Olley's rule: the front ride frequency about 0.8 of the rear's.
OLLEY_FREQUENCY_RATIO = 0.8


def _zeta(zeta):
    z = np.asarray(zeta, dtype=float)
    if np.any(~np.isfinite(z)) or np.any((z <= 0.0) | (z >= 1.0)):
        bad = z[~((z > 0.0) & (z < 1.0))].flat[0]
        raise ValueError(f"zeta = {float(bad)!r}: the chart needs an underdamped "
                         "front, 0 < zeta < 1 (no peaks otherwise)")
    return z


def _positive(name, value, unit):
    x = np.asarray(value, dtype=float)
    if np.any(~np.isfinite(x)) or np.any(x <= 0.0):
        bad = x[~(np.isfinite(x) & (x > 0.0))].flat[0]
        raise ValueError(f"{name} = {float(bad)!r} {unit}: must be a finite number > 0 ({unit})")
    return x


def _tau(tau):
    tau = np.asarray(tau, dtype=float)
    if np.any(~np.isfinite(tau)) or np.any(tau < 0.0):
        bad = tau[~(np.isfinite(tau) & (tau >= 0.0))].flat[0]
        raise ValueError(f"tau = {float(bad)!r} s: must be a finite number >= 0 (s)")
    return tau


def _epsilon(epsilon):
    eps = np.asarray(epsilon, dtype=float)
    if np.any(~((eps > 0.0) & (eps < 1.0))):
        bad = eps[~((eps > 0.0) & (eps < 1.0))].flat[0]
        raise ValueError(f"epsilon = {float(bad)!r}: must be in (0, 1) (a1 / l, -)")
    return eps


def third_peak_constant(zeta: ArrayLike) -> np.ndarray | float:
    """``C(zeta) = pi (1 + 2 / sqrt(1 - zeta^2))``: third peak at ``C / w`` (-)."""
    z = _zeta(zeta)
    return np.pi * (1.0 + 2.0 / np.sqrt(1.0 - z * z))


def peak_times(zeta: ArrayLike, frequency: ArrayLike) -> np.ndarray | float:
    """First three peak times (s) of the ideal-damper corner after a step.

    Parameters
    ----------
    zeta : float or ndarray
        Extension damping ratio, 0 < zeta < 1.
    frequency : float or ndarray
        Undamped corner frequency (Hz).

    Returns
    -------
    ndarray, shape (..., 3)
        ``pi/wd``, ``pi/wd + pi/w``, ``2 pi/wd + pi/w``.
    """
    z = _zeta(zeta)
    w = 2.0 * np.pi * _positive("frequency", frequency, "Hz")
    wd = w * np.sqrt(1.0 - z * z)
    return np.stack([np.pi / wd, np.pi / wd + np.pi / w,
                     2.0 * np.pi / wd + np.pi / w], axis=-1)


def peak_heights(zeta: ArrayLike) -> np.ndarray | float:
    """First three peak heights per unit step: ``1 + V, 1 - V, 1 + V^2`` (-).

    ``V = exp(-pi zeta / sqrt(1 - zeta^2))``; shape (..., 3).
    """
    z = _zeta(zeta)
    v = np.exp(-np.pi * z / np.sqrt(1.0 - z * z))
    return np.stack([1.0 + v, 1.0 - v, 1.0 + v * v], axis=-1)


def stiffness_ratio(tau: ArrayLike, epsilon: ArrayLike, zeta: ArrayLike,
                    f1: ArrayLike) -> np.ndarray | float:
    """Rear/front stiffness ratio ``k = k2/k1`` for a flat ride (-).

    ``k = eps/(1 - eps) / (1 - tau w1 / C(zeta))^2``; NaN where no flat ride
    exists (``tau >= C(zeta) / w1``: below :func:`min_speed`).

    Parameters
    ----------
    tau : float or ndarray
        Wheelbase delay ``l / v`` (s), >= 0.
    epsilon : float or ndarray
        Mass distribution ``a1 / l`` (-), 0 < eps < 1.
    zeta : float or ndarray
        Front (= rear) extension damping ratio, 0 < zeta < 1.
    f1 : float or ndarray
        Uncoupled front corner frequency (Hz), > 0.
    """
    tau = _tau(tau)
    eps = _epsilon(epsilon)
    w1 = 2.0 * np.pi * _positive("f1", f1, "Hz")
    lag = 1.0 - tau * w1 / third_peak_constant(zeta)
    with np.errstate(divide="ignore", invalid="ignore"):
        k = eps / (1.0 - eps) / lag ** 2
    return np.where(lag > 0.0, k, np.nan)[()]


def olley_stiffness_ratio(epsilon: ArrayLike, frequency_ratio: float = OLLEY_FREQUENCY_RATIO
                          ) -> np.ndarray | float:
    """Rear/front stiffness ratio of Olley's rule (-).

    With corner masses in the ratio ``m2/m1 = eps/(1 - eps)`` and the front
    frequency ``frequency_ratio`` times the rear's, ``k2/k1 = m2 w2^2 /
    (m1 w1^2) = eps/(1 - eps) / frequency_ratio^2``.

    Parameters
    ----------
    epsilon : float or ndarray
        Mass distribution ``a1 / l`` (-), 0 < eps < 1.
    frequency_ratio : float
        Front over rear ride frequency (-), > 0 (Olley: 0.8).
    """
    eps = _epsilon(epsilon)
    ratio = _positive("frequency_ratio", frequency_ratio, "-")
    return (eps / (1.0 - eps) / ratio ** 2)[()]


def rear_frequency(tau: ArrayLike, zeta: ArrayLike, f1: ArrayLike) -> np.ndarray | float:
    """Rear corner frequency (Hz) for a flat ride: ``1 / (1/f1 - 2 pi tau / C)``.

    NaN where none exists.
    """
    w1 = 2.0 * np.pi * _positive("f1", f1, "Hz")
    inv = 1.0 / w1 - _tau(tau) / third_peak_constant(zeta)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(inv > 0.0, 1.0 / inv / (2.0 * np.pi), np.nan)[()]


def min_speed(wheelbase: ArrayLike, zeta: ArrayLike, f1: ArrayLike) -> np.ndarray | float:
    """Speed (m/s) below which no flat ride exists: ``l w1 / C(zeta)``."""
    l = _positive("wheelbase", wheelbase, "m")
    w1 = 2.0 * np.pi * _positive("f1", f1, "Hz")
    return (l * w1 / third_peak_constant(zeta))[()]


def flat_speed(k: ArrayLike, wheelbase: ArrayLike, epsilon: ArrayLike, zeta: ArrayLike,
               f1: ArrayLike) -> np.ndarray | float:
    """The speed (m/s) at which a passive ratio ``k = k2/k1`` is flat.

    Inverse of :func:`stiffness_ratio`: ``tau = C (1 - sqrt(eps/((1-eps) k))) / w1``;
    NaN where ``k <= eps / (1 - eps)`` (the rear would need to be no
    faster than the front: flat only at infinite speed or never).
    """
    k = _positive("k", k, "")
    l = _positive("wheelbase", wheelbase, "m")
    eps = _epsilon(epsilon)
    w1 = 2.0 * np.pi * _positive("f1", f1, "Hz")
    tau = third_peak_constant(zeta) * (1.0 - np.sqrt(eps / ((1.0 - eps) * k))) / w1
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(tau > 0.0, l / tau, np.nan)[()]
