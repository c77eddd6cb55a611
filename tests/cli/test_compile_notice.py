"""The one-line notice before numba compiles: shown exactly when the cache is
empty (oracle: an empty NUMBA_CACHE_DIR in a fresh process against the
suite's own warm cache)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import halfcar as hc
from halfcar.simulation.jit_cache import has_signature, is_cached

ROOT = Path(__file__).resolve().parents[2]
PROBE = "from halfcar.simulation.jit_cache import is_cached; print(is_cached('{}'))"


def test_a_warm_cache_is_seen():
    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper.ideal(2e3)),
                     hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0)
    hc.simulate(car, hc.Step(0.05), 10.0, 1.0, 1e-2)  # compiled (or loaded) now
    assert is_cached("simulate")


def test_a_kernel_signature_on_disk_is_seen():
    from numba.core import types

    from halfcar.core.integrator import integrate

    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper.ideal(2e3)),
                     hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0)
    hc.simulate(car, hc.Step(0.05), 10.0, 1.0, 1e-2)  # compiled (or loaded) now
    (sig,) = integrate.signatures
    assert has_signature(integrate, sig)
    assert not has_signature(integrate, (types.float64,) * len(sig))  # never compiled
    assert not has_signature(object(), sig)  # not a kernel: no, not an error


def test_an_empty_cache_is_seen(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    for command in ("simulate", "sweep"):
        out = subprocess.run([sys.executable, "-c", PROBE.format(command)], env=env,
                             capture_output=True, text=True, check=True, cwd=ROOT)
        assert out.stdout.strip() == "False", out.stderr


@pytest.mark.parametrize("command", ["simulate", "sweep", "closed-form sweep"])
def test_the_notice_checks_the_kernels_a_command_uses(command):
    # The notice names what a command will compile: each kernel it checks
    # must be one the command calls from Python (then numba caches it), or
    # the notice would repeat forever after a first run. Oracle: a fresh
    # process on the suite's warm cache, after one call of the command,
    # lists the kernels with a signature (loaded or compiled there); the
    # checked kernels must be among them. (Filling an empty cache is
    # numba's own caching, timed by benchmarks/cold_start.py.)
    call = {"simulate": "hc.simulate(car, hc.Step(0.05), 10.0, 1.0, 1e-2).front_acceleration",
            "sweep": ("sweep(car, hc.Step(0.05), np.array([8.0]), np.array([1.0]), "
                      "duration=2.0, progress=False, method='integrator')"),
            "closed-form sweep": ("sweep(car, hc.Step(0.05), np.array([8.0]), np.array([1.0]), "
                                  "duration=2.0, progress=False)")}[command]
    code = ("import numpy as np, halfcar as hc; "
            "from halfcar.analysis.sweep import sweep; "
            "from halfcar.simulation.jit_cache import _kernels; "
            "car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper.ideal(2e3)), "
            "hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0); "
            f"{call}; "
            f"print([bool(k.signatures) for k in _kernels({command!r})])")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=ROOT)
    used = out.stdout.strip().splitlines()[-1]
    assert used.startswith("[True") and "False" not in used, out.stdout + out.stderr


@pytest.mark.parametrize("empty, helper", [(True, True), (False, True), (True, False)])
def test_a_first_run_starts_the_compile_helper(tmp_path, empty, helper):
    # The notice's caller starts the helper of the first command lacking its
    # kernels (halfcar.simulation.parallel_compile), only then, and not when
    # told not to (a sweep on a Dask cluster). Oracle: the calls it makes,
    # recorded in a fresh process on an empty cache and on the suite's warm one.
    code = ("from halfcar.simulation import parallel_compile as pc; calls = []; "
            "pc.start_helper = lambda command, plan_file=None: calls.append(command); "
            "from halfcar.cli.commands import say_if_compiling; "
            f"say_if_compiling('simulate', 'sweep', helper={helper}); print(calls)")
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if empty:
        env["NUMBA_CACHE_DIR"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=ROOT)
    assert out.stdout.strip() == ("['simulate']" if empty and helper else "[]"), out.stderr
    assert ("compiling the numba kernels" in out.stderr) == empty
