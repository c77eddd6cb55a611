"""Branch settling: which branch each switching element is on at an instant.

At ``t = 0``, after a road breakpoint and after a switch, every element must
be put on the branch the motion stays in. Every force law of halfcar
(dampers, bump stops, tyres) makes the same flow on both sides of a branch
boundary where the guard is zero, and the force difference of two adjacent
branches is proportional to that guard. Two consequences shape the rule:

* An element at a boundary leaves it in the direction of the first
  non-zero derivative of its guard, and the first non-zero derivatives of
  all elements at their boundaries are the same in every regime that the
  elements not yet decided could be in (their branch changes the flow only
  at a higher order). So deciding the elements order by order, the lowest
  order first, gives the one motion there is and always ends: each round
  decides at least one element. There is no sliding mode.
* Round-off must not decide. A derivative counts only when it is above the
  round-off of the chain of products that computed it (``|row| |Z|^j |z|``:
  the size of the terms before they cancel) and is not overtaken by a
  later one within the time resolution (:func:`significant`); an element
  with no such derivative
  up to :data:`MAX_DERIVATIVE` keeps its branch (either gives the same
  motion to round-off). The event locator then drops the same leading
  coefficients (:func:`drop_round_off`), so it never sends the flow out of
  the branch the settling chose at once, only to be sent back.
"""

from .jit import jit
from .regime import COLS_GUARD0, assemble_generator, regime_index
from .rows import TIME_TOL, ZERO_TOL, abs_matvec, at_zero, dot_scale, dot_scale_slot, matvec

#: Highest derivative of a guard the settling looks at.
MAX_DERIVATIVE = 4
#: ``settle_order`` of an element the settling found no derivative for.
UNDECIDED = MAX_DERIVATIVE + 1


@jit(always_inline=True)
def significant(coef, scale, j, top, delta):
    """Whether Taylor coefficient ``coef[j]`` is more than round-off.

    It must exceed the relative tolerance of its terms (``scale[j]``), and
    no later coefficient ``k <= top`` may overtake it within the time
    resolution ``delta`` (s): ``|c_j| <= |c_k| delta^(k - j)`` means the
    sign ``c_j`` gives would last less than ``delta``.
    """
    value = abs(coef[j])
    ok = value > ZERO_TOL * scale[j]
    power = 1.0
    for k in range(j + 1, top + 1):
        power *= delta
        if value <= abs(coef[k]) * power:
            ok = False
    return ok


@jit
def select_branches(z, branch, minv, elem_a, elem_b, offset, br_k, br_c, br_f0,
                    br_has_guard, br_guard_row, zmat, powers, abs_powers, taylor,
                    taylor_scale, at_side, settle_order, time_scale, n_branch, slot_of,
                    slot_z):
    """Settle every element on the branch the flow at ``z`` stays in.

    First by value: an element whose guard is clearly positive moves
    through it (the branches of an element are ordered, so this ends).
    Then the elements left at a boundary (guard at zero) are decided order
    by order as the module docstring says.

    Parameters
    ----------
    z : ndarray, shape (N,)
        State (relative coordinates, as the guard rows).
    branch : ndarray of int, shape (ne,)
        Initial guess; written.
    br_guard_row : ndarray, shape (ne, B, 2, N)
        Guard rows in the coordinates of ``z``.
    zmat : ndarray, shape (N, N)
        Scratch for a generator.
    powers, abs_powers : ndarray, shape (MAX_DERIVATIVE, N)
        Scratch: ``Z^j z`` and ``|Z|^j |z|``.
    taylor, taylor_scale : ndarray, shape (ne, MAX_DERIVATIVE + 1)
        Scratch: Taylor coefficients of the boundary guards and the size of
        their terms.
    at_side : ndarray of int, shape (ne,)
        Scratch.
    settle_order : ndarray of int, shape (ne,)
        Written: per element, the order of the derivative that decided it
        at a boundary, :data:`UNDECIDED` if none did, 0 if it is not at one.
    time_scale : float
        The run's length (s): the time resolution is ``TIME_TOL`` of it.
    n_branch, slot_of, slot_z
        Branch counts, and the regime cache's slot index and generators
        (used when the regime is cached).

    Returns
    -------
    int
        0: the settling cannot fail for continuous force laws.
    """
    ne = elem_a.shape[0]
    delta = TIME_TOL * time_scale
    # Rates in the regime of the initial guess, for the at-zero test only.
    cached = slot_of[regime_index(branch, n_branch)]
    if cached >= 0:
        matvec(slot_z[cached], z, powers[0])
    else:
        assemble_generator(minv, elem_a, elem_b, offset, branch, br_k, br_c, br_f0, zmat)
        matvec(zmat, z, powers[0])
    # 1. By value.
    for e in range(ne):
        settle_order[e] = 0
        at_side[e] = -1
        moves = 0
        moving = True
        while moving and moves < n_branch[e]:
            moving = False
            b = branch[e]
            for side in range(2):
                if br_has_guard[e, b, side] and not moving:
                    g, scale = dot_scale(br_guard_row[e, b, side], z)
                    rate, _ = dot_scale(br_guard_row[e, b, side], powers[0])
                    if at_zero(g, scale, rate, time_scale):
                        at_side[e] = side
                    elif g > 0.0:
                        branch[e] = b - 1 if side == 0 else b + 1
                        at_side[e] = -1
                        moving = True
            moves += 1
    # 2. At a boundary: order by order.
    undecided = 0
    for e in range(ne):
        if at_side[e] >= 0:
            undecided += 1
    stale = True
    rounds = 0
    while undecided > 0 and rounds <= ne:
        rounds += 1
        if stale:
            cached = slot_of[regime_index(branch, n_branch)]
            if cached >= 0:
                gen = slot_z[cached]
            else:
                assemble_generator(minv, elem_a, elem_b, offset, branch, br_k, br_c,
                                   br_f0, zmat)
                gen = zmat
            matvec(gen, z, powers[0])
            abs_matvec(gen, z, abs_powers[0])
            for j in range(1, MAX_DERIVATIVE):
                matvec(gen, powers[j - 1], powers[j])
                abs_matvec(gen, abs_powers[j - 1], abs_powers[j])
            for e in range(ne):
                if at_side[e] >= 0:
                    b = branch[e]
                    side = at_side[e]
                    factorial = 1.0
                    taylor[e, 0] = 0.0
                    taylor_scale[e, 0] = 0.0
                    for j in range(1, MAX_DERIVATIVE + 1):
                        factorial *= j
                        d, _ = dot_scale(br_guard_row[e, b, side], powers[j - 1])
                        big = 0.0
                        for i in range(z.shape[0]):
                            big += abs(br_guard_row[e, b, side, i]) * abs_powers[j - 1, i]
                        taylor[e, j] = d / factorial
                        taylor_scale[e, j] = big / factorial
            stale = False
        # The lowest order at which an undecided guard moves.
        lowest = UNDECIDED
        for e in range(ne):
            if at_side[e] >= 0:
                j = 1
                while j <= MAX_DERIVATIVE and not significant(
                        taylor[e], taylor_scale[e], j, MAX_DERIVATIVE, delta):
                    j += 1
                settle_order[e] = j
                lowest = min(lowest, j)
        if lowest == UNDECIDED:
            undecided = 0  # the rest keep their branches
        else:
            for e in range(ne):
                if at_side[e] >= 0 and settle_order[e] == lowest:
                    if taylor[e, lowest] > 0.0:
                        # Leaving: the adjacent branch's guard is this one negated.
                        branch[e] = branch[e] - 1 if at_side[e] == 0 else branch[e] + 1
                        stale = True
                    at_side[e] = -1
                    undecided -= 1
    return 0


@jit
def guard_state(slot_grow, slot_gdrow, slot_gdabs, slot_gtarget, slot_gelem, slot_ng,
                slot_cols, slot, z, time_scale, g_val, g_der, zero_mark, g_side,
                settle_order, set_orders):
    """The guards of cached regime ``slot`` at ``z``: value, rate, whether
    at zero (within round-off) and the side each is on (at zero: the side
    it moves to), written to ``g_val, g_der, zero_mark, g_side``.

    Returns whether every switching guard clearly keeps the flow in, by a
    margin far beyond the tolerances of :func:`select_branches` (``g`` well
    below zero, or at zero with ``g'`` clearly negative against the size of
    its terms ``|row| |Z| |z|``, as the settling measures it): a shortcut only,
    False sends the caller to :func:`select_branches`. With ``set_orders``
    (the shortcut's use) the elements at a boundary are recorded as decided
    by their first derivative: ``settle_order`` 1, the others 0 (meaningful
    only when it returns True).
    """
    settled = True
    if set_orders:
        for e in range(settle_order.shape[0]):
            settle_order[e] = 0
    for gi in range(slot_ng[slot]):
        n_cols = slot_cols[slot, COLS_GUARD0 + gi]
        g, scale = dot_scale_slot(slot_grow, slot, gi, z, n_cols)
        rate, _ = dot_scale_slot(slot_gdrow, slot, gi, z, n_cols)
        g_val[gi] = g
        g_der[gi] = rate
        zero_mark[gi] = at_zero(g, scale, rate, time_scale)
        g_side[gi] = 0.0
        if not zero_mark[gi] and g != 0.0:
            g_side[gi] = 1.0 if g > 0.0 else -1.0
        elif rate != 0.0:
            g_side[gi] = 1.0 if rate > 0.0 else -1.0
        if slot_gtarget[slot, gi] >= 0:
            if settled:
                rate_scale = 0.0
                for j in range(z.shape[0]):
                    rate_scale += slot_gdabs[slot, gi, j] * abs(z[j])
                tol = ZERO_TOL * scale + abs(rate) * TIME_TOL * time_scale
                # Well inside, or at zero (the event leaves g ~ ulp on either
                # side) and moving in.
                settled = g < -1e3 * tol or (abs(g) <= 0.5 * tol and rate < -1e-9 * rate_scale)
            if set_orders and zero_mark[gi]:
                settle_order[slot_gelem[slot, gi]] = 1
    return settled


@jit(always_inline=True)
def drop_round_off(coef, order, settled_at):
    """The series of a switching guard that the settling left at zero:
    drop its coefficients of order 1 .. ``settled_at - 1``, which the
    settling found to be round-off (see the module docstring)."""
    top = min(settled_at - 1, order)
    for j in range(1, top + 1):
        coef[j] = 0.0
