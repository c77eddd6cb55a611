"""The explorer's Bokeh server, started in this process, on this machine only.

The server listens on 127.0.0.1 (no other interface) and accepts the page's
websocket only from the origin ``localhost:PORT``, the address it prints
and opens: a page elsewhere cannot drive it. Each browser tab gets its own
session (:func:`halfcar.explore.app.build_document`).
"""

from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.server.server import Server

from halfcar.base import validate
from halfcar.explore.app import build_document

#: The only address the server listens on.
ADDRESS = "127.0.0.1"
#: The port when none is given (Bokeh's usual one).
DEFAULT_PORT = 5006


def check_port(port):
    """``port`` as an int, 0 (any free port) to 65535.

    Raises
    ------
    ValueError
        Naming the value and the allowed range.
    """
    port = validate.integer("--port", port, ge=0)
    if port > 65535:
        raise ValueError(f"--port = {port}: must be an integer from 0 (any free port) "
                         "to 65535")
    return port


def make_server(design, port=DEFAULT_PORT):
    """A Bokeh server of the explorer, bound but not yet running.

    Parameters
    ----------
    design : Design
        Each page's starting design.
    port : int
        TCP port on 127.0.0.1; 0 picks a free one (``server.port`` tells).

    Returns
    -------
    bokeh.server.server.Server
        Start it with ``server.start()`` and ``server.io_loop.start()``.

    Raises
    ------
    OSError
        The port cannot be bound (in use, or not allowed).
    """
    port = check_port(port)
    app = Application(FunctionHandler(lambda doc: build_document(doc, design)))
    # With no list, Bokeh allows exactly "localhost:<the bound port>" (also
    # when port 0 picked it); a given port is named explicitly.
    origins = [f"localhost:{port}"] if port else None
    return Server({"/": app}, address=ADDRESS, port=port, allow_websocket_origin=origins,
                  num_procs=1)


def url(server):
    """The page's address: ``http://localhost:PORT/`` (the allowed origin)."""
    return f"http://localhost:{server.port}/"
