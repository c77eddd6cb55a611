"""The ``halfcar`` command: run, check, sweep, chart, drive, optimize, plot and export.

Exit codes: 0 success; 2 a problem with what was given (a scenario key:
``FILE: key.path: what is wrong (got VALUE UNIT, allowed ...)``; an option;
an output path or the environment: the path and the OS reason); 1 only for a
bug in halfcar ("internal error", with a hint to report it); 130 and 143
after SIGINT and SIGTERM (temporaries removed, one line printed). A closed
output pipe (``halfcar check X | head``) ends quietly.

Every command validates all it needs first
(:func:`halfcar.cli.preflight.prepare`, which ``check`` runs too), then
computes, then writes its result set aside and publishes it whole
(:mod:`halfcar.io.publish`); the commands are in :mod:`halfcar.cli.commands`.
"""

import argparse
import os
import sys

from halfcar._version import __version__
from halfcar.base.errors import SimulationError
from halfcar.cli.commands import (EXIT_OK, BadInput, cmd_chart, cmd_check, cmd_drive,
                                  cmd_plot, cmd_run, cmd_sweep)
from halfcar.cli.commands import cmd_export, cmd_report
from halfcar.cli.optimize import cmd_optimize
from halfcar.cli import signals
from halfcar.cli.explore import cmd_explore
from halfcar.cli.preflight import DEFAULT_MAX_GB
from halfcar.cli.cluster import add_dask_options
from halfcar.io.publish import OutputError

EXIT_FAILED, EXIT_BAD_INPUT = 1, 2


class _Parser(argparse.ArgumentParser):
    def error(self, message):
        self.print_usage(sys.stderr)
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def build_parser():
    parser = _Parser(prog="halfcar", description=(
        "Exact time-domain half-car ride simulator: Olley's flat ride, ideal "
        "nonlinear dampers, the flat-ride design chart."))
    parser.add_argument("--version", action="version", version=f"halfcar {__version__}")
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
        cmd.add_argument("-q", "--quiet", action="store_true",
                         help="no progress line (there is none when stderr is not a terminal)")
        size_option(cmd)
        cmd.set_defaults(func=func)
        return cmd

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
    sweep = writer("sweep", cmd_sweep, "sweep speed x stiffness ratio and check the chart",
                   "Run the scenario's [sweep] grid (speed x stiffness ratio, optionally x "
                   "dynamic_index | zeta | epsilon) with in-kernel metrics, check the analytic "
                   "chart, write results/<name>.h5 and figures, print the check.",
                   "scenario file (TOML) with a [sweep] table")
    add_dask_options(sweep)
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
    optimize_cmd = writer("optimize", cmd_optimize,
                          "search the design variables for the least metric",
           "Search the scenario's [optimize] variables within their bounds for the least "
           "objective under the constraints (differential evolution, polished; several "
           "objectives: a Pareto front by NSGA-II); write results/<name>.h5 with /optimum "
           "and every design evaluated, and figures; print the optimum.",
           "scenario file (TOML) with an [optimize] table")
    optimize_cmd.add_argument("--dask", metavar="ADDRESS", help=(
        "evaluate each batch on a Dask cluster: local:N, tcp://HOST:PORT or a scheduler "
        "file (.json); the same optimum, bit for bit (pip install 'halfcar[dask]', "
        "docs/cluster.md)"))
    plot = sub.add_parser("plot", help="redraw the figures of a results file",
                          description="Redraw the figures of a results file into its "
                          "figure folder (replaced whole), or into -o DIR.")
    plot.add_argument("results", help="results file (.h5)")
    plot.add_argument("-o", "--output", help="folder for the figures (default: the set's own)")
    plot.add_argument("--force", action="store_true", help="replace an existing -o folder")
    plot.set_defaults(func=cmd_plot)
    report = sub.add_parser(
        "report", help="check the paper's claims and write paper-check.md",
        description="Run the shipped scenarios behind each of the paper's claims and each "
        "question it leaves open; write DIR/paper-check.md (one section per claim: what "
        "was run, the numbers, a figure, the command to reproduce) and its figures.")
    report.add_argument("-o", "--output", metavar="DIR",
                        help="folder for the report (default results/paper-check)")
    report.add_argument("--force", action="store_true", help="replace an existing folder")
    report.add_argument("-q", "--quiet", action="store_true", help="no progress line")
    report.set_defaults(func=cmd_report)
    export = sub.add_parser(
        "export", help="write a results file's data as CSV files",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description="Write the data of a results file as CSV files into DIR (written aside\n"
        "and published whole; an existing non-empty DIR is replaced only with --force).\n"
        "Headers give the units, e.g. 'front (m)'; floats are written exactly (shortest\n"
        "round-trip text). Needs no pandas.",
        epilog="runs file (halfcar run, drive), per case:\n"
        "  DIR/<case>.csv          one row per output time: t (s), front (m), rear (m), ...,\n"
        "                          per-axle outputs as <name>_front and <name>_rear\n"
        "                          (damper_branch_* as branch indices, named in the header;\n"
        "                          contact_* as 1/0)\n"
        "  DIR/<case>-events.csv   time (s), axle, branch, element: every switch, in time order\n"
        "  DIR/<case>-extrema.csv  axle, time (s), value (m), kind (+1 max; -1 min)\n"
        "sweep file (halfcar sweep), long form, one row per design:\n"
        "  DIR/<metric>.csv, DIR/status.csv, DIR/flags.csv\n"
        "                          speed (m/s), stiffness_ratio (-), the third axis if any\n"
        "                          (e.g. dynamic_index (-)), then the value; the third axis\n"
        "                          varies slowest, speed fastest")
    export.add_argument("results", help="results file (.h5)")
    export.add_argument("--csv", required=True, metavar="DIR", help="folder for the CSV files")
    export.add_argument("--force", action="store_true", help="replace an existing DIR (once "
                        "the new one is complete)")
    export.set_defaults(func=cmd_export)
    explore = sub.add_parser(
        "explore", help="explore flat-ride designs in the browser",
        description="Serve the flat-ride explorer on this machine (127.0.0.1) and open it in "
        "the browser: move speed, stiffness ratio, frequencies, dampers, wheels and road, "
        "and see the exact motion, the metrics and the chart at once; export the design as "
        "a scenario file. Needs the explore extra: pip install 'halfcar[explore]'.")
    explore.add_argument("scenario", nargs="?", help="scenario file (TOML) whose first case "
                         "is the starting design (default: the reference sedan)")
    explore.add_argument("--port", type=int, default=5006, metavar="N",
                         help="port on 127.0.0.1 (default 5006; 0: any free port)")
    explore.add_argument("--no-browser", action="store_true",
                         help="print the address only, do not open a browser")
    explore.set_defaults(func=cmd_explore)
    return parser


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
    handlers = signals.install()
    try:
        code = args.func(args)
        signals.stop_if_signalled()
        return code
    except signals.Signalled as sig:
        print(f"halfcar: stopped by {sig.name}; temporary files removed, no result set left "
              "half-written", file=sys.stderr)
        return sig.exit_code
    except BrokenPipeError:
        _quiet_stdout()
        return EXIT_OK
    except BadInput as err:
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
        signals.restore(handlers)


if __name__ == "__main__":
    sys.exit(main())
