"""Road jumps: the impulse each element's damping passes, exactly.

A jump ``dy`` of the road at an instant makes ``y'`` a Dirac pulse of area
``dy``. Along the jump (a parameter ``lambda`` from 0 to 1, the road at
``y + lambda dy``) an element sits on the branch its guards give: a guard
that sees the road rate is driven to plus or minus infinity at once (the
sign of its road-rate coefficients times ``dy``), one that sees only the
road height moves linearly and is crossed where it reaches zero. The
element's damping over each part of the path, times the part's share of
the element's jump ``dw = b . dy``, is its impulse. So a damper passes its
outermost slope (the jump drives its velocity to infinity); a push-only
tyre passes its damping only over the part of an upward jump where it is
compressed (none on a downward jump: it would have to pull), so an
airborne wheel hit by a step gets the impulse of the overlap alone; a
downward jump larger than a tyre's deflection leaves it airborne.
"""

from .jit import jit


@jit
def jump_damping(e, branch0, dy, z, elem_b, n_branch, br_imp, br_has_guard, br_guard_row,
                 nq, nr):
    """Damping element ``e`` passes over the road jump ``dy`` (module docstring).

    Parameters
    ----------
    e : int
        Element.
    branch0 : int
        Its branch before the jump.
    dy : ndarray, shape (nr,)
        Road jump (m).
    z : ndarray, shape (N,)
        Absolute state before the jump (road entries at ``t-``).
    elem_b, n_branch, br_imp, br_has_guard, br_guard_row
        The element tables (absolute guard rows), as in
        :func:`halfcar.core.integrator.integrate`.
    nq, nr : int
        Coordinates and road inputs.

    Returns
    -------
    damping : float
        ``c`` (N s/m) such that the impulse on the coordinates is
        ``-a c (b . dy)``.
    branch : int
        The branch the element ends the jump on (a start for the settling).
    """
    dw = 0.0
    for i in range(nr):
        dw += elem_b[e, i] * dy[i]
    direction = 0 if dw < 0.0 else 1
    lam = 0.0
    b = branch0
    damping = 0.0
    walking = True
    steps = 0
    while walking and steps < 2 * n_branch[e]:
        steps += 1
        best = 2.0
        best_side = -1
        for side in range(2):
            if not br_has_guard[e, b, side]:
                continue
            drive = 0.0  # the road-rate part: driven to +-infinity
            shift = 0.0  # the road-height part: moves linearly in lambda
            for i in range(nr):
                drive += br_guard_row[e, b, side, 2 * nq + nr + i] * dy[i]
                shift += br_guard_row[e, b, side, 2 * nq + i] * dy[i]
            crossing = 2.0
            if drive > 0.0:
                crossing = lam
            elif drive == 0.0 and shift > 0.0:
                g0 = 0.0
                for i in range(z.shape[0]):
                    g0 += br_guard_row[e, b, side, i] * z[i]
                crossing = max(-g0 / shift, lam)
            if crossing < 1.0 and crossing < best:
                best = crossing
                best_side = side
        if best_side < 0:
            walking = False
        else:
            damping += br_imp[e, b, direction] * (best - lam)
            lam = best
            b = b - 1 if best_side == 0 else b + 1
    damping += br_imp[e, b, direction] * (1.0 - lam)
    return damping, b
