"""In-kernel ride metrics (halfcar/simulation/ride.py, halfcar/core/ride.py).

References, and which is which:

* exact: ``tests/oracles/ride_reference.py``, a first-principles LTI solution
  of linear cars with the ISO weighting realised from its own polynomials
  (no halfcar code); the in-kernel metrics must agree to 1e-10 relative;
* the sampled reference ``halfcar.comfort`` (a bilinear digital filter on
  the trajectory sampled at ``dt``) carries its own discretisation error:
  it must converge to the exact value as ``dt`` shrinks;
* a sine road's steady state against the car's and the weighting's
  frequency responses computed here from first principles.
"""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.evaluate import evaluate
from halfcar.standards.iso2631 import weighting_response, weighting_state_space
from tests.oracles.ride_reference import car_matrices, ride_integrals, weighting

M, A1, A2 = 1500.0, 1.144, 1.456
L = A1 + A2


def linear_car(di=1.0, zeta=0.4, wheels=None, ratio=1.0):
    mf, mr = hc.corner_masses(M, A1, A2)
    front = hc.Suspension.from_ride(1.0, zeta, mf, ratio)
    rear = hc.Suspension.from_ride(1.2, zeta, mr, ratio)
    if wheels is not None:
        front = hc.Suspension(front.stiffness, front.damper, hc.Wheel(*wheels[0]))
        rear = hc.Suspension(rear.stiffness, rear.damper, hc.Wheel(*wheels[1]))
    return hc.Vehicle(M, A1, A2, front, rear, dynamic_index=di)


def oracle_mats(car, wheels=None):
    return car_matrices(M, A1, A2, car.dynamic_index * A1 * A2,
                        [car.front.stiffness, car.rear.stiffness],
                        [car.front.damper.extension, car.rear.damper.extension], wheels)


def test_state_space_realises_the_transfer_function():
    f = np.geomspace(0.05, 200.0, 60)
    for name in ("Wk", "We", "Wd"):
        a, b, c = weighting_state_space(name)
        h = np.array([c @ np.linalg.solve(2j * np.pi * fi * np.eye(b.size) - a, b) for fi in f])
        assert np.max(np.abs(h / weighting_response(name, f) - 1)) < 1e-12
        assert np.all(np.linalg.eigvals(a).real < 0)


@pytest.mark.parametrize("di, road, events, skip", [
    (1.0, hc.Step(0.05), [(0.0, 0.0, 0.05, 0.0)], 0.0),
    (1.3, hc.Ramp(0.04, 1.5), [(0.0, 0.0, 0.0, 0.04 / 1.5 * 10.0),
                               (0.15, 0.04, 0.04, 0.0)], 0.5),
])
def test_weighted_rms_and_vdv_match_the_exact_oracle_2dof(di, road, events, skip):
    """Linear 2-DOF car, a step (an impulse through the dampers) and a ramp,
    decoupled and coupled: RMS and VDV to 1e-10 of the exact LTI oracle."""
    car = linear_car(di)
    speed, duration, seat = 10.0, 4.0, 0.9
    ev = evaluate(car, road, speed, metrics=["seat_wk_rms", "seat_wk_vdv", "pitch_we_rms"],
                  duration=duration, seat_position=seat, skip=skip)
    assert ev.status[0] == 0
    mats = oracle_mats(car)
    s_seat = np.array([1 - seat / L, seat / L])
    sq, qu = ride_integrals(mats, s_seat, weighting("Wk"), events, L, speed, duration, skip)
    rms = math.sqrt(sq / (duration - skip))
    assert ev["seat_wk_rms"][0] == pytest.approx(rms, rel=1e-10)
    assert ev["seat_wk_vdv"][0] == pytest.approx(qu ** 0.25, rel=1e-10)
    sq_p, _ = ride_integrals(mats, np.array([-1 / L, 1 / L]), weighting("We"), events, L,
                             speed, duration, skip)
    assert ev["pitch_we_rms"][0] == pytest.approx(math.sqrt(sq_p / (duration - skip)),
                                                  rel=1e-10)


def test_weighted_rms_matches_the_exact_oracle_4dof():
    """Wheels on tyres that stay in contact (a small ramp): still linear."""
    wheels = [(40.0, 2e5, 0.0), (45.0, 2e5, 0.0)]
    car = linear_car(1.1, wheels=wheels)
    speed, duration = 15.0, 3.0
    road = hc.Ramp(0.02, 2.0)
    events = [(0.0, 0.0, 0.0, 0.02 / 2.0 * speed), (2.0 / speed, 0.02, 0.02, 0.0)]
    ev = evaluate(car, road, speed, metrics=["seat_wk_rms", "airborne_time_front"],
                  duration=duration)
    sq, _ = ride_integrals(oracle_mats(car, wheels), np.array([1 - A1 / L, A1 / L, 0, 0]),
                           weighting("Wk"), events, L, speed, duration)
    assert ev["seat_wk_rms"][0] == pytest.approx(math.sqrt(sq / duration), rel=1e-10)
    assert ev["airborne_time_front"][0] == 0.0


def test_sampled_comfort_converges_to_the_in_kernel_value():
    """Ideal dampers (switching) over a bump: halfcar.comfort's digital
    filter error shrinks with dt towards the exact in-kernel value. (Slowly:
    the bump's 256 linear pieces make the damper force, hence the
    acceleration, jump at every breakpoint, which a sampled filter resolves
    only to first order in dt.)"""
    car = linear_car(1.0, 0.5, ratio=0.0)
    road = hc.Bump(0.05, 2.0)
    ev = evaluate(car, road, 10.0, metrics=["seat_wk_rms", "seat_wk_vdv", "pitch_we_rms"],
                  duration=5.0)
    errors = []
    for dt in (1e-3, 2.5e-4):
        c = hc.comfort(hc.simulate(car, road, 10.0, 5.0, dt))
        errors.append([abs(c.vertical_rms / ev["seat_wk_rms"][0] - 1),
                       abs(c.vertical_vdv / ev["seat_wk_vdv"][0] - 1),
                       abs(c.pitch_rms / ev["pitch_we_rms"][0] - 1)])
    errors = np.array(errors)
    assert np.all(errors[1] < errors[0])
    assert np.all(errors[1] < 2e-4)


def test_sine_road_steady_state_matches_the_frequency_responses():
    """A 1.5 Hz sine road (256 linear pieces per wavelength) on the linear
    car: after the transient, the Wk RMS is A w^2 |H_seat(w)| |Wk(w)| / sqrt 2
    with H from (K + jwC - w^2 M)^-1 written here (4e-4: the pieces)."""
    car = linear_car(1.0, 0.3)
    speed, f, amp = 10.0, 1.5, 0.01
    wavelength = speed / f
    s = np.linspace(0.0, 40 * wavelength, 40 * 256 + 1)
    road = hc.Profile(s, amp * np.sin(2 * np.pi * s / wavelength))
    duration, skip = 24.0, 14.0
    ev = evaluate(car, road, speed, metrics=["seat_wk_rms"], duration=duration, skip=skip)
    mm, kk, cc, kr, cr = oracle_mats(car)
    w = 2 * np.pi * f
    y = amp * np.array([1.0, np.exp(-1j * w * L / speed)])
    x = np.linalg.solve(kk + 1j * w * cc - w * w * mm, (kr + 1j * w * cr) @ y)
    seat = np.array([1 - A1 / L, A1 / L]) @ (-w * w * x)
    expected = abs(seat) * abs(weighting_response("Wk", f)) / math.sqrt(2)
    assert ev["seat_wk_rms"][0] == pytest.approx(expected, rel=4e-4)


def test_travel_peak_is_the_largest_deflection_of_the_trajectory():
    """Ideal dampers on a step: max |travel| is at least every sample of a
    fine trajectory and within its grid's reach of the largest."""
    car = linear_car(1.0, 0.5, ratio=0.0)
    ev = evaluate(car, hc.Step(0.05), 8.0, metrics=["travel_max_front", "travel_max_rear"],
                  duration=4.0)
    r = hc.simulate(car, hc.Step(0.05), 8.0, 4.0, 1e-4)
    sampled = np.abs(r.suspension_deflection).max(axis=0)
    exact = ev.values[0]
    assert np.all(exact >= sampled * (1 - 1e-12))
    assert np.all(exact - sampled < 1e-6)


def test_tyre_load_and_airborne_time_on_a_pothole():
    """The wheels lift off in the pothole: time without load from the exact
    lift-off and landing events of the trajectory; RMS dynamic load against
    the sampled tyre force (trapezoid), which converges to it as dt shrinks
    (to first order: the force jumps at the pothole's edges and landings)."""
    scenario = hc.load_scenario("scenarios/pothole-liftoff.toml")
    case = scenario.cases[0]
    car = case.vehicle
    metrics = ["airborne_time_front", "airborne_time_rear", "tyre_load_rms_front",
               "tyre_load_rms_rear"]
    ev = evaluate(car, case.road, case.speed, metrics=metrics, duration=case.duration)
    assert ev.status[0] == 0
    r = hc.simulate(car, case.road, case.speed, case.duration, 2e-5)
    coarse = hc.simulate(car, case.road, case.speed, case.duration, 1e-4)
    for i, axle in enumerate(("front", "rear")):
        # Every switch of this tyre in time order: load-free while not in contact.
        changes = [(e.time, e.branch) for e in r.events if e.axle == axle and e.element == "tyre"]
        free, since = 0.0, None
        for t, branch in changes:
            if branch != "contact" and since is None:
                since = t
            elif branch == "contact" and since is not None:
                free, since = free + t - since, None
        if since is not None:
            free += case.duration - since
        assert free > 0.0
        assert ev[f"airborne_time_{axle}"][0] == pytest.approx(free, rel=1e-9, abs=1e-12)
        errors = []
        for res in (coarse, r):
            load = res.tyre_force[:, i] - res.tyre_force[0, i]
            rms = math.sqrt(np.trapezoid(load ** 2, res.t) / case.duration)
            errors.append(abs(rms / ev[f"tyre_load_rms_{axle}"][0] - 1))
        assert errors[1] < 0.5 * errors[0]   # 5x finer
        assert errors[1] < 5e-4


def test_ride_metrics_do_not_change_the_flat_ride_metrics():
    """Appending filter coordinates leaves the car's own motion alone: the
    flat-ride metrics agree to 1e-9 with and without ride metrics (the
    bigger system rounds differently)."""
    car = linear_car(1.0, 0.5, ratio=0.0)
    flat = ["sync_height_error", "residual_pitch_rms", "event_pitch_peak", "third_peak_time"]
    a = evaluate(car, hc.Step(0.05), 7.0, metrics=flat, duration=5.0)
    b = evaluate(car, hc.Step(0.05), 7.0, metrics=flat + ["seat_wk_rms"], duration=5.0)
    np.testing.assert_allclose(b.values[0, :4], a.values[0], rtol=1e-9, atol=1e-15)


RIDE = ["seat_wk_rms", "seat_wk_vdv", "pitch_we_rms", "travel_max_front", "travel_max_rear"]
WHEELED = ["tyre_load_rms_front", "tyre_load_rms_rear", "airborne_time_front",
           "airborne_time_rear"]


def _random_ride_run(seed):
    from tests.simulation.designs import random_design

    d = random_design(seed)
    car = d.vehicle()
    metrics = RIDE + (WHEELED if car.has_wheels else [])
    ev = evaluate(car, d.road, d.speed, metrics=metrics, duration=d.duration)
    assert ev.status[0] == 0, (seed, ev.status[0])
    values = ev.values[0]
    assert np.all(np.isfinite(values)) and np.all(values >= 0.0), (seed, values)
    if car.has_wheels:
        free = values[metrics.index("airborne_time_front")]
        assert free <= d.duration * (1 + 1e-12)
    return ev


@pytest.mark.parametrize("seed", range(12))
def test_random_designs_of_every_kind_give_ride_metrics(seed):
    """Every kind of car and road of tests/simulation/designs.py (wheels,
    bump stops, tyre damping, jumps, ISO roads): the ride run completes and
    every metric is a finite number >= 0."""
    _random_ride_run(seed)


@pytest.mark.slow
def test_many_random_designs_give_ride_metrics():
    for seed in range(1000, 1300):
        _random_ride_run(seed)


def test_a_rough_road_of_equal_pieces_matches_the_exact_oracle():
    """Linear pieces of equal length (here random heights every 5 cm, as an
    ISO 8608 road has): the intervals between breakpoints recur bit for bit,
    so the integrator crosses most of them with the run's pooled maps
    (halfcar/core/integrator.py, ``_POOL``); the 4-DOF linear car's Wk RMS
    still equals the exact LTI oracle to 1e-10."""
    wheels = [(40.0, 2e5, 0.0), (45.0, 2e5, 0.0)]
    car = linear_car(1.0, wheels=wheels)
    rng = np.random.default_rng(7)
    s = np.arange(0.0, 40.0, 0.05)
    h = np.concatenate([[0.0], np.cumsum(rng.normal(0.0, 1.5e-3, s.size - 1))])
    speed, duration = 15.0, 2.0
    ev = evaluate(car, hc.Profile(s, h), speed, metrics=["seat_wk_rms", "travel_max_front"],
                  duration=duration)
    rates = np.append(np.diff(h) / np.diff(s) * speed, 0.0)
    events = [(si / speed, hi, hi, ri) for si, hi, ri in zip(s, h, rates)]
    sq, _ = ride_integrals(oracle_mats(car, wheels), np.array([1 - A1 / L, A1 / L, 0, 0]),
                           weighting("Wk"), events, L, speed, duration)
    assert ev["seat_wk_rms"][0] == pytest.approx(math.sqrt(sq / duration), rel=1e-10)
