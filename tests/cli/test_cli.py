"""The halfcar command: exit codes, outputs, atomic results, no clobbering."""

from pathlib import Path

import h5py
import numpy as np
import pytest

import halfcar as hc
from halfcar import cli
from halfcar.io.hdf5 import read_results

from ..io.test_scenario import BASE, write

ROOT = Path(__file__).resolve().parents[2]


def test_run_writes_results_and_figures(tmp_path, capsys):
    scenario = write(tmp_path, BASE + '[[case]]\nname = "a"\n[[case]]\nname = "b"\n'
                     'vehicle.rear.stiffness_ratio = 1.1\n')
    out = tmp_path / "out" / "t.h5"
    assert cli.main(["run", str(scenario), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "sync |dx|/h" in printed and "residual" in printed
    assert out.is_file()
    for name in ("response.png", "dampers.png", "metrics.png"):
        assert (tmp_path / "out" / "t" / name).stat().st_size > 1000
    data = read_results(out)
    assert data.scenario == scenario.read_text()
    assert set(data.cases) == {"a", "b"}
    # The file gives back what the simulator computed.
    direct = hc.simulate(data.cases["a"].vehicle, hc.Step(0.05), 28 / 3.6, 2.0, 1e-3)
    np.testing.assert_array_equal(data.cases["a"].front, direct.front)
    assert data.cases["a"].events == direct.events
    with h5py.File(out) as f:
        for key in ("halfcar_version", "created", "numpy_version", "scipy_version",
                    "numba_version", "h5py_version"):
            assert key in f.attrs
        g = f["cases/a"]
        assert g["front"].attrs["units"] == "m"
        assert g["pitch"].attrs["units"] == "rad"
        assert g.attrs["front_stiffness"] > 0
        assert "metric_residual_pitch_rms" in g.attrs
        assert g["events/time"].shape[0] > 0 and "front" in g["extrema"]


def test_no_clobber_without_force(tmp_path, capsys):
    scenario = write(tmp_path, BASE)
    out = tmp_path / "t.h5"
    out.write_bytes(b"precious")
    assert cli.main(["run", str(scenario), "-o", str(out)]) == 2
    assert "--force" in capsys.readouterr().err
    assert out.read_bytes() == b"precious"
    assert cli.main(["run", str(scenario), "-o", str(out), "--force"]) == 0
    assert read_results(out).cases


def test_failed_run_leaves_nothing(tmp_path, monkeypatch):
    scenario = write(tmp_path, BASE + '[[case]]\nname = "a"\n[[case]]\nname = "b"\n')
    out = tmp_path / "t.h5"
    calls = []
    from halfcar.simulation import simulator as sim

    def flaky(*args, **kwargs):
        calls.append(1)
        if len(calls) == 2:
            raise hc.SimulationError("simulate: forced failure", 1, 0.5)
        return sim.simulate(*args, **kwargs)

    monkeypatch.setattr(sim, "simulate", flaky)
    assert cli.main(["run", str(scenario), "-o", str(out)]) == 1
    assert not out.exists()
    assert list(tmp_path.glob("*.tmp")) == [] and list(tmp_path.glob(".*")) == []


@pytest.mark.parametrize("existing", [None, b"precious old results"],
                         ids=["fresh", "force over an old file"])
def test_interrupted_write_leaves_no_partial_file(tmp_path, monkeypatch, existing):
    """The results file is written aside and published whole: while it is being
    written the target is untouched (absent, or the old file byte for byte),
    the file being written is another one in the same folder (so that the
    rename is atomic), and a failure in the middle of the write (after the
    first case) leaves no file, no temporary, and the old file intact."""
    from halfcar.io import hdf5 as results

    res = hc.simulate(hc.Vehicle(1500, 1.1, 1.5, hc.Suspension(3e4, hc.Damper.ideal(2e3)),
                                 hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0),
                      hc.Step(0.05), 10.0, 1.0, 1e-3)
    target = tmp_path / "x.h5"
    if existing is not None:
        target.write_bytes(existing)

    class Boom(Exception):
        pass

    real_write_case = results._write_case
    written = []

    def write_then_explode(group, *args, **kwargs):
        real_write_case(group, *args, **kwargs)
        group.file.flush()
        path = Path(group.file.filename)
        written.append(path)
        # Mid-write: the target is not the file being written, and is untouched.
        assert path.resolve() != target.resolve()
        assert path.parent.parent.resolve() == tmp_path.resolve()
        assert path.stat().st_size > 0
        if existing is None:
            assert not target.exists()
        else:
            assert target.read_bytes() == existing
        if len(written) == 2:
            raise Boom()

    monkeypatch.setattr(results, "_write_case", write_then_explode)
    metrics = res.metrics()
    with pytest.raises(Boom):
        results.write_results(target, "", "x", [("a", res, metrics), ("b", res, metrics)],
                              force=existing is not None)
    assert len(written) == 2 and not written[0].exists()
    if existing is None:
        assert list(tmp_path.iterdir()) == []
    else:
        assert list(tmp_path.iterdir()) == [target] and target.read_bytes() == existing

    # The same write without the failure publishes the complete file there.
    monkeypatch.setattr(results, "_write_case", real_write_case)
    results.write_results(target, "", "x", [("a", res, metrics), ("b", res, metrics)],
                          force=existing is not None)
    assert list(tmp_path.iterdir()) == [target]
    assert set(read_results(target).cases) == {"a", "b"}


def test_a_failure_opening_the_file_leaves_nothing(tmp_path, monkeypatch):
    """h5py failing as the file is written (a full disk, say) leaves no file
    and no temporary behind."""
    from halfcar.io import hdf5 as results

    res = hc.simulate(hc.Vehicle(1500, 1.1, 1.5, hc.Suspension(3e4, hc.Damper.ideal(2e3)),
                                 hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0),
                      hc.Step(0.05), 10.0, 1.0, 1e-3)
    real_file = h5py.File

    def failing_file(name, mode="r", *args, **kwargs):
        if mode != "r":
            handle = real_file(name, mode, *args, **kwargs)
            handle.close()
            raise OSError(28, "No space left on device")
        return real_file(name, mode, *args, **kwargs)

    monkeypatch.setattr(h5py, "File", failing_file)
    with pytest.raises(OSError, match="No space"):
        results.write_results(tmp_path / "x.h5", "", "x", [("a", res, res.metrics())])
    assert list(tmp_path.iterdir()) == []


def test_bad_scenario_exit_2_no_traceback(tmp_path, capsys):
    scenario = write(tmp_path, BASE.replace("mass = 1500.0", "mass = -1.0"))
    assert cli.main(["run", str(scenario), "-o", str(tmp_path / "t.h5")]) == 2
    err = capsys.readouterr().err
    assert "vehicle.mass" in err and "Traceback" not in err
    assert not (tmp_path / "t.h5").exists()


def test_dt_not_dividing_the_duration_is_exit_2(tmp_path, capsys):
    scenario = write(tmp_path, BASE.replace("dt = 0.001", "dt = 0.3"))
    for command in ("run", "check"):
        assert cli.main([command, str(scenario)]) == 2
        err = capsys.readouterr().err
        assert "run.dt" in err and "does not divide" in err and "run.duration = 2.0 s" in err
    assert not (tmp_path / "results").exists()


def test_undefined_metrics_print_a_dash_and_why(tmp_path, capsys):
    scenario = write(tmp_path, BASE.replace("duration = 2.0", "duration = 1.5"))
    assert cli.main(["run", str(scenario), "-o", str(tmp_path / "t.h5")]) == 0
    out = capsys.readouterr().out
    row = next(line for line in out.splitlines() if line.startswith("base"))
    assert "—" in row and "nan" not in row
    assert "no third peak of the front heave before 1.5 s" in out
    assert "the event window [0.3343, 2.334] s ends after the run (1.5 s)" in out


def test_check_prints_wheels_ride_rates_and_four_modes(capsys):
    assert cli.main(["check", str(ROOT / "scenarios" / "random-road.toml")]) == 0
    out = capsys.readouterr().out
    for words in ("ride rates (spring and tyre in series): front 28445.4 N/m (0.9262 Hz)",
                  "front wheel hop", "rear wheel hop", "zeta",
                  "Olley's indicators (on the ride rates", "front/rear ride frequency ratio 0.923",
                  "node at the front axle"):
        assert words in out, words
    assert "e+15" not in out and "e-15" not in out


def test_check_prints_derived_vehicle(capsys):
    assert cli.main(["check", str(ROOT / "scenarios" / "coupled-dynamic-index.toml")]) == 0
    out = capsys.readouterr().out
    for words in ("corner masses", "dynamic index", "mode", "node", "front/rear frequency ratio",
                  "bounce/pitch frequency ratio", "below 1.3 Hz"):
        assert words in out


def test_plot_redraws(tmp_path, capsys):
    scenario = write(tmp_path, BASE)
    out = tmp_path / "t.h5"
    assert cli.main(["run", str(scenario), "-o", str(out)]) == 0
    assert cli.main(["plot", str(out), "-o", str(tmp_path / "figs")]) == 0
    assert (tmp_path / "figs" / "response.png").is_file()
    assert cli.main(["plot", str(tmp_path / "missing.h5")]) == 2


def test_help_and_usage_errors(capsys):
    # In this process (argparse exits); `python -m halfcar` itself: test_version.py.
    for args in (["--help"], ["run", "--help"], ["check", "--help"], ["plot", "--help"]):
        with pytest.raises(SystemExit) as done:
            cli.main(args)
        assert done.value.code == 0 and "usage" in capsys.readouterr().out
    with pytest.raises(SystemExit) as done:
        cli.main(["fly"])
    assert done.value.code == 2 and "invalid choice: 'fly'" in capsys.readouterr().err


def test_sweep_chart_and_drive_commands(tmp_path, capsys):
    text = BASE + """
[sweep]
speed_kmh = { start = 20.0, stop = 60.0, num = 3 }
stiffness_ratio = { start = 0.8, stop = 2.0, num = 7 }
[drive]
design_speed_kmh = 40.0
bumps = [{ height = 0.05, length = 0.5, speed_kmh = 30.0 }]
""".replace("duration = 2.0", "duration = 6.0")
    scenario = write(tmp_path, text)
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "s.h5")]) == 0
    assert "k chart" in capsys.readouterr().out
    with h5py.File(tmp_path / "s.h5") as f:
        assert f["metrics/residual_pitch_rms"].shape == (1, 7, 3)
        assert f.attrs["kind"] == "sweep" and "scenario" in f.attrs
        assert f["check/chart/sync_height_error"].shape == (1, 3)
    assert (tmp_path / "s" / "heatmap.png").is_file()
    # plot redraws a sweep file too
    assert cli.main(["plot", str(tmp_path / "s.h5"), "-o", str(tmp_path / "s2")]) == 0
    assert (tmp_path / "s2" / "heatmap.png").is_file()
    assert cli.main(["drive", str(scenario), "-o", str(tmp_path / "d.h5")]) == 0
    assert (tmp_path / "d" / "drive.png").is_file()
    assert cli.main(["chart", str(ROOT / "scenarios" / "paper-charts.toml"),
                     "-o", str(tmp_path / "c")]) == 0
    assert len(list((tmp_path / "c").glob("*.png"))) == 6


@pytest.mark.parametrize("extra, words", [
    ("", ["sweep", "missing"]),
    ("[sweep]\nspeed_kmh = { start = 20.0, stop = 10.0, num = 3 }\n"
     "stiffness_ratio = { start = 0.8, stop = 2.0, num = 7 }\n", ["sweep.speed_kmh.stop"]),
    ("[sweep]\nspeed_kmh = { start = 20.0, stop = 60.0, num = 3 }\n", ["sweep.stiffness_ratio", "missing"]),
    ("[sweep]\nspeed_kmh = { start = 20.0, stop = 60.0, num = 3 }\n"
     "stiffness_ratio = { start = 0.8, stop = 2.0, num = 7 }\nthird = { name = \"mass\", values = [1.0] }\n",
     ["sweep.third.name", "dynamic_index"]),
    ("[sweep]\nspeed_kmh = { start = 20.0, stop = 60.0, nums = 3 }\n", ["sweep.speed_kmh.nums", "did you mean 'num'"]),
])
def test_bad_sweep_tables(tmp_path, capsys, extra, words):
    scenario = write(tmp_path, BASE + extra)
    assert cli.main(["sweep", str(scenario), "-o", str(tmp_path / "s.h5")]) == 2
    err = capsys.readouterr().err
    for word in words:
        assert word in err, err
    assert not (tmp_path / "s.h5").exists()


def test_chart_only_scenario_is_not_runnable(tmp_path, capsys):
    assert cli.main(["run", str(ROOT / "scenarios" / "paper-charts.toml"),
                     "-o", str(tmp_path / "x.h5")]) == 2
    assert "halfcar chart" in capsys.readouterr().err
    assert not (tmp_path / "x.h5").exists()


# ---- exit codes: 2 for what was given, 1 only for a bug ----

def _bad_inputs(tmp_path):
    """(label, argv) of bad input of every kind the command can be given."""
    good = write(tmp_path, BASE)
    bad_value = write(tmp_path, BASE.replace("mass = 1500.0", "mass = -1.0"), "bad.toml")
    typo = write(tmp_path, BASE.replace("mass = 1500.0", "mas = 1500.0"), "typo.toml")
    not_toml = tmp_path / "broken.toml"
    not_toml.write_text("[vehicle\nmass = ")
    latin = tmp_path / "latin.toml"
    latin.write_bytes(BASE.replace('name = "t"', 'name = "caf\u00e9"').encode("latin-1"))
    taken = tmp_path / "taken.h5"
    taken.write_bytes(b"old")
    return [
        ("a bad value", ["run", str(bad_value), "-o", str(tmp_path / "o1.h5")]),
        ("an unknown key", ["run", str(typo), "-o", str(tmp_path / "o2.h5")]),
        ("not TOML", ["check", str(not_toml)]),
        ("not UTF-8", ["check", str(latin)]),
        ("a missing scenario", ["run", str(tmp_path / "missing.toml")]),
        ("a missing results file", ["plot", str(tmp_path / "missing.h5")]),
        ("a results name without .h5", ["run", str(good), "-o", str(tmp_path / "noext")]),
        ("an existing result set", ["run", str(good), "-o", str(taken)]),
        ("an unknown option", ["run", str(good), "--fast"]),
        ("an unknown command", ["fly"]),
        ("a bad option value", ["run", str(good), "--max-gb", "lots"]),
    ]


def test_bad_input_is_exit_2_never_1(tmp_path, capsys):
    """Every kind of bad input exits 2 with a message and no traceback, never
    1 (1 is for bugs in halfcar: the 'internal error ... report it' path)."""
    for label, argv in _bad_inputs(tmp_path):
        try:
            code = cli.main(argv)
        except SystemExit as done:  # argparse's own usage errors
            code = done.code
        err = capsys.readouterr().err
        assert code == 2, (label, code, err)
        assert err.strip(), label
        assert "internal error" not in err and "report it" not in err, (label, err)
        assert "Traceback" not in err, label
    assert (tmp_path / "taken.h5").read_bytes() == b"old"
    assert not any(p.suffix == ".h5" and p.name != "taken.h5" for p in tmp_path.iterdir())


def test_a_bug_is_exit_1_never_2(tmp_path, capsys, monkeypatch):
    """The complement: an exception halfcar did not expect, in any command,
    exits 1 with the hint to report it (one 'internal error' line naming the
    exception, one line with the hint), not 2."""
    import importlib

    main_module = importlib.import_module("halfcar.cli.main")  # not the function cli.main

    def broken(args):
        raise ZeroDivisionError("planted bug")

    scenario = write(tmp_path, BASE)
    for command in ("run", "check"):
        monkeypatch.setattr(main_module, f"cmd_{command}", broken)
        assert cli.main([command, str(scenario)]) == 1
        err = capsys.readouterr().err
        lines = err.strip().splitlines()
        assert lines[0] == "halfcar: internal error: ZeroDivisionError: planted bug"
        assert len(lines) == 2 and "bug in halfcar" in lines[1] and "report it" in lines[1]
