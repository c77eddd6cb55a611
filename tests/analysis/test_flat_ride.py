"""Flat-ride metrics: exact, independent of dt, equal to the sweep's, with reasons.

Oracles: the generic solve_ivp oracle's dense solution (tests/oracles/
pitch_plane.py, DOP853 rtol 1e-12): window integrals of pitch^2 by
Gauss-Legendre quadrature on each of its smooth pieces, peaks by root finding
on it. Tolerances: RMS values 1e-9 relative, the event peak 1e-9 relative,
the sync height error 1e-9 of h, peak times 1e-8 s.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

import halfcar as hc
from halfcar.analysis.sweep import run_designs, sweep

from ..conftest import SEDAN_A1, SEDAN_A2, SEDAN_MASS, corner_car, coupled_bilinear_car
from ..oracles.pitch_plane import Corner, DamperLaw, pitch_square_integral, simulate_oracle

H = 0.05


def readme_car():
    # The README's car: the rear near (not at) the chart's value.
    return corner_car(rear_frequency=1.253)


def test_metrics_are_the_same_at_every_dt():
    for car, road in ((readme_car(), hc.Step(H)), (coupled_bilinear_car(), hc.Bump(H, 0.6))):
        ms = [hc.simulate(car, road, 28 / 3.6, 5.0, dt).metrics() for dt in (1e-2, 1e-3, 1e-4)]
        # The metrics run needs no output grid: the same bits at every dt
        # (the issue asked for 1e-12 relative).
        assert ms[0] == ms[1] == ms[2]
        assert math.isfinite(ms[0].sync_height_error)


def test_readme_car_sync_error_is_exact():
    # Sampled on the grid this was 2.07e-5, 1.99e-7, 2.56e-8 at dt = 1e-2, 1e-3, 1e-4.
    m = hc.simulate(readme_car(), hc.Step(H), 28 / 3.6, 5.0, 1e-2).metrics()
    assert m.sync_height_error == pytest.approx(2.558e-8, rel=1e-3)


def test_metrics_equal_the_sweeps():
    road = hc.Step(H, at=0.5)
    cars = [corner_car(rear_frequency=f) for f in (1.1, 1.25, 1.4)] + [coupled_bilinear_car()]
    speeds = np.array([[20.0, 28.0, 60.0]]) / 3.6
    # The integrator's sweep kernel (the closed form of the uncoupled cars
    # agrees to round-off: tests/analysis/test_uncoupled.py).
    out, status, _ = run_designs(cars, road, np.repeat(speeds, len(cars), 0), 6.0,
                                 method="integrator")
    assert np.all(status == 0)
    names = ("sync_height_error", "sync_time_error", "residual_pitch_rms", "event_pitch_rms",
             "event_pitch_peak", "third_peak_time")
    for i, car in enumerate(cars):
        for j, v in enumerate(speeds[0]):
            m = hc.simulate(car, road, v, 6.0, 1e-3).metrics()
            for c, name in enumerate(names):
                assert out[i, j, c] == pytest.approx(getattr(m, name), rel=1e-12, abs=1e-300), name


def oracle_of(car, step_at, speed, duration):
    """The oracle's run of a halfcar car built from the same numbers, over a
    step of height ``H`` at ``step_at`` (m) written as the oracle's own
    profile (a repeated distance is a jump)."""
    def corner(s):
        d = s.damper
        law = DamperLaw.linear(d.extension) if d.is_linear else DamperLaw.bilinear(
            d.extension, d.compression)
        w = s.wheel
        return Corner(s.stiffness, law, None if w is None else
                      (w.mass, w.tyre_stiffness, w.tyre_damping))
    s, h = np.array([step_at, step_at]), np.array([0.0, H])
    t = np.linspace(0.0, duration, 11)
    return simulate_oracle(car.mass, car.a1, car.a2, car.dynamic_index * car.a1 * car.a2,
                           corner(car.front), corner(car.rear), s, h, speed, t)


def dense(ref, t, column):
    for t0, t1, sol in ref["pieces"]:
        if t0 <= t <= t1:
            return sol(t)[column]
    raise ValueError(t)


def heave_on_grid(ref, grid, axle):
    """:func:`heave` at every time of ``grid`` (the first piece holding each
    time, as :func:`dense`), each piece's dense output called once."""
    sign = -ref["a1"] if axle == 0 else ref["a2"]
    out = np.full(grid.shape, np.nan)
    todo = np.ones(grid.shape, dtype=bool)
    for t0, t1, sol in ref["pieces"]:
        inside = todo & (grid >= t0) & (grid <= t1)
        if inside.any():
            state = sol(grid[inside])
            out[inside] = state[0] + sign * state[1]
            todo &= ~inside
    assert not todo.any()
    return out


def heave_rate(ref, t, axle):
    """x_i' from the oracle's dense state (zc, th, ..., zc', th', ...)."""
    nq = ref["nq"]
    sign = -ref["a1"] if axle == 0 else ref["a2"]
    return dense(ref, t, nq) + sign * dense(ref, t, nq + 1)


def heave(ref, t, axle):
    sign = -ref["a1"] if axle == 0 else ref["a2"]
    return dense(ref, t, 0) + sign * dense(ref, t, 1)


@pytest.mark.parametrize("case", ["decoupled ideal", "coupled bilinear", "wheels"])
def test_metrics_against_the_oracles_dense_solution(case):
    speed, duration = 28 / 3.6, 5.0
    road = hc.Step(H, at=0.3)
    car = {"decoupled ideal": readme_car(), "coupled bilinear": coupled_bilinear_car(),
           "wheels": coupled_bilinear_car().replace(
               front=dataclasses.replace(coupled_bilinear_car().front,
                                         wheel=hc.Wheel(40.0, 2.0e5, 150.0)),
               rear=dataclasses.replace(coupled_bilinear_car().rear,
                                        wheel=hc.Wheel(45.0, 2.5e5, 150.0)))}[case]
    m = hc.simulate(car, road, speed, duration, 1e-3).metrics()
    ref = oracle_of(car, 0.3, speed, duration)
    l = car.a1 + car.a2
    # Third peak: the oracle's own root of x1' at halfcar's time (bracketed).
    t3 = brentq(lambda t: heave_rate(ref, t, 0), m.third_peak_time - 1e-3,
                m.third_peak_time + 1e-3, xtol=1e-14)
    assert m.third_peak_time == pytest.approx(t3, abs=1e-8)
    sync = abs(heave(ref, t3, 0) - heave(ref, t3, 1)) / H
    assert m.sync_height_error == pytest.approx(sync, abs=1e-9)
    # Residual and event RMS: the oracle's integral of (x2 - x1)^2, by quadrature.
    tau0 = (0.3 + l) / speed
    for value, start, length in ((m.residual_pitch_rms, t3, 2.0), (m.event_pitch_rms, tau0, 2.0)):
        rms = math.sqrt(pitch_square_integral(ref, start, start + length) / length) / H
        assert value == pytest.approx(rms, rel=1e-9)
    # Event peak: the largest |x2 - x1| on the oracle's dense solution.
    grid = np.linspace(tau0, tau0 + 2.0, 20001)
    d = np.abs(heave_on_grid(ref, grid, 1) - heave_on_grid(ref, grid, 0))
    i = int(np.argmax(d))
    if 0 < i < grid.size - 1:
        # refine at the extremum of x2 - x1 (its rate crosses zero)
        f = lambda t: heave_rate(ref, t, 1) - heave_rate(ref, t, 0)
        t_peak = brentq(f, grid[i - 1], grid[i + 1], xtol=1e-14)
        peak = abs(heave(ref, t_peak, 1) - heave(ref, t_peak, 0))
    else:
        peak = d[i]
    assert m.event_pitch_peak == pytest.approx(peak / H, rel=1e-9)


def wheeled(kt, mu, car=None):
    car = car or corner_car(rear_frequency=1.25)
    return car.replace(front=dataclasses.replace(car.front, wheel=hc.Wheel(mu, kt)),
                       rear=dataclasses.replace(car.rear, wheel=hc.Wheel(mu, kt)))


def test_stiff_tyres_and_light_wheels_give_the_two_dof_peaks():
    # A short ramp, not a step: over a step a push-only tyre stores kt h^2 / 2
    # and launches the wheel at h sqrt(kt / mu), which grows in this limit.
    road, speed = hc.Ramp(H, 0.3), 28 / 3.6
    base = hc.simulate(corner_car(rear_frequency=1.25), road, speed, 5.0, 1e-3).metrics()
    errors = []
    for kt, mu in ((1e6, 10.0), (1e7, 1.0), (1e8, 0.1)):
        m = hc.simulate(wheeled(kt, mu), road, speed, 5.0, 1e-3).metrics()
        errors.append(abs(m.third_peak_time - base.third_peak_time))
        assert abs(m.rear_third_peak_time - base.rear_third_peak_time) < 0.05
    # The same peaks as the wheel vanishes (k/kt + mu/m -> 0). A crest is the
    # true maximum, ripples included: its time can move by up to about half a
    # wheel-hop period (50, 500, 1600 Hz here), so the errors need not fall
    # monotonically; they stay within a few ms and end below 1 ms.
    assert max(errors) < 5e-3 and errors[2] < 1e-3, errors


def test_sedan_with_wheels_counts_the_bodys_peaks_not_the_ripples():
    # The case: 40 kg wheels on 200/250 kN/m tyres at the chart's k.
    speed = 28 / 3.6
    mf, mr = hc.corner_masses(SEDAN_MASS, SEDAN_A1, SEDAN_A2)
    k = hc.chart.stiffness_ratio(2.6 / speed, 0.44, 0.5, 1.0)
    two = corner_car(rear_frequency=math.sqrt(k * mf / mr))
    car = two.replace(front=dataclasses.replace(two.front, wheel=hc.Wheel(40.0, 2.0e5)),
                      rear=dataclasses.replace(two.rear, wheel=hc.Wheel(40.0, 2.5e5)))
    res = hc.simulate(car, hc.Step(H), speed, 5.0, 1e-3)
    m = res.metrics()
    # The raw third extremum is the impact wiggle's successor at 0.70 s ...
    assert res.peak("front", 3)[0] == pytest.approx(0.699, abs=1e-3)
    # ... the body's third peak is near the 2-DOF one (1.65 s), later by the wheels.
    assert 1.6 < m.third_peak_time < 1.9
    assert abs(m.sync_time_error) < 0.03


def test_peak_band_is_a_hysteresis():
    res = hc.simulate(corner_car(rear_frequency=1.25), hc.Step(H), 28 / 3.6, 5.0, 1e-3)
    # zeta 0.5: the third peak is 1 + V^2 = 1.027 h, within a 5 % band.
    assert math.isfinite(res.metrics(peak_band=0.02).third_peak_time)
    m = res.metrics(peak_band=0.05)
    assert math.isnan(m.third_peak_time) and "band 5 % of h" in m.reason("third_peak_time")
    with pytest.raises(ValueError, match="peak_band"):
        res.metrics(peak_band=-0.1)


@pytest.mark.parametrize("what, run, names, text", [
    ("critical damping", dict(car=corner_car(front_zeta=1.2, rear_zeta=1.2, compression_ratio=1.0)),
     ("third_peak_time", "sync_height_error", "residual_pitch_rms"), "no third peak of the front"),
    ("too short a run", dict(duration=1.2),
     ("third_peak_time", "sync_height_error", "residual_pitch_rms"), "before 1.2 s"),
    ("rear input after the end", dict(speed=1.0, duration=2.0),
     ("rear_third_peak_time", "event_pitch_rms", "event_pitch_peak"), "comes after the end"),
    ("residual window past the end", dict(duration=3.0),
     ("residual_pitch_rms",), "ends after the run (3 s)"),
    ("flat road", dict(road=hc.Step(0.0)),
     ("sync_height_error", "event_pitch_rms"), "no height to normalise by"),
])
def test_undefined_metrics_are_nan_with_a_reason(what, run, names, text):
    args = dict(car=corner_car(), road=hc.Step(H), speed=28 / 3.6, duration=5.0)
    args.update(run)
    res = hc.simulate(args["car"], args["road"], args["speed"], args["duration"], 1e-3)
    m = res.metrics()
    for name in names:
        assert math.isnan(getattr(m, name)), (what, name)
        assert text in m.reason(name), (what, name, m.reason(name))
    for name, value in m.as_dict().items():
        if name != "switches":
            assert math.isfinite(value) == (m.reason(name) == ""), (what, name)


def test_result_metrics_and_files(sedan, tmp_path):
    res = hc.simulate(sedan, hc.Step(H), 28 / 3.6, 5.0, 1e-3)
    m = res.metrics()
    # The metrics run crosses other intervals (no output grid): the same
    # located time to round-off.
    assert m.third_peak_time == pytest.approx(res.peak("front", 3)[0], abs=1e-12)
    assert m.switches == len(res.events)
    assert 0 < m.event_pitch_rms < m.event_pitch_peak
    res.to_hdf5(tmp_path / "r.h5")
    from halfcar.io.hdf5 import read_results

    back = read_results(tmp_path / "r.h5")
    np.testing.assert_array_equal(back.cases["run"].rear, res.rear)
    assert back.metrics["run"] == m
    short = hc.simulate(sedan, hc.Step(H), 28 / 3.6, 1.0, 1e-3)
    short.to_hdf5(tmp_path / "s.h5")
    assert read_results(tmp_path / "s.h5").metrics["run"].reasons == short.metrics().reasons != {}


def test_sweep_gives_reasons_too():
    r = sweep(corner_car(), hc.Step(H), np.array([28 / 3.6]), np.array([1.2]), duration=1.2)
    assert math.isnan(r.metrics["third_peak_time"][0, 0, 0])
    assert "no third peak" in r.reasons((0, 0, 0))["third_peak_time"]
