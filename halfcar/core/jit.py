"""The one numba ``jit`` wrapper of halfcar.

Every kernel in :mod:`halfcar.core` is compiled through :func:`jit`, so the
compilation options (on-disk cache, no Python fallback, no fast-math: results
must be reproducible bit for bit) are set here and nowhere else.

One signature per kernel: numba compiles a kernel called from another
kernel for the exact argument types of the call, and a constant argument
(``2``, ``False``) is typed as a literal, so each call site with a
different constant would compile (and cache) a specialisation of its own:
``integrate`` twice, once for ``simulate`` and once for the sweep's
``n_out = 2, keep_trajectory = False``, 20 s each from an empty cache.
:class:`Kernel` types every argument of such a call by its plain type.

Wrappers only where Python calls: numba compiles with each kernel a wrapper
that unboxes its arguments for a call from Python, and one for calls from C.
Both are code that LLVM optimises and emits with the kernel, and again in
every kernel that links it (a caller's module holds its callees' modules).
Of the hundred-odd kernels of a run, a handful are called from Python
(``entry=True``); the others are inner kernels (:class:`InnerKernel`), compiled without
wrappers (a first run compiled about a tenth faster,
``benchmarks/cold_start.py``). A test calling an inner kernel from Python
gets its :attr:`InnerKernel.python_twin`, the same function compiled once more
with wrappers, cached under keys of its own.

LLVM's O1 by default: the kernels a kernel calls were optimised on their own
before LLVM optimises the caller's module (which holds them) again, and the
benchmarks run as fast at O1 as at numba's O3 (same bits), while a first run
compiles 10-15 % faster. The sweep's kernel, whose loop is the sweep, is
marked ``opt=3`` (4 % faster per design).

A first run compiles on two cores: :data:`compile_hook`, set by
:mod:`halfcar.simulation.parallel_compile` while a helper process compiles
some of a command's kernels, is asked before each compile whether another
process has that kernel in hand (then it waits, and numba loads the kernel
from its cache).
"""

import hashlib
from pathlib import Path

from numba.core import config, types
from numba.core.caching import FunctionCache
from numba.core.compiler_lock import global_compiler_lock
from numba.core.registry import CPUDispatcher

# fastmath would let LLVM reassociate sums: faster, but results would then
# depend on the CPU and the compiler, and "same inputs, same outputs" is a rule.
_OPTIONS = dict(nopython=True, fastmath=False, error_model="numpy")
# numba's optimisation level as started (3 unless NUMBA_OPT says otherwise).
_NUMBA_OPT = int(config.OPT)

#: Called as ``compile_hook(kernel, args)`` before a kernel compiles (or
#: loads) a signature, while a first run compiles on two cores
#: (:mod:`halfcar.simulation.parallel_compile`); None otherwise. What it
#: returns, if not None, is called once that compile is over.
compile_hook = None


class Kernel(CPUDispatcher):
    """numba's CPU dispatcher, compiling a kernel called from a kernel for
    the plain (non-literal) types of its arguments; a small one (``always_inline``)
    marked for LLVM to inline into its callers."""

    always_inline = False
    opt = None

    def compile(self, sig):
        # numba reads its optimisation level when it builds each pass
        # manager, under the compiler lock: each kernel compiles at its own
        # level (a kernel compiled while its caller compiles too), never
        # above the one numba was started with (NUMBA_OPT). The machine
        # code generator keeps numba's level.
        hook = compile_hook
        over = None if hook is None else hook(self, sig)
        try:
            with global_compiler_lock:
                saved = config.OPT
                level = _NUMBA_OPT if self.opt is None else min(_NUMBA_OPT, self.opt)
                config.OPT = type(saved)(level)
                try:
                    return super().compile(sig)
                finally:
                    config.OPT = saved
        finally:
            if over is not None:
                over()

    def enable_caching(self):
        self._cache = _KernelCache(self.py_func)

    def get_call_template(self, args, kws):
        args = tuple(types.unliteral(a) for a in args)
        kws = {name: types.unliteral(a) for name, a in kws.items()}
        return super().get_call_template(args, kws)

    def add_overload(self, cres):
        if self.always_inline:
            # The module callers link (and the cache stores): the mark goes
            # with the code, from a fresh compile and from the cache alike.
            shared = cres.library._get_module_for_linking()
            fn = shared.get_function(cres.fndesc.llvm_func_name)
            if not any(b"alwaysinline" in a for a in fn.attributes):
                fn.add_function_attribute("alwaysinline")
        super().add_overload(cres)


def source_hash(folder):
    """SHA-256 of the Python modules in ``folder`` (names and bytes, in name
    order), as hex."""
    digest = hashlib.sha256()
    for path in sorted(Path(folder).glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()


#: The source of halfcar.core, hashed once at import (about 1 ms): part of
#: every kernel's key in numba's on-disk cache (:class:`_KernelCache`).
CORE_SOURCE = source_hash(Path(__file__).resolve().parent)


class _KernelCache(FunctionCache):
    """numba's on-disk cache of a kernel, each entry keyed also by the source
    of all of :mod:`halfcar.core`.

    numba keys an entry by the kernel's own bytecode and drops its index when
    the kernel's own file changes. A kernel's compiled code also holds the
    kernels it calls, inlined from other files (the integrator holds the
    pool's rings, the series, the locator): after a change to one of those
    alone, numba would load the stale code. With the whole core's source in
    the key, any change to it makes every kernel compile afresh once, on an
    upgrade as after an edit.
    """

    def _index_key(self, sig, codegen):
        return super()._index_key(sig, codegen) + (CORE_SOURCE,)


class _TwinCache(_KernelCache):
    """The on-disk cache of a kernel's Python twin: entries of their own in
    the kernel's index (the twin compiles the same function, with wrappers)."""

    def _index_key(self, sig, codegen):
        return ("python twin",) + super()._index_key(sig, codegen)


class InnerKernel(Kernel):
    """A kernel called from kernels: compiled without numba's wrappers for
    calls from Python and from C (``no_cpython_wrapper``, ``no_cfunc_wrapper``).

    Each wrapper (the unboxing of every argument) is code LLVM optimises and
    emits with the kernel and again in every kernel that links it. A call
    from Python (a test, an interactive check) goes to the kernel's twin:
    the same function compiled once more with wrappers, on first such call.
    """

    _twin = None
    _cache_enabled = False

    def __call__(self, *args, **kws):
        return self.python_twin(*args, **kws)

    @property
    def python_twin(self):
        """The dispatcher serving this kernel's calls from Python (made on
        first use)."""
        twin = self._twin
        if twin is None:
            options = dict(self.targetoptions, no_cpython_wrapper=False,
                           no_cfunc_wrapper=False)
            twin = Kernel(py_func=self.py_func, locals={}, targetoptions=options)
            twin.always_inline = self.always_inline
            twin.opt = self.opt
            if self._cache_enabled:
                twin._cache = _TwinCache(self.py_func)
            self._twin = twin
        return twin


def _compile(func, options):
    cache = options.pop("cache", True)
    always_inline = options.pop("always_inline", False)
    entry = options.pop("entry", False)
    opt = options.pop("opt", 1)
    if entry:
        kernel = Kernel(py_func=func, locals={}, targetoptions=options)
    else:
        options.update(no_cpython_wrapper=True, no_cfunc_wrapper=True)
        kernel = InnerKernel(py_func=func, locals={}, targetoptions=options)
        kernel._cache_enabled = cache
    kernel.always_inline = always_inline
    kernel.opt = opt
    if cache:
        kernel.enable_caching()
    return kernel


def jit(*args, parallel=False, **overrides):
    """Compile a kernel with halfcar's numba options.

    Usable bare (``@jit``) or with options (``@jit(parallel=True)``;
    ``cache=False`` for a kernel that must compile in every process, as in
    the tests of this wrapper; ``entry=True`` for a kernel the package calls
    from Python, see the module's docstring; ``opt=3`` for LLVM's O3 instead
    of the default O1, never above numba's own level, ``NUMBA_OPT``).
    numba's own inlining (``inline="always"``) re-types the callee at every
    call site (measured: a quarter of the compile time of a first run for the
    small kernels, at no speed, LLVM inlining them anyway). It is used once:
    the integrator (:func:`halfcar.core.integrator.integrate`), the Python
    entry of a run, is inlined into the sweep's kernel, so a sweep compiles
    and optimises its code once, inside the kernel, not once on its own and
    again linked into the kernel (and its constant arguments prune what a
    sweep never runs).
    ``always_inline=True`` is LLVM's: the kernel's code is marked for LLVM to
    inline into its callers in numba's first, cheap pass, before numba prunes
    reference counts. numba increments and decrements the count of each array
    argument of a kernel (atomic operations) and prunes the pair only where
    no call lies between them: a small kernel called in a loop keeps its
    caller's counts unless it is inlined by then (tests/core/test_jit.py).
    """
    options = dict(_OPTIONS, parallel=parallel, **overrides)
    if len(args) == 1 and callable(args[0]) and not overrides and not parallel:
        return _compile(args[0], options)
    if args:
        raise TypeError("halfcar.core.jit takes options by keyword only")
    return lambda func: _compile(func, options)
