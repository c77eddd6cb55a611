"""Benchmark: the first run after install, and what numba compiles for it.

Each command runs in a fresh process with an empty numba cache (its own
``NUMBA_CACHE_DIR``), as on a fresh clone: once with the compile helper off
(``HALFCAR_COMPILE_HELPER=0``: numba compiles every kernel in the command,
on one core), then once more on the cache it filled (warm), then on another
empty cache as a first run goes, with the helper process compiling beside
it (:mod:`halfcar.simulation.parallel_compile`). In the one-core process a
listener on numba's compile events records every kernel compiled, with its
time inclusive of the kernels it compiles in turn and exclusive of them
(what that kernel itself costs).

Prints the wall time of each command cold (with the helper and on one
core) and warm, and the kernels by exclusive compile time; writes
``results/benchmarks/cold_start.json``.

Run: ``python benchmarks/cold_start.py [run|sweep|all]``
"""

import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks._common import write_figures  # noqa: E402
from halfcar.simulation.parallel_compile import HELPER_SWITCH  # noqa: E402

COMMANDS = {
    "run": ["run", "scenarios/sedan-step.toml"],
    "sweep": ["sweep", "scenarios/chart-check.toml"],
}

# The child: run one command in this process with numba's compile events
# recorded; print one JSON line of what it saw.
_CHILD = r"""
import json, sys, time
t0 = time.perf_counter()
from numba.core import event
compiles, stack = [], []

class Listener(event.Listener):
    def on_start(self, ev):
        stack.append((ev.data["dispatcher"].py_func.__qualname__,
                      ev.data["dispatcher"].py_func.__module__, time.perf_counter(), []))
    def on_end(self, ev):
        name, module, start, children = stack.pop()
        total = time.perf_counter() - start
        compiles.append(dict(kernel=f"{module}.{name}", inclusive_s=total,
                             exclusive_s=total - sum(children)))
        if stack:
            stack[-1][3].append(total)

event.register("numba:compile", Listener())
from halfcar.cli import main
t_import = time.perf_counter() - t0
code = main(sys.argv[1:])
print(json.dumps(dict(code=code, import_s=t_import, total_s=time.perf_counter() - t0,
                      compiles=compiles)))
"""


def run_child(args, cache_dir, out_dir, helper=True):
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir, PYTHONPATH=str(ROOT))
    env[HELPER_SWITCH] = "1" if helper else "0"
    argv = [sys.executable, "-c", _CHILD, *args, "-o", str(Path(out_dir) / "x.h5"), "--force"]
    t0 = time.perf_counter()
    proc = subprocess.run(argv, env=env, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(args)} failed:\n{proc.stderr}")
    seen = json.loads(proc.stdout.strip().splitlines()[-1])
    seen["wall_s"] = wall
    seen["stderr"] = proc.stderr
    return seen


def measure(name):
    # One core first (every kernel compiled in the command: the per-kernel
    # figures), then as a first run goes, with the helper process.
    with tempfile.TemporaryDirectory() as cache_dir, tempfile.TemporaryDirectory() as out:
        cold = run_child(COMMANDS[name], cache_dir, out, helper=False)
        warm = run_child(COMMANDS[name], cache_dir, out)
    with tempfile.TemporaryDirectory() as cache_dir, tempfile.TemporaryDirectory() as out:
        helped = run_child(COMMANDS[name], cache_dir, out)
    kernels = {}
    for c in cold["compiles"]:
        k = kernels.setdefault(c["kernel"], dict(kernel=c["kernel"], signatures=0,
                                                 exclusive_s=0.0))
        k["signatures"] += 1
        k["exclusive_s"] += c["exclusive_s"]
    ranked = sorted(kernels.values(), key=lambda k: -k["exclusive_s"])
    return dict(command="halfcar " + " ".join(COMMANDS[name]),
                cold_wall_s=helped["wall_s"], cold_one_core_wall_s=cold["wall_s"],
                warm_wall_s=warm["wall_s"],
                cold_compiled_by_the_command=len({c["kernel"] for c in helped["compiles"]}),
                cold_compile_s=sum(k["exclusive_s"] for k in ranked),
                compiled_kernels=len(ranked),
                compiled_signatures=sum(k["signatures"] for k in ranked),
                message_while_compiling=cold["stderr"].strip().splitlines()[:1],
                kernels=ranked)


def main():
    which = sys.argv[1] if len(sys.argv) > 1 else "run"
    names = list(COMMANDS) if which == "all" else [which]
    figures = dict(machine=dict(python=platform.python_version(), cpus=os.cpu_count()),
                   commands=[measure(n) for n in names])
    for m in figures["commands"]:
        print(f"{m['command']}: cold {m['cold_wall_s']:.1f} s with the compile helper "
              f"({m['cold_compiled_by_the_command']} kernels compiled by the command itself), "
              f"{m['cold_one_core_wall_s']:.1f} s on one core (numba compiling "
              f"{m['cold_compile_s']:.1f} s: {m['compiled_kernels']} kernels, "
              f"{m['compiled_signatures']} signatures), warm {m['warm_wall_s']:.1f} s")
        if m["message_while_compiling"]:
            print(f"  said while compiling: {m['message_while_compiling'][0]}")
        for k in m["kernels"][:15]:
            dup = f"  ({k['signatures']} signatures)" if k["signatures"] > 1 else ""
            print(f"  {k['exclusive_s']:7.2f} s  {k['kernel']}{dup}")
    write_figures("cold_start", figures)


if __name__ == "__main__":
    main()
