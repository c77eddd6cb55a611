"""The switching elements of a car, each a piecewise-affine force law.

An element acts on a relative coordinate ``d = a . q + b . y`` (coordinates
``q``, road inputs ``y``) with the force ``f = k d + c d' + f0`` of its current
branch; the branches are separated by guards, affine functions of the
augmented state ``z = [q, q', y, y', 1]`` that are negative inside their
branch. Here are the three kinds halfcar has: a suspension (spring and
damper, its branches along the damper velocity), a bump stop (along the
deflection) and a push-only tyre (airborne, separating, contact). Every one
is continuous across its branch boundaries, which is what lets the kernel's
branch settling (:mod:`halfcar.core.settle`) give one motion.
"""

from dataclasses import dataclass

import numpy as np

#: Road inputs: front and rear wheel.
N_ROAD = 2
#: Branch names of a two-branch damper, in branch order.
DAMPER_BRANCHES = ("compression", "extension")
#: Element kinds.
DAMPER, BUMP_STOP, TYRE = "damper", "bump stop", "tyre"
#: A tyre's branches, in order (:func:`tyre_element`).
TYRE_AIRBORNE, TYRE_SEPARATING, TYRE_CONTACT = 0, 1, 2


def rate_row(size, nq, a, b):
    """Row of ``d' = a . q' + b . y'`` on the augmented state."""
    row = np.zeros(size)
    row[nq:2 * nq] = a
    row[2 * nq + N_ROAD:2 * nq + 2 * N_ROAD] = b
    return row


def value_row(size, nq, a, b):
    """Row of ``d = a . q + b . y`` on the augmented state."""
    row = np.zeros(size)
    row[:nq] = a
    row[2 * nq:2 * nq + N_ROAD] = b
    return row


@dataclass
class Element:
    """One switching element before it is packed into the kernel tables.

    ``branches``: per branch ``(k, c, f0, impulse_down, impulse_up, name)``;
    ``guards``: per branch ``(lower row or None, upper row or None)``, each
    negative inside the branch.
    """

    axle: str
    kind: str
    a: np.ndarray
    b: np.ndarray
    branches: list
    guards: list
    nominal: int


def split(row, knees, size):
    """Guards of branches separated at ``knees`` of the variable ``row . z``."""
    one = np.zeros(size)
    one[-1] = 1.0
    guards = []
    for i in range(len(knees) + 1):
        lower = (knees[i - 1] * one - row) if i > 0 else None
        upper = (row - knees[i] * one) if i < len(knees) else None
        guards.append((lower, upper))
    return guards


def suspension_element(axle, suspension, a, b, size, nq):
    """Spring and damper of one axle: branches along the damper's velocity."""
    knees, slopes, offsets = suspension.damper.segments()
    if len(slopes) == 1:
        names = ["linear"]
    elif len(slopes) == 2 and knees == (0.0,):
        names = list(DAMPER_BRANCHES)
    else:
        n_comp = sum(1 for k in knees if k < 0.0) + 1
        names = [f"compression {n_comp - i}" for i in range(n_comp)]
        names += [f"extension {i + 1}" for i in range(len(slopes) - n_comp)]
    # A road jump drives w to -inf or +inf: the outermost slopes pass it.
    branches = [(suspension.stiffness, c, f, slopes[0], slopes[-1], name)
                for c, f, name in zip(slopes, offsets, names)]
    guards = split(rate_row(size, nq, a, b), knees, size)
    # At rest w = 0 sits on the knee at 0: start in the branch above it.
    nominal = next(i for i, k in enumerate(knees) if k >= 0.0) + 1 if knees else 0
    return Element(axle, DAMPER, a, b, branches, guards, nominal)


def bump_stop_element(axle, stop, a, b, size, nq):
    """Extra stiffness beyond the free travel: branches along the deflection."""
    knees, branches = [-stop.compression_travel], [
        (stop.stiffness, 0.0, stop.stiffness * stop.compression_travel, 0.0, 0.0,
         "compression stop"),
        (0.0, 0.0, 0.0, 0.0, 0.0, "free")]
    if stop.extension_travel is not None:
        knees.append(stop.extension_travel)
        branches.append((stop.extension_stiffness, 0.0,
                         -stop.extension_stiffness * stop.extension_travel, 0.0, 0.0,
                         "extension stop"))
    guards = split(value_row(size, nq, a, b), knees, size)
    return Element(axle, BUMP_STOP, a, b, branches, guards, 1)


def tyre_element(axle, wheel, static_load, a, b, size, nq):
    """A push-only tyre: airborne, separating or in contact.

    With ``e = u - y`` and the compression from the free tyre
    ``delta = P / kt - e``, the total tyre force is
    ``max(0, kt delta - ct e')`` while ``delta > 0`` and 0 otherwise.
    Relative to static the tyre pushes ``-(kt e + ct e')`` on the wheel in
    contact and ``-P`` otherwise (gravity no longer carried: ``f0 = P``).
    Three branches in a line: airborne (``delta < 0``), separating (still
    compressed, but the damping would pull: zero force, ``ct > 0`` only) and
    contact (force > 0). Lift-off is where the force would turn tensile;
    landing where ``delta`` turns positive (the force is then ``-ct e' >= 0``).
    """
    kt, ct, p = wheel.tyre_stiffness, wheel.tyre_damping, static_load
    one = np.zeros(size)
    one[-1] = 1.0
    delta = p / kt * one - value_row(size, nq, a, b)
    force = kt * delta - ct * rate_row(size, nq, a, b)   # total force in contact
    # Over a road jump (halfcar.core.jumps) only the compressed part of an
    # upward jump passes damping: a push-only tyre cannot pull, and an
    # airborne one touches only once the road reaches it.
    branches = [(0.0, 0.0, p, 0.0, 0.0, "airborne"),
                (0.0, 0.0, p, ct, 0.0, "separating"),
                (kt, ct, 0.0, ct, 0.0, "contact")]
    guards = [(None, delta), (-delta, force), (-force, None)]
    return Element(axle, TYRE, a, b, branches, guards, TYRE_CONTACT)


