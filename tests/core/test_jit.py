"""halfcar's jit wrapper: one signature per kernel, whatever constants its
callers pass (numba alone compiles a specialisation per literal argument:
``integrate`` twice, 20 s each, before the wrapper typed them plainly)."""

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from halfcar.core.jit import InnerKernel, Kernel, jit
from halfcar.core.locator import poly_value_slope

ROOT = Path(__file__).resolve().parents[2]


@jit(cache=False)
def _scaled(x, twice):
    return 2.0 * x if twice else x


@jit(cache=False)
def _with_constants():
    # Literal ints and bools at two call sites.
    return _scaled(3.0, True) + _scaled(4.0, False) + _scaled(5, True)


@jit(cache=False)
def _with_variables(x, twice):
    return _scaled(x, twice)


def test_constants_and_variables_share_one_signature():
    assert _with_constants() == 6.0 + 4.0 + 10.0
    assert _with_variables(5.0, True) == 10.0
    # 5 (an int) is not unified with 5.0: a plain int64 signature of its own,
    # but no literal ones.
    sigs = {tuple(str(t) for t in sig) for sig in _scaled.signatures}
    assert sigs == {("float64", "bool"), ("int64", "bool")}, sigs


def test_the_options_are_halfcars():
    assert isinstance(_scaled, Kernel)
    options = _scaled.targetoptions
    assert options["nopython"] and not options["fastmath"]
    assert options["error_model"] == "numpy"
    # error_model numpy: a division by zero is inf, not an exception.
    assert _div(1.0, 0.0) == np.inf


@jit(cache=False)
def _div(a, b):
    return a / b


# ---- always_inline: no reference counting on a small kernel's arrays ----
# numba increments and decrements the reference count of each array argument
# of a kernel (atomic operations), and prunes the pair only where no call
# lies between them. A small kernel marked ``always_inline`` is inlined by
# LLVM before that pruning, so its caller has no call left and no count.

# A kernel the size of the locator's polynomial evaluation: numba's first,
# cheap inlining pass leaves a call to it unless it is marked.
_value_slope_inlined = poly_value_slope
_value_slope_called = jit(cache=False)(poly_value_slope.py_func)


def _summing(value_slope):
    """A kernel summing ``value_slope`` at the positive coefficients."""
    @jit(cache=False)
    def total(c, n):
        s = 0.0
        for i in range(n):
            if c[i] > 0.0:
                value, slope = value_slope(c, n - 1, c[i])
                s += value + slope
        return s
    return total


_sum_inlined = _summing(_value_slope_inlined)
_sum_called = _summing(_value_slope_called)


def _reference_counts(kernel):
    """Calls to numba's reference counting in the kernel's own optimised IR
    (as compiled for the calls from Python here: the kernel's twin)."""
    (ir,) = getattr(kernel, "python_twin", kernel).inspect_llvm().values()
    start = ir.index("define")
    body = ir[start:ir.index("\n}\n", start)]
    return body.count("@NRT_incref") + body.count("@NRT_decref")


def test_always_inline_leaves_no_reference_counting():
    c = np.array([1.0, -2.0, 3.0])
    # 1 - 2 x + 3 x^2 and its slope -2 + 6 x, at x = 1 and x = 3.
    assert _sum_inlined(c, 3) == _sum_called(c, 3) == (2.0 + 4.0) + (22.0 + 16.0)
    assert _reference_counts(_sum_inlined) == 0
    # The control: the same kernel calling an unmarked twin keeps the counts
    # (if numba ever prunes them itself, the mark is no longer needed).
    assert _reference_counts(_sum_called) > 0


def test_the_mark_goes_with_the_code_linked_by_callers():
    _sum_inlined(np.ones(2), 2)
    (cres,) = _value_slope_inlined.overloads.values()
    fn = cres.library._get_module_for_linking().get_function(cres.fndesc.llvm_func_name)
    assert any(b"alwaysinline" in a for a in fn.attributes)


# ---- inner kernels: no wrappers; a call from Python goes to a twin ----
# numba compiles with every kernel a wrapper unboxing its arguments for calls
# from Python (and one for C); LLVM optimises and emits that code with the
# kernel and again inside every kernel that links it. An inner kernel (the
# default) has none; an entry (``entry=True``) is one the package calls from
# Python.

@jit(cache=False)
def _inner_square(x):
    return x * x


@jit(cache=False, entry=True)
def _entry_square_plus_one(x):
    return _inner_square(x) + 1.0


def _wrapper_definitions(dispatcher):
    """Definitions of numba's Python and C wrappers in the dispatcher's IR."""
    (ir,) = dispatcher.inspect_llvm().values()
    return [line for line in ir.splitlines()
            if line.startswith("define") and ("@cpython." in line or "@cfunc." in line
                                              or "_ZN7cpython" in line)]


def test_an_inner_kernel_has_no_wrappers_and_an_entry_has():
    assert _entry_square_plus_one(3.0) == 10.0
    assert _wrapper_definitions(_inner_square) == []
    assert len(_wrapper_definitions(_entry_square_plus_one)) >= 1


def test_a_call_from_python_goes_to_the_twin_with_wrappers():
    assert _inner_square(4.0) == 16.0
    twin = _inner_square.python_twin
    assert isinstance(twin, Kernel) and not isinstance(twin, InnerKernel)
    assert len(_wrapper_definitions(twin)) >= 1
    assert _inner_square.python_twin is twin  # made once


_CACHED_MODULE = '''
from halfcar.core.jit import jit

@jit
def square(x):
    return x * x

@jit(entry=True)
def via_kernel(x):
    return square(x)
'''


def _run_cached(tmp_path, code):
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"),
               PYTHONPATH=os.pathsep.join([str(tmp_path), str(ROOT)]))
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, cwd=tmp_path, timeout=300)


def test_the_twin_has_cache_entries_of_its_own(tmp_path):
    # Both versions of `square` in numba's cache (one index file). Loaded in
    # a new process, a Python call must find the twin's code, with its
    # wrapper: the inner kernel's, without one, would crash the process.
    (tmp_path / "twin_demo.py").write_text(_CACHED_MODULE)
    first = _run_cached(tmp_path, "import twin_demo as k; print(k.via_kernel(3.0), k.square(4.0))")
    assert first.returncode == 0, first.stderr
    assert first.stdout.split() == ["9.0", "16.0"]
    second = _run_cached(tmp_path, (
        "import twin_demo as k; print(k.square(5.0), k.via_kernel(6.0)); "
        "print(sum(k.square.python_twin.stats.cache_hits.values()), "
        "sum(k.via_kernel.stats.cache_hits.values()))"))
    assert second.returncode == 0, second.stderr
    assert second.stdout.split() == ["25.0", "36.0", "1", "1"]  # both from the cache



def test_the_cache_key_holds_the_whole_core_source(tmp_path):
    # numba keys an entry by the kernel's own bytecode and file: a kernel
    # inlining a changed helper from another core file would load its stale
    # code. Oracle: hashlib over the files, written out here.
    import hashlib

    from halfcar.core import jit as jit_module

    core = ROOT / "halfcar" / "core"
    digest = hashlib.sha256()
    for path in sorted(core.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    assert jit_module.CORE_SOURCE == digest.hexdigest()
    for path in core.glob("*.py"):
        (tmp_path / path.name).write_bytes(path.read_bytes())
    assert jit_module.source_hash(tmp_path) == jit_module.CORE_SOURCE
    pool = tmp_path / "pool.py"  # inlined into the integrator, a file of its own
    pool.write_bytes(pool.read_bytes() + b"\n")
    assert jit_module.source_hash(tmp_path) != jit_module.CORE_SOURCE


def test_an_entry_for_another_core_source_is_not_loaded(monkeypatch):
    import halfcar as hc
    from halfcar.core import jit as jit_module
    from halfcar.core.integrator import integrate
    from halfcar.simulation.jit_cache import has_signature, is_cached

    car = hc.Vehicle(1500.0, 1.144, 1.456, hc.Suspension(3e4, hc.Damper.ideal(2e3)),
                     hc.Suspension(3e4, hc.Damper.ideal(2e3)), dynamic_index=1.0)
    hc.simulate(car, hc.Step(0.05), 10.0, 1.0, 1e-2)  # compiled (or loaded) now
    (sig,) = integrate.signatures
    assert has_signature(integrate, sig)
    assert is_cached("simulate")
    monkeypatch.setattr(jit_module, "CORE_SOURCE", "the source of another core")
    assert not has_signature(integrate, sig)
    assert not is_cached("simulate")  # the notice is shown: the kernels will compile

_COMMANDS = '''
import sys, tempfile, pathlib
import halfcar.core as core
from halfcar.cli import main
from halfcar.core.jit import InnerKernel
out = pathlib.Path(tempfile.mkdtemp())
for args in (["run", "scenarios/sedan-step.toml"], ["run", "scenarios/random-road.toml"],
             ["sweep", "scenarios/chart-check.toml"]):
    assert main(args + ["-q", "-o", str(out / "x.h5"), "--force"]) == 0
import importlib, pkgutil
twins = []
for info in pkgutil.iter_modules(core.__path__):
    module = importlib.import_module("halfcar.core." + info.name)
    for name, value in vars(module).items():
        if isinstance(value, InnerKernel) and value._twin is not None:
            twins.append(info.name + "." + name)
print(sorted(set(twins)))
'''


@pytest.mark.slow
def test_the_commands_call_no_inner_kernel_from_python():
    # A kernel the package calls from Python must be an entry: an inner one
    # would compile twice on a first run (itself, then its twin).
    done = subprocess.run([sys.executable, "-c", _COMMANDS], capture_output=True, text=True,
                          cwd=ROOT, timeout=900)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == "[]"


# ---- optimisation level per kernel ----
# Kernels compile at LLVM's O1 (the kernels they call were already optimised
# on their own): the same speed in the benchmarks, a first run 10-15 %
# faster. The sweep's kernel, whose loop is the sweep, is marked opt=3.
# LLVM's passes tell the levels apart: global value numbering (GVNPass)
# runs from O2 up.

def _doubled(a, out):
    for i in range(a.shape[0]):
        out[i] = 2.0 * a[i]


def _passes_run(dispatcher):
    (cres,) = dispatcher.overloads.values()
    return {record.pass_name for timings in cres.metadata["llvm_pass_timings"]
            for record in timings.timings.list_records()}


@pytest.fixture
def pass_timings(monkeypatch):
    from numba.core import config

    monkeypatch.setattr(config, "LLVM_PASS_TIMINGS", 1)


def test_a_kernel_compiles_at_o1_unless_marked(pass_timings):
    default = jit(cache=False, entry=True)(_doubled)
    marked = jit(cache=False, entry=True, opt=3)(_doubled)
    a = np.arange(16.0)
    for kernel in (default, marked):
        out = np.empty(16)
        kernel(a, out)
        assert np.array_equal(out, 2.0 * a)
    assert "GVNPass" in _passes_run(marked)
    assert "GVNPass" not in _passes_run(default) and "InstCombinePass" in _passes_run(default)


def test_a_kernel_compiled_inside_a_marked_one_keeps_its_own_level(pass_timings):
    inner = jit(cache=False)(_doubled)

    @jit(cache=False, entry=True, opt=3)
    def caller(a, out):
        inner(a, out)

    a, out = np.arange(16.0), np.empty(16)
    caller(a, out)
    assert np.array_equal(out, 2.0 * a)
    assert "GVNPass" in _passes_run(caller)
    assert "GVNPass" not in _passes_run(inner)
