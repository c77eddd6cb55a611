"""The ``halfcar`` command: run, check, sweep, chart, drive and plot.

Exit codes: 0 success; 2 a problem with what was given (a scenario key:
``FILE: key.path: what is wrong (got VALUE UNIT, allowed ...)``; an option;
an output path or the environment: the path and the OS reason); 1 only for a
bug in halfcar ("internal error", with a hint to report it); 130 and 143
after SIGINT and SIGTERM (temporaries removed, one line printed). A closed
output pipe (``halfcar check X | head``) ends quietly.

Every command validates all it needs first (:func:`halfcar.preflight.prepare`,
which ``check`` runs too), then computes, then writes its result set aside
and publishes it whole (:mod:`halfcar.publish`).
"""

import argparse
import math
import os
import signal
import sys
from pathlib import Path

from .errors import SimulationError
from .preflight import DEFAULT_MAX_GB, prepare
from .publish import OutputError, ResultSet
from .scenario import ScenarioError

EXIT_OK, EXIT_FAILED, EXIT_BAD_INPUT = 0, 1, 2
EXIT_SIGINT, EXIT_SIGTERM = 130, 143


class _BadInput(Exception):
    """A problem with what the user gave: printed without a traceback, exit 2."""


class _Signalled(BaseException):
    """SIGINT or SIGTERM arrived (a BaseException: no ``except Exception``
    swallows it, and every ``with`` block on the way cleans up)."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def _plan(args, command):
    try:
        return prepare(getattr(args, "scenario", None), command,
                       output=getattr(args, "output", None), force=getattr(args, "force", False),
                       max_gb=getattr(args, "max_gb", DEFAULT_MAX_GB))
    except (ScenarioError, OutputError, ValueError) as err:
        raise _BadInput(str(err)) from None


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


def _published(out, plan):
    out.publish()
    lines = [f"wrote {plan.results}"] if plan.results else []
    if plan.figures is not None:
        lines += [f"wrote {plan.figures / p.name}" for p in sorted(plan.figures.iterdir())]
    return lines


def cmd_run(args):
    from .metrics import flat_ride_metrics
    from .plots import scenario_figures
    from .results import write_results
    from .simulation import simulate

    plan = _plan(args, "run")
    scenario = plan.scenario
    runs, cases, metrics = [], {}, {}
    for case in scenario.cases:
        res = simulate(case.vehicle, case.road, case.speed, case.duration, case.dt)
        m = flat_ride_metrics(res, case.residual_window, case.event_window, case.peak_band)
        runs.append((case.name, res, case.parameters, m))
        cases[case.name] = res
        metrics[case.name] = m
    comforts = []
    if any(case.seat_position is not None for case in scenario.cases):
        from .comfort import comfort

        comforts = [(case, comfort(cases[case.name], case.seat_position))
                    for case in scenario.cases if case.seat_position is not None]
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_results(out.file, scenario.text, scenario.name, runs, force=True)
        scenario_figures(out.figures, cases, metrics, title=scenario.name)
        written = _published(out, plan)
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
    if comforts:
        print(f"\n{'case':<18} {'seat (m)':>8} {'a_w Wk':>9} {'VDV':>9} {'pitch We':>9}  "
              "ISO 2631-1 Annex C")
        for case, c in comforts:
            print(f"{case.name:<18} {c.seat_position:>8.3f} {c.vertical_rms:>9.4f} "
                  f"{c.vertical_vdv:>9.4f} {c.pitch_rms:>9.4f}  {c.band}")
        print("a_w in m/s^2 (Wk, vertical at the seat), VDV in m/s^1.75, pitch in rad/s^2 (We)")
    for line in written:
        print(line)
    return EXIT_OK


def cmd_sweep(args):
    from .check import check_chart, check_table
    from .plots import sweep_figures
    from .results import write_sweep
    from .sweep import sweep

    plan = _plan(args, "sweep")
    scenario, spec = plan.scenario, plan.sweep
    case = scenario.cases[0]
    result = sweep(case.vehicle, case.road, spec.speeds, spec.stiffness_ratios,
                   third=spec.third, duration=case.duration,
                   event_window=case.event_window, residual_window=case.residual_window,
                   peak_band=case.peak_band, keep_damping_ratio=spec.keep_damping_ratio)
    check = check_chart(result)
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_sweep(out.file, scenario.text, scenario.name, result, check, force=True)
        sweep_figures(out.figures, result, check, title=scenario.name)
        written = _published(out, plan)
    print(f"{scenario.name}: {result.designs} designs in {result.seconds:.2f} s "
          f"({result.designs / result.seconds:.0f} designs/s), case {case.name}")
    for a in range(result.third_values.size):
        print(check_table(check, a))
        print()
    for line in written:
        print(line)
    return EXIT_OK


def cmd_chart(args):
    from .chart import stiffness_ratio
    from .plots import chart_figures

    plan = _plan(args, "chart")
    spec = plan.chart
    note = (f"f1 = {spec.f1:g} Hz from the reference sedan (an assumption: the paper's "
            "vehicle table did not survive)")
    tau = spec.wheelbase / spec.example_speed
    k = float(stiffness_ratio(tau, spec.example_epsilon, spec.zetas[0], spec.f1))
    with ResultSet(None, plan.figures, args.force) as out:
        chart_figures(out.figures, spec, note)
        written = _published(out, plan)
    print(f"passive example: l = {spec.wheelbase:g} m at {spec.example_speed * 3.6:g} km/h, "
          f"tau = {tau:.4f} s, eps = {spec.example_epsilon:g}, zeta1 = {spec.zetas[0]:g}: "
          f"k = {k:.4f}")
    for line in written:
        print(line)
    return EXIT_OK


def cmd_drive(args):
    from .drive import CARS, drive
    from .plots import _save, drive_figure
    from .results import run_parameters, write_results

    plan = _plan(args, "drive")
    scenario, spec = plan.scenario, plan.drive
    case = scenario.cases[0]
    result = drive(case.vehicle, spec.bumps, spec.design_speed, case.duration, case.dt,
                   residual_window=case.residual_window, event_window=case.event_window)
    runs = []
    lines = [f"{scenario.name}: {len(spec.bumps)} bumps; passive chart car tuned for "
             f"{spec.design_speed * 3.6:g} km/h"]
    head = f"{'bump':<22}" + "".join(f"{car:>30}" for car in CARS)
    lines.append(head + "\n" + f"{'':<22}" + "".join(f"{'k2/k1  residual  event':>30}"
                                                       for _ in CARS))
    for i, (height, length, speed) in enumerate(spec.bumps):
        row = f"{height * 100:.0f} cm x {length:g} m @ {speed * 3.6:.0f} km/h"
        line = f"{row:<22}"
        for car in CARS:
            m = result.metrics[car][i]
            line += (f"{result.ratios[car][i]:>10.4f}{_fmt(m.residual_pitch_rms, '.5f'):>10}"
                     f"{_fmt(m.event_pitch_rms, '.4f'):>10}")
            res = result.runs[car][i]
            runs.append((f"{car}-bump{i}", res, run_parameters(res.vehicle, res.road, res.speed,
                                                               res.duration, res.dt), m))
        lines.append(line)
    line = f"{'overall (mean)':<22}"
    for car in CARS:
        line += (f"{'':>10}{_fmt(result.overall(car, 'residual_pitch_rms'), '.5f'):>10}"
                 f"{_fmt(result.overall(car, 'event_pitch_rms'), '.4f'):>10}")
    lines.append(line)
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_results(out.file, scenario.text, scenario.name, runs, force=True)
        import matplotlib.pyplot as plt

        fig = drive_figure(result, title=scenario.name)
        _save(fig, out.figures / "drive.png")
        plt.close(fig)
        written = _published(out, plan)
    for line in lines + written:
        print(line)
    return EXIT_OK


def cmd_check(args):
    plan = _plan(args, "check")
    scenario = plan.scenario
    tables = [name for name, spec in (("[sweep]", plan.sweep), ("[drive]", plan.drive),
                                      ("[chart]", plan.chart)) if spec is not None]
    print(f"{scenario.path}: valid, {len(scenario.cases)} case(s)"
          + (f"; {', '.join(tables)} valid" if tables else ""))
    _print_cases(scenario)
    return EXIT_OK


def _print_cases(scenario):
    """The derived vehicle of each case: masses, rates, modes, Olley's indicators."""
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


def cmd_plot(args):
    import h5py

    from .plots import scenario_figures, sweep_figures
    from .results import read_results, read_sweep

    path = Path(args.results)
    if not path.is_file():
        raise _BadInput(f"{path}: no such results file")
    # The set's own figure folder is redrawn in place (replaced whole);
    # another folder is refused if it exists, unless --force.
    own = path.suffix == ".h5" and not args.output
    folder = Path(args.output) if args.output else path.with_suffix("")
    try:
        with h5py.File(path, "r") as f:
            kind = f.attrs.get("kind", "runs")
            name = f.attrs.get("scenario_name", path.stem)
        if kind == "sweep":
            result, check = read_sweep(path)
        else:
            data = read_results(path)
    except (OSError, KeyError, ValueError) as err:
        raise _BadInput(f"{path}: cannot read results: {err}") from None
    try:
        out_set = ResultSet(None, folder, force=own or args.force)
    except OutputError as err:
        raise _BadInput(str(err)) from None
    with out_set as out:
        if kind == "sweep":
            sweep_figures(out.figures, result, check, title=name)
        else:
            scenario_figures(out.figures, data.cases, data.metrics, title=name)
        out.publish()
    for p in sorted(folder.iterdir()):
        print(f"wrote {p}")
    return EXIT_OK


def build_parser():
    parser = _Parser(prog="halfcar", description=(
        "Exact time-domain half-car ride simulator: Olley's flat ride, ideal "
        "nonlinear dampers, the flat-ride design chart."))
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    def size_option(cmd):
        cmd.add_argument("--max-gb", type=float, default=DEFAULT_MAX_GB, metavar="GB",
                         help="refuse a scenario whose estimated memory or results exceed "
                              f"this many GB (default {DEFAULT_MAX_GB:g})")

    def writer(name, func, help, description, scenario_help="scenario file (TOML)"):
        """A command that reads a scenario and writes a result set."""
        cmd = sub.add_parser(name, help=help, description=description)
        cmd.add_argument("scenario", help=scenario_help)
        cmd.add_argument("-o", "--output", help="results file, ending in .h5 (default "
                         "results/<name>.h5); its figures go in the folder of the same "
                         "name without .h5")
        cmd.add_argument("--force", action="store_true",
                         help="replace an existing result set (once the new one is complete)")
        size_option(cmd)
        cmd.set_defaults(func=func)

    writer("run", cmd_run, "simulate every case of a scenario file",
           "Simulate every case; write results/<name>.h5 and figures "
           "results/<name>/*.png; print a table.")
    check = sub.add_parser("check", help="validate a scenario and print the derived vehicle",
                           description="Validate a scenario file as the commands do (every "
                           "case and table) and print each case's derived vehicle, modes "
                           "and Olley's indicators.")
    check.add_argument("scenario", help="scenario file (TOML)")
    size_option(check)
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
    chart.add_argument("--force", action="store_true", help="replace an existing folder")
    chart.set_defaults(func=cmd_chart)
    writer("drive", cmd_drive, "smart vs passive suspension over a drive of bumps",
           "Cross each bump of the scenario's [drive] at its own speed with the smart car "
           "(rear stiffness from the chart for each speed) and two passive cars (chart at "
           "the design speed; Olley's ratio); print, write results and a figure.",
           "scenario file (TOML) with a [drive] table")
    plot = sub.add_parser("plot", help="redraw the figures of a results file",
                          description="Redraw the figures of a results file into its "
                          "figure folder (replaced whole), or into -o DIR.")
    plot.add_argument("results", help="results file (.h5)")
    plot.add_argument("-o", "--output", help="folder for the figures (default: the set's own)")
    plot.add_argument("--force", action="store_true", help="replace an existing -o folder")
    plot.set_defaults(func=cmd_plot)
    return parser


def _on_signal(signum, frame):
    raise _Signalled(signum)


def _quiet_stdout():
    """After a closed pipe: send what is left to /dev/null (Python would
    otherwise complain once more at exit)."""
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError):
        pass


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    handlers = {}
    try:
        for signum in (signal.SIGINT, signal.SIGTERM):
            handlers[signum] = signal.signal(signum, _on_signal)
    except ValueError:
        handlers = {}  # not the main thread (an embedding program keeps its own)
    try:
        return args.func(args)
    except _Signalled as sig:
        name = "SIGINT" if sig.signum == signal.SIGINT else "SIGTERM"
        print(f"halfcar: stopped by {name}; temporary files removed, no result set left "
              "half-written", file=sys.stderr)
        return EXIT_SIGINT if sig.signum == signal.SIGINT else EXIT_SIGTERM
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_OK
    except _BadInput as err:
        print(f"halfcar: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except OutputError as err:
        print(f"halfcar: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print("halfcar: not enough memory for this scenario (the size guard's estimate "
              "was too low for this machine); lower --max-gb or shorten the runs",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as err:  # the environment: a full disk, a vanished folder
        where = f"{err.filename}: " if err.filename else ""
        print(f"halfcar: {where}{err.strerror or err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except (Exception, SimulationError) as err:  # a bug: say so briefly, exit 1
        if os.environ.get("HALFCAR_DEBUG"):
            raise
        print(f"halfcar: internal error: {type(err).__name__}: {err}\n"
              "halfcar: this is a bug in halfcar; please report it with the command and the "
              "scenario file (set HALFCAR_DEBUG=1 for the traceback)", file=sys.stderr)
        return EXIT_FAILED
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)


if __name__ == "__main__":
    sys.exit(main())
