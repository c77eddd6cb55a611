"""``halfcar explore [SCENARIO.toml] [--port N] [--no-browser]``: the flat-ride
explorer in the browser (:mod:`halfcar.explore`).

Validates first, as every command does: Bokeh present (the ``explore``
extra), the port, the scenario file (:func:`halfcar.cli.preflight.prepare`,
then what the explorer can show of its first case); each problem exits 2
with the file and key named. Then compiles or loads the kernels (one run
of the starting design, before any page is served), binds 127.0.0.1:PORT,
prints the address, opens it in the browser unless ``--no-browser``, and
serves until SIGINT (exit 130) or SIGTERM (143). Nothing is written.
"""

import signal
import sys

from halfcar.cli import signals
from halfcar.cli.commands import BadInput, say_if_compiling

INSTALL_HINT = "pip install 'halfcar[explore]'"


def _bokeh():
    try:
        import bokeh  # noqa: F401
    except ImportError:
        raise BadInput(f"explore: the explorer needs Bokeh, which is not installed: "
                       f"{INSTALL_HINT}") from None


def _design(path):
    """The starting design: the scenario's first case, or the reference sedan."""
    from halfcar.cli.preflight import OutputError, ScenarioError, prepare
    from halfcar.explore.starting import design_from_scenario
    from halfcar.explore.state import Design

    if path is None:
        return Design()
    try:
        return design_from_scenario(prepare(path, "check").scenario)
    except (ScenarioError, OutputError, ValueError) as err:
        raise BadInput(str(err)) from None


def _warm(design):
    from halfcar.explore.data import warm

    say_if_compiling("simulate", "sweep")
    return warm(design)


def _serve(server):
    """Run the server's loop until SIGINT or SIGTERM; returns that signal.

    While it runs, the signals are the loop's own (asyncio's handlers: the
    loop wakes and stops between callbacks, never inside one), not the
    command line's, which raise where Python is (:mod:`halfcar.cli.signals`).
    """
    loop = server.io_loop.asyncio_loop
    received = []

    def stop(signum):
        received.append(signum)
        loop.stop()

    for signum in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(signum, stop, signum)
    try:
        server.io_loop.start()
    finally:
        for signum in (signal.SIGINT, signal.SIGTERM):
            loop.remove_signal_handler(signum)
            signal.signal(signum, signals.on_signal)  # the command line's again
        server.stop()
    return received[0] if received else None


def cmd_explore(args):
    """Run the explorer's server until a signal (see the module docstring)."""
    _bokeh()
    from halfcar.explore.server import check_port, make_server, url

    try:
        port = check_port(args.port)
    except ValueError as err:
        raise BadInput(str(err)) from None
    design = _design(args.scenario)
    seconds = _warm(design)
    signals.stop_if_signalled()
    try:
        server = make_server(design, port)
    except OSError as err:
        raise BadInput(f"--port {port}: cannot listen on 127.0.0.1:{port}: "
                       f"{err.strerror or err}") from None
    address = url(server)
    print(f"halfcar explore: serving {address} (kernels ready in {seconds:.1f} s; Ctrl-C "
          "to stop)", flush=True)
    server.start()
    if not args.no_browser:
        import webbrowser

        server.io_loop.add_callback(webbrowser.open, address)
    signum = _serve(server)
    if signum is not None:
        print(f"halfcar explore: server at {address} stopped", file=sys.stderr, flush=True)
        raise signals.Signalled(signum)
    return 0
