"""The progress line: on a terminal only, cleared when done, silenced by -q,
and absent from a command whose stderr is a pipe."""

import io
import subprocess
import sys
from pathlib import Path

from halfcar.cli.progress import Progress

ROOT = Path(__file__).resolve().parents[2]


class Terminal(io.StringIO):
    def isatty(self):
        return True


def test_a_terminal_gets_one_line_rewritten_then_cleared():
    out = Terminal()
    with Progress(stream=out) as progress:
        for i in range(4):
            progress(i, 4, "sweep")
        written = out.getvalue()
    assert written.count("\r") == 4 and "\n" not in written
    assert "sweep [" in written and "3/4" in written
    cleared = out.getvalue()[len(written):]
    assert cleared.strip() == "" and cleared.endswith("\r")


def test_quiet_or_not_a_terminal_writes_nothing():
    for progress, out in ((Progress(quiet=True, stream=Terminal()), None),
                          (Progress(stream=io.StringIO()), None)):
        progress(1, 2, "x")
        progress.close()
        assert progress.stream.getvalue() == ""


def test_a_piped_command_shows_no_progress(tmp_path):
    out = subprocess.run([sys.executable, "-m", "halfcar", "run", "scenarios/sedan-step.toml",
                          "-o", str(tmp_path / "s.h5")], capture_output=True, text=True,
                         cwd=ROOT)
    assert out.returncode == 0, out.stderr
    assert "\r" not in out.stderr and "[#" not in out.stderr


def test_quiet_is_accepted_by_the_writing_commands(tmp_path):
    out = subprocess.run([sys.executable, "-m", "halfcar", "run", "-q",
                          "scenarios/sedan-step.toml", "-o", str(tmp_path / "s.h5")],
                         capture_output=True, text=True, cwd=ROOT)
    assert out.returncode == 0, out.stderr


def test_a_sweep_reports_to_a_callable():
    import numpy as np

    import halfcar as hc

    seen = []
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension.from_ride(1.0, 0.5, mf, 0.0),
                     hc.Suspension.from_ride(1.2, 0.5, mr, 0.0), dynamic_index=1.0)
    hc.sweep(car, hc.Step(0.05), np.array([10.0, 20.0]), np.array([1.0, 1.2, 1.4]),
             duration=4.0, progress=lambda done, total, what: seen.append((done, total, what)))
    assert seen and seen[-1] == (6, 6, "sweep")
    assert all(b[0] >= a[0] for a, b in zip(seen, seen[1:]))
