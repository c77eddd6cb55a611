"""Benchmark: designs evaluated per second for the comfort metrics on a random road.

What an optimisation on a random road costs per design: the 4-DOF car of
``scenarios/random-road.toml`` (ISO 8608 class C, 80 km/h, 12 s runs, seat
0.9 m behind the front axle) with random spring rates and extension damping
in the bounds of ``scenarios/optimize-comfort.toml``, evaluated

* by :func:`halfcar.evaluate` (the batch evaluator :func:`halfcar.optimize`
  calls once per generation): ISO 2631-1 Wk and We weighting propagated
  exactly with the car, in parallel over the designs; once for the comfort
  metrics alone (``seat_wk_rms``, ``seat_wk_vdv``, ``pitch_we_rms``) and once
  with the optimisation's travel and tyre-load metrics too;
* and, the sampled reference, by :func:`halfcar.simulate` at 1 kHz plus
  :func:`halfcar.comfort` (digital weighting filters on the sampled
  accelerations) for each design in turn.

Both are timed in turns, in the same rounds (this machine's speed varies
by up to 50 %), after a first call each; the JIT compile of the evaluator
(a fresh process with an empty numba cache) is reported apart, as are the
largest differences between the two ways (the sampled filter carries its
own error). Writes ``results/benchmarks/optimize.json``.

Run: ``python benchmarks/optimize.py [--designs N] [--rounds R] [--no-cold]``
"""

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import halfcar as hc  # noqa: E402
from benchmarks._common import cold_first_call, write_figures  # noqa: E402
from halfcar.analysis import variables as design_variables  # noqa: E402
from halfcar.io.scenario import load_scenario  # noqa: E402

SEAT, DURATION, DT = 0.9, 12.0, 1e-3
COMFORT = ("seat_wk_rms", "seat_wk_vdv", "pitch_we_rms")
RIDE = COMFORT + ("travel_max_front", "travel_max_rear", "tyre_load_rms_front",
                  "tyre_load_rms_rear")
BOUNDS = {"vehicle.front.stiffness": (10e3, 60e3), "vehicle.rear.stiffness": (10e3, 60e3),
          "vehicle.front.damper.extension": (500.0, 8000.0),
          "vehicle.rear.damper.extension": (500.0, 8000.0)}


def setup():
    """The base car, road and speed of scenarios/random-road.toml."""
    case = load_scenario(ROOT / "scenarios" / "random-road.toml").cases[0]
    return case.vehicle, case.road, case.speed


def designs(n, seed=16):
    rng = np.random.default_rng(seed)
    return {k: rng.uniform(lo, hi, n) for k, (lo, hi) in BOUNDS.items()}


def sampled(vehicle, road, speed, variables):
    """simulate + comfort per design: (N, 3) Wk RMS, VDV, We RMS."""
    n = next(iter(variables.values())).size
    out = np.empty((n, 3))
    for i in range(n):
        car = design_variables.apply(vehicle, {k: v[i] for k, v in variables.items()})
        res = hc.simulate(car, road, speed, DURATION, DT)
        c = hc.comfort(res, SEAT)
        out[i] = (c.vertical_rms, c.vertical_vdv, c.pitch_rms)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=16, help="designs per batch")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--no-cold", action="store_true",
                        help="skip the JIT compile in a fresh process (minutes)")
    args = parser.parse_args()
    vehicle, road, speed = setup()
    x = designs(args.designs)
    n = args.designs

    def batch(metrics):
        return hc.evaluate(vehicle, road, speed, x, metrics=metrics, duration=DURATION,
                           seat_position=SEAT)

    first = {}
    for name, fn in (("evaluate_comfort", lambda: batch(COMFORT)),
                     ("evaluate_ride", lambda: batch(RIDE)),
                     ("simulate_comfort", lambda: sampled(vehicle, road, speed,
                                                          {k: v[:1] for k, v in x.items()}))):
        t0 = time.perf_counter()
        fn()
        first[name] = time.perf_counter() - t0
    best = {"evaluate_comfort": np.inf, "evaluate_ride": np.inf, "simulate_comfort": np.inf}
    for _ in range(args.rounds):  # in turns: a slow phase falls on all alike
        t0 = time.perf_counter()
        ev = batch(COMFORT)
        best["evaluate_comfort"] = min(best["evaluate_comfort"], time.perf_counter() - t0)
        t0 = time.perf_counter()
        ride = batch(RIDE)
        best["evaluate_ride"] = min(best["evaluate_ride"], time.perf_counter() - t0)
        t0 = time.perf_counter()
        ref = sampled(vehicle, road, speed, x)
        best["simulate_comfort"] = min(best["simulate_comfort"], time.perf_counter() - t0)
    assert np.all(ev.status == 0) and np.all(ride.status == 0)
    rel = np.abs(ev.values - ref) / np.abs(ref)
    rate = {k: n / t for k, t in best.items()}
    compile_s = None
    if not args.no_cold:
        compile_s = cold_first_call(
            "from benchmarks.optimize import setup, designs, SEAT; v, r, s = setup(); "
            "hc.evaluate(v, r, s, designs(2), metrics=('seat_wk_rms', 'seat_wk_vdv', "
            "'pitch_we_rms', 'travel_max_front', 'tyre_load_rms_front'), duration=1.0, "
            "seat_position=SEAT)")
    import numba

    figures = dict(
        case=(f"4-DOF sedan of scenarios/random-road.toml (ideal dampers; ISO 8608 class C, "
              f"seed 8608) at 80 km/h, {DURATION:g} s runs, seat {SEAT} m; {n} random designs "
              "(k1, k2, c1, c2 in the bounds of scenarios/optimize-comfort.toml)"),
        designs=n, rounds=args.rounds, cpu_count=os.cpu_count(),
        numba_threads=numba.get_num_threads(),
        evaluate_comfort_designs_per_s=rate["evaluate_comfort"],
        evaluate_ride_designs_per_s=rate["evaluate_ride"],
        simulate_comfort_designs_per_s=rate["simulate_comfort"],
        ratio_evaluate_comfort_to_simulate=rate["evaluate_comfort"] / rate["simulate_comfort"],
        first_call_s=first, jit_compile_cold_s=compile_s,
        max_rel_diff_wk_rms=float(rel[:, 0].max()), max_rel_diff_vdv=float(rel[:, 1].max()),
        max_rel_diff_we_rms=float(rel[:, 2].max()),
        note=("evaluate propagates the ISO 2631-1 weighting filters exactly with the car (no "
              "sampling: the reference for the weighted values); simulate + comfort filters "
              "the 1 kHz samples digitally, so the differences are the sampled filter's "
              "error; evaluate keeps no trajectory"),
        versions=dict(halfcar=hc.__version__, numpy=np.__version__, numba=numba.__version__),
    )
    print(figures["case"])
    print(f"evaluate, comfort metrics ({', '.join(COMFORT)}): "
          f"{rate['evaluate_comfort']:.1f} designs/s")
    print(f"evaluate, comfort + travel + tyre load: {rate['evaluate_ride']:.1f} designs/s")
    print(f"simulate + comfort (sampled reference): {rate['simulate_comfort']:.1f} designs/s "
          f"-> evaluate / reference {figures['ratio_evaluate_comfort_to_simulate']:.2f}x")
    print(f"largest relative difference, Wk RMS {rel[:, 0].max():.1e}, VDV "
          f"{rel[:, 1].max():.1e}, We RMS {rel[:, 2].max():.1e}")
    print("first calls (cache load or compile) " + ", ".join(f"{k} {v:.1f} s"
                                                           for k, v in first.items()))
    if compile_s is not None:
        print(f"JIT compile of the evaluator with an empty numba cache: {compile_s:.0f} s")
    write_figures("optimize", figures)


if __name__ == "__main__":
    main()
