"""simulate(): bad input, the result object, and status codes as exceptions."""

import numpy as np
import pytest

import halfcar as hc
from halfcar.simulation import simulator as sim_module

from ..conftest import coupled_bilinear_car


@pytest.mark.parametrize("kwargs, words", [
    (dict(speed=0.0), ["speed", "0.0", "m/s", "> 0"]),
    (dict(speed=-5.0), ["speed", "-5.0 m/s"]),
    (dict(speed=float("nan")), ["speed", "nan"]),
    (dict(duration=0.0), ["duration", "s", "> 0"]),
    (dict(duration=float("inf")), ["duration", "inf"]),
    (dict(dt=0.0), ["dt", "> 0"]),
    (dict(dt=2.0, duration=1.0), ["dt = 2.0 s", "<= duration", "1.0 s"]),
    (dict(dt=float("nan")), ["dt", "nan"]),
    # The grid must end at the run's end: never a silent early stop.
    (dict(dt=0.3, duration=5.0), ["dt = 0.3 s", "does not divide", "duration = 5.0 s",
                                  "0.294117647059 s (17 steps)", "0.3125 s (16 steps)"]),
    (dict(road=0.05), ["road", "Road"]),
    (dict(vehicle="car"), ["vehicle", "Vehicle"]),
])
def test_bad_simulate_input(kwargs, words):
    args = dict(vehicle=coupled_bilinear_car(), road=hc.Step(0.05), speed=10.0,
                duration=1.0, dt=1e-3)
    args.update(kwargs)
    with pytest.raises(ValueError) as err:
        hc.simulate(**args)
    for word in words:
        assert word in str(err.value)


def test_result_arrays_and_units():
    car = coupled_bilinear_car(1.2)
    res = hc.simulate(car, hc.Step(0.05), 10.0, 2.0, 1e-3)
    assert res.t.shape == (2001,) and res.t[-1] == pytest.approx(2.0)
    for name in ("front", "rear", "bounce", "pitch", "road_front", "road_rear",
                 "front_acceleration", "bounce_acceleration", "pitch_acceleration"):
        assert getattr(res, name).shape == (2001,)
    for name in ("damper_velocity", "damper_force", "damper_branch",
                 "suspension_deflection", "spring_force"):
        assert getattr(res, name).shape == (2001, 2)
    # Road inputs: front steps at 0, rear at l/v (value after the jump).
    assert res.road_front[0] == 0.05
    tau = car.wheelbase / 10.0
    np.testing.assert_array_equal(res.road_rear, np.where(res.t >= tau - 1e-12, 0.05, 0.0))
    # Damper force from the branch at each point: c(branch) * w.
    d = car.front.damper
    np.testing.assert_allclose(res.damper_force[:, 0], d.force(res.damper_velocity[:, 0]),
                               rtol=1e-15, atol=1e-12)
    # Events are in time order; extrema alternate max/min.
    times = [e.time for e in res.events]
    assert times == sorted(times) and len(times) > 4
    kinds = res.extrema["front"].kind
    assert np.all(kinds[1:] == -kinds[:-1])
    t, value, kind = res.peak("front", 1)
    assert kind == 1 and t == res.extrema["front"].time[0]
    with pytest.raises(ValueError, match="peak number = 99"):
        res.peak("front", 99)


def test_event_cluster_becomes_a_clear_error(monkeypatch):
    monkeypatch.setattr(sim_module, "MAX_CLUSTER", 0)
    # Unreachable for continuous elements; forced here by a zero limit.
    with pytest.raises(hc.SimulationError, match="without the integrator advancing") as err:
        hc.simulate(coupled_bilinear_car(), hc.Step(0.05), 10.0, 2.0, 1e-3)
    assert err.value.time > 0.0


def test_same_inputs_same_outputs_bit_for_bit():
    car = coupled_bilinear_car(0.9)
    a = hc.simulate(car, hc.Bump(0.05, 0.6), 8.0, 2.0, 1e-3)
    b = hc.simulate(car, hc.Bump(0.05, 0.6), 8.0, 2.0, 1e-3)
    assert np.array_equal(a.front, b.front) and np.array_equal(a.rear, b.rear)
    assert a.events == b.events
