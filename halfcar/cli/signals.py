"""SIGINT and SIGTERM as a clean stop.

The handler raises :class:`Signalled` where Python is; where that is a
finaliser or weakref callback Python swallows the exception, so the handler
also records the signal and :func:`stop_if_signalled` raises it again at the
command's next safe point (always before a result set is published): a
stopped command never exits 0 and never leaves a result behind.
"""

import signal
import sys

EXIT_SIGINT, EXIT_SIGTERM = 130, 143

_received = []


class Signalled(BaseException):
    """A SIGINT or SIGTERM arrived (BaseException: no ``except Exception``
    on the way up may swallow it)."""

    def __init__(self, signum):
        super().__init__(signum)
        self.signum = signum

    @property
    def name(self):
        return "SIGINT" if self.signum == signal.SIGINT else "SIGTERM"

    @property
    def exit_code(self):
        return EXIT_SIGINT if self.signum == signal.SIGINT else EXIT_SIGTERM


def on_signal(signum, frame):
    _received.append(signum)
    raise Signalled(signum)


def stop_if_signalled():
    """Raise :class:`Signalled` for a signal whose first raise was swallowed."""
    if _received:
        raise Signalled(_received[0])


def _unraisable(hook):
    # Python reports an exception it swallowed with a traceback on stderr;
    # a swallowed Signalled is not news (stop_if_signalled raises it again).
    def quiet(info):
        if not isinstance(info.exc_value, Signalled):
            hook(info)
    quiet.previous = hook
    return quiet


def install():
    """Install the handlers; return what to restore (nothing off the main
    thread, where an embedding program keeps its own)."""
    _received.clear()
    handlers = {}
    try:
        for signum in (signal.SIGINT, signal.SIGTERM):
            handlers[signum] = signal.signal(signum, on_signal)
    except ValueError:
        return {}
    sys.unraisablehook = _unraisable(sys.unraisablehook)
    return handlers


def restore(handlers):
    for signum, handler in handlers.items():
        signal.signal(signum, handler)
    if handlers:
        sys.unraisablehook = getattr(sys.unraisablehook, "previous", sys.unraisablehook)
