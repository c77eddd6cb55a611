"""Every valid design runs, and a sample of them matches the oracle.

Designs: tests/simulation/designs.py (every car and road kind halfcar has).
Oracle: tests/oracles/pitch_plane.py (solve_ivp DOP853 at rtol 1e-12 on the
model written from first principles, restarted at every regime change).
Tolerance against the oracle: 1e-8 of the road's height on the body (and
wheel) heave at every output.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import halfcar as hc

from ..oracles.pitch_plane import simulate_oracle
from .designs import random_design

SEEDS = st.integers(0, 2**32 - 1)


def run(design):
    res = hc.simulate(design.vehicle(), design.road, design.speed, design.duration,
                      design.dt)
    for name in ("front", "rear", "front_velocity", "rear_velocity", "front_acceleration",
                 "damper_force"):
        assert np.all(np.isfinite(getattr(res, name))), name
    assert res.t[-1] == pytest.approx(design.duration, rel=1e-12)
    return res


def check_metrics(design, res):
    m = res.metrics()
    for name in ("third_peak_time", "sync_height_error", "sync_time_error",
                 "residual_pitch_rms", "event_pitch_rms", "event_pitch_peak"):
        value = getattr(m, name)
        # Undefined only with a reason.
        assert math.isfinite(value) or m.reason(name), name
    return m


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=SEEDS)
@example(seed=0)
def test_every_random_design_runs(seed):
    design = random_design(seed)
    res = run(design)
    check_metrics(design, res)


@pytest.mark.parametrize("kind", ["step", "ramp", "bump", "iso8608", "profile"])
@pytest.mark.parametrize("wheels", [False, True])
def test_every_road_and_car_kind_runs(kind, wheels):
    for seed in range(6):
        design = random_design(1000 * seed + 7, kind=kind, wheels=wheels)
        check_metrics(design, run(design))


def compare_with_oracle(design):
    res = run(design)
    corners = design.oracle_corners()
    ref = simulate_oracle(design.m, design.a1, design.a2, design.di * design.a1 * design.a2,
                          corners[0], corners[1], *design.points, design.speed, res.t)
    height = design.height
    body = np.column_stack([res.front, res.rear])
    assert np.max(np.abs(body - ref["x"])) <= 1e-8 * height
    if res.wheel is not None:
        assert np.max(np.abs(res.wheel - ref["u"])) <= 1e-8 * height
    return res, ref


# About 1 s a design, nearly all of it the oracle's Python right-hand side:
# the quick run takes a few, the slow tier many more.
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=SEEDS)
@example(seed=1)
@example(seed=19355)  # a downward jump opens the front tyre's gap before a steep ramp
def test_random_designs_match_the_oracle(seed):
    compare_with_oracle(random_design(seed, max_duration=2.0))


@pytest.mark.slow
@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=SEEDS)
def test_many_more_random_designs_match_the_oracle(seed):
    compare_with_oracle(random_design(seed, max_duration=2.0))


@pytest.mark.parametrize("kind", ["step", "ramp", "bump", "iso8608", "profile"])
@pytest.mark.parametrize("wheels", [False, True])
def test_each_kind_matches_the_oracle(kind, wheels):
    compare_with_oracle(random_design(31 + len(kind), kind=kind, wheels=wheels,
                                      max_duration=2.0))


@pytest.mark.slow
def test_stress_ten_thousand_random_designs():
    """10^4 random designs, zero failures (the count is in the note of issue 11)."""
    failures = []
    for seed in range(10_000):
        design = random_design(seed, max_duration=3.0)
        try:
            res = hc.simulate(design.vehicle(), design.road, design.speed,
                              design.duration, design.dt)
            m = res.metrics()
            assert np.all(np.isfinite(res.front)) and np.all(np.isfinite(res.rear))
            assert math.isfinite(m.third_peak_time) or m.reason("third_peak_time")
        except Exception as err:  # noqa: BLE001 -- every failure is collected
            failures.append((seed, repr(err)))
    assert not failures, failures[:10]


def test_the_issues_random_road_cars_all_run():
    """scenarios/random-road.toml, case ideal (4-DOF, DI = 1), the rear
    stiffness scaled by 0.80 ... 1.20 in 41 steps: 6 of them used to stop at
    t = l/v, where the rear input starts on a body that DI = 1 kept at rest."""
    import dataclasses
    from pathlib import Path

    from halfcar.io.scenario import load_scenario

    root = Path(__file__).resolve().parents[2]
    case = next(c for c in load_scenario(root / "scenarios" / "random-road.toml").cases
                if c.name == "ideal")
    v = case.vehicle
    for scale in np.linspace(0.8, 1.2, 41):
        car = v.replace(rear=dataclasses.replace(v.rear, stiffness=v.rear.stiffness * scale))
        res = hc.simulate(car, case.road, case.speed, case.duration, case.dt)
        assert np.all(np.isfinite(res.rear))


@pytest.mark.parametrize("seed", [3, 11])
def test_extrema_are_every_root_of_the_heave_rate(seed):
    """Every extremum of the body heave, against the roots of x' on the
    oracle's dense solution (sign changes on a 20 us grid, then brentq): the
    same count and times to 1e-8 s, including pairs closer than a sub-step."""
    from scipy.optimize import brentq

    design = random_design(seed, kind="iso8608", wheels=True, max_duration=1.5)
    res, ref = compare_with_oracle(design)
    nq, a1, a2 = ref["nq"], ref["a1"], ref["a2"]
    for axle, name in ((0, "front"), (1, "rear")):
        arm = -a1 if axle == 0 else a2
        rate_scale = np.max(np.abs(ref["xdot"][:, axle]))
        roots = []
        for t0, t1, dense in ref["pieces"]:
            if t1 - t0 <= 0.0:
                continue
            grid = np.linspace(t0, t1, max(3, int((t1 - t0) / 2e-5) + 2))
            rate = lambda t: dense(t)[nq] + arm * dense(t)[nq + 1]
            values = rate(grid)  # the dense output takes the whole grid at once
            for i in np.flatnonzero(np.sign(values[1:]) * np.sign(values[:-1]) < 0):
                # Not the noise of a corner at rest (x2 = zc + a2 th is zero
                # only to round-off in the oracle's coordinates when DI = 1).
                if max(abs(values[i]), abs(values[i + 1])) > 1e-12 * rate_scale:
                    roots.append(brentq(rate, grid[i], grid[i + 1], xtol=1e-14))
        ours = res.extrema[name].time
        assert len(ours) == len(roots), (name, len(ours), len(roots))
        np.testing.assert_allclose(ours, np.sort(roots), rtol=0, atol=1e-8)


def test_close_pairs_of_extrema_inside_one_sub_step():
    """A nearly undamped corner on a ramp has x' = r (1 - cos w t): tangent to
    zero once a period. A small downward step first (its damper impulse)
    pushes that minimum just below zero: a maximum and a minimum 6 ms apart,
    inside one 62 ms bracket. Both are found, against the oracle's roots."""
    from scipy.optimize import brentq

    from ..oracles.pitch_plane import Corner, DamperLaw

    speed, c, drop, length = 10.0, 20.0, 5e-4, 30.0
    s = [0.0, 0.0, length]
    h = [0.0, -drop, -drop + 0.02 * length / speed]  # road rate 0.02 m/s
    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(33000.0, hc.Damper.linear(c)),
                     hc.Suspension(30000.0, hc.Damper.linear(c)), dynamic_index=1.0)
    res = hc.simulate(car, hc.Profile(s, h), speed, 2.0, 1e-3)
    ref = simulate_oracle(1500.0, 1.144, 1.456, 1.144 * 1.456,
                          Corner(33000.0, DamperLaw.linear(c)), Corner(30000.0, DamperLaw.linear(c)),
                          s, h, speed, res.t)
    assert np.max(np.abs(res.front - ref["x"][:, 0])) <= 1e-8 * 0.06
    nq, a1 = ref["nq"], ref["a1"]
    roots = []
    for t0, t1, dense in ref["pieces"]:
        grid = np.linspace(t0, t1, max(3, int((t1 - t0) / 2e-5) + 2))
        rate = lambda t: dense(t)[nq] - a1 * dense(t)[nq + 1]
        values = rate(grid)
        for i in np.flatnonzero(np.sign(values[1:]) * np.sign(values[:-1]) < 0):
            roots.append(brentq(rate, grid[i], grid[i + 1], xtol=1e-14))
    roots = np.sort(roots)
    assert len(roots) == 3 and 1e-3 < roots[2] - roots[1] < 0.01  # the close pair
    np.testing.assert_allclose(res.extrema["front"].time, roots, rtol=0, atol=1e-8)
    # Kinds from the oracle: a maximum where the rate falls through zero.
    kinds = [1 if heave_rate_after(ref, t) < 0 else -1 for t in roots]
    np.testing.assert_array_equal(res.extrema["front"].kind, kinds)


def heave_rate_after(ref, t, dt=1e-6):
    """The oracle's front heave rate just after ``t``."""
    for t0, t1, dense in ref["pieces"]:
        if t0 <= t + dt <= t1:
            state = dense(t + dt)
            return state[ref["nq"]] - ref["a1"] * state[ref["nq"] + 1]
    raise ValueError(t)
