"""The command line's progress line: on a terminal only, silenced by ``-q``.

A :class:`Progress` is a callable ``progress(done, total, what)`` that the
long-running functions take (``halfcar.sweep(..., progress=...)``, the
paper-check report); the commands make one per run. It rewrites one line of
stderr in place and leaves nothing behind when it is closed, and it writes
nothing at all when stderr is not a terminal (a pipe, a log file, a test).
"""

import sys
import time

from halfcar.base.display import is_terminal


class Progress:
    """A progress line on ``stream`` (default stderr)."""

    def __init__(self, quiet=False, stream=None):
        self.stream = sys.stderr if stream is None else stream
        self.enabled = not quiet and is_terminal(self.stream)
        self.start = time.perf_counter()
        self.width = 0

    def __call__(self, done, total, what=""):
        if not self.enabled or total <= 0:
            return
        frac = min(max(done / total, 0.0), 1.0)
        elapsed = time.perf_counter() - self.start
        left = f", {elapsed * (1 / frac - 1):.0f} s left" if 0.0 < frac < 1.0 else ""
        line = f"{what} [{'#' * int(24 * frac):<24}] {done}/{total}{left}"
        self.stream.write("\r" + line.ljust(self.width))
        self.stream.flush()
        self.width = len(line)

    def close(self):
        """Clear the line (nothing is left on the terminal)."""
        if self.enabled and self.width:
            self.stream.write("\r" + " " * self.width + "\r")
            self.stream.flush()
            self.width = 0

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
