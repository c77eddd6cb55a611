"""The first run's compile on two cores (halfcar.simulation.parallel_compile).

Oracles: numba's own cache index (the argument types each kernel was
compiled for in this cache, whoever compiled it) for the plan; the claim
files, a helper process's exit and numba's cache-hit counters for the
protocol. No timing is asserted (benchmarks/cold_start.py measures it).
"""

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from numba.core import types

from halfcar.analysis import first_calls
from halfcar.core import jit
from halfcar.core.tables import CarTables
from halfcar.simulation import parallel_compile as pc

ROOT = Path(__file__).resolve().parents[2]


def _index_signatures(kernel):
    """The argument types in ``kernel``'s numba cache index."""
    return {key[0] for key in kernel._cache._cache_file._load_index()}


def _run_commands_kernels():
    for command in first_calls.COMMANDS:
        first_calls.first_calls(command)


def test_the_plan_is_what_the_kernels_compile_for():
    # After a run and a sweep (compiled here or before into this cache), each
    # planned kernel's index holds exactly the planned argument types: a
    # kernel whose arguments changed without the plan being recorded again
    # fails here.
    _run_commands_kernels()
    for command, parts in pc.PLANNED.items():
        for part, names in parts.items():
            plan = pc.load_plan(command, part)
            assert [name for name, _ in plan] == list(names), (command, part)
            for name, args in plan:
                assert args in _index_signatures(pc._kernel(name)), (command, name)


def test_a_plan_entry_changed_is_seen():
    # The oracle above can fail: one argument type changed in a copy of the plan.
    _run_commands_kernels()
    name, args = pc.load_plan("simulate")[0]
    changed = (types.int64,) + args[1:] if args[0] != types.int64 else (types.float64,) + args[1:]
    assert args in _index_signatures(pc._kernel(name))
    assert changed not in _index_signatures(pc._kernel(name))


@pytest.mark.parametrize("numba_type", [
    types.float64, types.int64, types.boolean,
    types.Array(types.float64, 3, "C"), types.Array(types.boolean, 1, "C"),
    types.NamedTuple([types.Array(types.float64, 2, "C")] * len(CarTables._fields), CarTables),
    types.NamedTuple([types.Array(types.float64, 1, "C"), types.int64]
                     + [types.float64] * (len(CarTables._fields) - 2), CarTables),
])
def test_types_round_trip_through_json(numba_type):
    data = json.loads(json.dumps(pc.encode_type(numba_type)))
    assert pc.decode_type(data) == numba_type


@pytest.mark.parametrize("numba_type", [
    types.Array(types.float64, 1, "C", readonly=True), types.Array(types.float64, 1, "A"),
    types.UniTuple(types.float64, 2), types.unicode_type])
def test_other_types_are_refused_or_kept_exact(numba_type):
    # A layout other than C is kept as it is; what halfcar's kernels never
    # take is refused when the plan is recorded, not guessed.
    try:
        data = pc.encode_type(numba_type)
    except TypeError as err:
        assert str(numba_type) in str(err) or repr(numba_type) in str(err)
    else:
        assert pc.decode_type(json.loads(json.dumps(data))) == numba_type


def test_a_missing_or_broken_plan_means_one_core(tmp_path):
    assert pc.load_plan("simulate", plan_file=tmp_path / "none.json") == []
    (tmp_path / "bad.json").write_text('{"simulate": {"helper": [{"kernel": "x", "args": [["?"]]}]}}')
    assert pc.load_plan("simulate", plan_file=tmp_path / "bad.json") == []
    assert pc.load_plan("no-such-command") == []


def test_the_switch_turns_the_helper_off(monkeypatch):
    monkeypatch.setenv(pc.HELPER_SWITCH, "0")
    assert pc.start_helper("simulate") is None and jit.compile_hook is None


def test_no_temporary_folder_means_one_core(tmp_path, monkeypatch):
    # TMPDIR pointing nowhere writable: the command goes on alone.
    monkeypatch.setenv(pc.HELPER_SWITCH, "1")
    monkeypatch.setattr(pc.os, "cpu_count", lambda: 2)
    monkeypatch.setattr(pc.tempfile, "tempdir", str(tmp_path / "missing"))
    assert pc.start_helper("simulate") is None and jit.compile_hook is None


class _Kernel:
    """Stands for a dispatcher in the claim tests (only its py_func is read)."""

    def __init__(self, func):
        self.py_func = func


def _planned():
    return _Kernel(pc._run_helper), (types.int64,)


def test_the_first_to_claim_compiles_and_marks_it_done(tmp_path):
    kernel, args = _planned()
    name = f"{pc._run_helper.__module__}.{pc._run_helper.__qualname__}"
    claims = pc.Claims(str(tmp_path), [(name, args)])
    over = claims.before_compile(kernel, args)
    assert over is not None and (tmp_path / f"claim-{name}").exists()
    assert not (tmp_path / f"done-{name}").exists()
    over()
    assert (tmp_path / f"done-{name}").exists()
    # Met once: a second compile of it (numba asks again) claims nothing.
    assert claims.before_compile(kernel, args) is None
    # Other types, or a kernel not planned: no claim at all.
    assert pc.Claims(str(tmp_path), [(name, args)]).before_compile(kernel, (types.float64,)) is None
    other = _Kernel(pc.load_plan)
    assert pc.Claims(str(tmp_path), [(name, args)]).before_compile(other, args) is None


def test_a_kernel_claimed_by_the_other_process_is_waited_for(tmp_path):
    kernel, args = _planned()
    name = f"{pc._run_helper.__module__}.{pc._run_helper.__qualname__}"
    (tmp_path / f"claim-{name}").touch()  # the other process claimed it
    marker = tmp_path / f"done-{name}"
    timer = threading.Timer(0.5, marker.touch)
    timer.start()
    t0 = time.monotonic()
    assert pc.Claims(str(tmp_path), [(name, args)]).before_compile(kernel, args) is None
    waited = time.monotonic() - t0
    timer.join()
    assert marker.exists() and waited >= 0.45  # it returned only once the kernel was done


def test_a_helper_that_ended_is_not_waited_for(tmp_path):
    kernel, args = _planned()
    name = f"{pc._run_helper.__module__}.{pc._run_helper.__qualname__}"
    (tmp_path / f"claim-{name}").touch()
    ended = subprocess.Popen([sys.executable, "-c", "pass"])
    ended.wait()
    t0 = time.monotonic()
    pc.Claims(str(tmp_path), [(name, args)], ended).before_compile(kernel, args)
    assert time.monotonic() - t0 < 5.0  # not the 120 s a live helper would get


def test_the_helper_compiles_the_planned_kernels_for_the_commands_types(tmp_path):
    # A helper on an empty cache with a plan of two small kernels: once it
    # ended, the command's own calls load both from the cache (numba's hit
    # counter; a miss would be a compile here) and the claims are cleaned up.
    plan = {"demo": {"first": [], "helper": [
        e for e in json.loads(pc.PLAN_FILE.read_text())["simulate"]["helper"]
        if e["kernel"].rsplit(".", 1)[1] in ("set_params", "reset_metric_acc")]}}
    assert len(plan["demo"]["helper"]) == 2
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    code = f"""
import os
import numpy as np
from halfcar.core import jit, metrics
from halfcar.simulation import parallel_compile as pc
os.cpu_count = lambda: 2  # the helper runs on two cores or more
claims = pc.start_helper("demo", {str(tmp_path / 'plan.json')!r})
assert claims is not None and jit.compile_hook == claims.before_compile
claims.other.wait(timeout=300)
assert claims.other.returncode == 0
params, acc = np.empty(metrics.N_PARAMS), np.empty(metrics.ACC_SIZE)
metrics.set_params(params, 1.0, 1.2, 1.0, 1.0, 0.05, 0.0)
metrics.reset_metric_acc(acc)
hits = [sum(k._cache_hits.values()) for k in (metrics.set_params, metrics.reset_metric_acc)]
misses = [sum(k._cache_misses.values()) for k in (metrics.set_params, metrics.reset_metric_acc)]
directory = claims.directory
claims.close()
print(hits, misses, os.path.exists(directory), jit.compile_hook is None)
"""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         cwd=ROOT, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[-2] == "[1, 1] [0, 0] False True", out.stdout + out.stderr


def test_a_helper_whose_command_was_killed_removes_the_claims(tmp_path):
    # kill -9 of the command runs no exit handler: the helper sees its parent
    # gone before its next kernel, removes the claims and ends.
    plan = {"demo": {"first": [], "helper": [
        e for e in json.loads(pc.PLAN_FILE.read_text())["simulate"]["helper"]
        if e["kernel"].rsplit(".", 1)[1] in ("set_params", "reset_metric_acc")]}}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    claims = tmp_path / "claims"
    claims.mkdir()
    command = ("import os, subprocess, sys; "
               "subprocess.Popen([sys.executable, '-m', 'halfcar.simulation.parallel_compile', "
               f"'--helper', 'demo', {str(claims)!r}, {str(tmp_path / 'plan.json')!r}, "
               "str(os.getpid())]); "
               "os.kill(os.getpid(), 9)")
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    killed = subprocess.run([sys.executable, "-c", command], env=env, cwd=ROOT)
    assert killed.returncode == -9
    deadline = time.monotonic() + 60.0
    while claims.exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not claims.exists()


def test_a_stale_plan_costs_time_never_a_failure(tmp_path):
    # A plan recorded before a kernel's arguments changed (here: one argument
    # too few for the command's first kernel, a kernel that no longer
    # exists for the helper): the command still runs, and compiles the
    # kernel itself for the types it calls it with.
    entry = next(e for e in json.loads(pc.PLAN_FILE.read_text())["simulate"]["helper"]
                 if e["kernel"].endswith(".set_params"))
    stale = dict(entry, args=entry["args"][:-1])
    plan = {"demo": {"first": [stale], "helper": [
        {"kernel": "halfcar.core.metrics.no_such_kernel", "args": ["float64"]}, entry]}}
    (tmp_path / "plan.json").write_text(json.dumps(plan))
    code = f"""
import os
import numpy as np
from halfcar.core import metrics
from halfcar.simulation import parallel_compile as pc
os.cpu_count = lambda: 2
claims = pc.start_helper("demo", {str(tmp_path / 'plan.json')!r})
params = np.empty(metrics.N_PARAMS)
metrics.set_params(params, 1.0, 1.2, 1.0, 1.0, 0.05, 0.0)
claims.other.wait(timeout=300)
claims.close()
print(params[metrics.EVENT_STOP], claims.other.returncode)
"""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         cwd=ROOT, timeout=600)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split() == ["2.2", "0"], out.stdout + out.stderr
