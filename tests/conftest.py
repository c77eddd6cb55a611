"""Shared reference cases.

The reference sedan is an ASSUMPTION (docs/model.md §8): the paper's Table 1 did
not survive, so m = 1500 kg, a1 = 1.144 m, a2 = 1.456 m (eps = 0.44),
front corner 1.0 Hz, damping ratio 0.5.
"""

import math
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

import halfcar as hc

# ---- numba's cache, filled once before the test workers start ----
# On an empty cache every xdist worker would compile the same kernels (the
# simulation's and the sweep's, some 40 s each) side by side. Instead the
# controller compiles each command's kernels (halfcar.analysis.first_calls)
# in a process of its own, the two processes side by side, sharing the
# kernels both need (each compiles those it reaches first:
# halfcar.simulation.parallel_compile.join), and the workers start on a full
# cache.


# ---- two tiers: the quick run by default, the slow tests on request ----
# The long hunts and end-to-end drills (10^4 random designs, mutated
# scenarios, Dask clusters started by the CLI, the real browser, the report
# regenerated) are marked ``slow``. ``python -m pytest`` leaves them out (the
# quick run a developer repeats); ``--slow`` runs them too, ``-m slow`` only
# them. CI (.ci/run) runs both tiers: nothing is left out there.


def pytest_addoption(parser):
    parser.addoption("--slow", action="store_true", default=False,
                     help="also run the tests marked slow (CI runs them: .ci/run)")


def pytest_collection_modifyitems(config, items):
    if config.getoption("--slow") or config.getoption("markexpr"):
        return  # everything, or what the -m expression chose
    quick = [item for item in items if item.get_closest_marker("slow") is None]
    if len(quick) < len(items):
        config.hook.pytest_deselected(
            items=[item for item in items if item.get_closest_marker("slow") is not None])
        items[:] = quick


def pytest_configure(config):
    if hasattr(config, "workerinput"):
        return  # a worker: the controller has filled the cache
    if not getattr(config.option, "numprocesses", None):
        return  # one process: each test compiles only what it needs
    from halfcar.analysis.first_calls import COMMANDS
    from halfcar.simulation.jit_cache import is_cached

    missing = [command for command in COMMANDS if not is_cached(command)]
    if not missing:
        return
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(root), os.environ.get("PYTHONPATH", "")]))
    print(f"conftest: compiling the numba kernels of {', '.join(missing)} "
          "(once, side by side) ...", file=sys.stderr, flush=True)
    with tempfile.TemporaryDirectory(prefix="halfcar-compile-") as claims:
        share = ("from halfcar.simulation.parallel_compile import join; "
                 f"join({claims!r}, {tuple(missing)!r}); ")
        procs = [subprocess.Popen([sys.executable, "-c", share
                                   + "from halfcar.analysis.first_calls import first_calls; "
                                   + f"first_calls({command!r})"], env=env, cwd=root,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                 for command in missing]
        for command, proc in zip(missing, procs):
            _, err = proc.communicate()
            if proc.returncode != 0:
                # The tests will meet the failure themselves; say what it was.
                print(f"conftest: first {command} call failed:\n{err}", file=sys.stderr)

SEDAN_MASS = 1500.0
SEDAN_A1 = 1.144
SEDAN_A2 = 1.456


def corner_car(front_frequency=1.0, rear_frequency=1.2, front_zeta=0.5,
               rear_zeta=0.5, compression_ratio=0.0, dynamic_index=1.0,
               mass=SEDAN_MASS, a1=SEDAN_A1, a2=SEDAN_A2):
    """A car set up by corner frequencies (Hz) and damping ratios."""
    mf, mr = hc.corner_masses(mass, a1, a2)
    front = hc.Suspension.from_ride(front_frequency, front_zeta, mf,
                                    compression_ratio)
    rear = hc.Suspension.from_ride(rear_frequency, rear_zeta, mr,
                                   compression_ratio)
    return hc.Vehicle(mass, a1, a2, front, rear, dynamic_index=dynamic_index)


def coupled_bilinear_car(dynamic_index=1.2):
    """A coupled car (r^2 != a1 a2) with bilinear dampers (1:3 comp:ext)."""
    front = hc.Suspension(30000.0, hc.Damper(2400.0, 800.0))
    rear = hc.Suspension(36000.0, hc.Damper(2100.0, 700.0))
    return hc.Vehicle(SEDAN_MASS, SEDAN_A1, SEDAN_A2, front, rear,
                      dynamic_index=dynamic_index)


def ideal_peaks(zeta, omega):
    """docs/metrics.md §5: first three peak times (s) and heights (per unit step)."""
    s = math.sqrt(1.0 - zeta * zeta)
    wd = omega * s
    v = math.exp(-math.pi * zeta / s)
    times = np.array([math.pi / wd, math.pi / wd + math.pi / omega,
                      2.0 * math.pi / wd + math.pi / omega])
    heights = np.array([1.0 + v, 1.0 - v, 1.0 + v * v])
    return times, heights


@pytest.fixture
def sedan():
    """The reference sedan with ideal dampers, rear at 1.2 Hz (assumption)."""
    return corner_car()
