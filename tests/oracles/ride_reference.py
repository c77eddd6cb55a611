"""Independent exact reference for ride metrics of a *linear* pitch-plane car.

A test oracle only: it never imports halfcar. The car is written from first
principles (body heave ``x1``, ``x2`` at the axles, optional wheels ``u1``,
``u2`` on tyres that stay in contact), the road is piecewise linear in time
at each axle (the rear the front delayed by ``l/v``), and the ISO 2631-1
weighting is realised by ``scipy.signal.tf2ss`` of the product of its four
stage polynomials, built here from the ISO 2631-1 Table A.1 numbers (not by
halfcar's cascade). Between road breakpoints car, road and filter are one
LTI system ``X' = F X``: its exact solution is ``expm(F t) X0``; a road
jump is a Dirac pulse of road rate, so the velocities jump by ``M^-1 C_r dy``
and the filter by ``B (s . dv)``. Integrals of ``y^2`` and ``y^4`` of the
weighted output come from 12-point Gauss-Legendre on pieces of at most
``piece`` seconds of that exact solution (the integrand is smooth on each
piece; the rule is exact to round-off for pieces far shorter than the
fastest filter period).
"""

import math

import numpy as np
from numpy.polynomial.legendre import leggauss
from scipy import signal
from scipy.linalg import expm, matrix_balance

ISO = {  # ISO 2631-1:1997 Table A.1 (Hz, -)
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "We": (0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None),
}


def weighting(name):
    """``(A, B, C)`` of the analog weighting, from its polynomials (D = 0)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = ISO[name]
    w = [2 * math.pi * f for f in (f1, f2, f3, f4)]
    q = 1 / math.sqrt(2)
    num = np.polymul(np.polymul([1, 0, 0], [w[1] ** 2]),
                     [w[3] ** 2 / w[2], w[3] ** 2])
    den = np.polymul(np.polymul([1, w[0] / q, w[0] ** 2], [1, w[1] / q, w[1] ** 2]),
                     [1, w[3] / q4, w[3] ** 2])
    if f5 is not None:
        w5, w6 = 2 * math.pi * f5, 2 * math.pi * f6
        num = np.polymul(num, [1, w5 / q5, w5 ** 2])
        den = np.polymul(den, [1, w6 / q6, w6 ** 2])
    a, b, c, d = signal.tf2ss(num, den)
    assert abs(d).max() == 0.0
    # The companion form spans many decades (w2^4 ~ 1e11); a diagonal
    # similarity (LAPACK's balancing) brings its entries together.
    _, (scale, perm) = matrix_balance(a, separate=True, permute=False)
    a = a * (1.0 / scale)[:, None] * scale[None, :]
    return a, b[:, 0] / scale, c[0] * scale


def car_matrices(m, a1, a2, r2, k, c, wheels=None):
    """``M, K, C, Kr, Cr`` with ``M q'' = -K q - C q' + Kr y + Cr y'``.

    ``q = [x1, x2]`` or ``[x1, x2, u1, u2]``; ``k, c`` per axle; ``wheels``:
    ``[(mu, kt, ct), (mu, kt, ct)]`` or None.
    """
    l = a1 + a2
    # Kinetic energy of a rigid body: zc = (a2 x1 + a1 x2)/l, th = (x2 - x1)/l.
    t = np.array([[a2 / l, a1 / l], [-1 / l, 1 / l]])
    mb = t.T @ np.diag([m, m * r2]) @ t
    n = 2 if wheels is None else 4
    mm = np.zeros((n, n))
    mm[:2, :2] = mb
    kk = np.zeros((n, n))
    cc = np.zeros((n, n))
    kr = np.zeros((n, 2))
    cr = np.zeros((n, 2))
    for i in range(2):
        if wheels is None:
            kk[i, i] += k[i]
            cc[i, i] += c[i]
            kr[i, i] = k[i]
            cr[i, i] = c[i]
        else:
            mu, kt, ct = wheels[i]
            mm[2 + i, 2 + i] = mu
            for (p, q), s in (((i, i), 1), ((i, 2 + i), -1), ((2 + i, i), -1),
                              ((2 + i, 2 + i), 1)):
                kk[p, q] += s * k[i]
                cc[p, q] += s * c[i]
            kk[2 + i, 2 + i] += kt
            cc[2 + i, 2 + i] += ct
            kr[2 + i, i] = kt
            cr[2 + i, i] = ct
    return mm, kk, cc, kr, cr


def ride_integrals(mats, seat_row, filt, road_front, wheelbase, speed, duration, skip=0.0,
                   piece=2e-3):
    """``(int y^2, int y^4)`` over ``[skip, duration]`` of the weighted output.

    Parameters
    ----------
    mats : (M, K, C, Kr, Cr)
    seat_row : ndarray, shape (n,)
        The acceleration the filter hears: ``s . q''``.
    filt : (A, B, C)
    road_front : list of (t, height_before, height_after, slope_after)
        The front road's breakpoints in time order from t = 0 (the rear is
        the same delayed by ``wheelbase / speed``); before the first the
        road is flat at its first height.
    """
    mm, kk, cc, kr, cr = mats
    a_f, b_f, c_f = filt
    n = mm.shape[0]
    nw = a_f.shape[0]
    minv = np.linalg.inv(mm)
    size = 2 * n + nw + 4
    iq, iv, iw, iy, iyd = 0, n, 2 * n, 2 * n + nw, 2 * n + nw + 2
    f = np.zeros((size, size))
    f[iq:iq + n, iv:iv + n] = np.eye(n)
    acc_rows = np.zeros((n, size))
    acc_rows[:, iq:iq + n] = -minv @ kk
    acc_rows[:, iv:iv + n] = -minv @ cc
    acc_rows[:, iy:iy + 2] = minv @ kr
    acc_rows[:, iyd:iyd + 2] = minv @ cr
    f[iv:iv + n] = acc_rows
    f[iw:iw + nw, iw:iw + nw] = a_f
    f[iw:iw + nw] += np.outer(b_f, seat_row @ acc_rows)
    f[iy:iy + 2, iyd:iyd + 2] = np.eye(2)
    out_row = np.zeros(size)
    out_row[iw:iw + nw] = c_f
    delay = wheelbase / speed
    events = sorted([(t, 0, hb, ha, s) for t, hb, ha, s in road_front] +
                    [(t + delay, 1, hb, ha, s) for t, hb, ha, s in road_front])
    x = np.zeros(size)
    y0 = road_front[0][1]
    x[iy:iy + 2] = y0
    # Static equilibrium on the starting road: q = rigid follow of y0.
    x[iq:iq + n] = y0
    nodes, weights = leggauss(12)
    sq = qu = 0.0
    t = 0.0

    maps = {}

    def exp_f(tau):
        # Whole pieces repeat the same few times: each map is computed once.
        if tau not in maps:
            maps[tau] = expm(f * tau)
        return maps[tau]

    def advance(x, t, t1):
        nonlocal sq, qu
        while t < t1:
            h = min(piece, t1 - t)
            lo, hi = max(t, skip), t + h
            if hi > lo:
                for xi, wi in zip(nodes, weights):
                    # The node's time from the piece's start t.
                    tau = (lo - t) + 0.5 * (hi - lo) * (xi + 1.0)
                    y = out_row @ (exp_f(tau) @ x)
                    sq += 0.5 * (hi - lo) * wi * y * y
                    qu += 0.5 * (hi - lo) * wi * y ** 4
            x = exp_f(h) @ x
            t += h
        return x, t

    for te, axle, hb, ha, s in events + [(duration, -1, 0, 0, 0)]:
        te = min(te, duration)
        x, t = advance(x, t, te)
        if axle < 0 or t >= duration:
            break
        dy = np.zeros(2)
        dy[axle] = ha - hb
        if dy[axle] != 0.0:
            dv = minv @ cr @ dy
            x[iv:iv + n] += dv
            x[iw:iw + nw] += b_f * (seat_row @ dv)
            x[iy + axle] = ha
        x[iyd + axle] = s
    return sq, qu
