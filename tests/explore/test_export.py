"""The exported scenario: read back by the scenario reader, the same car,
road and speed, and bit-identical metrics from ``simulate`` and ``halfcar run``."""

import math
import tomllib

import numpy as np
import pytest

import halfcar as hc
from halfcar import cli
from halfcar.explore.export import scenario_toml
from halfcar.explore.state import Design, DesignError
from halfcar.io.hdf5 import read_results
from halfcar.io.scenario import load_scenario

DESIGNS = {
    "default": Design(),
    "chart": Design(speed_kmh=40.0).replace(stiffness_ratio=Design(speed_kmh=40.0).chart_ratio()),
    "bilinear, coupled": Design(damper_kind="bilinear", compression_ratio=0.35,
                                dynamic_index=1.2, rear_damping_ratio=0.37,
                                front_frequency=1.17, speed_kmh=53.5, stiffness_ratio=1.4321),
    "linear, wheels": Design(damper_kind="linear", wheels=True, wheel_mass=42.0,
                             tyre_stiffness=215000.0, tyre_damping=25.0),
    "ramp": Design(road_kind="ramp", road_height=0.07, road_length=1.3, road_at=0.4),
    "bump": Design(road_kind="bump", road_height=-0.045, road_length=0.7, bump_segments=97,
                   duration=6.5, dt=0.0005, residual_window=1.5, event_window=2.5,
                   peak_band=0.01, speed_kmh=17.5),
}


def same(a, b):
    """Equal to the last bit (NaN equal to NaN)."""
    return a == b or (isinstance(a, float) and math.isnan(a) and math.isnan(b))


def exported(tmp_path, design):
    path = tmp_path / f"{design.name}.toml"
    path.write_text(scenario_toml(design))
    return path


@pytest.mark.parametrize("label", DESIGNS)
def test_the_reader_builds_the_explorers_car_road_and_run(tmp_path, label):
    design = DESIGNS[label]
    model = design.check()
    scenario = load_scenario(exported(tmp_path, design))
    (case,) = scenario.cases
    assert case.vehicle == model.vehicle  # every field, exactly
    assert case.road == model.road
    assert case.speed == model.speed
    assert (case.duration, case.dt) == (design.duration, design.dt)
    assert (case.residual_window, case.event_window, case.peak_band) == (
        design.residual_window, design.event_window, design.peak_band)


@pytest.mark.parametrize("label", DESIGNS)
def test_the_exported_file_gives_bit_identical_metrics_and_motion(tmp_path, label):
    design = DESIGNS[label]
    model = design.check()
    direct = hc.simulate(model.vehicle, model.road, model.speed, design.duration, design.dt)
    mine = direct.metrics(design.residual_window, design.event_window, design.peak_band)
    (case,) = load_scenario(exported(tmp_path, design)).cases
    again = hc.simulate(case.vehicle, case.road, case.speed, case.duration, case.dt)
    theirs = again.metrics(case.residual_window, case.event_window, case.peak_band)
    for name, value in mine.as_dict().items():
        assert same(value, theirs.as_dict()[name]), name
    np.testing.assert_array_equal(direct.front, again.front)
    np.testing.assert_array_equal(direct.rear, again.rear)


def test_halfcar_run_reproduces_the_metrics_to_the_last_digit(tmp_path, capsys):
    design = DESIGNS["chart"]
    model = design.check()
    mine = hc.simulate(model.vehicle, model.road, model.speed, design.duration,
                       design.dt).metrics()
    assert mine.sync_height_error < 1e-12  # the chart's k: a flat ride
    out = tmp_path / "out" / "x.h5"
    assert cli.main(["run", str(exported(tmp_path, design)), "-o", str(out)]) == 0
    assert "design" in capsys.readouterr().out
    theirs = read_results(out).metrics["design"]
    for name, value in mine.as_dict().items():
        assert same(value, theirs.as_dict()[name]), name


def test_the_file_gives_coefficients_written_exactly_and_the_controls_as_comments():
    design = DESIGNS["bilinear, coupled"]
    text = scenario_toml(design)
    data = tomllib.loads(text)
    v = design.check().vehicle
    front, rear = data["vehicle"]["front"], data["vehicle"]["rear"]
    assert front["stiffness"] == v.front.stiffness and rear["stiffness"] == v.rear.stiffness
    assert front["damper"] == {"extension": v.front.damper.extension,
                               "compression": v.front.damper.compression}
    assert rear["damper"]["compression"] == v.rear.damper.compression
    assert f"stiffness = {v.front.stiffness!r}" in text
    assert "k2/k1 = 1.4321" in text and "f1 = 1.17 Hz" in text
    assert data["run"] == {"speed_kmh": 53.5, "duration": 5.0, "dt": 0.001}
    assert "wheel" not in front
    assert tomllib.loads(scenario_toml(DESIGNS["linear, wheels"]))["vehicle"]["rear"]["wheel"] \
        == {"mass": 42.0, "tyre_stiffness": 215000.0, "tyre_damping": 25.0}


def test_a_bad_design_exports_nothing():
    with pytest.raises(DesignError, match="speed_kmh"):
        scenario_toml(Design(speed_kmh=500.0))
