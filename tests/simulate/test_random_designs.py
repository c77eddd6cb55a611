"""Every valid design runs, and a sample of them matches the oracle.

Designs: tests/simulate/designs.py (every car and road kind halfcar has).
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


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=SEEDS)
@example(seed=1)
def test_random_designs_match_the_oracle(seed):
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
