"""A first run's kernels compiled on two cores.

numba compiles a kernel when it is first called, and a kernel's callees
while it compiles, one after the other on one core: from an empty cache a
``halfcar run`` compiled for 28 s, a ``halfcar sweep`` for 37 s. When the
cache lacks a command's kernels, the command starts a *helper* process
that compiles, side by side with it, the kernels listed for it in
``compile_plan.json`` (each with the exact argument types the command
compiles it for), while the command compiles its main kernel. Both write
numba's on-disk cache, so a kernel the helper finished is loaded, not
compiled, when the command reaches it (the first ``halfcar run`` 31 s ->
20 s, the first ``halfcar sweep`` 40 s -> 27 s, on two cores:
``benchmarks/cold_start.py``). The code is the same either way: numba
compiles a kernel for the same types with the same options in either
process.

No planned kernel is compiled twice: before compiling one, each process
*claims* it (a file created exclusively in a directory of their own); the
helper skips a kernel the command claimed, and the command, reaching a
kernel the helper claimed, waits until it is done (or the helper ended)
and then loads it. Two processes that compile side by side (the test
suite filling the cache) share their kernels the same way (:func:`join`).
The lists are in the order that pays: first the large callees the
command reaches while it types its main kernel, then what it calls before
and after it.

The plan is data, recorded by ``python -m halfcar.simulation.parallel_compile
--record`` from runs on an empty cache; ``tests/simulation/test_parallel_compile.py``
checks that it is what the kernels compile for now. A kernel whose
arguments changed before the plan was recorded again costs time, never a
result: the command compiles what it needs itself.
"""

import atexit
import importlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

PLAN_FILE = Path(__file__).with_name("compile_plan.json")
#: Set to ``0`` in the environment: no helper process (one core).
HELPER_SWITCH = "HALFCAR_COMPILE_HELPER"

#: Per command: the kernel it compiles at once (its main one, whose own
#: compile cannot be shared), then the helper's kernels in the order the
#: helper compiles them: the large callees first (``fill_slot`` is the one the
#: command would otherwise wait for), the callees the command reaches last
#: in reverse, then what the command calls before and after its main kernel.
PLANNED = {
    "simulate": {
        "first": ("halfcar.core.integrator.integrate",),
        "helper": (
            "halfcar.core.regime.fill_slot",
            "halfcar.core.locator.first_crossing",
            "halfcar.core.metrics.interval_integrals",
            "halfcar.core.ride.add_interval",
            "halfcar.core.ride.add_gated_time",
            "halfcar.core.steps.apply_four_columns",
            "halfcar.core.schedule.road_schedule",
            "halfcar.core.regime.new_cache_buffers",
            "halfcar.core.packed.pack_tables",
            "halfcar.core.metrics.set_params",
            "halfcar.core.metrics.reset_metric_acc",
            "halfcar.core.metrics.finish",
            "halfcar.core.outputs.reconstruct",
        ),
    },
    # The sweep's kernel types for seconds before it reaches a callee: the
    # helper is ahead without it compiling first (and a sweep on a Dask
    # cluster compiles it on the workers, not here).
    "sweep": {
        "first": (),
        "helper": (
            "halfcar.core.regime.new_cache_buffers",
            "halfcar.core.metrics.set_params",
            "halfcar.core.metrics.reset_metric_acc",
            "halfcar.core.packed.pack_tables",
            "halfcar.core.packed.unpack_inputs",
            "halfcar.core.jumps.jump_damping",
            "halfcar.core.settle.guard_state",
            "halfcar.core.settle.select_branches",
            "halfcar.core.regime.fill_slot",
            "halfcar.core.locator.first_crossing",
            "halfcar.core.series.propagate_series",
            "halfcar.core.metrics.interval_integrals",
            "halfcar.core.ride.add_interval",
            "halfcar.core.metrics.finish",
        ),
    },
}

# The longest the command waits for one kernel the helper compiles (s).
_WAIT_S = 120.0
_POLL_S = 0.02


def encode_type(t):
    """A numba argument type as JSON data (the kinds halfcar's kernels take)."""
    from numba.core import types

    if isinstance(t, types.Array):
        if not (t.mutable and t.aligned):
            raise TypeError(f"{t}: only mutable aligned arrays are planned")
        return ["array", str(t.dtype), t.ndim, t.layout]
    if isinstance(t, types.BaseNamedTuple):
        cls = t.instance_class
        return ["namedtuple", cls.__module__, cls.__qualname__, [encode_type(x) for x in t.types]]
    if isinstance(t, (types.Integer, types.Float, types.Boolean)):
        return str(t)
    raise TypeError(f"{t!r}: not a type halfcar's kernels take")


def decode_type(data):
    """The numba type :func:`encode_type` wrote."""
    from numba.core import types

    if isinstance(data, str):
        return types.boolean if data == "bool" else getattr(types, data)
    kind = data[0]
    if kind == "array":
        return types.Array(decode_type(data[1]), data[2], data[3])
    if kind == "namedtuple":
        cls = getattr(importlib.import_module(data[1]), data[2])
        return types.NamedTuple([decode_type(x) for x in data[3]], cls)
    raise ValueError(f"{data!r}: not an encoded numba type")


def _kernel(name):
    module, _, attr = name.rpartition(".")
    return getattr(importlib.import_module(module), attr)


def _compile_quietly(name, args):
    """Compile a planned kernel; a plan gone stale (the kernel renamed, its
    arguments changed) costs nothing but the try: whoever calls the kernel
    compiles it for the types it is called with."""
    try:
        _kernel(name).compile(args)
    except Exception:  # noqa: BLE001 -- an optimisation, never a failure
        pass


def load_plan(command, part="helper", plan_file=None):
    """``[(kernel name, argument types)]`` of ``command``'s ``part`` of the
    plan (``"first"``, ``"helper"``) in ``plan_file`` (default
    :data:`PLAN_FILE`), or ``[]`` if the plan cannot be read (a plan is an
    optimisation, never needed)."""
    try:
        entries = json.loads(Path(plan_file or PLAN_FILE).read_text())[command][part]
        return [(e["kernel"], tuple(decode_type(a) for a in e["args"])) for e in entries]
    except Exception:  # noqa: BLE001 -- no plan: compile on one core
        return []


def _claim(directory, name):
    """Claim kernel ``name`` in ``directory`` (True: ours to compile)."""
    try:
        os.close(os.open(os.path.join(directory, f"claim-{name}"),
                         os.O_CREAT | os.O_EXCL | os.O_WRONLY))
        return True
    except OSError:  # claimed by the other process, or the directory is gone
        return False


def _done_path(directory, name):
    return os.path.join(directory, f"done-{name}")


def _mark_done(path):
    try:
        Path(path).touch()
    except OSError:  # the directory is gone: nobody waits any more
        pass


class Claims:
    """One process's side of the claims on planned kernels in ``directory``.

    ``plan``: ``[(kernel name, argument types)]``; ``other``: the helper
    process (a ``Popen``) when this is the command, None between peers
    (:func:`join`).
    """

    def __init__(self, directory, plan, other=None):
        self.directory = directory
        self.other = other
        self._planned = dict(plan)
        self._met = set()

    def before_compile(self, kernel, args):
        """Called by :class:`halfcar.core.jit.Kernel` before it compiles (or
        loads) ``kernel`` for ``args``: claim a planned kernel (then returns
        what marks it done, called once it is compiled), or wait until the
        process that claimed it is done with it (numba then loads it from
        its cache)."""
        py_func = kernel.py_func
        name = f"{py_func.__module__}.{py_func.__qualname__}"
        if name in self._met or self._planned.get(name) != tuple(args):
            return None
        self._met.add(name)
        done = _done_path(self.directory, name)
        if _claim(self.directory, name):
            # Ours: the other process will wait for it, not compile it.
            return lambda: _mark_done(done)
        deadline = time.monotonic() + _WAIT_S
        while not os.path.exists(done) and time.monotonic() < deadline \
                and (self.other is None or self.other.poll() is None):
            time.sleep(_POLL_S)
        return None

    def close(self):
        """Uninstall; stop the helper (what it finished stays cached) and
        remove its claims."""
        from halfcar.core import jit

        if jit.compile_hook == self.before_compile:
            jit.compile_hook = None
        if self.other is not None:
            if self.other.poll() is None:
                self.other.terminate()
                try:
                    self.other.wait(timeout=5.0)
                except subprocess.TimeoutExpired:
                    self.other.kill()
            shutil.rmtree(self.directory, ignore_errors=True)


def _install(claims):
    from halfcar.core import jit

    jit.compile_hook = claims.before_compile
    atexit.register(claims.close)
    return claims


def start_helper(command, plan_file=None):
    """Compile ``command``'s planned kernels in a helper process while this
    one compiles its main kernel (:data:`PLANNED`; ``plan_file`` as in
    :func:`load_plan`). Returns the :class:`Claims`, closed at exit, or None
    when there is no plan, one core, a helper already, or the environment
    says ``HALFCAR_COMPILE_HELPER=0`` (compile in this process alone)."""
    from halfcar.core import jit

    plan_file = str(plan_file or PLAN_FILE)
    plan = load_plan(command, plan_file=plan_file)
    if not plan or (os.cpu_count() or 1) < 2 or jit.compile_hook is not None \
            or os.environ.get(HELPER_SWITCH) == "0":
        return None
    directory = None
    try:
        directory = tempfile.mkdtemp(prefix="halfcar-compile-")
        helper = subprocess.Popen(
            [sys.executable, "-m", "halfcar.simulation.parallel_compile", "--helper", command,
             directory, plan_file, str(os.getpid())],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    except OSError:  # no temporary folder or no process to be had: one core it is
        if directory is not None:
            shutil.rmtree(directory, ignore_errors=True)
        return None
    claims = _install(Claims(directory, plan, helper))
    for name, args in load_plan(command, "first", plan_file):
        _compile_quietly(name, args)
    return claims


def join(directory, commands):
    """Share the planned kernels of ``commands`` with the other processes
    that joined ``directory`` (an existing folder): each compiles those it
    reaches first and loads the others. For processes that compile side by
    side, such as the test suite's filling of the cache."""
    plan = dict(entry for command in commands for entry in load_plan(command))
    return _install(Claims(directory, list(plan.items())))


def _run_helper(command, directory, plan_file, parent):
    # The command's pid, passed on: if it died before this process got here,
    # os.getppid() would already name another.
    parent = int(parent)
    for name, args in load_plan(command, plan_file=plan_file):
        if os.getppid() != parent:
            # The command was killed (no exit handler ran): its claims go too.
            shutil.rmtree(directory, ignore_errors=True)
            return
        if not os.path.isdir(directory):
            return  # the command ended
        if not _claim(directory, name):
            continue
        try:
            _compile_quietly(name, args)
        finally:
            _mark_done(_done_path(directory, name))


# ---- recording the plan (for developers, after a kernel's arguments change) ----
# In a fresh process on an empty cache, the command's first calls
# (halfcar.analysis.first_calls) with numba's compile events recorded.

_RECORDER = r"""
import json, sys
from numba.core import event
command, names = sys.argv[1], set(json.loads(sys.argv[2]))
seen = {}
class Listener(event.Listener):
    def on_start(self, ev):
        pass
    def on_end(self, ev):
        f = ev.data["dispatcher"].py_func
        name = f"{f.__module__}.{f.__qualname__}"
        if name in names and name not in seen:
            seen[name] = ev.data["args"]
event.register("numba:compile", Listener())
from halfcar.analysis.first_calls import first_calls
first_calls(command)
from halfcar.simulation.parallel_compile import encode_type
print(json.dumps({k: [encode_type(a) for a in v] for k, v in seen.items()}))
"""


def record():
    """Write ``compile_plan.json``: each planned kernel's argument types,
    from a run on an empty numba cache in a fresh process."""
    lines = []
    for command, parts in PLANNED.items():
        names = [name for part in parts.values() for name in part]
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            out = subprocess.run([sys.executable, "-c", _RECORDER, command, json.dumps(names)],
                                 env=env, capture_output=True, text=True, check=True)
        seen = json.loads(out.stdout.strip().splitlines()[-1])
        missing = [n for n in names if n not in seen]
        if missing:
            raise RuntimeError(f"{command}: never compiled: {missing}")
        # One line per kernel: a change of arguments is a one-line diff.
        blocks = []
        for part, part_names in parts.items():
            rows = ",\n".join(f"   {json.dumps({'kernel': n, 'args': seen[n]})}"
                              for n in part_names)
            blocks.append(f"  {json.dumps(part)}: [\n{rows}\n  ]")
        lines.append(f" {json.dumps(command)}: {{\n" + ",\n".join(blocks) + "\n }")
    PLAN_FILE.write_text("{\n" + ",\n".join(lines) + "\n}\n")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--helper"]:
        _run_helper(*sys.argv[2:6])
    elif sys.argv[1:] == ["--record"]:
        record()
        print(f"wrote {PLAN_FILE}")
    else:
        sys.exit("usage: python -m halfcar.simulation.parallel_compile --record")
