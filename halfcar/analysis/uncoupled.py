"""Sweeps of uncoupled cars over a road step, in closed form.

A 2-DOF car whose mass matrix is diagonal (``r^2 = a1 a2``, dynamic index
1: the design chart's car) is two one-mass oscillators, one per axle. On a
road step the speed only sets when each axle meets the step; the shape of
each axle's response does not depend on it. The kernel
:func:`halfcar.core.sweep.sweep_uncoupled` builds each axle's response once
per design from closed forms (its damper switches exactly at the heave's
extrema, half a damped period apart) and reads every speed's metrics off
it: exact integrals of ``d^2`` and certified extrema of ``d``
(docs/method.md, "Uncoupled sweeps in closed form"). The metrics, flags and
normalisation are those of the general sweep kernel, to round-off
(``tests/analysis/test_uncoupled.py`` holds them to it).

Which designs qualify (:func:`closed_form_reason` says why one does not):
no wheels, no bump stops, bilinear dampers (not multi-slope), an exactly
diagonal mass matrix, both damper regimes of each axle underdamped
(``zeta < 1``), and a :class:`~halfcar.model.road.Step` road at a distance
>= 0. Every other design goes to the general integrator.
"""

import math

import numpy as np

from halfcar.analysis.blocks import block_ranges, run_blocks, thread_count
from halfcar.core import sweep as kernel
from halfcar.model.damper import Damper
from halfcar.model.road import Step

#: How a sweep runs its designs: each the way it can ("auto"), all in the
#: general integrator, or all in closed form (an error if one cannot).
METHODS = ("auto", "integrator", "closed-form")


def closed_form_reason(vehicle, road):
    """Why ``vehicle`` on ``road`` cannot run in closed form, or None if it can."""
    if type(road) is not Step:
        return f"the road is a {type(road).__name__}, not a Step"
    if road.at < 0.0:
        return f"the step is at {road.at:g} m, before the start (< 0 m)"
    if vehicle.has_wheels:
        return "the car has wheels (the 4-DOF car)"
    for axle, susp in (("front", vehicle.front), ("rear", vehicle.rear)):
        if susp.bump_stop is not None:
            return f"the {axle} suspension has a bump stop"
        if type(susp.damper) is not Damper:
            return f"the {axle} damper is {susp.damper.kind}, not bilinear"
    mass = vehicle.mass_matrix
    if mass[0, 1] != 0.0:
        return (f"the mass matrix is not diagonal (dynamic index "
                f"{vehicle.pitch_radius_squared / (vehicle.a1 * vehicle.a2):.6g}, not 1)")
    for i, (axle, susp) in enumerate((("front", vehicle.front), ("rear", vehicle.rear))):
        critical = 2.0 * math.sqrt(susp.stiffness * mass[i, i])
        for name, c in (("extension", susp.damper.extension),
                        ("compression", susp.damper.compression)):
            # (a margin for the kernel's round-off in omega^2 - sigma^2)
            if not c < critical * (1.0 - 1e-9):
                return (f"the {axle} damper's {name} damping ratio is {c / critical:.6g} "
                        "(closed form needs < 1)")
    return None


def _tables(vehicles):
    """The kernel's per-design arrays, shapes (D, 2) and (D,)."""
    inv_mass = np.array([[1.0 / v.mass_matrix[0, 0], 1.0 / v.mass_matrix[1, 1]]
                         for v in vehicles])
    pick = lambda f: np.array([[f(v.front), f(v.rear)] for v in vehicles])
    return dict(inv_mass=inv_mass, stiffness=pick(lambda s: s.stiffness),
                c_ext=pick(lambda s: s.damper.extension),
                c_comp=pick(lambda s: s.damper.compression),
                wheelbase=np.array([v.wheelbase for v in vehicles]))


def run_closed_form(vehicles, road, speeds, duration, event_window, residual_window, band,
                    out, status, flags, progress=None):
    """Run designs that qualify (:func:`closed_form_reason`) in closed form.

    Parameters
    ----------
    vehicles : sequence of Vehicle, length D
    road : Step
    speeds : ndarray, shape (D, S)
        m/s.
    duration, event_window, residual_window : float
        s.
    band : float
        Hysteresis of the peak count (m).
    out : ndarray, shape (D, S, 6)
    status, flags : ndarray of int, shape (D, S)
        Written (as :func:`halfcar.analysis.sweep.run_designs` returns them).
    progress : callable, optional
        Called as ``progress(designs done)`` as blocks finish.
    """
    t = _tables(vehicles)
    speeds = np.ascontiguousarray(speeds, dtype=float)
    # Rows: the half-cycles of the duration (each at least pi / omega long,
    # the first one shorter) and the rest row, with a margin.
    omega = np.sqrt(t["stiffness"] * t["inv_mass"]).max()
    n_rows = int(duration * omega / math.pi) + 8
    h = road.reference_height

    def run_block(lo, hi):
        kernel.sweep_uncoupled(
            t["inv_mass"][lo:hi], t["stiffness"][lo:hi], t["c_ext"][lo:hi],
            t["c_comp"][lo:hi], t["wheelbase"][lo:hi], speeds[lo:hi], road.start, h,
            road.final_height, band, duration, event_window, residual_window, n_rows,
            out[lo:hi], flags[lo:hi], status[lo:hi])
        return hi - lo

    n = len(vehicles)
    n_threads = thread_count(n)
    # A design's speeds cost some 4 us each: blocks of about 10 ms.
    block = max(1, min(256, n // (8 * n_threads), 2500 // speeds.shape[1] + 1))
    done = 0
    for count in run_blocks(run_block, block_ranges(n, block), n_threads):
        done += count
        if progress is not None:
            progress(done)
