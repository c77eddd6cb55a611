"""Whether numba's on-disk cache already holds the kernels a command needs.

The first run after installing (or after a kernel's source changed)
compiles the kernels, which takes a while; a command says so in one line
before it starts (:mod:`halfcar.cli.main`). Reads numba's cache index the
way numba itself does on load; should a future numba change that, the
answer is "not cached" (at worst a message too many).
"""


def _kernels(command):
    from halfcar.core import integrator, outputs, sweep

    # The kernels a command calls from Python; each one's cache entry holds
    # the kernels it calls in turn. A sweep never calls the Python entry; a
    # sweep of uncoupled cars on a step runs in closed form, a kernel apart
    # (halfcar.analysis.uncoupled), so each set is checked on its own.
    kernels = {"simulate": (integrator.integrate, outputs.reconstruct),
               "sweep": (sweep.sweep_designs,),
               "closed-form sweep": (sweep.sweep_uncoupled,)}
    return kernels[command]


def is_cached(command):
    """True if every kernel of ``command`` (``"simulate"``, ``"sweep"`` or
    ``"closed-form sweep"``) has
    a compiled version in numba's cache for this source: its own file's, and
    that of all of halfcar.core (the last part of each entry's key,
    :data:`halfcar.core.jit.CORE_SOURCE`)."""
    from halfcar.core.jit import CORE_SOURCE

    try:
        return all(any(key[-1] == CORE_SOURCE for key in k._cache._cache_file._load_index())
                   for k in _kernels(command))
    except Exception:  # numba internals moved: say "not cached"
        return False


def has_signature(kernel, sig):
    """True if numba's on-disk cache holds ``kernel`` (a
    :class:`halfcar.core.jit.Kernel`) compiled for the argument types ``sig``
    (numba writes a kernel's index entry after its code, so it is then ready
    to load). False if numba's internals moved."""
    try:
        cache = kernel._cache
        return cache._index_key(sig, kernel.targetctx.codegen()) in \
            cache._cache_file._load_index()
    except Exception:  # no cache for this kernel, or numba internals moved
        return False
