"""Benchmark: one coupled, bilinear 5 s step run at 1 kHz output.

halfcar against scipy ``solve_ivp`` (DOP853 with terminal damper events,
restarted at every switch) in the same process, at matched accuracy. Prints
the kernel, ``simulate()`` (outputs built on first access) and ``simulate()``
with every output read, ``solve_ivp``, their ratios, and the JIT compile
time apart; writes the figures
to ``results/benchmarks/single_run.json``.

Run: ``python benchmarks/single_run.py``
"""

import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import halfcar as hc  # noqa: E402
from benchmarks._common import best_times, write_figures  # noqa: E402
from tests.oracles.scipy_reference import simulate_reference  # noqa: E402

DURATION, DT, SPEED, HEIGHT = 5.0, 1e-3, 28 / 3.6, 0.05


def car():
    """Coupled (DI 1.2) sedan with bilinear 1:3 dampers (reference sedan, assumed)."""
    front = hc.Suspension(30000.0, hc.Damper(2400.0, 800.0))
    rear = hc.Suspension(36000.0, hc.Damper(2100.0, 700.0))
    return hc.Vehicle(1500.0, 1.144, 1.456, front, rear, dynamic_index=1.2)


def read_all(res):
    """Touch every output of a result (each is built on first access)."""
    for name in OUTPUTS:
        getattr(res, name)
    return res


OUTPUTS = ("t", "front", "rear", "front_velocity", "rear_velocity", "front_acceleration",
           "rear_acceleration", "road_front", "road_rear", "road_front_rate", "road_rear_rate",
           "damper_velocity", "damper_force", "damper_branch", "events", "extrema")


def compile_time():
    """First call in a fresh process with an empty numba cache (s)."""
    code = ("import time; t0 = time.perf_counter(); import sys; "
            f"sys.path.insert(0, {str(ROOT)!r}); "
            "from benchmarks.single_run import car, DURATION, DT, SPEED, HEIGHT; "
            "import halfcar as hc; t1 = time.perf_counter(); "
            "hc.simulate(car(), hc.Step(HEIGHT), SPEED, DURATION, DT); "
            "print(time.perf_counter() - t1)")
    with tempfile.TemporaryDirectory() as cache_dir:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
        out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                             capture_output=True, text=True, cwd=ROOT)
    return float(out.stdout.strip().splitlines()[-1])


def main():
    vehicle, road = car(), hc.Step(HEIGHT)
    res = hc.simulate(vehicle, road, SPEED, DURATION, DT)   # warm-up (JIT/cache)
    sim = hc.Simulator.of(vehicle)  # the one simulate() used
    cache = sim.regime_cache(DT)

    s, h = road.points()
    l = vehicle.wheelbase

    def reference(rtol):
        return simulate_reference(
            vehicle.mass_matrix, [vehicle.front.stiffness, vehicle.rear.stiffness],
            [vehicle.front.damper.extension, vehicle.rear.damper.extension],
            [vehicle.front.damper.compression, vehicle.rear.damper.compression],
            [s / SPEED, (s + l) / SPEED], [h, h], res.t, rtol=rtol, atol=1e-14 * HEIGHT)

    ours = np.column_stack([res.front, res.rear])
    rtols = (1e-8, 1e-10, 1e-12)
    errors = {rtol: float(np.max(np.abs(reference(rtol)["q"] - ours)) / HEIGHT)
              for rtol in rtols}
    # Everything timed in turns, in the same rounds (fair ratios).
    fns = {"kernel": (lambda: sim.run_kernel(road, SPEED, DURATION, DT, cache), 100),
           "fresh": (lambda: sim.run_kernel(road, SPEED, DURATION, DT,
                                            sim.new_regime_cache()), 50),
           "simulate": (lambda: hc.simulate(vehicle, road, SPEED, DURATION, DT), 50),
           "read_all": (lambda: read_all(hc.simulate(vehicle, road, SPEED, DURATION, DT)), 50)}
    for rtol in rtols:
        fns[rtol] = ((lambda rtol=rtol: reference(rtol)), 1)
    best = best_times(fns, 12)
    t_kernel, t_fresh, t_simulate = best["kernel"], best["fresh"], best["simulate"]
    t_read_all = best["read_all"]
    rows = [dict(rtol=rtol, seconds=best[rtol], max_error_over_height=errors[rtol])
            for rtol in rtols]
    matched = rows[-1]  # the tightest: closest to halfcar's round-off accuracy

    figures = dict(
        case="coupled DI=1.2, bilinear 1:3 dampers, 5 s step at 1 kHz",
        switches=len(res.events),
        extrema=sum(len(e) for e in res.extrema.values()),
        halfcar_kernel_warm_us=t_kernel * 1e6,
        halfcar_kernel_fresh_cache_us=t_fresh * 1e6,
        halfcar_simulate_us=t_simulate * 1e6,
        halfcar_simulate_and_read_every_output_us=t_read_all * 1e6,
        solve_ivp=rows,
        ratio_simulate=matched["seconds"] / t_simulate,
        ratio_simulate_read_all=matched["seconds"] / t_read_all,
        ratio_kernel=matched["seconds"] / t_kernel,
        jit_compile_first_call_s=compile_time(),
        machine=dict(python=platform.python_version(), processor=platform.processor(),
                     cpus=os.cpu_count()),
        versions=dict(halfcar=hc.__version__, numpy=np.__version__),
    )
    print(f"{figures['case']}: {figures['switches']} switches, {figures['extrema']} extrema")
    print(f"  halfcar kernel, warm regime cache : {t_kernel * 1e6:9.1f} us")
    print(f"  halfcar kernel, fresh regime cache: {t_fresh * 1e6:9.1f} us")
    print(f"  halfcar simulate()                : {t_simulate * 1e6:9.1f} us")
    print(f"  simulate() + read every output    : {t_read_all * 1e6:9.1f} us")
    for row in rows:
        print(f"  solve_ivp DOP853 rtol={row['rtol']:.0e}      : {row['seconds'] * 1e6:9.1f} us"
              f"   max |diff|/h = {row['max_error_over_height']:.1e}")
    print(f"  ratio solve_ivp(rtol 1e-12) / simulate(): {figures['ratio_simulate']:8.0f}x")
    print(f"  ratio solve_ivp(rtol 1e-12) / simulate()+read all: "
          f"{figures['ratio_simulate_read_all']:8.0f}x")
    print(f"  ratio solve_ivp(rtol 1e-12) / kernel    : {figures['ratio_kernel']:8.0f}x")
    print(f"  JIT compile + first call (empty cache)  : {figures['jit_compile_first_call_s']:.1f} s")
    write_figures("single_run", figures)


if __name__ == "__main__":
    main()
