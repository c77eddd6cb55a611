"""Everything a command needs, checked before it simulates or writes.

:func:`prepare` is the one validation that ``halfcar check`` and every
command share: the scenario file (its text, schema, every case), the tables
the command reads (``[sweep]``, ``[drive]``, ``[chart]``, ``[optimize]``;
``check`` validates those present), the rules across keys (comfort needs a sample rate above
200 Hz; normalised metrics need a road with some height; the smart car needs
a flat ride at each bump's speed), a size guard (memory and file size
estimated up front, refused above a limit), and the output paths (a ``.h5``
name, the set not there unless ``--force``, the folder writable). A problem
is a :class:`~halfcar.scenario.ScenarioError` (input: ``FILE: key: what is
wrong``) or a :class:`~halfcar.publish.OutputError` (a path).
"""

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from halfcar.base import validate
from halfcar.io.publish import OutputError, ResultSet, set_paths
from halfcar.io.scenario import (ScenarioError, chart_spec, drive_spec, load_scenario, sweep_spec,
                       Scenario)
from halfcar.io.scenario import optimize_spec

#: Default limit of the size guard (GB, 1e9 bytes): the larger of a run's
#: estimated memory and results file. Raise it with ``--max-gb``.
DEFAULT_MAX_GB = 2.0
#: ISO 2631-1 weighting is digital: its 100 Hz band limit needs fs > 200 Hz.
COMFORT_MAX_DT = 1.0 / 200.0
@dataclass
class Plan:
    """What a command will do, validated.

    Attributes
    ----------
    scenario : Scenario
    command : str
    sweep, drive, chart, optimize : SweepSpec, DriveSpec, ChartSpec, OptimizeSpec or None
        The tables the command reads (for ``check``: those present).
    results : Path or None
        The results file to write.
    figures : Path or None
        Its figure folder (for ``chart``, the folder of the figures).
    memory_bytes, file_bytes : float
        The size guard's estimates for the whole command.
    """

    scenario: Scenario
    command: str
    sweep: object = None
    drive: object = None
    chart: object = None
    optimize: object = None
    results: Path = None
    figures: Path = None
    memory_bytes: float = 0.0
    file_bytes: float = 0.0
    notes: list = field(default_factory=list)


def _fail(scenario, key, message):
    raise ScenarioError(f"{scenario.path}: {key}: {message}")


def _case_prefix(scenario, case):
    return "" if len(scenario.cases) <= 1 and case.name == "base" else f"case[{case.name}]."


def _per_output_bytes(vehicle):
    """Bytes a trajectory holds per output point (arrays of simulate() and
    what writing and plotting build from them), and in the results file."""
    nq = 4 if vehicle.has_wheels else 2
    ne = 2 + sum(s.bump_stop is not None for s in (vehicle.front, vehicle.rear)) + \
        (2 if vehicle.has_wheels else 0)
    memory = 8 * (5 * nq + 2 * 2 + 4 * ne + 24)
    file = 8 * (26 + (7 if vehicle.has_wheels else 0))
    return memory, file


#: Most integration sub-steps (1/16 of the fastest period each) a command may
#: take in all (about an hour at ~1 us each): beyond, the numbers are wrong.
MAX_SUB_STEPS = 1e9


def fastest_rate(vehicle):
    """An upper estimate of the car's fastest rate (rad/s): the stiffest
    spring (with its bump stop, or tyre) on the lightest mass it moves, and
    the strongest damping per mass."""
    rates = []
    for s, corner in ((vehicle.front, vehicle.front_mass), (vehicle.rear, vehicle.rear_mass)):
        mass = min(corner, s.wheel.mass) if s.wheel is not None else corner
        k = s.stiffness + (s.wheel.tyre_stiffness if s.wheel is not None else 0.0)
        if s.bump_stop is not None:
            k += max(s.bump_stop.stiffness, s.bump_stop.extension_stiffness or 0.0)
        damper = s.damper
        slopes = (getattr(damper, "extension_slopes", ()) + getattr(damper, "compression_slopes", ())
                  or (damper.extension, damper.compression))
        c = max(slopes) + (s.wheel.tyre_damping if s.wheel is not None else 0.0)
        rates += [math.sqrt(k / mass), c / mass]
    return max(rates)


def _road_height(scenario, case, prefix):
    if case.road.reference_height == 0.0:
        key = prefix + ("road.file" if scenario.data.get("road", {}).get("type") == "profile"
                        else "road.height")
        _fail(scenario, key, "the road has no height (0 m): the flat-ride metrics are "
              "normalised by it (allowed: a road with some height)")


def _check_run(scenario, plan, command):
    for case in scenario.cases:
        prefix = _case_prefix(scenario, case)
        # check refuses what run would: the metrics it prints are normalised.
        _road_height(scenario, case, prefix)
        if case.seat_position is not None and case.dt >= COMFORT_MAX_DT:
            _fail(scenario, prefix + "run.dt",
                  f"the [comfort] weighting needs a sample rate above 200 Hz (got dt = "
                  f"{validate.plain(case.dt)} s, {1.0 / case.dt:.4g} Hz; allowed dt < 0.005 s)")
        n_out = case.duration / case.dt + 1
        memory, file = _per_output_bytes(case.vehicle)
        plan.memory_bytes += n_out * memory
        plan.file_bytes += n_out * file
        _compute_guard(scenario, prefix, case.vehicle, case.duration, 1)
        _road_at_speed(scenario, prefix + "run.speed", case.road, case.speed, case.vehicle,
                       case.duration)


def _compute_guard(scenario, prefix, vehicle, duration, runs):
    steps = runs * duration * fastest_rate(vehicle) * 16.0 / (2.0 * math.pi)
    if not steps <= MAX_SUB_STEPS:
        _fail(scenario, prefix + "vehicle",
              f"the car's fastest motion ({fastest_rate(vehicle):.3g} rad/s) needs about "
              f"{steps:.2g} integration steps over {runs:g} run(s) of "
              f"{validate.plain(duration)} s, more than {MAX_SUB_STEPS:.0e}: check its "
              "stiffnesses and masses (SI units), or shorten the runs")


def _road_at_speed(scenario, key, road, speed, vehicle, duration):
    """The road as the integrator will see it at ``speed``: rates and times finite."""
    from halfcar.model.road import schedule

    try:
        schedule(road, speed, vehicle.wheelbase, duration)
    except ValueError as err:
        _fail(scenario, key, str(err))


def _check_sweep(scenario, plan):
    spec = sweep_spec(scenario)
    case = scenario.cases[0]
    _road_height(scenario, case, _case_prefix(scenario, case))
    v = case.vehicle
    # The chart check needs the analytic chart at the base car (and each
    # value of the third axis).
    zetas = [v.front_damping_ratio]
    if spec.third is not None and spec.third[0] == "zeta":
        zetas = list(spec.third[1])
    key = "sweep.third.values" if spec.third is not None and spec.third[0] == "zeta" \
        else "vehicle.front.damper"
    for z in zetas:
        if not 0.0 < z < 1.0:
            _fail(scenario, key, f"the chart check needs an underdamped front: damping ratio "
                  f"{validate.plain(float(z))} (allowed 0 < zeta < 1)")
    # Every design the grid builds must be a car halfcar accepts: each value
    # of the third axis with the smallest and the largest ratio.
    from halfcar.analysis.sweep import design

    third_name, third_values = (None, [None]) if spec.third is None else spec.third
    for value in third_values:
        for ratio in (float(min(spec.stiffness_ratios)), float(max(spec.stiffness_ratios))):
            try:
                design(v, ratio, third_name, None if value is None else float(value),
                       spec.keep_damping_ratio)
            except (ValueError, ArithmeticError) as err:
                where = "sweep.third.values" if value is not None else "sweep.stiffness_ratio"
                _fail(scenario, where, f"a design of the grid is no valid car "
                      f"(k2/k1 = {validate.plain(ratio)}"
                      + ("" if value is None else
                         f", {third_name} = {validate.plain(float(value))}")
                      + f"): {err}")
    n = spec.speeds.size * spec.stiffness_ratios.size * (
        1 if spec.third is None else spec.third[1].size)
    stiffest = v.replace(rear=dataclasses.replace(
        v.rear, stiffness=float(max(spec.stiffness_ratios)) * v.front.stiffness))
    _compute_guard(scenario, "", stiffest, case.duration, n)
    speed_key = "sweep.speed_kmh" if "speed_kmh" in scenario.sweep else "sweep.speed"
    for speed in (float(min(spec.speeds)), float(max(spec.speeds))):
        _road_at_speed(scenario, speed_key, case.road, speed, v, case.duration)
    plan.memory_bytes += n * 8 * 40  # metric grids, status, flags, the chart check
    plan.file_bytes += n * 8 * 8
    return spec


def _check_drive(scenario, plan):
    from halfcar.analysis.chart import stiffness_ratio

    spec = drive_spec(scenario)
    case = scenario.cases[0]
    v = case.vehicle
    zeta, f1 = v.front_damping_ratio, v.front_frequency
    if not 0.0 < zeta < 1.0:
        _fail(scenario, "vehicle.front.damper", f"the smart car follows the chart, which needs "
              f"an underdamped front: damping ratio {validate.plain(zeta)} (allowed 0 < zeta < 1)")
    for key, speed in [("drive.design_speed_kmh", spec.design_speed)] + [
            (f"drive.bumps[{i}].speed_kmh", b[2]) for i, b in enumerate(spec.bumps)]:
        k = float(stiffness_ratio(v.wheelbase / speed, v.epsilon, zeta, f1))
        if not math.isfinite(k):
            _fail(scenario, key, f"no flat ride exists at {speed * 3.6:.4g} km/h (the chart's "
                  "minimum speed is higher): the smart car has no setting there")
    from halfcar.analysis.drive import BUMP_AT
    from halfcar.model.road import Bump

    for i, (height, length, speed) in enumerate(spec.bumps):
        if height == 0.0:
            _fail(scenario, f"drive.bumps[{i}].height", "0 m: the metrics are normalised by "
                  "the bump's height (allowed: a bump with some height)")
        try:
            bump = Bump(height, length, at=BUMP_AT)
        except ValueError as err:
            _fail(scenario, f"drive.bumps[{i}]", str(err))
        _road_at_speed(scenario, f"drive.bumps[{i}].speed_kmh", bump, speed, v, case.duration)
    _compute_guard(scenario, "", v, case.duration, 3 * len(spec.bumps))
    n_out = case.duration / case.dt + 1
    memory, file = _per_output_bytes(v)
    plan.memory_bytes += 3 * len(spec.bumps) * n_out * memory
    plan.file_bytes += 3 * len(spec.bumps) * n_out * file
    return spec


def _check_optimize(scenario, plan):
    """The ``[optimize]`` table against the scenario's first case: metrics the
    car can have, the road they need, the seat, the method's package, the
    variables applied to the car, and the size of the search."""
    from halfcar.analysis import variables as design_variables
    from halfcar.analysis.sweep import METRICS as FLAT_RIDE_METRICS
    from halfcar.analysis.optimize import DEFAULT_MAXITER, DEFAULT_POPSIZE, POLISH_MAXITER

    spec = optimize_spec(scenario)
    case = scenario.cases[0]
    v = case.vehicle
    named = ([("optimize.objective" if "objective" in scenario.extras["optimize"]
               else f"optimize.objectives[{i}]", m) for i, m in enumerate(spec.objectives)]
             + [(f"optimize.constraints[{i}].metric", c["metric"])
                for i, c in enumerate(spec.constraints)])
    if any(m in FLAT_RIDE_METRICS for _, m in named):
        _road_height(scenario, case, _case_prefix(scenario, case))
    for key, m in named:
        if m.startswith(("tyre_load_", "airborne_time_")) and not v.has_wheels:
            _fail(scenario, key, f"{m} needs the car with wheels (4-DOF: give "
                  "vehicle.front.wheel and vehicle.rear.wheel)")
    if not spec.skip < case.duration:
        _fail(scenario, "optimize.skip", f"out of range (got {validate.plain(spec.skip)} s, "
              f"allowed < run.duration = {validate.plain(case.duration)} s)")
    if spec.seat_position is not None and not -v.wheelbase <= spec.seat_position \
            <= 2.0 * v.wheelbase:
        _fail(scenario, "optimize.seat_position",
              f"out of range (got {validate.plain(spec.seat_position)} m behind the front "
              f"axle, allowed on the body: from -l = {-v.wheelbase:g} m to 2 l = "
              f"{2 * v.wheelbase:g} m)")
    if spec.method == "nsga2":
        try:
            import pymoo  # noqa: F401
        except ImportError:
            _fail(scenario, "optimize.method", "\"nsga2\" needs pymoo, which is not installed: "
                  "pip install 'halfcar[optimize]'")
    n_var = len(spec.variables)
    popsize = spec.popsize or DEFAULT_POPSIZE
    designs = ((spec.maxiter or DEFAULT_MAXITER) + 1) * max(5, popsize * n_var) \
        + (POLISH_MAXITER * (2 * n_var + 2) if spec.polish else 0)
    for corner in ("min", "max"):
        assignment = {k: b[0] if corner == "min" else b[1] for k, b in spec.variables.items()}
        try:
            car = design_variables.apply(v, assignment)
        except (ValueError, ArithmeticError) as err:
            _fail(scenario, "optimize.variables", f"the car at every variable's {corner}: {err}")
        speed = design_variables.speed_of(assignment, case.speed)
        key = next((f"optimize.variables.{k}.{corner}" for k in assignment
                    if k.startswith("run.speed")), "run.speed")
        _road_at_speed(scenario, key, case.road, speed, car, case.duration)
        steps = designs * case.duration * fastest_rate(car) * 16.0 / (2.0 * math.pi)
        if not steps <= MAX_SUB_STEPS:
            _fail(scenario, "optimize.maxiter",
                  f"the search may evaluate about {designs:.3g} designs of "
                  f"{validate.plain(case.duration)} s ((maxiter + 1) x popsize x "
                  f"{n_var} variables, and the polish), about {steps:.2g} integration "
                  f"steps at the car's fastest motion with every variable at its {corner}, "
                  f"more than {MAX_SUB_STEPS:.0e}: lower optimize.maxiter or "
                  "optimize.popsize, or shorten the runs")
    plan.memory_bytes += designs * 8 * (2 * n_var + len(named) + 4)
    plan.file_bytes += designs * 8 * (n_var + len(named) + 3)
    return spec


def _size_guard(scenario, plan, max_gb):
    limit = max_gb * 1e9
    worst = max(plan.memory_bytes, plan.file_bytes)
    if worst > limit:
        case = max(scenario.cases, key=lambda c: c.duration / c.dt) if scenario.cases else None
        where = "" if case is None else _case_prefix(scenario, case)
        detail = "" if case is None else (
            f" ({where}run.duration = {validate.plain(case.duration)} s at {where}run.dt = "
            f"{validate.plain(case.dt)} s: {case.duration / case.dt + 1:.3g} output points)")
        _fail(scenario, f"{where}run.duration",
              f"too large: about {plan.memory_bytes / 1e9:.3g} GB of memory and "
              f"{plan.file_bytes / 1e9:.3g} GB of results{detail}, over the limit of "
              f"{max_gb:g} GB; use a larger dt or a shorter duration, or raise the limit "
              "with --max-gb")


def prepare(path, command, output=None, force=False, max_gb=DEFAULT_MAX_GB):
    """Validate a scenario for ``command`` (module docstring); returns a :class:`Plan`.

    Parameters
    ----------
    path : path-like or None
        The scenario file (``chart`` may have none: the paper's settings).
    command : str
        ``"check"``, ``"run"``, ``"sweep"``, ``"drive"``, ``"chart"`` or ``"optimize"``.
    output : path-like, optional
        ``-o``: the results file (``chart``: the figure folder).
    force : bool
        Replace an existing result set.
    max_gb : float
        The size guard's limit (GB).
    """
    max_gb = validate.real("--max-gb", max_gb, "GB", gt=0.0)
    if path is None:
        scenario = Scenario("paper-charts", "", Path("(defaults)"), "", (), None, {}, {})
    else:
        scenario = load_scenario(path)
    plan = Plan(scenario, command)
    needs_car = command in ("run", "sweep", "drive", "optimize")
    if needs_car and not scenario.cases:
        _fail(scenario, "vehicle", "missing (required; a scenario with only a [chart] table "
              "is for halfcar chart)")
    if command in ("run", "check"):
        _check_run(scenario, plan, command)
    if command == "sweep" or (command == "check" and scenario.sweep is not None):
        plan.sweep = _check_sweep(scenario, plan)
    if command == "drive" or (command == "check" and "drive" in scenario.extras):
        plan.drive = _check_drive(scenario, plan)
    if command == "chart" or (command == "check" and "chart" in scenario.extras):
        plan.chart = chart_spec(scenario)
    if command == "optimize" or (command == "check" and "optimize" in scenario.extras):
        plan.optimize = _check_optimize(scenario, plan)
    _size_guard(scenario, plan, max_gb)
    if command in ("run", "sweep", "drive", "optimize"):
        results = Path(output) if output else Path("results") / f"{scenario.name}.h5"
        plan.results, plan.figures = set_paths(results)
        ResultSet(plan.results, plan.figures, force)  # exists? writable? (checked again at the end)
    elif command == "chart":
        plan.figures = Path(output) if output else Path("results") / scenario.name
        ResultSet(None, plan.figures, force)
    return plan


__all__ = ["DEFAULT_MAX_GB", "OutputError", "Plan", "ScenarioError", "prepare"]
