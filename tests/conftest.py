"""Shared reference cases.

The reference sedan is an ASSUMPTION (docs/model.md §8): the paper's Table 1 did
not survive, so m = 1500 kg, a1 = 1.144 m, a2 = 1.456 m (eps = 0.44),
front corner 1.0 Hz, damping ratio 0.5.
"""

import math
import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import halfcar as hc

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


# ---- numba's cache, filled once, beside the test workers ----
# On an empty cache every xdist worker would compile the same kernels (the
# simulation's and the sweep's, some 40 s each) side by side. Instead the
# controller compiles each command's kernels (halfcar.analysis.first_calls)
# in a process of its own, the two processes side by side, sharing the
# kernels both need (each compiles those it reaches first:
# halfcar.simulation.parallel_compile.join). The workers start at once: a
# worker's kernel already in numba's cache loads as usual, one not there yet
# waits until the fill has written it (or is over) and is then loaded from
# the cache, not compiled a second time. So after a first `halfcar run` (the simulation's
# kernels cached), the tests of runs go on while the sweep's kernel compiles
# on one core, instead of a core idling through it.

#: Environment variable naming the file that exists while the fill runs.
FILLING = "HALFCAR_TEST_CACHE_FILLING"


def _fill_cache(config, missing):
    root = Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(root), os.environ.get("PYTHONPATH", "")]))
    print(f"conftest: compiling the numba kernels of {', '.join(missing)} "
          "(once, side by side, beside the workers) ...", file=sys.stderr, flush=True)
    claims = tempfile.mkdtemp(prefix="halfcar-compile-")
    marker = Path(claims) / "filling"
    marker.touch()
    share = ("from halfcar.simulation.parallel_compile import join; "
             f"join({claims!r}, {tuple(missing)!r}); ")
    procs = [subprocess.Popen([sys.executable, "-c", share
                               + "from halfcar.analysis.first_calls import first_calls; "
                               + f"first_calls({command!r})"], env=env, cwd=root,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for command in missing]

    def wait():
        for command, proc in zip(missing, procs):
            _, err = proc.communicate()
            if proc.returncode > 0:  # not a signal (Ctrl-C, pytest_unconfigure's stop)
                # The tests will meet the failure themselves; say what it was.
                print(f"conftest: first {command} call failed:\n{err}", file=sys.stderr)
        marker.unlink(missing_ok=True)  # the workers' kernels now load from the cache

    waiter = threading.Thread(target=wait, name="halfcar-cache-fill", daemon=True)
    waiter.start()
    config._halfcar_fill = (waiter, procs, claims)
    os.environ[FILLING] = str(marker)  # the workers inherit it


def _compile_after_the_fill(marker):
    """In a worker: make numba's kernels wait for the fill before compiling
    a signature the cache does not hold yet (then it loads), so the run
    tests start once the run's kernels are written, before the sweep's."""
    from halfcar.core import jit
    from halfcar.simulation.jit_cache import has_signature

    original = jit.Kernel.compile

    def compile(self, sig):
        # Until the fill has written this kernel or is over (a kernel it
        # never compiles, or numba's internals moved: the whole fill).
        deadline = time.monotonic() + 900.0
        while os.path.exists(marker) and not has_signature(self, sig) \
                and time.monotonic() < deadline:
            time.sleep(0.25)
        return original(self, sig)

    jit.Kernel.compile = compile


def pytest_configure(config):
    if hasattr(config, "workerinput"):
        marker = os.environ.get(FILLING)
        if marker and os.path.exists(marker):
            _compile_after_the_fill(marker)
        return
    if not getattr(config.option, "numprocesses", None):
        return  # one process: each test compiles only what it needs
    from halfcar.analysis.first_calls import COMMANDS
    from halfcar.simulation.jit_cache import is_cached

    missing = [command for command in COMMANDS if not is_cached(command)]
    if missing:
        _fill_cache(config, missing)


def pytest_unconfigure(config):
    fill = getattr(config, "_halfcar_fill", None)
    if fill is not None:
        waiter, procs, claims = fill
        # Tests that needed the kernels waited for them; a run that never
        # reached them (a few folders, an interruption) does not wait now.
        for proc in procs:
            if proc.poll() is None:
                proc.terminate()
        waiter.join()
        shutil.rmtree(claims, ignore_errors=True)
        os.environ.pop(FILLING, None)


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
