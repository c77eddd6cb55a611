"""The 4-DOF car (wheels, push-only tyres) against an independent solve_ivp oracle.

Oracle: tests/oracles/scipy_reference_4dof.py (DOP853, rtol 1e-12, restarted at
every damper switch, tyre lift-off and landing, and road breakpoint). Its
inputs are the plain numbers of the car below (pitch radius ``sqrt(DI a1 a2)``,
road inputs with the delay ``(a1 + a2) / v`` from the profile's own points),
never halfcar's derived ones.
Tolerance: 1e-8 of the road feature height on body and wheel heave, and the
same switches (kind, axle, order) at times equal to 1e-8 s.
"""


import numpy as np
import pytest

import halfcar as hc

from ..oracles import first_principles as fp
from ..oracles.scipy_reference_4dof import simulate_reference_4dof

MASS, A1, A2 = 1500.0, 1.144, 1.456
MU = (40.0, 45.0)
K, EXT, COMP = (32000.0, 38000.0), (2600.0, 2400.0), (1000.0, 900.0)


def car4(tyre_damping=0.0, kt=2.0e5, mu=MU, di=1.1):
    def susp(i):
        return hc.Suspension(K[i], hc.Damper(EXT[i], COMP[i]),
                             wheel=hc.Wheel(mu[i], kt, tyre_damping))
    return hc.Vehicle(MASS, A1, A2, susp(0), susp(1), dynamic_index=di)


def _kind(event):
    if event.element == "tyre":
        return "liftoff" if event.branch in ("airborne", "separating") else "landing"
    return event.branch


def compare(road, profile, speed, duration, height, dt=5e-4, tyre_damping=0.0, kt=2.0e5,
            mu=MU, di=1.1):
    """halfcar's ``car4(...)`` on ``road`` against the oracle on the same numbers
    (``profile`` the road's points as the test writes them)."""
    res = hc.simulate(car4(tyre_damping, kt, mu, di), road, speed, duration, dt)
    times, heights = fp.road_in_time(*profile, speed, A1, A2)
    ref = simulate_reference_4dof(
        MASS, A1, A2, np.sqrt(di * A1 * A2), mu, K, EXT, COMP, [kt, kt],
        [tyre_damping, tyre_damping], times, heights, res.t)
    body = np.column_stack([res.front, res.rear])
    assert np.max(np.abs(body - ref["x"])) <= 1e-8 * height
    assert np.max(np.abs(res.wheel - ref["u"])) <= 1e-8 * height
    np.testing.assert_array_equal(res.contact, ref["contact"])
    # Separating -> airborne keeps the tyre force at zero: the oracle has one
    # state for both, so only changes of contact are compared.
    ours, contact = [], {"front": True, "rear": True}
    for e in res.events:
        if e.element == "tyre":
            now = e.branch == "contact"
            if now == contact[e.axle]:
                continue
            contact[e.axle] = now
        ours.append((e.time, e.axle, _kind(e)))
    theirs = []
    for t, kind, wheel in zip(ref["switch_times"], ref["switch_kind"], ref["switch_wheel"]):
        theirs.append((t, ("front", "rear")[wheel], kind.split()[-1]))
    ours.sort()
    theirs.sort()
    assert [o[1:] for o in ours] == [t[1:] for t in theirs]
    breaks = np.concatenate(times)
    for (t_ours, *_), (t_ref, *_) in zip(ours, theirs):
        # A switch that starts tangentially at a road breakpoint (g = g' = 0,
        # e.g. the rear damper when the front wheel drops) is found by halfcar
        # from g'' at the breakpoint itself; the oracle's event offset (1e-13
        # of the velocity scale) finds it sqrt(2 offset / g'') ~ 1e-7 s late.
        at_break = np.min(np.abs(breaks - t_ours)) == 0.0
        assert abs(t_ours - t_ref) <= (1e-6 if at_break else 1e-8)
    return res


POTHOLE = ([0.0, 2.0, 2.0, 2.6, 2.6, 20.0], [0.0, 0.0, -0.12, -0.12, 0.0, 0.0])


def test_pothole_lift_off_and_landing():
    res = compare(hc.Profile(*POTHOLE), POTHOLE, 30 / 3.6, 2.0, 0.12)
    tyre = [e for e in res.events if e.element == "tyre"]
    assert len(tyre) >= 4 and not res.contact.all()
    assert np.all(res.tyre_force[~res.contact] == 0.0) and np.all(res.tyre_force[res.contact] > 0)


@pytest.mark.parametrize("tyre_damping", [0.0, 300.0])
def test_large_bump_lift_off_with_tyre_damping(tyre_damping):
    # Smooth road (no jumps): tyre damping enters lift-off and landing.
    compare(hc.Bump(0.12, 0.5, at=1.0), fp.bump_profile(0.12, 0.5, at=1.0), 40 / 3.6, 2.0,
            0.12, tyre_damping=tyre_damping)


def test_stiff_tyres_and_light_wheels_approach_the_two_dof_car():
    # The tyre is a spring in series and the wheel a mass of its own: the
    # body differs from the 2-DOF car by about k/kt + mu/m_corner.
    two = hc.Vehicle(MASS, A1, A2, hc.Suspension(K[0], hc.Damper(EXT[0], COMP[0])),
                     hc.Suspension(K[1], hc.Damper(EXT[1], COMP[1])), dynamic_index=1.1)
    road = hc.Ramp(0.02, 0.5)
    base = hc.simulate(two, road, 10.0, 3.0, 1e-3)
    errors = []
    for kt, mu in ((1e6, 10.0), (1e7, 1.0), (1e8, 0.1)):
        four = hc.simulate(car4(kt=kt, mu=(mu, mu)), road, 10.0, 3.0, 1e-3)
        errors.append(np.max(np.abs(four.front - base.front)) / 0.02)
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-3


def test_sweep_runs_on_the_four_dof_car():
    from halfcar.analysis.sweep import sweep

    car = car4()
    r = sweep(car, hc.Step(0.03), np.array([20.0, 40.0]) / 3.6, np.array([1.0, 1.3]),
              duration=5.0)
    from halfcar.analysis.sweep import design

    d = design(car, 1.3)
    m = hc.simulate(d, hc.Step(0.03), 40 / 3.6, 5.0, 5e-4).metrics()
    assert r.metrics["residual_pitch_rms"][0, 1, 1] == pytest.approx(m.residual_pitch_rms, rel=1e-9)
    assert np.all(r.status == 0)


def test_four_dof_results_file_round_trip(tmp_path):
    from halfcar.io.hdf5 import read_results

    res = hc.simulate(car4(), hc.Profile([0.0, 2.0, 2.0, 2.6, 2.6, 20.0],
                                         [0.0, 0.0, -0.12, -0.12, 0.0, 0.0]), 30 / 3.6, 1.0, 1e-3)
    res.to_hdf5(tmp_path / "r.h5")
    back = read_results(tmp_path / "r.h5").cases["run"]
    for key in ("front", "wheel", "tyre_force", "contact"):
        np.testing.assert_array_equal(getattr(back, key), getattr(res, key))
    assert back.vehicle.front.wheel == res.vehicle.front.wheel
    assert back.events == res.events


def test_wheel_and_body_velocities_are_the_rates_of_their_heaves():
    """Central differences of the wheel and body heave against the reported
    velocities (dt = 1e-4 s), away from switches, lift-off and landing and
    road breakpoints; tolerance the difference's own truncation error
    (tests/simulation/test_invariants.py ``assert_derivative``)."""
    from .test_invariants import assert_derivative

    dt = 1e-4
    res = hc.simulate(car4(tyre_damping=300.0), hc.Profile(*POTHOLE), 30 / 3.6, 1.0, dt)
    times, _ = fp.road_in_time(*POTHOLE, 30 / 3.6, A1, A2)
    smooth = fp.away_from(res.t, [e.time for e in res.events] + list(np.concatenate(times)), dt)
    assert smooth.mean() > 0.9 and not res.contact.all()
    for i in range(2):
        assert_derivative(res.wheel[:, i], res.wheel_velocity[:, i], dt, smooth, f"wheel {i}")
    assert_derivative(res.front, res.front_velocity, dt, smooth, "front")
    assert_derivative(res.rear, res.rear_velocity, dt, smooth, "rear")
