"""The result object: outputs built on first access, read-only, the same
whenever and in whatever order they are read.

Oracle: a second run of the same car read in the opposite order (same
inputs, same outputs, bit for bit), and the eager constructor a results
file uses.
"""

import numpy as np
import pytest

import halfcar as hc
from halfcar.simulation.result import _ARRAY_OUTPUTS, _EVENT_OUTPUTS

from ..conftest import coupled_bilinear_car


def _wheeled_car():
    stop = hc.BumpStop(0.03, 5e5)
    front = hc.Suspension(30000.0, hc.Damper(2400.0, 800.0), wheel=hc.Wheel(40.0, 2e5, 300.0),
                          bump_stop=stop)
    rear = hc.Suspension(36000.0, hc.Damper(2100.0, 700.0), wheel=hc.Wheel(45.0, 2e5))
    return hc.Vehicle(1500.0, 1.144, 1.456, front, rear, dynamic_index=1.2)


@pytest.mark.parametrize("car", [coupled_bilinear_car(), _wheeled_car()], ids=["2dof", "4dof"])
def test_outputs_do_not_depend_on_when_or_in_what_order_they_are_read(car):
    road = hc.Bump(0.08, 0.5, at=1.0)
    first = hc.Simulator(car).simulate(road, 8.0, 3.0, 1e-3)
    second = hc.Simulator(car).simulate(road, 8.0, 3.0, 1e-3)
    names = _ARRAY_OUTPUTS + _EVENT_OUTPUTS
    a = {n: getattr(first, n) for n in names}
    b = {n: getattr(second, n) for n in reversed(names)}
    for n in _ARRAY_OUTPUTS:
        if a[n] is None:
            assert b[n] is None and n in ("wheel", "wheel_velocity", "tyre_force", "contact",
                                          "bump_stop_force") and not car.has_wheels
            continue
        np.testing.assert_array_equal(a[n], b[n], err_msg=n)
        assert getattr(first, n) is a[n]  # built once
    assert a["events"] == b["events"] and len(a["events"]) > 0
    for o in ("front", "rear"):
        np.testing.assert_array_equal(a["extrema"][o].time, b["extrema"][o].time)
    if car.has_wheels:
        assert first.wheel.shape == (3001, 2) and first.bump_stop_force.shape == (3001, 2)


def test_the_result_is_read_only_and_its_repr_short():
    res = hc.simulate(coupled_bilinear_car(), hc.Step(0.05), 10.0, 5.0, 1e-3)
    with pytest.raises(AttributeError, match="read-only"):
        res.front = np.zeros(3)
    with pytest.raises(AttributeError):
        res.speed = 3.0
    text = repr(res)
    assert len(text) < 200 and "Step" in text and "10 m/s" in text


def test_the_eager_constructor_names_what_is_missing_or_unknown():
    res = hc.simulate(coupled_bilinear_car(), hc.Step(0.05), 10.0, 1.0, 1e-2)
    given = {n: getattr(res, n) for n in _ARRAY_OUTPUTS + _EVENT_OUTPUTS}
    inputs = dict(vehicle=res.vehicle, road=res.road, speed=res.speed, duration=res.duration,
                  dt=res.dt, branch_names=res.branch_names)
    copy = hc.SimulationResult(**inputs, **given)
    np.testing.assert_array_equal(copy.rear_acceleration, res.rear_acceleration)
    given.pop("front")
    with pytest.raises(TypeError, match="front"):
        hc.SimulationResult(**inputs, **given)
    with pytest.raises(TypeError, match="unknown outputs"):
        hc.SimulationResult(**inputs, **given, front=res.front, fronts=res.front)


def test_the_table_methods_hand_over_to_the_frames_module():
    res = hc.simulate(coupled_bilinear_car(), hc.Step(0.05), 10.0, 1.0, 1e-2)
    df = res.to_pandas()
    np.testing.assert_array_equal(df["rear"].to_numpy(), res.rear)
    assert df.index.name == "t" and df.attrs["units"]["front"] == "m"
    ds = res.to_xarray()
    assert ds["front"].dims == ("t",) and ds["damper_force"].dims == ("t", "axle")
    np.testing.assert_array_equal(ds["damper_force"].sel(axle="rear").values,
                                  res.damper_force[:, 1])
