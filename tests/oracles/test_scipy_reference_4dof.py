"""Self-checks of the independent 4-DOF scipy reference simulator (a test oracle).

Each test states its tolerance.  Checks: rest and jump bookkeeping (exact),
the stiff-tyre limit against the 2-DOF closed form of a decoupled corner,
energy conservation of the undamped coupled car, and the push-only tyre on a
pothole-like drop (zero force in flight, lift-off / landing order, flight
dynamics mu u'' = fs - P in integrated form).
"""

import numpy as np
import pytest

from . import first_principles as fp
from .scipy_reference_4dof import (body_mass_matrix, simulate_reference_4dof,
                                   static_tyre_loads)

# Car geometry (m = 1500 kg, a1 = 1.144 m, a2 = 1.456 m).
M_BODY, A1, A2 = 1500.0, 1.144, 1.456
L = A1 + A2
R_DEC = np.sqrt(A1 * A2)  # decoupled: Mb diagonal (to rounding)
R_COUP = np.sqrt(1.2)     # coupled
K = np.array([30000.0, 35000.0])
MU = np.array([40.0, 45.0])
KT = np.array([2.0e5, 2.2e5])


def step(t_jump, h):
    return np.array([t_jump, t_jump]), np.array([0.0, h])


def flat():
    return np.array([0.0]), np.array([0.0])


def energy(res, mu, k, kt, Mb):
    """Kinetic + springs + tyres, relative to static (valid in contact, c = 0)."""
    v = res["xdot"]
    kin = 0.5 * np.einsum("ni,ij,nj->n", v, Mb, v) + 0.5 * np.sum(mu * res["udot"] ** 2, axis=1)
    pot = 0.5 * np.sum(k * (res["x"] - res["u"]) ** 2, axis=1) \
        + 0.5 * np.sum(kt * (res["u"] - res["y"]) ** 2, axis=1)
    return kin + pot


@pytest.mark.parametrize("r", [R_DEC, R_COUP, 1.4])
def test_the_oracles_mass_matrix_is_the_rigid_body_transformation(r):
    """body_mass_matrix against T^-T diag(m, m r^2) T^-1 (x1 = z - a1 theta,
    x2 = z + a2 theta), 1e-13; and its static tyre loads by moments: 1e-15."""
    M = fp.body_mass_matrix(M_BODY, A1, A2, r * r)
    np.testing.assert_allclose(body_mass_matrix(M_BODY, A1, A2, r), M, rtol=1e-13,
                               atol=1e-13 * M[0, 0])
    mf, mr = fp.corner_masses(M_BODY, A1, A2)
    np.testing.assert_allclose(static_tyre_loads(M_BODY, A1, A2, MU),
                               fp.GRAVITY * (np.array([mf, mr]) + MU), rtol=1e-15)


def test_rest_and_jump_impulse():
    """At rest on a tilted road: exact rest, F = P.  Upward jump in contact: mu du' = ct dy (1e-12)."""
    t = np.array([0.0, 0.2, 0.3, 0.5])
    ct = np.array([300.0, 250.0])
    P = static_tyre_loads(M_BODY, A1, A2, MU)
    # tilted rest: nothing moves
    res = simulate_reference_4dof(M_BODY, A1, A2, R_COUP, MU, K, [2400, 2100], [800, 700],
                                  KT, ct, [[0.0], [0.0]], [[0.02], [-0.01]], t)
    assert np.all(res["x"] == [0.02, -0.01]) and np.all(res["u"] == [0.02, -0.01])
    assert np.all(res["xdot"] == 0.0) and np.all(res["udot"] == 0.0)
    assert np.allclose(res["tyre_force"], P, rtol=1e-14, atol=0)
    assert np.all(res["contact"]) and res["switch_times"].size == 0
    # upward front step at 0.3 (small: stays in contact); output at 0.3 is after the jump
    h = 0.01
    ft, fh = step(0.3, h)
    rt, rh = flat()
    res = simulate_reference_4dof(M_BODY, A1, A2, R_COUP, MU, K, [2400, 2100], [800, 700],
                                  KT, ct, [ft, rt], [fh, rh], t)
    assert np.all(res["xdot"][:3] == 0.0) and np.all(res["udot"][:2] == 0.0)
    assert res["udot"][2, 0] == pytest.approx(ct[0] * h / MU[0], rel=1e-12)
    assert res["udot"][2, 1] == 0.0 and np.all(res["u"][2] == 0.0)
    assert res["y"][2, 0] == h and res["y"][1, 0] == 0.0
    # F jumps by kt h - ct (du' - 0) = kt h - ct^2 h / mu
    assert res["tyre_force"][2, 0] == pytest.approx(P[0] + KT[0] * h - ct[0] ** 2 * h / MU[0],
                                                    rel=1e-12)
    assert np.all(res["contact"])


def test_stiff_tyre_limit_matches_2dof_closed_form():
    """kt 1e8, mu 1 kg, ct 0, linear damper, small step: x1 vs 2-DOF closed form to 1e-3 h.

    The residual (observed 3.2e-4 h) is physical, not numerical: the tyre is
    a spring kt in series with the suspension, so the wheel does not follow
    the road exactly.  To first order u = y - fs / kt - mu u'' / kt, i.e. the
    body sees the road through a correction of relative size k / kt = 3e-4
    (quasi-static tyre deflection), c / kt = 2e-5 s (a time lag, ~5e-5 h) and
    (omega / omega_wheel)^2 ~ 4e-7.  All are O(1 / kt): the run with kt 1e9
    (h scaled with P / kt to avoid lift-off) gives 3.2e-5 h, ten times less.
    """
    mf = M_BODY * A2 / L
    c = 2000.0
    w = np.sqrt(K[0] / mf)
    zeta = c / (2.0 * np.sqrt(K[0] * mf))
    wd = w * np.sqrt(1.0 - zeta**2)
    P = static_tyre_loads(M_BODY, A1, A2, [1.0, 1.0])
    kt = np.array([1e8, 1e8])
    t_jump, T = 0.1, 1.5
    t = np.union1d(np.linspace(0.0, T, 601), [t_jump])
    tau = np.clip(t - t_jump, 0.0, None)
    x_unit = 1.0 - np.exp(-zeta * w * tau) * (np.cos(wd * tau) - zeta * w / wd * np.sin(wd * tau))
    x_unit[t < t_jump] = 0.0

    def run(kt):
        # h = P / (2 kt) (~4e-5 m for kt 1e8): the wheel overshoot stays below lift-off
        h = 0.5 * P[0] / kt[0]
        ft, fh = step(t_jump, h)
        rt, rh = flat()
        return simulate_reference_4dof(M_BODY, A1, A2, R_DEC, [1.0, 1.0], K, [c, c], [c, c],
                                       kt, [0.0, 0.0], [ft, rt], [fh, rh], t), h

    res, h = run(kt)
    err = np.max(np.abs(res["x"][:, 0] / h - x_unit))
    res9, h9 = run(10 * kt)
    err9 = np.max(np.abs(res9["x"][:, 0] / h9 - x_unit))
    print(f"stiff tyre vs 2-DOF closed form: max |x1 - x_cf| / h = {err:.2e} (kt 1e8), "
          f"{err9:.2e} (kt 1e9)")
    for rr in (res, res9):
        assert np.all(rr["contact"]) and not any("tyre" in s for s in rr["switch_kind"])
        assert np.min(rr["tyre_force"][:, 0]) > 0.0
    assert err < 1e-3
    assert err9 < err  # the residual is the tyre compliance
    # the unexcited rear corner stays at rest (Mb diagonal up to rounding)
    assert np.max(np.abs(res["x"][:, 1])) < 1e-9 * h


def test_undamped_energy_conservation():
    """c = ct = 0, coupled car, front and rear steps, no lift-off: energy constant to 1e-9 rel."""
    # The energy's inertia from first principles, not the oracle's own matrix.
    Mb = fp.body_mass_matrix(M_BODY, A1, A2, R_COUP ** 2)
    assert abs(Mb[0, 1]) > 1.0
    T = 3.0
    t = np.union1d(np.linspace(0.0, T, 1201), [0.1, 0.4])
    ft, fh = step(0.1, 0.01)
    rt, rh = step(0.4, -0.008)
    z = np.zeros(2)
    res = simulate_reference_4dof(M_BODY, A1, A2, R_COUP, MU, K, z, z, KT, z,
                                  [ft, rt], [fh, rh], t)
    assert np.all(res["contact"]) and np.min(res["tyre_force"]) > 0.0
    E = energy(res, MU, K, KT, Mb)
    assert np.all(E[t < 0.1] == 0.0)
    for sel, name in [((t >= 0.1) & (t < 0.4), "after front jump"), (t >= 0.4, "after rear jump")]:
        spread = np.ptp(E[sel]) / np.max(E[sel])
        print(f"4-DOF energy spread {name}: {spread:.2e}")
        assert spread < 1e-9
    # jumps without tyre damping give no impulse; everything moves afterwards
    assert np.all(res["udot"][t == 0.1] == 0.0)
    assert np.ptp(res["x"][t < 0.4, 1]) > 1e-4 and np.ptp(res["u"][t < 0.4, 1]) > 1e-5


POTHOLES = {
    # name: (ct, front road times, front road heights, some landing has gap < 0)
    "step, ct=0": (0.0, [0.1, 0.1], [0.0, -0.15], False),
    "step, ct=300": (300.0, [0.1, 0.1], [0.0, -0.15], False),
    "steep ramp, ct=300": (300.0, [0.1, 0.11], [0.0, -0.15], False),
    # heavy tyre damping: lift-off at the ramp start (breakpoint), re-contact
    # while the tyre is still geometrically compressed (continuous event on
    # F = 0 rising, gap < 0), continuous lift-off, landing at the ramp end
    "long ramp, ct=3000": (3000.0, [0.1, 0.15], [0.0, -0.15], True),
}


@pytest.mark.parametrize("name", list(POTHOLES))
def test_pothole_liftoff_and_landing(name):
    """Large drop: F == 0 in flight, > 0 in contact; lift-off/landing alternate;
    flight obeys mu u'' = fs - P (integrated over each smooth piece) to 1e-9 rel."""
    ct_f, ft, fh, recontact_compressed = POTHOLES[name]
    ct = np.array([ct_f, ct_f])
    ce, cc = np.array([2400.0, 2100.0]), np.array([800.0, 700.0])
    P = static_tyre_loads(M_BODY, A1, A2, MU)
    args = (M_BODY, A1, A2, R_COUP, MU, K, ce, cc, KT, ct, [ft, [0.0]], [fh, [0.0]])
    T = 1.5
    t = np.union1d(np.linspace(0.0, T, 1501), ft)
    res = simulate_reference_4dof(*args, t)

    con, F = res["contact"], res["tyre_force"]
    assert np.any(~con[:, 0])
    assert np.all(F[~con] == 0.0)
    assert np.all(F[con] > 0.0)
    # the tyre would indeed not push in flight, and is compressed in contact
    gap = res["u"] - res["y"] - P / KT
    slope = np.stack([np.where((t >= ft[0]) & (t < ft[1]), (fh[1] - fh[0]) / max(ft[1] - ft[0], 1e-300),
                               0.0), np.zeros_like(t)], axis=1)
    fk = -gap - ct / KT * (res["udot"] - slope)
    hq = np.minimum(-gap, fk)
    assert np.all(hq[~con] <= 1e-12) and np.all(hq[con] >= -1e-12)

    # lift-off and landing alternate, starting with a lift-off, ending landed
    sw_t, kinds = res["switch_times"], res["switch_kind"]
    assert np.all(np.diff(sw_t) >= 0)
    tyre = [(tt, kk) for tt, kk in zip(sw_t, kinds) if kk.startswith("front tyre")]
    assert len(tyre) >= 2
    assert [kk for _, kk in tyre] == ["front tyre liftoff", "front tyre landing"] * (len(tyre) // 2)
    assert tyre[0][0] >= ft[0] and con[-1, 0]  # first lift-off at the drop; landed at T
    # contact output agrees with the switch list
    for tt, c_expect in zip(t, con[:, 0]):
        last = [kk for ts, kk in tyre if ts <= tt]
        assert c_expect == (not last or last[-1].endswith("landing"))
    print(f"pothole ({name}): front tyre switches at "
          + ", ".join(f"{tt:.5f} {kk.split()[-1]}" for tt, kk in tyre))
    # the landing state: tyre force >= 0; gap == 0 (from a real flight) or < 0
    # (re-contact of a tyre still compressed, only possible with ct > 0)
    t_land = np.array([tt for tt, kk in tyre if kk.endswith("landing")])
    resl = simulate_reference_4dof(*args, np.append(t_land, T))
    gap_l = (resl["u"] - resl["y"])[:-1, 0] - P[0] / KT[0]
    assert np.all(resl["contact"][:-1, 0]) and np.all(resl["tyre_force"][:-1, 0] >= 0.0)
    assert np.all(gap_l <= 1e-12)
    assert np.any(gap_l < -1e-6) == recontact_compressed
    if ct_f == 0.0:
        assert np.all(np.abs(gap_l) <= 1e-12)

    # flight dynamics: mu (u'(b) - u'(a)) = c (d(b) - d(a)) + k int d - P (b - a)
    # on every smooth piece [a, b] of every flight (Gauss-Legendre, 24 nodes)
    cuts = np.unique(np.concatenate([sw_t, ft, [0.0, T]]))
    xg, wg = np.polynomial.legendre.leggauss(24)
    pieces = []
    for (t_l, k_l), (t_d, k_d) in zip(tyre[0::2], tyre[1::2]):
        inner = cuts[(cuts > t_l) & (cuts < t_d)]
        edges = np.concatenate([[t_l], inner, [t_d]])
        pieces += [(a, b) for a, b in zip(edges[:-1], edges[1:]) if b - a > 1e-4]
    assert pieces
    nodes = np.concatenate([np.concatenate([[a], 0.5 * (a + b) + 0.5 * (b - a) * xg, [b]])
                            for a, b in pieces])
    order = np.argsort(nodes, kind="stable")
    res2 = simulate_reference_4dof(*args, np.append(nodes[order], T))  # same T: same run
    assert np.array_equal(res2["switch_times"], sw_t)  # outputs do not change the run
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    d = (res2["x"] - res2["u"])[back, 0]
    ud = res2["udot"][back, 0]
    ext = res2["damper_extension"][back, 0]
    worst = 0.0
    for p, (a, b) in enumerate(pieces):
        sl = slice(p * 26, (p + 1) * 26)
        dp, udp, extp = d[sl], ud[sl], ext[sl]
        assert np.all(extp[1:-1] == extp[1])  # one damper branch inside the piece
        c = ce[0] if extp[1] else cc[0]
        int_d = 0.5 * (b - a) * np.sum(wg * dp[1:-1])
        lhs = MU[0] * (udp[-1] - udp[0])
        rhs = c * (dp[-1] - dp[0]) + K[0] * int_d - P[0] * (b - a)
        scale = max(abs(P[0] * (b - a)), abs(c * (dp[-1] - dp[0])), abs(K[0] * int_d))
        worst = max(worst, abs(lhs - rhs) / scale)
    print(f"pothole ({name}): {len(pieces)} flight pieces, worst rel. residual of "
          f"mu du' = int (fs - P) dt: {worst:.2e}")
    assert worst < 1e-9


def test_restart_cap():
    ft, fh = step(0.1, -0.15)
    z = np.zeros(2)
    with pytest.raises(RuntimeError):
        simulate_reference_4dof(M_BODY, A1, A2, R_COUP, MU, K, [2400, 2100], [800, 700], KT, z,
                                [ft, [0.0]], [fh, [0.0]], np.linspace(0, 1, 11), max_restarts=3)
