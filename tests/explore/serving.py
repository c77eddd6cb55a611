"""A ``halfcar explore --no-browser --port 0`` server in a subprocess, for the
tests that talk to it over the loopback (127.0.0.1 only)."""

import contextlib
import os
import re
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
#: The first start may compile the numba kernels (about 90 s on 2 cores).
START_TIMEOUT = 420.0


class Served:
    """A running server: its process, address and port."""

    def __init__(self, process, url):
        self.process = process
        self.url = url
        self.port = int(re.search(r":(\d+)/", url).group(1))

    def stop(self, signum=signal.SIGINT, timeout=30.0):
        """Send ``signum``; returns ``(exit code, stderr)``."""
        self.process.send_signal(signum)
        _, err = self.process.communicate(timeout=timeout)
        return self.process.returncode, err


def _first_line(process, timeout):
    sel = selectors.DefaultSelector()
    sel.register(process.stdout, selectors.EVENT_READ)
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if sel.select(timeout=1.0):
            line = process.stdout.readline()
            if line:
                return line
        if process.poll() is not None:
            break
    return ""


@contextlib.contextmanager
def served(*args):
    """Start ``halfcar explore ARGS --no-browser --port 0``; yields :class:`Served`."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    process = subprocess.Popen(
        [sys.executable, "-m", "halfcar", "explore", *args, "--no-browser", "--port", "0"],
        cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = _first_line(process, START_TIMEOUT)
        match = re.search(r"serving (http://localhost:\d+/)", line)
        if not match:
            process.kill()
            _, err = process.communicate(timeout=30)
            raise AssertionError(f"the server did not start: {line!r}\n{err}")
        yield Served(process, match.group(1))
    finally:
        if process.poll() is None:
            process.kill()
            process.communicate(timeout=30)
