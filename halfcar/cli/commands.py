"""The commands of ``halfcar``: each validates all it needs first
(:func:`halfcar.cli.preflight.prepare`), then computes, then writes its
result set aside and publishes it whole (:mod:`halfcar.io.publish`), then
prints."""

import math
import sys
from pathlib import Path

from halfcar.cli import signals
from halfcar.cli.progress import Progress
from halfcar.cli.preflight import DEFAULT_MAX_GB, prepare
from halfcar.io.publish import OutputError, ResultSet
from halfcar.io.scenario import ScenarioError

EXIT_OK = 0


class BadInput(Exception):
    """A problem with what the user gave: printed without a traceback, exit 2."""


def _plan(args, command):
    try:
        return prepare(getattr(args, "scenario", None), command,
                       output=getattr(args, "output", None), force=getattr(args, "force", False),
                       max_gb=getattr(args, "max_gb", DEFAULT_MAX_GB))
    except (ScenarioError, OutputError, ValueError) as err:
        raise BadInput(str(err)) from None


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


def say_if_compiling(*commands, helper=True):
    """One line on stderr when numba will compile the kernels of ``commands``
    (``"simulate"``, ``"sweep"``) first: only the first run after installing,
    or after a kernel changed. Then, with ``helper``, a helper process
    compiles the first such command's planned kernels beside this one
    (:mod:`halfcar.simulation.parallel_compile`); not for a sweep that a
    Dask cluster runs, whose workers compile their own."""
    from halfcar.simulation.jit_cache import is_cached
    from halfcar.simulation.parallel_compile import start_helper

    missing = [command for command in commands if not is_cached(command)]
    if missing:
        if helper:
            start_helper(missing[0])
        print("halfcar: compiling the numba kernels (once, under a minute; they are cached "
              "for later runs) ...", file=sys.stderr, flush=True)


def _published(out, plan):
    signals.stop_if_signalled()
    out.publish()
    lines = [f"wrote {plan.results}"] if plan.results else []
    if plan.figures is not None:
        lines += [f"wrote {plan.figures / p.name}" for p in sorted(plan.figures.iterdir())]
    return lines


def cmd_run(args):
    from halfcar.analysis.flat_ride import flat_ride_metrics
    from halfcar.io.plots import scenario_figures
    from halfcar.io.hdf5 import write_results
    from halfcar.simulation.simulator import simulate

    plan = _plan(args, "run")
    say_if_compiling("simulate")
    scenario = plan.scenario
    runs, cases, metrics = [], {}, {}
    progress = Progress(getattr(args, "quiet", False))
    for i, case in enumerate(scenario.cases):
        signals.stop_if_signalled()
        progress(i, len(scenario.cases), f"case {case.name}")
        res = simulate(case.vehicle, case.road, case.speed, case.duration, case.dt)
        m = flat_ride_metrics(res, case.residual_window, case.event_window, case.peak_band)
        runs.append((case.name, res, m))
        cases[case.name] = res
        metrics[case.name] = m
    progress(len(scenario.cases), len(scenario.cases), "writing results")
    comforts = []
    if any(case.seat_position is not None for case in scenario.cases):
        from halfcar.analysis.comfort import comfort

        comforts = [(case, comfort(cases[case.name], case.seat_position))
                    for case in scenario.cases if case.seat_position is not None]
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_results(out.file, scenario.text, scenario.name, runs, force=True)
        scenario_figures(out.figures, cases, metrics, title=scenario.name)
        written = _published(out, plan)
    progress.close()
    print(f"{scenario.name}: {scenario.description}".rstrip(": "))
    header = (f"{'case':<18} {'k2/k1':>7} {'pitch peak':>10} {'pitch RMS':>10} "
              f"{'residual':>10} {'sync |dx|/h':>11} {'sync dt (s)':>11} {'switches':>8}")
    print(header)
    print("-" * len(header))
    for name, res, m in runs:
        print(f"{name:<18} {res.vehicle.stiffness_ratio:>7.4f} {_fmt(m.event_pitch_peak):>10} "
              f"{_fmt(m.event_pitch_rms):>10} {_fmt(m.residual_pitch_rms):>10} "
              f"{_fmt(m.sync_height_error, '.2e'):>11} {_fmt(m.sync_time_error, '.2e'):>11} "
              f"{m.switches:>8d}")
    heights = {name: res.road.reference_height for name, res, _ in runs}
    if len(set(heights.values())) == 1:
        h_text = f"h = {_fmt(next(iter(heights.values())))} m"
    else:
        h_text = ", ".join(f"{name} {_fmt(h)} m" for name, h in heights.items())
    print(f"pitch normalised by h/l (h the road's reference height: {h_text}); event window "
          "after the rear input, residual after the front's third peak")
    notes = [line for name, _, m in runs for line in _undefined_notes(name, m)]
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
    from halfcar.analysis.chart_check import check_chart, check_table
    from halfcar.io.plots import sweep_figures
    from halfcar.io.hdf5 import write_sweep
    from halfcar.analysis.sweep import sweep, sweep_kernels

    from halfcar.cli.cluster import DaskRun

    plan = _plan(args, "sweep")
    cluster = DaskRun(args, plan.results)  # --dask, --resume: checked before anything runs
    scenario, spec = plan.scenario, plan.sweep
    case = scenario.cases[0]
    say_if_compiling(*sweep_kernels(case.vehicle, case.road, spec.stiffness_ratios, spec.third,
                                    spec.keep_damping_ratio),
                     helper=cluster.address is None)
    progress = Progress(getattr(args, "quiet", False))
    with cluster.sweep_options() as on_cluster:
        result = sweep(case.vehicle, case.road, spec.speeds, spec.stiffness_ratios,
                       third=spec.third, duration=case.duration,
                       event_window=case.event_window, residual_window=case.residual_window,
                       peak_band=case.peak_band, keep_damping_ratio=spec.keep_damping_ratio,
                       progress=progress, **on_cluster)
    progress(1, 1, "chart check")
    check = check_chart(result)
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_sweep(out.file, scenario.text, scenario.name, result, check, force=True)
        sweep_figures(out.figures, result, check, title=scenario.name)
        written = _published(out, plan)
    cluster.finish()  # the chunk store goes once the result set is in place
    progress.close()
    print(f"{scenario.name}: {result.designs} designs in {result.seconds:.2f} s "
          f"({result.designs / result.seconds:.0f} designs/s), case {case.name}")
    if cluster.summary():
        print(cluster.summary())
    for a in range(result.third_values.size):
        print(check_table(check, a))
        print()
    for line in written:
        print(line)
    return EXIT_OK


def cmd_chart(args):
    from halfcar.analysis.chart import stiffness_ratio
    from halfcar.io.plots import chart_figures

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
    from halfcar.analysis.drive import CARS, drive
    from halfcar.io.plots import drive_figures
    from halfcar.io.hdf5 import write_results

    plan = _plan(args, "drive")
    say_if_compiling("simulate")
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
            runs.append((f"{car}-bump{i}", res, m))
        lines.append(line)
    line = f"{'overall (mean)':<22}"
    for car in CARS:
        line += (f"{'':>10}{_fmt(result.overall(car, 'residual_pitch_rms'), '.5f'):>10}"
                 f"{_fmt(result.overall(car, 'event_pitch_rms'), '.4f'):>10}")
    lines.append(line)
    with ResultSet(plan.results, plan.figures, args.force) as out:
        write_results(out.file, scenario.text, scenario.name, runs, force=True)
        drive_figures(out.figures, result, title=scenario.name)
        written = _published(out, plan)
    for line in lines + written:
        print(line)
    return EXIT_OK


def cmd_check(args):
    plan = _plan(args, "check")
    scenario = plan.scenario
    tables = [name for name, spec in (("[sweep]", plan.sweep), ("[drive]", plan.drive),
                                      ("[chart]", plan.chart), ("[optimize]", plan.optimize))
              if spec is not None]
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
        from halfcar.model.wheel import STANDARD_GRAVITY

        for axle, s, m in (("front", v.front, v.front_mass), ("rear", v.rear, v.rear_mass)):
            if s.wheel is not None:
                w = s.wheel
                print(f"  {axle:<5} wheel {w.mass:g} kg, tyre {w.tyre_stiffness:.6g} N/m, "
                      f"{w.tyre_damping:g} N s/m, static load "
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

    from halfcar.io.plots import results_figures, sweep_figures
    from halfcar.io.hdf5 import read_results, read_sweep

    path = Path(args.results)
    if not path.is_file():
        raise BadInput(f"{path}: no such results file")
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
        elif kind == "optimize":
            from halfcar.io.optimum import read_optimum

            result = read_optimum(path)[0]
        else:
            data = read_results(path)
    except (OSError, KeyError, ValueError) as err:
        raise BadInput(f"{path}: cannot read results: {err}") from None
    try:
        out_set = ResultSet(None, folder, force=own or args.force)
    except OutputError as err:
        raise BadInput(str(err)) from None
    with out_set as out:
        if kind == "sweep":
            sweep_figures(out.figures, result, check, title=name)
        elif kind == "optimize":
            from halfcar.io.optimize_plots import optimize_figures

            optimize_figures(out.figures, result, title=name)
        else:
            results_figures(out.figures, data, title=name)
        signals.stop_if_signalled()
        out.publish()
    for p in sorted(folder.iterdir()):
        print(f"wrote {p}")
    return EXIT_OK




def _read_for_export(path):
    """``(kind, data)`` of a results file: ``("runs", ResultsFile)`` or
    ``("sweep", SweepResult)``; BadInput for a missing or unreadable one."""
    import h5py

    from halfcar.io.hdf5 import read_results, read_sweep

    if not path.is_file():
        raise BadInput(f"{path}: no such results file")
    try:
        with h5py.File(path, "r") as f:
            kind = f.attrs.get("kind", "runs")
        if isinstance(kind, bytes):
            kind = kind.decode()
        if kind == "sweep":
            return kind, read_sweep(path)[0]
        return "runs", read_results(path)
    except (OSError, KeyError, ValueError, TypeError) as err:
        raise BadInput(f"{path}: cannot read results: {err}") from None


def cmd_export(args):
    from halfcar.base import validate
    from halfcar.io.frames import (case_csv_names, sweep_csv_names, write_case_csv,
                                   write_sweep_csv)

    path = Path(args.results)
    kind, data = _read_for_export(path)
    folder = Path(args.csv)
    if (folder.exists() or folder.is_symlink()) and not folder.is_dir():
        raise BadInput(f"{folder}: exists and is not a folder (the CSV files go there)")
    if kind == "runs":
        names = []
        for case in data.cases:
            try:
                validate.name("case name", case, "a CSV file name")
            except ValueError as err:
                raise BadInput(f"{path}: {err}") from None
            names += case_csv_names(case)
        clash = sorted({n for n in names if names.count(n) > 1})
        if clash:
            raise BadInput(f"{path}: the cases' CSV files would clash ({', '.join(clash)}): "
                           "rename a case ending in -events or -extrema")
    try:
        out_set = ResultSet(None, folder, force=args.force)
    except OutputError as err:
        raise BadInput(str(err)) from None
    with out_set as out:
        if kind == "runs":
            for case, res in data.cases.items():
                signals.stop_if_signalled()
                write_case_csv(out.figures, case, res)
        else:
            write_sweep_csv(out.figures, data)
        signals.stop_if_signalled()
        out.publish()
    files = names if kind == "runs" else sweep_csv_names(data)
    for name in files:
        print(f"wrote {folder / name}")
    return EXIT_OK


def cmd_report(args):
    """The paper check as a document (halfcar.io.report): every claim of the
    paper and each question it leaves open, run on the shipped scenarios."""
    from pathlib import Path as _Path

    from halfcar.io.report import SECTIONS, write_report

    folder = _Path(args.output) if args.output else _Path("results") / "paper-check"
    say_if_compiling("sweep", "closed-form sweep")
    progress = Progress(getattr(args, "quiet", False))
    done = []

    def step(line):
        progress(len(done), len(SECTIONS), line.split(": ", 1)[-1])
        done.append(line)

    try:
        out_set = ResultSet(None, folder, force=args.force)
    except OutputError as err:
        raise BadInput(str(err)) from None
    with out_set as out:
        write_report(out.figures, progress=step)
        signals.stop_if_signalled()
        out.publish()
    progress.close()
    for p in sorted(folder.iterdir()):
        print(f"wrote {p}")
    return EXIT_OK
