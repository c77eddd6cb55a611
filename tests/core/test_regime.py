"""The regime cache's float buffer is allocated without zeroing
(halfcar.core.regime.new_cache_buffers): every entry a run reads is written
by the slot fill first. Oracle: the same runs on a buffer of NaN and on one
of zeros agree bit for bit (a read of an unwritten entry would carry the NaN
into the results, or flip a comparison)."""

import numpy as np
import pytest

import halfcar as hc
from halfcar.simulation.simulator import Simulator
from halfcar.standards.iso8608 import random_profile

from ..conftest import coupled_bilinear_car, corner_car
from ..simulation.designs import random_design


def _wheeled_car():
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    front = hc.Suspension.from_ride(1.0, 0.4, mf, 1 / 3)
    rear = hc.Suspension.from_ride(1.2, 0.4, mr, 1 / 3)
    return hc.Vehicle(1500.0, 1.144, 1.456,
                      hc.Suspension(front.stiffness, front.damper, wheel=hc.Wheel(40.0, 2e5, 0.0)),
                      hc.Suspension(rear.stiffness, rear.damper, wheel=hc.Wheel(45.0, 2e5, 0.0)),
                      dynamic_index=1.0)


_CASES = {
    "coupled bilinear step": (coupled_bilinear_car(), hc.Step(0.05), 28 / 3.6, 3.0, 1e-3),
    "ideal dampers step": (corner_car(), hc.Step(0.05), 20.0, 3.0, 1e-3),
    "4-DOF class C road": (_wheeled_car(), random_profile("C", 120.0, seed=8608, spacing=0.05),
                           80 / 3.6, 4.0, 1e-3),
}
for _seed in range(12):
    _d = random_design(_seed, max_duration=2.0)
    _CASES[f"random design {_seed}"] = (_d.vehicle(), _d.road, _d.speed, _d.duration, _d.dt)


def _bits(arrays):
    return [np.ascontiguousarray(a).view(np.uint8).tobytes() for a in arrays]


def _run(case, fill, metrics):
    vehicle, road, speed, duration, dt = case
    sim = Simulator(vehicle)
    real, ints = sim.new_regime_cache(metrics=metrics)
    real[:] = fill
    try:
        if metrics:
            sim._caches["metrics"] = (real, ints)
            return _bits(sim.metrics(road, speed, duration, 1.0, 1.0, 1e-4))
        return _bits(sim.run_kernel(road, speed, duration, dt, (real, ints)))
    except hc.SimulationError as err:  # the same failure, at the same time
        return str(err)


@pytest.mark.parametrize("metrics", [False, True], ids=["trajectory", "metrics"])
@pytest.mark.parametrize("name", sorted(_CASES))
def test_an_unwritten_cache_is_never_read(name, metrics):
    assert _run(_CASES[name], np.nan, metrics) == _run(_CASES[name], 0.0, metrics)
