"""Benchmark: a speed x stiffness-ratio sweep of 5 s step runs (exact metrics).

Designs per second of halfcar's parallel sweep (all cores, exact metrics,
no trajectory kept) against scipy ``solve_ivp`` (restarted at every switch)
on a small sample of the same grid, in one run; the JIT compile time apart;
and the peak memory of the sweep for two durations (it must not grow with
the duration). The benchmark car is uncoupled (DI = 1, the chart's car), so
the default sweep runs it in closed form (halfcar.analysis.uncoupled); the
same sweep in the integrator (``method="integrator"``, what any coupled car
runs) is timed beside it on a tenth of the grid's rows. Writes
``results/benchmarks/sweep.json``.

Run: ``python benchmarks/sweep.py [--grid N]`` (default N = 1000: 10^6 designs).
"""

import argparse
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import halfcar as hc  # noqa: E402
from benchmarks._common import cold_first_call, write_figures  # noqa: E402
from halfcar.analysis.sweep import design, sweep  # noqa: E402
from tests.oracles.scipy_reference import simulate_reference  # noqa: E402


def car():
    """The reference sedan (assumed), ideal dampers, zeta 0.5, DI = 1."""
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    return hc.Vehicle(1500.0, 1.144, 1.456,
                      hc.Suspension.from_ride(1.0, 0.5, mf, 0.0),
                      hc.Suspension.from_ride(1.2, 0.5, mr, 0.0), dynamic_index=1.0)


def peak_memory(grid, duration):
    """Peak RSS (MiB) of a fresh process running a grid x grid sweep."""
    code = (f"import sys; sys.path.insert(0, {str(ROOT)!r}); import numpy as np, resource; "
            "import halfcar as hc; from benchmarks.sweep import car; from halfcar.analysis.sweep import sweep; "
            f"sweep(car(), hc.Step(0.05), np.linspace(10, 120, {grid}) / 3.6, "
            f"np.linspace(0.7, 2.5, {grid}), duration={duration}, progress=False); "
            "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, cwd=ROOT)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=1000, help="speeds = ratios = N")
    args = parser.parse_args()
    vehicle, road = car(), hc.Step(0.05)
    speeds = np.linspace(10.0, 120.0, args.grid) / 3.6
    ratios = np.linspace(0.7, 2.5, args.grid)

    compile_s = cold_first_call(
        "from benchmarks.sweep import car; from halfcar.analysis.sweep import sweep; "
        "sweep(car(), hc.Step(0.05), np.array([8.0, 9.0]), np.array([1.0, 1.2]), "
        "duration=5.0, progress=False)")
    compile_integrator_s = cold_first_call(
        "from benchmarks.sweep import car; from halfcar.analysis.sweep import sweep; "
        "sweep(car(), hc.Step(0.05), np.array([8.0, 9.0]), np.array([1.0, 1.2]), "
        "duration=5.0, progress=False, method='integrator')")
    for method in ("auto", "integrator"):  # warm
        sweep(vehicle, road, speeds[:2], ratios[:2], duration=5.0, progress=False,
              method=method)

    t0 = time.perf_counter()
    result = sweep(vehicle, road, speeds, ratios, duration=5.0)
    wall = time.perf_counter() - t0
    designs = result.designs
    # The integrator on every tenth stiffness ratio (all the speeds).
    rows = ratios[::10]
    t0 = time.perf_counter()
    general = sweep(vehicle, road, speeds, rows, duration=5.0, method="integrator")
    wall_integrator = time.perf_counter() - t0
    integrator_rate = general.designs / wall_integrator
    worst = {m: float(np.nanmax(np.abs(general.metrics[m][0] - result.metrics[m][0, ::10])))
             for m in general.metrics}

    # solve_ivp on a sample of the same grid.
    rng = np.random.default_rng(0)
    sample = [(ratios[i], speeds[j]) for i, j in rng.integers(0, args.grid, size=(12, 2))]
    s, h = road.points()
    t_ref = 0.0
    for k, v in sample:
        d = design(vehicle, k)
        t_eval = np.arange(5001) * 1e-3
        t1 = time.perf_counter()
        simulate_reference(d.mass_matrix, [d.front.stiffness, d.rear.stiffness],
                           [d.front.damper.extension, d.rear.damper.extension],
                           [d.front.damper.compression, d.rear.damper.compression],
                           [s / v, (s + d.wheelbase) / v], [h, h], t_eval)
        t_ref += time.perf_counter() - t1
    ivp_rate = len(sample) / t_ref

    small = max(20, args.grid // 10)
    mem = {f"{dur:g} s": peak_memory(small, dur) for dur in (5.0, 50.0)}
    figures = dict(
        case="reference sedan, ideal dampers, 5 cm step, 5 s per design (exact metrics, no output grid)",
        grid=[args.grid, args.grid], designs=designs, wall_s=wall,
        designs_per_s=designs / wall, solve_ivp_designs_per_s=ivp_rate,
        ratio=(designs / wall) / ivp_rate, cores=os.cpu_count(),
        method="closed form (uncoupled car on a step)",
        integrator_designs=general.designs, integrator_wall_s=wall_integrator,
        integrator_designs_per_s=integrator_rate, integrator_ratio=integrator_rate / ivp_rate,
        closed_form_over_integrator=(designs / wall) / integrator_rate,
        largest_difference_from_the_integrator=worst,
        jit_compile_and_first_call_s=compile_s,
        jit_compile_and_first_call_integrator_s=compile_integrator_s,
        peak_memory_mib={f"{small}x{small} grid, duration {k}": v for k, v in mem.items()},
        failed_runs=int(np.count_nonzero(result.status)),
        versions=dict(halfcar=hc.__version__, numpy=np.__version__),
    )
    print(f"{designs} designs ({args.grid} x {args.grid}) in {wall:.1f} s: "
          f"{designs / wall:,.0f} designs/s on {os.cpu_count()} cores")
    print(f"solve_ivp (DOP853 rtol 1e-12, restarted at switches): {ivp_rate:.1f} designs/s "
          f"-> ratio {figures['ratio']:,.0f}x")
    print(f"integrator (method='integrator'), {general.designs} of the designs: "
          f"{integrator_rate:,.0f} designs/s -> ratio {figures['integrator_ratio']:,.0f}x; "
          f"closed form {figures['closed_form_over_integrator']:.1f}x the integrator")
    print("largest difference from the integrator: "
          + ", ".join(f"{m} {v:.1e}" for m, v in worst.items()))
    print(f"JIT compile + first call (fresh process, empty numba cache): {compile_s:.1f} s "
          f"closed form, {compile_integrator_s:.1f} s integrator")
    for k, v in figures["peak_memory_mib"].items():
        print(f"peak memory, {k}: {v:.0f} MiB")
    write_figures("sweep", figures)


if __name__ == "__main__":
    main()
