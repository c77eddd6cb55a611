"""The starting design from a scenario file, and ``halfcar explore`` refusing
what it cannot start from (exit 2, the file and key named), before any server."""

import socket
import sys
from pathlib import Path

import pytest

import halfcar as hc
from halfcar import cli
from halfcar.analysis.chart import stiffness_ratio
from halfcar.explore.starting import design_from_scenario
from halfcar.io.scenario import ScenarioError, load_scenario

from ..io.test_scenario import BASE, write

ROOT = Path(__file__).resolve().parents[2]


def test_the_shipped_sedan_starts_at_its_first_case():
    scenario = load_scenario(ROOT / "scenarios" / "sedan-step.toml")
    design = design_from_scenario(scenario)
    case = scenario.cases[0]
    assert design.speed_kmh == 28.0  # the file's number, not 28/3.6*3.6
    assert design.check().speed == case.speed
    assert design.damper_kind == "ideal"
    assert design.stiffness_ratio == pytest.approx(
        float(stiffness_ratio(2.6 / (28 / 3.6), 0.44, 0.5, 1.0)), rel=1e-14)
    assert design.front_frequency == pytest.approx(1.0, rel=1e-14)
    assert (design.mass, design.a1, design.a2) == (1500.0, 1.144, 1.456)
    assert design.name == "sedan-step-explore"
    v, w = design.check().vehicle, case.vehicle
    assert v.front.stiffness == pytest.approx(w.front.stiffness, rel=1e-14)
    assert v.rear.damper.extension == pytest.approx(w.rear.damper.extension, rel=1e-14)
    assert v.rear.damper.compression == w.rear.damper.compression == 0.0


def test_a_bump_with_wheels_and_bilinear_dampers(tmp_path):
    text = (BASE.replace('damper = { kind = "ideal", damping_ratio = 0.5 }',
                         'damper = { kind = "bilinear", damping_ratio = 0.4, '
                         'compression_ratio = 0.3 }\nwheel = { mass = 40.0, '
                         'tyre_stiffness = 2e5, tyre_damping = 10.0 }')
            .replace('type = "step"\nheight = 0.05', 'type = "bump"\nheight = 0.06\n'
                     'length = 0.8\nat = 2.0\nsegments = 33'))
    design = design_from_scenario(load_scenario(write(tmp_path, text)))
    assert design.damper_kind == "bilinear"
    assert design.compression_ratio == pytest.approx(0.3, rel=1e-14)
    assert design.rear_damping_ratio == pytest.approx(0.4, rel=1e-14)
    assert (design.wheels, design.wheel_mass, design.tyre_stiffness, design.tyre_damping) == (
        True, 40.0, 2e5, 10.0)
    assert design.check().road == hc.Bump(0.06, 0.8, at=2.0, segments=33)
    assert design.duration == 2.0


def edit(old, new):
    return lambda text: text.replace(old, new, 1)


#: (label, edit of BASE, the key the message names, words it holds)
REFUSED = [
    ("multi-slope damper", edit('[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "ideal", damping_ratio = 0.5 }',
                                '[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "multi-slope", extension_slopes = [3000.0, 1000.0], extension_knees = [0.1], compression_slopes = [800.0] }'),
     "vehicle.rear.damper", ["multi-slope"]),
    ("two damper laws", edit('[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "ideal", damping_ratio = 0.5 }',
                             '[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "linear", damping_ratio = 0.5 }'),
     "vehicle.rear.damper", ["one", "ideal", "linear"]),
    ("no damping", edit('[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { kind = "ideal", damping_ratio = 0.5 }',
                        '[vehicle.rear]\nstiffness_ratio = 1.234\ndamper = { extension = 0.0, compression = 0.0 }'),
     "vehicle.rear.damper", ["no extension damping"]),
    ("bump stop", edit("[vehicle.rear]", "bump_stop = { compression_travel = 0.05, stiffness = 1e5 }\n[vehicle.rear]"),
     "vehicle.front.bump_stop", ["bump stops"]),
    ("profile road", edit('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "p.csv"'),
     "road.type", ["Profile", "step, ramp and bump"]),
    ("too fast", edit("speed_kmh = 28.0", "speed_kmh = 300.0"), "run.speed_kmh",
     ["explorer", "300.0 km/h", "<= 200"]),
    ("stiff rear", edit("stiffness_ratio = 1.234", "stiffness_ratio = 9.0"),
     "vehicle.rear.stiffness", ["9.0", "<= 5"]),
    ("overdamped", edit('damper = { kind = "ideal", damping_ratio = 0.5 }', 'damper = { kind = "ideal", damping_ratio = 1.2 }'),
     "vehicle.front.damper", ["1.2", "<= 0.95"]),
]


@pytest.mark.parametrize("label, change, key, words", REFUSED, ids=[r[0] for r in REFUSED])
def test_what_the_explorer_cannot_show_is_refused_naming_the_key(tmp_path, label, change, key,
                                                                 words):
    (tmp_path / "p.csv").write_text("0.0,0.0\n1.0,0.05\n")
    path = write(tmp_path, change(BASE))
    with pytest.raises(ScenarioError) as err:
        design_from_scenario(load_scenario(path))
    message = str(err.value)
    assert message.startswith(f"{path}: {key}: "), message
    for word in words:
        assert word in message


def test_the_key_names_the_first_case_when_there_are_cases(tmp_path):
    path = write(tmp_path, BASE + '[[case]]\nname = "fast"\nrun.speed_kmh = 250.0\n')
    with pytest.raises(ScenarioError, match=r": case\[fast\]\.run\.speed_kmh: "):
        design_from_scenario(load_scenario(path))


def test_halfcar_explore_exits_2_on_a_bad_file_naming_file_and_key(tmp_path, capsys):
    path = write(tmp_path, BASE.replace("mass = 1500.0", "mass = -1.0"))
    assert cli.main(["explore", str(path), "--no-browser", "--port", "0"]) == 2
    err = capsys.readouterr().err
    assert f"{path}: vehicle.mass: out of range" in err
    path = write(tmp_path, edit("speed_kmh = 28.0", "speed_kmh = 300.0")(BASE), "fast.toml")
    assert cli.main(["explore", str(path), "--no-browser", "--port", "0"]) == 2
    assert f"{path}: run.speed_kmh: outside what the explorer allows" in capsys.readouterr().err
    assert cli.main(["explore", str(tmp_path / "missing.toml"), "--no-browser"]) == 2
    assert "missing.toml" in capsys.readouterr().err


def test_halfcar_explore_without_bokeh_says_how_to_install_it(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "bokeh", None)  # import bokeh -> ImportError
    assert cli.main(["explore", "--no-browser"]) == 2
    assert "pip install 'halfcar[explore]'" in capsys.readouterr().err


@pytest.mark.parametrize("port", ["70000", "-1"])
def test_halfcar_explore_refuses_a_bad_port(port, capsys):
    assert cli.main(["explore", "--no-browser", "--port", port]) == 2
    assert f"--port = {port}" in capsys.readouterr().err


def test_halfcar_explore_refuses_a_port_in_use(capsys):
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        assert cli.main(["explore", "--no-browser", "--port", str(port)]) == 2
    assert f"cannot listen on 127.0.0.1:{port}" in capsys.readouterr().err
