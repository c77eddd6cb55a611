"""One explorer page as a Bokeh document, driven from Python (no browser):
every control reaches the design, bad values never reach the simulator."""

import math

import numpy as np
import pytest

pytest.importorskip("bokeh")

from bokeh.document import Document  # noqa: E402

from halfcar.explore import data  # noqa: E402
from halfcar.explore.app import build_document  # noqa: E402
from halfcar.explore.export import scenario_toml  # noqa: E402
from halfcar.explore.limits import CONTROLS  # noqa: E402
from halfcar.explore.state import Design  # noqa: E402


@pytest.fixture
def page():
    doc = Document()
    return doc, build_document(doc, Design())


def values(doc, name, column):
    return np.array(doc.get_model_by_name(name).data[column], dtype=float)


def metric(doc, name):
    src = doc.get_model_by_name("metrics").data
    return float(src["simulated"][list(src["name"]).index(name)])


def test_the_sliders_have_the_controls_ranges(page):
    doc, _ = page
    for c in CONTROLS:
        slider = doc.get_model_by_name(c.field)
        assert (slider.start, slider.end) == c.widget_range
        assert slider.title == c.label


def test_moving_the_speed_changes_the_curves_and_the_metrics(page):
    doc, session = page
    front = values(doc, "heave", "rear")
    before = metric(doc, "sync_time_error")
    doc.get_model_by_name("speed_kmh").value = 45.0
    assert session.design.speed_kmh == 45.0
    assert not np.array_equal(values(doc, "heave", "rear"), front)
    assert metric(doc, "sync_time_error") != before
    assert doc.get_model_by_name("toml").text == scenario_toml(session.design)
    assert "speed_kmh = 45.0" in doc.get_model_by_name("toml").text


def test_the_charts_k_button_gives_a_flat_ride(page):
    doc, session = page
    doc.get_model_by_name("speed_kmh").value = 60.0
    session.controls.chart_k._trigger_event(_click(session.controls.chart_k))
    k = session.design.chart_ratio()
    assert doc.get_model_by_name("stiffness_ratio").value == k == session.design.stiffness_ratio
    assert metric(doc, "sync_height_error") < 1e-12
    assert "k2/k1 set to the chart's" in doc.get_model_by_name("message").text


def test_olleys_button(page):
    doc, session = page
    session.controls.olley._trigger_event(_click(session.controls.olley))
    v = session.frame.model.vehicle
    assert v.front_frequency / v.rear_frequency == pytest.approx(0.8, rel=1e-14)


def test_choices_reach_the_design_and_grey_out_what_they_leave_unused(page):
    doc, session = page
    ratio = doc.get_model_by_name("compression_ratio")
    assert ratio.disabled
    doc.get_model_by_name("damper_kind").value = "bilinear"
    assert not ratio.disabled and session.design.damper_kind == "bilinear"
    d = session.frame.model.vehicle.front.damper
    assert d.compression == pytest.approx(0.5 * d.extension, rel=1e-15)
    doc.get_model_by_name("wheels").active = True
    assert session.frame.model.vehicle.has_wheels
    assert not doc.get_model_by_name("wheel_mass").disabled
    doc.get_model_by_name("tyre_stiffness").value = 250.0  # kN/m
    assert session.frame.model.vehicle.front.wheel.tyre_stiffness == 250000.0
    doc.get_model_by_name("road_kind").value = "bump"
    doc.get_model_by_name("road_length").value = 0.9
    doc.get_model_by_name("road_height").value = 7.0  # cm
    road = session.frame.model.road
    assert (type(road).__name__, road.height, road.length) == ("Bump", 0.07, 0.9)
    assert "wheels" in doc.get_model_by_name("notes").text


def test_a_bad_value_is_shown_and_never_simulated(page, monkeypatch):
    doc, session = page
    runs = []
    real = data.simulate
    monkeypatch.setattr(data, "simulate", lambda *a: runs.append(a) or real(*a))
    front = values(doc, "heave", "front")
    speed = doc.get_model_by_name("speed_kmh")
    speed.value = 1e9  # what a hand-made message could send past the slider
    assert runs == []
    message = doc.get_model_by_name("message").text
    assert "Not simulated" in message and "speed_kmh" in message and "km/h" in message
    assert "&lt;= 200" in message
    assert doc.get_model_by_name("download").disabled
    assert doc.get_model_by_name("toml").text.startswith("# no scenario")
    np.testing.assert_array_equal(values(doc, "heave", "front"), front)
    speed.value = math.nan
    assert runs == [] and "Not simulated" in doc.get_model_by_name("message").text
    speed.value = 40.0
    assert len(runs) == 1 and doc.get_model_by_name("message").text == ""
    assert not doc.get_model_by_name("download").disabled


def test_a_charts_k_below_the_minimum_speed_is_a_message(page):
    doc, session = page
    doc.get_model_by_name("speed_kmh").value = 5.0
    before = session.design.stiffness_ratio
    session.controls.chart_k._trigger_event(_click(session.controls.chart_k))
    assert session.design.stiffness_ratio == before
    assert "minimum speed" in doc.get_model_by_name("message").text


def _click(button):
    from bokeh.events import ButtonClick

    return ButtonClick(button)
