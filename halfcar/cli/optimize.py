"""``halfcar optimize SCENARIO.toml``: the design that minimises a metric.

Like the other commands it validates everything first
(:func:`halfcar.cli.preflight.prepare` with the scenario's ``[optimize]``
table, exit 2 naming the file and the key), then searches
(:func:`halfcar.analysis.optimize.optimize` on the scenario's first case),
then writes the results file (``/optimum`` and every design evaluated,
:mod:`halfcar.io.optimum`) and its figures
(:mod:`halfcar.io.optimize_plots`) aside and publishes them whole, then
prints the optimum: each variable with its unit, the objective, and each
constrained metric against its limit.
"""

import contextlib
import math
import sys

from halfcar.cli.commands import EXIT_OK, BadInput, _plan, _published, say_if_compiling
from halfcar.cli.progress import Progress
from halfcar.io.publish import ResultSet

#: Most Pareto-front rows printed (all are in the results file).
FRONT_ROWS = 20


def _value(x):
    return "—" if not math.isfinite(x) else f"{x:.6g}"


def optimum_lines(result):
    """The printed summary of an :class:`~halfcar.analysis.optimize.OptimizationResult`
    (list of str)."""
    from halfcar.analysis.evaluate import UNITS as METRIC_UNITS
    from halfcar.analysis.variables import UNITS as VARIABLE_UNITS

    lines = []
    width = max([len(k) for k in result.keys] + [len(m) for m in result.metrics] + [8])
    several = len(result.objectives) > 1
    if result.index < 0:
        lines.append(f"no feasible design among the {result.evaluations} evaluated "
                     "(every one failed to run or violated a constraint); see variables.png")
        return lines
    what = ("compromise design of the Pareto front (nearest the ideal point)" if several
            else "optimum")
    lines.append(f"{what}:")
    for key, value in result.variables.items():
        lo, hi = result.bounds[key]
        at = " (at its bound)" if value in (lo, hi) else ""
        lines.append(f"  {key:<{width}} {value:>12.6g} {VARIABLE_UNITS[key]:<6} "
                     f"in [{lo:g}, {hi:g}]{at}")
    objective = [result.objective] if not several else list(result.objective)
    for name, value in zip(result.objectives, objective):
        lines.append(f"  {name:<{width}} {_value(value):>12} {METRIC_UNITS[name]:<6} "
                     "(objective, minimised)")
    for c in result.constraints:
        value = result.constraint_values[c.metric]
        limits = []
        if math.isfinite(c.min):
            limits.append(f">= {c.min:g}")
        if math.isfinite(c.max):
            limits.append(f"<= {c.max:g}")
        state = "active (binding)" if result.active(c) else "inactive"
        lines.append(f"  {c.metric:<{width}} {_value(value):>12} {METRIC_UNITS[c.metric]:<6} "
                     f"constraint {' and '.join(limits)}: {state}")
    if several:
        names = result.objectives
        cols = [result.metrics.index(m) for m in names]
        lines.append(f"\nPareto front: {result.front.size} designs (non-dominated among the "
                     f"{int(result.feasible.sum())} feasible), by {names[0]}:")
        lines.append("  " + " ".join(f"{k:>14.14}" for k in result.keys) + "  "
                     + " ".join(f"{m:>14.14}" for m in names))
        for i in result.front[:FRONT_ROWS]:
            lines.append("  " + " ".join(f"{x:>14.6g}" for x in result.designs[i]) + "  "
                         + " ".join(f"{result.values[i, j]:>14.6g}" for j in cols))
        if result.front.size > FRONT_ROWS:
            lines.append(f"  ... {result.front.size - FRONT_ROWS} more in the results file "
                         "(/front/index)")
    return lines


def cmd_optimize(args):
    """Run the scenario's ``[optimize]`` table (module docstring)."""
    from halfcar.analysis.optimize import optimize
    from halfcar.io.optimize_plots import optimize_figures
    from halfcar.io.optimum import write_optimum

    address = getattr(args, "dask", None)
    if address is not None:
        from halfcar.analysis import distributed as dist

        try:  # the address and the extra checked before anything runs
            dist.parse_address(address, "--dask")
            dist.require_dask("--dask")
        except dist.ClusterError as err:
            raise BadInput(str(err)) from None
    plan = _plan(args, "optimize")
    say_if_compiling("sweep", helper=address is None)
    scenario, spec = plan.scenario, plan.optimize
    case = scenario.cases[0]
    objective = dict(objective=spec.objectives[0]) if len(spec.objectives) == 1 and \
        "objective" in scenario.extras["optimize"] else dict(objectives=list(spec.objectives))
    extra = {k: getattr(spec, k) for k in ("maxiter", "popsize", "tol")
             if getattr(spec, k) is not None}
    seat = spec.seat_position if spec.seat_position is not None else case.seat_position
    progress = Progress(getattr(args, "quiet", False))
    with contextlib.ExitStack() as stack:
        client = None
        if address is not None:
            try:
                client = stack.enter_context(dist.connect(address, "--dask"))
            except dist.ClusterError as err:
                raise BadInput(str(err)) from None
        try:
            result = optimize(case.vehicle, case.road, case.speed, spec.variables,
                              **objective, constraints=list(spec.constraints),
                              method=spec.method, seed=spec.seed, polish=spec.polish,
                              duration=case.duration, seat_position=seat, skip=spec.skip,
                              event_window=case.event_window,
                              residual_window=case.residual_window,
                              peak_band=case.peak_band, progress=progress, client=client,
                              **extra)
        except ImportError as err:  # checked by preflight; pymoo removed since
            raise BadInput(f"{scenario.path}: optimize.method: {err}") from None
    progress(1, 1, "writing results")
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_optimum(out.file, scenario.text, scenario.name, result, case.vehicle, case.road,
                      force=True)
        optimize_figures(out.figures, result, title=scenario.name)
        written = _published(out, plan)
    progress.close()
    print(f"{scenario.name}: {scenario.description}".rstrip(": "))
    rate = result.evaluations / result.seconds if result.seconds > 0 else math.nan
    polish = sum(p == "polish" for p in result.phases)
    print(f"{result.method}, seed {result.seed}: {result.evaluations} designs in "
          f"{result.seconds:.1f} s ({rate:.0f} designs/s), {result.generations} batches of "
          f"the search" + (f" and {polish} of the polish" if polish else "")
          + f", case {case.name}")
    print(f"  {result.message}")
    for line in optimum_lines(result):
        print(line)
    if result.index < 0:
        print(f"halfcar: {scenario.path}: no feasible design found: widen "
              "optimize.variables, loosen optimize.constraints or raise optimize.maxiter",
              file=sys.stderr)
    for line in written:
        print(line)
    return EXIT_OK
