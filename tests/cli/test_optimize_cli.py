"""``halfcar optimize``: the results file's /optimum, figures, printed
optimum, errors in [optimize] (exit 2 naming FILE and key), --force, and
the shipped scenarios."""

import math
import re
import textwrap
from pathlib import Path

import h5py
import numpy as np
import pytest

import halfcar as hc
from halfcar import cli
from halfcar.io.optimum import read_optimum
from halfcar.io.scenario import load_scenario, optimize_spec

ROOT = Path(__file__).resolve().parents[2]
K = "vehicle.rear.stiffness_ratio"

CAR = """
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
duration = 5.0
"""

OPTIMIZE = """
[optimize]
objective = "residual_pitch_rms"
constraints = [{ metric = "sync_height_error", max = 0.001 }]
seed = 3
maxiter = 5
popsize = 5
[optimize.variables]
"vehicle.rear.stiffness_ratio" = { min = 0.8, max = 1.6 }
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_writes_the_optimum_every_design_and_the_figures(tmp_path, capsys):
    scenario = write(tmp_path, CAR + OPTIMIZE)
    out = tmp_path / "out" / "o.h5"
    assert cli.main(["optimize", str(scenario), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    with h5py.File(out) as f:
        assert f.attrs["kind"] == "optimize" and f.attrs["scenario"] == scenario.read_text()
        for key in ("halfcar_version", "created", "numpy_version", "scipy_version",
                    "numba_version", "h5py_version", "python_version"):
            assert key in f.attrs
        opt = f["optimum"].attrs
        k, objective = float(opt[K]), float(opt["objective"])
        assert opt["objective_name"] == "residual_pitch_rms"
        assert opt["method"] == "differential_evolution" and int(opt["seed"]) == 3
        assert '"sync_height_error"' in opt["constraints"] and '"max": 0.001' in opt["constraints"]
        assert float(opt["constraint_sync_height_error"]) == pytest.approx(1e-3, rel=1e-6)
        n = f["designs/status"].shape[0]
        assert n > 5 * 6 and f["designs/variables"][K].shape == (n,)
        assert f["designs/variables"][K].attrs["units"] == "-"
        assert f["designs/metrics/residual_pitch_rms"].shape == (n,)
        assert f["designs/metrics/sync_height_error"].shape == (n,)
        assert f["designs/feasible"].dtype == bool
        assert f["history/best"].shape[0] == f["history/phase"].shape[0]
        i = int(opt["index"])
        assert f["designs/variables"][K][i] == k
        assert f["designs/metrics/residual_pitch_rms"][i] == objective
    for name in ("convergence.png", "variables.png"):
        assert (tmp_path / "out" / "o" / name).stat().st_size > 5000
    assert not (tmp_path / "out" / "o" / "front.png").exists()
    # The printed optimum: each variable with its unit, the objective and the constraint.
    assert re.search(rf"{re.escape(K)}\s+{k:.6g} -\s+in \[0.8, 1.6\]", printed)
    assert re.search(rf"residual_pitch_rms\s+{objective:.6g} -\s+\(objective", printed)
    assert re.search(r"sync_height_error\s+0.001 -\s+constraint <= 0.001: active", printed)
    assert f"wrote {out}" in printed
    # The file is the API's result on the same inputs, bit for bit.
    res, vehicle, road, attrs = read_optimum(out)
    case = load_scenario(scenario).cases[0]
    direct = hc.optimize(case.vehicle, case.road, case.speed, {K: (0.8, 1.6)},
                         objective="residual_pitch_rms", seed=3, maxiter=5, popsize=5,
                         constraints=[{"metric": "sync_height_error", "max": 0.001}],
                         duration=5.0)
    assert res.designs.tobytes() == direct.designs.tobytes()
    assert res.values.tobytes() == direct.values.tobytes()
    assert res.variables == direct.variables and res.objective == direct.objective
    assert res.phases == direct.phases and res.index == direct.index
    assert res.constraints == direct.constraints
    np.testing.assert_array_equal(res.convergence, direct.convergence)
    assert vehicle.rear.stiffness == case.vehicle.rear.stiffness and road.height == 0.05


def test_force_semantics(tmp_path, capsys):
    scenario = write(tmp_path, CAR + OPTIMIZE.replace("maxiter = 5", "maxiter = 1"))
    out = tmp_path / "o.h5"
    out.write_bytes(b"precious")
    assert cli.main(["optimize", str(scenario), "-o", str(out), "-q"]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_bytes() == b"precious" and not (tmp_path / "o").exists()
    assert cli.main(["optimize", str(scenario), "-o", str(out), "-q", "--force"]) == 0
    assert read_optimum(out)[0].evaluations > 0
    (tmp_path / "o" / "stale.png").write_bytes(b"x")
    assert cli.main(["optimize", str(scenario), "-o", str(out), "-q"]) == 2
    assert cli.main(["optimize", str(scenario), "-o", str(out), "-q", "--force"]) == 0
    assert not (tmp_path / "o" / "stale.png").exists()  # the figure folder is replaced whole
    assert list(tmp_path.glob(".halfcar-tmp-*")) == []
    # halfcar plot redraws the set's figures from the file.
    capsys.readouterr()
    assert cli.main(["plot", str(out), "-o", str(tmp_path / "again")]) == 0
    assert sorted(p.name for p in (tmp_path / "again").iterdir()) == ["convergence.png",
                                                                     "variables.png"]


def test_several_objectives_give_a_front(tmp_path, capsys):
    pytest.importorskip("pymoo")
    text = CAR + """
    [optimize]
    objectives = ["residual_pitch_rms", "event_pitch_rms"]
    seed = 2
    maxiter = 4
    popsize = 5
    [optimize.variables]
    vehicle.rear.stiffness_ratio = { min = 0.8, max = 1.6 }
    vehicle.rear.damper.damping_ratio = { min = 0.2, max = 0.8 }
    """
    scenario = write(tmp_path, text)  # unquoted dotted keys are read as the same variables
    out = tmp_path / "m.h5"
    assert cli.main(["optimize", str(scenario), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "compromise design of the Pareto front" in printed and "Pareto front:" in printed
    assert (tmp_path / "m" / "front.png").stat().st_size > 5000
    res = read_optimum(out)[0]
    assert res.method == "nsga2" and res.objectives == ("residual_pitch_rms", "event_pitch_rms")
    assert res.front.size >= 2 and res.index in res.front
    with h5py.File(out) as f:
        assert f["optimum"].attrs["objective"].shape == (2,)
        assert f["optimum"].attrs["objective_name"] == '["residual_pitch_rms", "event_pitch_rms"]'
        assert "vehicle.rear.damper.damping_ratio" in f["optimum"].attrs


# A bad [optimize] table: the key named, exit 2, nothing written.
_VARS = '[optimize.variables]\n"vehicle.rear.stiffness_ratio" = { min = 0.8, max = 1.6 }\n'
_OBJ = '[optimize]\nobjective = "residual_pitch_rms"\n'
BAD = [
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness_ratio" = { min = 1.6, max = 0.8 }\n',
     r"optimize.variables.vehicle.rear.stiffness_ratio.max: out of range \(got 0.8 -?, "
     r"allowed > min = 1.6"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness" = { min = -1.0, max = 4e4 }\n',
     r"optimize.variables.vehicle.rear.stiffness.min: out of range \(got -1.0 N/m, "
     r"allowed > 0 N/m\)"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness_ratio" = { min = "a", max = 2 }\n',
     r"optimize.variables.vehicle.rear.stiffness_ratio.min: must be a number"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness_ratio" = { min = 0.8 }\n',
     r"optimize.variables.vehicle.rear.stiffness_ratio.max: missing \(required\)"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness_ratio" = { min = 0.8, max = 2, '
     'step = 1 }\n', r"optimize.variables.vehicle.rear.stiffness_ratio.step: unknown key"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stifness" = { min = 1, max = 2 }\n',
     r"optimize.variables.vehicle.rear.stifness: not a design variable .*did you mean "
     r"'vehicle.rear.stiffness'"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness_ratio" = 1.2\n',
     r"optimize.variables.vehicle.rear.stiffness_ratio: must be a table"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.stiffness" = { min = 1e4, max = 4e4 }\n'
     '"vehicle.rear.stiffness_ratio" = { min = 0.8, max = 1.6 }\n',
     r"optimize.variables: give at most one of vehicle.rear.stiffness, "
     r"vehicle.rear.stiffness_ratio"),
    (_OBJ + '[optimize.variables]\n"vehicle.rear.wheel.mass" = { min = 30, max = 50 }\n',
     r"optimize.variables: the car at every variable's min: vehicle.rear.wheel: the base "
     r"car has no wheels"),
    ('[optimize]\nobjective = "comfort"\n' + _VARS,
     r"optimize.objective: unknown metric 'comfort' \(allowed: sync_height_error"),
    ('[optimize]\nobjective = "seat_wk_rms"\nobjectives = ["seat_wk_vdv"]\n' + _VARS,
     r"optimize: give at most one of objective, objectives"),
    ('[optimize]\nseed = 1\n' + _VARS, r"optimize: missing one of objective"),
    ('[optimize]\nobjectives = ["seat_wk_rms", "seat_wk_rms"]\n' + _VARS,
     r"optimize.objectives: a metric is named twice"),
    ('[optimize]\nobjectives = ["seat_wk_rms", "pitch_we_rms"]\n'
     'method = "differential_evolution"\n' + _VARS,
     r"optimize.method: \"differential_evolution\" minimises one objective"),
    ('[optimize]\nobjective = "seat_wk_rms"\nmethod = "anneal"\n' + _VARS,
     r"optimize.method: got 'anneal', allowed differential_evolution, nsga2"),
    (_OBJ + 'seed = -2\n' + _VARS, r"optimize.seed: out of range \(got -2, allowed >= 0\)"),
    (_OBJ + 'maxiter = 0\n' + _VARS, r"optimize.maxiter: out of range"),
    (_OBJ + 'maxiter = 1000000000\n' + _VARS,
     r"optimize.maxiter: the search may evaluate about 1e\+10 designs"),
    (_OBJ + 'popsize = 2.5\n' + _VARS, r"optimize.popsize: must be an integer"),
    (_OBJ + 'skip = 6.0\n' + _VARS,
     r"optimize.skip: out of range \(got 6.0 s, allowed < run.duration = 5.0 s\)"),
    (_OBJ + 'seat_position = 9.0\n' + _VARS, r"optimize.seat_position: out of range"),
    (_OBJ + 'stride = 1\n' + _VARS, r"optimize.stride: unknown key"),
    (_OBJ + 'constraints = [{ metric = "travel_max_front" }]\n' + _VARS,
     r"optimize.constraints\[0\]: give max and/or min \(in m\)"),
    (_OBJ + 'constraints = [{ metric = "travel_max", max = 0.1 }]\n' + _VARS,
     r"optimize.constraints\[0\].metric: unknown metric 'travel_max'.*did you mean"),
    (_OBJ + 'constraints = [{ metric = "travel_max_front", max = "a" }]\n' + _VARS,
     r"optimize.constraints\[0\].max: must be a number \(m\)"),
    (_OBJ + 'constraints = [{ metric = "travel_max_front", max = 0.1, lim = 1 }]\n' + _VARS,
     r"optimize.constraints\[0\].lim: unknown key"),
    (_OBJ + 'constraints = [{ metric = "tyre_load_rms_front", max = 1e3 }]\n' + _VARS,
     r"optimize.constraints\[0\].metric: tyre_load_rms_front needs the car with wheels"),
    (_OBJ + 'constraints = ["travel_max_front"]\n' + _VARS,
     r"optimize.constraints\[0\]: must be a table"),
    (_OBJ, r"optimize.variables: missing \(required\)"),
    ("", r"optimize: missing \(required by halfcar optimize\)"),
]


@pytest.mark.parametrize("table, message", BAD, ids=[f"bad{i}" for i in range(len(BAD))])
def test_errors_in_the_optimize_table_exit_2_naming_file_and_key(tmp_path, capsys, table,
                                                                  message):
    scenario = write(tmp_path, CAR + table)
    out = tmp_path / "o.h5"
    assert cli.main(["optimize", str(scenario), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert re.search(re.escape(f"halfcar: {scenario}: ") + message, err), err
    assert not out.exists() and not (tmp_path / "o").exists()
    if table:  # check validates [optimize] as the command does
        assert cli.main(["check", str(scenario)]) == 2
        assert re.search(message, capsys.readouterr().err)


def test_a_flat_ride_objective_on_a_flat_road_is_refused(tmp_path, capsys):
    text = (CAR + OPTIMIZE).replace("height = 0.05", "height = 0.0")
    scenario = write(tmp_path, text)
    assert cli.main(["optimize", str(scenario), "-o", str(tmp_path / "o.h5")]) == 2
    assert f"{scenario}: road.height: the road has no height" in capsys.readouterr().err


def test_without_pymoo_nsga2_is_refused_with_the_install_line(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "pymoo", None)
    scenario = write(tmp_path, CAR + '[optimize]\nobjectives = ["residual_pitch_rms", '
                     '"event_pitch_rms"]\n' + _VARS)
    assert cli.main(["optimize", str(scenario), "-o", str(tmp_path / "o.h5")]) == 2
    err = capsys.readouterr().err
    assert f"{scenario}: optimize.method: \"nsga2\" needs pymoo" in err
    assert "pip install 'halfcar[optimize]'" in err


def test_dotted_and_quoted_variable_keys_read_alike(tmp_path):
    quoted = write(tmp_path, CAR + OPTIMIZE, "a.toml")
    dotted = write(tmp_path, CAR + OPTIMIZE.replace('"vehicle.rear.stiffness_ratio"',
                                                    "vehicle.rear.stiffness_ratio"), "b.toml")
    a, b = (optimize_spec(load_scenario(p)) for p in (quoted, dotted))
    assert a == b and a.variables == {K: (0.8, 1.6)}
    assert a.constraints == ({"metric": "sync_height_error", "max": 0.001},)


def test_shipped_flat_ride_scenario(tmp_path, capsys):
    path = ROOT / "scenarios" / "optimize-flat-ride.toml"
    out = tmp_path / "f.h5"
    assert cli.main(["optimize", str(path), "-o", str(out), "-q"]) == 0
    res, vehicle, _, _ = read_optimum(out)
    k, zeta = res.variables[K], res.variables["vehicle.rear.damper.damping_ratio"]
    # What its description says: k2/k1 = 1.119 with zeta2 = 0.503, 9.3 % below
    # the chart's 1.234 (where the third peaks meet exactly).
    assert k == pytest.approx(1.119, abs=5e-4) and zeta == pytest.approx(0.503, abs=5e-4)
    case = load_scenario(path).cases[0]
    k_chart = hc.chart.stiffness_ratio(tau=vehicle.wheelbase / case.speed,
                                       epsilon=vehicle.epsilon, zeta=0.5, f1=1.0)
    assert case.vehicle.stiffness_ratio == pytest.approx(k_chart, rel=1e-12)
    assert 1 - k / k_chart == pytest.approx(0.093, abs=0.001)
    text = path.read_text()
    assert "k2/k1 = 1.119 with zeta2 = 0.503" in text and "9.3 % below" in text
    assert "k = 1.234" in text


def test_shipped_comfort_scenario_runs_on_a_small_budget(tmp_path, capsys):
    """The shipped file itself takes 25 s to 2 minutes on 2 cores (README);
    here the same table with 10 designs and no polish, to check the ride
    metrics, the constraints and the 4-DOF path end to end."""
    text = (ROOT / "scenarios" / "optimize-comfort.toml").read_text()
    assert "maxiter = 25" in text and "popsize = 5" in text
    small = text.replace("maxiter = 25", "maxiter = 1").replace("popsize = 5", "popsize = 1")
    small = small.replace("[optimize]\n", "[optimize]\npolish = false\n")
    scenario = write(tmp_path, small, "comfort.toml")
    assert cli.main(["check", str(scenario)]) == 0
    capsys.readouterr()
    out = tmp_path / "c.h5"
    assert cli.main(["optimize", str(scenario), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    res = read_optimum(out)[0]
    assert res.evaluations == 10 and res.settings["seat_position"] == 0.9
    assert res.settings["skip"] == 1.0 and res.settings["duration"] == 8.0
    assert res.metrics == ("seat_wk_rms", "travel_max_front", "travel_max_rear",
                           "tyre_load_rms_front", "tyre_load_rms_rear")
    assert np.all(res.status == 0) and np.all(np.isfinite(res.values))
    for metric in res.metrics[1:]:
        assert re.search(rf"{metric}\s+\S+ (m|N)\s+constraint <= ", printed) or \
            "no feasible design" in printed
    # The evaluator on the optimum's design gives the stored metrics.
    if res.index >= 0:
        case = load_scenario(scenario).cases[0]
        ev = hc.evaluate(case.vehicle, case.road, case.speed,
                         {k: [v] for k, v in res.variables.items()}, metrics=res.metrics,
                         duration=8.0, seat_position=0.9, skip=1.0)
        assert ev.values[0].tobytes() == res.values[res.index].tobytes()
        assert math.isfinite(res.objective)
