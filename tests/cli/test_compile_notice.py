"""The one-line notice before numba compiles: shown exactly when the cache is
empty (oracle: an empty NUMBA_CACHE_DIR in a fresh process against the
suite's own warm cache)."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

import halfcar as hc
from halfcar.simulation.jit_cache import is_cached

ROOT = Path(__file__).resolve().parents[2]
PROBE = "from halfcar.simulation.jit_cache import is_cached; print(is_cached('{}'))"


def test_a_warm_cache_is_seen():
    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper.ideal(2e3)),
                     hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0)
    hc.simulate(car, hc.Step(0.05), 10.0, 1.0, 1e-2)  # compiled (or loaded) now
    assert is_cached("simulate")


def test_an_empty_cache_is_seen(tmp_path):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    for command in ("simulate", "sweep"):
        out = subprocess.run([sys.executable, "-c", PROBE.format(command)], env=env,
                             capture_output=True, text=True, check=True, cwd=ROOT)
        assert out.stdout.strip() == "False", out.stderr


@pytest.mark.slow  # a sweep's kernels compiled from an empty cache: about 45 s
def test_after_a_first_sweep_the_next_says_nothing(tmp_path):
    # The notice names what a command will compile: once a sweep has run
    # on an empty cache, the sweep's kernels are all cached (a kernel listed
    # for it that a sweep never calls would repeat the notice forever).
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path), PYTHONPATH=str(ROOT))
    code = ("import numpy as np, halfcar as hc; "
            "from halfcar.analysis.sweep import sweep; "
            "from halfcar.simulation.jit_cache import is_cached; "
            "car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper.ideal(2e3)), "
            "hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0); "
            "before = is_cached('sweep'); "
            "sweep(car, hc.Step(0.05), np.array([8.0]), np.array([1.0]), duration=2.0); "
            "print(before, is_cached('sweep'))")
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                         text=True, check=True, cwd=ROOT)
    assert out.stdout.split()[-2:] == ["False", "True"], out.stderr
