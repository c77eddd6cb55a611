"""The model API: derived properties against closed forms, and bad input.

Expected inertia from first principles (tests/oracles/first_principles.py):
the mass matrix by the rigid-body transformation of ``diag(m, m DI a1 a2)``
to the axle coordinates, never halfcar's own ``mass_matrix``.
"""

import math

import numpy as np
import scipy.linalg
import pytest

import halfcar as hc

from ..conftest import SEDAN_A1, SEDAN_A2, SEDAN_MASS, corner_car
from ..oracles import first_principles as fp


def test_geometry_and_corner_masses(sedan):
    assert sedan.wheelbase == pytest.approx(2.6, rel=1e-15)
    assert sedan.epsilon == pytest.approx(0.44, rel=1e-15)
    assert sedan.front_mass == pytest.approx(SEDAN_MASS * 0.56, rel=1e-15)
    assert sedan.rear_mass == pytest.approx(SEDAN_MASS * 0.44, rel=1e-15)
    assert sedan.front_frequency == pytest.approx(1.0, rel=1e-14)
    assert sedan.rear_frequency == pytest.approx(1.2, rel=1e-14)
    assert sedan.front_damping_ratio == pytest.approx(0.5, rel=1e-14)
    assert sedan.rear.damper.kind == "ideal"


def test_unit_dynamic_index_decouples_exactly(sedan):
    m = sedan.mass_matrix
    # r^2 = a1 a2 exactly: the off-diagonal is an exact zero, not 1e-16.
    assert m[0, 1] == 0.0 and m[1, 0] == 0.0
    assert m[0, 0] == pytest.approx(SEDAN_MASS * SEDAN_A2 / (SEDAN_A1 + SEDAN_A2), rel=1e-15)
    assert m[1, 1] == pytest.approx(SEDAN_MASS * SEDAN_A1 / (SEDAN_A1 + SEDAN_A2), rel=1e-15)
    # Decoupled modes: the corner frequencies, nodes at the other axle.
    freqs = sorted([sedan.front_frequency, sedan.rear_frequency])
    np.testing.assert_allclose(sedan.modal_frequencies, freqs, rtol=1e-13)
    np.testing.assert_allclose(sorted(sedan.nodes), [0.0, SEDAN_A1 + SEDAN_A2],
                               atol=1e-12)


@pytest.mark.parametrize("di", [0.8, 1.2])
def test_coupled_modes_match_generalised_eigenproblem(di):
    car = corner_car(dynamic_index=di)
    # Oracle: eigenvalues of M^-1 K by numpy's general solver, M by the
    # rigid-body transformation and K from the ride frequencies (1.0, 1.2 Hz).
    mf, mr = fp.corner_masses(SEDAN_MASS, SEDAN_A1, SEDAN_A2)
    K = np.diag([fp.corner_from_ride(1.0, 0.5, mf)[0], fp.corner_from_ride(1.2, 0.5, mr)[0]])
    M = fp.body_mass_matrix(SEDAN_MASS, SEDAN_A1, SEDAN_A2, di * SEDAN_A1 * SEDAN_A2)
    lam = np.sort(np.linalg.eigvals(np.linalg.solve(M, K)).real)
    np.testing.assert_allclose(car.modal_frequencies,
                               np.sqrt(lam) / (2 * math.pi), rtol=1e-12)
    for mode in car.modes:
        # The node is where the mode shape crosses zero along the wheelbase.
        x1, x2 = mode.shape
        assert x1 + mode.node / (SEDAN_A1 + SEDAN_A2) * (x2 - x1) == pytest.approx(0.0, abs=1e-12)
        residual = (K - (2 * math.pi * mode.frequency) ** 2 * M) @ mode.shape
        assert np.max(np.abs(residual)) <= 1e-9 * K[0, 0]


@pytest.mark.parametrize("di", [0.7, 1.0, 1.3])
def test_mass_matrix_is_rigid_body_inertia(di):
    """M of the axle coordinates against the transformation of diag(m, m r^2),
    r^2 = DI a1 a2 (1e-13 relative), and the kinetic energy of the body in
    (z, theta) against that in (x1, x2), theta = (x2 - x1) / l nose down."""
    car = corner_car(dynamic_index=di)
    r2 = di * SEDAN_A1 * SEDAN_A2
    assert car.pitch_radius_squared == pytest.approx(r2, rel=1e-15)
    assert car.pitch_inertia == pytest.approx(SEDAN_MASS * r2, rel=1e-15)
    M = fp.body_mass_matrix(SEDAN_MASS, SEDAN_A1, SEDAN_A2, r2)
    np.testing.assert_allclose(car.mass_matrix, M, rtol=1e-13, atol=1e-13 * M[0, 0])
    rng = np.random.default_rng(3)
    l = SEDAN_A1 + SEDAN_A2
    for _ in range(5):
        v1, v2 = rng.normal(size=2)
        vx = (SEDAN_A2 * v1 + SEDAN_A1 * v2) / l
        vth = (v2 - v1) / l
        ke_body = 0.5 * SEDAN_MASS * vx ** 2 + 0.5 * SEDAN_MASS * r2 * vth ** 2
        qd = np.array([v1, v2])
        assert 0.5 * qd @ car.mass_matrix @ qd == pytest.approx(ke_body, rel=1e-13)


def test_three_pitch_parameters_agree():
    s = hc.Suspension(30000.0, hc.Damper.linear(1000.0))
    by_di = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, s, s, dynamic_index=1.1)
    r = math.sqrt(1.1 * SEDAN_A1 * SEDAN_A2)
    by_r = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, s, s, pitch_radius=r)
    by_i = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, s, s,
                      pitch_inertia=SEDAN_MASS * r * r)
    M = fp.body_mass_matrix(SEDAN_MASS, SEDAN_A1, SEDAN_A2, 1.1 * SEDAN_A1 * SEDAN_A2)
    for v in (by_di, by_r, by_i):
        assert v.dynamic_index == pytest.approx(1.1, rel=1e-14)
        np.testing.assert_allclose(v.mass_matrix, M, rtol=1e-13)


def test_from_ride_round_trip():
    s = hc.Suspension.from_ride(1.3, 0.35, 640.0, compression_ratio=1 / 3)
    assert s.frequency(640.0) == pytest.approx(1.3, rel=1e-14)
    assert s.damping_ratio(640.0) == pytest.approx(0.35, rel=1e-14)
    assert s.damper.compression == pytest.approx(s.damper.extension / 3, rel=1e-15)
    assert s.damper.kind == "bilinear"
    assert hc.Suspension.from_ride(1.0, 0.3, 600.0).damper.kind == "linear"


def test_damper_constructors_and_force():
    assert hc.Damper.linear(100.0) == hc.Damper(100.0, 100.0)
    assert hc.Damper.ideal(100.0) == hc.Damper(100.0, 0.0)
    d = hc.Damper.bilinear(300.0, 100.0)
    np.testing.assert_array_equal(d.force([-2.0, 0.0, 2.0]), [-200.0, 0.0, 600.0])


def test_replace_keeps_exact_decoupling(sedan):
    stiffer = sedan.replace(rear=hc.Suspension(50000.0, sedan.rear.damper))
    assert stiffer.mass_matrix[0, 1] == 0.0
    assert stiffer.rear.stiffness == 50000.0


# ---- bad input: ValueError naming parameter, value, unit, allowed range ----

def _susp():
    return hc.Suspension(30000.0, hc.Damper.linear(1000.0))


@pytest.mark.parametrize("kwargs, words", [
    (dict(mass=-1500.0), ["Vehicle.mass", "-1500.0", "kg", "> 0"]),
    (dict(mass=float("nan")), ["Vehicle.mass", "nan", "kg"]),
    (dict(mass=float("inf")), ["Vehicle.mass", "inf"]),
    (dict(mass="heavy"), ["Vehicle.mass", "'heavy'", "str"]),
    (dict(a1=0.0), ["Vehicle.a1", "0.0", "m", "> 0"]),
    (dict(a1=-1.0), ["Vehicle.a1", "-1.0 m"]),
    (dict(a2=0.0), ["Vehicle.a2"]),
    (dict(dynamic_index=None), ["exactly one", "got 0"]),
    (dict(pitch_radius=1.2), ["exactly one", "pitch_radius", "dynamic_index"]),
    (dict(dynamic_index=-1.0), ["Vehicle.dynamic_index", "-1.0", "> 0"]),
    (dict(dynamic_index=float("nan")), ["Vehicle.dynamic_index", "nan"]),
    (dict(front="soft"), ["Vehicle.front", "Suspension"]),
])
def test_bad_vehicle(kwargs, words):
    args = dict(mass=SEDAN_MASS, a1=SEDAN_A1, a2=SEDAN_A2, front=_susp(),
                rear=_susp(), dynamic_index=1.0)
    args.update(kwargs)
    with pytest.raises(ValueError) as err:
        hc.Vehicle(**args)
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize("make, words", [
    (lambda: hc.Damper(-1.0, 0.0), ["Damper.extension", "-1.0", "N s/m", ">= 0"]),
    (lambda: hc.Damper(1.0, float("nan")), ["Damper.compression", "nan"]),
    (lambda: hc.Damper.ideal(-5.0), ["Damper.ideal(c)", "-5.0"]),
    (lambda: hc.Suspension(0.0, hc.Damper.linear(1.0)), ["Suspension.stiffness", "0.0", "N/m", "> 0"]),
    (lambda: hc.Suspension(1.0, 3.0), ["Suspension.damper", "Damper"]),
    (lambda: hc.Suspension.from_ride(0.0, 0.5, 600.0), ["frequency", "Hz", "> 0"]),
    (lambda: hc.Suspension.from_ride(1.0, -0.5, 600.0), ["damping_ratio", "-0.5", ">= 0"]),
    (lambda: hc.Suspension.from_ride(1.0, 0.5, 0.0), ["corner_mass", "kg"]),
    (lambda: hc.Suspension.from_ride(1.0, 0.5, 600.0, -1.0), ["compression_ratio"]),
])
def test_bad_suspension(make, words):
    with pytest.raises(ValueError) as err:
        make()
    for word in words:
        assert word in str(err.value)


def cg_matrices(m, a1, a2, r2, k, c, wheels=None):
    """M, K, C in (zc, th[, u1, u2]) from first principles: the body's CG heave
    and pitch (nose down), corner i at x_i = zc -+ a_i th (the oracle's own)."""
    arm = np.array([[1.0, -a1], [1.0, a2]])  # rows: x1, x2 in (zc, th)
    n = 4 if wheels else 2
    M = np.zeros((n, n))
    M[0, 0], M[1, 1] = m, m * r2
    K = np.zeros((n, n))
    C = np.zeros((n, n))
    for i in range(2):
        g = np.zeros(n)  # the corner's deflection x_i - u_i as a row on q
        g[:2] = arm[i]
        if wheels:
            g[2 + i] = -1.0
        K += k[i] * np.outer(g, g)
        C += c[i] * np.outer(g, g)
        if wheels:
            mu, kt, ct = wheels[i]
            M[2 + i, 2 + i] = mu
            K[2 + i, 2 + i] += kt
            C[2 + i, 2 + i] += ct
    return M, K, C


def test_modes_with_wheels_against_an_eigen_solve():
    k, c = (30000.0, 36000.0), (2400.0, 2100.0)
    wheels = ((40.0, 2.0e5, 150.0), (45.0, 2.5e5, 100.0))
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2,
                     *(hc.Suspension(k[i], hc.Damper(c[i], c[i] / 3), wheel=hc.Wheel(*wheels[i]))
                       for i in range(2)), dynamic_index=1.2)
    r2 = 1.2 * SEDAN_A1 * SEDAN_A2
    M, K, C = cg_matrices(SEDAN_MASS, SEDAN_A1, SEDAN_A2, r2, k, c, wheels)
    w2, vec = scipy.linalg.eigh(K, M)
    modes = car.modes
    np.testing.assert_allclose([mo.frequency for mo in modes], np.sqrt(w2) / (2 * math.pi),
                               rtol=1e-12)
    assert sorted(mo.kind for mo in modes[:2]) == ["bounce", "pitch"]
    assert [mo.kind for mo in modes[2:]] == ["front wheel hop", "rear wheel hop"]
    # Nodes: where zc + (p - a1) th = 0 for the body part of each shape.
    for mo, v in zip(modes, vec.T):
        assert mo.node == pytest.approx(SEDAN_A1 - v[0] / v[1], rel=1e-10)
    # Damping: the damped eigenvalues (well separated here: sorted by size).
    n = 4
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    lam = sorted(lam[lam.imag > 0], key=abs)
    np.testing.assert_allclose([mo.damping_ratio for mo in modes],
                               [-x.real / abs(x) for x in lam], rtol=1e-9)
    # Ride rates: springs and tyres in series.
    for rate, ki, (_, kt, _) in zip(car.ride_rates, k, wheels):
        assert rate == pytest.approx(ki * kt / (ki + kt), rel=1e-15)
    assert car.front_ride_frequency == pytest.approx(
        math.sqrt(car.ride_rates[0] / car.front_mass) / (2 * math.pi), rel=1e-15)


def test_pure_bounce_and_pitch_nodes_are_exact():
    # kf a1 = kr a2: no moment from a bounce, so bounce and pitch are pure.
    kf = 30000.0
    kr = kf * SEDAN_A1 / SEDAN_A2
    car = hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, hc.Suspension(kf, hc.Damper.linear(2000.0)),
                     hc.Suspension(kr, hc.Damper.linear(2000.0)), dynamic_index=0.9)
    kinds = {mo.kind: mo for mo in car.modes}
    assert math.isinf(kinds["bounce"].node)
    assert kinds["pitch"].node == SEDAN_A1
    assert kinds["bounce"].node_text(car) == "at infinity (pure bounce)"
    assert kinds["pitch"].node_text(car) == "at the centre of gravity (pure pitch)"


def test_damping_ratios_of_a_decoupled_car_are_the_corners():
    car = corner_car(front_zeta=0.3, rear_zeta=0.45, compression_ratio=1.0)
    got = sorted(mo.damping_ratio for mo in car.modes)
    np.testing.assert_allclose(got, [0.3, 0.45], rtol=1e-12)
