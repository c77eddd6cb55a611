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
"""

import numba
from numba.core import types
from numba.core.registry import CPUDispatcher

# fastmath would let LLVM reassociate sums: faster, but results would then
# depend on the CPU and the compiler, and "same inputs, same outputs" is a rule.
_OPTIONS = dict(nopython=True, fastmath=False, error_model="numpy")


class Kernel(CPUDispatcher):
    """numba's CPU dispatcher, compiling a kernel called from a kernel for
    the plain (non-literal) types of its arguments; a small one (``always_inline``)
    marked for LLVM to inline into its callers."""

    always_inline = False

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


def _compile(func, options):
    cache = options.pop("cache", True)
    always_inline = options.pop("always_inline", False)
    kernel = Kernel(py_func=func, locals={}, targetoptions=options)
    kernel.always_inline = always_inline
    if cache:
        kernel.enable_caching()
    return kernel


def jit(*args, parallel=False, **overrides):
    """Compile a kernel with halfcar's numba options.

    Usable bare (``@jit``) or with options (``@jit(parallel=True)``;
    ``cache=False`` for a kernel that must compile in every process, as in
    the tests of this wrapper).
    numba's own inlining (``inline="always"``) is not used: it re-types the
    callee at every call site (measured: a quarter of the compile time of a
    first run) and bought no speed, LLVM inlining the small kernels anyway.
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
