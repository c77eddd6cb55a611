"""The batch evaluator (halfcar/analysis/evaluate.py) and its design
variables (halfcar/analysis/variables.py)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import halfcar as hc
from halfcar.analysis.evaluate import INVALID_DESIGN, evaluate
from halfcar.analysis.sweep import METRICS, sweep
from halfcar.analysis.variables import apply
from halfcar.io.scenario import load_scenario

M, A1, A2 = 1500.0, 1.144, 1.456


def sedan(ratio=0.0):
    mf, mr = hc.corner_masses(M, A1, A2)
    return hc.Vehicle(M, A1, A2, hc.Suspension.from_ride(1.0, 0.5, mf, ratio),
                      hc.Suspension.from_ride(1.2, 0.5, mr, ratio), dynamic_index=1.0)


def test_flat_ride_metrics_equal_the_sweep_bit_for_bit():
    """Same designs, same kernel: the evaluator's flat-ride metrics are the
    integrator sweep's, exactly (the sweep's rear spring and damper rule is
    the variables' rule for vehicle.rear.stiffness_ratio). (The default
    sweep of this uncoupled car runs in closed form: tests/analysis/test_uncoupled.py.)"""
    car = sedan()
    ratios = np.linspace(0.8, 1.6, 9)
    speed = 30 / 3.6
    sw = sweep(car, hc.Step(0.05), [speed], ratios, duration=5.0, progress=False,
               method="integrator")
    ev = evaluate(car, hc.Step(0.05), speed, {"vehicle.rear.stiffness_ratio": ratios},
                  metrics=METRICS, duration=5.0)
    assert np.all(ev.status == 0)
    for j, m in enumerate(METRICS):
        np.testing.assert_array_equal(ev.values[:, j], sw.metrics[m][0, :, 0])


def test_speed_as_a_variable_equals_runs_at_each_speed():
    car = sedan()
    kmh = np.array([20.0, 28.0, 45.0])
    ev = evaluate(car, hc.Step(0.05), variables={"run.speed_kmh": kmh},
                  metrics=["sync_time_error", "residual_pitch_rms"])
    for i, v in enumerate(kmh):
        one = evaluate(car, hc.Step(0.05), v / 3.6, metrics=["sync_time_error",
                                                             "residual_pitch_rms"])
        np.testing.assert_array_equal(ev.values[i], one.values[0])


def test_dotted_keys_mean_what_they_mean_in_a_scenario(tmp_path):
    """A scenario case overriding keys gives the car apply() gives."""
    text = (
        'name = "k"\n[vehicle]\nmass = 1500.0\na1 = 1.144\na2 = 1.456\ndynamic_index = 1.0\n'
        '[vehicle.front]\nfrequency = 1.0\ndamper = { kind = "ideal", damping_ratio = 0.5 }\n'
        '[vehicle.rear]\nfrequency = 1.2\ndamper = { kind = "ideal", damping_ratio = 0.5 }\n'
        '[road]\ntype = "step"\nheight = 0.05\n[run]\nspeed_kmh = 28.0\n'
        '[[case]]\nname = "base"\n'
        '[[case]]\nname = "changed"\nvehicle.dynamic_index = 1.2\n'
        'vehicle.rear.stiffness_ratio = 1.3\n'
        'vehicle.front.damper = { kind = "ideal", damping_ratio = 0.35 }\n')
    path = tmp_path / "k.toml"
    path.write_text(text)
    base, changed = load_scenario(path).cases
    got = apply(base.vehicle, {"vehicle.dynamic_index": 1.2, "vehicle.rear.stiffness_ratio": 1.3,
                               "vehicle.front.damper.damping_ratio": 0.35})
    want = changed.vehicle
    assert got.dynamic_index == want.dynamic_index
    for axle in ("front", "rear"):
        g, w = getattr(got, axle), getattr(want, axle)
        assert g.stiffness == pytest.approx(w.stiffness, rel=1e-15)
        assert g.damper.extension == pytest.approx(w.damper.extension, rel=1e-15)
        assert g.damper.compression == w.damper.compression == 0.0


def test_stiffness_keeps_the_damping_ratio_unless_told_otherwise():
    car = sedan(1.0)
    v = apply(car, {"vehicle.front.stiffness": 2.0 * car.front.stiffness})
    assert v.front_damping_ratio == pytest.approx(car.front_damping_ratio, rel=1e-14)
    v = apply(car, {"vehicle.front.stiffness": 2.0 * car.front.stiffness},
              keep_damping_ratio=False)
    assert v.front.damper.extension == car.front.damper.extension
    v = apply(car, {"vehicle.rear.damper.extension": 1234.0,
                    "vehicle.rear.damper.compression_ratio": 0.25})
    assert (v.rear.damper.extension, v.rear.damper.compression) == (1234.0, 308.5)


def test_a_design_that_cannot_be_built_is_a_status_not_an_exception():
    car = sedan()
    ev = evaluate(car, hc.Step(0.05), 8.0,
                  {"vehicle.front.stiffness": [30000.0, -5.0, 30000.0]},
                  metrics=["sync_height_error", "travel_max_front"])
    assert list(ev.status) == [0, INVALID_DESIGN, 0]
    assert np.all(np.isnan(ev.values[1])) and np.all(np.isfinite(ev.values[[0, 2]]))
    assert "stiffness" in ev.messages[1] and "-5" in ev.messages[1]
    np.testing.assert_array_equal(ev.values[0], ev.values[2])


@pytest.mark.parametrize("kwargs, message", [
    (dict(variables={"vehicle.rear.colour": [1.0]}), "unknown key 'vehicle.rear.colour'"),
    (dict(metrics=["comfort"]), "unknown metric 'comfort'"),
    (dict(variables={"vehicle.rear.stiffness": [1.0], "vehicle.rear.frequency": [1.0]}),
     "at most one of"),
    (dict(variables={"vehicle.a1": [1.0, 1.1], "vehicle.a2": [1.0, 1.1, 1.2]}),
     "different lengths"),
    (dict(metrics=["tyre_load_rms_front"]), "need the car with wheels"),
    (dict(speed=None), "give a speed"),
    (dict(skip=6.0), "skip = 6.0 s"),
])
def test_malformed_requests_raise_naming_what_is_wrong(kwargs, message):
    args = dict(speed=8.0, metrics=["sync_height_error"], duration=5.0)
    args.update(kwargs)
    with pytest.raises(ValueError, match=message.replace("(", r"\(")):
        evaluate(sedan(), hc.Step(0.05), **args)


def test_same_inputs_same_outputs_bit_for_bit():
    car = sedan()
    var = {"vehicle.rear.stiffness_ratio": np.linspace(0.7, 2.0, 40),
           "vehicle.rear.damper.damping_ratio": np.linspace(0.2, 0.7, 40)}
    metrics = ["residual_pitch_rms", "seat_wk_rms", "travel_max_rear"]
    a = evaluate(car, hc.Bump(0.05, 1.0), 8.0, var, metrics, duration=4.0)
    b = evaluate(car, hc.Bump(0.05, 1.0), 8.0, var, metrics, duration=4.0)
    assert a.values.tobytes() == b.values.tobytes()


@settings(max_examples=15, deadline=None)
@given(k=st.floats(0.5, 2.5), zeta=st.floats(0.0, 1.5), di=st.floats(0.6, 1.6),
       kmh=st.floats(5.0, 150.0), comp=st.floats(0.0, 1.0))
def test_random_valid_designs_all_run(k, zeta, di, kmh, comp):
    ev = evaluate(sedan(), hc.Step(0.05), variables={
        "vehicle.rear.stiffness_ratio": [k], "vehicle.front.damper.damping_ratio": [zeta],
        "vehicle.rear.damper.compression_ratio": [comp], "vehicle.dynamic_index": [di],
        "run.speed_kmh": [kmh]}, metrics=["sync_time_error", "seat_wk_rms", "travel_max_front"],
        duration=3.0)
    assert ev.status[0] == 0
    assert math.isfinite(ev["seat_wk_rms"][0]) and ev["travel_max_front"][0] > 0.0


def test_to_pandas_has_one_row_per_design():
    pytest.importorskip("pandas")
    ev = evaluate(sedan(), hc.Step(0.05), 8.0, {"vehicle.rear.stiffness_ratio": [1.0, 1.2]},
                  metrics=["sync_time_error"])
    df = ev.to_pandas()
    assert list(df.columns) == ["vehicle.rear.stiffness_ratio", "sync_time_error", "status"]
    np.testing.assert_array_equal(df["sync_time_error"], ev["sync_time_error"])
