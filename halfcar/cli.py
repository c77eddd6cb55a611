"""The ``halfcar`` command: run, check and plot scenario files.

Exit codes: 0 success, 2 bad input (scenario, options, files), 1 anything
else (the integrator stopped, an unexpected error).
"""

import argparse
import math
import os
import sys
from pathlib import Path

from .errors import SimulationError
from .scenario import ScenarioError, load_scenario

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2


class _BadInput(Exception):
    """A problem with what the user gave: printed without a traceback, exit 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def _results_paths(scenario, output):
    h5 = Path(output) if output else Path("results") / f"{scenario.name}.h5"
    return h5, h5.with_suffix("")


def _prepare(args, spec_of=None):
    """Load the scenario (and its table via ``spec_of``) and refuse to
    clobber its results file without --force: ``(scenario, spec, h5, folder)``."""
    scenario = _load(args.scenario)
    if not scenario.cases:
        raise _BadInput(f"{scenario.path}: vehicle: missing (required; a scenario with only "
                        "a [chart] table is for halfcar chart)")
    spec = None
    if spec_of is not None:
        try:
            spec = spec_of(scenario)
        except ScenarioError as err:
            raise _BadInput(str(err)) from None
    h5, figures = _results_paths(scenario, args.output)
    if h5.exists() and not args.force:
        raise _BadInput(f"{h5}: exists (use --force to replace it)")
    return scenario, spec, h5, figures


def _fmt(x, spec=".4g"):
    return "—" if not math.isfinite(x) else format(x, spec)


#: The run table's metric columns and their labels, for the notes on NaNs.
_RUN_COLUMNS = (("event_pitch_peak", "pitch peak"), ("event_pitch_rms", "pitch RMS"),
                ("residual_pitch_rms", "residual"), ("sync_height_error", "sync |dx|/h"),
                ("sync_time_error", "sync dt"))


def _undefined_notes(name, metrics):
    """Lines saying why a case's table cells are "—" (one per reason)."""
    by_reason = {}
    for key, label in _RUN_COLUMNS:
        reason = metrics.reason(key)
        if reason:
            by_reason.setdefault(reason, []).append(label)
    return [f"  {name}: — {', '.join(labels)}: {reason}"
            for reason, labels in by_reason.items()]


def cmd_run(args):
    from .metrics import flat_ride_metrics
    from .plots import scenario_figures
    from .results import write_results
    from .simulation import simulate

    scenario, _, h5, figures = _prepare(args)
    runs, cases, metrics = [], {}, {}
    for case in scenario.cases:
        res = simulate(case.vehicle, case.road, case.speed, case.duration, case.dt)
        m = flat_ride_metrics(res, case.residual_window, case.event_window, case.peak_band)
        runs.append((case.name, res, case.parameters, m))
        cases[case.name] = res
        metrics[case.name] = m
    write_results(h5, scenario.text, scenario.name, runs, force=args.force)
    paths = scenario_figures(figures, cases, metrics, title=scenario.name)
    print(f"{scenario.name}: {scenario.description}".rstrip(": "))
    header = (f"{'case':<18} {'k2/k1':>7} {'pitch peak':>10} {'pitch RMS':>10} "
              f"{'residual':>10} {'sync |dx|/h':>11} {'sync dt (s)':>11} {'switches':>8}")
    print(header)
    print("-" * len(header))
    for name, res, _, m in runs:
        print(f"{name:<18} {res.vehicle.stiffness_ratio:>7.4f} {_fmt(m.event_pitch_peak):>10} "
              f"{_fmt(m.event_pitch_rms):>10} {_fmt(m.residual_pitch_rms):>10} "
              f"{_fmt(m.sync_height_error, '.2e'):>11} {_fmt(m.sync_time_error, '.2e'):>11} "
              f"{m.switches:>8d}")
    print("pitch normalised by h/l; event window after the rear input, residual after "
          "the front's third peak")
    notes = [line for name, _, _, m in runs for line in _undefined_notes(name, m)]
    if notes:
        print("undefined (—):")
        for line in notes:
            print(line)
    comforts = [(case, cases[case.name]) for case in scenario.cases
                if case.seat_position is not None]
    if comforts:
        from .comfort import comfort

        print(f"\n{'case':<18} {'seat (m)':>8} {'a_w Wk':>9} {'VDV':>9} {'pitch We':>9}  "
              "ISO 2631-1 Annex C")
        for case, res in comforts:
            c = comfort(res, case.seat_position)
            print(f"{case.name:<18} {c.seat_position:>8.3f} {c.vertical_rms:>9.4f} "
                  f"{c.vertical_vdv:>9.4f} {c.pitch_rms:>9.4f}  {c.band}")
        print("a_w in m/s^2 (Wk, vertical at the seat), VDV in m/s^1.75, pitch in rad/s^2 (We)")
    print(f"wrote {h5}")
    for p in paths:
        print(f"wrote {p}")
    return EXIT_OK


def cmd_sweep(args):
    from .check import check_chart, check_table
    from .plots import sweep_figures
    from .results import write_sweep
    from .scenario import sweep_spec
    from .sweep import sweep

    scenario, spec, h5, figures = _prepare(args, sweep_spec)
    case = scenario.cases[0]
    result = sweep(case.vehicle, case.road, spec.speeds, spec.stiffness_ratios,
                   third=spec.third, duration=case.duration,
                   event_window=case.event_window, residual_window=case.residual_window,
                   peak_band=case.peak_band, keep_damping_ratio=spec.keep_damping_ratio)
    check = check_chart(result)
    write_sweep(h5, scenario.text, scenario.name, result, check, force=args.force)
    paths = sweep_figures(figures, result, check, title=scenario.name)
    print(f"{scenario.name}: {result.designs} designs in {result.seconds:.2f} s "
          f"({result.designs / result.seconds:.0f} designs/s), case {case.name}")
    for a in range(result.third_values.size):
        print(check_table(check, a))
        print()
    print(f"wrote {h5}")
    for p in paths:
        print(f"wrote {p}")
    return EXIT_OK


def cmd_chart(args):
    from .chart import stiffness_ratio
    from .plots import chart_figures
    from .scenario import Scenario, chart_spec

    if args.scenario:
        scenario = _load(args.scenario)
    else:
        scenario = Scenario("paper-charts", "", Path("(defaults)"), "", (), None, {}, {})
    try:
        spec = chart_spec(scenario)
    except ScenarioError as err:
        raise _BadInput(str(err)) from None
    folder = Path(args.output) if args.output else Path("results") / scenario.name
    note = (f"f1 = {spec.f1:g} Hz from the reference sedan (an assumption: the paper's "
            "vehicle table did not survive); DESIGN.md §3")
    tau = spec.wheelbase / spec.example_speed
    k = float(stiffness_ratio(tau, spec.example_epsilon, spec.zetas[0], spec.f1))
    print(f"passive example: l = {spec.wheelbase:g} m at {spec.example_speed * 3.6:g} km/h, "
          f"tau = {tau:.4f} s, eps = {spec.example_epsilon:g}, zeta1 = {spec.zetas[0]:g}: "
          f"k = {k:.4f}")
    for p in chart_figures(folder, spec, note):
        print(f"wrote {p}")
    return EXIT_OK


def cmd_drive(args):
    from .drive import CARS, drive
    from .plots import _save, drive_figure
    from .results import run_parameters, write_results
    from .scenario import drive_spec

    scenario, spec, h5, figures = _prepare(args, drive_spec)
    case = scenario.cases[0]
    try:
        result = drive(case.vehicle, spec.bumps, spec.design_speed, case.duration, case.dt,
                       residual_window=case.residual_window, event_window=case.event_window)
    except ValueError as err:
        raise _BadInput(f"{scenario.path}: drive: {err}") from None
    runs = []
    print(f"{scenario.name}: {len(spec.bumps)} bumps; passive chart car tuned for "
          f"{spec.design_speed * 3.6:g} km/h")
    head = f"{'bump':<22}" + "".join(f"{car:>30}" for car in CARS)
    print(head + "\n" + f"{'':<22}" + "".join(f"{'k2/k1  residual  event':>30}" for _ in CARS))
    for i, (height, length, speed) in enumerate(spec.bumps):
        row = f"{height * 100:.0f} cm x {length:g} m @ {speed * 3.6:.0f} km/h"
        line = f"{row:<22}"
        for car in CARS:
            m = result.metrics[car][i]
            line += f"{result.ratios[car][i]:>10.4f}{m.residual_pitch_rms:>10.5f}{m.event_pitch_rms:>10.4f}"
            res = result.runs[car][i]
            runs.append((f"{car}-bump{i}", res, run_parameters(res.vehicle, res.road, res.speed,
                                                               res.duration, res.dt), m))
        print(line)
    line = f"{'overall (mean)':<22}"
    for car in CARS:
        line += (f"{'':>10}{result.overall(car, 'residual_pitch_rms'):>10.5f}"
                 f"{result.overall(car, 'event_pitch_rms'):>10.4f}")
    print(line)
    write_results(h5, scenario.text, scenario.name, runs, force=args.force)
    fig = drive_figure(result, title=scenario.name)
    path = _save(fig, figures / "drive.png")
    print(f"wrote {h5}\nwrote {path}")
    return EXIT_OK


def cmd_check(args):
    scenario = _load(args.scenario)
    print(f"{scenario.path}: valid, {len(scenario.cases)} case(s)")
    for case in scenario.cases:
        v = case.vehicle
        modes = v.modes
        print(f"\ncase {case.name}: speed {case.speed:.4g} m/s ({case.speed * 3.6:.4g} km/h), "
              f"tau = l/v = {v.wheelbase / case.speed:.4g} s, duration {case.duration:g} s, "
              f"dt {case.dt:g} s")
        print(f"  mass {v.mass:g} kg, a1 {v.a1:g} m, a2 {v.a2:g} m, wheelbase {v.wheelbase:g} m, "
              f"eps = a1/l = {v.epsilon:.4g}")
        print(f"  pitch radius {v.pitch_radius:.4g} m, inertia {v.pitch_inertia:.5g} kg m^2, "
              f"dynamic index {v.dynamic_index:.4g}")
        print(f"  corner masses: front {v.front_mass:.5g} kg, rear {v.rear_mass:.5g} kg")
        for axle, s, f, z in (("front", v.front, v.front_frequency, v.front_damping_ratio),
                              ("rear", v.rear, v.rear_frequency, v.rear_damping_ratio)):
            print(f"  {axle:<5} k = {s.stiffness:.6g} N/m, f = {f:.4g} Hz, "
                  f"damper {s.damper.kind} ext {s.damper.extension:.5g} / comp "
                  f"{s.damper.compression:.5g} N s/m, zeta = {z:.4g}")
        print(f"  stiffness ratio k2/k1 = {v.stiffness_ratio:.4g}")
        from .wheel import STANDARD_GRAVITY

        for axle, s, m in (("front", v.front, v.front_mass), ("rear", v.rear, v.rear_mass)):
            if s.wheel is not None:
                w = s.wheel
                print(f"  {axle:<5} wheel {w.mass:g} kg, tyre {w.tire_stiffness:.6g} N/m, "
                      f"{w.tire_damping:g} N s/m, static load "
                      f"{STANDARD_GRAVITY * (m + w.mass):.5g} N, wheel hop "
                      f"{w.hop_frequency(s.stiffness):.3g} Hz")
            if s.bump_stop is not None:
                b = s.bump_stop
                rebound = ("none" if b.extension_travel is None else
                           f"{b.extension_travel:g} m, {b.extension_stiffness:.6g} N/m")
                print(f"  {axle:<5} bump stop after {b.compression_travel:g} m, "
                      f"{b.stiffness:.6g} N/m; rebound stop {rebound}")
        wheels = v.has_wheels
        if wheels:
            (kf, kr) = v.ride_rates
            print(f"  ride rates (spring and tyre in series): front {kf:.6g} N/m "
                  f"({v.front_ride_frequency:.4g} Hz), rear {kr:.6g} N/m "
                  f"({v.rear_ride_frequency:.4g} Hz)")
        print("  modes (undamped frequency; damping ratio of the car with its dampers at "
              "their extension coefficient" + (" and tyres in contact" if wheels else "") + "):")
        for mode in modes:
            print(f"    {mode.kind:<16} {mode.frequency:8.4g} Hz, zeta {mode.damping_ratio:.3g}, "
                  f"node {mode.node_text(v)}")
        body = v.body_modes
        bounce = [m for m in body if m.kind == "bounce"]
        pitch = [m for m in body if m.kind == "pitch"]
        f_front, f_rear = ((v.front_ride_frequency, v.rear_ride_frequency) if wheels else
                           (v.front_frequency, v.rear_frequency))
        rates = "ride " if wheels else ""
        print("  Olley's indicators" + (" (on the ride rates: springs and tyres in series)"
                                       if wheels else "") + ":")
        print(f"    front/rear {rates}frequency ratio {f_front / f_rear:.3f} "
              f"(Olley: about 0.8, front softer)")
        if bounce and pitch:
            print(f"    bounce/pitch frequency ratio {bounce[0].frequency / pitch[0].frequency:.3f} "
                  "(Olley: below 1.2)")
        else:
            print("    bounce/pitch frequency ratio: n/a (no distinct bounce and pitch mode)")
        high = [m.frequency for m in body if m.frequency > 1.3]
        print(f"    body frequencies below 1.3 Hz: {'yes' if not high else 'no (' + ', '.join(f'{x:.3g}' for x in high) + ' Hz)'}")
        print(f"    dynamic index near 1: {'yes' if abs(v.dynamic_index - 1) <= 0.1 else 'no'} "
              f"({v.dynamic_index:.3g}; 1 decouples front and rear)")
    return EXIT_OK


def cmd_plot(args):
    from .plots import scenario_figures
    from .results import read_results

    path = Path(args.results)
    if not path.is_file():
        raise _BadInput(f"{path}: no such results file")
    import h5py

    from .plots import sweep_figures
    from .results import read_sweep

    folder = Path(args.output) if args.output else path.with_suffix("")
    try:
        with h5py.File(path, "r") as f:
            kind = f.attrs.get("kind", "runs")
            name = f.attrs.get("scenario_name", path.stem)
        if kind == "sweep":
            result, check = read_sweep(path)
            paths = sweep_figures(folder, result, check, title=name)
        else:
            data = read_results(path)
            paths = scenario_figures(folder, data.cases, data.metrics, title=name)
    except (OSError, KeyError, ValueError) as err:
        raise _BadInput(f"{path}: cannot read results: {err}") from None
    for p in paths:
        print(f"wrote {p}")
    return EXIT_OK


def _load(path):
    try:
        return load_scenario(path)
    except ScenarioError as err:
        raise _BadInput(str(err)) from None


def build_parser():
    parser = _Parser(prog="halfcar", description=(
        "Exact time-domain half-car ride simulator: Olley's flat ride, ideal "
        "nonlinear dampers, the flat-ride design chart."))
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    def writer(name, func, help, description, scenario_help="scenario file (TOML)"):
        """A command that reads a scenario and writes a results file."""
        cmd = sub.add_parser(name, help=help, description=description)
        cmd.add_argument("scenario", help=scenario_help)
        cmd.add_argument("-o", "--output", help="results file (default results/<name>.h5)")
        cmd.add_argument("--force", action="store_true",
                         help="replace an existing results file")
        cmd.set_defaults(func=func)

    writer("run", cmd_run, "simulate every case of a scenario file",
           "Simulate every case; write results/<name>.h5 and figures "
           "results/<name>/*.png; print a table.")
    check = sub.add_parser("check", help="validate a scenario and print the derived vehicle",
                           description="Validate a scenario file and print each case's "
                           "derived vehicle and Olley's indicators.")
    check.add_argument("scenario", help="scenario file (TOML)")
    check.set_defaults(func=cmd_check)
    writer("sweep", cmd_sweep, "sweep speed x stiffness ratio and check the chart",
           "Run the scenario's [sweep] grid (speed x stiffness ratio, optionally x "
           "dynamic_index | zeta | epsilon) with in-kernel metrics, check the analytic "
           "chart, write results/<name>.h5 and figures, print the check.",
           "scenario file (TOML) with a [sweep] table")
    chart = sub.add_parser("chart", help="draw the paper's design charts (Figures 4-7)",
                           description="Draw k = k2/k1 against tau = l/v for each eps and "
                           "zeta1, and the design chart over (tau, eps) with the street-car "
                           "box and the passive example point.")
    chart.add_argument("scenario", nargs="?", help="scenario with a [chart] table "
                       "(default: the paper's settings)")
    chart.add_argument("-o", "--output", help="folder for the figures (default results/<name>/)")
    chart.set_defaults(func=cmd_chart)
    writer("drive", cmd_drive, "smart vs passive suspension over a drive of bumps",
           "Cross each bump of the scenario's [drive] at its own speed with the smart car "
           "(rear stiffness from the chart for each speed) and two passive cars (chart at "
           "the design speed; Olley's ratio); print, write results and a figure.",
           "scenario file (TOML) with a [drive] table")
    plot = sub.add_parser("plot", help="redraw the figures of a results file",
                          description="Redraw the figures from a results file.")
    plot.add_argument("results", help="results file (.h5)")
    plot.add_argument("-o", "--output", help="folder for the figures (default: beside the file)")
    plot.set_defaults(func=cmd_plot)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except _BadInput as err:
        print(f"halfcar: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except FileExistsError as err:
        print(f"halfcar: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except SimulationError as err:
        print(f"halfcar: {err}", file=sys.stderr)
        return EXIT_FAILED
    except Exception as err:  # an internal error: say so briefly, exit 1
        if os.environ.get("HALFCAR_DEBUG"):
            raise
        print(f"halfcar: internal error: {type(err).__name__}: {err} "
              "(set HALFCAR_DEBUG=1 for the traceback)", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
