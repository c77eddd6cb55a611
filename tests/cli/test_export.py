"""``halfcar export RESULTS.h5 --csv DIR``: the files, their headers and
values (exactly those of the results file), the set published whole, and
the exit codes."""

import csv
import math
import sys

import h5py
import numpy as np
import pytest

import halfcar as hc
from halfcar import cli
from halfcar.analysis.chart_check import check_chart
from halfcar.analysis.sweep import sweep
from halfcar.io.hdf5 import read_results, read_sweep, write_sweep
from halfcar.io.publish import TEMP_PREFIX

from ..io.test_scenario import BASE, write

#: The columns of a 2-DOF case, in order.
HEADER_2DOF = [
    "t (s)", "front (m)", "rear (m)", "bounce (m)", "pitch (rad)", "road_front (m)",
    "road_rear (m)", "front_velocity (m/s)", "rear_velocity (m/s)", "road_front_rate (m/s)",
    "road_rear_rate (m/s)", "front_acceleration (m/s^2)", "rear_acceleration (m/s^2)",
    "bounce_acceleration (m/s^2)", "pitch_acceleration (rad/s^2)",
    "damper_velocity_front (m/s)", "damper_velocity_rear (m/s)",
    "damper_force_front (N)", "damper_force_rear (N)",
    "damper_branch_front (index: 0 compression; 1 extension)",
    "damper_branch_rear (index: 0 compression; 1 extension)",
    "suspension_deflection_front (m)", "suspension_deflection_rear (m)",
    "spring_force_front (N)", "spring_force_rear (N)",
]
#: Scenario order differs from alphabetical on purpose.
CASES = ["zeta", "alpha"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def column(rows, i, kind=float):
    return np.array([kind(r[i]) for r in rows])


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """A runs file of two cases from ``halfcar run``."""
    tmp = tmp_path_factory.mktemp("export")
    scenario = write(tmp, BASE.replace("duration = 2.0", "duration = 1.0")
                     + '[[case]]\nname = "zeta"\n[[case]]\nname = "alpha"\n'
                     'vehicle.rear.stiffness_ratio = 1.1\n')
    out = tmp / "t.h5"
    assert cli.main(["run", str(scenario), "-o", str(out)]) == 0
    return out


def test_export_writes_three_files_per_case(results, tmp_path, capsys):
    capsys.readouterr()
    folder = tmp_path / "csv"
    assert cli.main(["export", str(results), "--csv", str(folder)]) == 0
    names = [f"{c}{s}.csv" for c in CASES for s in ("", "-events", "-extrema")]
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)
    printed = capsys.readouterr().out.splitlines()
    assert printed == [f"wrote {folder / n}" for n in names]  # in the scenario's order
    assert [p.name for p in tmp_path.iterdir()] == ["csv"]  # no temporaries left


def test_case_csv_holds_the_files_datasets_exactly(results, tmp_path):
    folder = tmp_path / "csv"
    assert cli.main(["export", str(results), "--csv", str(folder)]) == 0
    data = read_results(results)
    with h5py.File(results, "r") as f:
        for name in CASES:
            g = f["cases"][name]
            res = data.cases[name]
            header, rows = read_csv(folder / f"{name}.csv")
            assert header == HEADER_2DOF
            assert len(rows) == g["t"].shape[0]
            assert np.array_equal(column(rows, 0), g["t"][()])
            for i, key in enumerate(h.split(" ")[0] for h in header[1:15]):
                assert np.array_equal(column(rows, i + 1), g[key][()]), key
            for i, h in enumerate(header[15:], start=15):
                key, axle = h.split(" ")[0].rsplit("_", 1)
                stored = g[key][()] if key in g else getattr(res, key)
                kind = int if key == "damper_branch" else float
                assert np.array_equal(column(rows, i, kind), stored[:, ("front", "rear")
                                                                    .index(axle)]), h
            header, rows = read_csv(folder / f"{name}-events.csv")
            assert header == ["time (s)", "axle", "branch", "element"]
            assert len(rows) == g["events/time"].shape[0] > 0
            assert np.array_equal(column(rows, 0), g["events/time"][()])
            assert [r[1] for r in rows] == [("front", "rear")[i] for i in g["events/axle"][()]]
            assert [r[2] for r in rows] == [b.decode() for b in g["events/branch"][()]]
            assert [r[3] for r in rows] == [b.decode() for b in g["events/element"][()]]
            header, rows = read_csv(folder / f"{name}-extrema.csv")
            assert header == ["axle", "time (s)", "value (m)", "kind (+1 max; -1 min)"]
            n_front = g["extrema/front/time"].shape[0]
            assert [r[0] for r in rows] == ["front"] * n_front + ["rear"] * (len(rows) - n_front)
            for axle, part in ((axle, rows[:n_front] if axle == "front" else rows[n_front:])
                               for axle in ("front", "rear")):
                assert len(part) == g[f"extrema/{axle}/time"].shape[0] > 0
                assert np.array_equal(column(part, 1), g[f"extrema/{axle}/time"][()])
                assert np.array_equal(column(part, 2), g[f"extrema/{axle}/value"][()])
                assert np.array_equal(column(part, 3, int), g[f"extrema/{axle}/kind"][()])


def test_export_of_a_4dof_run_has_wheel_and_contact_columns(tmp_path):
    from ..io.test_hdf5_round_trip import POTHOLE, four_dof_car

    car, _ = four_dof_car()
    res = hc.simulate(car, hc.Profile(*POTHOLE), 30 / 3.6, 1.0, 1e-3)
    path = res.to_hdf5(tmp_path / "p.h5", name="pothole")
    assert cli.main(["export", str(path), "--csv", str(tmp_path / "csv")]) == 0
    header, rows = read_csv(tmp_path / "csv" / "pothole.csv")
    for h in ("wheel_front (m)", "wheel_velocity_rear (m/s)", "tyre_force_front (N)",
              "contact_front (1 contact; 0 airborne)", "bump_stop_force_rear (N)",
              "damper_branch_front (index: 0 compression 2; 1 compression 1; "
              "2 extension 1; 3 extension 2)"):
        assert h in header, h
    contact = column(rows, header.index("contact_front (1 contact; 0 airborne)"), int)
    assert np.array_equal(contact.astype(bool), res.contact[:, 0]) and not contact.all()
    assert np.array_equal(column(rows, header.index("tyre_force_front (N)")),
                          res.tyre_force[:, 0])
    _, events = read_csv(tmp_path / "csv" / "pothole-events.csv")
    assert {r[3] for r in events} == {"damper", "tyre", "bump stop"}


def test_export_needs_no_pandas(results, tmp_path, monkeypatch):
    for module in ("pandas", "xarray"):
        monkeypatch.setitem(sys.modules, module, None)
    assert cli.main(["export", str(results), "--csv", str(tmp_path / "csv")]) == 0
    assert (tmp_path / "csv" / "zeta.csv").is_file()


def test_existing_folder_needs_force(results, tmp_path, capsys):
    folder = tmp_path / "csv"
    folder.mkdir()
    (folder / "precious.txt").write_text("keep")
    assert cli.main(["export", str(results), "--csv", str(folder)]) == 2
    assert "--force" in capsys.readouterr().err
    assert [p.name for p in folder.iterdir()] == ["precious.txt"]
    assert cli.main(["export", str(results), "--csv", str(folder), "--force"]) == 0
    # Replaced whole: the old file is gone, nothing is left aside.
    assert not (folder / "precious.txt").exists() and (folder / "alpha.csv").is_file()
    assert not any(p.name.startswith(TEMP_PREFIX) for p in tmp_path.iterdir())


@pytest.mark.parametrize("make, words", [
    (lambda p: None, "no such results file"),
    (lambda p: p.write_text("not hdf5"), "cannot read results"),
    (lambda p: h5py.File(p, "w").close(), "cannot read results"),
], ids=["missing", "not HDF5", "not a halfcar file"])
def test_bad_results_file_exits_2(tmp_path, capsys, make, words):
    path = tmp_path / "r.h5"
    make(path)
    assert cli.main(["export", str(path), "--csv", str(tmp_path / "csv")]) == 2
    err = capsys.readouterr().err
    assert words in err and str(path) in err and "internal error" not in err
    assert not (tmp_path / "csv").exists()


def test_csv_target_that_is_a_file_exits_2(results, tmp_path, capsys):
    target = tmp_path / "csv"
    target.write_text("a file")
    assert cli.main(["export", str(results), "--csv", str(target), "--force"]) == 2
    assert "not a folder" in capsys.readouterr().err
    assert target.read_text() == "a file"


def test_csv_option_is_required(results, capsys):
    with pytest.raises(SystemExit) as exit_:
        cli.main(["export", str(results)])
    assert exit_.value.code == 2 and "--csv" in capsys.readouterr().err


def test_clashing_case_files_are_refused(tmp_path, capsys):
    """Cases ``a`` and ``a-events`` would both write ``a-events.csv``."""
    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(30000.0, hc.Damper.ideal(2200.0)),
                     hc.Suspension(36000.0, hc.Damper.ideal(2000.0)), dynamic_index=1.0)
    res = hc.simulate(car, hc.Step(0.05), 8.0, 0.5, 1e-2)
    from halfcar.io.hdf5 import write_results

    path = write_results(tmp_path / "c.h5", "", "c", [("a", res, None), ("a-events", res, None)])
    assert cli.main(["export", str(path), "--csv", str(tmp_path / "csv")]) == 2
    assert "a-events.csv" in capsys.readouterr().err
    assert not (tmp_path / "csv").exists()


# ---- sweep files ----

@pytest.fixture(scope="module", params=["dynamic_index", None])
def sweep_file(request, tmp_path_factory):
    mass, a1, a2 = 1500.0, 1.144, 1.456
    mf, mr = mass * a2 / (a1 + a2), mass * a1 / (a1 + a2)
    k1, k2 = mf * (2 * math.pi) ** 2, mr * (2 * math.pi * 1.2) ** 2
    car = hc.Vehicle(mass, a1, a2, hc.Suspension(k1, hc.Damper.ideal(math.sqrt(k1 * mf))),
                     hc.Suspension(k2, hc.Damper.ideal(math.sqrt(k2 * mr))), dynamic_index=1.0)
    third = ("dynamic_index", [0.9, 1.1]) if request.param else None
    result = sweep(car, hc.Step(0.05), np.array([20.0, 45.0]) / 3.6, np.array([0.9, 1.2, 1.6]),
                   third=third, duration=6.0)
    path = tmp_path_factory.mktemp("sweep") / "s.h5"
    write_sweep(path, "", "sweep", result, check_chart(result))
    return path


def test_sweep_export_is_long_form(sweep_file, tmp_path, capsys):
    folder = tmp_path / "csv"
    assert cli.main(["export", str(sweep_file), "--csv", str(folder)]) == 0
    result, _ = read_sweep(sweep_file)
    names = [f"{m}.csv" for m in result.metrics] + ["status.csv", "flags.csv"]
    assert sorted(p.name for p in folder.iterdir()) == sorted(names)
    assert capsys.readouterr().out.splitlines() == [f"wrote {folder / n}" for n in names]
    units = {"sync_height_error": "-", "sync_time_error": "s", "residual_pitch_rms": "-",
             "event_pitch_rms": "-", "event_pitch_peak": "-", "third_peak_time": "s",
             "status": "0 ran", "flags": "bit mask"}
    keys = ["speed (m/s)", "stiffness_ratio (-)"]
    if result.third_name:
        keys.append("dynamic_index (-)")
    n3, k, s = result.status.shape
    with h5py.File(sweep_file, "r") as f:
        for name in list(result.metrics) + ["status", "flags"]:
            header, rows = read_csv(folder / f"{name}.csv")
            assert header == keys + [f"{name} ({units[name]})"]
            assert len(rows) == n3 * k * s
            grid = f[f"metrics/{name}"][()] if name in result.metrics else f[name][()]
            kind = float if name in result.metrics else int
            values = column(rows, len(keys), kind)
            assert np.array_equal(values, grid.ravel(), equal_nan=kind is float), name
            # Row order: the third axis slowest, speed fastest.
            assert np.array_equal(column(rows, 0), np.tile(f["axes/speed"][()], n3 * k))
            assert np.array_equal(column(rows, 1),
                                  np.tile(np.repeat(f["axes/stiffness_ratio"][()], s), n3))
            if result.third_name:
                assert np.array_equal(column(rows, 2), np.repeat(f["axes/third"][()], k * s))
