"""Benchmark: a sweep on a Dask cluster against the local sweep (issue 17).

The 10^6-design speed x stiffness-ratio sweep of ``benchmarks/sweep.py``
(reference sedan, ideal dampers, 5 cm step, 5 s per design) run locally
(one process, numba's threads on every core) and on ``--dask local:W``
(W worker processes of one thread, as the command line starts it), timed in
turns (local, dask, local, dask, ...; best of each). The cluster's start and
the workers' warm-up (numba's cache load, or a compile with ``--cold``) are
timed apart from the sweep; the dask sweep's time includes everything else:
scattering the task, the tasks, writing every chunk to the store, reading
them back and merging. Both results are checked equal bit for bit. Writes
``results/benchmarks/dask_sweep.json`` (``dask_sweep-cold.json`` with
``--cold``): the overhead (target <= 10 %), the cost per design and what
10^8 and 10^10 designs would take at that cost.

Run: ``python benchmarks/dask_sweep.py [--grid N] [--workers W] [--repeat R] [--cold]``
(default N = 1000: 10^6 designs; W = the machine's cores).
"""

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import halfcar as hc  # noqa: E402
from benchmarks._common import write_figures  # noqa: E402
from benchmarks.sweep import car  # noqa: E402
from halfcar.analysis import distributed as dist  # noqa: E402
from halfcar.analysis.sweep import METRICS, sweep  # noqa: E402


def same(a, b):
    return (all(np.array_equal(a.metrics[m], b.metrics[m], equal_nan=True) for m in METRICS)
            and np.array_equal(a.status, b.status) and np.array_equal(a.flags, b.flags))


def projection(core_seconds_per_design, n, cores):
    """Hours for ``n`` designs on ``cores`` cores at the measured cost."""
    return core_seconds_per_design * n / cores / 3600.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=1000, help="speeds = ratios = N")
    parser.add_argument("--workers", type=int, default=os.cpu_count(),
                        help="worker processes (default: the cores)")
    parser.add_argument("--repeat", type=int, default=2, help="timed rounds (best of each)")
    parser.add_argument("--chunk-size", type=int, default=None,
                        help="designs per task (default: the sweep's own)")
    parser.add_argument("--cold", action="store_true",
                        help="workers start on an empty numba cache: their warm-up is a compile")
    args = parser.parse_args()
    vehicle, road = car(), hc.Step(0.05)
    speeds = np.linspace(10.0, 120.0, args.grid) / 3.6
    ratios = np.linspace(0.7, 2.5, args.grid)
    run = dict(duration=5.0, progress=False)

    sweep(vehicle, road, speeds[:2], ratios[:2], **run)  # warm (compile or cache load)
    cache = tempfile.mkdtemp(prefix="halfcar-bench-numba-") if args.cold else None
    if cache:
        os.environ["NUMBA_CACHE_DIR"] = cache  # inherited by the worker processes
    t0 = time.perf_counter()
    with dist.connect(f"local:{args.workers}") as client:
        start_s = time.perf_counter() - t0
        workers = sum(client.nthreads().values())
        t0 = time.perf_counter()
        sweep(vehicle, road, speeds[:2], ratios[:2], client=client, **run)
        warm_s = time.perf_counter() - t0

        local_s, dask_s, local_cpu, dask_cpu = np.inf, np.inf, np.inf, np.inf
        store = None
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            local = sweep(vehicle, road, speeds, ratios, **run)
            local_s = min(local_s, time.perf_counter() - t0)
            local_cpu = min(local_cpu, time.process_time() - c0)
            with tempfile.TemporaryDirectory(prefix="halfcar-bench-", dir=ROOT / "results") as d:
                store = dist.ChunkStore(Path(d) / "bench.chunks")
                t0 = time.perf_counter()
                on_cluster = sweep(vehicle, road, speeds, ratios, client=client, store=store,
                                   chunk_size=args.chunk_size, **run)
                wall = time.perf_counter() - t0
                if wall < dask_s:
                    dask_s, busy = wall, store.task_seconds / (wall * workers)
                dask_cpu = min(dask_cpu, store.task_cpu_seconds)
            if not same(local, on_cluster):
                raise SystemExit("the dask sweep differs from the local one")
    designs = local.designs
    cores = os.cpu_count()
    # Cost per design: CPU seconds (the machine is shared: its wall times
    # include other processes' turns, CPU time does not).
    local_cost = local_cpu / designs            # the local process, all its threads
    dask_cost = dask_cpu / designs              # the tasks' threads on the workers
    overhead = dask_s / local_s - 1.0
    table = {f"{n:.0e}": {"core_hours": dask_cost * n / 3600.0,
                          f"hours_on_{workers}_cores": projection(dask_cost, n, workers),
                          "hours_on_1000_cores": projection(dask_cost, n, 1000),
                          "hours_on_10000_cores": projection(dask_cost, n, 10000)}
             for n in (1e8, 1e10)}
    figures = dict(
        case="reference sedan, ideal dampers, 5 cm step, 5 s per design (exact metrics)",
        grid=[args.grid, args.grid], designs=designs, cores=cores, workers=workers,
        chunks=store.chunks, chunk_size=store.chunk_size, worker_utilisation=busy,
        local_wall_s=local_s, dask_wall_s=dask_s, overhead=overhead,
        overhead_target=0.10,
        cluster_start_s=start_s, worker_warm_up_s=warm_s, cold_numba_cache=bool(args.cold),
        local_cpu_s_per_design=local_cost, dask_cpu_s_per_design=dask_cost,
        local_core_s_per_design_from_wall=local_s * cores / designs,
        dask_core_s_per_design_from_wall=dask_s * workers / designs,
        local_designs_per_s=designs / local_s, dask_designs_per_s=designs / dask_s,
        projection=table, bit_identical=True, repeat=args.repeat,
        versions=dict(halfcar=hc.__version__, numpy=np.__version__,
                      dask=__import__("dask").__version__,
                      distributed=__import__("distributed").__version__),
    )
    print(f"{designs} designs ({args.grid} x {args.grid}), {cores} cores, best of {args.repeat}:")
    print(f"  local sweep (numba threads):        {local_s:7.2f} s  "
          f"({designs / local_s:,.0f} designs/s, {local_cost * 1e6:.1f} CPU-us/design)")
    print(f"  dask sweep ({workers} workers, {store.chunks} chunks of {store.chunk_size}): "
          f"{dask_s:7.2f} s  ({designs / dask_s:,.0f} designs/s, "
          f"{dask_cost * 1e6:.1f} CPU-us/design in the tasks)")
    print(f"  overhead {100 * overhead:+.1f} % (target <= 10 %); results bit-identical; "
          f"workers busy in the task function {100 * busy:.1f} % of the dask sweep's time")
    print(f"  apart: cluster start {start_s:.2f} s, worker warm-up "
          f"{'(compile, empty cache) ' if args.cold else '(numba cache load) '}{warm_s:.2f} s")
    for n, row in table.items():
        print(f"  {n} designs: {row['core_hours']:,.1f} core-hours; "
              f"{row[f'hours_on_{workers}_cores']:,.1f} h on {workers} cores, "
              f"{row['hours_on_1000_cores']:,.2f} h on 1000, "
              f"{row['hours_on_10000_cores']:,.3f} h on 10000")
    write_figures("dask_sweep-cold" if args.cold else "dask_sweep", figures)


if __name__ == "__main__":
    main()
