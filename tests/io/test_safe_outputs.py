"""Safe on disk and at the command line (real processes where it matters).

Races, signals and kills run ``halfcar`` in subprocesses; the rest calls
``cli.main`` in process. Each test states what must (not) be on disk after.
"""

import os
import signal
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from halfcar import cli
from halfcar.io.publish import TEMP_PREFIX
from halfcar.io.hdf5 import read_results

from .test_scenario import BASE

ROOT = Path(__file__).resolve().parents[2]


def scenario(tmp_path, text=BASE, name="s.toml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def temporaries(folder):
    return list(Path(folder).rglob(TEMP_PREFIX + "*"))


def halfcar(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "halfcar", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            cwd=kw.pop("cwd", None), **kw)


# ---- the set: named so file and folder cannot collide; no clobbering ----

def test_results_need_a_h5_name_and_the_folder_is_its_own(tmp_path, capsys):
    s = scenario(tmp_path)
    assert cli.main(["run", str(s), "-o", str(tmp_path / "noext")]) == 2
    assert "must end in .h5" in capsys.readouterr().err
    (tmp_path / "isdir.h5").mkdir()
    assert cli.main(["run", str(s), "-o", str(tmp_path / "isdir.h5"), "--force"]) == 2
    assert "is not a file" in capsys.readouterr().err
    assert not temporaries(tmp_path)


def test_existing_figures_are_not_clobbered_without_force(tmp_path, capsys):
    s = scenario(tmp_path)
    (tmp_path / "report").mkdir()
    (tmp_path / "report" / "response.png").write_bytes(b"mine")
    assert cli.main(["run", str(s), "-o", str(tmp_path / "report.h5")]) == 2
    assert "report: exists" in capsys.readouterr().err
    assert (tmp_path / "report" / "response.png").read_bytes() == b"mine"
    assert not (tmp_path / "report.h5").exists()


def test_force_replaces_the_whole_set_and_no_stale_figure_survives(tmp_path, capsys):
    wheels = BASE.replace("[vehicle.rear]",
                          "wheel = { mass = 40.0, tyre_stiffness = 2e5 }\n[vehicle.rear]").replace(
        "stiffness_ratio = 1.234\n", "stiffness_ratio = 1.234\nwheel = { mass = 45.0, "
        "tyre_stiffness = 2e5 }\n")
    out = tmp_path / "r.h5"
    assert cli.main(["run", str(scenario(tmp_path, wheels, "w.toml")), "-o", str(out)]) == 0
    assert (tmp_path / "r" / "wheels.png").exists()
    assert cli.main(["run", str(scenario(tmp_path)), "-o", str(out), "--force"]) == 0
    assert not (tmp_path / "r" / "wheels.png").exists()  # the 2-DOF set has none
    assert sorted(p.name for p in (tmp_path / "r").iterdir()) == [
        "dampers.png", "metrics.png", "response.png"]
    assert read_results(out).cases["base"].wheel is None
    assert not temporaries(tmp_path)


def test_files_and_folders_get_the_umask_permissions(tmp_path):
    old = os.umask(0o022)
    try:
        assert cli.main(["run", str(scenario(tmp_path)), "-o", str(tmp_path / "r.h5")]) == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE((tmp_path / "r.h5").stat().st_mode) == 0o644
    assert stat.S_IMODE((tmp_path / "r").stat().st_mode) == 0o755
    assert stat.S_IMODE((tmp_path / "r" / "response.png").stat().st_mode) == 0o644


def test_an_unwritable_place_is_refused_before_running(tmp_path, capsys, monkeypatch):
    (tmp_path / "afile").write_text("x")
    from halfcar.simulation import simulator as simulation

    def never(*a, **k):
        raise AssertionError("simulated although the output cannot be written")

    monkeypatch.setattr(simulation, "simulate", never)
    assert cli.main(["run", str(scenario(tmp_path)), "-o",
                     str(tmp_path / "afile" / "sub" / "r.h5")]) == 2
    err = capsys.readouterr().err
    assert "afile" in err and "cannot create the output folder" in err


# ---- no race ----

def test_two_runs_for_one_path_one_wins_nothing_lost(tmp_path):
    s = scenario(tmp_path)
    out = tmp_path / "same.h5"
    procs = [halfcar("run", s, "-o", out) for _ in range(2)]
    results = [p.communicate(timeout=600) + (p.returncode,) for p in procs]
    codes = sorted(r[2] for r in results)
    assert codes == [0, 2], results
    loser = next(r for r in results if r[2] == 2)
    assert "exists" in loser[1] and "Traceback" not in loser[1]
    # The winner's set is whole and readable.
    assert read_results(out).cases["base"].t.size == 2001
    assert sorted(p.name for p in (tmp_path / "same").iterdir()) == [
        "dampers.png", "metrics.png", "response.png"]
    assert not temporaries(tmp_path)


# ---- termination ----

LONG = BASE.replace("duration = 2.0", "duration = 4000.0")
# `halfcar run`, saying (a marker file) when it starts simulating: the signal
# then falls in the long run, not in the start-up, without a guessed sleep.
IN_THE_RUN = """
import sys
from pathlib import Path
from halfcar import cli
from halfcar.simulation import simulator
marker = Path(sys.argv[1])
original = simulator.simulate
def marked(*args, **kw):
    marker.write_text("simulating")
    return original(*args, **kw)
simulator.simulate = marked
sys.exit(cli.main(sys.argv[2:]))
"""


@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_a_long_run_cleans_up(tmp_path, signum, code):
    s = scenario(tmp_path, LONG)
    marker = tmp_path / "marker"
    proc = subprocess.Popen([sys.executable, "-c", IN_THE_RUN, str(marker), "run", str(s),
                             "-o", str(tmp_path / "long.h5")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not marker.exists() and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.02)
    assert marker.exists() and proc.poll() is None
    time.sleep(0.3)  # into the kernel
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code, err
    lines = [line for line in err.splitlines() if "compiling the numba kernels" not in line]
    assert len(lines) == 1 and "stopped by" in lines[0] and "Traceback" not in err
    assert not (tmp_path / "long.h5").exists() and not (tmp_path / "long").exists()
    assert not temporaries(tmp_path)


WRITER = """
import sys, time
from pathlib import Path
from halfcar import cli
from halfcar.io import hdf5 as results
marker = Path(sys.argv[1])
original = results._write_case
def slow_case(*args):
    original(*args)
    marker.write_text("writing")
    time.sleep(60)
results._write_case = slow_case
sys.exit(cli.main(sys.argv[2:]))
"""


@pytest.mark.parametrize("signum, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_a_signal_during_the_write_cleans_up(tmp_path, signum, code):
    marker = tmp_path / "marker"
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(marker), "run",
                             str(scenario(tmp_path)), "-o", str(tmp_path / "r.h5")],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 300
    while not marker.exists() and time.monotonic() < deadline:
        time.sleep(0.05)
    assert marker.exists()
    assert temporaries(tmp_path)  # the set is being written aside
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == code and "Traceback" not in err
    assert not (tmp_path / "r.h5").exists() and not (tmp_path / "r").exists()
    assert not temporaries(tmp_path)


def test_leftovers_of_a_killed_run_are_cleaned_by_the_next(tmp_path):
    proc = halfcar("run", scenario(tmp_path, LONG), "-o", tmp_path / "long.h5")
    deadline = time.monotonic() + 120
    while not temporaries(tmp_path) and time.monotonic() < deadline:
        time.sleep(0.05)
    proc.kill()
    proc.communicate()
    left = temporaries(tmp_path)
    assert left and str(proc.pid) in left[0].name  # recognisable: it carries the pid
    assert cli.main(["run", str(scenario(tmp_path)), "-o", str(tmp_path / "next.h5")]) == 0
    assert not temporaries(tmp_path)


# ---- exit codes for the rest ----

def test_closed_pipe_exits_quietly(tmp_path):
    s = scenario(tmp_path)
    proc = subprocess.run(f"'{sys.executable}' -m halfcar check '{s}' | head -1", shell=True,
                          capture_output=True, text=True)
    assert "valid" in proc.stdout and proc.stderr == "", proc.stderr


def test_a_bug_is_exit_1_with_a_hint_to_report_it(tmp_path, capsys, monkeypatch):
    from halfcar.simulation import simulator as simulation

    def broken(*a, **k):
        raise TypeError("planted bug")

    monkeypatch.setattr(simulation, "simulate", broken)
    assert cli.main(["run", str(scenario(tmp_path)), "-o", str(tmp_path / "r.h5")]) == 1
    err = capsys.readouterr().err
    assert "internal error: TypeError: planted bug" in err and "report it" in err
    assert not (tmp_path / "r.h5").exists() and not temporaries(tmp_path)


def test_input_errors_are_never_exit_1(tmp_path, capsys):
    # (The table of bad scenarios is tests/cli/test_bad_scenarios.py.)
    assert cli.main(["run", str(tmp_path / "missing.toml")]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert cli.main(["plot", str(tmp_path / "missing.h5")]) == 2


@pytest.mark.parametrize("encode", [lambda t: t.encode("utf-8-sig"), lambda t: t.encode()])
def test_utf8_with_or_without_a_bom(tmp_path, capsys, encode):
    path = tmp_path / "s.toml"
    path.write_bytes(encode(BASE))
    assert cli.main(["check", str(path)]) == 0


@pytest.mark.parametrize("data, words", [
    (BASE.encode("utf-16"), "UTF-16"),
    (BASE.encode("utf-32"), "UTF-32"),
    (b"\x00\x01\x02binary", "not a text file"),
    (BASE.replace("name", "nämé").encode("latin-1"), "not UTF-8"),
])
def test_other_encodings_get_a_clear_message(tmp_path, capsys, data, words):
    path = tmp_path / "s.toml"
    path.write_bytes(data)
    assert cli.main(["check", str(path)]) == 2
    assert words in capsys.readouterr().err


def test_a_csv_with_a_bom_keeps_its_first_row(tmp_path):
    from halfcar.io.scenario import load_scenario

    (tmp_path / "r.csv").write_bytes("0.0,0.0\n1.0,0.02\n2.0,0.02\n".encode("utf-8-sig"))
    text = BASE.replace('type = "step"\nheight = 0.05', 'type = "profile"\nfile = "r.csv"')
    road = load_scenario(scenario(tmp_path, text)).cases[0].road
    assert list(road.distance) == [0.0, 1.0, 2.0]


def test_messages_print_numbers_plainly():
    import numpy as np

    import halfcar as hc

    for call in (lambda: hc.Suspension(np.float64(-1.0), hc.Damper.linear(1.0)),
                 lambda: hc.Profile(np.array([0.0, 1.0, 0.5]), np.zeros(3))):
        with pytest.raises(ValueError) as err:
            call()
        assert "np.float64" not in str(err.value) and ("-1.0" in str(err.value)
                                                         or "0.5" in str(err.value))
