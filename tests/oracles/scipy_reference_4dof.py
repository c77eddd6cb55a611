"""Independent, deliberately slow reference simulator for the 4-DOF pitch-plane car.

This module is a *test oracle* only.  It shares no code with ``halfcar`` (it
must never import it) nor with the 2-DOF oracle ``scipy_reference.py`` (same
style, written again from scratch), and uses nothing but numpy and scipy.
Clarity and accuracy are preferred over speed: every regime of the
piecewise-smooth system is integrated separately with
``scipy.integrate.solve_ivp(method='DOP853')`` at tight tolerances.

Model (SI units, z up, all displacements from static equilibrium)
-----------------------------------------------------------------
Body: mass ``m``, pitch inertia ``I = m r^2``, CG ``a1`` behind the front axle
and ``a2`` ahead of the rear one, ``l = a1 + a2``.  Body heave at the axles
``x = [x1, x2]`` with mass matrix

    Mb = (m / l^2) [[a2^2 + r^2, a1 a2 - r^2], [a1 a2 - r^2, a1^2 + r^2]].

Wheels (unsprung masses) ``mu_i`` with heave ``u_i``.  Suspension ``i``:
spring ``k_i`` on ``d_i = x_i - u_i`` and a bilinear damper, ``c_ext_i`` if
``d_i' > 0`` (extension) else ``c_comp_i``; its force ``fs_i = c_i(d_i') d_i'
+ k_i d_i`` is continuous in ``d_i'``.  Tyre ``i``: spring ``kt_i`` and damper
``ct_i`` on ``e_i = u_i - y_i``, push-only.  Static tyre loads
``P_1 = g (m a2 / l + mu_1)``, ``P_2 = g (m a1 / l + mu_2)``.  The total
(compressive) tyre force in contact is ``F_i = P_i - kt_i e_i - ct_i e_i'``.

    Mb x'' + fs = 0,
    mu_i u_i'' - fs_i = tyre_i,   tyre_i = -kt_i e_i - ct_i e_i'  (contact)
                                  tyre_i = -P_i                   (airborne).

Contact logic.  Write ``s_i = e_i - P_i / kt_i`` (the gap: ``s_i > 0`` means
the wheel is above the point where the undeflected tyre touches the road) and
``fk_i = F_i / kt_i = -s_i - (ct_i / kt_i) e_i'`` (the would-be force in length
units).  The wheel is in contact exactly when

    h_i = min(-s_i, fk_i) = -s_i - (ct_i / kt_i) max(e_i', 0) > 0,

i.e. the tyre is geometrically compressed *and* the would-be force is
compressive.  In contact, ``h_i`` can only reach 0 through ``fk_i`` (at
``s_i = 0`` a positive ``fk_i`` forces ``e_i' < 0``), so lift-off is the event
``F_i = 0`` going negative.  Airborne, landing is ``h_i`` rising through 0:

* from a real flight (``s_i > 0``) this is the brief's condition ``e_i =
  P_i / kt_i`` moving downward; the force then starts at ``-ct_i e_i' >= 0``;
* with ``ct_i > 0`` lift-off happens with the tyre still geometrically
  compressed (``s_i = -(ct_i/kt_i) e_i' < 0``).  If the wheel then comes back
  before ``s_i`` has become positive, contact resumes as soon as the would-be
  force ``F_i`` becomes compressive again (``fk_i`` rising through 0 while
  ``s_i < 0``).  This is the only extension of the brief's rule; it is needed
  so that a wheel never sinks into the road with zero force, and it never
  applies when ``ct_i = 0`` (then lift-off is at ``s_i = 0``).

Road inputs ``y_i(t)`` are piecewise linear in time with possible jumps (a
repeated breakpoint time; left value first).  A jump ``dy`` of ``y_i`` at
``tj`` is a Dirac pulse of ``y_i'``; the tyre damper passes it only where the
tyre is compressed, and it cannot pull.  So an upward jump passes
``mu_i (u_i'(tj+) - u_i'(tj-)) = ct_i (max(0, c + dy) - max(0, c))``, with
``c = P_i / kt_i - e_i(tj-)`` the tyre's compression before the jump (``ct_i
dy`` in contact; only the overlap for a wheel in the air); a downward jump
passes nothing.  ``x`` and ``u`` are continuous.

Method
------
The time axis is cut at every road breakpoint (jump impulse applied, the
right slope of the next piece taken; inside a piece ``y'' = 0``).  Each piece
is cut further at every switch, each located by a terminal ``solve_ivp``
event whose direction only admits crossings out of the current regime:

* damper ``i``: ``d_i' + sigma delta_v`` (sigma = +1 in extension, -1 in
  compression), direction ``-sigma``;
* lift-off ``i`` (in contact): ``fk_i + delta_l``, direction -1;
* landing ``i`` (airborne): ``h_i - delta_l``, direction +1.

The offsets (``delta_v = 1e-13`` of the velocity scale, ``delta_l = 1e-13`` of
the length scale) put the stop point a hair past the crossing, so that the
event cannot refire at the restart and a quantity that is identically zero
(an unexcited corner) never triggers; the time error ``delta / |rate|`` is
~1e-15 s.  After an event the fired regime simply flips.  After a road
breakpoint (and at t = 0) regimes are chosen from signs; when a sign is
negligible, from the sign of its time derivative computed from the equations
of motion; when that is negligible too, the previous regime is kept.

Every regime change is reported in ``switch_times`` / ``switch_kind`` (e.g.
``'front damper extension'``, ``'rear tyre liftoff'``, ``'front tyre
landing'``), including those caused by a jump at a breakpoint (flagged in
``switch_at_breakpoint``).  Damper branches at t = 0 have no predecessor and
are not reported; the tyres start in contact, so a lift-off caused by a jump
at t = 0 is reported.
"""

import numpy as np
from scipy.integrate import solve_ivp

from .road import PiecewiseLinearRoad

__all__ = ["simulate_reference_4dof", "static_tyre_loads", "body_mass_matrix",
           "STANDARD_GRAVITY"]

STANDARD_GRAVITY = 9.80665
_WHEEL = ("front", "rear")
EXTENSION, COMPRESSION = 1, 0


def body_mass_matrix(m, a1, a2, r):
    """Mb for the axle heave coordinates [x1, x2]."""
    l = a1 + a2
    return (m / l**2) * np.array([[a2**2 + r**2, a1 * a2 - r**2],
                                  [a1 * a2 - r**2, a1**2 + r**2]])


def static_tyre_loads(m, a1, a2, mu, g=STANDARD_GRAVITY):
    """P_i = g (sprung share + mu_i), front and rear."""
    l = a1 + a2
    mu = np.asarray(mu, dtype=float).reshape(2)
    return g * np.array([m * a2 / l + mu[0], m * a1 / l + mu[1]])


def simulate_reference_4dof(m, a1, a2, r, mu, k, c_ext, c_comp, kt, ct,
                            road_times, road_heights, t_eval, rtol=1e-12,
                            atol=1e-14, g=STANDARD_GRAVITY, max_restarts=20000):
    """Reference solution of the 4-DOF pitch-plane car (see the module docstring).

    Parameters
    ----------
    m, a1, a2, r : body mass, CG distances behind the front / ahead of the rear
        axle, pitch radius of gyration (I = m r^2).
    mu, k, c_ext, c_comp, kt, ct : (2,) arrays, front and rear: unsprung
        masses, suspension stiffness, damping in extension / compression,
        tyre stiffness (> 0) and tyre damping.
    road_times, road_heights : two 1-D arrays each (front, rear): breakpoints
        of the piecewise-linear road inputs; a repeated time is a jump.  The
        input is constant before its first and after its last breakpoint.
    t_eval : sorted output times in [0, T].  An output time equal to a jump
        time gets the state after the jump.
    rtol, atol : solve_ivp (DOP853) tolerances.  g : gravity.
    max_restarts : RuntimeError if more regimes than this are needed.

    The car starts at rest in static equilibrium on the road heights at t = 0-
    (x_i = u_i = y_i(0-)); a jump at t = 0 then applies.

    Returns
    -------
    dict with 't', 'x', 'u', 'xdot', 'udot' (T, 2), 'y' (road after any jump),
    'tyre_force' (T, 2; total compressive F_i, 0 when airborne), 'contact'
    (T, 2 bool), 'damper_extension' (T, 2 bool), 'switch_times',
    'switch_kind' (list of str), 'switch_wheel' (0 front / 1 rear),
    'switch_at_breakpoint' (bool), sorted by time, 'P' (static tyre loads),
    'mass_matrix', 'n_regimes'.
    """
    m, a1, a2, r, g = float(m), float(a1), float(a2), float(r), float(g)
    vec = lambda a: np.asarray(a, dtype=float).reshape(2)  # noqa: E731
    mu, K, cE, cC, KT, CT = (vec(v) for v in (mu, k, c_ext, c_comp, kt, ct))
    if not (m > 0 and a1 > 0 and a2 > 0 and r > 0):
        raise ValueError("m, a1, a2, r must be positive")
    if np.any(mu <= 0) or np.any(KT <= 0):
        raise ValueError("mu and kt must be positive")
    if np.any(K < 0) or np.any(cE < 0) or np.any(cC < 0) or np.any(CT < 0):
        raise ValueError("k, c_ext, c_comp, ct must be nonnegative")
    if len(road_times) != 2 or len(road_heights) != 2:
        raise ValueError("need two road inputs (front, rear)")
    roads = [PiecewiseLinearRoad(road_times[i], road_heights[i]) for i in range(2)]

    t_eval = np.asarray(t_eval, dtype=float).ravel()
    if t_eval.size == 0:
        raise ValueError("t_eval must not be empty")
    if np.any(np.diff(t_eval) < 0) or t_eval[0] < 0:
        raise ValueError("t_eval must be sorted and nonnegative")
    T = float(t_eval[-1])

    Mb = body_mass_matrix(m, a1, a2, r)
    Mbinv = np.linalg.inv(Mb)
    B00, B01, B10, B11 = (float(v) for v in Mbinv.ravel())
    P = static_tyre_loads(m, a1, a2, mu, g)
    s0 = P / KT  # static tyre deflection

    # ---- scales for "negligible" ------------------------------------------
    Mfull = np.zeros((4, 4))
    Mfull[:2, :2] = Mb
    Mfull[2, 2], Mfull[3, 3] = mu
    Kfull = np.zeros((4, 4))
    Cfull = np.zeros((4, 4))
    for mat, sus, tyr in [(Kfull, K, KT), (Cfull, np.maximum(cE, cC), CT)]:
        for i in range(2):
            mat[i, i] += sus[i]
            mat[i, 2 + i] -= sus[i]
            mat[2 + i, i] -= sus[i]
            mat[2 + i, 2 + i] += sus[i] + tyr[i]
    Minv_full = np.linalg.inv(Mfull)
    rate = max(np.sqrt(max(np.max(np.real(np.linalg.eigvals(Minv_full @ Kfull))), 0.0)),
               np.max(np.abs(np.linalg.eigvals(Minv_full @ Cfull))))
    if not rate > 0:
        rate = 1.0
    heights = np.concatenate([rd.h for rd in roads])
    slopes = np.concatenate([np.diff(rd.h)[np.diff(rd.t) > 0] / np.diff(rd.t)[np.diff(rd.t) > 0]
                             for rd in roads])
    length = max(np.ptp(heights), np.max(s0), np.max(np.abs(heights)))
    jump_speed = max((CT[i] * abs(roads[i].jump(t)) / mu[i]
                      for i in range(2) for t in np.unique(roads[i].t)), default=0.0)
    vscale = max(length * rate, np.max(np.abs(slopes)) if slopes.size else 0.0, jump_speed)
    tol_l, tol_v, tol_a = 1e-12 * length, 1e-12 * vscale, 1e-12 * vscale * rate
    delta_l, delta_v = 0.1 * tol_l, 0.1 * tol_v

    # ---- dynamics ---------------------------------------------------------
    def accelerations(z, y, s, branch, contact):
        """[x1'', x2'', u1'', u2''] for the regime (branch, contact)."""
        x1, x2, u1, u2, vx1, vx2, vu1, vu2 = z
        fs, au = [0.0, 0.0], [0.0, 0.0]
        for i, (x, u, vx, vu) in enumerate(((x1, u1, vx1, vu1), (x2, u2, vx2, vu2))):
            dv = vx - vu
            c = cE[i] if branch[i] == EXTENSION else cC[i]
            fs[i] = c * dv + K[i] * (x - u)
            if contact[i]:
                tyre = -KT[i] * (u - y[i]) - CT[i] * (vu - s[i])
            else:
                tyre = -P[i]
            au[i] = (fs[i] + tyre) / mu[i]
        return (-(B00 * fs[0] + B01 * fs[1]), -(B10 * fs[0] + B11 * fs[1]), au[0], au[1])

    def make_rhs(t_anchor, y_anchor, s, branch, contact):
        cS = [cE[i] if branch[i] == EXTENSION else cC[i] for i in range(2)]
        K0, K1, KT0, KT1, CT0, CT1 = K[0], K[1], KT[0], KT[1], CT[0], CT[1]
        m0, m1 = mu[0], mu[1]
        c0, c1 = cS
        on0, on1 = bool(contact[0]), bool(contact[1])
        P0, P1 = -P[0], -P[1]
        ya0, ya1, s0_, s1_ = y_anchor[0], y_anchor[1], s[0], s[1]

        def rhs(t, z):
            x1, x2, u1, u2, vx1, vx2, vu1, vu2 = z
            f0 = c0 * (vx1 - vu1) + K0 * (x1 - u1)
            f1 = c1 * (vx2 - vu2) + K1 * (x2 - u2)
            dt = t - t_anchor
            t0 = -KT0 * (u1 - ya0 - s0_ * dt) - CT0 * (vu1 - s0_) if on0 else P0
            t1 = -KT1 * (u2 - ya1 - s1_ * dt) - CT1 * (vu2 - s1_) if on1 else P1
            return [vx1, vx2, vu1, vu2,
                    -(B00 * f0 + B01 * f1), -(B10 * f0 + B11 * f1),
                    (f0 + t0) / m0, (f1 + t1) / m1]
        return rhs

    def tyre_quantities(i, u, vu, y_i, s_i):
        """(gap s, would-be force fk, h = min(-s, fk)), all in length units."""
        e, ed = u - y_i, vu - s_i
        gap = e - s0[i]
        fk = -gap - (CT[i] / KT[i]) * ed
        return gap, fk, min(-gap, fk)

    def make_events(t_anchor, y_anchor, s, branch, contact):
        events, tags = [], []
        for i in range(2):
            sigma = 1.0 if branch[i] == EXTENSION else -1.0

            def ev_damper(t, z, i=i, sigma=sigma):
                return z[4 + i] - z[6 + i] + sigma * delta_v
            ev_damper.terminal = True
            ev_damper.direction = -sigma
            events.append(ev_damper)
            tags.append((i, "damper"))

            def y_of(t, i=i):
                return y_anchor[i] + s[i] * (t - t_anchor)
            if contact[i]:
                def ev_tyre(t, z, i=i, y_of=y_of):
                    return tyre_quantities(i, z[2 + i], z[6 + i], y_of(t), s[i])[1] + delta_l
                ev_tyre.direction = -1.0
            else:
                def ev_tyre(t, z, i=i, y_of=y_of):
                    return tyre_quantities(i, z[2 + i], z[6 + i], y_of(t), s[i])[2] - delta_l
                ev_tyre.direction = 1.0
            ev_tyre.terminal = True
            events.append(ev_tyre)
            tags.append((i, "tyre"))
        return events, tags

    def choose_regime(z, y, s, branch, contact):
        """Regimes right after a breakpoint, from signs (and derivative signs)."""
        # damper branches known from the sign of d' first (only they enter the
        # accelerations used below; at d' ~ 0 the damper force is ~0 anyway)
        new_branch = list(branch)
        for i in range(2):
            dv = z[4 + i] - z[6 + i]
            if abs(dv) > tol_v:
                new_branch[i] = EXTENSION if dv > 0 else COMPRESSION
        new_contact = list(contact)
        acc_c = accelerations(z, y, s, new_branch, [True, True])
        for i in range(2):
            u, vu = z[2 + i], z[6 + i]
            gap, fk, h = tyre_quantities(i, u, vu, y[i], s[i])
            if abs(h) > tol_l:
                new_contact[i] = h > 0
                continue
            ed = vu - s[i]
            # dh/dt with the contact-mode acceleration (at fk = 0 it equals
            # the airborne one; at gap = 0 it is -e' either way)
            if ed > tol_v:
                hdot = -ed - (CT[i] / KT[i]) * acc_c[2 + i]
            elif ed < -tol_v:
                hdot = -ed
            else:
                hdot = -ed - (CT[i] / KT[i]) * max(acc_c[2 + i], 0.0)
            if abs(hdot) > tol_v:
                new_contact[i] = hdot > 0
        acc = accelerations(z, y, s, new_branch, new_contact)
        for i in range(2):
            dv = z[4 + i] - z[6 + i]
            if abs(dv) <= tol_v:
                dd = acc[i] - acc[2 + i]  # damper force ~0: branch-independent
                if abs(dd) > tol_a:
                    new_branch[i] = EXTENSION if dd > 0 else COMPRESSION
        return new_branch, new_contact

    # ---- outputs ----------------------------------------------------------
    n = t_eval.size
    Z = np.full((n, 8), np.nan)
    CON = np.zeros((n, 2), dtype=bool)
    EXT = np.zeros((n, 2), dtype=bool)
    switches = []  # (time, order, wheel, kind, at_breakpoint)

    def record(t, i, kind, at_bp):
        switches.append((t, len(switches), i, f"{_WHEEL[i]} {kind}", at_bp))

    def store(mask, zz, branch, contact):
        Z[mask] = zz.T
        CON[mask] = np.asarray(contact, dtype=bool)
        EXT[mask] = np.asarray(branch) == EXTENSION

    all_t = np.concatenate([rd.t for rd in roads])
    interior = np.unique(all_t[(all_t > 0) & (all_t < T)])
    boundaries = [0.0] + list(interior) + ([T] if T > 0 else [])

    y0 = np.array([rd.left_value(0.0) for rd in roads])
    z = np.array([y0[0], y0[1], y0[0], y0[1], 0.0, 0.0, 0.0, 0.0])
    branch, contact = [EXTENSION, EXTENSION], [True, True]
    n_regimes = 0
    for b, tb in enumerate(boundaries):
        for i in range(2):  # jump impulse through the tyre damper (push-only)
            dy = roads[i].jump(tb)
            if dy > 0.0 and CT[i] > 0:
                compression = s0[i] - (z[2 + i] - roads[i].left_value(tb))
                z[6 + i] += CT[i] * (max(0.0, compression + dy) - max(0.0, compression)) / mu[i]
        if b == len(boundaries) - 1:
            break  # tb == T
        te = boundaries[b + 1]
        s = np.array([rd.right_slope(tb) for rd in roads])
        y_anchor = np.array([rd.right_value(tb) for rd in roads])
        new_branch, new_contact = choose_regime(z, y_anchor, s, branch, contact)
        for i in range(2):
            if new_contact[i] != contact[i]:
                record(tb, i, "tyre landing" if new_contact[i] else "tyre liftoff", True)
            if b > 0 and new_branch[i] != branch[i]:
                record(tb, i, "damper " + ("extension" if new_branch[i] == EXTENSION
                                           else "compression"), True)
        branch, contact = new_branch, new_contact

        t_start = tb
        while True:
            n_regimes += 1
            if n_regimes > max_restarts:
                raise RuntimeError(f"more than {max_restarts} regimes; giving up at t={t_start}")
            events, tags = make_events(tb, y_anchor, s, branch, contact)
            sol = solve_ivp(make_rhs(tb, y_anchor, s, branch, contact), (t_start, te), z,
                            method="DOP853", rtol=rtol, atol=atol, dense_output=True,
                            events=events)
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed at t={t_start}: {sol.message}")
            t_stop = float(sol.t[-1])
            z = sol.y[:, -1].copy()
            mask = (t_eval >= t_start) & (t_eval < t_stop)
            if np.any(mask):
                store(mask, sol.sol(t_eval[mask]), branch, contact)
            if sol.status != 1:
                break
            for j, (i, what) in enumerate(tags):
                if not (sol.t_events[j].size and sol.t_events[j][-1] == t_stop):
                    continue
                if what == "damper":
                    branch[i] = COMPRESSION if branch[i] == EXTENSION else EXTENSION
                    record(t_stop, i, "damper " + ("extension" if branch[i] == EXTENSION
                                                   else "compression"), False)
                else:
                    contact[i] = not contact[i]
                    record(t_stop, i, "tyre landing" if contact[i] else "tyre liftoff", False)
            t_start = t_stop
            if t_start >= te:
                break

    store(t_eval == T, z[:, None], branch, contact)
    if np.any(np.isnan(Z)):
        raise RuntimeError("internal error: some output times were not filled")

    Y = np.stack([rd.values_after(t_eval) for rd in roads], axis=1)
    S = np.stack([np.array([rd.right_slope(t) for t in t_eval]) for rd in roads], axis=1)
    U, UD = Z[:, 2:4], Z[:, 6:8]
    F = np.where(CON, P - KT * (U - Y) - CT * (UD - S), 0.0)

    switches.sort(key=lambda w: (w[0], w[1]))
    return {
        "t": t_eval,
        "x": Z[:, 0:2].copy(),
        "u": U.copy(),
        "xdot": Z[:, 4:6].copy(),
        "udot": UD.copy(),
        "y": Y,
        "tyre_force": F,
        "contact": CON,
        "damper_extension": EXT,
        "switch_times": np.array([w[0] for w in switches], dtype=float),
        "switch_kind": [w[3] for w in switches],
        "switch_wheel": np.array([w[2] for w in switches], dtype=int),
        "switch_at_breakpoint": np.array([w[4] for w in switches], dtype=bool),
        "P": P,
        "mass_matrix": Mb,
        "n_regimes": n_regimes,
    }
