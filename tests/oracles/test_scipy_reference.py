"""Self-checks of the independent scipy reference simulator (the test oracle).

Each test states its tolerance.  Closed forms are used wherever they exist:
the decoupled single corner (``r^2 = a1 a2`` makes M diagonal) with a linear
or an ideal (``c_comp = 0``) damper, energy conservation of the undamped
coupled car, and the matrix exponential of the linear coupled car under ramp
and step inputs.
"""

import numpy as np
import pytest
from scipy.linalg import expm

from . import first_principles as fp
from .pitch_plane import Corner, DamperLaw, simulate_oracle
from .scipy_reference import simulate_reference

# Car geometry used throughout (m = 1500 kg, a1 = 1.144 m, a2 = 1.456 m).
M_BODY, A1, A2 = 1500.0, 1.144, 1.456
L = A1 + A2
K = np.array([30000.0, 35000.0])


def mass_matrix(r2):
    return (M_BODY / L**2) * np.array([[A2**2 + r2, A1 * A2 - r2],
                                       [A1 * A2 - r2, A1**2 + r2]])


M_DEC = mass_matrix(A1 * A2)  # decoupled: diagonal, corner masses m a2/l, m a1/l
M_COUP = mass_matrix(1.2)     # coupled: r^2 != a1 a2


def step(t_jump, h):
    return np.array([t_jump, t_jump]), np.array([0.0, h])


def flat():
    return np.array([0.0]), np.array([0.0])


def test_decoupled_mass_matrix_is_diagonal():
    assert M_DEC[0, 1] == 0.0 and M_DEC[1, 0] == 0.0
    assert np.isclose(M_DEC[0, 0], M_BODY * A2 / L)
    assert np.isclose(M_DEC[1, 1], M_BODY * A1 / L)


@pytest.mark.parametrize("r2", [A1 * A2, 1.2, 0.7 * A1 * A2])
def test_closed_form_mass_matrix_is_the_rigid_body_transformation(r2):
    """The closed form used here (and by halfcar and the 4-DOF oracle) against
    T^-T diag(m, m r^2) T^-1 with x1 = z - a1 theta, x2 = z + a2 theta: 1e-13."""
    M = fp.body_mass_matrix(M_BODY, A1, A2, r2)
    np.testing.assert_allclose(mass_matrix(r2), M, rtol=1e-13, atol=1e-13 * M[0, 0])


@pytest.mark.parametrize("road", ["step", "ramp"])
def test_agrees_with_the_independent_pitch_plane_oracle(road):
    """Two oracles written apart (axle coordinates with M; CG heave and pitch
    with m and I), the coupled car with bilinear dampers: 1e-9 of the height
    on x, 1e-9 h times 2 pi 10 Hz on x'."""
    r2, h, speed = 1.2, 0.05, 8.0
    ce, cc = (2400.0, 2100.0), (800.0, 700.0)
    profile = fp.step_profile(h, 0.3) if road == "step" else fp.ramp_profile(h, 0.4, 0.3)
    t = np.linspace(0.0, 2.5, 1251)
    times, heights = fp.road_in_time(*profile, speed, A1, A2)
    ours = simulate_reference(fp.body_mass_matrix(M_BODY, A1, A2, r2), K, ce, cc, times,
                              heights, t)
    corners = [Corner(K[i], DamperLaw.bilinear(ce[i], cc[i])) for i in range(2)]
    other = simulate_oracle(M_BODY, A1, A2, r2, *corners, *profile, speed, t)
    assert np.max(np.abs(ours["q"] - other["x"])) <= 1e-9 * h
    assert np.max(np.abs(ours["qdot"] - other["xdot"])) <= 1e-9 * h * 2 * np.pi * 10


@pytest.mark.parametrize("t_jump", [0.0, 0.25])
def test_decoupled_linear_damper_step(t_jump):
    """Linear damper, front step h: closed form to 1e-9 h (position), 1e-9 h w (velocity)."""
    h, c = 0.05, 2000.0
    mf = M_DEC[0, 0]
    w = np.sqrt(K[0] / mf)
    zeta = c / (2.0 * np.sqrt(K[0] * mf))
    wd = w * np.sqrt(1.0 - zeta**2)
    T = 4.0
    t = np.union1d(np.linspace(0.0, T, 801), [t_jump])
    ft, fh = step(t_jump, h)
    rt, rh = flat()
    res = simulate_reference(M_DEC, K, [c, c], [c, c], [ft, rt], [fh, rh], t)

    tau = np.clip(t - t_jump, 0.0, None)
    env = np.exp(-zeta * w * tau)
    x_exact = h * (1.0 - env * (np.cos(wd * tau) - zeta * w / wd * np.sin(wd * tau)))
    v_exact = h * env * (2 * zeta * w * np.cos(wd * tau)
                         + (wd**2 - (zeta * w) ** 2) / wd * np.sin(wd * tau))
    before = t < t_jump
    x_exact[before] = 0.0
    v_exact[before] = 0.0

    err_x = np.max(np.abs(res["q"][:, 0] - x_exact)) / h
    err_v = np.max(np.abs(res["qdot"][:, 0] - v_exact)) / (h * w)
    print(f"decoupled linear step (t_jump={t_jump}): rel err x {err_x:.2e}, v {err_v:.2e}")
    assert err_x < 1e-9
    assert err_v < 1e-9
    # the output at the jump time carries the post-jump velocity c h / m_f
    i_j = np.flatnonzero(t == t_jump)[0]
    assert res["qdot"][i_j, 0] == pytest.approx(c * h / mf, rel=1e-12)
    # the unexcited rear corner stays exactly at rest
    assert np.all(res["q"][:, 1] == 0.0) and np.all(res["qdot"][:, 1] == 0.0)
    assert not np.any(res["switch_axle"] == 1)


def ideal_damper_closed_form(t, w, zeta, n_phases):
    """Unit step at t=0, damping only in extension: piecewise closed form.

    Returns (x(t) on t within the first n_phases phases, phase end times, extreme heights).
    Each phase starts at rest from an extremum (w = x'); extension phases are
    damped, compression phases are undamped half-periods.
    """
    wd = w * np.sqrt(1.0 - zeta**2)
    a = zeta * w
    x = np.full_like(t, np.nan)
    t0, amp = 0.0, -1.0  # deviation from the new equilibrium (= 1)
    ends, heights = [], []
    for p in range(n_phases):
        extension = p % 2 == 0
        dur = np.pi / wd if extension else np.pi / w
        sel = (t >= t0) & (t <= t0 + dur)
        tau = t[sel] - t0
        if extension:
            x[sel] = 1.0 + amp * np.exp(-a * tau) * (np.cos(wd * tau) + a / wd * np.sin(wd * tau))
            amp = -amp * np.exp(-a * dur)
        else:
            x[sel] = 1.0 + amp * np.cos(w * tau)
            amp = -amp
        t0 += dur
        ends.append(t0)
        heights.append(1.0 + amp)
    return x, np.array(ends), np.array(heights)


@pytest.mark.parametrize("zeta", [0.5, 0.3, 0.8])
def test_ideal_damper_extrema(zeta):
    """c_comp = 0, unit step: switch times and extrema to 1e-8 (s and h), trajectory to 1e-8 h."""
    mf = M_DEC[0, 0]
    w = np.sqrt(K[0] / mf)
    wd = w * np.sqrt(1.0 - zeta**2)
    cext = 2.0 * zeta * np.sqrt(K * np.diag(M_DEC))
    V = np.exp(-np.pi * zeta / np.sqrt(1.0 - zeta**2))
    t_ext = np.array([np.pi / wd, np.pi / wd + np.pi / w, 2 * np.pi / wd + np.pi / w])
    h_ext = np.array([1.0 + V, 1.0 - V, 1.0 + V**2])

    T = 2 * np.pi / wd + 2 * np.pi / w + 0.1
    t = np.union1d(np.linspace(0.0, T, 1501), t_ext)
    ft, fh = step(0.0, 1.0)
    rt, rh = flat()
    res = simulate_reference(M_DEC, K, cext, [0.0, 0.0], [ft, rt], [fh, rh], t)

    # no impulse for an upward step with c_comp = 0
    assert res["qdot"][0, 0] == 0.0
    # switch times of the front damper are the extrema
    front = res["switch_axle"] == 0
    sw = res["switch_times"][front]
    br = [b for b, f in zip(res["switch_branch"], front) if f]
    assert len(sw) >= 4
    assert br[:4] == ["compression", "extension", "compression", "extension"]
    err_t = np.max(np.abs(sw[:3] - t_ext))
    # heights at the (analytic) extremum times
    idx = np.searchsorted(t, t_ext)
    err_h = np.max(np.abs(res["q"][idx, 0] - h_ext))
    # whole trajectory over the first four phases
    x_cf, ends, heights = ideal_damper_closed_form(t, w, zeta, 4)
    assert np.allclose(heights[:3], h_ext, rtol=0, atol=1e-14)
    ok = ~np.isnan(x_cf)
    err_x = np.max(np.abs(res["q"][ok, 0] - x_cf[ok]))
    print(f"ideal damper zeta={zeta}: switch-time err {err_t:.2e} s, "
          f"extremum err {err_h:.2e}, trajectory err {err_x:.2e}")
    assert err_t < 1e-8
    assert err_h < 1e-8
    assert err_x < 1e-8
    assert np.abs(sw[3] - ends[3]) < 1e-8
    # the rear corner (w = 0 identically) never switches
    assert not np.any(res["switch_axle"] == 1)


def test_undamped_energy_conservation_coupled():
    """c = 0, coupled M, front step at 0 and rear step at 0.4: energy constant to 1e-9 rel."""
    assert abs(M_COUP[0, 1]) > 1.0
    T = 5.0
    t = np.union1d(np.linspace(0.0, T, 2001), [0.4])
    ft, fh = step(0.0, 0.05)
    rt, rh = step(0.4, 0.03)
    z = np.zeros(2)
    res = simulate_reference(M_COUP, K, z, z, [ft, rt], [fh, rh], t)
    y = np.stack([np.where(t >= 0.0, 0.05, 0.0), np.where(t >= 0.4, 0.03, 0.0)], axis=1)
    v, q = res["qdot"], res["q"]
    E = 0.5 * np.einsum("ni,ij,nj->n", v, M_COUP, v) + 0.5 * np.sum(K * (q - y) ** 2, axis=1)
    for sel, name in [(t < 0.4, "before rear jump"), (t >= 0.4, "after rear jump")]:
        spread = np.ptp(E[sel]) / np.max(E[sel])
        print(f"energy spread {name}: {spread:.2e}")
        assert spread < 1e-9
    # both axles actually move (coupling works)
    assert np.ptp(q[t < 0.4, 1]) > 1e-3


def test_linear_coupled_ramp_and_step_vs_expm():
    """Linear dampers, coupled M, ramps + a downward step: matches expm to 1e-9 (rel. to 0.04 m)."""
    c = np.array([2000.0, 1800.0])
    ft, fh = np.array([0.1, 0.3]), np.array([0.0, 0.04])
    rt, rh = np.array([0.3, 0.5, 1.0, 1.0]), np.array([0.0, 0.04, 0.04, 0.02])
    T = 2.0
    t = np.union1d(np.linspace(0.0, T, 801), [0.1, 0.3, 0.5, 1.0])
    res = simulate_reference(M_COUP, K, c, c, [ft, rt], [fh, rh], t)

    # augmented linear system z = [q, v, y, y'], y'' = 0 inside a piece
    Minv = np.linalg.inv(M_COUP)
    A = np.zeros((8, 8))
    A[0:2, 2:4] = np.eye(2)
    A[2:4, 0:2] = -Minv @ np.diag(K)
    A[2:4, 2:4] = -Minv @ np.diag(c)
    A[2:4, 4:6] = Minv @ np.diag(K)
    A[2:4, 6:8] = Minv @ np.diag(c)
    A[4:6, 6:8] = np.eye(2)
    # (start, y at start, slope, impulse at start) for each piece
    pieces = [(0.0, [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]),
              (0.1, [0.0, 0.0], [0.2, 0.0], [0.0, 0.0]),
              (0.3, [0.04, 0.0], [0.0, 0.2], [0.0, 0.0]),
              (0.5, [0.04, 0.04], [0.0, 0.0], [0.0, 0.0]),
              (1.0, [0.04, 0.02], [0.0, 0.0], [0.0, c[1] * -0.02])]
    ends = [p[0] for p in pieces[1:]] + [np.inf]
    q_ex = np.zeros((t.size, 2))
    v_ex = np.zeros((t.size, 2))
    qv = np.zeros(4)
    for (t0, y0, s, imp), t1 in zip(pieces, ends):
        qv[2:] += Minv @ np.asarray(imp)
        z0 = np.concatenate([qv, y0, s])
        for n in np.flatnonzero((t >= t0) & (t < t1)):
            zn = expm(A * (t[n] - t0)) @ z0
            q_ex[n], v_ex[n] = zn[0:2], zn[2:4]
        if np.isfinite(t1):
            qv = (expm(A * (t1 - t0)) @ z0)[:4]
    err_q = np.max(np.abs(res["q"] - q_ex)) / 0.04
    err_v = np.max(np.abs(res["qdot"] - v_ex)) / np.max(np.abs(v_ex))
    print(f"linear coupled ramp/step vs expm: rel err q {err_q:.2e}, v {err_v:.2e}")
    assert err_q < 1e-9
    assert err_v < 1e-9


def test_jump_impulse_direction():
    """Upward step uses c_comp, downward step uses c_ext: post-jump velocity exact to 1e-12 rel."""
    h = 0.02
    ce, cc = np.array([3000.0, 2500.0]), np.array([1000.0, 800.0])
    ft, fh = step(0.0, h)
    rt, rh = step(0.0, -h)
    res = simulate_reference(M_DEC, K, ce, cc, [ft, rt], [fh, rh], [0.0, 0.5])
    assert res["qdot"][0, 0] == pytest.approx(cc[0] * h / M_DEC[0, 0], rel=1e-12)
    assert res["qdot"][0, 1] == pytest.approx(-ce[1] * h / M_DEC[1, 1], rel=1e-12)
    assert np.all(res["q"][0] == 0.0)  # q is continuous across the jump


def test_restart_cap():
    mf = M_DEC[0, 0]
    cext = 2 * 0.3 * np.sqrt(K[0] * mf)
    ft, fh = step(0.0, 1.0)
    rt, rh = flat()
    with pytest.raises(RuntimeError):
        simulate_reference(M_DEC, K, [cext, cext], [0.0, 0.0], [ft, rt], [fh, rh],
                           np.linspace(0, 5, 11), max_restarts=2)
