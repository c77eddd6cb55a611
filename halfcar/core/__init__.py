"""Numba kernels of halfcar: plain float64 arrays, scalars, the named tuples of
:mod:`.tables` and integer status codes in and out; no objects, no I/O, no
defaults, SI units. Nothing here imports the rest of halfcar, h5py,
matplotlib or tomllib.

The kernel rules, stated once
-----------------------------
- **A failure is a status code** (:mod:`.status`), returned at the kernel's
  one exit; the API above turns it into an exception.
- **Reference counts cost.** numba counts references to arrays with atomic
  instructions. An array view made inside the integrator's loop (``a[i]`` of
  a 2-D array, a slice) costs two of them each time, and so does an array
  argument of a kernel whose paths leave the array's last use in different
  places: an early ``return``, a ``break`` out of a ``for`` loop, or a call
  that may fail (any call numba does not inline), or a read on one branch
  only. So the hot kernels pass slot indices instead of views, take scalars
  for the metric calls, have **one exit** (``while`` loops with flags), read
  their arrays on every path first and decide on the scalars (the metric
  helpers), and use their arrays at that exit; the small ones called in a
  loop are marked ``always_inline`` (below). ``tests/core/test_reference_counts.py``
  holds the metric helpers and the root finder to it.
- **Work arrays once per call**, before the main loop.
- **Few arguments from Python.** Each array a kernel takes from Python costs
  an argument check and an unboxing; the integrator's entry takes a few flat
  buffers (:mod:`.packed`) and cuts its named tables (:mod:`.tables`) from
  them inside numba.
- **One signature per kernel, numba-level inlining once.** :mod:`.jit` types
  a kernel called from a kernel by its arguments' plain types (a constant
  argument would otherwise compile a specialisation of its own) and does not
  use ``inline="always"``, which re-types the callee at every call site:
  LLVM inlines the small kernels anyway, and without them a first run
  compiles a quarter faster at the same speed (``benchmarks/cold_start.py``,
  ``benchmarks/single_run.py``). The one exception is the integrator,
  the Python entry of a run, inlined into the sweep's kernel: numba
  compiles a called kernel on its own and then again, linked, inside its
  caller. (A run's entry no longer calls it: it is the integrator; numba's
  inlining copies the inlined function's IR block by block, 5 s of a first
  run for the integrator.) A small kernel
  called per interval is marked ``jit(always_inline=True)`` instead: LLVM
  inlines it in numba's first, cheap pass, before the reference counts are
  pruned, at no typing cost. The branch-settling block stays inside the
  integrator's loop because pulled out it measured 18 % slower.
- **Wrappers only for Python's calls.** A kernel the package calls from
  Python is marked ``jit(entry=True)``; every other one is compiled without
  numba's Python and C wrappers (:mod:`.jit`), and a call to it from Python
  (the tests) goes to a twin compiled with them.
  ``tests/core/test_jit.py`` runs the commands and checks no twin was made.
- **LLVM's O1 unless a kernel is marked.** The speed is in the small
  kernels, optimised on their own and then again inside their callers; at
  O1 the benchmarks run as fast as at O3, the same bits, and a first run
  compiles 10-15 % faster. The sweep's kernel is ``jit(opt=3)``.
- **Caches are keyed by the whole core.** numba's on-disk cache notices a
  change to the file that defines a kernel, not to the kernels it inlines
  from other files, so :mod:`.jit` adds a hash of the source of every
  module here to each entry's key: any change to halfcar.core (an edit, an
  upgrade) recompiles every kernel once, and none loads stale code.

To count the atomic operations of one run, put gdb breakpoints on the
compiled ``NRT_incref``/``NRT_decref`` and histogram their callers;
``perf record -e cpu-clock`` with a ``/tmp/perf-PID.map`` of the compiled
functions shows where the time goes.
"""
