"""Independent reference simulator for the pitch-plane car, every element kind.

A *test oracle* only. It never imports halfcar and shares no code with it:
the model is written here from first principles, in the body's own
coordinates, with numpy and scipy alone, and integrated by
``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12) restarted at every
change of regime, so that every piece it integrates is smooth.

Model (SI, z up, displacements from static equilibrium)
--------------------------------------------------------
Body of mass ``m`` and pitch inertia ``I = m r^2``; centre of gravity ``a1``
behind the front axle and ``a2`` ahead of the rear one. Coordinates: CG
heave ``zc`` and pitch ``th`` (positive nose down), so the body heaves
``x1 = zc - a1 th`` at the front axle and ``x2 = zc + a2 th`` at the rear.
With ``P_i`` the upward force of corner ``i`` on the body, virtual work gives

    m zc'' = P_1 + P_2,        I th'' = -a1 P_1 + a2 P_2.

Corner ``i`` acts on its deflection ``d_i = x_i - w_i`` where ``w_i`` is the
wheel heave ``u_i`` (with wheels) or the road ``y_i`` (without):
``P_i = -(k_i d_i + D_i(d_i') + S_i(d_i))``, with the damper's piecewise-
linear force law ``D`` (continuous, ``D(0) = 0``) and the bump stop's
``S`` (zero within its free travel, linear beyond). With wheels (mass
``mu_i``): ``mu_i u_i'' = (k_i d_i + D_i + S_i) + T_i`` with the push-only
tyre ``T_i = -kt_i e_i - ct_i e_i'`` in contact and ``-L_i`` airborne,
``e_i = u_i - y_i`` and ``L_i = g (m a_other / l + mu_i)`` its static load.
The tyre is in contact when it is compressed, ``c_i = L_i / kt_i - e_i > 0``,
and its force ``kt_i c_i - ct_i e_i'`` is positive (both: ``min > 0``).

Road: one profile ``h(s)`` in distance, linear between points, a repeated
distance a jump; the front wheel sees ``h(v t)``, the rear ``h(v t - l)``.

Road jumps (coded here, the oracle's own rule): a jump ``dy`` of ``y_i`` is a
Dirac pulse of ``y_i'``. Without wheels the damper velocity goes to
``-inf`` on an upward jump (``+inf`` downward), so the damper passes its
outermost compression (extension) slope: the impulse on the body at the
axle is ``c dy``. With wheels the tyre passes ``ct`` times the part of the
jump over which it is compressed: ``ct (max(0, c_i + dy) - max(0, c_i))``
on an upward jump, nothing on a downward one (it would have to pull).

Regimes: the segment of each damper (by ``d'`` against its knees), of each
bump stop (by ``d``), and each tyre's contact. Inside a regime the force
laws are linear; a regime ends where a terminal event on the current
segment's boundaries fires (offset a hair into the current segment, so
that it cannot fire again at the restart). After a road breakpoint the
regimes are chosen from the signs of those boundary functions, then, where
one is negligible, of its rate from the equations of motion; where that is
negligible too the regime is kept (the motion is the same either way).
Steps are at most 1/20 rad of the fastest motion, so that an excursion
across a boundary lasts several steps and the event test at step ends sees it.
"""

from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from .road import PiecewiseLinearRoad

GRAVITY = 9.80665


@dataclass(frozen=True)
class DamperLaw:
    """Piecewise-linear damper force in its velocity ``w`` (m/s).

    ``knees``: increasing velocities (m/s); ``slopes``: one more than the
    knees (N s/m), from the most compressive segment to the most extensive;
    the force is continuous and zero at ``w = 0`` (0 must be a knee or lie
    inside a segment).
    """

    knees: tuple
    slopes: tuple

    def offsets(self):
        """Force offsets per segment from continuity and ``D(0) = 0``."""
        knees, slopes = np.asarray(self.knees, float), np.asarray(self.slopes, float)
        home = int(np.searchsorted(knees, 0.0, side="right"))
        off = np.zeros(len(slopes))
        for j in range(home + 1, len(slopes)):
            off[j] = off[j - 1] + (slopes[j - 1] - slopes[j]) * knees[j - 1]
        for j in range(home - 1, -1, -1):
            off[j] = off[j + 1] + (slopes[j + 1] - slopes[j]) * knees[j]
        return off

    def force(self, w, seg):
        return self.slopes[seg] * w + self.offsets()[seg]

    @classmethod
    def bilinear(cls, extension, compression):
        return cls((0.0,), (compression, extension))

    @classmethod
    def linear(cls, c):
        return cls((), (c,))


@dataclass(frozen=True)
class Corner:
    """One axle: spring ``k`` (N/m), damper law, optional wheel
    ``(mu kg, kt N/m, ct N s/m)`` and bump stop ``(compression travel m,
    rate N/m, extension travel m or None, extension rate N/m)``."""

    k: float
    damper: DamperLaw
    wheel: tuple = None
    stop: tuple = None


def road_inputs(distance, height, speed, wheelbase):
    """The two road inputs in time (front, rear) of a profile."""
    s = np.asarray(distance, float)
    h = np.asarray(height, float)
    return (PiecewiseLinearRoad(s / speed, h),
            PiecewiseLinearRoad((s + wheelbase) / speed, h))


def simulate_oracle(m, a1, a2, r2, front, rear, distance, height, speed, t_eval,
                    rtol=1e-12, atol=1e-14, max_restarts=50000, max_step_rad=0.05):
    """Reference motion of the pitch-plane car (module docstring).

    Parameters
    ----------
    m, a1, a2 : float
        Body mass (kg), CG behind the front / ahead of the rear axle (m).
    r2 : float
        Pitch radius of gyration squared (m^2): ``I = m r2``.
    front, rear : Corner
        Both with a wheel or neither.
    distance, height : array_like
        The road profile (m), a repeated distance a jump.
    speed : float
        m/s.
    t_eval : array_like
        Sorted output times (s) from 0; the value after any jump there.
    max_step_rad : float
        Longest solve_ivp step, in radians of the fastest motion: an
        excursion of a switching function shorter than a step can go unseen
        (solve_ivp tests events at the ends of its steps), so a long run on a
        rough road, with more chances of one, takes a fraction of the default.

    Returns
    -------
    dict
        ``t``, ``x`` (T, 2) body heave at the axles, ``xdot``, and with
        wheels ``u``, ``udot``, ``contact`` (T, 2); ``switch_times``,
        ``switch_what`` (list of ``(axle, element, segment)``: element
        ``"damper"``, ``"stop"`` or ``"tyre"``, segment an index, the tyre's
        1 contact / 0 airborne), ``pieces`` (``(t0, t1, dense)`` where
        ``dense(t)`` is the state over ``[t0, t1]``) and ``state_index``
        (names of the state entries).
    """
    corners = (front, rear)
    wheels = front.wheel is not None
    if wheels != (rear.wheel is not None):
        raise ValueError("both corners need a wheel, or neither")
    l = a1 + a2
    inertia = m * r2
    roads = road_inputs(distance, height, speed, l)
    t_eval = np.asarray(t_eval, float)
    T = float(t_eval[-1])
    loads = (GRAVITY * (m * a2 / l + (front.wheel[0] if wheels else 0.0)),
             GRAVITY * (m * a1 / l + (rear.wheel[0] if wheels else 0.0)))
    nq = 4 if wheels else 2
    # State: [zc, th, (u1, u2), zc', th', (u1', u2')].

    def body_at_axles(state):
        zc, th = state[0], state[1]
        vz, vt = state[nq], state[nq + 1]
        return (zc - a1 * th, zc + a2 * th), (vz - a1 * vt, vz + a2 * vt)

    def deflections(state, y, s):
        """d_i, d_i', and with wheels e_i, e_i'."""
        (x1, x2), (v1, v2) = body_at_axles(state)
        if wheels:
            u, ud = state[2:4], state[nq + 2:nq + 4]
            d = (x1 - u[0], x2 - u[1])
            dd = (v1 - ud[0], v2 - ud[1])
            e = (u[0] - y[0], u[1] - y[1])
            ed = (ud[0] - s[0], ud[1] - s[1])
        else:
            d = (x1 - y[0], x2 - y[1])
            dd = (v1 - s[0], v2 - s[1])
            e = ed = (0.0, 0.0)
        return d, dd, e, ed

    def stop_force(i, d, seg):
        st = corners[i].stop
        if st is None or seg == 1:
            return 0.0
        if seg == 0:
            return st[1] * (d + st[0])
        return st[3] * (d - st[2])

    def accelerations(state, y, s, regime):
        d, dd, e, ed = deflections(state, y, s)
        corner_force = []
        for i in range(2):
            c = corners[i]
            f = c.k * d[i] + c.damper.force(dd[i], regime["damper"][i]) + \
                stop_force(i, d[i], regime["stop"][i])
            corner_force.append(f)
        P = (-corner_force[0], -corner_force[1])
        acc = [(P[0] + P[1]) / m, (-a1 * P[0] + a2 * P[1]) / inertia]
        if wheels:
            for i in range(2):
                mu, kt, ct = corners[i].wheel
                tyre = -kt * e[i] - ct * ed[i] if regime["contact"][i] else -loads[i]
                acc.append((corner_force[i] + tyre) / mu)
        return np.array(acc)

    def rhs_factory(t_anchor, y_anchor, s, regime):
        def rhs(t, state):
            y = y_anchor + s * (t - t_anchor)
            return np.concatenate([state[nq:], accelerations(state, y, s, regime)])
        return rhs

    # ---- boundaries of the current segments, as functions > 0 inside ----
    heights = np.asarray(height, float)
    scale_l = max(np.ptp(heights), np.max(np.abs(heights)), 1e-3)
    if wheels:
        scale_l = max(scale_l, max(loads[i] / corners[i].wheel[1] for i in range(2)))
    omega = 0.0
    for c in corners:
        omega = max(omega, np.sqrt(c.k / (m * min(a1, a2) / l)))
        if wheels:
            omega = max(omega, np.sqrt((c.k + c.wheel[1]) / c.wheel[0]))
        if c.stop is not None:
            omega = max(omega, np.sqrt((c.k + max(c.stop[1], c.stop[3] or 0.0))
                                       / (c.wheel[0] if wheels else m * min(a1, a2) / l)))
    scale_v = scale_l * omega
    tol_l, tol_v = 1e-12 * scale_l, 1e-12 * scale_v
    delta_l, delta_v = 0.1 * tol_l, 0.1 * tol_v

    def boundaries(i, kind, seg, d, dd, e, ed):
        """Signed distances (> 0 inside) to the segment's lower and upper
        boundaries (None where there is none), in the element's variable."""
        c = corners[i]
        if kind == "damper":
            kn = c.damper.knees
            lo = dd - kn[seg - 1] if seg > 0 else None
            hi = kn[seg] - dd if seg < len(kn) else None
            return lo, hi
        if kind == "stop":
            st = c.stop
            knees = [-st[0]] + ([st[2]] if st[2] is not None else [])
            lo = d - knees[seg - 1] if seg > 0 else None
            hi = knees[seg] - d if seg < len(knees) else None
            return lo, hi
        mu, kt, ct = c.wheel
        comp = loads[i] / kt - e
        force = comp - ct / kt * ed            # in length units
        h = min(comp, force)
        # In contact while the tyre is compressed and pushes: leave where h
        # drops through zero (continuously the force goes first; a downward
        # road jump can open the gap while a steep ramp after it keeps
        # ct * rate positive); airborne: enter where h rises through zero.
        return (h, None) if seg == 1 else (None, -h)

    def elements():
        out = []
        for i in range(2):
            out.append((i, "damper"))
            if corners[i].stop is not None:
                out.append((i, "stop"))
            if wheels:
                out.append((i, "tyre"))
        return out

    def regime_key(kind):
        return {"damper": "damper", "stop": "stop", "tyre": "contact"}[kind]

    def make_events(t_anchor, y_anchor, s, regime):
        events, tags = [], []
        for i, kind in elements():
            seg = int(regime[regime_key(kind)][i])
            for side in (0, 1):
                def fn(t, state, i=i, kind=kind, seg=seg, side=side):
                    y = y_anchor + s * (t - t_anchor)
                    d, dd, e, ed = deflections(state, y, s)
                    value = boundaries(i, kind, seg, d[i], dd[i], e[i], ed[i])[side]
                    offset = delta_v if kind == "damper" else delta_l
                    return value + offset
                if boundaries(i, kind, seg, 0.0, 0.0, 0.0, 0.0)[side] is None:
                    continue  # no boundary on this side
                fn.terminal = True
                fn.direction = -1.0
                events.append(fn)
                tags.append((i, kind, side))
        return events, tags

    def choose(state, y, s, regime):
        """Regimes after a breakpoint: by sign, then by rate, else kept."""
        new = {k: list(v) for k, v in regime.items()}
        d, dd, e, ed = deflections(state, y, s)
        # One segment per move: a jump of the road rate can carry a damper
        # across all of its knees.
        most = 2 + max(len(c.damper.slopes) for c in corners)
        for _ in range(2 * most):
            changed = False
            for i, kind in elements():
                key = regime_key(kind)
                seg = new[key][i]
                lo, hi = boundaries(i, kind, seg, d[i], dd[i], e[i], ed[i])
                tol = tol_v if kind == "damper" else tol_l
                move = 0
                if lo is not None and lo < -tol:
                    move = -1
                elif hi is not None and hi < -tol:
                    move = +1
                elif (lo is not None and abs(lo) <= tol) or (hi is not None and abs(hi) <= tol):
                    # On a boundary: the rate of the boundary function.
                    side = 0 if (lo is not None and abs(lo) <= tol) else 1
                    eps_t = 1e-9 / max(omega, 1.0)
                    ahead = state + eps_t * np.concatenate(
                        [state[nq:], accelerations(state, y, s, new)])
                    d2, dd2, e2, ed2 = deflections(ahead, y + s * eps_t, s)
                    later = boundaries(i, kind, seg, d2[i], dd2[i], e2[i], ed2[i])[side]
                    now = (lo, hi)[side]
                    rate = (later - now) / eps_t
                    if rate < -tol * omega:
                        move = -1 if side == 0 else +1
                if move:
                    if kind == "tyre":
                        new[key][i] = 1 - seg
                    else:
                        new[key][i] = seg + move
                    changed = True
            if not changed:
                break
        return new

    # ---- outputs ----
    n = t_eval.size
    Z = np.full((n, 2 * nq), np.nan)
    CON = np.zeros((n, 2), dtype=bool)
    switches = []
    pieces = []

    all_t = np.concatenate([r.t for r in roads])
    interior = np.unique(all_t[(all_t > 0) & (all_t < T)])
    bounds = [0.0] + list(interior) + [T]
    state = np.zeros(2 * nq)
    y_start = np.array([r.left_value(0.0) for r in roads])
    state[0] = (a2 * y_start[0] + a1 * y_start[1]) / l
    state[1] = (y_start[1] - y_start[0]) / l
    if wheels:
        state[2:4] = y_start
    home = [int(np.searchsorted(np.asarray(c.damper.knees, float), 0.0, side="right"))
            for c in corners]
    regime = {"damper": home, "stop": [1, 1], "contact": [1, 1]}
    restarts = 0
    for b, tb in enumerate(bounds):
        # Jumps at tb.
        for i in range(2):
            dy = roads[i].jump(tb)
            if dy == 0.0:
                continue
            if wheels:
                mu, kt, ct = corners[i].wheel
                if dy > 0.0 and ct > 0.0:
                    e_before = state[2 + i] - roads[i].left_value(tb)
                    comp = loads[i] / kt - e_before
                    state[nq + 2 + i] += ct * (max(0.0, comp + dy) - max(0.0, comp)) / mu
            else:
                slopes = corners[i].damper.slopes
                c_out = slopes[0] if dy > 0.0 else slopes[-1]
                J = c_out * dy
                Jz, Jt = J, (-a1 * J if i == 0 else a2 * J)
                state[nq] += Jz / m
                state[nq + 1] += Jt / inertia
        if b == len(bounds) - 1:
            break
        te = bounds[b + 1]
        s = np.array([r.right_slope(tb) for r in roads])
        ya = np.array([r.right_value(tb) for r in roads])
        new = choose(state, ya, s, regime)
        if b > 0:
            for i, kind in elements():
                key = regime_key(kind)
                if new[key][i] != regime[key][i]:
                    switches.append((tb, (i, kind, new[key][i])))
        regime = new
        t0 = tb
        while True:
            restarts += 1
            if restarts > max_restarts:
                raise RuntimeError(f"more than {max_restarts} regimes at t = {t0}")
            events, tags = make_events(tb, ya, s, regime)
            # solve_ivp tests event functions only at the ends of its steps: a
            # short excursion (a tyre leaving the road for a millisecond) inside
            # one step would go unseen. Steps of at most 1/20 rad of the fastest
            # motion keep such excursions several steps long.
            sol = solve_ivp(rhs_factory(tb, ya, s, regime), (t0, te), state, method="DOP853",
                            rtol=rtol, atol=atol * scale_l, dense_output=True, events=events,
                            max_step=max_step_rad / omega)
            if sol.status < 0:
                raise RuntimeError(f"solve_ivp failed at t = {t0}: {sol.message}")
            t1 = float(sol.t[-1])
            state = sol.y[:, -1].copy()
            pieces.append((t0, t1, sol.sol))
            mask = (t_eval >= t0) & (t_eval < t1)
            if np.any(mask):
                Z[mask] = sol.sol(t_eval[mask]).T
                if wheels:
                    CON[mask] = np.array(regime["contact"], dtype=bool)
            if sol.status != 1:
                break
            for j, (i, kind, side) in enumerate(tags):
                if sol.t_events[j].size and sol.t_events[j][-1] == t1:
                    key = regime_key(kind)
                    seg = regime[key][i]
                    regime[key][i] = (1 - seg) if kind == "tyre" else (seg - 1 if side == 0
                                                                      else seg + 1)
                    switches.append((t1, (i, kind, regime[key][i])))
            t0 = t1
            if t0 >= te:
                break
    last = t_eval == T
    Z[last] = state
    if wheels:
        CON[last] = np.array(regime["contact"], dtype=bool)
    if np.any(np.isnan(Z)):
        raise RuntimeError("internal error: output times not filled")
    zc, th = Z[:, 0], Z[:, 1]
    vz, vt = Z[:, nq], Z[:, nq + 1]
    out = {
        "t": t_eval,
        "x": np.column_stack([zc - a1 * th, zc + a2 * th]),
        "xdot": np.column_stack([vz - a1 * vt, vz + a2 * vt]),
        "switch_times": np.array([w[0] for w in switches]),
        "switch_what": [w[1] for w in switches],
        "pieces": pieces,
        "state_index": ["zc", "th"] + (["u1", "u2"] if wheels else []),
        "a1": a1, "a2": a2, "nq": nq,
    }
    if wheels:
        out.update(u=Z[:, 2:4].copy(), udot=Z[:, nq + 2:nq + 4].copy(), contact=CON)
    return out


def pitch_square_integral(result, start, stop, nodes=24):
    """``int (x2 - x1)^2 dt`` over ``[start, stop]`` from the oracle's dense
    pieces, by Gauss-Legendre quadrature on each (smooth) piece (m^2 s)."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    total = 0.0
    l = result["a1"] + result["a2"]
    for t0, t1, dense in result["pieces"]:
        a, b = max(t0, start), min(t1, stop)
        if b <= a:
            continue
        # Sub-intervals keep each quadrature on a short span.
        edges = np.linspace(a, b, max(2, int(np.ceil((b - a) / 0.02)) + 1))
        for lo, hi in zip(edges[:-1], edges[1:]):
            t = 0.5 * (hi - lo) * x + 0.5 * (hi + lo)
            th = dense(t)[1]
            total += 0.5 * (hi - lo) * np.sum(w * (l * th) ** 2)
    return total
