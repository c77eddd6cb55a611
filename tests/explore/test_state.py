"""The explorer's design: what it builds, and every bad value refused by name."""

import math

import numpy as np
import pytest

import halfcar as hc
from halfcar.explore.limits import BY_FIELD, CONTROLS, MAX_POINTS
from halfcar.explore.state import Design, DesignError


def test_the_default_design_is_the_reference_sedan_built_independently():
    model = Design().check()
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    front = hc.Suspension.from_ride(1.0, 0.5, mf, compression_ratio=0.0)
    k2 = 1.2 * front.stiffness
    c2 = 0.5 * 2.0 * math.sqrt(k2 * mr)
    expected = hc.Vehicle(1500.0, 1.144, 1.456, front,
                          hc.Suspension(k2, hc.Damper(c2, 0.0)), dynamic_index=1.0)
    assert model.vehicle == expected
    assert model.road == hc.Step(0.05)
    assert model.speed == 28.0 / 3.6


@pytest.mark.parametrize("kind, ratio", [("ideal", 0.0), ("linear", 1.0), ("bilinear", 0.35)])
def test_damper_kinds_set_the_compression_coefficient(kind, ratio):
    v = Design(damper_kind=kind, compression_ratio=0.35, rear_damping_ratio=0.3).check().vehicle
    for axle, zeta in (("front", 0.5), ("rear", 0.3)):
        damper = getattr(v, axle).damper
        assert damper.compression == ratio * damper.extension
    assert v.front_damping_ratio == pytest.approx(0.5, rel=1e-15)
    assert v.rear_damping_ratio == pytest.approx(0.3, rel=1e-15)
    assert v.front_frequency == pytest.approx(1.0, rel=1e-15)
    assert v.stiffness_ratio == pytest.approx(1.2, rel=1e-15)


def test_wheels_roads_and_the_dynamic_index():
    d = Design(wheels=True, wheel_mass=35.0, tyre_stiffness=180000.0, tyre_damping=50.0,
               dynamic_index=1.2, road_kind="bump", road_height=-0.03, road_length=2.0,
               road_at=1.5, bump_segments=64)
    model = d.check()
    assert model.vehicle.front.wheel == model.vehicle.rear.wheel == hc.Wheel(35.0, 180000.0, 50.0)
    assert model.vehicle.dynamic_index == 1.2
    assert model.road == hc.Bump(-0.03, 2.0, at=1.5, segments=64)
    assert Design(road_kind="ramp", road_length=3.0).check().road == hc.Ramp(0.05, 3.0)


@pytest.mark.parametrize("control", CONTROLS, ids=lambda c: c.field)
@pytest.mark.parametrize("where", ["below", "above", "nan", "inf", "text", "bool"])
def test_every_control_refuses_a_value_outside_its_range(control, where):
    bad = {"below": control.low - abs(control.low) * 1e-9 - 1e-12,
           "above": control.high * (1 + 1e-9) + 1e-12, "nan": math.nan, "inf": math.inf,
           "text": "fast", "bool": True}[where]
    with pytest.raises(DesignError) as err:
        Design(**{control.field: bad}).check()
    assert err.value.field == control.field
    message = str(err.value)
    assert control.field in message and control.label in message
    assert f">= {control.low:g}" in message and f"<= {control.high:g}" in message
    if control.unit:
        assert control.unit in message


@pytest.mark.parametrize("control", CONTROLS, ids=lambda c: c.field)
def test_both_ends_of_every_range_run(control):
    for value in (control.low, control.high):
        changes = {control.field: value}
        if control.field == "duration":
            changes["dt"] = 0.5
        if control.field == "road_height" or control.field == "road_length":
            changes["road_kind"] = "ramp"
        Design(**changes).check()


@pytest.mark.parametrize("changes, field, words", [
    ({"damper_kind": "magic"}, "damper_kind", ["magic", "ideal, bilinear, linear"]),
    ({"road_kind": "pothole"}, "road_kind", ["pothole", "step, ramp, bump"]),
    ({"wheels": 1}, "wheels", ["true or false"]),
    ({"road_height": 0.0}, "road_height", ["needs some height"]),
    ({"dt": 0.3}, "dt", ["does not divide"]),
    ({"dt": 6.0}, "dt", ["<= duration"]),
    ({"dt": -1e-3}, "dt", ["> 0"]),
    ({"duration": 20.0, "dt": 1e-5}, "duration", [str(MAX_POINTS), "output points"]),
    ({"mass": 0.0}, "mass", ["kg", "> 0"]),
    ({"a1": -1.0}, "a1", ["m", "> 0"]),
    ({"tyre_damping": -1.0}, "tyre_damping", ["N s/m", ">= 0"]),
    ({"bump_segments": 1}, "bump_segments", [">= 2"]),
    ({"residual_window": 0.0}, "residual_window", ["s", "> 0"]),
    ({"peak_band": -0.1}, "peak_band", [">= 0"]),
    ({"name": "../x"}, "name", ["plain name"]),
    ({"wheels": True, "tyre_stiffness": 5e4, "wheel_mass": 150.0, "mass": 1e5}, "vehicle",
     ["tyre", "compressed"]),
])
def test_bad_values_and_combinations_are_refused_by_name(changes, field, words):
    with pytest.raises(DesignError) as err:
        Design(**changes).check()
    assert err.value.field == field
    for word in words:
        assert word in str(err.value)


def test_an_unknown_field_is_refused():
    with pytest.raises(DesignError, match="unknown design field"):
        Design().replace(sped_kmh=3.0)


def test_the_controls_convert_display_units_to_the_fields_as_a_user_means_them():
    height, tyre = BY_FIELD["road_height"], BY_FIELD["tyre_stiffness"]
    assert height.to_field(7.0) == 0.07 and height.to_field(-0.5) == -0.005
    assert tyre.to_field(200.0) == 200000.0 and tyre.to_widget(180000.0) == 180.0
    assert height.widget_range == (-20.0, 20.0) and tyre.widget_range == (50.0, 500.0)
    for c in CONTROLS:
        assert c.low < c.high and c.step > 0


def closed_form_chart_k(speed_kmh, eps, zeta, f1, wheelbase):
    """docs/metrics.md §5, written out: k = eps/(1-eps) / (1 - tau w1 / C)^2."""
    tau = wheelbase / (speed_kmh / 3.6)
    c = math.pi * (1.0 + 2.0 / math.sqrt(1.0 - zeta * zeta))
    return eps / (1.0 - eps) / (1.0 - tau * 2.0 * math.pi * f1 / c) ** 2


@pytest.mark.parametrize("speed, zeta, f1", [(28.0, 0.5, 1.0), (60.0, 0.3, 1.3),
                                             (120.0, 0.7, 0.8)])
def test_the_chart_button_gives_the_closed_form(speed, zeta, f1):
    d = Design(speed_kmh=speed, front_damping_ratio=zeta, front_frequency=f1)
    assert d.chart_ratio() == pytest.approx(
        closed_form_chart_k(speed, 1.144 / 2.6, zeta, f1, 2.6), rel=1e-14)


def test_the_chart_button_refuses_below_the_minimum_speed():
    with pytest.raises(DesignError) as err:
        Design(speed_kmh=5.0).chart_ratio()
    # l w1 / C(0.5) = 2.6 * 2 pi / (pi (1 + 2 / sqrt(0.75))) m/s
    v_min = 2.6 * 2.0 / (1.0 + 2.0 / math.sqrt(0.75)) * 3.6
    assert err.value.field == "speed_kmh"
    assert f"{v_min:.4g} km/h" in str(err.value) and "minimum speed" in str(err.value)


def test_the_chart_button_refuses_a_ratio_outside_the_control():
    # just above the minimum speed k is huge
    with pytest.raises(DesignError, match="outside the control's range"):
        Design(speed_kmh=6.0).chart_ratio()


def test_olleys_button_sets_the_front_rear_frequency_ratio_to_0_8():
    d = Design()
    k = d.olley_ratio()
    assert k == pytest.approx((1.144 / 1.456) / 0.64, rel=1e-14)
    v = d.replace(stiffness_ratio=k).check().vehicle
    assert v.front_frequency / v.rear_frequency == pytest.approx(0.8, rel=1e-14)


def test_a_checked_design_runs_as_the_simulator_runs_it():
    model = Design(speed_kmh=40.0).check()
    res = hc.simulate(model.vehicle, model.road, model.speed, 5.0, 1e-3)
    assert np.isfinite(res.metrics().sync_height_error)
