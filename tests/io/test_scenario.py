"""Scenario files: resolution of the shipped ones, and every kind of bad input."""

import math
import textwrap
from pathlib import Path

import numpy as np
import pytest

import halfcar as hc
from halfcar.analysis.chart import stiffness_ratio
from halfcar.io.scenario import ScenarioError, load_scenario

ROOT = Path(__file__).resolve().parents[2]

BASE = """
name = "t"
[vehicle]
mass = 1500.0
a1 = 1.144
a2 = 1.456
dynamic_index = 1.0
[vehicle.front]
frequency = 1.0
damper = { kind = "ideal", damping_ratio = 0.5 }
[vehicle.rear]
stiffness_ratio = 1.234
damper = { kind = "ideal", damping_ratio = 0.5 }
[road]
type = "step"
height = 0.05
[run]
speed_kmh = 28.0
duration = 2.0
dt = 0.001
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize("name", ["sedan-step", "linear-vs-ideal",
                                  "coupled-dynamic-index", "speed-bump"])
def test_shipped_scenarios_load(name):
    sc = load_scenario(ROOT / "scenarios" / f"{name}.toml")
    assert sc.name == name and len(sc.cases) >= 2


def test_sedan_step_rear_from_the_chart():
    sc = load_scenario(ROOT / "scenarios" / "sedan-step.toml")
    case = sc.cases[0]
    v = case.vehicle
    expected = stiffness_ratio(v.wheelbase / case.speed, v.epsilon, 0.5, 1.0)
    assert v.stiffness_ratio == pytest.approx(expected, rel=1e-13)
    assert v.rear_damping_ratio == pytest.approx(0.5, rel=1e-13)
    assert v.rear.damper.kind == "ideal"
    assert case.speed == pytest.approx(28 / 3.6)


def test_resolution_of_units_and_damping_ratios(tmp_path):
    sc = load_scenario(write(tmp_path, BASE))
    (case,) = sc.cases
    assert case.name == "base"
    v = case.vehicle
    assert v.front_frequency == pytest.approx(1.0, rel=1e-14)
    assert v.stiffness_ratio == pytest.approx(1.234, rel=1e-14)
    assert v.front.damper == hc.Damper(2 * 0.5 * math.sqrt(v.front.stiffness * v.front_mass), 0.0)


def test_case_overrides_merge_and_replace(tmp_path):
    text = BASE + """
[[case]]
name = "lin"
vehicle.front.damper = { kind = "linear", damping_ratio = 0.3 }
run.speed_kmh = 40.0
[[case]]
name = "stiff"
vehicle.rear.stiffness = 50000.0
vehicle.dynamic_index = 1.2
"""
    sc = load_scenario(write(tmp_path, text))
    lin, stiff = sc.cases
    assert lin.vehicle.front.damper.kind == "linear"
    assert lin.vehicle.front_damping_ratio == pytest.approx(0.3)
    assert lin.vehicle.rear.damper.kind == "ideal"          # untouched
    assert lin.speed == pytest.approx(40 / 3.6)
    assert stiff.vehicle.rear.stiffness == 50000.0          # replaced stiffness_ratio
    assert stiff.vehicle.dynamic_index == 1.2


def test_profile_csv(tmp_path):
    (tmp_path / "road.csv").write_text("distance,height\n0,0\n1,0\n1,0.02\n3,0.02\n")
    text = BASE.replace('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "road.csv"')
    case = load_scenario(write(tmp_path, text)).cases[0]
    np.testing.assert_array_equal(case.road.distance, [0, 1, 1, 3])


def error_of(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    message = str(err.value)
    assert message.startswith(str(path) + ": ")
    return message


@pytest.mark.parametrize("old, new, words", [
    # unknown key, with a did-you-mean
    ("mass = 1500.0", "mas = 1500.0", ["vehicle.mas", "unknown key", "did you mean 'mass'"]),
    # missing key
    ("a2 = 1.456\n", "", ["vehicle.a2", "missing"]),
    # wrong type
    ("mass = 1500.0", 'mass = "heavy"', ["vehicle.mass", "must be a number", "kg", "'heavy'"]),
    # value out of range
    ("mass = 1500.0", "mass = -1500.0", ["vehicle.mass", "out of range", "-1500.0 kg", "> 0"]),
    ("dt = 0.001", "dt = 5.0", ["run.dt", "<= run.duration"]),
    # two of a set of exclusive keys
    ("dynamic_index = 1.0", "dynamic_index = 1.0\npitch_radius = 1.2",
     ["vehicle", "at most one of dynamic_index, pitch_radius, pitch_inertia"]),
    ("speed_kmh = 28.0", "speed_kmh = 28.0\nspeed = 7.0", ["run", "speed, speed_kmh"]),
    # none of a required set
    ("dynamic_index = 1.0\n", "", ["vehicle", "missing one of dynamic_index"]),
    # bad choice
    ('type = "step"', 'type = "stpe"', ["road.type", "did you mean 'step'"]),
    ('kind = "ideal", damping_ratio = 0.5 }\n[vehicle.rear]',
     'kind = "bilinear", damping_ratio = 0.5 }\n[vehicle.rear]',
     ["vehicle.front.damper.compression_ratio", "missing"]),
    ("height = 0.05", "height = 0.05\nlength = 2.0", ["road.length", "not a key of a step road"]),
    ("stiffness_ratio = 1.234", 'stiffness_ratio = "chart"\n', []),  # valid: no error here
])
def test_bad_scenarios(tmp_path, old, new, words):
    assert old in BASE
    text = BASE.replace(old, new, 1)
    if not words:
        load_scenario(write(tmp_path, text))
        return
    message = error_of(tmp_path, text)
    for word in words:
        assert word in message, message


def test_chart_below_minimum_speed(tmp_path):
    text = BASE.replace("stiffness_ratio = 1.234", 'stiffness_ratio = "chart"').replace(
        "speed_kmh = 28.0", "speed_kmh = 3.0")
    message = error_of(tmp_path, text)
    assert "vehicle.rear.stiffness_ratio" in message and "no flat ride" in message


def test_case_overriding_unknown_key(tmp_path):
    message = error_of(tmp_path, BASE + '[[case]]\nname = "x"\nvehicle.front.stifness = 3.0\n')
    assert "case[x].vehicle.front.stifness" in message and "did you mean 'stiffness'" in message


def test_case_without_name(tmp_path):
    assert "case[0].name" in error_of(tmp_path, BASE + "[[case]]\nrun.duration = 1.0\n")


@pytest.mark.parametrize("csv_text, words", [
    (None, ["road.file", "cannot read profile CSV"]),
    ("distance,height\n0,0\n1,abc\n", ["data row 2", "expected two numbers"]),
    ("distance,height\n", ["no data rows"]),
    ("0,0\n2,0\n1,0.1\n", ["nondecreasing"]),
])
def test_bad_profile_csv(tmp_path, csv_text, words):
    if csv_text is not None:
        (tmp_path / "road.csv").write_text(csv_text)
    text = BASE.replace('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "road.csv"')
    message = error_of(tmp_path, text)
    for word in words:
        assert word in message, message


def test_not_toml(tmp_path):
    assert "not valid TOML" in error_of(tmp_path, "name = \n")


def test_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match="cannot read"):
        load_scenario(tmp_path / "nope.toml")
