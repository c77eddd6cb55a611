"""Benchmark: where a sweep's time goes, per design on one core.

The grid of ``benchmarks/sweep.py`` (reference sedan, ideal dampers, 5 cm
step, speed x stiffness ratio, 5 s runs that stop once their metrics are
final), on one thread, in the integrator (``method="integrator"``: what a
coupled car runs; this uncoupled one runs in closed form by default,
``benchmarks/sweep.py``), taken apart:

* **a run's fixed cost**: runs of 0.01 s (the settling at the step and one
  interval), against whole runs;
* **the cost per simulated second**: runs of 1, 2 and 3 s;
* **the damper switches**: the same grid with linear dampers (no switch)
  against the ideal ones, and the switches and located extrema per run
  (``simulate`` on a sample, up to where the metrics run stops);
* **the bracket**: the longest interval between guard tests at 1/16 of the
  regime's shortest period (halfcar's setting) against 1/8 and 1/4, with how
  far the metrics move (a longer bracket only moves round-off here, but
  leaves less margin against a guard going out and back unseen).

CPU time per design (process time over the grid on one numba thread), the
best of ``--repeat`` rounds, the cases timed in turns so that a slow phase
of the machine falls on all of them. Writes ``results/benchmarks/sweep_costs.json``.

Run: ``python benchmarks/sweep_costs.py [--grid N]`` (default 200: 40 000
designs per case).
"""

import argparse
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import numba
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import halfcar as hc  # noqa: E402
import halfcar.analysis.sweep as sweep_module  # noqa: E402
from benchmarks._common import write_figures  # noqa: E402
from halfcar.analysis.sweep import design, sweep  # noqa: E402
from halfcar.core import metrics as mt  # noqa: E402
from halfcar.simulation.simulator import Simulator  # noqa: E402

ROAD = hc.Step(0.05)


def car(compression_ratio):
    """The reference sedan (assumed), zeta 0.5, DI = 1; ``compression_ratio``
    0 for ideal dampers, 1 for linear ones."""
    mf, mr = hc.corner_masses(1500.0, 1.144, 1.456)
    return hc.Vehicle(1500.0, 1.144, 1.456,
                      hc.Suspension.from_ride(1.0, 0.5, mf, compression_ratio),
                      hc.Suspension.from_ride(1.2, 0.5, mr, compression_ratio),
                      dynamic_index=1.0)


@contextmanager
def bracket_fraction(fraction):
    """The sweep's longest bracket as ``fraction`` of the shortest period
    (the setting halfcar passes its kernel), for the ablation only."""
    saved = sweep_module.BRACKET_FRACTION
    sweep_module.BRACKET_FRACTION = fraction
    try:
        yield
    finally:
        sweep_module.BRACKET_FRACTION = saved


def events_per_run(vehicle, speeds, ratios, rng, n_sample=24):
    """Mean switches, extrema and simulated length (s) of a metrics run, from
    ``simulate`` on a sample of the grid up to where that run stops. The
    extrema: of the front and rear heave to the stop (located), of the pitch
    in the event window (counted as turns on the 1 ms grid)."""
    switches, extrema, stops = [], [], []
    for k, v in zip(rng.choice(ratios, n_sample), rng.choice(speeds, n_sample)):
        d = design(vehicle, k)
        _, acc = Simulator.of(d).metrics(ROAD, v, 5.0, 2.0, 2.0, 0.0)
        stop = acc[mt.T_END]
        res = hc.simulate(d, ROAD, v, 5.0, 1e-3)
        switches.append(np.count_nonzero(np.array([e[0] for e in res.events]) <= stop))
        heave = sum(np.count_nonzero(res.extrema[o].time <= stop) for o in ("front", "rear"))
        rear_input = d.wheelbase / v
        window = (res.t[1:-1] >= rear_input) & (res.t[1:-1] <= rear_input + 2.0)
        rate = np.diff(res.rear - res.front)
        turns = np.count_nonzero((rate[:-1] * rate[1:] < 0.0) & window)
        extrema.append(heave + turns)
        stops.append(stop)
    return float(np.mean(switches)), float(np.mean(extrema)), float(np.mean(stops))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=200, help="speeds = ratios = N")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    numba.set_num_threads(1)
    speeds = np.linspace(10.0, 120.0, args.grid) / 3.6
    ratios = np.linspace(0.7, 2.5, args.grid)
    ideal, linear = car(0.0), car(1.0)

    cases = {
        "run of 0.01 s (fixed cost)": (ideal, 0.01, 1 / 16),
        "run of 1 s": (ideal, 1.0, 1 / 16),
        "run of 2 s": (ideal, 2.0, 1 / 16),
        "run of 3 s": (ideal, 3.0, 1 / 16),
        "whole run (ideal dampers)": (ideal, 5.0, 1 / 16),
        "whole run, linear dampers (no switch)": (linear, 5.0, 1 / 16),
        "whole run, bracket 1/8 period": (ideal, 5.0, 1 / 8),
        "whole run, bracket 1/4 period": (ideal, 5.0, 1 / 4),
    }
    for vehicle, duration, fraction in cases.values():  # compile and warm
        with bracket_fraction(fraction):
            sweep(vehicle, ROAD, speeds[:2], ratios[:2], duration=duration, progress=False,
                  method="integrator")

    best = {name: np.inf for name in cases}
    results = {}
    for _ in range(args.repeat):
        for name, (vehicle, duration, fraction) in cases.items():
            with bracket_fraction(fraction):
                t0 = time.process_time()
                res = sweep(vehicle, ROAD, speeds, ratios, duration=duration, progress=False,
                            method="integrator")
                cpu = time.process_time() - t0
            best[name] = min(best[name], cpu / res.designs * 1e6)
            results[name] = res

    shipped = results["whole run (ideal dampers)"]
    moved = {}
    for name in ("whole run, bracket 1/8 period", "whole run, bracket 1/4 period"):
        worst = 0.0
        for key, ref in shipped.metrics.items():
            other = results[name].metrics[key]
            both = np.isfinite(ref) & np.isfinite(other)
            if both.any():
                # Against the metric's size over the grid: a value near zero
                # (the sync error at the chart's ratio) has no digits of its own.
                scale = max(float(np.max(np.abs(ref[both]))), 1e-300)
                worst = max(worst, float(np.max(np.abs(other[both] - ref[both]))) / scale)
        same_nan = all(np.array_equal(np.isnan(ref), np.isnan(results[name].metrics[key]))
                       for key, ref in shipped.metrics.items())
        moved[name] = dict(max_change_over_metric_size=worst, same_nan_pattern=same_nan)

    switches, extrema, stop = events_per_run(ideal, speeds, ratios, np.random.default_rng(0))
    whole = best["whole run (ideal dampers)"]
    no_switch = best["whole run, linear dampers (no switch)"]
    per_second = (best["run of 3 s"] - best["run of 1 s"]) / 2.0
    figures = dict(
        case=("reference sedan, 5 cm step, speeds 10-120 km/h x ratios 0.7-2.5, "
              "CPU time per design on one numba thread"),
        grid=[args.grid, args.grid], us_per_design=best,
        per_simulated_second_us=per_second,
        switches_per_run=switches, extrema_per_run=extrema, simulated_s_per_run=stop,
        switch_cost_us=(whole - no_switch) / switches,
        bracket_ablation=moved,
        versions=dict(halfcar=hc.__version__, numpy=np.__version__, numba=numba.__version__),
    )
    width = max(len(name) for name in best)
    for name, us in best.items():
        print(f"{name:<{width}} : {us:6.2f} us/design")
    print(f"per simulated second (1 s -> 3 s runs): {per_second:.2f} us")
    print(f"per run: {stop:.2f} s simulated (to where the metrics are final), "
          f"{switches:.1f} switches, {extrema:.1f} extrema located; a switch costs about "
          f"{figures['switch_cost_us']:.2f} us (ideal minus linear dampers, over the switches)")
    for name, m in moved.items():
        print(f"{name}: metrics move by {m['max_change_over_metric_size']:.1e} of their size, "
              f"same NaN pattern: {m['same_nan_pattern']}")
    write_figures("sweep_costs", figures)


if __name__ == "__main__":
    main()
